"""Size of a DQfD run's resume state: the layout before 2026-12-24 beside today's, one run.

A DRQN trained from EPG demonstrations (the ``dqfd`` entry of
``uavsb3/hyperparams/drqn_recipe.yml``, its replay capacity ``buffer_size`` unchanged) writes
two pickles per checkpoint: the replay (``replay_buffer_<n>_steps.pkl``) and the resume state
(``resume_<n>_steps.pkl``, which holds the demonstration replay). Before 2026-12-24 both
pickled every array of a :class:`~uavsb3.algorithms.recurrent.TrajectoryReplayBuffer` at full
capacity; today they hold each slot's filled part, compressed. This script trains a short
run (the recipe's 16 demonstration fields, a few pre-training steps, its one slot of RL) with
checkpoints, restores its last checkpoint, and writes that same state twice: once in the old
layout (the buffers' ``__getstate__`` replaced by the plain ``__dict__``, which is what pickle
stored before, and the resume state an uncompressed pickle) and once in today's; it prints
both sizes per file and their ratio and the seconds to write and read each, and writes them
with the command to ``--out`` (about 4 minutes on the 2-core machine)::

    python scripts/resume_size.py --out results/resume_size.md
"""

from __future__ import annotations

import argparse
import contextlib
import shlex
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import cloudpickle

from uavsb3.algorithms.drqn import DRQN
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text
from uavsb3.training import resume
from uavsb3.training.resume import latest_checkpoint, restore_checkpoint, save_checkpoint
from uavsb3.training.run import train

__all__ = ["main", "legacy_layout", "checkpoint_sizes"]

_HYPERPARAMS = Path(__file__).resolve().parents[1] / "hyperparams" / "drqn_recipe.yml"


@contextlib.contextmanager
def legacy_layout() -> Iterator[None]:
    """Write checkpoints as before 2026-12-24: every array of a replay at full capacity (the
    buffer's plain ``__dict__``, what pickle stored then), the resume state an uncompressed
    pickle, ``version`` 1."""
    packed, encode = TrajectoryReplayBuffer.__getstate__, resume._encode_resume
    version = resume.RESUME_VERSION
    TrajectoryReplayBuffer.__getstate__ = lambda self: dict(self.__dict__)
    resume._encode_resume = cloudpickle.dumps
    resume.RESUME_VERSION = 1
    try:
        yield
    finally:
        TrajectoryReplayBuffer.__getstate__ = packed
        resume._encode_resume = encode
        resume.RESUME_VERSION = version


def checkpoint_sizes(manifest_path: Path) -> dict[str, int]:
    """Bytes of each file of the checkpoint whose manifest is ``manifest_path``."""
    import json

    manifest = json.loads(manifest_path.read_text())
    return {k: (manifest_path.parent / v["name"]).stat().st_size
            for k, v in manifest["files"].items()}


def _mb(n: int) -> str:
    return f"{n / 1e6:.1f}"


def main(argv: list[str] | None = None) -> int:
    """Train the short run, write its last checkpoint in both layouts, print and write the
    sizes; the exit code."""
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--demo-fields", type=int, default=16,
                   help="EPG demonstration fields (16: the dqfd recipe's)")
    p.add_argument("--pretrain-steps", type=int, default=20)
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--seed", type=int, default=200000)
    p.add_argument("--out", type=Path, help="markdown file for the numbers and the command")
    args = p.parse_args(argv)
    config = ScenarioConfig.preset("paper-uniform", n_uavs=args.n_uavs)
    sets = {"warm_start.n_envs": args.demo_fields,
            "warm_start.pretrain_steps": args.pretrain_steps,
            "warm_start.eval_every": args.pretrain_steps, "warm_start.eval_seeds": [500]}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run = train("drqn", config, None, args.seed, hyperparams=_HYPERPARAMS,
                    hyperparams_entry="dqfd", warm_start="epg", sets=sets,
                    run_dir=Path(tmp) / "run", checkpoint_freq=1, eval_freq=0)
        print(f"trained {run} in {time.perf_counter() - t0:.0f} s", flush=True)
        manifest, path = latest_checkpoint(run / "checkpoints")
        model = restore_checkpoint(DRQN, manifest, path)
        capacity = model.replay_buffer.n_trajectories * model.replay_buffer.max_length
        filled = model.replay_buffer.n_transitions
        demo = model.demo_buffer.n_transitions
        t0 = time.perf_counter()
        with legacy_layout():
            old = checkpoint_sizes(save_checkpoint(model, Path(tmp) / "legacy"))
        t1 = time.perf_counter()
        new = checkpoint_sizes(save_checkpoint(model, Path(tmp) / "packed"))
        t2 = time.perf_counter()
        del model
        restore_checkpoint(DRQN, *latest_checkpoint(Path(tmp) / "legacy"))
        t3 = time.perf_counter()
        restore_checkpoint(DRQN, *latest_checkpoint(Path(tmp) / "packed"))
        t4 = time.perf_counter()
    lines = ["| file | before 2026-12-24 (MB) | today (MB) | today / before |",
             "|---|---:|---:|---:|"]
    for key in ("replay_buffer", "resume", "model"):
        lines.append(f"| {key} | {_mb(old[key])} | {_mb(new[key])} | "
                     f"{new[key] / old[key]:.4f} |")
    pickles_old = old["replay_buffer"] + old["resume"]
    pickles_new = new["replay_buffer"] + new["resume"]
    lines.append(f"| replay + resume pickles | {_mb(pickles_old)} | {_mb(pickles_new)} | "
                 f"{pickles_new / pickles_old:.4f} |")
    lines += ["", "| seconds, this machine, one after the other | before | today |",
              "|---|---:|---:|",
              f"| write the checkpoint | {t1 - t0:.1f} | {t2 - t1:.1f} |",
              f"| read it back (restore_checkpoint) | {t3 - t2:.1f} | {t4 - t3:.1f} |"]
    command = shlex.join(["python", "scripts/resume_size.py", *argv])
    text = "\n".join([
        "# Resume state of a DQfD run: before 2026-12-24 and today",
        "",
        "One checkpoint of one short run (`uavsb3/experiments/resume_size.py`) written in "
        "both layouts: the `dqfd` entry of `uavsb3/hyperparams/drqn_recipe.yml` (replay "
        f"capacity {capacity} transitions, {filled} of them filled after its one slot of "
        f"RL), EPG demonstrations on {args.demo_fields} fields ({demo} transitions, held in "
        f"the resume pickle), {args.pretrain_steps} pre-training steps, U = {args.n_uavs}.",
        "",
        *lines,
        "",
        "Command:",
        "",
        f"    {command}",
        ""])
    print(text)
    if args.out is not None:
        atomic_write_text(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Train one learner on one scenario; everything lands in a run folder.

``uavsb3-train`` (installed by ``pip install -e .``), or ``python scripts/train.py`` from a
checkout. Example (the paper's protocol for U = 12, k = 1: 100 episodes x 1000 slots x 12
UAVs)::

    uavsb3-train --algo a2c_lstm --preset paper-uniform --n-uavs 12 \\
        --charge-kj 1.0 --timesteps 1200000 --seed 0 --eval-seeds 5

``--set key=value`` overrides a hyperparameter (``--set gamma=0.95``,
``--set policy_kwargs.lstm_hidden_size=32``) or, with the ``scenario.`` prefix, a scenario
field (``--set scenario.horizon=200``). Values are parsed as YAML.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.training.cli import non_negative_int, positive_float, positive_int
from uavsb3.training.resume import resume_run
from uavsb3.training.run import TRAINABLE, parse_set, train


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--algo", choices=sorted(TRAINABLE),
                   help="the learner (required unless --resume)")
    p.add_argument("--resume", type=Path, metavar="RUN_DIR",
                   help="continue a killed run from its newest complete checkpoint, as its "
                        "config.yml recorded it (only --torch-threads, --no-progress and "
                        "--verbose may be given with it)")
    p.add_argument("--preset", default="paper-uniform", choices=sorted(PRESETS))
    p.add_argument("--scenario-yaml", type=Path, help="scenario YAML (replaces --preset's)")
    p.add_argument("--n-uavs", type=positive_int, help="U (default: the scenario's, 12)")
    p.add_argument("--charge-kj", type=positive_float, help="k_u in kJ/slot (default 1.0)")
    p.add_argument("--timesteps", type=positive_int,
                   help="UAV-steps (default: the hyperparameter file's n_timesteps)")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--n-envs", type=positive_int, help="physical envs (default: the file's)")
    p.add_argument("--hyperparams", type=Path,
                   help="hyperparameter YAML (default: uavsb3/hyperparams/<algo>.yml)")
    p.add_argument("--hyperparams-entry", metavar="NAME",
                   help="entry of the hyperparameter file instead of the preset's (e.g. "
                        "'paper': A2CLSTM's paper-protocol settings)")
    p.add_argument("--run-dir", type=Path, help="run folder (default: runs/<name>_<time>)")
    p.add_argument("--runs-root", type=Path, default=Path("runs"))
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--checkpoint-freq", type=positive_int,
                   help="timesteps between checkpoints (default: the entry's checkpoint_freq, "
                        "0 for none, else a tenth of the run)")
    p.add_argument("--eval-seeds", type=non_negative_int, default=0, metavar="N",
                   help="evaluate the final model, random and always-SERVE on seeds "
                        "10000..10000+N-1 into eval.yml")
    p.add_argument("--eval-freq", type=non_negative_int, metavar="TIMESTEPS",
                   help="timesteps between evaluations of the policy beside EPG, greedy, the "
                        "shipped DRQN and the bound (TensorBoard eval/*, best_model.zip; on "
                        "the --eval-seeds seeds, else 10000..10004); default: a tenth of the "
                        "run but at least one episode of every env apart; 0: off")
    p.add_argument("--policies", type=Path, default=Path("policies"),
                   help="folder of shipped policies (the DRQN reference of --eval-freq)")
    p.add_argument("--warm-start", choices=["greedy", "epg"],
                   help="clone this teacher into the policy by DAgger before RL "
                        "(uavsb3.training.warm_start; knobs: the entry's warm_start mapping or "
                        "--set warm_start.<field>=...)")
    p.add_argument("--critic-warmup", type=non_negative_int, default=0, metavar="TIMESTEPS",
                   help="after --warm-start: UAV-steps of RL with the actor frozen, so the "
                        "critic fits the clone's returns first")
    p.add_argument("--torch-threads", type=positive_int, default=1)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--verbose", type=int, default=0)
    return p


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), train or resume; the exit code."""
    argv = sys.argv[1:] if argv is None else argv
    p = parser()
    args = p.parse_args(argv)
    if args.resume is not None:
        return _resume(p, args)
    if args.algo is None:
        p.error("--algo: required (unless --resume RUN_DIR)")
    try:
        if args.scenario_yaml is not None:
            if not args.scenario_yaml.is_file():
                raise ValueError(f"--scenario-yaml: no such file {str(args.scenario_yaml)!r}")
            config = ScenarioConfig.from_yaml(args.scenario_yaml)
        else:
            config = ScenarioConfig.preset(args.preset)
        changes = {k: v for k, v in (("n_uavs", args.n_uavs), ("charge_kj", args.charge_kj))
                   if v is not None}
        if changes:
            config = config.replace(**changes)
        eval_freq = "auto" if args.eval_freq is None else args.eval_freq
        run = train(args.algo, config, args.timesteps, args.seed, n_envs=args.n_envs,
                    hyperparams=args.hyperparams, preset=args.preset, run_dir=args.run_dir,
                    runs_root=args.runs_root, checkpoint_freq=args.checkpoint_freq,
                    eval_seeds=list(range(10_000, 10_000 + args.eval_seeds)),
                    progress_bar=not args.no_progress, torch_threads=args.torch_threads,
                    verbose=args.verbose, sets=parse_set(args.sets),
                    argv=["scripts/train.py", *argv], eval_freq=eval_freq,
                    policies_dir=args.policies, warm_start=args.warm_start,
                    critic_warmup=args.critic_warmup,
                    hyperparams_entry=args.hyperparams_entry)
    except ValueError as err:
        print(f"{p.prog}: error: {err}", file=sys.stderr)
        return 2
    print(run)
    eval_file = run / "eval.yml"
    if eval_file.exists():
        print(eval_file.read_text())
    return 0


def _resume(p: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    allowed = {"resume", "torch_threads", "no_progress", "verbose"}
    given = sorted(k for k, v in vars(args).items()
                   if k not in allowed and v != p.get_default(k))
    if given:
        p.error(f"--resume: continues the run as its config.yml recorded it; drop "
                f"{', '.join('--' + k.replace('_', '-') for k in given)}")
    if not args.resume.is_dir():
        p.error(f"--resume: no such run folder {str(args.resume)!r}")
    try:
        run = resume_run(args.resume, progress_bar=not args.no_progress,
                         torch_threads=args.torch_threads, verbose=args.verbose)
    except ValueError as err:
        print(f"{p.prog}: error: {err}", file=sys.stderr)
        return 2
    print(run)
    return 0

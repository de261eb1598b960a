"""Checkpoints of a training run, and resuming a killed run from the last complete one.

A checkpoint is taken at a *round boundary*: at the start of a rollout (after the previous
round's gradient steps, before the next collection), once ``checkpoint_freq`` timesteps have
passed since the last one, and when training ends. Everything the next round reads is then
in the checkpoint, so a resumed run continues exactly where the killed one was:

``checkpoints/model_<n>_steps.zip``
    the model (SB3 format: policy, target, optimizer, step count, hyperparameters);
``checkpoints/replay_buffer_<n>_steps.pkl``
    the replay (``model.save_replay_buffer``; off-policy learners: A2CLSTM, DRQN);
``checkpoints/resume_<n>_steps.pkl``
    the RNG states (``random``, numpy's global, torch's), the training env with its
    simulator mid-episode (positions, batteries, generators), and the algorithm's runtime
    state that SB3's zip leaves out or that ``load`` rebuilds (last observation, episode
    starts, LSTM states, episode counters, private generators);
``checkpoints/checkpoint_<n>_steps.json``
    the manifest, written **last**: step count and the SHA-256 of each file above. A
    checkpoint without a manifest, or whose files do not match it, is incomplete (the run was
    killed while writing it) and is skipped; every file is written atomically
    (:mod:`uavsb3.core.io`), so the previous checkpoint is never damaged.

Size: a replay pickles as its filled part only, compressed
(:class:`~uavsb3.algorithms.recurrent.TrajectoryReplayBuffer`'s pickled layout; the DRQN's
demonstration replay travels in the resume pickle the same way), so a checkpoint costs what
the run has stored, not the capacity it reserved; the resume pickle is zlib-compressed too.
A short DQfD run's pickles (the recipe's 16 demonstration fields, its one slot of RL),
2407.4 MB in the layout before 2026-12-24, are 65.8 MB (``results/resume_size.md``,
``scripts/resume_size.py``). Checkpoints written before then
(``version`` 1: full arrays, an uncompressed pickle) still resume.

The pickles are the run's own files, read back only by :func:`resume` on the machine that
wrote them; a shared policy goes through :func:`uavsb3.load_policy`, which never unpickles.

Determinism: on CPU with the same torch thread count, a resumed run ends with the same
parameters as an uninterrupted run with the same seed (tested for A2CLSTM, DRQN and
RecurrentPPO). It does not hold for: wall-clock fields (``summary.yml``'s ``wall_s``, fps
logs), TensorBoard event files (a resumed run starts a new one), multi-threaded or GPU torch
kernels that are themselves nondeterministic, and a different torch/numpy build.

Evaluation: a run trained with ``eval_freq`` records it in ``config.yml`` (``eval``), and
:func:`resume_run` re-creates its :class:`~uavsb3.training.callbacks.BaselineEvalCallback`:
the next evaluation ``eval_freq`` after the checkpoint, ``best_model.zip`` replaced only by a
model better than ``best_model_eval.json``'s.
"""

from __future__ import annotations

import json
import pickle
import random
import re
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cloudpickle
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import (
    atomic_path,
    atomic_save_model,
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_yaml,
    file_sha256,
)
from uavsb3.core.io import atomic_save_model as atomic_save
from uavsb3.training.callbacks import BaselineEvalCallback, CoverageCallback

__all__ = ["ResumableCheckpointCallback", "latest_checkpoint", "checkpoint_files",
           "save_checkpoint", "restore_checkpoint", "resume_run", "RESUME_VERSION"]

#: 2 (2026-12-24): replays pickled as their filled part, compressed, and the resume pickle
#: compressed; 1: full arrays, an uncompressed pickle.
RESUME_VERSION = 2
#: Versions :func:`restore_checkpoint` reads (a replay pickle says its own layout).
_READS = (1, 2)
#: The first line of a version-2 resume pickle, whose zlib-compressed pickle follows (the
#: simulator's fields compress about five times).
_COMPRESSED = b"uavsb3 resume state, zlib\n"

# Attributes of the model that the zip + load() rebuild (or that must stay the loaded
# model's own): never taken from the resume pickle.
_NOT_RUNTIME = frozenset({
    "policy", "policy_target", "policy_class", "policy_kwargs", "replay_buffer",
    "rollout_buffer", "env", "_vec_normalize_env", "_logger", "_custom_logger", "device",
    "observation_space", "action_space", "lr_schedule", "critic_lr_schedule",
    "tensorboard_log", "verbose", "_actor_params", "_critic_params", "n_envs",
    "_episode_storage", "start_time", "learning_rate", "critic_learning_rate",
})


def _holds_torch_state(value: Any) -> bool:
    import torch as th

    if isinstance(value, (th.nn.Module, th.optim.Optimizer, th.nn.Parameter)):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_torch_state(v) or (isinstance(v, dict) and "params" in v)
                   for v in value)
    return False


def _runtime_state(model: Any) -> dict[str, Any]:
    out = {}
    for key, value in model.__dict__.items():
        if key in _NOT_RUNTIME or _holds_torch_state(value):
            continue
        if callable(value) and not isinstance(value, np.random.Generator):
            continue  # schedules and bound methods: rebuilt by load()
        out[key] = value
    return out


def _rng_state() -> dict[str, Any]:
    import torch as th

    return {"random": random.getstate(), "numpy": np.random.get_state(),
            "torch": th.get_rng_state()}


def _set_rng_state(state: dict[str, Any]) -> None:
    import torch as th

    random.setstate(state["random"])
    np.random.set_state(state["numpy"])
    th.set_rng_state(state["torch"])


def checkpoint_files(folder: Path, n: int, prefix: str = "model") -> dict[str, Path]:
    """Paths of the checkpoint at ``n`` timesteps in ``folder``."""
    return {"model": folder / f"{prefix}_{n}_steps.zip",
            "replay_buffer": folder / f"replay_buffer_{n}_steps.pkl",
            "resume": folder / f"resume_{n}_steps.pkl",
            "manifest": folder / f"checkpoint_{n}_steps.json"}


def _sha256(path: Path) -> str:

    return file_sha256(path)


def save_checkpoint(model: Any, folder: str | Path, prefix: str = "model") -> Path:
    """Write the checkpoint of ``model`` at its current step count; returns the manifest."""
    folder = Path(folder)
    n = int(model.num_timesteps)
    files = checkpoint_files(folder, n, prefix)
    written: dict[str, Path] = {}
    try:
        written["model"] = atomic_save_model(model, files["model"])
        if getattr(model, "replay_buffer", None) is not None and hasattr(model,
                                                                         "save_replay_buffer"):
            with atomic_path(files["replay_buffer"]) as tmp:
                model.save_replay_buffer(tmp)
            written["replay_buffer"] = files["replay_buffer"]
        state = {"version": RESUME_VERSION, "rng": _rng_state(), "env": model.env,
                 "runtime": _runtime_state(model)}
        written["resume"] = atomic_write_bytes(files["resume"], _encode_resume(state))
        manifest = {"version": RESUME_VERSION, "num_timesteps": n,
                    "files": {k: {"name": p.name, "sha256": _sha256(p)}
                              for k, p in written.items()}}
        return atomic_write_json(files["manifest"], manifest)
    except BaseException:
        # Each writer left its own file whole or absent and the older checkpoints are other
        # files; what this one had written goes too, so a full disk does not fill up further
        # with a checkpoint no manifest vouches for.
        for path in written.values():
            path.unlink(missing_ok=True)
        raise


_MANIFEST = re.compile(r"checkpoint_(\d+)_steps\.json$")


def _valid(manifest_path: Path) -> dict[str, Any] | None:
    try:
        manifest = json.loads(manifest_path.read_text())
        files = manifest["files"]
        for entry in files.values():
            path = manifest_path.parent / entry["name"]
            if not path.is_file() or _sha256(path) != entry["sha256"]:
                return None
        return manifest
    except (OSError, ValueError, KeyError, TypeError):
        return None


def latest_checkpoint(folder: str | Path) -> tuple[dict[str, Any], Path] | None:
    """The newest *complete* checkpoint in ``folder`` (manifest present and every file's
    hash matching) as ``(manifest, manifest path)``, or None."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    found = sorted(((int(m.group(1)), p) for p in folder.iterdir()
                    if (m := _MANIFEST.search(p.name))), reverse=True)
    for _, path in found:
        manifest = _valid(path)
        if manifest is not None:
            return manifest, path
    return None


def restore_checkpoint(algo_cls: type, manifest: dict[str, Any], manifest_path: Path,
                       device: str = "auto") -> Any:
    """Load the checkpoint's model, replay and runtime state; restore the RNG states.

    The returned model has its training env (``model.env``, mid-episode) and continues with
    ``model.learn(remaining, reset_num_timesteps=False)``.
    """
    folder = manifest_path.parent
    files = {k: folder / v["name"] for k, v in manifest["files"].items()}
    state = _unpickle(files["resume"], lambda: _read_resume(files["resume"]))
    if not isinstance(state, dict) or state.get("version") not in _READS:
        version = state.get("version") if isinstance(state, dict) else None
        raise ValueError(f"resume: {files['resume']} has version {version!r}, this uavsb3 "
                         f"reads {list(_READS)}: resume it with the uavsb3 that wrote it, "
                         f"or train the run again")
    env = state["env"]
    model = algo_cls.load(files["model"], env=env, device=device)
    if "replay_buffer" in files:
        _unpickle(files["replay_buffer"],
                  lambda: model.load_replay_buffer(files["replay_buffer"]))
    model.__dict__.update(state["runtime"])
    model.set_env(env, force_reset=False)
    _set_rng_state(state["rng"])
    return model


def _encode_resume(state: dict[str, Any]) -> bytes:
    """The bytes of a resume pickle: :data:`_COMPRESSED`, then the zlib-compressed pickle."""
    return _COMPRESSED + zlib.compress(cloudpickle.dumps(state), 6)


def _read_resume(path: Path) -> Any:
    """The state :func:`save_checkpoint` pickled to ``path``: zlib-compressed after the
    :data:`_COMPRESSED` line (version 2), or the bare pickle (version 1)."""
    data = path.read_bytes()
    if data.startswith(_COMPRESSED):
        data = zlib.decompress(data[len(_COMPRESSED):])
    return cloudpickle.loads(data)


def _unpickle(path: Path, load: Callable[[], Any]) -> Any:
    """``load()`` (which reads ``path``); a pickle this uavsb3 cannot rebuild (written by
    another version of uavsb3, torch or numpy, or not one of ours) raises a ValueError naming
    the file and what to do."""
    try:
        return load()
    except ValueError as err:  # ours: what does not fit, already said
        raise ValueError(f"resume: {path}: {err}") from err
    except (pickle.UnpicklingError, zlib.error, AttributeError, ImportError, EOFError,
            TypeError, KeyError, IndexError) as err:
        raise ValueError(f"resume: cannot read {path} ({type(err).__name__}: {err}); it was "
                         f"written by another version of uavsb3 or its libraries: resume it "
                         f"with the versions in the run's config.yml, or train the run "
                         f"again") from err


class ResumableCheckpointCallback(BaseCallback):
    """Checkpoint (see the module docstring) at the first round boundary after every
    ``save_freq`` timesteps, and when training ends.

    :param save_freq: timesteps between checkpoints.
    :param save_path: the checkpoint folder.
    :param name_prefix: prefix of the model zips (``<prefix>_<n>_steps.zip``).
    :param keep_last: keep the replay and resume files of this many newest checkpoints (a
        replay pickles to what it holds: a full one to its whole capacity, compressed); older
        checkpoints keep their model zip only.
    """

    def __init__(self, save_freq: int, save_path: str | Path, name_prefix: str = "model",
                 keep_last: int = 2, verbose: int = 0):
        super().__init__(verbose)
        if isinstance(save_freq, bool) or not isinstance(save_freq, int) or save_freq < 1:
            raise ValueError(f"save_freq: expected an integer >= 1, got {save_freq!r}")
        if isinstance(keep_last, bool) or not isinstance(keep_last, int) or keep_last < 1:
            raise ValueError(f"keep_last: expected an integer >= 1, got {keep_last!r}")
        self.keep_last = keep_last
        self.save_freq = save_freq
        self.save_path = Path(save_path)
        self.name_prefix = name_prefix
        self._next: int | None = None
        self._last_saved = -1

    def _init_callback(self) -> None:
        self.save_path.mkdir(parents=True, exist_ok=True)

    def _on_training_start(self) -> None:
        n = int(self.model.num_timesteps)
        self._next = (n // self.save_freq + 1) * self.save_freq

    def _save(self) -> None:
        n = int(self.model.num_timesteps)
        if n == self._last_saved:
            return
        path = save_checkpoint(self.model, self.save_path, self.name_prefix)
        self._last_saved = n
        self._prune()
        if self.verbose >= 2:
            print(f"Saving checkpoint to {path}")

    def _prune(self) -> None:
        found = sorted((int(m.group(1)) for p in self.save_path.iterdir()
                        if (m := _MANIFEST.search(p.name))), reverse=True)
        for n in found[self.keep_last:]:
            files = checkpoint_files(self.save_path, n, self.name_prefix)
            files["manifest"].unlink(missing_ok=True)  # first: the checkpoint is now partial
            files["replay_buffer"].unlink(missing_ok=True)
            files["resume"].unlink(missing_ok=True)

    def _on_rollout_start(self) -> None:
        if self._next is not None and self.model.num_timesteps >= self._next:
            self._save()
            n = int(self.model.num_timesteps)
            self._next = (n // self.save_freq + 1) * self.save_freq

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self._save()


def resume_run(run_dir: str | Path, progress_bar: bool = False, torch_threads: int | None = 1,
               verbose: int = 0) -> Path:
    """Continue the run in ``run_dir`` from its newest complete checkpoint to the step count
    its ``config.yml`` asks for; then write ``model.zip`` and ``summary.yml`` as
    :func:`uavsb3.training.run.train` does. A finished run is left as it is.

    :raises ValueError: no such run folder, no ``config.yml``, or no complete checkpoint.
    """
    import datetime as _dt
    import time

    import torch
    import yaml


    run = Path(run_dir)
    if not (run / "config.yml").is_file():
        raise ValueError(f"--resume: {str(run)!r} is not a run folder (no config.yml)")
    try:
        record = yaml.safe_load((run / "config.yml").read_text())
        algo, target = record["algo"], int(record["timesteps"])
        # A warm-started run's RL counts on from its critic warm-up (reset_num_timesteps=False).
        target += int((record.get("warm_start") or {}).get("critic_warmup", 0) or 0)
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as err:
        raise ValueError(f"--resume: {run / 'config.yml'} is not a training record ({err})"
                         ) from None
    if torch_threads is not None:
        torch.set_num_threads(int(torch_threads))
    found = latest_checkpoint(run / "checkpoints")
    if found is None and record.get("checkpoint_freq") == 0:
        raise ValueError(f"--resume: {str(run)!r} was trained with checkpoint_freq 0 (its "
                         "recipe writes no checkpoints): train it again")
    if found is None:
        raise ValueError(f"--resume: {str(run)!r} has no complete checkpoint under "
                         "checkpoints/ (a run killed before its first checkpoint restarts "
                         "from scratch: train it again)")
    manifest, path = found
    for stale in (run / "checkpoints").glob(".*.tmp*"):  # left by the kill (uavsb3.core.io names)
        stale.unlink(missing_ok=True)
    if (int(manifest["num_timesteps"]) >= target and (run / "model.zip").is_file()
            and (run / "summary.yml").is_file()):
        return run  # finished: nothing to do
    model = restore_checkpoint(algo_class(algo), manifest, path)
    model.tensorboard_log = str(run / "tb")
    if verbose:
        model.verbose = verbose
    done = int(model.num_timesteps)
    freq = int(record.get("checkpoint_freq") or max(target // 10, model.n_envs))

    # The run's logging and evaluation callbacks again (the evaluation reads nothing the
    # learner's state depends on, so the resumed parameters stay those of an unbroken run).
    callback = [ResumableCheckpointCallback(freq, run / "checkpoints"),
                CoverageCallback(n_uavs=int(record["scenario"]["n_uavs"]))]
    evaluation = _evaluation_callback(run, record, verbose)
    if evaluation is not None:
        callback.append(evaluation)
    t0 = time.perf_counter()
    if done < target:
        learn_kwargs = {}
        if "use_masking" in record.get("hyperparams", {}):
            learn_kwargs["use_masking"] = bool(record["hyperparams"]["use_masking"])
        model.learn(target - done, callback=callback, progress_bar=progress_bar,
                    tb_log_name=algo, reset_num_timesteps=False, **learn_kwargs)
    wall = time.perf_counter() - t0
    atomic_save(model, run / "model.zip")
    summary = {"wall_s": round(wall, 1), "num_timesteps": int(model.num_timesteps),
               "uav_steps_per_s": round((model.num_timesteps - done) / max(wall, 1e-9), 1),
               "n_updates": int(getattr(model, "_n_updates", 0)),
               "resumed_from": done,
               "finished": _dt.datetime.now().isoformat(timespec="seconds")}
    atomic_write_yaml(run / "summary.yml", summary)
    return run


def _evaluation_callback(run: Path, record: dict, verbose: int) -> BaseCallback | None:
    """The run's :class:`BaselineEvalCallback` from ``config.yml``'s ``eval`` (None: off, or
    a record from before uavsb3 wrote it), its best coverage read back from
    ``best_model_eval.json`` so that a resumed stretch replaces ``best_model.zip`` only
    with a better model."""
    spec = record.get("eval")
    if not spec:
        return None
    try:
        config = ScenarioConfig.from_dict(record["scenario"])
        callback = BaselineEvalCallback(
            config, seeds=[int(s) for s in spec["seeds"]], eval_freq=int(spec["eval_freq"]),
            best_model_dir=run, policies_dir=spec.get("policies_dir", "policies"),
            verbose=verbose)
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(f"--resume: {run / 'config.yml'}: eval is not an evaluation record "
                         f"({err})") from None
    best = run / "best_model_eval.json"
    if best.is_file():
        callback.best_coverage = float(json.loads(best.read_text())["coverage_ratio"])
    return callback

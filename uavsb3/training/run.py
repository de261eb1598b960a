"""Reusable pieces of the training CLI (``scripts/train.py``): hyperparameter files, run
folders, atomic saving, checkpoints, and :func:`train`.

A run folder holds ``config.yml`` (resolved scenario, hyperparameters, seed, versions),
TensorBoard logs under ``tb/``, periodic checkpoints under ``checkpoints/``, the final
``model.zip``, ``summary.yml`` (wall time, updates) and, when asked, ``eval.yml`` (coverage
of the model and of the random and always-SERVE baselines on the same evaluation seeds).
"""

from __future__ import annotations

import contextlib
import copy
import datetime as _dt
import inspect
import platform
import sys
import time
from collections.abc import Sequence
from importlib import metadata, resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import CheckpointCallback

from uavsb3.algorithms.drqn import DRQN
from uavsb3.algorithms.registry import TRAINABLE, algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_save_model, atomic_write_yaml
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.evaluation import evaluate
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.schedulers.base import SB3Scheduler
from uavsb3.schedulers.heuristics import AlwaysServeScheduler, RandomScheduler
from uavsb3.schedulers.policy import PolicyScheduler, is_recurrent
from uavsb3.training.callbacks import BaselineEvalCallback, CoverageCallback
from uavsb3.training.dqfd import (
    DemoSettings,
    MonitorCallback,
    demo_settings,
    pretrain_from_demonstrations,
)
from uavsb3.training.imitation import sync_target
from uavsb3.training.resume import ResumableCheckpointCallback
from uavsb3.training.warm_start import DaggerSettings, critic_only, dagger, dagger_settings

__all__ = ["TRAINABLE", "train", "load_hyperparams", "parse_set", "apply_sets", "build_model",
           "atomic_save", "AtomicCheckpointCallback", "evaluate_coverage", "run_dir_name"]

#: Keys of a hyperparameter entry that are not algorithm constructor arguments.
_RUN_KEYS = ("policy", "n_envs", "n_timesteps", "use_masking", "checkpoint_freq")
#: Constructor arguments that come from the run, never from a hyperparameter entry.
_NOT_FROM_HYPERPARAMS = {"seed": "the run's seed is train()'s seed, --seed",
                         "verbose": "train()'s verbose, --verbose",
                         "tensorboard_log": "TensorBoard logs go to the run folder's tb/"}
#: Run keys of an entry and the train() argument (CLI option) that overrides them.
_OVERRIDDEN = {"n_timesteps": ("timesteps", "--timesteps"), "n_envs": ("n_envs", "--n-envs"),
               "checkpoint_freq": ("checkpoint_freq", "--checkpoint-freq")}


def _check_algo(algo: str) -> str:
    algo_class(algo, among=TRAINABLE)
    return algo


def trainable_class(algo: str) -> type:
    """The class of a trainable algorithm (one of :data:`~uavsb3.algorithms.TRAINABLE`)."""
    return algo_class(algo, among=TRAINABLE)


# ---------------------------------------------------------------------- hyperparameters
def load_hyperparams(algo: str, preset: str | None = None,
                     path: str | Path | None = None, fallback: bool = True) -> dict[str, Any]:
    """The hyperparameters of ``algo`` for ``preset`` (RL-Zoo style YAML).

    :param algo: one of :data:`ALGOS`.
    :param preset: entry to read; falls back to ``default`` when the file has no such entry.
    :param path: a YAML file; default: the package's ``uavsb3/hyperparams/<algo>.yml``.
    :param fallback: False: a missing entry is an error instead of reading ``default``.
    """
    _check_algo(algo)
    if path is None:
        text = resources.files("uavsb3").joinpath("hyperparams", f"{algo}.yml").read_text()
        source = f"uavsb3/hyperparams/{algo}.yml"
    else:
        if not Path(path).is_file():
            raise ValueError(f"hyperparams: no such file {str(path)!r}")
        text, source = Path(path).read_text(), str(path)
    data = yaml.safe_load(text) or {}
    if not isinstance(data, dict):
        raise ValueError(f"hyperparams: {source} must map entry names to mappings")
    if not fallback and preset not in data:
        raise ValueError(f"hyperparams_entry: no entry {preset!r} in the {algo} hyperparameters "
                         f"(entries: {sorted(data)})")
    key = preset if preset in data else "default"
    if key not in data:
        raise ValueError(f"hyperparams: {source} has no entry {preset!r} and no 'default' "
                         f"(entries: {sorted(data)})")
    entry = data[key]
    if not isinstance(entry, dict):
        raise ValueError(f"hyperparams: entry {key!r} of {source} must be a mapping")
    return copy.deepcopy(entry)


def parse_set(items: Sequence[str]) -> dict[str, Any]:
    """``["gamma=0.95", "policy_kwargs.lstm_hidden_size=32"]`` -> ``{key: YAML value}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--set: expected key=value, got {item!r}")
        parsed = yaml.safe_load(value) if value.strip() else None
        if isinstance(parsed, str):
            # YAML 1.1 reads "1e-4" (no dot) as a string; a CLI user means the number.
            with contextlib.suppress(ValueError):
                parsed = float(parsed)
        out[key] = parsed
    return out


def apply_sets(hyperparams: dict[str, Any], scenario: dict[str, Any],
               sets: dict[str, Any]) -> None:
    """Apply ``--set`` values in place: ``scenario.<field>`` goes to the scenario, anything
    else to the hyperparameters (dots descend into mappings, e.g. ``policy_kwargs.x``)."""
    for key, value in sets.items():
        parts = key.split(".")
        target = hyperparams
        if parts[0] == "scenario":
            if len(parts) < 2:
                raise ValueError(f"--set: expected scenario.<field>=value, got {key!r}")
            target, parts = scenario, parts[1:]
        for part in parts[:-1]:
            node = target.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(f"--set: {key!r}: {part!r} is not a mapping")
            target = node
        target[parts[-1]] = value


def _to_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    return int(value)


def build_model(algo: str, venv: Any, hyperparams: dict[str, Any], seed: int | None = None,
                tensorboard_log: str | None = None, verbose: int = 0) -> Any:
    """Instantiate ``algo`` on ``venv`` from a hyperparameter entry (unknown keys: error).

    ``recurrent_ppo`` gets the :class:`~uavsb3.policies.DualEnergyCnnLstmPolicy` class when
    the entry names it (sb3-contrib's own aliases do not know it).
    """
    cls = trainable_class(algo)
    kwargs = {k: v for k, v in hyperparams.items() if k not in _RUN_KEYS}
    policy = hyperparams.get("policy", "DualEnergyCnnLstmPolicy")
    if algo == "recurrent_ppo" and policy == "DualEnergyCnnLstmPolicy":

        policy = DualEnergyCnnLstmPolicy
    allowed = set(inspect.signature(cls.__init__).parameters) - {"self", "policy", "env",
                                                                 "_init_setup_model"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(f"hyperparams: unknown {cls.__name__} argument(s) {unknown}; "
                         f"allowed: {sorted(allowed)}")
    for key, where in _NOT_FROM_HYPERPARAMS.items():
        if key in kwargs:  # the run's own argument is passed instead: this one would vanish
            raise ValueError(f"hyperparams: {key} is not read from the hyperparameters "
                             f"({where}); drop it from the entry / --set")
    return cls(policy, venv, seed=seed, tensorboard_log=tensorboard_log, verbose=verbose,
               **kwargs)


# ---------------------------------------------------------------------- saving
def atomic_save(model: Any, path: str | Path) -> Path:
    """``model.save`` through :func:`uavsb3.core.io.atomic_save_model` (temporary file in the same
    folder, fsync, ``os.replace``): a crash mid-save never destroys the last good file."""
    return atomic_save_model(model, path)


class AtomicCheckpointCallback(CheckpointCallback):
    """SB3's ``CheckpointCallback`` whose saves go through :func:`atomic_save`.

    ``save_freq`` counts calls of the callback, i.e. VecEnv steps (``n_envs`` timesteps each),
    as in SB3.
    """

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            path = atomic_save(self.model, self._checkpoint_path(extension="zip"))
            if self.verbose >= 2:
                print(f"Saving model checkpoint to {path}")
        return True


# ---------------------------------------------------------------------- evaluation
def evaluate_coverage(model: Any, config: ScenarioConfig, seeds: Sequence[int],
                      baselines: bool = True) -> dict[str, Any]:
    """Mean coverage (docs/obs.md §10, via :func:`uavsb3.evaluation.evaluate`) of ``model``
    (sampled and greedy actions) and, with ``baselines``, of uniformly random actions and
    always-SERVE, all on the same ``seeds``."""

    seeds = [int(s) for s in seeds]
    schedulers: dict[str, Any] = {
        "model_stochastic": SB3Scheduler(model, deterministic=False),
        "model_deterministic": SB3Scheduler(model, deterministic=True),
    }
    if baselines:
        schedulers["random"] = RandomScheduler(seed=0)
        schedulers["always_serve"] = AlwaysServeScheduler()
    out: dict[str, Any] = {"seeds": seeds}
    for name, scheduler in schedulers.items():
        result = evaluate(scheduler, config, seeds)
        cov = result.values("coverage_ratio")
        energy = result.values("residual_energy_ratio")
        out[name] = {"coverage_mean": float(np.mean(cov)),
                     "coverage_std": float(np.std(cov)),
                     "coverage": [float(c) for c in cov],
                     "residual_energy_mean": float(np.mean(energy))}
    return out


# ---------------------------------------------------------------------- runs
def run_dir_name(algo: str, preset: str, config: ScenarioConfig, seed: int) -> str:
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    return f"{algo}_{preset}_U{config.n_uavs}_k{config.charge_kj:g}_s{seed}_{stamp}"


def _versions() -> dict[str, str]:
    import gymnasium
    import sb3_contrib
    import stable_baselines3
    import torch


    versions = {"uavsb3": metadata.version("uavsb3"), "python": platform.python_version(),
                "torch": torch.__version__, "stable_baselines3": stable_baselines3.__version__,
                "sb3_contrib": sb3_contrib.__version__, "gymnasium": gymnasium.__version__,
                "numpy": np.__version__, "platform": platform.platform()}
    # str(): torch's version is a str subclass that YAML's safe dumper refuses.
    return {k: str(v) for k, v in versions.items()}


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, type):
        return f"{value.__module__}.{value.__qualname__}"
    return value


def train(algo: str, config: ScenarioConfig, timesteps: int | None, seed: int,
          n_envs: int | None = None, hyperparams: dict[str, Any] | str | Path | None = None,
          preset: str = "paper-uniform", run_dir: str | Path | None = None,
          runs_root: str | Path = "runs", checkpoint_freq: int | None = None,
          eval_seeds: Sequence[int] = (), progress_bar: bool = False,
          torch_threads: int | None = 1, verbose: int = 0,
          sets: dict[str, Any] | None = None, argv: Sequence[str] | None = None,
          eval_freq: int | str | None = None, policies_dir: str | Path = "policies",
          warm_start: str | None = None, warm_start_settings: dict[str, Any] | None = None,
          critic_warmup: int = 0, hyperparams_entry: str | None = None) -> Path:
    """Train ``algo`` on ``config`` and return the run folder.

    :param algo: ``a2c_lstm``, ``recurrent_ppo``, ``maskable_recurrent_ppo`` or ``drqn``.
    :param config: the scenario.
    :param timesteps: total timesteps (UAV-steps); None: the entry's ``n_timesteps``.
    :param seed: seed of the algorithm and of the training env (env e starts at ``seed + e``).
    :param n_envs: physical envs stepped together; None: the entry's ``n_envs`` (else 1).
    :param hyperparams: a mapping, a YAML file, or None for the package file of ``algo``.
    :param preset: preset name (hyperparameter entry and folder name).
    :param run_dir: the run folder; None: ``<runs_root>/<algo>_<preset>_U<n>_k<k>_s<seed>_<ts>``.
    :param runs_root: parent of default run folders.
    :param checkpoint_freq: timesteps between checkpoints; 0: none; None: the entry's
        ``checkpoint_freq``, else about 10 per run.
    :param eval_seeds: evaluate the final model and the baselines on these seeds (eval.yml).
    :param eval_freq: timesteps between the :class:`~uavsb3.training.callbacks.BaselineEvalCallback`
        evaluations (``eval/*`` in TensorBoard, ``best_model.zip`` in the run folder), on
        ``eval_seeds`` or, when none are given, seeds 10000-10004; ``"auto"``: a tenth of the
        run, but at least one episode of every env apart; None or 0: off. The
        :class:`~uavsb3.training.callbacks.CoverageCallback` (``uav/*`` per episode) always runs.
    :param policies_dir: where the evaluation callback looks for a shipped DRQN reference.
    :param progress_bar: show SB3's tqdm/rich progress bar.
    :param torch_threads: ``torch.set_num_threads`` (1 is fastest for these small batches,
        see results/bench_train.md); None leaves torch's default.
    :param verbose: verbosity of the algorithm.
    :param sets: ``--set`` overrides (see :func:`apply_sets`).
    :param argv: the command line, recorded in config.yml.
    :param warm_start: ``"greedy"`` or ``"epg"``: before RL, clone that teacher into the
        policy by DAgger (:func:`uavsb3.training.warm_start.dagger`; history in ``warm_start.yml``);
        None: train from scratch. The entry's ``warm_start`` mapping (DaggerSettings fields;
        DemoSettings for DRQN) and ``warm_start_settings`` (which wins) set its knobs.
    :param hyperparams_entry: the entry of the hyperparameter file to use instead of the
        preset's (e.g. ``"paper"`` for A2CLSTM's paper-protocol settings); it must exist.
    :param critic_warmup: UAV-steps of RL with every parameter the action distribution
        depends on frozen, after the warm start and before ``timesteps`` of fine-tuning, so
        the critic fits the clone's returns before the actor moves (0: off).

    A setting that would take no effect is refused (ValueError naming it and what would
    make it count) before anything is written: a warm_start mapping or setting, or
    ``critic_warmup``, without ``warm_start``; a DRQN's ``demo_*`` loss settings without
    demonstrations; a warm-start field the student would not read
    (:func:`~uavsb3.training.warm_start.dagger_settings`,
    :func:`~uavsb3.training.dqfd.demo_settings`); ``seed``, ``verbose`` or
    ``tensorboard_log`` in the hyperparameters (the run's own arguments are used); ``--set``
    of ``n_timesteps``, ``n_envs`` or ``checkpoint_freq`` beside a different
    ``timesteps``, ``n_envs`` or ``checkpoint_freq``; ``hyperparams_entry`` with a mapping;
    a ``policies_dir`` other than ``"policies"`` with the evaluation off.

    The hyperparameter entry may hold a ``scenario`` mapping of ScenarioConfig fields that
    the recipe trains with (e.g. ``rewards.energy_potential``, ``obs_own_action``); it is
    applied before ``sets``.
    """
    import torch


    _check_algo(algo)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")
    if isinstance(hyperparams, dict) and hyperparams_entry is not None:
        raise ValueError(f"hyperparams_entry: {hyperparams_entry!r} names an entry of a "
                         f"hyperparameter file, but hyperparams is a mapping (the entry "
                         f"itself); pass the file's path, or drop hyperparams_entry")
    if isinstance(hyperparams, dict):
        hp = copy.deepcopy(hyperparams)
    elif hyperparams_entry is not None:
        hp = load_hyperparams(algo, hyperparams_entry, hyperparams, fallback=False)
    else:
        hp = load_hyperparams(algo, preset, hyperparams)
    scenario = config.to_dict()
    recipe_scenario = hp.pop("scenario", None) or {}
    if recipe_scenario:
        apply_sets(hp, scenario, {f"scenario.{k}": v for k, v in _flatten(recipe_scenario)})
        config = ScenarioConfig.from_dict(scenario)
    if sets:
        apply_sets(hp, scenario, sets)
        config = ScenarioConfig.from_dict(scenario)
    given = sorted([k for k in (sets or {}) if k.split(".")[0] == "warm_start"]
                   + [f"warm_start.{k}" for k in (warm_start_settings or {})])
    if warm_start is None and given:
        # A warm_start setting is read only with a teacher: without one it would vanish.
        raise ValueError(f"{', '.join(given)}: set, but no warm start was asked for; pass "
                         f"warm_start='greedy' or 'epg' (--warm-start) or drop the setting")
    recipe_ws = hp.pop("warm_start", None) or {}
    if not isinstance(recipe_ws, dict):
        raise ValueError(f"warm_start: expected a mapping of warm-start settings in the "
                         f"hyperparameters, got {recipe_ws!r}")
    # A preset's entry may hold the DaggerSettings an optional --warm-start would use (its
    # defaults); an entry named for its warm start (--hyperparams-entry dqfd) or a mapping
    # given in code without one would silently train otherwise.
    chosen = isinstance(hyperparams, dict) or hyperparams_entry is not None
    if warm_start is None and recipe_ws and chosen:
        raise ValueError(f"{', '.join('warm_start.' + k for k in sorted(recipe_ws))}: the "
                         f"hyperparameters' warm_start mapping is read only with a warm "
                         f"start; pass warm_start='greedy' or 'epg' (--warm-start), or train "
                         f"from an entry without a warm_start mapping")
    _check_no_idle_settings(algo, hp, sets or {}, warm_start, critic_warmup,
                            {"timesteps": timesteps, "n_envs": n_envs,
                             "checkpoint_freq": checkpoint_freq})
    ws_settings = {**recipe_ws, **(warm_start_settings or {})}
    if warm_start is not None and "teacher" in ws_settings:
        # ``--set warm_start.teacher=...`` names the teacher (a DRQN's demonstrator may be a
        # shipped policy); the record, and so the card, must name the one that taught.
        warm_start = ws_settings.pop("teacher")
    if n_envs is None:
        n_envs = _to_int("n_envs", hp.get("n_envs", 1))
    hp["n_envs"] = n_envs = _to_int("n_envs", n_envs)
    if n_envs < 1:
        raise ValueError(f"n_envs: expected an integer >= 1, got {n_envs}")
    if timesteps is None:
        if "n_timesteps" not in hp:
            raise ValueError("timesteps: not given and the hyperparameters have no n_timesteps")
        timesteps = hp["n_timesteps"]
    hp["n_timesteps"] = timesteps = _to_int("timesteps", timesteps)
    if timesteps < 1:
        raise ValueError(f"timesteps: expected an integer >= 1, got {timesteps}")
    if torch_threads is not None:
        torch.set_num_threads(_to_int("torch_threads", torch_threads))

    run = Path(run_dir) if run_dir is not None else (
        Path(runs_root) / run_dir_name(algo, preset, config, int(seed)))
    if run.exists() and any(run.iterdir()):
        raise ValueError(f"run_dir: {str(run)!r} exists and is not empty")

    # Everything is validated (model built, callbacks set up) before the run folder is made,
    # so a bad argument leaves nothing on disk.
    venv = make_vec_env(config, n_envs=n_envs, seed=int(seed))
    model = build_model(algo, venv, hp, seed=int(seed), tensorboard_log=str(run / "tb"),
                        verbose=verbose)
    record = {
        "algo": algo, "preset": preset, "seed": int(seed), "timesteps": timesteps,
        "n_envs": n_envs, "num_envs": venv.num_envs, "torch_threads": torch.get_num_threads(),
        "command": list(argv) if argv is not None else sys.argv,
        "started": _dt.datetime.now().isoformat(timespec="seconds"),
        "scenario": config.to_dict(), "hyperparams": _plain(hp), "versions": _versions(),
        "warm_start": None if warm_start is None else {
            "teacher": warm_start, "settings": _plain(ws_settings),
            "critic_warmup": int(critic_warmup)},
    }

    if checkpoint_freq is None:
        checkpoint_freq = hp.get("checkpoint_freq")
    if checkpoint_freq is None:
        checkpoint_freq = max(timesteps // 10, venv.num_envs)
    checkpoint_freq = _to_int("checkpoint_freq", checkpoint_freq)
    if checkpoint_freq < 0:
        raise ValueError(f"checkpoint_freq: expected an integer >= 0 (0: no checkpoints), "
                         f"got {checkpoint_freq}")
    record["checkpoint_freq"] = checkpoint_freq
    if eval_freq == "auto":
        eval_freq = max(timesteps // 10, config.horizon * venv.num_envs)
    if eval_freq:
        eval_freq = _to_int("eval_freq", eval_freq)
        if eval_freq < 1:
            raise ValueError(f"eval_freq: expected an integer >= 0, got {eval_freq}")
    if not eval_freq and str(policies_dir) != "policies":
        raise ValueError(f"policies_dir: {str(policies_dir)!r} is read only by the evaluation "
                         f"callback, and eval_freq is {eval_freq!r} (off); set eval_freq "
                         f"(--eval-freq), or drop policies_dir (--policies)")
    eval_on = list(eval_seeds) or list(range(10_000, 10_005))
    # What --resume needs to re-create the evaluation callback.
    record["eval"] = ({"eval_freq": int(eval_freq), "seeds": eval_on,
                       "policies_dir": str(policies_dir)} if eval_freq else None)
    # Resumable checkpoints (model, replay, RNG and env state) at round boundaries:
    # scripts/train.py --resume RUN_DIR continues from the newest complete one.
    # A recipe whose learn() is a formality (DQfD's one slot) sets 0: its replay pickles
    # would cost gigabytes for a resume nobody needs.
    checkpoints = (ResumableCheckpointCallback(checkpoint_freq, run / "checkpoints",
                                               name_prefix="model")
                   if checkpoint_freq else None)
    # The warm start's settings, checked before anything is written.
    demo = dagger_knobs = None
    if warm_start is not None and algo == "drqn":
        if int(critic_warmup) > 0:
            raise ValueError("critic_warmup: an actor-critic option; DRQN has no critic to "
                             "warm up")
        demo = demo_settings({"teacher": warm_start, **ws_settings})
    elif warm_start is not None:
        dagger_knobs = dagger_settings(ws_settings, recurrent=is_recurrent(model.policy))
    learn_kwargs: dict[str, Any] = {}
    if "use_masking" in hp:  # a learn() argument (MaskableRecurrentPPO, MaskablePPO style)
        if "use_masking" not in inspect.signature(model.learn).parameters:
            raise ValueError(f"hyperparams: use_masking is not an argument of "
                             f"{type(model).__name__}.learn")
        learn_kwargs["use_masking"] = bool(hp["use_masking"])
    run.mkdir(parents=True, exist_ok=True)
    atomic_write_yaml(run / "config.yml", record)

    callbacks: list[Any] = [c for c in (checkpoints, CoverageCallback(n_uavs=config.n_uavs))
                            if c is not None]
    if eval_freq:
        callbacks.append(BaselineEvalCallback(
            config, seeds=eval_on, eval_freq=eval_freq, best_model_dir=run,
            policies_dir=policies_dir, verbose=verbose))
    t0 = time.perf_counter()
    reset = True
    dqfd_record = None
    if demo is not None:
        dqfd_record = _dqfd_warm_start(model, config, demo, run, callbacks)
    elif dagger_knobs is not None:
        _warm_start(model, config, warm_start, dagger_knobs, ws_settings, run, critic_warmup,
                    learn_kwargs, eval_seeds=eval_on)
        reset = False
    model.learn(timesteps, callback=callbacks, progress_bar=progress_bar,
                tb_log_name=algo, reset_num_timesteps=reset, **learn_kwargs)
    if dqfd_record is not None:
        dqfd_record["learn_timesteps"] = int(timesteps)
        rl_updates = int(model._n_updates) - dqfd_record["pretrain_updates"]
        dqfd_record["learn_updates"] = rl_updates
        if rl_updates > 0:
            dqfd_record["description"] = (
                dqfd_record["description"][:-1] + f"; then {timesteps} UAV-steps of RL, "
                f"{rl_updates} gradient steps with {model.demo_fraction:g} of each batch from "
                f"the demonstrations)")
        dqfd_record["wall_s"] = round(time.perf_counter() - t0, 1)
        atomic_write_yaml(run / "warm_start.yml", dqfd_record)
    wall = time.perf_counter() - t0
    atomic_save(model, run / "model.zip")
    summary = {"wall_s": round(wall, 1), "num_timesteps": int(model.num_timesteps),
               "uav_steps_per_s": round(model.num_timesteps / wall, 1),
               "n_updates": int(getattr(model, "_n_updates", 0)),
               "finished": _dt.datetime.now().isoformat(timespec="seconds")}
    atomic_write_yaml(run / "summary.yml", summary)
    if eval_seeds:
        results = evaluate_coverage(model, config, eval_seeds)
        atomic_write_yaml(run / "eval.yml", results)
    venv.close()
    return run


def _check_no_idle_settings(algo: str, hp: dict[str, Any], sets: dict[str, Any],
                            warm_start: str | None, critic_warmup: Any,
                            arguments: dict[str, Any]) -> None:
    """Refuse a setting that would take no effect, naming it and what would make it count:
    ``critic_warmup`` without a warm start, a DRQN's DQfD loss settings without
    demonstrations, and a ``--set`` of a run key whose train() argument is given too."""
    if warm_start is None and critic_warmup:
        raise ValueError(f"critic_warmup: {critic_warmup!r} UAV-steps of critic warm-up run "
                         f"only after a warm start; pass warm_start='greedy' or 'epg' "
                         f"(--warm-start), or drop critic_warmup")
    if algo == "drqn" and warm_start is None:
        demo = [k for k in DRQN.demo_params if k in hp]
        if demo:
            raise ValueError(f"{', '.join(demo)}: DQfD's loss settings are read only with "
                             f"demonstrations; pass warm_start='epg' or 'greedy' "
                             f"(--warm-start), or drop them")
    for key, (arg, option) in _OVERRIDDEN.items():
        value = arguments[arg]
        if key in sets and value is not None and sets[key] != value:
            raise ValueError(f"{key}: --set {key}={sets[key]!r} would take no effect beside "
                             f"{arg}={value!r} ({option}), which wins; give one of them")


def _flatten(mapping: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``{"rewards": {"fly": 0}}`` -> ``[("rewards.fly", 0)]``."""
    out: list[tuple[str, Any]] = []
    for key, value in mapping.items():
        if isinstance(value, dict):
            out += _flatten(value, f"{prefix}{key}.")
        else:
            out.append((f"{prefix}{key}", value))
    return out


def _dqfd_warm_start(model: Any, config: ScenarioConfig, demo: DemoSettings, run: Path,
                     callbacks: list[Any]) -> dict[str, Any]:
    """DRQN from demonstrations (DQfD, Hester et al. 2018): the teacher's episodes into the
    model's demonstration replay, pre-training on them (:mod:`uavsb3.training.dqfd`), then
    the run's ``learn`` mixes them into its batches; with ``finetune_eval_freq`` a
    :class:`~uavsb3.training.dqfd.MonitorCallback` measures the greedy policy during
    ``learn`` (its best model: ``best_monitor_model.zip``). Returns the record that goes to
    ``run/warm_start.yml`` (written now and again after ``learn``)."""
    lines: list[str] = []

    def log(line: str) -> None:
        lines.append(line)
        print(line, flush=True)

    record = pretrain_from_demonstrations(model, config, demo, log=log)
    record["description"] = dqfd_description(demo, record, model.demo_margin)
    record["pretrain_updates"] = int(model._n_updates)
    record["log"] = lines
    if demo.finetune_eval_freq:
        callbacks.append(MonitorCallback(config, demo.eval_seeds, demo.finetune_eval_freq,
                                         record["curve"], best_path=run / "best_monitor_model.zip",
                                         log=log))
    atomic_write_yaml(run / "warm_start.yml", record)
    return record


def dqfd_description(demo: DemoSettings, record: dict[str, Any], margin: float) -> str:
    """The card's sentence on a DQfD pre-training (``record``: what
    :func:`~uavsb3.training.dqfd.pretrain_from_demonstrations` returned). With DAgger rounds
    the kept weights may come from any round, so the rounds' own sentence says which."""
    dagger = record.get("dagger")
    if dagger and dagger.get("description"):
        return f"{dagger['description']} (margin {margin:g})"
    return (f"DQfD from {demo.teacher} demonstrations ({demo.n_envs} fields, seeds "
            f"{record['demo_fields']}; the weights after {record['kept_gradient_steps']} of "
            f"{demo.pretrain_steps} pre-training gradient steps, best on seeds "
            f"{record['monitor_seeds']}; margin {margin:g})")


def _warm_start(model: Any, config: ScenarioConfig, teacher: str, knobs: DaggerSettings,
                settings: dict[str, Any], run: Path, critic_warmup: int,
                learn_kwargs: dict[str, Any], eval_seeds: Sequence[int]) -> None:
    """DAgger from ``teacher`` into ``model.policy`` (the clone's coverage on ``eval_seeds``
    after every round, sampled actions), then ``critic_warmup`` UAV-steps of RL with the
    actor frozen; the history goes to ``run/warm_start.yml``."""

    def clone_coverage(policy: Any) -> float:
        result = evaluate(PolicyScheduler(policy, deterministic=False), config, eval_seeds)
        return float(np.mean(result.values("coverage_ratio")))

    lines: list[str] = []
    t0 = time.perf_counter()
    history = dagger(model.policy, config, teacher, knobs,
                     evaluate_fn=clone_coverage, log=lines.append)
    sync_target(model)  # A2CLSTM's target critic starts from the clone too
    record: dict[str, Any] = {"teacher": teacher, "settings": _plain(settings),
                              "eval_seeds": list(eval_seeds),
                              "rounds": _plain(history),
                              "dagger_wall_s": round(time.perf_counter() - t0, 1)}
    critic_warmup = _to_int("critic_warmup", critic_warmup)
    if critic_warmup > 0:
        t1 = time.perf_counter()
        with critic_only(model.policy):
            model.learn(critic_warmup, tb_log_name="critic_warmup", **learn_kwargs)
        record["critic_warmup"] = {"timesteps": critic_warmup,
                                   "wall_s": round(time.perf_counter() - t1, 1)}
    record["log"] = lines
    atomic_write_yaml(run / "warm_start.yml", record)

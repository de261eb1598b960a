"""Training callbacks for any SB3 / sb3-contrib algorithm on the UAV envs.

:class:`CoverageCallback`
    one TensorBoard point per finished episode of each physical env, read from the episode
    metrics the env puts in the final step's infos (the same ``UAVSim.episode_metrics`` that
    :func:`uavsb3.evaluate` reads):

    =========================== =================================================================
    tag                         meaning (docs/obs.md §10)
    =========================== =================================================================
    ``uav/coverage_ratio``      Σ_t Σ_a z_a^t / (T Σ_a d_a) of the episode
    ``uav/residual_energy_ratio`` mean over slots and UAVs of b_u^t / b_max
    ``uav/share_serve``         share of UAV-slots whose action was SERVE
    ``uav/share_fly``           … FLY (any of the 8 directions)
    ``uav/share_charge``        … CHARGE
    ``uav/share_rest``          … REST
    ``uav/charge_failures``     CHARGE attempts that failed (no station, no free slot, full)
    ``uav/off_grid``            FLY attempts off the grid
    ``uav/no_energy``           SERVE / FLY attempts without the energy for them
    =========================== =================================================================

:class:`BaselineEvalCallback`
    every ``eval_freq`` timesteps, evaluates the current policy through
    :func:`uavsb3.evaluate` on a fixed seed list and logs ``eval/coverage_ratio`` and
    ``eval/residual_energy_ratio`` beside reference values computed once, on the same seeds,
    when training starts: ``eval/epg_coverage_ratio``, ``eval/greedy_coverage_ratio``,
    ``eval/drqn_coverage_ratio`` (the shipped DRQN policy in ``policies/`` that fits the
    scenario; omitted, with one warning, when there is none) and ``eval/upper_bound`` (the
    mean certified bound, :func:`uavsb3.coverage_upper_bound`, of the seeds' fields). The
    best model so far is saved atomically (temporary file in the same folder, then
    ``os.replace``) to ``<best_model_dir>/best_model.zip`` with its evaluation in
    ``best_model_eval.json``.

Both work with ``RecurrentPPO``, ``MaskablePPO``, ``PPO``, ``A2CLSTM`` and ``DRQN``: they only
read ``self.locals["infos"]``/``["dones"]`` and call ``model.predict`` through
:class:`~uavsb3.schedulers.SB3Scheduler`.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import TensorBoardOutputFormat

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_save_model as atomic_save
from uavsb3.core.io import atomic_write_text
from uavsb3.evaluation import evaluate, parse_seeds
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.schedulers import AlwaysServeScheduler, make_scheduler
from uavsb3.schedulers.base import SB3Scheduler
from uavsb3.schedulers.card import find_policy, load_shipped

__all__ = ["CoverageCallback", "BaselineEvalCallback", "EPISODE_TAGS", "n_uavs_of"]

#: ``tag -> key of UAVSim.episode_metrics`` logged by :class:`CoverageCallback`.
EPISODE_TAGS: dict[str, str] = {
    "uav/coverage_ratio": "coverage_ratio",
    "uav/residual_energy_ratio": "residual_energy_ratio",
    "uav/share_serve": "share_serve",
    "uav/share_fly": "share_fly",
    "uav/share_charge": "share_charge",
    "uav/share_rest": "share_rest",
    "uav/charge_failures": "charge_fail_count",
    "uav/off_grid": "off_grid_count",
    "uav/no_energy": "no_energy_count",
}


def n_uavs_of(venv: Any) -> int | None:
    """U of a (possibly wrapped) UAV VecEnv, or None when it cannot be told.

    Looks for ``n_uavs`` or ``config.n_uavs`` on the env and on every ``.venv`` below it, and
    into SuperSuit's concatenated PettingZoo envs.
    """
    seen = 0
    while venv is not None and seen < 16:
        for obj in (venv, getattr(venv, "config", None)):
            n = getattr(obj, "n_uavs", None)
            if isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 1:
                return int(n)
        subs = getattr(venv, "vec_envs", None)
        if subs:
            par = getattr(subs[0], "par_env", None)
            cfg = getattr(getattr(par, "unwrapped", par), "config", None)
            if cfg is not None and getattr(cfg, "n_uavs", None):
                return int(cfg.n_uavs)
        venv = getattr(venv, "venv", None)
        seen += 1
    return None


def _tb_writers(logger: Any) -> list[Any]:
    return [fmt.writer for fmt in getattr(logger, "output_formats", [])
            if isinstance(fmt, TensorBoardOutputFormat)]


class CoverageCallback(BaseCallback):
    """Log the metrics (docs/obs.md §10) of every finished episode (tags: :data:`EPISODE_TAGS`).

    Sub-env ``i`` of the VecEnv is UAV ``i % U`` of physical env ``i // U`` (the layout of
    :func:`uavsb3.make_vec_env`); every UAV of an env carries the same episode metrics, so
    each physical env's episode is logged once. In TensorBoard each episode is one point at
    the timestep its episode ended; the other SB3 outputs (stdout, CSV) get the mean over the
    episodes since their last dump.

    :param n_uavs: U; None reads it from the training env (:func:`n_uavs_of`).
    :param verbose: 1 prints one line per finished episode.
    :ivar episodes: one ``{"timestep", "env", **metrics}`` dict per logged episode.
    """

    def __init__(self, n_uavs: int | None = None, verbose: int = 0):
        super().__init__(verbose)
        if n_uavs is not None and (isinstance(n_uavs, bool) or not isinstance(
                n_uavs, (int, np.integer)) or n_uavs < 1):
            raise ValueError(f"n_uavs: expected None or an integer >= 1, got {n_uavs!r}")
        self._n_uavs_arg = n_uavs
        self.n_uavs: int = 1
        self.episodes: list[dict[str, Any]] = []

    def _init_callback(self) -> None:
        n = self._n_uavs_arg if self._n_uavs_arg is not None else n_uavs_of(self.training_env)
        if n is None:
            raise ValueError("n_uavs: cannot read U from the training env; pass "
                             "CoverageCallback(n_uavs=U)")
        self.n_uavs = int(n)
        if self.training_env.num_envs % self.n_uavs:
            raise ValueError(f"n_uavs: the training env has {self.training_env.num_envs} "
                             f"sub-envs, not a multiple of U = {self.n_uavs}")

    def _on_step(self) -> bool:
        infos = self.locals.get("infos")
        dones = self.locals.get("dones")
        if infos is None or dones is None:
            return True
        logged: set[int] = set()
        writers = _tb_writers(self.logger)
        for i in np.flatnonzero(np.asarray(dones)):
            env = int(i) // self.n_uavs
            info = infos[int(i)]
            if env in logged or "coverage_ratio" not in info:
                continue
            logged.add(env)
            values = {tag: float(info[key]) for tag, key in EPISODE_TAGS.items() if key in info}
            for tag, value in values.items():
                for writer in writers:
                    writer.add_scalar(tag, value, self.num_timesteps)
                self.logger.record_mean(tag, value, exclude="tensorboard")
            self.episodes.append({"timestep": int(self.num_timesteps), "env": env,
                                  **{EPISODE_TAGS[t]: v for t, v in values.items()}})
            if self.verbose >= 1:
                print(f"episode end (env {env}, t={self.num_timesteps}): coverage "
                      f"{values.get('uav/coverage_ratio', float('nan')):.4f}, residual energy "
                      f"{values.get('uav/residual_energy_ratio', float('nan')):.4f}")
        for writer in writers if logged else ():
            writer.flush()
        return True


def _atomic_json(path: Path, data: Any) -> None:

    atomic_write_text(path, json.dumps(data, indent=2))


class BaselineEvalCallback(BaseCallback):
    """Evaluate the policy on fixed seeds every ``eval_freq`` timesteps beside the baselines.

    Every number goes through :func:`uavsb3.evaluate` on ``seeds`` (one env per seed, so every
    method sees the same fields). References are computed once, at training start, and logged
    with every evaluation so that they draw as flat lines beside ``eval/coverage_ratio``.

    :param config: the evaluation scenario (usually the training one).
    :param seeds: evaluation seeds (``"0-4"``, a list, an int).
    :param eval_freq: timesteps (UAV-steps) between evaluations; the first runs once
        ``eval_freq`` timesteps have passed, and one more runs when training ends.
    :param best_model_dir: folder of ``best_model.zip``; None: the logger's folder (the
        TensorBoard run), or no saving when there is none.
    :param references: which references to compute, any of ``"epg"``, ``"greedy"``,
        ``"drqn"``, ``"bound"``.
    :param drqn_policy: path of a DRQN ``.zip`` with its card; None: look in
        ``policies_dir`` for a shipped DRQN policy that fits ``config``.
    :param policies_dir: folder of shipped policies (``<name>.zip`` + ``<name>.json``).
    :param deterministic: greedy (True) or sampled actions of the evaluated policy.
    :param bound_time_limit: seconds per HiGHS solve of the bound. The default 2 s keeps
        the start quick (a proven clustered bound at U = 12 takes minutes); the value stays
        certified, a stopped solve only loosens it a little. None: proven exact.
    :param verbose: 1 prints the evaluations and the references.
    :ivar references_values: ``{tag: value}`` of the references.
    :ivar evaluations: one ``{"timestep", "coverage_ratio", "residual_energy_ratio"}`` dict
        per evaluation.
    :ivar best_coverage: best mean coverage so far (-inf before the first evaluation).
    """

    REFERENCES = ("epg", "greedy", "drqn", "bound")

    def __init__(self, config: ScenarioConfig, seeds: int | str | Sequence[int] = "0-4",
                 eval_freq: int = 50_000, best_model_dir: str | Path | None = None,
                 references: Sequence[str] = REFERENCES, drqn_policy: str | Path | None = None,
                 policies_dir: str | Path = "policies", deterministic: bool = True,
                 bound_time_limit: float | None = 2.0, verbose: int = 0):

        super().__init__(verbose)
        if not isinstance(config, ScenarioConfig):
            raise ValueError(f"config: expected a ScenarioConfig, got {type(config).__name__}")
        if isinstance(eval_freq, bool) or not isinstance(eval_freq, (int, np.integer)) \
                or eval_freq < 1:
            raise ValueError(f"eval_freq: expected an integer >= 1, got {eval_freq!r}")
        unknown = sorted(set(references) - set(self.REFERENCES))
        if unknown:
            raise ValueError(f"references: unknown {unknown}; expected any of "
                             f"{list(self.REFERENCES)}")
        self.config = config
        self.seeds = parse_seeds(seeds)
        if not self.seeds:
            raise ValueError("seeds: expected at least one seed")
        self.eval_freq = int(eval_freq)
        self.best_model_dir = None if best_model_dir is None else Path(best_model_dir)
        self.reference_names = tuple(references)
        self.drqn_policy = None if drqn_policy is None else Path(drqn_policy)
        self.policies_dir = Path(policies_dir)
        self.deterministic = bool(deterministic)
        self.bound_time_limit = bound_time_limit
        self.references_values: dict[str, float] = {}
        self.reference_notes: dict[str, str] = {}
        self.evaluations: list[dict[str, Any]] = []
        self.best_coverage = -np.inf
        self._last_eval = 0

    # ------------------------------------------------------------------ references
    def _on_training_start(self) -> None:
        self._last_eval = self.num_timesteps
        self.references_values, self.reference_notes = compute_references(
            self.config, self.seeds, self.reference_names, drqn_policy=self.drqn_policy,
            policies_dir=self.policies_dir, bound_time_limit=self.bound_time_limit)
        for name, note in self.reference_notes.items():
            # Once per training: the reference is left out, and why.
            warnings.warn(f"BaselineEvalCallback: the {name} reference is omitted: {note}",
                          stacklevel=2)
        if self.verbose >= 1:
            print("BaselineEvalCallback references:",
                  ", ".join(f"{k} {v:.4f}" for k, v in self.references_values.items()))
        if self.best_model_dir is None and self.logger is not None and self.logger.dir:
            self.best_model_dir = Path(self.logger.dir)

    # ------------------------------------------------------------------ evaluation
    def _on_step(self) -> bool:
        if self.num_timesteps - self._last_eval >= self.eval_freq:
            self._evaluate()
        return True

    def _on_training_end(self) -> None:
        if not self.evaluations or self.evaluations[-1]["timestep"] != self.num_timesteps:
            self._evaluate()

    def _evaluate(self) -> None:

        self._last_eval = self.num_timesteps
        result = evaluate(SB3Scheduler(self.model, deterministic=self.deterministic),
                          self.config, self.seeds)
        cov = float(np.mean(result.values("coverage_ratio")))
        energy = float(np.mean(result.values("residual_energy_ratio")))
        record = {"timestep": int(self.num_timesteps), "coverage_ratio": cov,
                  "residual_energy_ratio": energy,
                  "coverage_per_seed": [float(x) for x in result.values("coverage_ratio")]}
        self.evaluations.append(record)
        self.logger.record("eval/coverage_ratio", cov)
        self.logger.record("eval/residual_energy_ratio", energy)
        for tag, value in self.references_values.items():
            self.logger.record(tag, value)
        improved = cov > self.best_coverage
        if improved:
            self.best_coverage = cov
            self._save_best(record)
        self.logger.record("eval/best_coverage_ratio", self.best_coverage)
        self.logger.dump(self.num_timesteps)
        if self.verbose >= 1:
            print(f"eval at {self.num_timesteps}: coverage {cov:.4f} (best "
                  f"{self.best_coverage:.4f}), residual energy {energy:.4f}")

    def _save_best(self, record: dict[str, Any]) -> None:
        if self.best_model_dir is None:
            return

        self.best_model_dir.mkdir(parents=True, exist_ok=True)
        atomic_save(self.model, self.best_model_dir / "best_model.zip")
        _atomic_json(self.best_model_dir / "best_model_eval.json",
                     {**record, "seeds": self.seeds, "references": self.references_values,
                      "deterministic": self.deterministic})


def compute_references(config: ScenarioConfig, seeds: Sequence[int],
                       names: Sequence[str] = BaselineEvalCallback.REFERENCES, *,
                       drqn_policy: str | Path | None = None,
                       policies_dir: str | Path = "policies",
                       bound_time_limit: float | None = None
                       ) -> tuple[dict[str, float], dict[str, str]]:
    """Mean coverage of the reference methods on ``seeds`` (all through ``evaluate``).

    :return: ``({tag: value}, {name: why it was left out})``; tags are
        ``eval/epg_coverage_ratio``, ``eval/greedy_coverage_ratio``,
        ``eval/drqn_coverage_ratio`` and ``eval/upper_bound``.
    """

    values: dict[str, float] = {}
    notes: dict[str, str] = {}
    first = None
    for name in ("epg", "greedy"):
        if name in names:
            result = evaluate(make_scheduler(name), config, seeds)
            first = first or result
            values[f"eval/{name}_coverage_ratio"] = float(np.mean(result.values(
                "coverage_ratio")))
    if "drqn" in names:
        try:
            path = (Path(drqn_policy) if drqn_policy is not None
                    else find_policy("drqn", config, policies_dir))
            if path is None:
                notes["drqn"] = (f"no shipped DRQN policy in {str(policies_dir)!r} fits this "
                                 f"scenario (demand {config.demand!r}, "
                                 f"k = {config.charge_kj:g})")
            else:
                result = evaluate(load_shipped(path, config), config, seeds)
                values["eval/drqn_coverage_ratio"] = float(np.mean(result.values(
                    "coverage_ratio")))
        except ValueError as err:
            notes["drqn"] = str(err)
    if "bound" in names:
        if first is None:

            first = evaluate(AlwaysServeScheduler(), config, seeds)
        values["eval/upper_bound"] = float(np.mean([
            coverage_upper_bound(config, state=r.initial_state,
                                 time_limit=bound_time_limit).value for r in first.records]))
    return values, notes

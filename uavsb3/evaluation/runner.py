"""One evaluation path for every method (docs/obs.md §10 and §13).

:func:`evaluate` steps the batched simulator :class:`~uavsb3.core.sim.UAVSim` directly, one
env per seed, and reads every number from :meth:`UAVSim.episode_metrics` — nothing else in
the project computes coverage. Env ``e`` is reset with ``seeds[e]``; since the simulator
draws the whole field (stations, slots, demand clusters, initial cells and batteries, the
turn-order key) from that env's own generator at reset and never during a step, the same
seeds give every method exactly the same fields, whatever it does and however the envs
are batched.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv
from uavsb3.core.sim import UAVSim
from uavsb3.schedulers.base import Scheduler, observed_config

__all__ = ["evaluate", "EvaluationResult", "EpisodeRecord", "mean_ci", "METRICS",
           "paired_columns_vs_epg", "parse_seeds"]

#: The per-episode metrics of docs/obs.md §10, in table order (keys of ``episode_metrics``).
METRICS = ("coverage_ratio", "residual_energy_ratio", "share_rest", "share_serve",
           "share_charge", "share_fly", "no_energy_count", "off_grid_count",
           "charge_fail_count")


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> tuple[float, float, float]:
    """Mean and two-sided Student-t confidence interval ``(mean, low, high)``.

    With one value the interval is undefined and returned as ``(x, nan, nan)``; with zero
    spread it collapses to the mean.
    """
    if not 0 < confidence < 1:
        raise ValueError(f"confidence: expected a number in (0, 1), got {confidence!r}")
    x = np.asarray(list(values), dtype=np.float64)
    if x.size == 0:
        raise ValueError("values: expected at least one value")
    mean = float(x.mean())
    if x.size == 1:
        return mean, float("nan"), float("nan")
    sem = float(x.std(ddof=1)) / np.sqrt(x.size)
    half = float(stats.t.ppf(0.5 + confidence / 2, df=x.size - 1)) * sem
    return mean, mean - half, mean + half


def paired_difference(a: Iterable[float], b: Iterable[float]) -> dict[str, float | int]:
    """``a − b`` on the same fields: mean with its 95 % t-interval, the Wilcoxon signed-rank
    p-value (1.0 when every difference is 0) and on how many fields ``a`` is above ``b``.

    :param a, b: per-field values of two methods, field ``i`` the same for both.
    """
    x, y = np.asarray(list(a), dtype=np.float64), np.asarray(list(b), dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1 or x.size < 2:
        raise ValueError(f"a, b: expected two equally long sequences of at least 2 values, "
                         f"got shapes {x.shape} and {y.shape}")
    diff = x - y
    mean, lo, hi = mean_ci(diff)
    p = float(stats.wilcoxon(diff).pvalue) if np.any(diff) else 1.0
    return {"mean": mean, "ci_lo": lo, "ci_hi": hi, "wilcoxon_p": p,
            "above": int((diff > 0).sum()), "n": int(diff.size)}


def paired_columns_vs_epg(values: Iterable[float], epg: Iterable[float]) -> dict[str, object]:
    """The paired columns of a results-table row against EPG, rounded as the tables print
    them: ``diff_vs_epg`` with its 95 % interval (``diff_ci_lo``, ``diff_ci_hi``; 4 places),
    ``wilcoxon_p`` (two significant digits: a tiny p rounded to 4 places would read 0) and
    ``seeds_above_epg`` (``"k/n"``). See :func:`paired_difference`."""
    d = paired_difference(values, epg)
    return {"diff_vs_epg": round(d["mean"], 4), "diff_ci_lo": round(d["ci_lo"], 4),
            "diff_ci_hi": round(d["ci_hi"], 4), "wilcoxon_p": float(f"{d['wilcoxon_p']:.2g}"),
            "seeds_above_epg": f"{d['above']}/{d['n']}"}


@dataclass
class EpisodeRecord:
    """One evaluated episode.

    :ivar seed: the seed env ``e`` was reset with (the first episode of that env).
    :ivar episode: index of the episode within that env (0 for the seeded one).
    :ivar metrics: :meth:`UAVSim.episode_metrics` at truncation (docs/obs.md §10).
    :ivar initial_state: :meth:`UAVSim.full_state` right after reset — the field the
        method was shown (demand map, stations, initial cells and batteries).
    :ivar ssl: per-slot SSL ``sum_a z_a^t`` (length T) when ``record_ssl`` was asked.
    """

    seed: int | None
    episode: int
    metrics: dict[str, float | int]
    initial_state: dict[str, Any] = field(repr=False)
    ssl: np.ndarray | None = field(default=None, repr=False)

    def __getattr__(self, name: str) -> Any:
        # record.coverage_ratio etc. read straight from the metrics dict.
        metrics = self.__dict__.get("metrics", {})
        if name in metrics:
            return metrics[name]
        raise AttributeError(name)


@dataclass
class EvaluationResult:
    """Per-episode records and their summary (mean and 95 % t-interval per metric).

    :ivar scheduler: ``repr`` of the evaluated scheduler.
    :ivar config: the scenario.
    :ivar records: one :class:`EpisodeRecord` per episode, in seed order.
    """

    scheduler: str
    config: ScenarioConfig
    records: list[EpisodeRecord]

    def values(self, metric: str) -> np.ndarray:
        """The per-episode values of one metric."""
        if metric not in METRICS and metric != "episode_slots":
            raise ValueError(f"metric: expected one of {METRICS}, got {metric!r}")
        return np.array([r.metrics[metric] for r in self.records], dtype=np.float64)

    def summary(self, confidence: float = 0.95) -> dict[str, dict[str, float]]:
        """``{metric: {"mean", "ci_low", "ci_high", "std", "n"}}`` over the episodes."""
        out: dict[str, dict[str, float]] = {}
        for m in METRICS:
            v = self.values(m)
            mean, lo, hi = mean_ci(v, confidence)
            out[m] = {"mean": mean, "ci_low": lo, "ci_high": hi,
                      "std": float(v.std(ddof=1)) if v.size > 1 else float("nan"),
                      "n": int(v.size)}
        return out

    def rows(self) -> list[dict[str, Any]]:
        """One flat dict per episode (seed, episode, the metrics)."""
        return [{"seed": r.seed, "episode": r.episode, **r.metrics} for r in self.records]

    def to_csv(self, path: str | Path) -> Path:
        """Write the per-episode rows (with the scheduler and key scenario fields)."""
        extra = {"scheduler": self.scheduler, "n_uavs": self.config.n_uavs,
                 "charge_kj": self.config.charge_kj, "horizon": self.config.horizon,
                 "demand": self.config.demand if isinstance(self.config.demand, str)
                 else "array"}
        rows = [{**extra, **row} for row in self.rows()]
        return atomic_write_csv(path, rows)


def parse_seeds(spec: str | int | Sequence[int]) -> list[int]:
    """``"0-9"``, ``"0,3,5"``, ``"0-4,10"``, ``7`` or a list -> a list of ints."""
    if isinstance(spec, (int, np.integer)) and not isinstance(spec, bool):
        return [int(spec)]
    if not isinstance(spec, str):
        seeds = list(spec)
        if not all(isinstance(s, (int, np.integer)) and not isinstance(s, bool) for s in seeds):
            raise ValueError(f"seeds: expected integers, got {spec!r}")
        return [int(s) for s in seeds]
    out: list[int] = []
    for part in spec.split(","):
        part = part.strip()
        try:
            if "-" in part[1:]:
                lo, hi = part.split("-", 1) if part[0] != "-" else (part, "")
                lo_i, hi_i = int(lo), int(hi)
                if hi_i < lo_i:
                    raise ValueError
                out.extend(range(lo_i, hi_i + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise ValueError(f"seeds: expected e.g. '0-9' or '0,3,5', got {spec!r}") from None
    return out


def evaluate(scheduler: Scheduler, config: ScenarioConfig, seeds: int | Sequence[int],
             n_episodes: int | None = None, record_ssl: bool = False,
             batch_size: int | None = None) -> EvaluationResult:
    """Evaluate ``scheduler`` on ``config`` with one env per seed.

    :param scheduler: a :class:`~uavsb3.schedulers.Scheduler` (``SB3Scheduler`` for models).
    :param config: the scenario (its ``horizon`` is the episode length T). A scheduler that
        declares what it observes (``observation_options()``, e.g. a policy loaded by
        :func:`uavsb3.load_policy`, which declares its card's) is evaluated on
        ``config.replace(**those options)``: the same fields and rules, observed as it was
        trained (:data:`uavsb3.core.config.OBSERVATION_OPTIONS`). With ``obs_intents`` a
        scheduler that reads the observations must act in turn order itself
        (``acts_in_turn_order``, e.g. :class:`~uavsb3.schedulers.policy.PolicyScheduler`;
        docs/model.md §14.1); one that never reads them (``reads_observations = False``:
        EPG, the rollout over EPG) plays as on any scenario.
    :param seeds: the seeds, one env each (an int means one seed). Env ``e`` is reset
        with ``seeds[e]``, so equal seeds give every method the same field.
    :param n_episodes: episodes per seed (default 1), played back to back in the same env:
        the first reset is seeded, later ones continue that env's generator, so they too are
        the same fields for every method.
    :param record_ssl: keep the per-slot SSL of every episode.
    :param batch_size: at most this many envs are stepped together (default: all seeds).
    :return: an :class:`EvaluationResult`, records ordered by seed then episode; its
        ``config`` is the scenario as simulated (with the scheduler's observation options).
    """
    if not isinstance(config, ScenarioConfig):
        raise ValueError(f"config: expected a ScenarioConfig, got {type(config).__name__}")
    if not isinstance(scheduler, Scheduler):
        raise ValueError(f"scheduler: expected an object with reset() and act(), got "
                         f"{type(scheduler).__name__}")
    config = observed_config(scheduler, config)
    if (config.obs_intents and getattr(scheduler, "reads_observations", True)
            and not getattr(scheduler, "acts_in_turn_order", False)):
        raise ValueError(f"obs_intents: {type(scheduler).__name__} acts for every UAV at once; "
                         "a scenario with local intent sharing needs a scheduler that acts in "
                         "the slot's turn order (acts_in_turn_order, e.g. PolicyScheduler)")
    seed_list = parse_seeds(seeds)
    if not seed_list:
        raise ValueError("seeds: expected at least one seed")
    n_episodes = 1 if n_episodes is None else n_episodes
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, (int, np.integer)) \
            or n_episodes < 1:
        raise ValueError(f"n_episodes: expected an integer >= 1, got {n_episodes!r}")
    batch_size = len(seed_list) if batch_size is None else batch_size
    if isinstance(batch_size, bool) or not isinstance(batch_size, (int, np.integer)) \
            or batch_size < 1:
        raise ValueError(f"batch_size: expected an integer >= 1, got {batch_size!r}")

    keyed: list[tuple[int, int, EpisodeRecord]] = []
    for start in range(0, len(seed_list), batch_size):
        batch = seed_list[start:start + batch_size]
        for e, record in _run_batch(scheduler, config, batch, int(n_episodes), record_ssl):
            keyed.append((start + e, record.episode, record))
    keyed.sort(key=lambda item: item[:2])
    return EvaluationResult(repr(scheduler), config, [r for *_, r in keyed])


def _run_batch(scheduler: Scheduler, config: ScenarioConfig, seeds: list[int],
               n_episodes: int, record_ssl: bool) -> list[tuple[int, EpisodeRecord]]:
    E, T = len(seeds), config.horizon
    sim = UAVSim(config, n_envs=E)
    out: list[tuple[int, EpisodeRecord]] = []
    for episode in range(n_episodes):
        sim.reset(seeds=seeds if episode == 0 else None)
        initial = [sim.full_state(e) for e in range(E)]
        scheduler.reset(E, seeds=seeds if episode == 0 else [None] * E, config=config)
        ssl = np.zeros((E, T)) if record_ssl else None
        obs = sim.observe()
        for t in range(T):
            actions = scheduler.act(obs, sim)
            result = sim.step(actions)
            if ssl is not None:
                ssl[:, t] = result.ssl
            obs = sim.observe()
        if not sim.needs_reset.all():  # every env truncates together at the horizon
            raise RuntimeError("simulator did not truncate at the horizon")
        for e in range(E):
            metrics = sim.episode_metrics(e)
            out.append((e, EpisodeRecord(seeds[e], episode, dict(metrics), initial[e],
                                         None if ssl is None else ssl[e].copy())))
    return out


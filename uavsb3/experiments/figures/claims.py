"""The verdicts of figures.md: paired differences against EPG, and the aggregate over cells.

Every method of a figure cell runs on the same fields (seed ``s`` is the same field for every
method), so a comparison of two methods in one cell is made on the *paired* per-seed
differences ``a − b`` (:func:`paired`): ``>`` / ``<`` only where their 95 % t-interval
excludes 0, ``≈`` where it contains 0 (the interval is then stated), ``–`` where either cell
is missing or fewer than 2 seeds are common to both. Comparisons across cells (Fig. 3 against
Fig. 2, the largest U against the smallest) have no common field, so they use the two-sample
Welch interval of the difference of means (:func:`welch`), under the same symbol rule.

Beside the cell-by-cell verdicts, the aggregate that RL reporting uses now (Agarwal et al.
2021, *Deep RL at the edge of the statistical precipice*, the ``rliable`` package), computed
with :func:`scipy.stats.bootstrap` (:func:`aggregate_vs_epg`): over a family's cells, the
interquartile mean (IQM) of its per-seed coverage over EPG's on the same field, and the
probability of improvement ``P(F > EPG)`` (rliable's: per cell, the share of (F run, EPG run)
pairs where F is higher, ties counting one half, averaged over the cells), each with a 95 %
percentile interval from the stratified bootstrap (the seeds of each cell resampled on their
own, a seed's F and EPG values together).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from uavsb3.evaluation import paired_difference

__all__ = ["SKIP", "Diff", "paired", "welch", "Aggregate", "aggregate_vs_epg",
           "n_for_half_width", "CLAIM_A", "CLAIM_B", "CLAIM_C", "EPG_SHARE", "in_claim_b"]

#: The symbol of a comparison that cannot be made (a cell missing, fewer than 2 seeds).
SKIP = "–"
#: The paper's claims checked cell by cell for every learned family.
CLAIM_A = "A2C-LSTM beats DRQN everywhere"
CLAIM_B = "A2C-LSTM matches or beats EPG from U = 12 when k ≥ 1"
CLAIM_C = "EPG degrades under clustered demand while the learners do not"
#: A family below this share of EPG's mean coverage is listed.
EPG_SHARE = 0.95


def in_claim_b(k: float, u: int) -> bool:
    """Whether claim (b) speaks of the cell (k ≥ 1, U ≥ 12)."""
    return k >= 1 and u >= 12


@dataclass(frozen=True)
class Diff:
    """A difference ``a − b`` with its 95 % interval.

    :ivar mean: the mean difference (paired) or the difference of the means (Welch).
    :ivar low, high: its 95 % t-interval.
    :ivar n: the pairs (paired), or the smaller of the two samples (Welch).
    :ivar paired: whether per-seed pairs (True) or two independent samples (False).
    :ivar wilcoxon_p: the Wilcoxon signed-rank p-value of the pairs (paired only; 1.0 when
        every difference is 0).
    """

    mean: float
    low: float
    high: float
    n: int
    paired: bool = True
    wilcoxon_p: float = float("nan")

    @property
    def symbol(self) -> str:
        """``>`` / ``<`` where the interval excludes 0 (above / below), else ``≈``."""
        if self.low > 0:
            return ">"
        if self.high < 0:
            return "<"
        return "≈"

    def interval(self, digits: int = 3) -> str:
        """``[low, high]`` with signs, e.g. ``[-0.012, +0.020]``."""
        return f"[{self.low:+.{digits}f}, {self.high:+.{digits}f}]"

    def text(self, digits: int = 3) -> str:
        """``+0.004 [-0.012, +0.020], n 5`` (Welch: ``…, n ≥ 5 a side, Welch``)."""
        n = f"n {self.n}" if self.paired else f"n ≥ {self.n} a side, Welch"
        return f"{self.mean:+.{digits}f} {self.interval(digits)}, {n}"


def paired(a: Mapping[int, float] | None, b: Mapping[int, float] | None) -> Diff | None:
    """The paired difference ``a − b`` over the seeds both have (``{seed: value}``); None
    when either is missing or fewer than 2 seeds are common."""
    if not a or not b:
        return None
    seeds = sorted(set(a) & set(b))
    x = [float(a[s]) for s in seeds]
    y = [float(b[s]) for s in seeds]
    if len(seeds) < 2 or any(math.isnan(v) for v in (*x, *y)):
        return None
    d = paired_difference(x, y)
    return Diff(float(d["mean"]), float(d["ci_lo"]), float(d["ci_hi"]), int(d["n"]), True,
                float(d["wilcoxon_p"]))


def welch(a: Sequence[float] | None, b: Sequence[float] | None) -> Diff | None:
    """The difference of the means ``mean(a) − mean(b)`` of two independent samples with its
    Welch 95 % t-interval; None when either has fewer than 2 values."""
    if a is None or b is None:
        return None
    x, y = np.asarray(list(a), dtype=float), np.asarray(list(b), dtype=float)
    if x.size < 2 or y.size < 2 or np.isnan(x).any() or np.isnan(y).any():
        return None
    va, vb = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    mean = float(x.mean() - y.mean())
    se2 = va + vb
    if se2 == 0:
        return Diff(mean, mean, mean, int(min(x.size, y.size)), False)
    dof = se2 ** 2 / (va ** 2 / (x.size - 1) + vb ** 2 / (y.size - 1))
    half = float(stats.t.ppf(0.975, dof)) * math.sqrt(se2)
    return Diff(mean, mean - half, mean + half, int(min(x.size, y.size)), False)


@dataclass(frozen=True)
class Aggregate:
    """A family against EPG over a set of cells (:func:`aggregate_vs_epg`).

    :ivar cells: the cells pooled; :ivar runs: the (cell, seed) pairs.
    :ivar iqm, iqm_low, iqm_high: IQM of per-seed coverage / EPG's, 95 % interval.
    :ivar poi, poi_low, poi_high: probability of improvement over EPG, 95 % interval.
    """

    cells: int
    runs: int
    iqm: float
    iqm_low: float
    iqm_high: float
    poi: float
    poi_low: float
    poi_high: float


def _iqm_of_ratio(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
    # Each sample: (2, [batch,] n) with row 0 the family, row 1 EPG on the same seeds.
    ratios = np.concatenate([s[0] / s[1] for s in samples], axis=-1)
    return stats.trim_mean(ratios, 0.25, axis=-1)


def _poi(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
    per_cell = []
    for s in samples:
        f, e = s[0][..., :, None], s[1][..., None, :]
        per_cell.append(((f > e) + 0.5 * (f == e)).mean(axis=(-2, -1)))
    return np.mean(per_cell, axis=0)


def aggregate_vs_epg(cells: Sequence[tuple[Sequence[float], Sequence[float]]],
                     n_resamples: int = 2000, seed: int = 0) -> Aggregate | None:
    """IQM of coverage / EPG's coverage and the probability of improvement over EPG, over
    ``cells``, with stratified-bootstrap 95 % percentile intervals (the module docstring).

    :param cells: per cell, the family's and EPG's per-seed coverage on the same seeds
        (equally long, seed ``i`` the same field for both). A seed where EPG covers nothing
        has no ratio and is dropped (from the IQM and the probability alike).
    :param n_resamples: bootstrap resamples.
    :param seed: the bootstrap's random state (so a table is rebuilt identically).
    :returns: None when no cell has a usable seed.
    """
    samples = []
    for i, (f, e) in enumerate(cells):
        f, e = np.asarray(f, dtype=float), np.asarray(e, dtype=float)
        if f.shape != e.shape or f.ndim != 1:
            raise ValueError(f"cells[{i}]: expected two equally long 1-D sequences, got "
                             f"shapes {f.shape} and {e.shape}")
        keep = e > 0
        if keep.any():
            samples.append(np.vstack([f[keep], e[keep]]))
    if not samples:
        return None
    point = (float(_iqm_of_ratio(*samples)), float(_poi(*samples)))
    if all(s.shape[1] < 2 for s in samples):  # nothing to resample
        nan = float("nan")
        return Aggregate(len(samples), sum(s.shape[1] for s in samples), point[0], nan, nan,
                         point[1], nan, nan)
    ci = []
    for statistic in (_iqm_of_ratio, _poi):
        res = stats.bootstrap(tuple(samples), statistic, n_resamples=n_resamples,
                              paired=False, vectorized=True, axis=-1, method="percentile",
                              random_state=np.random.default_rng(seed))
        ci.append((float(res.confidence_interval.low), float(res.confidence_interval.high)))
    return Aggregate(len(samples), sum(s.shape[1] for s in samples), point[0], *ci[0],
                     point[1], *ci[1])


def n_for_half_width(sd: float, half_width: float = 0.01, confidence: float = 0.95,
                     n_max: int = 100_000) -> int:
    """The fewest pairs ``n`` whose t-interval of the mean difference has at most the given
    half-width when the differences' standard deviation is ``sd``:
    ``t_{(1+c)/2, n−1} · sd / √n ≤ half_width`` (at least 2).

    :raises ValueError: ``sd`` negative or NaN, ``half_width`` not positive, or no n up to
        ``n_max`` suffices.
    """
    if not sd >= 0:
        raise ValueError(f"sd: expected a standard deviation >= 0, got {sd!r}")
    if not half_width > 0:
        raise ValueError(f"half_width: expected a positive number, got {half_width!r}")
    if sd == 0:
        return 2
    # The normal approximation is a lower bound; walk up from it.
    z = float(stats.norm.ppf(0.5 + confidence / 2))
    n = max(2, math.floor((z * sd / half_width) ** 2))
    while n <= n_max:
        if float(stats.t.ppf(0.5 + confidence / 2, n - 1)) * sd / math.sqrt(n) <= half_width:
            return n
        n += 1
    raise ValueError(f"sd: {sd:g} needs more than n_max = {n_max} pairs for ±{half_width:g}")

"""A certified upper bound on the coverage ratio (docs/obs.md §10, §13; derivation in
docs/upper_bound.md).

No schedule under the slot rules of docs/model.md §5 (paper constraints (2)–(9)) can reach a higher
coverage ratio Σ_t Σ_a z_a^t / (T Σ_a d_a) than :func:`coverage_upper_bound` returns. The proof
is in ``docs/upper_bound.md``; in short:

1. **Per slot** (eq. 1): with n effective servers, Σ_a z_a ≤ F(n), the most demand n UAVs
   placed anywhere can satisfy at once — an integer program over positions, solved exactly
   with HiGHS (:func:`max_satisfied_demand`).
2. **Energy** (eq. 9, (3), (6)): a UAV's serves cost ``serve_kj`` each and are paid by its
   initial battery (at most ``serve_kj · T`` of it is usable) plus at most ``charge_kj`` per
   charging slot; in a slot with n servers at most min(L, U − n) UAVs charge (L = Σ_m l_m).
   So Σ_t g(n_t) ≤ B with g(n) = e·n − k·min(L, U − n) and B the usable initial energy.
3. **Mixing slots**: maximising Σ_t F(n_t) under that one budget is relaxed to an LP over the
   fraction of slots with n servers; its value is T times the upper concave hull of the points
   (g(n), F(n)) at B/T, and is *certified* by weak LP duality with exact rational arithmetic.

The simpler Jensen form of the suggestion — T·F̂(N_max/T), F̂ the least concave majorant of F,
N_max the most serving UAV-slots energy allows — is computed too (``jensen_value``); the value
returned is the smaller of the two, and both are valid.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from typing import Any

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csr_matrix, diags, hstack

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.geometry import geometry_for
from uavsb3.core.sim import UAVSim

__all__ = ["Bound", "coverage_upper_bound", "max_satisfied_demand"]

# HiGHS reports its MIP dual bound in floating point; F is integer-valued, so anything within
# this of an integer is that integer (HiGHS' own feasibility tolerances are ~1e-7 relative).
_INT_TOL = 1e-6
# First-pass HiGHS limit per F(n) in coverage_upper_bound; see the lazy refinement there.
_QUICK_SECONDS = 0.25


# ---------------------------------------------------------------------------------------- F(n)
@dataclass(frozen=True)
class _FSolve:
    """One solve of F(n): a verified placement (lower) and a proven ceiling (upper)."""

    lower: int
    upper: int
    placement: tuple[int, ...]
    seconds: float


def _satisfied(demand: np.ndarray, serve_table: np.ndarray, cells: tuple[int, ...]) -> int:
    """Σ d_a over the subareas that the UAVs at ``cells`` satisfy (docs/model.md §5.4), exactly."""
    cover = serve_table[list(cells)].sum(axis=0) if cells else np.zeros(len(demand), int)
    return int(demand[(cover >= demand) & (demand > 0)].sum())


@lru_cache(maxsize=8192)
def _solve_f(demand_bytes: bytes, table_bytes: bytes, n_cells: int, n: int,
             time_limit: float | None) -> _FSolve:
    """F(n) for one demand map and serve table (both passed as bytes so the cache can key
    on them: evaluation asks for the same map once per seed and method)."""
    demand = np.frombuffer(demand_bytes, dtype=np.int64)
    table = np.unpackbits(np.frombuffer(table_bytes, dtype=np.uint8),
                          count=n_cells * n_cells).reshape(n_cells, n_cells).astype(bool)
    start = time.perf_counter()
    # Only subareas with 0 < d_a <= n can be satisfied by n UAVs; only cells that serve one of
    # them are worth a UAV. Both prunings leave the optimum unchanged.
    active = np.flatnonzero((demand > 0) & (demand <= n))
    if n == 0 or active.size == 0:
        return _FSolve(0, 0, (0,) * n, time.perf_counter() - start)
    spots = np.flatnonzero(table[:, active].any(axis=1))
    n_a, n_p = active.size, spots.size
    d = demand[active].astype(float)
    serves = csr_matrix(table[np.ix_(spots, active)].T.astype(float))  # (n_a, n_p)
    # Variables [x_p (UAVs at spot p), y_a (a satisfied)]:  d_a y_a - Σ_{p serves a} x_p <= 0,
    # Σ_p x_p <= n; maximise Σ_a d_a y_a.
    constraints = [
        LinearConstraint(hstack([-serves, diags(d)]).tocsr(), -np.inf, 0.0),
        LinearConstraint(csr_matrix(np.r_[np.ones(n_p), np.zeros(n_a)][None, :]), 0.0, n),
    ]
    options: dict[str, Any] = {"mip_rel_gap": 0.0}
    if time_limit is not None:
        options["time_limit"] = float(time_limit)
    res = milp(-np.r_[np.zeros(n_p), d], constraints=constraints,
               integrality=np.ones(n_p + n_a), bounds=Bounds(0, np.r_[np.full(n_p, n),
                                                                       np.ones(n_a)]),
               options=options)
    placement: tuple[int, ...] = (0,) * n
    lower = 0
    if res.x is not None:
        counts = np.round(res.x[:n_p]).astype(np.int64)
        cells = tuple(int(c) for c in np.repeat(spots, np.maximum(counts, 0)))[:n]
        # Idle extras (an optimum may use fewer than n UAVs) go anywhere: they cannot hurt.
        cells = cells + (int(spots[0]),) * (n - len(cells))
        placement, lower = cells, _satisfied(demand, table, cells)
    dual = getattr(res, "mip_dual_bound", None)
    if res.status == 0 and res.x is not None:
        upper = math.floor(-res.fun + _INT_TOL)
        if dual is not None and np.isfinite(dual):
            upper = max(upper, math.floor(-dual + _INT_TOL))
    elif dual is not None and np.isfinite(dual):
        upper = math.floor(-dual + _INT_TOL)  # stopped early: the dual bound still caps F(n)
    else:
        upper = int(demand[active].sum())  # nothing proven: the trivial ceiling
    return _FSolve(lower, max(lower, upper), placement, time.perf_counter() - start)


def _check_int(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"{name}: expected an integer >= {lo}, got {value!r}")
    return int(value)


def _check_time_limit(time_limit: Any) -> float | None:
    if time_limit is None:
        return None
    if (isinstance(time_limit, bool) or not isinstance(time_limit, (int, float))
            or not time_limit > 0 or not np.isfinite(time_limit)):
        raise ValueError(f"time_limit: expected None or a number of seconds > 0, "
                         f"got {time_limit!r}")
    return float(time_limit)


def _check_demand(config: ScenarioConfig, demand: Any) -> np.ndarray:
    arr = np.asarray(demand)
    if arr.shape not in (config.grid, (config.n_cells,)) or not (
            np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
        raise ValueError(f"demand: expected an int array of shape {config.grid} or "
                         f"({config.n_cells},), got shape {arr.shape} dtype {arr.dtype}")
    if arr.size and arr.min() < 0:
        raise ValueError(f"demand: expected non-negative demands, got {int(arr.min())}")
    return np.ascontiguousarray(arr.ravel(), dtype=np.int64)


def _config_demand(config: ScenarioConfig, demand: Any) -> np.ndarray:
    if demand is not None:
        return _check_demand(config, demand)
    fixed = config.demand_array()
    if fixed is None:
        raise ValueError("demand: config.demand='clustered' draws the map per episode; pass "
                         "the map (e.g. UAVSim.demand[e]) or a seed to coverage_upper_bound")
    return np.ascontiguousarray(fixed.ravel(), dtype=np.int64)


def _f_table(config: ScenarioConfig, demand: np.ndarray, n_max: int,
             time_limit: float | None | list[float | None]) -> list[_FSolve]:
    """F(0..n_max), made monotone (F(n) <= F(n+1): an extra UAV can always idle).

    ``time_limit`` is one limit for every solve or a list of one limit per n."""
    limits = (time_limit if isinstance(time_limit, list) else [time_limit] * (n_max + 1))
    table = geometry_for(config).serve_table
    key = (demand.tobytes(), np.packbits(table.ravel()).tobytes(), config.n_cells)
    total = int(demand[demand > 0].sum())
    out: list[_FSolve] = []
    for n in range(n_max + 1):
        if out and out[-1].lower == total:
            # Everything is already satisfied: more UAVs cannot add demand. Skip the solve.
            prev = out[-1]
            out.append(_FSolve(total, total, prev.placement + prev.placement[:1]
                               if prev.placement else (0,), 0.0))
            continue
        out.append(_solve_f(*key, n, limits[n]))
    # Suffix minimum of the ceilings and prefix maximum of the verified values keep both
    # monotone even when a time limit stopped some solve early.
    uppers = np.minimum.accumulate([s.upper for s in out][::-1])[::-1]
    fixed: list[_FSolve] = []
    for n, (s, up) in enumerate(zip(out, uppers, strict=True)):
        if fixed and fixed[-1].lower > s.lower:
            prev = fixed[-1]
            s = _FSolve(prev.lower, s.upper, prev.placement + prev.placement[:1], s.seconds)
        fixed.append(_FSolve(s.lower, max(int(up), s.lower), s.placement[:n], s.seconds))
    return fixed


def max_satisfied_demand(config: ScenarioConfig, n: int, *, demand: Any = None,
                         time_limit: float | None = None) -> int:
    """F(n): the most demand Σ_a d_a y_a that ``n`` simultaneously serving UAVs can satisfy.

    An integer program over positions (x_p >= 0 UAVs in cell p, Σ_p x_p <= n, y_a ∈ {0, 1},
    d_a y_a <= Σ_{p serves a} x_p; a cell with d_a = 0 counts nothing), solved to optimality
    by HiGHS. Results are cached per (demand map, geometry, n).

    :param config: the scenario; its geometry gives who serves what.
    :param n: number of serving UAVs, >= 0.
    :param demand: the demand map (shape ``grid`` or ``(n_cells,)``); defaults to the config's
        fixed map (required for ``demand="clustered"``).
    :param time_limit: seconds per HiGHS solve; None proves optimality. When the limit stops
        a solve, the value is HiGHS' dual bound: still an upper bound on F(n).
    :return: F(n) (an integer).
    """
    if not isinstance(config, ScenarioConfig):
        raise ValueError(f"config: expected a ScenarioConfig, got {type(config).__name__}")
    n = _check_int("n", n, 0)
    d = _config_demand(config, demand)
    return _f_table(config, d, n, _check_time_limit(time_limit))[n].upper


# ---------------------------------------------------------------------------------- the bound
@dataclass(frozen=True)
class Bound:
    """A certified ceiling on the coverage ratio of one scenario (or one episode's field).

    :ivar value: the bound on the coverage ratio, in [0, 1].
    :ivar ssl_bound: the bound on Σ_t Σ_a z_a^t over the episode (an integer).
    :ivar total_demand: Σ_a d_a of the field.
    :ivar horizon: T.
    :ivar n_uavs: U.
    :ivar f_table: F(0..U), the proven ceilings used in the bound.
    :ivar f_found: the demand the placements below really satisfy (== ``f_table`` when every
        solve was proven optimal).
    :ivar placements: for each n, the cells of n UAVs that satisfy ``f_found[n]``.
    :ivar envelope: F̂(0..U), the least concave majorant of F on {0..U}.
    :ivar n_max: most serving UAV-slots the energy LP allows (an integer, <= U·T).
    :ivar jensen_value: the suggested form T·F̂(n_max/T) / (T Σ d_a) (>= ``value``).
    :ivar usable_energy_kj: B = Σ_u min(b_u^0, serve_kj·T) plus a float-rounding allowance.
    :ivar serve_kj: e, energy per effective SERVE.
    :ivar charge_kj: k, most energy one charging slot adds.
    :ivar charging_slots: L = Σ_m l_m (per field) or its largest value the config allows.
    :ivar multiplier: μ, the LP dual price of energy that certifies ``ssl_bound``.
    :ivar seed: the episode seed the field was built from; None for a config-level bound.
    :ivar per_field: True when the bound is for one drawn field, False when over every field.
    :ivar ilp_seconds: HiGHS time that produced ``f_table`` (the original solves when cached).
    :ivar ilp_seconds_per_n: that time for each F(n), n = 0..U (0 where no solve was needed).
    :ivar optimal: True when every F(n) was proven optimal (``f_found == f_table``). With
        ``time_limit=None`` the value is that of the fully proven table even when this is
        False: only the F(n) that could move the bound are solved to the end.
    """

    value: float
    ssl_bound: int
    total_demand: int
    horizon: int
    n_uavs: int
    f_table: tuple[int, ...]
    f_found: tuple[int, ...]
    placements: tuple[tuple[int, ...], ...]
    envelope: tuple[float, ...]
    n_max: int
    jensen_value: float
    usable_energy_kj: float
    serve_kj: float
    charge_kj: float
    charging_slots: int
    multiplier: float
    seed: int | None
    per_field: bool
    ilp_seconds: float
    ilp_seconds_per_n: tuple[float, ...]
    optimal: bool

    def explain(self) -> str:
        """A human-readable account of how ``value`` was derived."""
        U, T = self.n_uavs, self.horizon
        scope = (f"the field of seed {self.seed}" if self.per_field
                 else "every field this config can draw")
        lines = [
            f"Coverage upper bound {self.value:.6f} for {scope} (U={U}, T={T}).",
            f"  F(n) ceilings, most demand n serving UAVs satisfy in one slot (HiGHS, "
            f"{self.ilp_seconds:.2f} s, "
            + ("all proven optimal):" if self.optimal else
               "proven where they can move the bound, dual bounds elsewhere):"),
            "    " + " ".join(f"{n}:{f}" for n, f in enumerate(self.f_table)),
            f"  total demand Σd_a = {self.total_demand}; "
            + (f"F satisfies all of it from n = {self.f_table.index(self.total_demand)}."
               if self.total_demand in self.f_table else
               f"F(U) = {self.f_table[-1]} leaves some of it unsatisfied."),
            f"  energy: usable initial B = {self.usable_energy_kj:.6g} kJ "
            f"(Σ_u min(b_u^0, serve_kj·T)), serve_kj = {self.serve_kj:g}, "
            f"charge_kj = {self.charge_kj:g}, charging slots L = {self.charging_slots}.",
            "  per slot with n servers at most min(L, U-n) charge, so "
            "Σ_t [e n_t - k min(L, U-n_t)] <= B.",
            f"  LP over slot mixtures (certified by dual price μ = {self.multiplier:.6g}): "
            f"Σ_t Σ_a z_a^t <= {self.ssl_bound} = {self.value:.6f} · T·Σd_a.",
            f"  Jensen form: N_max = {self.n_max} serving UAV-slots "
            f"(of U·T = {U * T}), T·F̂(N_max/T)/(T·Σd_a) = {self.jensen_value:.6f}.",
        ]
        return "\n".join(lines)


def _up(x: Fraction) -> float:
    """The smallest float >= x (so rounding never undercuts the certified bound)."""
    f = float(x)
    return f if Fraction(f) >= x else math.nextafter(f, math.inf)


def _upper_hull(xs: list[Fraction], ys: list[Fraction]) -> list[int]:
    """Indices of the upper concave hull of points sorted by strictly increasing x."""
    hull: list[int] = []
    for i in range(len(xs)):
        while len(hull) >= 2:
            a, b = hull[-2], hull[-1]
            # Drop b when it lies on or below the chord a -> i.
            if (ys[b] - ys[a]) * (xs[i] - xs[a]) <= (ys[i] - ys[a]) * (xs[b] - xs[a]):
                hull.pop()
            else:
                break
        hull.append(i)
    return hull


def _hull_at(xs: list[Fraction], ys: list[Fraction], hull: list[int], x: Fraction) -> Fraction:
    """The hull's value at x (clamped to its last point beyond the right end)."""
    if x >= xs[hull[-1]]:
        return ys[hull[-1]]
    for a, b in itertools.pairwise(hull):
        if x <= xs[b]:
            return ys[a] + (ys[b] - ys[a]) * (x - xs[a]) / (xs[b] - xs[a])
    raise AssertionError("x left of the hull")  # x >= xs[0] is checked by the callers


def _resolve_field(config: ScenarioConfig, seed: int | None,
                   state: Mapping[str, Any] | None) -> tuple[np.ndarray, int, np.ndarray, bool]:
    """(demand, L = Σ_m l_m, initial batteries, per_field) for the requested scope."""
    U, b_max = config.n_uavs, float(config.battery_kj)
    if state is not None:
        if not isinstance(state, Mapping):
            raise ValueError("state: expected a mapping like UAVSim.full_state(e), got "
                             f"{type(state).__name__}")
        missing = sorted({"demand", "slots", "battery_kj"} - set(state))
        if missing:
            raise ValueError(f"state: missing key(s) {missing} (use UAVSim.full_state(e))")
        if int(state.get("t", 0)) != 0:
            raise ValueError(f"state: expected the state right after reset (t = 0), got "
                             f"t = {state['t']}; later batteries are not initial batteries")
        demand = _check_demand(config, state["demand"])
        slots = np.asarray(state["slots"])
        if slots.shape != (config.n_cells,) or (slots.size and slots.min() < 0):
            raise ValueError(f"state['slots']: expected {config.n_cells} non-negative counts, "
                             f"got shape {slots.shape}")
        battery = np.asarray(state["battery_kj"], dtype=np.float64)
        if battery.shape != (U,) or np.any(battery < 0) or np.any(battery > b_max):
            raise ValueError(f"state['battery_kj']: expected {U} values in [0, {b_max}], got "
                             f"{battery!r}")
        return demand, int(slots.sum()), battery, True
    if seed is not None:
        # Build the field exactly as the env does: the same simulator, the same reset.

        sim = UAVSim(config, 1)
        sim.reset(seeds=[seed])
        return (sim.demand[0].astype(np.int64), int(sim.slots[0].sum()),
                sim.battery[0].astype(np.float64), True)
    demand = _config_demand(config, None)
    if config.stations is not None:
        slots_total = sum(s for _, _, s in config.stations)
    else:
        slots_total = config.n_stations * config.slots[1]  # every station at its most slots
    if isinstance(config.initial_battery, tuple):
        battery = np.full(U, config.initial_battery[1] * b_max)  # the most it can draw
    elif config.initial_battery in ("full", "random"):
        battery = np.full(U, b_max)  # "random" draws from [0.5, 1)·b_max: b_max caps it
    else:
        battery = np.full(U, float(config.initial_battery) * b_max)  # as the sim computes it
    return demand, int(slots_total), battery, False


@dataclass(frozen=True)
class _Certificate:
    ssl: int
    mu: Fraction
    g: list[Fraction]
    jensen: Fraction
    n_max: int
    envelope: tuple[float, ...]


def _certify(f: list[int], config: ScenarioConfig, B: Fraction, L: int,
             total: int) -> _Certificate:
    """Steps 2-3 of docs/upper_bound.md for one F table: the LP over slot mixtures, certified
    by weak duality in exact arithmetic, and the Jensen form; ``ssl`` is the smaller, floored."""
    U, T = config.n_uavs, config.horizon
    e, k = Fraction(config.serve_kj), Fraction(config.charge_kj)
    F = [Fraction(v) for v in f]
    # g(n): net energy of a slot with n servers when every other UAV that can charges.
    g = [e * n - k * min(L, U - n) for n in range(U + 1)]
    hull = _upper_hull(g, F)
    x = B / T  # g(0) = -k·min(L, U) <= 0 <= x, so the LP is feasible
    if x >= g[-1]:
        mu = Fraction(0)
    else:
        mu = next((F[b] - F[a]) / (g[b] - g[a]) for a, b in itertools.pairwise(hull)
                  if x <= g[b])
    # Weak duality: for any μ >= 0, Σ_t F(n_t) <= T·max_n [F(n) - μ g(n)] + μ·B.
    dual = T * max(F[n] - mu * g[n] for n in range(U + 1)) + mu * B
    primal = T * _hull_at(g, F, hull, x)
    assert dual >= primal, "LP duality check failed"  # equality up to exact arithmetic

    # The Jensen form: N <= N_max, then Σ_t F(n_t) <= T·F̂(N_max/T).
    n_axis = [Fraction(n) for n in range(U + 1)]
    env_hull = _upper_hull(n_axis, F)
    envelope = tuple(float(_hull_at(n_axis, F, env_hull, Fraction(n))) for n in range(U + 1))
    if e * U * T <= B:
        n_max_frac = Fraction(U * T)
    else:
        c = min((e * U * T - B) / (e + k), Fraction(T * min(L, U)))
        n_max_frac = min((B + k * c) / e, U * T - c)
    n_max = math.floor(n_max_frac)
    jensen = T * _hull_at(n_axis, F, env_hull, Fraction(n_max, T))
    ssl = math.floor(min(dual, jensen, Fraction(T * total)))
    return _Certificate(ssl, mu, g, jensen, n_max, envelope)


def coverage_upper_bound(config: ScenarioConfig, seed: int | None = None, *,
                         state: Mapping[str, Any] | None = None,
                         time_limit: float | None = None) -> Bound:
    """A certified upper bound on the coverage ratio of ``config`` (docs/obs.md §10, §13).

    No schedule under the rules of docs/model.md §5 can exceed ``Bound.value``; the derivation is in
    ``docs/upper_bound.md`` and in :meth:`Bound.explain`.

    :param config: the scenario.
    :param seed: an episode seed: the field (station slots, cluster centres, random initial
        batteries) is built exactly as ``UAVSim(config, 1).reset(seeds=[seed])`` builds it and
        the bound holds for that episode. None gives the bound over every field the config
        can draw; that needs a fixed demand map, so ``demand="clustered"`` requires a seed.
        (The VecEnvs reset physical env ``e`` with ``seed + e``.)
    :param state: instead of a seed, ``UAVSim.full_state(e)`` of an env right after reset.
    :param time_limit: seconds per HiGHS solve of F(n). None proves optimal every F(n) that
        can change the bound (the others keep a proven ceiling from a short first pass), so
        the value equals that of the fully solved table. A limit keeps the bound valid but
        may loosen it: a stopped solve contributes HiGHS' dual bound.
    :return: the :class:`Bound`.
    """
    if not isinstance(config, ScenarioConfig):
        raise ValueError(f"config: expected a ScenarioConfig, got {type(config).__name__}")
    if seed is not None:
        seed = _check_int("seed", seed, 0)
    if seed is not None and state is not None:
        raise ValueError("seed, state: give at most one of them")
    time_limit = _check_time_limit(time_limit)
    if seed is None and state is None and config.demand == "clustered":
        raise ValueError("seed: demand='clustered' draws two cluster centres per episode and "
                         "the bound over all of those fields is not computed; pass the "
                         "episode's seed (or state=) for a per-field bound")
    demand, slots_total, battery, per_field = _resolve_field(config, seed, state)

    U, T = config.n_uavs, config.horizon
    total = int(demand[demand > 0].sum())
    # Usable initial energy: a UAV serves at most T times, so beyond serve_kj·T its initial
    # battery cannot be spent on serving (it can only be wasted). The allowance covers the
    # simulator's float rounding of eq. (9): <= 4 roundings of a value <= 2·b_max per slot.
    e, b_max = Fraction(config.serve_kj), Fraction(config.battery_kj)
    allowance = 4 * U * T * 2 * b_max * Fraction(1, 2**53)
    B = sum((min(Fraction(float(b)), e * T) for b in battery), Fraction(0)) + allowance

    # Lazy exactness: first every F(n) gets a short solve (most finish, proven, well inside
    # it); only the n whose ceiling could still move the bound are then solved to the full
    # limit. The result equals the bound of the fully proven table (docs/upper_bound.md).
    quick = _QUICK_SECONDS if time_limit is None else min(time_limit, _QUICK_SECONDS)
    limits: list[float | None] = [quick] * (U + 1)
    spent = [0.0] * (U + 1)
    seen: set[tuple[int, float | None]] = set()
    while True:
        table = _f_table(config, demand, U, limits)
        for n, sol in enumerate(table):
            if (n, limits[n]) not in seen:
                seen.add((n, limits[n]))
                spent[n] += sol.seconds
        hi = _certify([s.upper for s in table], config, B, slots_total, total)
        lo = _certify([s.lower for s in table], config, B, slots_total, total)
        if hi.ssl == lo.ssl:
            break
        # Refine the unproven n whose ceiling beats the line the proven values support.
        mu = hi.mu
        line = max(Fraction(s.lower) - mu * g for s, g in zip(table, hi.g, strict=True))
        # One at a time, largest excess first: each proof can raise the line or lower μ's
        # segment, which often makes the next candidates moot.
        excess = {n: Fraction(s.upper) - mu * hi.g[n] - line for n, s in enumerate(table)
                  if s.upper > s.lower and limits[n] != time_limit}
        if not excess:
            break  # every solve already ran to the caller's limit
        worst = max(excess, key=lambda n: excess[n])
        limits[worst] = time_limit
    res = hi
    denom = T * total
    value = min(1.0, _up(Fraction(res.ssl, denom))) if denom else 0.0
    jensen_value = min(1.0, _up(res.jensen / denom)) if denom else 0.0
    return Bound(
        value=value, ssl_bound=res.ssl, total_demand=total, horizon=T, n_uavs=U,
        f_table=tuple(s.upper for s in table), f_found=tuple(s.lower for s in table),
        placements=tuple(s.placement for s in table), envelope=res.envelope,
        n_max=res.n_max, jensen_value=jensen_value, usable_energy_kj=float(B),
        serve_kj=float(config.serve_kj), charge_kj=float(config.charge_kj),
        charging_slots=slots_total, multiplier=float(res.mu), seed=seed,
        per_field=per_field, ilp_seconds=float(sum(spent)),
        ilp_seconds_per_n=tuple(spent),
        optimal=all(s.lower == s.upper for s in table))

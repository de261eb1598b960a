"""The coverage upper bound (uavsb3/evaluation/bound.py, docs/upper_bound.md).

What is checked: F(n) against brute force over every placement; the envelope's shape; that the
bound dominates real schedules run through UAVSim (including the best of *all* schedules on tiny
instances, by exhaustive enumeration); that it is exact when energy never binds; the LP against
an independent scipy LP; monotonicity in U and k; per-seed fields; and input validation.
"""

from __future__ import annotations

import dataclasses
import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from uavsb3 import ScenarioConfig
from uavsb3.core.geometry import geometry_for
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE, UAVSim
from uavsb3.evaluation.bound import Bound, coverage_upper_bound, max_satisfied_demand


def small(**kw) -> ScenarioConfig:
    """A 5x5 field, plus-shaped service disks, one 2-slot station, 10 kJ batteries."""
    base = dict(grid=(5, 5), service_radius_m=25.0, obs_radius_m=50.0, n_uavs=3,
                uniform_demand=1, stations=((2, 2, 2),), battery_kj=10.0, horizon=60)
    return ScenarioConfig(**{**base, **kw})


def brute_force_f(demand: np.ndarray, table: np.ndarray, n: int) -> int:
    best = 0
    for cells in itertools.combinations_with_replacement(range(len(demand)), n):
        cover = table[list(cells)].sum(axis=0) if cells else np.zeros(len(demand), int)
        best = max(best, int(demand[(cover >= demand) & (demand > 0)].sum()))
    return best


def run(config: ScenarioConfig, policy, seed: int = 0) -> float:
    """Coverage ratio of one episode where ``policy(sim, t) -> (U,) actions``."""
    sim = UAVSim(config, 1)
    sim.reset(seeds=[seed])
    for t in range(config.horizon):
        sim.step(np.asarray(policy(sim, t))[None, :])
    return sim.episode_metrics(0)["coverage_ratio"]


# ------------------------------------------------------------------------------------- F(n)
@settings(max_examples=60, deadline=None)
@given(rows=st.integers(1, 4), cols=st.integers(1, 4),
       radius=st.sampled_from([0.0, 25.0, 36.0]), n=st.integers(0, 3), data=st.data())
def test_f_equals_brute_force(rows, cols, radius, n, data):
    demand = np.array(data.draw(st.lists(st.integers(0, 3), min_size=rows * cols,
                                         max_size=rows * cols)), dtype=np.int64)
    cfg = ScenarioConfig(grid=(rows, cols), demand=demand.reshape(rows, cols), n_stations=0,
                         service_radius_m=radius, obs_radius_m=max(radius, 25.0), n_uavs=3)
    table = geometry_for(cfg).serve_table
    assert max_satisfied_demand(cfg, n) == brute_force_f(demand, table, n)


def test_placements_satisfy_what_f_says():
    cfg = ScenarioConfig.preset("paper-clustered", grid=(6, 6), n_stations=2, n_uavs=6,
                                horizon=50)
    b = coverage_upper_bound(cfg, seed=4)
    demand = UAVSim(cfg, 1)
    demand.reset(seeds=[4])
    d = demand.demand[0]
    table = geometry_for(cfg).serve_table
    assert b.optimal and b.f_found == b.f_table
    for n, cells in enumerate(b.placements):
        assert len(cells) == n
        cover = table[list(cells)].sum(axis=0) if cells else np.zeros(len(d), int)
        assert int(d[(cover >= d) & (d > 0)].sum()) == b.f_table[n]


def test_envelope_is_a_concave_majorant():
    rng = np.random.default_rng(1)
    cfg = ScenarioConfig(grid=(5, 5), demand=rng.integers(0, 4, size=(5, 5)), n_uavs=7,
                         service_radius_m=25.0, obs_radius_m=50.0, n_stations=2)
    b = coverage_upper_bound(cfg)
    f, env = np.array(b.f_table, float), np.array(b.envelope)
    assert np.all(env >= f - 1e-12)
    assert np.all(np.diff(env, 2) <= 1e-9)  # concave
    assert np.all(np.diff(env) >= -1e-12)  # nondecreasing, since F is
    assert env[0] == f[0] and env[-1] == f[-1]  # a majorant touches F at the ends
    assert np.all(np.diff(f) >= 0)


# ------------------------------------------------------------------- the bound vs schedules
SCENARIOS = {
    "binding": small(),
    "two-demand": small(uniform_demand=2, n_uavs=4, charge_kj=0.5),
    "random-battery": small(initial_battery="random", initial_positions="random",
                            stations=None, n_stations=2, slots=(1, 2)),
    "clustered": ScenarioConfig.preset("paper-clustered", grid=(6, 6), n_stations=2,
                                       n_uavs=6, battery_kj=15.0, horizon=80),
}


def always_serve(sim, t):
    return np.full(sim.n_uavs, SERVE)


def make_random(seed):
    rng = np.random.default_rng(seed)
    return lambda sim, t: rng.integers(0, N_ACTIONS, size=sim.n_uavs)


def serve_else_charge(sim, t):
    """Serve while the battery pays for it, otherwise try to charge (a sensible schedule)."""
    return np.where(sim.battery[0] >= sim.config.serve_kj, SERVE, CHARGE)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
@pytest.mark.parametrize("seed", [0, 7])
def test_bound_dominates_schedulers(name, seed):
    cfg = SCENARIOS[name]
    b = coverage_upper_bound(cfg, seed=seed)
    assert isinstance(b, Bound) and 0.0 <= b.value <= 1.0
    if cfg.demand != "clustered":
        assert b.value <= coverage_upper_bound(cfg).value  # a field is one of all fields
    for policy in (always_serve, make_random(seed), serve_else_charge):
        assert run(cfg, policy, seed) <= b.value


def parked_schedule(cfg: ScenarioConfig, b: Bound) -> tuple[ScenarioConfig, object]:
    """UAVs start on an optimal placement for U servers, with a station under each, and
    serve while they can, otherwise charge on the spot: no flying ever."""
    cells = b.placements[cfg.n_uavs]
    cols = cfg.grid[1]
    counts = {c: cells.count(c) for c in set(cells)}
    stations = tuple((c // cols, c % cols, counts[c]) for c in sorted(counts))
    cfg = cfg.replace(initial_positions=[(c // cols, c % cols) for c in cells],
                      stations=stations)
    return cfg, serve_else_charge


def test_tight_when_energy_never_binds():
    # T <= b_max / serve_kj: every UAV can serve every slot; the bound must be exactly
    # F(U) / Σ d_a, and parking on the optimal placement achieves it.
    for cfg in (small(horizon=10), small(uniform_demand=2, n_uavs=5, horizon=8),
                ScenarioConfig(grid=(6, 6), demand=np.arange(36).reshape(6, 6) % 4,
                               n_uavs=4, n_stations=1, horizon=30, battery_kj=30.0)):
        b = coverage_upper_bound(cfg)
        assert b.value == pytest.approx(b.f_table[-1] / b.total_demand, rel=1e-12)
        parked, policy = parked_schedule(cfg, b)
        assert run(parked, policy) == pytest.approx(b.value, rel=1e-12)


def test_close_when_parked_uavs_charge_in_place():
    # Energy binds; UAVs parked on stations lose nothing to travel, so the only slack left
    # is integrality and the end of the horizon.
    cfg = small(uniform_demand=1, n_uavs=3, horizon=200, charge_kj=1.0)
    b = coverage_upper_bound(cfg)
    parked, policy = parked_schedule(cfg, b)
    bp = coverage_upper_bound(parked)
    achieved = run(parked, policy)
    assert achieved <= bp.value
    assert achieved >= 0.9 * bp.value


#: 1 UAV, battery for 2 serves, a 1-slot station reachable in one flight: energy binds from
#: 3 slots on (best 2/12 of the demand in 4 slots, 2/15 in 5; the bound says 0.25, 0.2).
ONE_UAV = ScenarioConfig(grid=(1, 3), demand=np.array([[1, 0, 2]]), n_uavs=1, battery_kj=2.0,
                         stations=((0, 1, 1),), n_stations=0, service_radius_m=0.0,
                         obs_radius_m=25.0, initial_positions=[(0, 0)])


@pytest.mark.parametrize("cfg, horizon", [
    # 4 slots: 11^4 schedules, about a second (5 slots, 11^5, run under `make test-slow`).
    (ONE_UAV, 4),
    pytest.param(ONE_UAV, 5, marks=pytest.mark.slow),
    # 2 UAVs, 2 slots, one serve each, demand 2 needs both.
    (ScenarioConfig(grid=(2, 2), demand=np.array([[1, 2], [0, 1]]), n_uavs=2,
                    battery_kj=1.0, stations=((0, 0, 1),), n_stations=0, service_radius_m=25.0,
                    obs_radius_m=25.0, initial_positions=[(1, 1), (0, 0)]), 2),
], ids=["one-uav-T4", "one-uav-T5", "two-uavs-T2"])
def test_bound_dominates_every_schedule_on_tiny_instances(cfg, horizon):
    cfg = cfg.replace(horizon=horizon)
    U, T = cfg.n_uavs, cfg.horizon
    plans = np.array(list(itertools.product(range(N_ACTIONS), repeat=U * T)),
                     dtype=np.int64).reshape(-1, T, U)
    sim = UAVSim(cfg, len(plans))
    sim.reset(seeds=[0] * len(plans))
    for t in range(T):
        sim.step(plans[:, t])
    best = (sim.ssl_sum / (T * sim.demand[0].sum())).max()
    b = coverage_upper_bound(cfg)
    assert best <= b.value
    assert best > 0  # the instance is not degenerate


def test_lp_matches_an_independent_solver():
    for cfg in (small(n_uavs=4, horizon=300, charge_kj=0.5),
                small(n_uavs=6, uniform_demand=2, horizon=500, charge_kj=2.0,
                      stations=((0, 0, 1),))):
        b = coverage_upper_bound(cfg)
        U, T, L = cfg.n_uavs, cfg.horizon, b.charging_slots
        g = [cfg.serve_kj * n - cfg.charge_kj * min(L, U - n) for n in range(U + 1)]
        res = linprog(-np.array(b.f_table, float), A_ub=[g], b_ub=[b.usable_energy_kj],
                      A_eq=[np.ones(U + 1)], b_eq=[T], bounds=(0, None), method="highs")
        lp = -res.fun
        assert b.ssl_bound <= lp + 1e-6
        assert b.ssl_bound >= min(lp, b.jensen_value * T * b.total_demand) - 1 - 1e-6
        assert b.value <= b.jensen_value + 1e-12


def test_monotone_in_uavs_and_charge_rate():
    values = {}
    for U in range(1, 7):
        for k in (0.25, 0.5, 1.0, 2.0):
            cfg = small(uniform_demand=2, n_uavs=U, charge_kj=k, horizon=100,
                        stations=None, n_stations=2, slots=(1, 3))
            values[U, k] = coverage_upper_bound(cfg).value
    for (U, k), v in values.items():
        if U > 1:
            assert v >= values[U - 1, k]
        for k2 in (0.25, 0.5, 1.0, 2.0):
            if k2 < k:
                assert v >= values[U, k2]
    assert values[6, 2.0] > values[1, 0.25]  # the bound is not flat


def test_seed_builds_the_envs_field():
    cfg = ScenarioConfig.preset("paper-clustered", grid=(6, 6), n_stations=3, n_uavs=4,
                                initial_battery="random", horizon=400)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[11])
    b = coverage_upper_bound(cfg, seed=11)
    assert b.per_field and b.seed == 11
    assert b.total_demand == sim.demand[0].sum()
    assert b.charging_slots == sim.slots[0].sum()
    assert b.usable_energy_kj == pytest.approx(np.minimum(sim.battery[0], 400).sum(), rel=1e-9)
    assert coverage_upper_bound(cfg, state=sim.full_state(0)) == dataclasses.replace(
        b, seed=None)
    assert "seed 11" in b.explain() and str(b.ssl_bound) in b.explain()


def test_config_level_bound_covers_every_station_draw():
    cfg = small(stations=None, n_stations=3, slots=(1, 4), horizon=150, n_uavs=5)
    b = coverage_upper_bound(cfg)
    assert not b.per_field and b.charging_slots == 12
    for seed in range(5):
        assert coverage_upper_bound(cfg, seed=seed).value <= b.value


def test_rest_only_scores_zero_and_zero_demand():
    cfg = small(uniform_demand=0)
    assert coverage_upper_bound(cfg).value == 0.0
    assert run(small(), lambda sim, t: np.full(3, REST)) == 0.0


@pytest.mark.parametrize("call, match", [
    (lambda: coverage_upper_bound({"n_uavs": 3}), "config"),
    (lambda: coverage_upper_bound(small(), seed=-1), "seed"),
    (lambda: coverage_upper_bound(small(), seed=1.5), "seed"),
    (lambda: coverage_upper_bound(small(), seed=True), "seed"),
    (lambda: coverage_upper_bound(ScenarioConfig.preset("paper-clustered")), "clustered"),
    (lambda: coverage_upper_bound(small(), seed=0, state={}), "at most one"),
    (lambda: coverage_upper_bound(small(), state={"demand": np.ones(25, int)}), "missing"),
    (lambda: coverage_upper_bound(small(), time_limit=0), "time_limit"),
    (lambda: max_satisfied_demand(small(), -1), "n"),
    (lambda: max_satisfied_demand(small(), 2, demand=np.ones((4, 4), int)), "demand"),
    (lambda: max_satisfied_demand(small(), 2, demand=-np.ones((5, 5), int)), "non-negative"),
    (lambda: max_satisfied_demand(ScenarioConfig.preset("paper-clustered"), 2), "clustered"),
])
def test_bad_inputs_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_state_after_reset_only():
    sim = UAVSim(small(), 1)
    sim.reset(seeds=[0])
    sim.step(np.full((1, 3), SERVE))
    with pytest.raises(ValueError, match="t = 0"):
        coverage_upper_bound(small(), state=sim.full_state(0))


def test_lazy_refinement_equals_the_fully_proven_table(monkeypatch):
    # A first pass too short to prove anything forces the refinement loop to do the work;
    # the bound must still equal the one certified from every F(n) solved to optimality.
    import uavsb3.evaluation.bound as bound_mod

    cfg = small(uniform_demand=2, n_uavs=8, horizon=400, charge_kj=0.5, grid=(6, 6),
                service_radius_m=36.0)
    exact = [max_satisfied_demand(cfg, n) for n in range(cfg.n_uavs + 1)]
    monkeypatch.setattr(bound_mod, "_QUICK_SECONDS", 1e-4)
    bound_mod._solve_f.cache_clear()
    b = coverage_upper_bound(cfg)
    B = Fraction(b.usable_energy_kj)
    ref = bound_mod._certify(exact, cfg, B, b.charging_slots, b.total_demand)
    assert b.ssl_bound == ref.ssl
    assert all(hi >= f for hi, f in zip(b.f_table, exact, strict=True))

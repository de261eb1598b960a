"""Hypothesis properties over random scenarios and action streams.

The vectorised core is checked slot by slot against the loop-per-UAV reference of
``tests/reference.py`` (written from docs/model.md §4–§5 alone), and against the invariants
of eq. (9), constraint (3) and the metric definitions of docs/obs.md §10.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from reference import reference_slot

from uavsb3 import RewardConfig, ScenarioConfig
from uavsb3.core import UAVSim


@st.composite
def scenarios(draw):
    rows, cols = draw(st.integers(2, 7)), draw(st.integers(2, 7))
    n_cells = rows * cols
    n_uavs = draw(st.integers(1, 7))
    demand_kind = draw(st.sampled_from(["uniform", "clustered", "array"]))
    demand = (np.array(draw(st.lists(st.integers(0, 4), min_size=n_cells, max_size=n_cells)))
              .reshape(rows, cols) if demand_kind == "array" else demand_kind)
    n_stations = draw(st.integers(0, min(3, n_cells)))
    cfg = ScenarioConfig(
        grid=(rows, cols), n_uavs=n_uavs, demand=demand,
        uniform_demand=draw(st.integers(0, 3)), n_stations=n_stations,
        slots=(1, draw(st.integers(1, 3))),
        battery_kj=draw(st.sampled_from([3.0, 5.0, 200.0])),
        initial_battery=draw(st.sampled_from(["full", "random", 0.0, 0.3])),
        charge_kj=draw(st.sampled_from([0.5, 1.0, 2.0])),
        service_radius_m=draw(st.sampled_from([0.0, 25.0, 62.5])),
        obs_radius_m=112.5, horizon=draw(st.integers(1, 25)),
        rewards=RewardConfig(fly=draw(st.sampled_from([0.0, 0.05])),
                             station_shaping=draw(st.sampled_from([0.0, 0.0, 0.5]))))
    seed = draw(st.integers(0, 2**31 - 1))
    # Biased toward CHARGE/SERVE so that contention for slots and cells actually happens.
    actions = draw(st.lists(st.lists(st.sampled_from([0, 1, 1, 2, 2, 3, 5, 7, 9, 10]),
                                     min_size=n_uavs, max_size=n_uavs),
                            min_size=cfg.horizon, max_size=cfg.horizon))
    return cfg, seed, np.array(actions)


@given(scenarios())
def test_core_matches_the_reference_and_keeps_its_invariants(case):
    cfg, seed, actions = case
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    total_ssl = 0.0
    for a in actions:
        before = (sim.row_col[0].copy(), sim.battery[0].copy())
        rank = sim.turn_rank()[0]
        ref = reference_slot(cfg, *before, sim.demand[0], sim.slots[0], a, rank)
        res = sim.step(a[None])
        assert np.array_equal(sim.row_col[0], ref[0])
        assert np.allclose(sim.battery[0], ref[1])
        assert np.allclose(res.rewards[0], ref[2])
        assert np.array_equal(res.z[0], ref[3])
        assert np.array_equal(sim.servers_last[0], ref[4])
        assert np.array_equal(sim.chargers_last[0], ref[5])
        # eq. (9) bounds; constraint (3); z_a in {0, d_a}
        assert np.all((sim.battery >= 0) & (sim.battery <= cfg.battery_kj))
        assert np.all(sim.chargers_last <= sim.slots)
        assert np.all((res.z == 0) | (res.z == sim.demand))
        total_ssl += res.ssl[0]
    m = sim.episode_metrics(0)
    assert 0.0 <= m["coverage_ratio"] <= 1.0
    assert 0.0 <= m["residual_energy_ratio"] <= 1.0
    d = sim.demand[0].sum()
    assert m["coverage_ratio"] == (total_ssl / (cfg.horizon * d) if d else 0.0)
    assert abs(sum(m[k] for k in ("share_rest", "share_serve", "share_charge",
                                  "share_fly")) - 1.0) < 1e-9


@given(scenarios())
def test_service_rewards_sum_to_d_squared_over_satisfied_cells(case):
    cfg, seed, actions = case
    cfg = cfg.replace(rewards=dict(fly=0.0, off_grid=0.0, no_energy=0.0, charge=0.0,
                                   charge_fail=0.0, station_shaping=0.0))
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    for a in actions:
        res = sim.step(a[None])
        # each satisfied cell pays d_a to each of its first d_a servers
        assert np.isclose(res.rewards.sum(), (res.z * sim.demand).sum())


@given(scenarios())
def test_same_seed_same_trajectory_and_batching_does_not_matter(case):
    cfg, seed, actions = case
    alone = UAVSim(cfg, 1)
    batch = UAVSim(cfg, 3)
    alone.reset(seeds=[seed])
    batch.reset(seeds=[seed + 1, seed, seed])
    for a in actions:
        ra = alone.step(a[None])
        rb = batch.step(np.stack([a[::-1], a, a]))
        for e in (1, 2):
            assert np.array_equal(ra.rewards[0], rb.rewards[e])
            assert np.array_equal(alone.row_col[0], batch.row_col[e])
            assert np.array_equal(alone.battery[0], batch.battery[e])
        assert np.array_equal(alone.observe()[0], batch.observe()[1])


def test_large_swarm_uses_a_wide_count_dtype_and_still_matches_the_reference():
    # U >= 127 switches the per-cell server count off int8; d = 128 needs 128 servers.
    U = 130
    demand = np.zeros((3, 3), dtype=np.int64)
    demand[1, 1] = 128
    cfg = ScenarioConfig(grid=(3, 3), n_uavs=U, demand=demand, stations=[(0, 0, 100)],
                         initial_positions=[(1, 1)] * U, horizon=3)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    for a in (np.ones(U, dtype=int), np.r_[np.ones(127, dtype=int), np.zeros(3, dtype=int)]):
        rank = sim.turn_rank()[0]
        ref = reference_slot(cfg, sim.row_col[0].copy(), sim.battery[0].copy(), sim.demand[0],
                             sim.slots[0], a, rank)
        res = sim.step(a[None])
        assert np.allclose(res.rewards[0], ref[2]) and np.array_equal(res.z[0], ref[3])
    assert res.ssl[0] == 0  # 127 servers cannot meet d = 128

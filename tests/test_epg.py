"""The EPG baseline: rules, potential monotonicity, exact-potential property, energy safety."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uavsb3 import ScenarioConfig
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE, UAVSim
from uavsb3.evaluation import evaluate
from uavsb3.schedulers import EPGScheduler, RandomScheduler, make_scheduler


def random_state(seed: int, rows: int = 5, cols: int = 5, n_uavs: int = 4,
                 max_d: int = 3) -> UAVSim:
    """A small random slot: demand map, stations, cells, batteries (some 0, some full)."""
    rng = np.random.default_rng(seed)
    n = rows * cols
    cells = rng.choice(n, size=2, replace=False)
    stations = tuple((int(c // cols), int(c % cols), int(rng.integers(1, 3))) for c in cells)
    demand = rng.integers(0, max_d + 1, size=(rows, cols))
    cfg = ScenarioConfig(grid=(rows, cols), n_uavs=n_uavs, demand=demand, stations=stations,
                         n_stations=2, horizon=50,
                         service_radius_m=float(rng.choice([25.0, 37.5, 62.5])),
                         obs_radius_m=112.5)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[seed, seed + 1])
    # Put UAVs on stations often, so charging and slot contention are exercised.
    on_station = rng.random((2, n_uavs)) < 0.7
    pos = np.where(on_station, rng.choice(cells, size=(2, n_uavs)),
                   rng.integers(0, n, size=(2, n_uavs)))
    sim.row_col = np.stack(np.divmod(pos, cols), axis=-1)
    sim.battery = rng.choice([0.0, 0.5, 30.0, 120.0, 200.0], size=(2, n_uavs))
    sim.t = rng.integers(0, 40, size=2)
    return sim


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), n_uavs=st.integers(1, 6), uav=st.integers(0, 5),
       data=st.data())
def test_exact_potential_unilateral_deviations(seed, n_uavs, uav, data):
    """U_u(x, a_-u) - U_u(y, a_-u) == P(x, a_-u) - P(y, a_-u) for every pair x, y."""
    sim = random_state(seed, n_uavs=n_uavs)
    uav = uav % n_uavs
    epg = EPGScheduler(gamma=data.draw(st.sampled_from([0.0, 0.3, 0.5, 0.9])))
    epg.reset(2, config=sim.config)
    # CHARGE-heavy profiles on crowded stations exercise the slot allocation (and bumping).
    action = st.one_of(st.just(CHARGE), st.integers(0, N_ACTIONS - 1))
    profile = np.array(data.draw(st.lists(action, min_size=2 * n_uavs,
                                          max_size=2 * n_uavs))).reshape(2, n_uavs)
    util = epg.utilities(sim, profile, uav)
    assert np.allclose(util[:, REST], 0.0)
    pots = np.empty((2, N_ACTIONS))
    for x in range(N_ACTIONS):
        dev = profile.copy()
        dev[:, uav] = x
        pots[:, x] = epg.potential(sim, dev)
    # Differences against REST (so every pair x, y follows).
    np.testing.assert_allclose(util, pots - pots[:, [REST]], atol=1e-9)


@pytest.mark.parametrize("seed", range(12))
def test_potential_never_decreases_over_a_best_response_round(seed):
    sim = random_state(seed, rows=6, cols=6, n_uavs=7)
    epg = EPGScheduler()
    epg.reset(2, config=sim.config)
    start = np.random.default_rng(seed).integers(0, N_ACTIONS, size=(2, 7))
    # Start from a legal profile: what each UAV's current action is allowed to be.
    start = np.where(start == CHARGE, REST, start)
    start = np.where((start >= 3) | ((start == SERVE) & (sim.battery < 1)), REST, start)
    actions, trace = epg.play_round(sim, profile=start, safety=False, trace=True)
    assert trace is not None and trace.shape == (8, 2)
    assert (np.diff(trace, axis=0) >= -1e-9).all()
    np.testing.assert_allclose(trace[-1], epg.potential(sim, actions))
    # Each revision was a best response: no UAV gains by deviating from the final profile
    # in the direction of the potential at its own turn is checked by the trace; the final
    # profile's counts are consistent with the incremental updates.
    n_full, m_full = epg._counts(sim, actions)
    assert n_full.min() >= 0 and m_full.min() >= n_full.min()


def test_never_violates_rules_and_charges():
    for preset in ("paper-uniform", "paper-clustered"):
        cfg = ScenarioConfig.preset(preset, n_uavs=9, horizon=150, initial_battery="random",
                                    battery_kj=60.0)
        res = evaluate(EPGScheduler(), cfg, [0, 1, 2])
        for rec in res.records:
            assert rec.off_grid_count == 0
            assert rec.no_energy_count == 0
            assert rec.charge_fail_count == 0
            assert rec.share_charge > 0


def test_energy_safety_rule_sends_the_uav_to_charge_until_full():
    cfg = ScenarioConfig(n_uavs=2, stations=((0, 0, 1),), initial_positions=((6, 4), (6, 5)),
                         initial_battery=1.0, charge_kj=5.0, horizon=100)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    epg = EPGScheduler(margin_kj=4.0)
    epg.reset(1, config=cfg)
    # UAV 0 is 6 cells from the station: 6 * fly_kj + 4 = 10 kJ needed; give it 9.5.
    sim.battery[0, 0] = 9.5
    dists, kinds = [], []
    for _ in range(60):
        a = epg.act(None, sim)
        r, c = sim.row_col[0, 0]
        dists.append(max(r, c))
        kinds.append(int(a[0, 0]))
        sim.step(a)
        if sim.battery[0, 0] >= cfg.battery_kj:
            break
    arrive = dists.index(0)
    assert dists[:arrive + 1] == list(range(6, -1, -1))  # straight there, one cell a slot
    assert all(k >= 3 for k in kinds[:arrive])
    assert all(k == CHARGE for k in kinds[arrive:])  # and charges until full
    assert sim.battery[0, 0] == cfg.battery_kj
    # UAV 1 had a full battery: never sent to charge, it is free to serve.
    assert epg._returning[0, 1] == np.False_


def test_no_trigger_above_the_margin():
    cfg = ScenarioConfig(n_uavs=1, stations=((0, 0, 1),), initial_positions=((6, 4),),
                         horizon=20)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    sim.battery[0, 0] = 6 * cfg.fly_kj + 10.0 + 0.5  # default margin: 5 % of 200 kJ
    epg = EPGScheduler()
    epg.reset(1, config=cfg)
    epg.act(None, sim)
    assert not epg._returning[0, 0]
    sim.battery[0, 0] = 6 * cfg.fly_kj + 10.0 - 0.5
    epg.act(None, sim)
    assert epg._returning[0, 0]


def test_charging_utility_counts_the_later_charger_it_pushes_out():
    cfg = ScenarioConfig(n_uavs=2, stations=((3, 3, 1),), initial_positions=((3, 3), (3, 3)),
                         initial_battery=0.5, horizon=10)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    sim.battery[0] = [50.0, 150.0]
    rank = np.array([[0, 1]])  # UAV 0 acts first, UAV 1 stands on CHARGE
    epg = EPGScheduler()
    epg.reset(1, config=cfg)
    util = epg.utilities(sim, np.array([[REST, CHARGE]]), 0, rank=rank)
    assert util[0, CHARGE] == pytest.approx((1 - 50 / 200) - (1 - 150 / 200))
    util = epg.utilities(sim, np.array([[REST, CHARGE]]), 1, rank=rank)
    assert util[0, CHARGE] == pytest.approx(1 - 150 / 200)  # nobody ahead charges
    util = epg.utilities(sim, np.array([[CHARGE, REST]]), 1, rank=rank)
    assert util[0, CHARGE] == 0.0  # the one slot is taken by the UAV ahead


def test_incremental_counts_match_full_recount():
    sim = random_state(3, rows=6, cols=6, n_uavs=6)
    epg = EPGScheduler()
    epg.reset(2, config=sim.config)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, N_ACTIONS, size=(2, 6))
    n, m = epg._counts(sim, actions)
    for _ in range(30):
        u = rng.integers(0, 6, size=2)
        new = rng.integers(0, N_ACTIONS, size=2)
        old = actions[np.arange(2), u].copy()
        actions[np.arange(2), u] = new
        n, m = epg._recount(sim, n, m, u, old, new)
        n_full, m_full = epg._counts(sim, actions)
        np.testing.assert_array_equal(n, n_full)
        np.testing.assert_array_equal(m, m_full)


def test_epg_reads_the_env_turn_order():
    """Charging slots go in turn order: the UAV earlier in UAVSim.turn_rank() gets it."""
    cfg = ScenarioConfig(n_uavs=2, stations=((3, 3, 1),), initial_positions=((3, 3), (3, 3)),
                         initial_battery=0.5, demand=np.zeros((10, 10), dtype=np.int64),
                         horizon=10)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    epg = EPGScheduler()
    epg.reset(1, config=cfg)
    a = epg.act(None, sim)
    first = int(np.argmin(sim.turn_rank()[0]))
    assert a[0, first] == CHARGE and a[0, 1 - first] != CHARGE
    assert sim.step(a).charge_fail.sum() == 0


def test_fig2d_trend_low_energy_small_swarm_charging_large_swarm():
    """Paper Fig. 2d: EPG spends energy at small U; with many UAVs (no unmet demand left)
    idle UAVs charge, so residual energy is higher. 200 slots (measured on seed 0: residual
    0.50 vs 0.77, coverage 0.985 at U = 40, SERVE share 0.94 vs 0.44; 400 slots: 0.54 vs 0.67,
    0.965, 0.51 vs 0.43)."""
    small = evaluate(EPGScheduler(), ScenarioConfig.preset("paper-uniform", n_uavs=4,
                                                           horizon=200), [0])
    large = evaluate(EPGScheduler(), ScenarioConfig.preset("paper-uniform", n_uavs=40,
                                                           horizon=200), [0])
    s, lg = small.records[0], large.records[0]
    assert lg.residual_energy_ratio > s.residual_energy_ratio + 0.1
    assert lg.coverage_ratio > 0.9
    assert s.share_serve > lg.share_serve


def test_bad_params_and_random_interop():
    with pytest.raises(ValueError, match="gamma"):
        EPGScheduler(gamma=-0.5)
    with pytest.raises(ValueError, match="margin_kj"):
        EPGScheduler(margin_kj=-1)
    with pytest.raises(ValueError, match="charge_target"):
        EPGScheduler(charge_target=0)
    with pytest.raises(ValueError, match="config"):
        EPGScheduler().reset(1)
    assert "EPGScheduler" in repr(EPGScheduler()) and repr(RandomScheduler())


@pytest.mark.parametrize("seed", range(6))
def test_raster_order_lets_the_upper_left_uav_take_the_cell(seed):
    """One cell of demand 1 between two full UAVs: the first to best-respond serves it and
    the other, finding it covered, rests. In turn order that is whoever the slot's random
    order puts first; in raster order it is always the UAV in the earlier row-major cell."""
    demand = np.zeros((10, 10), dtype=np.int64)
    demand[2, 3] = 1
    cfg = ScenarioConfig(n_uavs=2, stations=((9, 9, 1),), initial_positions=((2, 4), (2, 2)),
                         initial_battery=1.0, demand=demand, horizon=10)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    for order, server in (("turn", int(np.argmin(sim.turn_rank()[0]))), ("raster", 1)):
        epg = EPGScheduler(decision_order=order)
        epg.reset(1, config=cfg)
        a = epg.act(None, sim)
        assert a[0, server] == SERVE and a[0, 1 - server] == REST, (order, a)


@pytest.mark.parametrize("seed", range(12))
def test_raster_order_never_causes_a_charging_failure(seed):
    """A UAV that decides later but comes earlier in the env's turn order must not take a
    committed charger's slot: every CHARGE the round picks gets a slot."""
    sim = random_state(seed, rows=6, cols=6, n_uavs=7)
    epg = EPGScheduler(decision_order="raster")
    epg.reset(2, config=sim.config)
    for _ in range(10):
        actions = epg.act(None, sim)
        assert sim.step(actions).charge_fail.sum() == 0


def test_decision_order_is_checked_and_named():
    with pytest.raises(ValueError, match="decision_order"):
        EPGScheduler(decision_order="random")
    assert "decision_order='raster'" in repr(make_scheduler("epg-raster"))
    assert "decision_order" not in repr(make_scheduler("epg"))


def test_async_epg_holds_when_its_coin_says_so():
    """With a coin that (almost) never comes up, a UAV repeats its last action while it can
    take effect: a FLY keeps its direction until the edge, then the UAV rests; a server keeps
    serving. A UAV the energy-safety rule sends to charge revises all the same."""
    cfg = ScenarioConfig(n_uavs=3, stations=((0, 0, 2),),
                         initial_positions=((3, 7), (5, 5), (0, 3)), initial_battery=1.0,
                         horizon=20)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    sim.battery[0, 2] = 3.0  # three cells from the station: below trip + margin
    epg = EPGScheduler(simultaneous=True, revise_prob=1e-12)
    epg.reset(1, seeds=[0], config=cfg)
    east = 3 + 2  # MOVES[2] = (0, +1)
    epg._standing = np.array([[east, SERVE, REST]])
    seen, far = [], []
    for _ in range(3):
        a = epg.act(None, sim)
        seen.append(a[0].tolist())
        sim.step(a)
        far.append(int(np.abs(sim.row_col[0, 2]).max()))  # Chebyshev distance to (0, 0)
    assert [s[0] for s in seen] == [east, east, REST]  # (3, 7) -> (3, 9), then the edge
    assert [s[1] for s in seen] == [SERVE] * 3
    assert far == [2, 1, 0]  # the low UAV flies to the station every slot


def test_async_epg_is_seeded_per_env():
    """The coins come from each env's seed: an env played alone or in a batch of two takes
    the same actions."""
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=30)
    runs = []
    for seeds in ([7], [3, 7]):
        sim = UAVSim(cfg, len(seeds))
        sim.reset(seeds=seeds)
        epg = make_scheduler("epg-async")
        epg.reset(len(seeds), seeds=seeds, config=cfg)
        acts = []
        for _ in range(30):
            a = epg.act(None, sim)
            acts.append(a[-1].copy())
            sim.step(a)
        runs.append(np.stack(acts))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert "revise_prob=0.85" in repr(make_scheduler("epg-async"))


def test_revise_prob_is_checked():
    for bad in (0, 1.5, True, "0.5"):
        with pytest.raises(ValueError, match="revise_prob"):
            EPGScheduler(simultaneous=True, revise_prob=bad)
    with pytest.raises(ValueError, match="simultaneous"):
        EPGScheduler(revise_prob=0.5)


def test_a_heavier_lookahead_moves_a_uav_onto_its_partners_cell():
    """Two full servers one cell apart on uniform demand 2 satisfy only the overlap of their
    disks (16 of 21 cells). The first to revise weighs serving, 2 * 16 * (1 + gamma), against
    flying onto its partner's cell, gamma * 2 * 21: with the baseline's gamma = 0.5 it stays
    (48 > 21), with gamma = 6 it moves (224 < 252), and the partner keeps serving."""
    demand = np.full((10, 10), 2, dtype=np.int64)
    cfg = ScenarioConfig(n_uavs=2, stations=((9, 9, 1),), initial_positions=((4, 4), (4, 5)),
                         initial_battery=1.0, demand=demand, horizon=10)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    overlap = int((sim.geometry.serve_table[44] * sim.geometry.serve_table[45]).sum())
    assert overlap == 16
    first = int(np.argmin(sim.turn_rank()[0]))
    toward = 3 + (2 if first == 0 else 6)  # MOVES[2] = (0, +1), MOVES[6] = (0, -1)
    for gamma, want in ((0.5, SERVE), (6.0, toward)):
        epg = EPGScheduler(gamma=gamma)
        epg.reset(1, config=cfg)
        epg._standing = np.array([[SERVE, SERVE]])
        a = epg.act(None, sim)
        assert a[0, first] == want and a[0, 1 - first] == SERVE, (gamma, a)
    assert "gamma=6.0" in repr(make_scheduler("epg-lookahead"))

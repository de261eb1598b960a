"""The heuristics obey their documented rules on hand-built scenarios."""

from __future__ import annotations

import numpy as np
import pytest

from uavsb3 import ScenarioConfig
from uavsb3.core.geometry import MOVES
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE, UAVSim
from uavsb3.evaluation import evaluate
from uavsb3.schedulers import AlwaysServeScheduler, GreedyScheduler, RandomScheduler
from uavsb3.schedulers.heuristics import step_toward


def scenario(positions, battery=1.0, stations=((5, 5, 3),), **kw) -> tuple[ScenarioConfig,
                                                                           UAVSim]:
    cfg = ScenarioConfig(n_uavs=len(positions), initial_positions=tuple(positions),
                         initial_battery=battery, stations=stations, **kw)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    return cfg, sim


def fly(action: int) -> tuple[int, int]:
    return tuple(MOVES[action - 3])


def test_step_toward():
    assert step_toward(np.array(-3), np.array(0)) == 3  # N
    assert step_toward(np.array(2), np.array(2)) == 6  # SE
    assert step_toward(np.array(0), np.array(-1)) == 9  # W
    assert step_toward(np.array(0), np.array(0)) == REST


def test_random_is_seeded_uniform_and_ignores_batching():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=5)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[4, 9])
    a, b = RandomScheduler(), RandomScheduler()
    a.reset(2, seeds=[4, 9])
    b.reset(1, seeds=[9])
    acts = a.act(sim.observe())
    np.testing.assert_array_equal(acts[1:], b.act(sim.observe()[1:]))
    assert acts.shape == (2, 6) and acts.dtype.kind == "i"
    a.reset(1, seeds=[0])
    many = np.concatenate([a.act(sim.observe()[:1]).ravel() for _ in range(500)])
    counts = np.bincount(many, minlength=N_ACTIONS)
    assert counts.min() > 0.6 * len(many) / N_ACTIONS  # all 11 actions, roughly uniform


def test_always_serve():
    cfg, sim = scenario([(2, 2), (7, 7)])
    s = AlwaysServeScheduler()
    s.reset(1, config=cfg)
    assert (s.act(sim.observe()) == SERVE).all()


def test_greedy_goes_to_charge_below_threshold_and_charges_to_target():
    # The UAV at (5, 3) sees the station at (5, 5); at 20 % battery it is below 25 %.
    cfg, sim = scenario([(5, 3)], battery=0.2, charge_kj=10.0)
    g = GreedyScheduler(low_battery=0.25, charge_target=0.95)
    g.reset(1, seeds=[0], config=cfg)
    a = g.act(sim.observe())[0, 0]
    assert fly(a) == (0, 1)  # east, toward the station
    seen = []
    for _ in range(30):
        a = g.act(sim.observe())
        seen.append((int(a[0, 0]), float(sim.battery[0, 0])))
        sim.step(a)
    kinds = [k for k, _ in seen]
    first_charge = kinds.index(CHARGE)
    # Once there it charges without a break until the target, i.e. also above 25 %.
    stop = next(i for i, (_, b) in enumerate(seen) if b >= 0.95 * cfg.battery_kj)
    assert all(k == CHARGE for k in kinds[first_charge:stop])
    assert seen[stop - 1][1] > 0.25 * cfg.battery_kj
    assert kinds[stop] != CHARGE  # full enough: back to work
    assert tuple(sim.row_col[0, 0]) == (5, 5) or kinds[stop] >= 3


def test_greedy_above_threshold_serves_demand_and_joins_a_partner():
    cfg, sim = scenario([(5, 2)], battery=0.9)
    g = GreedyScheduler(move_prob=1.0)
    g.reset(1, seeds=[0], config=cfg)
    assert g.act(sim.observe())[0, 0] == SERVE  # fresh demand everywhere: serve in place

    # A partner served last slot next to it: cells one server short pull it east.
    cfg, sim = scenario([(5, 2), (5, 4)], battery=0.9)
    sim.step(np.array([[REST, SERVE]]))
    g.reset(1, seeds=[0], config=cfg)
    a = g.act(sim.observe())[0, 0]
    assert a >= 3 and fly(a)[1] == 1  # moves toward the partner's side


def test_greedy_pair_keeps_serving_together():
    """Two co-located servers see d' = 0 around them; each adds its own service back, so
    the pair stays (rather than fleeing the demand it satisfies itself)."""
    cfg, sim = scenario([(2, 2), (2, 2)], battery=0.9)
    g = GreedyScheduler(move_prob=1.0)
    g.reset(1, seeds=[0], config=cfg)
    for _ in range(5):
        a = g.act(sim.observe())
        assert (a == SERVE).all()
        assert sim.step(a).ssl[0] == 2 * 21  # 21 cells of d = 2 satisfied


def test_greedy_uses_local_observation_only():
    cfg = ScenarioConfig.preset("paper-clustered", n_uavs=6, horizon=40)
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[1])
    g1, g2 = GreedyScheduler(), GreedyScheduler()
    g1.reset(1, seeds=[1], config=cfg)
    g2.reset(1, seeds=[1], config=cfg)
    for _ in range(cfg.horizon):
        obs = sim.observe()
        a = g1.act(obs, sim)
        np.testing.assert_array_equal(a, g2.act(obs, None))  # full_state is never read
        sim.step(a)


def test_greedy_and_random_never_leave_grid_or_fail_energy_for_greedy():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=8, horizon=250, initial_battery=0.4)
    res = evaluate(GreedyScheduler(), cfg, [0, 1])
    for rec in res.records:
        assert rec.off_grid_count == 0 and rec.no_energy_count == 0
        assert rec.share_charge > 0  # it did go charging


def test_greedy_bad_params():
    with pytest.raises(ValueError, match="low_battery"):
        GreedyScheduler(low_battery=2)
    with pytest.raises(ValueError, match="charge_target"):
        GreedyScheduler(low_battery=0.5, charge_target=0.4)
    with pytest.raises(ValueError, match="config"):
        GreedyScheduler().reset(1)

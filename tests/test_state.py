"""ParallelEnv.state(): the global state array, checked by hand and against the simulator."""

from __future__ import annotations

import numpy as np
import pytest

from uavsb3 import ScenarioConfig, parallel_env
from uavsb3.core.sim import CHARGE, REST, SERVE, UAVSim
from uavsb3.envs.parallel import STATE_CHANNELS, global_state

FLY_N = 3  # docs/model.md §3: 3..10 fly N, NE, E, SE, S, SW, W, NW
C = {name: i for i, name in enumerate(STATE_CHANNELS)}


def hand_env(**kw):
    """2 x 3 grid, one station of 2 slots at (0, 0), two UAVs at half battery, known demand."""
    cfg = ScenarioConfig(grid=(2, 3), n_uavs=2, demand=np.array([[1, 2, 0], [0, 3, 1]]),
                         stations=((0, 0, 2),), initial_positions=((0, 0), (1, 1)),
                         initial_battery=0.5, horizon=10, **kw)
    env = parallel_env(cfg)
    env.reset(seed=0)
    return env


def test_layout_and_cached_space():
    env = hand_env()
    assert STATE_CHANNELS == ("demand", "remaining_demand", "uav_count", "uav_battery",
                              "station_slots", "station_occupied", "slot", "uav_failed")
    assert env.state_space is env.state_space
    assert env.state_space.shape == (8, 2, 3) and env.state_space.dtype == np.float32
    state = env.state()
    assert isinstance(state, np.ndarray) and state.dtype == np.float32
    assert env.state_space.contains(state)


def test_hand_built_scenario_slot_by_slot():
    env = hand_env()
    demand = np.array([[1, 2, 0], [0, 3, 1]]) / 3  # scale: the map's max demand, 3
    # Reset: nothing served or charged yet, t = 0.
    want = np.zeros((8, 2, 3), dtype=np.float32)
    want[C["demand"]] = want[C["remaining_demand"]] = demand
    want[C["uav_count"]][0, 0] = want[C["uav_count"]][1, 1] = 1 / 2
    want[C["uav_battery"]][0, 0] = want[C["uav_battery"]][1, 1] = 0.5 / 2
    want[C["station_slots"]][0, 0] = 2 / 2  # scale: the largest station, 2 slots
    np.testing.assert_allclose(env.state(), want, rtol=0, atol=1e-7)

    # uav_0 charges at the station (100 -> 101 kJ); uav_1 serves all six cells from (1, 1)
    # (62.5 m reaches every centre of this grid) and spends 1 kJ: each d_a drops by one.
    env.step({"uav_0": CHARGE, "uav_1": SERVE})
    want[C["remaining_demand"]] = np.array([[0, 1, 0], [0, 2, 0]]) / 3
    want[C["uav_battery"]][0, 0] = 101 / 200 / 2
    want[C["uav_battery"]][1, 1] = 99 / 200 / 2
    want[C["station_occupied"]][0, 0] = 1 / 2
    want[C["slot"]] = 1 / 10
    np.testing.assert_allclose(env.state(), want, rtol=0, atol=1e-7)

    # uav_1 flies north to (0, 1); nobody serves or charges: d' = d, the station is free.
    env.step({"uav_0": REST, "uav_1": FLY_N})
    want[C["remaining_demand"]] = demand
    want[C["uav_count"]][1, 1] = want[C["uav_battery"]][1, 1] = 0.0
    want[C["uav_count"]][0, 1] = 1 / 2
    want[C["uav_battery"]][0, 1] = 98 / 200 / 2
    want[C["station_occupied"]][0, 0] = 0.0
    want[C["slot"]] = 2 / 10
    np.testing.assert_allclose(env.state(), want, rtol=0, atol=1e-7)


def test_two_uavs_on_one_cell_add_up_and_failures_show():
    env = hand_env(failures={"slots": [0], "uavs": [1]})
    env.step({"uav_0": REST, "uav_1": REST})
    state = env.state()
    assert state[C["uav_failed"]][1, 1] == pytest.approx(1 / 2)
    assert state[C["uav_failed"]].sum() == pytest.approx(1 / 2)
    cfg = ScenarioConfig(grid=(2, 3), n_uavs=2, initial_positions=((0, 2), (0, 2)),
                         initial_battery=(0.0, 1.0), stations=((1, 0, 3),), horizon=5)
    env = parallel_env(cfg)
    env.reset(seed=4)
    b = env.full_state()["battery_kj"] / 200
    assert env.state()[C["uav_count"]][0, 2] == pytest.approx(1.0)
    assert env.state()[C["uav_battery"]][0, 2] == pytest.approx(b.sum() / 2, abs=1e-6)
    assert env.state()[C["uav_failed"]].sum() == 0.0


def test_matches_the_simulator_over_an_episode():
    # The batched helper agrees with UAVSim's own arrays on every env of a batch, every slot.
    cfg = ScenarioConfig.preset("paper-clustered", n_uavs=6, horizon=25)
    sim = UAVSim(cfg, n_envs=3)
    sim.reset(seeds=[1, 2, 3])
    rng = np.random.default_rng(0)
    rows, cols = cfg.grid
    for _ in range(25):
        masks = sim.action_masks()
        acts = np.array([[rng.choice(np.flatnonzero(m)) for m in env] for env in masks])
        sim.step(acts)
        state = global_state(sim)
        assert state.shape == (3, 8, rows, cols)
        for e in range(3):
            full = sim.full_state(e)
            s = state[e].reshape(8, -1).astype(np.float64)
            np.testing.assert_allclose(s[C["demand"]] * sim.demand_scale, full["demand"],
                                       atol=1e-5)
            np.testing.assert_allclose(s[C["remaining_demand"]] * sim.demand_scale,
                                       full["remaining_demand"], atol=1e-5)
            np.testing.assert_allclose(s[C["station_slots"]] * sim.slot_scale, full["slots"],
                                       atol=1e-5)
            occupied = full["slots"] - full["free_slots"]
            np.testing.assert_allclose(s[C["station_occupied"]] * sim.slot_scale, occupied,
                                       atol=1e-5)
            cells = full["row_col"][:, 0] * cols + full["row_col"][:, 1]
            np.testing.assert_allclose(s[C["uav_count"]] * 6,
                                       np.bincount(cells, minlength=rows * cols), atol=1e-5)
            np.testing.assert_allclose(
                s[C["uav_battery"]] * 6,
                np.bincount(cells, weights=full["battery_kj"] / 200, minlength=rows * cols),
                atol=1e-5)
            assert np.all(s[C["slot"]] == np.float32(full["t"] / 25))
    # The env alone gives the state its twin in a batch gives (env 1 was reset with seed 2).
    env = parallel_env(cfg)
    env.reset(seed=2)
    fresh = UAVSim(cfg, n_envs=3)
    fresh.reset(seeds=[1, 2, 3])
    np.testing.assert_array_equal(env.state(), global_state(fresh)[1])
    assert env.state_space.contains(env.state())


def test_full_state_keeps_the_named_arrays():
    env = hand_env()
    full = env.full_state()
    assert set(full) == {"row_col", "battery_kj", "demand", "remaining_demand", "slots",
                         "free_slots", "t", "failed"}
    np.testing.assert_array_equal(full["row_col"], [[0, 0], [1, 1]])

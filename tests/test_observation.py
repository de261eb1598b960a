"""Observation channels (docs/obs.md §7): what each holds, and that nothing outside the
disk leaks in."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import demand_map, hand_sim

from uavsb3 import ScenarioConfig
from uavsb3.core import UAVSim
from uavsb3.core.sim import REST, SERVE


def test_shape_dtype_and_range():
    sim = UAVSim(ScenarioConfig.preset("paper-clustered", n_uavs=6), 2)
    sim.reset(seeds=[0, 1])
    obs = sim.observe()
    assert obs.shape == (2, 6, 4, 9, 9) and obs.dtype == np.float32
    assert obs.min() >= 0.0 and obs.max() <= 1.0


def test_demand_channel_is_remaining_demand_over_max_demand_in_window_coordinates():
    grid = (10, 10)
    rng = np.random.default_rng(3)
    demand = rng.integers(0, 5, size=grid)
    cfg = ScenarioConfig(grid=grid, n_uavs=1, demand=demand, stations=[(9, 9, 4)],
                         initial_positions=[(2, 6)])
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    obs = sim.observe()[0, 0]
    for i in range(9):
        for j in range(9):
            r, c = 2 + i - 4, 6 + j - 4
            inside = 0 <= r < 10 and 0 <= c < 10 and (i - 4) ** 2 + (j - 4) ** 2 <= 20.25
            assert obs[2, i, j] == float(inside)
            want = demand[r, c] / demand.max() if inside else 0.0
            assert obs[0, i, j] == pytest.approx(want)


def test_remaining_demand_subtracts_last_slot_servers():
    sim = hand_sim([(3, 3), (0, 6)], {(3, 3): 2, (3, 4): 4})
    sim.step(np.array([[SERVE, REST]]))
    obs = sim.observe()[0, 1]  # UAV 1 at (0, 6) sees (3,3)? distance (3, 3) -> no; (3,4) yes
    assert obs[0, 4 + 3, 4 - 2] == pytest.approx((4 - 1) / 4)  # cell (3, 4), scale max d = 4
    own = sim.observe()[0, 0]
    assert own[0, 4, 4] == pytest.approx((2 - 1) / 4)  # cell (3, 3), max demand is 4


def test_slot_channel_and_battery_channel():
    sim = hand_sim([(1, 1), (1, 1)], stations=[(0, 0, 4), (2, 2, 2)], battery=0.25)
    obs = sim.observe()[0, 0]
    assert obs[1, 3, 3] == 1.0 and obs[1, 5, 5] == 0.5  # 4/4 and 2/4 free slots
    assert obs[1].sum() == 1.5  # 0 where there is no station
    assert np.all(obs[3] == 0.25)


def test_nothing_outside_the_observation_disk_leaks_in():
    grid = (10, 10)
    base = dict(grid=grid, n_uavs=1, initial_positions=[(0, 0)], initial_battery=0.7)
    near = {(1, 1): 3, (4, 0): 2}
    far = {(4, 4): 7, (9, 9): 5, (0, 5): 6}  # (4,4): distance sqrt(32) > 4.5; (0,5): 5 > 4.5
    a = UAVSim(ScenarioConfig(**base, demand=demand_map(grid, near), stations=[(1, 1, 3)]), 1)
    b = UAVSim(ScenarioConfig(**base, demand=demand_map(grid, {**near, **far}),
                              stations=[(1, 1, 3), (3, 4, 9)]), 1)
    for sim in (a, b):
        sim.reset(seeds=[0])
    oa, ob = a.observe()[0, 0], b.observe()[0, 0]
    assert a.demand_scale == 3 and b.demand_scale == 7  # demand maps are config constants
    oa[0] *= 3 / 7  # same scale for both; the slot scale (max configured slots) also differs
    oa[1] *= 3 / 9
    assert np.allclose(oa, ob)


def test_scales_are_config_constants_so_the_field_does_not_leak_through_them():
    cfg = ScenarioConfig.preset("paper-clustered", n_uavs=2)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[0, 1])
    assert sim.demand_scale == 7 and sim.slot_scale == 9
    uniform = UAVSim(ScenarioConfig.preset("paper-uniform", n_uavs=2), 1)
    assert uniform.demand_scale == 2

"""Small builders for hand-made scenarios."""

from __future__ import annotations

import numpy as np

from uavsb3 import RewardConfig, ScenarioConfig
from uavsb3.core import UAVSim


def demand_map(grid, cells: dict[tuple[int, int], int]) -> np.ndarray:
    d = np.zeros(grid, dtype=np.int64)
    for (r, c), v in cells.items():
        d[r, c] = v
    return d


def hand_sim(positions, demand=None, stations=((0, 0, 2),), grid=(7, 7), battery=1.0,
             horizon=10, **kw) -> UAVSim:
    """A one-env sim with the given UAV cells, demand dict and stations, reset with seed 0."""
    cfg = ScenarioConfig(grid=grid, n_uavs=len(positions), demand=demand_map(grid, demand or {}),
                         stations=list(stations), initial_positions=list(positions),
                         initial_battery=battery, horizon=horizon, **kw)
    sim = UAVSim(cfg, n_envs=1)
    sim.reset(seeds=[0])
    return sim


SILENT = RewardConfig(fly=0.0, off_grid=0.0, no_energy=0.0, charge=0.0, charge_fail=0.0)

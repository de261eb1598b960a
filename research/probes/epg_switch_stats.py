#!/usr/bin/env python
"""EPG on 4 training fields (100000-100003, U = 12, k = 1, own- and last-action channels): the
battery at its FLY actions and at its SERVE -> FLY switches, and whether a station is in the
UAV's window then (research/LOG.md, the DQfD probes).

    python research/probes/epg_switch_stats.py
"""

from __future__ import annotations

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import UAVSim
from uavsb3.schedulers import make_scheduler


def main() -> None:
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0,
                                   obs_own_action=True, obs_last_action=True)
    E = 4
    seeds = [100000 + e for e in range(E)]
    sim = UAVSim(config, n_envs=E)
    sim.reset(seeds=seeds)
    epg = make_scheduler("epg")
    epg.reset(E, seeds=seeds, config=config)
    acts, bats, station = [], [], []
    for _ in range(config.horizon):
        obs = sim.observe()
        a = epg.act(obs, sim)
        acts.append(a.copy())
        bats.append(sim.battery.copy() / config.battery_kj)
        station.append(obs[:, :, 1].reshape(E, config.n_uavs, -1).max(-1))  # free slots seen
        sim.step(a)
    acts, bats, station = np.array(acts), np.array(bats), np.array(station)
    fly = acts >= 3
    print("fly share", fly.mean())
    print("battery at fly: pct 5/25/50/75/95", np.percentile(bats[fly], [5, 25, 50, 75, 95]))
    prev = np.concatenate([np.zeros((1, E, config.n_uavs), int), acts[:-1]])
    switch = fly & (prev == 1)
    print("serve->fly switches", switch.sum(),
          np.percentile(bats[switch], [5, 25, 50, 75, 95]).round(3))
    print("station in the window at a switch", (station[switch] > 0).mean(),
          "overall", (station > 0).mean())
    print("battery at a charge start", np.percentile(bats[(acts == 2) & (prev != 2)],
                                                      [5, 50, 95]).round(3))


if __name__ == "__main__":
    main()

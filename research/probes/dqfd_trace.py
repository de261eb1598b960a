#!/usr/bin/env python
"""Closed-loop trace of a DQfD-pre-trained DRQN (probe v1, research/LOG.md): pre-train
1000 steps on 8 EPG fields, then print its action shares by battery band on seeds 500-503.
Ran on the ``dqfd`` entry as it was at the v1 probe, with the sets below.

    python research/probes/dqfd_trace.py
"""

from __future__ import annotations

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import UAVSim
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.training.dqfd import collect_demonstrations, demo_field_seeds, greedy_scores
from uavsb3.training.run import _flatten, apply_sets, build_model, load_hyperparams


def main() -> None:
    th.set_num_threads(1)
    hp = load_hyperparams("drqn", "dqfd", "uavsb3/hyperparams/drqn_recipe.yml", fallback=False)
    hp.pop("warm_start")
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    sc = config.to_dict()
    apply_sets(hp, sc, {f"scenario.{k}": v for k, v in _flatten(hp.pop("scenario"))})
    apply_sets(hp, sc, {"demo_class_power": 0.5, "learning_rate": 0.001,
                        "scenario.obs_last_action": True})
    config = ScenarioConfig.from_dict(sc)
    model = build_model("drqn", make_vec_env(config, n_envs=16, seed=200000), hp, seed=200000)
    buf, _ = collect_demonstrations(model, config, demo_field_seeds(1, 8))
    model.set_demonstrations(buf)
    for _ in range(2):
        model.pretrain(500)
        model.refresh_demonstration_states()
        print(greedy_scores(model, config, range(500, 508)), flush=True)
    seeds = [500, 501, 502, 503]
    sim = UAVSim(config, n_envs=4)
    sim.reset(seeds=seeds)
    ps = PolicyScheduler(model.policy, deterministic=True)
    ps.reset(4, seeds=seeds, config=config)
    acts, bats = [], []
    for _ in range(config.horizon):
        a = ps.act(sim.observe(), sim)
        acts.append(a.copy())
        bats.append(sim.battery.copy() / config.battery_kj)
        sim.step(a)
    acts, bats = np.array(acts), np.array(bats)
    print("action shares", np.bincount(acts.ravel(), minlength=11) / acts.size)
    for lo, hi in [(0, 0.05), (0.05, 0.3), (0.3, 0.6), (0.6, 1.01)]:
        sel = (bats >= lo) & (bats < hi)
        shares = np.bincount(acts[sel], minlength=11) / max(1, sel.sum())
        print(lo, hi, sel.mean().round(3), shares.round(3))


if __name__ == "__main__":
    main()

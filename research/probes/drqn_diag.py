#!/usr/bin/env python
"""DRQN diagnostics on one training run (research/LOG.md).

Every ``--every`` UAV-steps: the exploration rate, the shares of REST/SERVE/CHARGE/FLY among
the actions taken since the last line, the mean reward per UAV-step, the online network's
Q-value of each action at 48 start states (4 fresh fields of 12 UAVs, seed 123456, zero
state; FLY as the mean and the max over the 8 moves), the gradient steps so far, and the
greedy policy's coverage and action shares on tuning seeds (default 10000, 10001; always-SERVE
0.109 there on paper-uniform U = 12, k = 1).

    python research/probes/drqn_diag.py --steps 1000000 --every 200000 \\
        --set n_step=10 scenario.rewards.energy_potential=10
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

from uavsb3 import ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.evaluation import evaluate
from uavsb3.schedulers.base import SB3Scheduler
from uavsb3.training.run import _flatten, apply_sets, build_model, load_hyperparams, parse_set


class Diagnostics(BaseCallback):
    def __init__(self, every: int, start_obs: np.ndarray, config: ScenarioConfig,
                 seeds: list[int]):
        super().__init__()
        self.every, self.next = every, every
        self.start_obs, self.config, self.seeds = start_obs, config, seeds
        self.counts = np.zeros(4)
        self.reward, self.n = 0.0, 0
        self.t0 = time.time()

    def q_start(self) -> np.ndarray:
        policy = self.model.policy
        with th.no_grad():
            q = policy.q_net(th.as_tensor(self.start_obs)[None],
                             policy.initial_state(len(self.start_obs)))[0][0].numpy()
        return np.array([q[:, 0].mean(), q[:, 1].mean(), q[:, 2].mean(), q[:, 3:].mean(),
                         q[:, 3:].max(1).mean()])

    def _on_step(self) -> bool:
        actions = np.asarray(self.locals["actions"])
        rewards = np.asarray(self.locals["rewards"])
        self.counts += np.bincount(np.minimum(actions, 3), minlength=4)[:4]
        self.reward += float(rewards.sum())
        self.n += rewards.size
        if self.model.num_timesteps >= self.next:
            self.next += self.every
            shares = self.counts / self.counts.sum()
            q = self.q_start()
            res = evaluate(SB3Scheduler(self.model, deterministic=True), self.config,
                           self.seeds)
            greedy = [float(np.mean(res.values(k))) for k in
                      ("share_rest", "share_serve", "share_charge", "share_fly")]
            print(f"t={self.model.num_timesteps} {time.time() - self.t0:.0f}s "
                  f"eps={self.model.exploration_rate:.3f} "
                  f"train R/S/C/F={shares.round(3).tolist()} "
                  f"rew/step={self.reward / self.n:.4f} "
                  f"Qstart R={q[0]:.3f} S={q[1]:.3f} C={q[2]:.3f} Fmean={q[3]:.3f} "
                  f"Fmax={q[4]:.3f} upd={self.model._n_updates} | greedy "
                  f"cov={float(np.mean(res.values('coverage_ratio'))):.4f} "
                  f"R/S/C/F={np.round(greedy, 3).tolist()} "
                  f"resE={float(np.mean(res.values('residual_energy_ratio'))):.3f}",
                  flush=True)
            self.counts[:] = 0
            self.reward, self.n = 0.0, 0
        return True


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=1_000_000)
    p.add_argument("--every", type=int, default=100_000)
    p.add_argument("--set", nargs="*", default=[], help="train.py --set values")
    p.add_argument("--train-set", nargs="*", default=[],
                   help="scenario.* values of the training fields only (not the evaluation's)")
    p.add_argument("--seed", type=int, default=500000)
    p.add_argument("--eval-seeds", default="10000,10001")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--hyperparams", default="uavsb3/hyperparams/drqn_recipe.yml")
    p.add_argument("--save", default=None, help="save the model here at the end")
    a = p.parse_args()
    th.set_num_threads(1)
    hp = load_hyperparams("drqn", a.preset, a.hyperparams)
    scenario = ScenarioConfig.preset(a.preset, n_uavs=12, charge_kj=1.0).to_dict()
    recipe_scenario = hp.pop("scenario", None) or {}
    if recipe_scenario:
        apply_sets(hp, scenario, {f"scenario.{k}": v for k, v in _flatten(recipe_scenario)})
    apply_sets(hp, scenario, parse_set(a.set))
    config = ScenarioConfig.from_dict(scenario)
    train_scenario = dict(scenario)
    apply_sets(hp, train_scenario, parse_set(a.train_set))
    train_config = ScenarioConfig.from_dict(train_scenario)
    print("hyperparams", json.dumps({k: v for k, v in hp.items() if k != "policy_kwargs"}))
    print("rewards", config.rewards, flush=True)
    model = build_model("drqn", make_vec_env(train_config, n_envs=int(hp.get("n_envs", 1)),
                                             seed=a.seed), hp, seed=a.seed)
    start_obs = make_vec_env(config, n_envs=4, seed=123456).reset()
    seeds = [int(s) for s in a.eval_seeds.split(",")]
    model.learn(a.steps, callback=Diagnostics(a.every, start_obs, config, seeds))
    if a.save:
        model.save(a.save)


if __name__ == "__main__":
    main()

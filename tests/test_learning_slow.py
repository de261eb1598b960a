"""A2CLSTM learns: after a fixed budget on a small scenario where energy has to be managed, its
mean coverage beats uniformly random actions and always-SERVE by a margin, on the same
evaluation seeds (coverage from ``uavsb3.evaluate``, i.e. ``UAVSim.episode_metrics``).

Run with ``pytest -m slow`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch as th

from uavsb3 import A2CLSTM, ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.evaluation import evaluate
from uavsb3.schedulers.base import SB3Scheduler
from uavsb3.schedulers.heuristics import AlwaysServeScheduler, RandomScheduler

#: 6x6 field, 4 UAVs, d_a = 1, a 20 kJ battery that always-SERVE empties in 20 of the 200
#: slots, and 2 kJ/slot charging: coverage over the episode needs serve/charge cycles.
SCENARIO = dict(grid=(6, 6), n_uavs=4, uniform_demand=1, battery_kj=20.0, charge_kj=2.0,
                horizon=200, n_stations=4, slots=(2, 4))
EVAL_SEEDS = list(range(50_000, 50_008))
BUDGET = 300_000  # UAV-steps


@pytest.mark.slow
def test_a2c_lstm_beats_random_and_always_serve():
    n_threads = th.get_num_threads()
    th.set_num_threads(1)
    try:
        config = ScenarioConfig.preset("paper-uniform", **SCENARIO)
        # Paper learning rates, P, P', tau; a larger entropy bonus and batch keep exploring
        # long enough to find the charging stations (docs/a2c_lstm.md). The paper's penalty
        # form (use_masks=False), which this test was written and tuned for: since the shared
        # recurrent base, masks are on by default wherever the env offers them, and the
        # masked learner settles on the serve-then-rest attractor of the ladder's rung b
        # (docs/a2c_lstm.md, "The slow test's charge check"). SB3Scheduler evaluates a model
        # in the form it was trained in.
        model = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(config, n_envs=8, seed=0),
                        buffer_size=128, learning_starts=2_000, reward_scale=0.1,
                        ent_coef=0.1, n_step=10, batch_size=32, seed=0, use_masks=False,
                        policy_kwargs=dict(lstm_hidden_size=32))
        model.learn(BUDGET)
        coverage = {
            name: float(np.mean(evaluate(sched, config, EVAL_SEEDS).values("coverage_ratio")))
            for name, sched in (("a2c", SB3Scheduler(model, deterministic=False)),
                                ("random", RandomScheduler(seed=0)),
                                ("serve", AlwaysServeScheduler()))}
        charge = float(np.mean(evaluate(SB3Scheduler(model, deterministic=False), config,
                                        EVAL_SEEDS).values("share_charge")))
    finally:
        th.set_num_threads(n_threads)
    print(coverage, charge)
    assert coverage["a2c"] > coverage["random"] + 0.05, coverage
    assert coverage["a2c"] > 1.2 * coverage["serve"] + 0.02, coverage
    assert charge > 0.05  # it learned to recharge


@pytest.mark.slow
def test_a2c_lstm_learns_cartpole():
    # A sanity check of the algorithm itself on a standard task (terminations included): the
    # mean return of the last 20 episodes must clearly beat a random policy's (~22).
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env

    n_threads = th.get_num_threads()
    th.set_num_threads(1)
    try:
        env = sb3_make_vec_env("CartPole-v1", n_envs=8, seed=0)
        model = A2CLSTM("MlpLstmPolicy", env, buffer_size=200, trajectory_length=500,
                        learning_starts=1000, segment_length=8, burn_in=2,
                        learning_rate=1e-4, critic_learning_rate=2e-4, seed=0,
                        policy_kwargs=dict(lstm_hidden_size=32))
        model.learn(80_000)
    finally:
        th.set_num_threads(n_threads)
    recent = list(model._ep_return_buffer)[-20:]
    assert np.mean(recent) > 60, recent


@pytest.mark.slow
def test_the_one_liner():
    # Every default: 4 envs x 12 UAVs = 48 sub-envs, so one 1000-slot round is 48,000
    # UAV-steps; 50,000 finish the first round (48 episodes) with updates from 5,000 on.
    from uavsb3 import make_vec_env as uav_vec_env

    model = A2CLSTM("DualEnergyCnnLstmPolicy", uav_vec_env(ScenarioConfig.preset(
        "paper-uniform"), n_envs=4)).learn(50_000)
    assert model.num_timesteps >= 50_000 and model._n_updates > 0
    assert len(model._ep_info_buffers["coverage_ratio"]) >= 48  # one 1000-slot round

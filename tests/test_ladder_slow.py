"""The learning ladder (uavsb3.training.ladder, docs/a2c_lstm.md "What it learns"): each rung trains
A2CLSTM (masks on) on its scenario and checks its bar through ``uavsb3.evaluate`` on seeds
it never trained on. Slow: ``make test-slow`` (rung b, the longest, in ``make test-long``).

A rung whose bar the recipe does not reach yet is marked ``xfail`` with the measured gap, so
the suite says so every time it runs (and reports XPASS the day it is reached).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch as th

from uavsb3 import A2CLSTM, make_vec_env
from uavsb3.evaluation import evaluate
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.training.ladder import rung

POLICIES = Path(__file__).resolve().parents[1] / "policies"


@pytest.fixture(autouse=True)
def one_thread():
    n = th.get_num_threads()
    th.set_num_threads(1)
    yield
    th.set_num_threads(n)


def _train(config, steps: int, n_envs: int, **kw) -> A2CLSTM:
    # Replay ratio ~12 (8 updates of 64 x 15 steps per 10 slots of 64 envs): with the
    # default ratio of 1 the same budget makes ~100 updates and rung a is not learnt
    # (charging in 31 % of the episodes instead of 100 %; docs/a2c_lstm.md).
    model = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(config, n_envs=n_envs, seed=7),
                    learning_rate=3e-4, critic_learning_rate=6e-4, buffer_size=800,
                    batch_size=64, learning_starts=5_000, gradient_steps=8, gamma=0.99,
                    n_step=10, ent_coef=0.01, reward_scale=0.02, seed=0,
                    policy_kwargs=dict(lstm_hidden_size=32, branch_features_dim=32,
                                       conv_channels=(8, 16),
                                       features_extractor_kwargs=dict(
                                           branch_inputs="all",
                                           battery_encoding="thermometer")), **kw)
    return model.learn(steps)


@pytest.mark.slow
def test_rung_a_low_battery_station_in_view_it_flies_there_and_charges():
    config = rung("a", obs_own_action=True)
    model = _train(config, 100_000, n_envs=64)
    res = evaluate(PolicyScheduler(model.policy, deterministic=False), config,
                   list(range(60_000, 60_032)))
    charged = np.mean([r.metrics["share_charge"] > 0 for r in res.records])
    share = float(np.mean(res.values("share_charge")))
    print(f"rung a: episodes with a charge {charged:.3f}, charge share {share:.3f}")
    assert charged >= 0.8 and share >= 0.5


@pytest.mark.long  # 400k UAV-steps, ~12 min: make test-long
@pytest.mark.xfail(strict=False, reason="measured: the recipe from scratch does not reach "
                   "greedy on rung b yet (docs/a2c_lstm.md, 'The ladder')")
def test_rung_b_small_field_it_beats_greedy():
    config = rung("b", obs_own_action=True)
    model = _train(config, 400_000, n_envs=16)
    seeds = list(range(61_000, 61_016))
    ours = float(np.mean(evaluate(PolicyScheduler(model.policy, deterministic=False),
                                  config, seeds).values("coverage_ratio")))
    greedy = float(np.mean(evaluate(make_scheduler("greedy"), config, seeds)
                           .values("coverage_ratio")))
    print(f"rung b: A2CLSTM {ours:.4f} vs greedy {greedy:.4f}")
    assert ours >= greedy


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason="measured: the shipped paper-uniform policy stays "
                   "below EPG (docs/a2c_lstm.md, 'The ladder')")
def test_rung_c_shipped_uniform_policy_reaches_epg():
    from uavsb3 import load_policy

    path = POLICIES / "a2c_lstm-paper-uniform-U12-k1.zip"
    if not path.exists():
        pytest.skip(f"{path.name} not shipped")
    config = rung("c", obs_own_action=True)
    seeds = list(range(9_000, 9_020))
    ours = float(np.mean(evaluate(load_policy(path, config), config, seeds)
                         .values("coverage_ratio")))
    epg = float(np.mean(evaluate(make_scheduler("epg"), config, seeds)
                        .values("coverage_ratio")))
    print(f"rung c: shipped {ours:.4f} vs EPG {epg:.4f}")
    assert ours >= epg

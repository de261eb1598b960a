"""DRQN: sequence replay, burn-in, target updates, ε schedule, save/load, learn."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch as th
from helpers import assert_same_rollout
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure

from uavsb3 import DRQN
from uavsb3.algorithms.drqn.policies import DualEnergyQPolicy
from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.policies import DualEnergyCnnLstmPolicy

SMALL = {"lstm_hidden_size": 16, "branch_features_dim": 16, "conv_channels": (4, 8)}


def small_venv(horizon: int = 40, n_envs: int = 1, seed: int = 0):
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=horizon,
                                   initial_battery="random")
    return make_vec_env(config, n_envs=n_envs, seed=seed)


def make_model(venv=None, **kwargs) -> DRQN:
    kwargs = {"policy_kwargs": SMALL, "learning_starts": 10**9, "buffer_size": 4_000,
              "seed": 0, **kwargs}
    return DRQN("DualEnergyCnnLstmPolicy", venv if venv is not None else small_venv(), **kwargs)


def filled(model: DRQN, steps: int) -> DRQN:
    """Collect ``steps`` VecEnv steps without training."""
    model.learn(steps * model.n_envs)
    return model


# ---------------------------------------------------------------------- replay buffer
# (the shared trajectory replay itself: tests/test_recurrent_base.py)
def test_real_env_segments_stay_in_one_episode():
    horizon, p = 30, 20
    model = filled(make_model(small_venv(horizon=horizon), segment_length=p), 75)
    buf = model.replay_buffer
    # 2 finished episodes give horizon - P + 1 starts each; the running one (15 rows) none.
    assert buf.n_segments(p) == 2 * (horizon - p + 1) * model.n_envs
    assert sorted(buf.lengths[buf.lengths > 0].tolist()) == [15] * 4 + [30] * 8
    batch = buf.sample(200, p, np.random.default_rng(0))
    assert (batch.starts + p <= buf.lengths[batch.slots]).all()
    assert not batch.terminated.any()  # time-limit ends bootstrap


# ---------------------------------------------------------------------- burn-in
def reference_loss(model: DRQN, batch) -> th.Tensor:
    """The segment loss computed step by step, from the definition."""
    p, pb, gamma = model.segment_length, model.burn_in, model.gamma
    q_net, q_tgt = model.policy.q_net, model.policy.q_net_target
    obs = batch.observations
    with th.no_grad():
        st = (batch.h0, batch.c0)
        for k in range(pb):
            st = q_net(obs[k:k + 1], st)[1]
        st_t = (batch.h0, batch.c0)
        q_t = []
        for k in range(p + 1):
            q, st_t = q_tgt(obs[k:k + 1], st_t)
            q_t.append(q[0])
    losses = []
    for k in range(pb, p):
        q, st = q_net(obs[k:k + 1], st)
        q_sa = q[0].gather(1, batch.actions[k][:, None])[:, 0]
        q_next = q_t[k + 1]
        if batch.action_masks is not None:  # the max runs over the valid next actions
            q_next = q_next.masked_fill(~batch.action_masks[k + 1], -float("inf"))
        y = batch.rewards[k] + gamma * batch.bootstrap[k] * q_next.max(dim=1).values
        losses.append(th.nn.functional.smooth_l1_loss(q_sa, y, reduction="none"))
    return th.stack(losses).mean()


def test_loss_only_from_trained_steps_and_state_from_burn_in():
    model = filled(make_model(segment_length=8, burn_in=3), 40)
    batch = model.batch_to_tensors(model.replay_buffer.sample(4, 8, np.random.default_rng(0)))
    assert batch.action_masks is not None  # the UAV env offers masks: on by default
    loss, _ = model.segment_loss(batch)
    assert th.allclose(loss, reference_loss(model, batch), atol=1e-6)

    def loss_with(**changes):
        fields = {k: getattr(batch, k).clone() for k in
                  ("observations", "actions", "rewards", "bootstrap", "h0", "c0")}
        for name, fn in changes.items():
            fn(fields[name])
        return model.segment_loss(type(batch)(**fields, starts=batch.starts,
                                              action_masks=batch.action_masks))[0]

    def add_to(index, value):
        def fn(t):
            t[index] += value
        return fn

    def set_action(index):
        def fn(t):
            t[index] = (t[index] + 5) % 11
        return fn

    # Burn-in rewards and actions (steps 0..P'-1) do not enter the loss ...
    assert th.equal(loss_with(rewards=add_to(slice(0, 3), 100.0),
                              actions=set_action(slice(0, 3))), loss)
    # ... trained steps do, and burn-in observations / the stored state act through the state.
    assert not th.allclose(loss_with(rewards=add_to(3, 100.0)), loss)
    assert not th.allclose(loss_with(actions=set_action(5)), loss)
    # (exact comparison: at init the Q-values are only weakly sensitive to the state)
    assert not th.equal(loss_with(observations=add_to((1, slice(None), 0), 0.5)), loss)
    assert not th.equal(loss_with(h0=add_to(slice(None), 1.0)), loss)


def test_no_gradient_through_burn_in():
    model = filled(make_model(segment_length=8, burn_in=3), 40)
    batch = model.batch_to_tensors(model.replay_buffer.sample(4, 8, np.random.default_rng(1)))
    obs = batch.observations.clone().requires_grad_(True)
    fields = {k: getattr(batch, k) for k in ("actions", "rewards", "bootstrap", "h0", "c0")}
    loss, _ = model.segment_loss(type(batch)(observations=obs, starts=batch.starts, **fields))
    loss.backward()
    grad = obs.grad.abs().flatten(1).sum(1)
    assert th.all(grad[:3] == 0)  # burn-in steps: unrolled without gradient
    assert th.all(grad[3:8] > 0)  # trained steps


def test_n_step_target_by_hand():
    # n = 1 is the one-step DQN target; n = 3 sums three discounted rewards inside the segment
    # (fewer near its end), stops at a true termination and bootstraps from Q'(o_{k+m}).
    model = make_model(gamma=0.9)
    L, B = 6, 2
    gen = th.Generator().manual_seed(0)
    r, q = th.rand(L, B, generator=gen), th.rand(L, B, generator=gen)
    boot = th.ones(L, B)
    boot[2, 1] = 0.0  # step 2 of segment 1 ends its episode
    assert th.allclose(model.n_step_target(r, boot, q), r + 0.9 * boot * q)
    model.n_step = 3
    expected = th.zeros(L, B)
    for b in range(B):
        for k in range(L):
            ret, alive, m = 0.0, 1.0, min(3, L - k)
            for i in range(m):
                ret += alive * 0.9 ** i * r[k + i, b]
                alive *= boot[k + i, b]
            expected[k, b] = ret + alive * 0.9 ** m * q[k + m - 1, b]
    assert th.allclose(model.n_step_target(r, boot, q), expected, atol=1e-6)
    # the loss uses it (n = 3 and n = 1 give different losses on the same batch)
    model = filled(make_model(segment_length=8, burn_in=2, n_step=3), 40)
    batch = model.batch_to_tensors(model.replay_buffer.sample(4, 8, np.random.default_rng(2)))
    loss, _ = model.segment_loss(batch)
    model.n_step = 1
    one_step = model.segment_loss(batch)[0]
    assert not th.allclose(loss, one_step)
    with pytest.raises(ValueError, match="n_step"):
        make_model(n_step=0)


# ---------------------------------------------------------------------- target, ε
def test_hard_target_update_every_interval():
    model = filled(make_model(segment_length=8, burn_in=2, tau=1.0, target_update_interval=3),
                   30)
    online, target = model.policy.q_net, model.policy.q_net_target
    start = [p.clone() for p in target.parameters()]
    for step in range(1, 7):
        model.train(1, 4)
        same_as_start = all(th.equal(a, b) for a, b in zip(start, target.parameters(),
                                                             strict=True))
        synced = all(th.equal(a, b) for a, b in zip(online.parameters(), target.parameters(),
                                                     strict=True))
        if step % 3 == 0:
            assert synced, step
            start = [p.clone() for p in target.parameters()]
        else:
            assert same_as_start and not synced, step


def test_soft_target_update_is_polyak():
    model = filled(make_model(segment_length=8, burn_in=2, tau=0.1), 30)
    old = [p.clone() for p in model.policy.q_net_target.parameters()]
    model.train(1, 4)
    for o, t, q in zip(old, model.policy.q_net_target.parameters(),
                       model.policy.q_net.parameters(), strict=True):
        assert th.allclose(t, 0.1 * q + 0.9 * o, atol=1e-7)
    assert not model.policy.q_net_target.features_extractor.high_cnn[1].weight.requires_grad


def test_epsilon_schedule_and_exploration():
    class Record(BaseCallback):
        def __init__(self):
            super().__init__()
            self.eps = []

        def _on_step(self) -> bool:
            self.eps.append((self.model.num_timesteps, self.model.exploration_rate))
            return True

    model = make_model(exploration_fraction=0.5, exploration_initial_eps=1.0,
                       exploration_final_eps=0.1)
    total = 100 * model.n_envs
    rec = Record()
    model.learn(total, callback=rec)
    # The rate used at a step is the schedule at the progress before it.
    for i, (t, eps) in enumerate(rec.eps):
        prev = rec.eps[i - 1][0] if i else 0
        frac = prev / total
        expected = 0.1 if frac > 0.5 else 1.0 + frac * (0.1 - 1.0) / 0.5
        assert eps == pytest.approx(expected), t
    assert rec.eps[-1][1] == pytest.approx(0.1)
    # predict: greedy when deterministic, ε-greedy otherwise.
    obs = model.env.reset()
    greedy, _ = model.predict(obs, deterministic=True)
    model.exploration_rate = 0.0
    assert np.array_equal(model.predict(obs)[0], greedy)
    model.exploration_rate = 1.0
    draws = np.concatenate([model.predict(obs)[0] for _ in range(30)])
    assert len(np.unique(draws)) >= 8


# ---------------------------------------------------------------------- API
def test_q_values_follow_the_gate():
    model = make_model()
    q_net = model.policy.q_net
    rng = np.random.default_rng(0)
    obs = rng.random((4, 4, 9, 9)).astype(np.float32)
    obs[:, 3] = np.array([0.1, 0.1, 0.9, 0.9])[:, None, None]
    state = model.policy.initial_state(4)
    base = q_net(th.as_tensor(obs)[None], state)[0]
    for channel, unchanged in ((0, [0, 1]), (1, [2, 3])):
        changed = obs.copy()
        changed[:, channel] = rng.random((4, 9, 9))
        q = q_net(th.as_tensor(changed)[None], state)[0]
        for i in range(4):
            assert th.equal(q[0, i], base[0, i]) == (i in unchanged), (channel, i)


def test_save_load_round_trip(tmp_path):
    venv = small_venv()
    model = make_model(venv, policy_kwargs={**SMALL, "low_energy_threshold": 0.55},
                       segment_length=10, burn_in=4, double_q=True, learning_starts=100)
    model.learn(400)
    path = tmp_path / "drqn.zip"
    model.save(path)
    loaded = DRQN.load(path, env=venv)
    assert isinstance(loaded.policy, DualEnergyQPolicy)
    assert loaded.policy.low_energy_threshold == 0.55
    assert (loaded.segment_length, loaded.burn_in, loaded.double_q) == (10, 4, True)
    assert_same_rollout(model, loaded, venv)
    for a, b in zip(model.policy.q_net_target.parameters(),
                    loaded.policy.q_net_target.parameters(), strict=True):
        assert th.equal(a, b)
    loaded.learn(80, reset_num_timesteps=False)  # training goes on after loading


def test_short_learn_logs_fixed_tags(tmp_path):
    model = make_model(small_venv(horizon=32), learning_starts=128, segment_length=10,
                       burn_in=3)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(32 * 4 * 5, log_interval=1)
    assert model._n_updates > 0
    with open(tmp_path / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    for tag in ("train/loss", "train/q_mean", "rollout/ep_coverage_mean",
                "rollout/ep_rew_mean", "rollout/exploration_rate"):
        assert tag in last and np.isfinite(float(last[tag])), tag
    assert 0.0 <= float(last["rollout/ep_coverage_mean"]) <= 1.0
    assert float(last["rollout/ep_len_mean"]) == 32


def test_bad_arguments():
    venv = small_venv()
    with pytest.raises(ValueError, match="burn_in"):
        DRQN("DualEnergyCnnLstmPolicy", venv, segment_length=5, burn_in=5)
    with pytest.raises(ValueError, match="DualEnergyQPolicy"):
        DRQN(DualEnergyCnnLstmPolicy, venv)
    with pytest.raises(ValueError, match="tau"):
        DRQN("DualEnergyCnnLstmPolicy", venv, tau=0.0)
    with pytest.raises(ValueError, match="low_energy_threshold"):
        DRQN("DualEnergyCnnLstmPolicy", venv, policy_kwargs={"low_energy_threshold": -0.1})
    with pytest.raises(ValueError, match="state"):
        make_model(venv).predict(venv.reset(), state=(np.zeros((1, 2, 32)),) * 2)


@pytest.mark.slow
def test_drqn_learns_to_beat_random():
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=64)
    model = DRQN("DualEnergyCnnLstmPolicy", make_vec_env(config, n_envs=2, seed=0),
                 learning_starts=1_000, buffer_size=50_000, exploration_fraction=0.3, seed=0)
    # Measured: 15,000 UAV-steps cover 0.175 against random's 0.002 (30,000: 0.150), the bar
    # being random + 0.05.
    model.learn(15_000)

    def coverage(act) -> float:
        venv = make_vec_env(config, n_envs=4, seed=100)
        obs, covs = venv.reset(), []
        state, start = None, np.ones(venv.num_envs, dtype=bool)
        for _ in range(256):
            actions, state = act(obs, state, start)
            obs, _, start, infos = venv.step(actions)
            covs.extend(infos[i]["coverage_ratio"] for i in np.flatnonzero(start))
        return float(np.mean(covs))

    rng = np.random.default_rng(0)
    random_cov = coverage(lambda o, s, e: (rng.integers(11, size=len(o)), None))
    trained_cov = coverage(lambda o, s, e: model.predict(o, state=s, episode_start=e,
                                                         deterministic=True))
    assert trained_cov > random_cov + 0.05, (trained_cov, random_cov)

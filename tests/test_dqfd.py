"""DRQN from demonstrations (DQfD, Hester et al. 2018): the large-margin loss by hand, the
combined loss, pre-training on a trivial demonstrator, the mixed batches of ``learn`` and the
demonstration collection of :mod:`uavsb3.training.dqfd`."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.logger import configure

from uavsb3 import DRQN
from uavsb3.algorithms.drqn.drqn import concat_batches, large_margin_loss
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, REST, SERVE
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.training.dqfd import DemoSettings, collect_demonstrations, demo_field_seeds

SMALL = {"lstm_hidden_size": 16, "branch_features_dim": 16, "conv_channels": (4, 8)}


def small_config(horizon: int = 40) -> ScenarioConfig:
    return ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=horizon,
                                 initial_battery="random")


def make_model(horizon: int = 40, **kwargs) -> DRQN:
    kwargs = {"policy_kwargs": SMALL, "learning_starts": 10**9, "buffer_size": 4_000,
              "seed": 0, "segment_length": 10, "burn_in": 2, "batch_size": 8, **kwargs}
    return DRQN("DualEnergyCnnLstmPolicy",
                make_vec_env(small_config(horizon), n_envs=1, seed=0), **kwargs)


# ---------------------------------------------------------------------- the loss by hand
def test_large_margin_loss_by_hand():
    # J_E = max_a [Q(o, a) + l(a_E, a)] - Q(o, a_E), l = 0.8 for a != a_E, 0 for a_E.
    q = th.tensor([[1.0, 2.0, 0.5, 3.0],    # a_E = 1; action 3 (Q 3.0) masked
                   [0.0, 0.0, 1.0, 0.0],    # a_E = 0; all valid
                   [5.0, 1.0, 1.0, 1.0]])   # a_E = 0 beats every other action by > 0.8
    a_e = th.tensor([1, 0, 0])
    valid = th.tensor([[True, True, True, False],
                       [True, True, True, True],
                       [True, True, True, True]])
    # row 0: max(1 + .8, 2, .5 + .8) - 2 = 0 (without the mask: 3 + .8 - 2 = 1.8)
    # row 1: max(0, .8, 1.8, .8) - 0 = 1.8
    # row 2: max(5, 1.8, 1.8, 1.8) - 5 = 0
    got = large_margin_loss(q, a_e, 0.8, valid)
    assert th.allclose(got, th.tensor([0.0, 1.8, 0.0]))
    assert th.allclose(large_margin_loss(q, a_e, 0.8), th.tensor([1.8, 1.8, 0.0]))
    # A masked action never counts, whatever its Q-value.
    q_big = q.clone()
    q_big[0, 3] = 1e6
    assert th.allclose(large_margin_loss(q_big, a_e, 0.8, valid), got)
    # The demonstrated action itself always counts (J_E >= 0), even if masked there: with
    # every action masked only a_E is left, J_E = 0; with only action 3 valid, 3.8 - 2.
    none = th.zeros_like(valid[:1])
    assert float(large_margin_loss(q[:1], a_e[:1], 0.8, none)) == pytest.approx(0.0)
    assert float(large_margin_loss(q[:1], a_e[:1], 0.8, ~valid[:1])) == pytest.approx(1.8)
    with pytest.raises(ValueError, match="margin"):
        large_margin_loss(q, a_e, -0.1)


def demo_buffer(model: DRQN, n_steps: int, action: int = REST) -> TrajectoryReplayBuffer:
    """A trivial demonstrator: every UAV takes ``action`` every slot (zero-state LSTM)."""
    venv = make_vec_env(small_config(), n_envs=1, seed=123)
    n = venv.num_envs
    buf = TrajectoryReplayBuffer(2 * n, n_steps, model.observation_space, model.action_space,
                                 model._state_shapes(), n, n_action_masks=N_ACTIONS)
    obs = venv.reset()
    masks = venv.action_masks().copy()
    zeros = [np.zeros((1, n, 32), dtype=np.float32)] * 2
    for _ in range(n_steps):
        actions = np.full(n, action)
        new_obs, rewards, dones, _ = venv.step(actions)
        new_masks = venv.action_masks().copy()
        buf.add(obs, new_obs, actions, rewards, np.zeros(n, bool), dones, zeros, masks,
                new_masks)
        obs, masks = new_obs, new_masks
    return buf


def test_dqfd_loss_is_td_plus_margin_on_demo_segments_plus_l2():
    model = make_model(demo_l2=1e-3, demo_weight=0.5, demo_margin=0.8)
    buf = demo_buffer(model, 30)
    model.set_demonstrations(buf)
    model.refresh_demonstration_states()
    raw = buf.sample(6, model.segment_length, np.random.default_rng(0))
    batch = model.batch_to_tensors(raw)
    demo = th.tensor([False, True, False, True, True, False])
    total, parts, _ = model.dqfd_loss(batch, demo)
    q, target = model.segment_q(batch)
    pb = model.burn_in
    q_sa = q.gather(2, batch.actions[pb:, :, None])[..., 0]
    td = th.nn.functional.smooth_l1_loss(q_sa, target)
    margin = large_margin_loss(q[:, demo], batch.actions[pb:, demo], 0.8,
                               batch.action_masks[pb:model.segment_length][:, demo]).mean()
    l2 = sum(w.pow(2).sum() for w in model.policy.q_net.parameters())
    assert th.allclose(parts["td"], td)
    assert th.allclose(parts["margin"], margin)
    assert th.allclose(total, td + 0.5 * margin + 1e-3 * l2)
    # Without demonstration segments there is no margin term.
    _, parts0, _ = model.dqfd_loss(batch, th.zeros(6, dtype=th.bool))
    assert float(parts0["margin"]) == 0.0
    # Two batches of segments concatenate along the batch axis.
    both = concat_batches(raw, raw)
    assert both.observations.shape[0] == 12 and both.states[0].shape[1] == 12


def test_class_weights_of_the_margin_loss_by_hand():
    # freq(REST) = 3/4, freq(SERVE) = 1/4; power 1: w ~ 1/freq, normalised to mean 1 over the
    # transitions: w = [2/3, 2] (3/4 * 2/3 + 1/4 * 2 = 1); the margin term is their mean.
    model = make_model(demo_class_power=1.0)
    buf = demo_buffer(model, 40, action=REST)
    buf.actions[:, :10] = SERVE
    model.set_demonstrations(buf)
    w = model._demo_action_weights
    assert th.allclose(w[[REST, SERVE]], th.tensor([2 / 3, 2.0]))
    assert float(w[2:].abs().sum()) == 0.0  # never demonstrated
    batch = model.batch_to_tensors(buf.sample(5, model.segment_length,
                                              np.random.default_rng(1)))
    demo = th.ones(5, dtype=th.bool)
    _, parts, _ = model.dqfd_loss(batch, demo)
    q, _ = model.segment_q(batch)
    a_e = batch.actions[model.burn_in:]
    per = large_margin_loss(q, a_e, model.demo_margin,
                            batch.action_masks[model.burn_in:model.segment_length])
    assert th.allclose(parts["margin"], (w[a_e] * per).mean())
    assert make_model().demo_action_weights(buf) is None  # power 0: DQfD's plain loss


def test_pretraining_raises_q_of_the_demonstrated_action():
    th.manual_seed(0)
    model = make_model(learning_rate=3e-3)
    buf = demo_buffer(model, 40, action=REST)
    model.set_demonstrations(buf)
    model.refresh_demonstration_states()
    obs = th.as_tensor(buf.observations[:4, :40]).swapaxes(0, 1)  # (T, B, ...)
    valid = th.as_tensor(buf.action_masks[:4, :40]).swapaxes(0, 1)

    def gap() -> th.Tensor:
        """Q(REST) - best other valid Q at every demonstration observation."""
        with th.no_grad():
            q = model.policy.q_net(obs, model.policy.initial_state(4))[0]
        others = th.where(valid, q, -th.inf)
        others[..., REST] = -th.inf
        return q[..., REST] - others.max(dim=-1).values

    before = gap()
    stats = model.pretrain(150)
    after = gap()
    assert np.isfinite(stats["loss"]) and stats["margin"] >= 0
    assert float(after.min()) > 0, "REST should be the greedy valid action everywhere"
    assert float(after.mean()) > float(before.mean())


def test_learn_mixes_demonstration_segments(tmp_path):
    model = make_model(horizon=32, learning_starts=128, demo_fraction=0.5)
    model.set_demonstrations(demo_buffer(model, 30))
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(32 * 4 * 3, log_interval=1)
    assert model._n_updates > 0
    with open(tmp_path / "progress.csv") as f:
        last = list(csv.DictReader(f))[-1]
    for tag in ("train/td_loss", "train/margin_loss", "train/loss"):
        assert tag in last and np.isfinite(float(last[tag])), tag
    assert model._n_demo_segments(8) == 4


def test_demonstrations_store_the_envs_rewards_and_the_teachers_actions():
    model = make_model(reward_scale=2.0)
    config = small_config()
    buf, score = collect_demonstrations(model, config, [7, 8], teacher="greedy")
    assert buf.n_transitions == 2 * 4 * 40 and sorted(set(buf.lengths)) == [0, 40]
    assert 0 < score["coverage_ratio"] <= 1
    # The stored rewards are the env's for the stored actions (times reward_scale).
    venv = make_vec_env(config, n_envs=1, seed=7)
    venv.reset()
    slots = np.arange(4)  # field 7's UAVs
    rewards = []
    for t in range(40):
        _, r, _, _ = venv.step(buf.actions[slots, t])
        rewards.append(r)
    assert np.allclose(np.stack(rewards, 1), buf.rewards[slots, :40] / 2.0, atol=1e-6)
    assert not buf.terminated.any()  # the time limit bootstraps


def test_bad_demonstration_inputs():
    model = make_model()
    with pytest.raises(ValueError, match="demo_margin"):
        make_model(demo_margin=-1.0)
    with pytest.raises(ValueError, match="demo_fraction"):
        make_model(demo_fraction=1.5)
    with pytest.raises(ValueError, match="demonstrations"):
        model.pretrain(1)
    with pytest.raises(ValueError, match="buffer"):
        model.set_demonstrations("not a buffer")
    with pytest.raises(ValueError, match="teacher"):
        DemoSettings(teacher="random")
    with pytest.raises(ValueError, match="seed"):
        DemoSettings(seed=0)
    with pytest.raises(ValueError, match="eval_seeds"):
        DemoSettings(eval_seeds=())
    assert demo_field_seeds(2, 3) == [200000, 200001, 200002]
    assert DemoSettings(eval_seeds="500-507").eval_seeds == tuple(range(500, 508))

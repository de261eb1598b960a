"""DRQN from demonstrations (DQfD, Hester et al. 2018): the large-margin loss by hand, the
combined loss, pre-training on a trivial demonstrator, the mixed batches of ``learn`` and the
demonstration collection of :mod:`uavsb3.training.dqfd`; the DAgger-style demonstrations
(executed by the DRQN, labelled by EPG), the margin loss on their labels, the buffer merge and
the DAgger rounds of the pre-training."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.logger import configure

from uavsb3 import DRQN
from uavsb3.algorithms.drqn.drqn import concat_batches, large_margin_loss
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE, UAVSim
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import load_policy
from uavsb3.training.dqfd import (
    DemoSettings,
    collect_demonstrations,
    dagger_field_seeds,
    demo_field_seeds,
    greedy_scores,
    label_agreement,
    pretrain_from_demonstrations,
)

#: A shipped decentralised student as a demonstrator: it observes its last action (5
#: channels), the small DRQN below does not (4).
STUDENT = Path(__file__).resolve().parents[1] / "policies" / "mlp_dagger-paper-uniform-U12-k1.zip"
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


def demo_buffer(model: DRQN, n_steps: int, action: int = REST, label: int | None = None,
                ) -> TrajectoryReplayBuffer:
    """A trivial demonstrator: every UAV takes ``action`` every slot (zero-state LSTM); with
    ``label``, the buffer stores labels and every label is ``label``."""
    venv = make_vec_env(small_config(), n_envs=1, seed=123)
    n = venv.num_envs
    buf = TrajectoryReplayBuffer(2 * n, n_steps, model.observation_space, model.action_space,
                                 model._state_shapes(), n, n_action_masks=N_ACTIONS,
                                 store_labels=label is not None)
    obs = venv.reset()
    masks = venv.action_masks().copy()
    zeros = [np.zeros((1, n, 32), dtype=np.float32)] * 2
    labels = None if label is None else np.full(n, label)
    for _ in range(n_steps):
        actions = np.full(n, action)
        new_obs, rewards, dones, _ = venv.step(actions)
        new_masks = venv.action_masks().copy()
        buf.add(obs, new_obs, actions, rewards, np.zeros(n, bool), dones, zeros, masks,
                new_masks, labels=labels)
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


# ---------------------------------------------------------------- DAgger-style demonstrations
def greedy_along(model: DRQN, buf: TrajectoryReplayBuffer, slots: np.ndarray, T: int
                 ) -> np.ndarray:
    """The model's greedy masked actions ``(len(slots), T)`` along stored trajectories, its
    LSTM unrolled from zero (what it executes when deployed)."""
    obs = th.as_tensor(buf.observations[slots, :T]).swapaxes(0, 1)
    with th.no_grad():
        q = model.policy.q_net(obs, model.policy.initial_state(len(slots)))[0].numpy()
    valid = np.swapaxes(buf.action_masks[slots, :T], 0, 1)
    return np.where(valid, q, -np.inf).argmax(axis=2).T


def test_dagger_demonstrations_execute_the_drqn_and_store_epgs_labels():
    model = make_model(reward_scale=2.0)
    config = small_config()
    seeds = [7, 8]
    stats = {}
    buf, score = collect_demonstrations(model, config, seeds, teacher="epg", beta=0.0,
                                        stats=stats)
    U, T = config.n_uavs, config.horizon
    slots = np.arange(len(seeds) * U)  # field e's UAV u: slot e * U + u
    assert buf.labels is not None and buf.n_transitions == len(slots) * T
    assert stats["learner_fields"] == seeds and stats["teacher_fields"] == []
    # Executed: the DRQN's own greedy masked action on its own observation.
    assert np.array_equal(buf.actions[slots, :T], greedy_along(model, buf, slots, T))
    # Labels: EPG's action at each of those states, EPG told what was executed each slot.
    sim = UAVSim(config, n_envs=len(seeds))
    sim.reset(seeds=seeds)
    rule = make_scheduler("epg")
    rule.reset(len(seeds), seeds=seeds, config=config)
    executed = buf.actions[slots, :T].reshape(len(seeds), U, T)
    labels = buf.labels[slots, :T].reshape(len(seeds), U, T)
    rewards = []
    for t in range(T):
        assert np.allclose(sim.observe().reshape(len(slots), -1),
                           buf.observations[slots, t].reshape(len(slots), -1))
        assert np.array_equal(rule.act(None, sim), labels[:, :, t]), t
        rule._standing = executed[:, :, t].copy()
        rewards.append(sim.step(executed[:, :, t]).rewards.reshape(-1))
    # TD's data: the executed actions' rewards (times reward_scale).
    assert np.allclose(np.stack(rewards, 1), buf.rewards[slots, :T] / 2.0, atol=1e-6)
    # An untrained DRQN and EPG disagree, and the stored labels say where.
    differ = labels != executed
    assert differ.any() and not differ.all()
    agree = stats["agreement"]["learner_executed"]
    assert agree["all"]["labels"] == differ.size
    assert agree["all"]["agree"] == pytest.approx(1 - differ.mean(), abs=1e-4)
    assert 0 <= score["coverage_ratio"] <= 1


def test_beta_one_reproduces_the_teachers_own_demonstrations():
    model = make_model()
    config = small_config()
    seeds = [7, 8]
    buf, score = collect_demonstrations(model, config, seeds, teacher="epg", beta=1.0)
    assert buf.labels is None  # the executed actions are the labels
    # EPG playing the fields itself, step by step.
    sim = UAVSim(config, n_envs=2)
    sim.reset(seeds=seeds)
    rule = make_scheduler("epg")
    rule.reset(2, seeds=seeds, config=config)
    slots = np.arange(2 * config.n_uavs)
    for t in range(config.horizon):
        assert np.array_equal(sim.observe().reshape(len(slots), -1),
                              buf.observations[slots, t].reshape(len(slots), -1))
        actions = rule.act(None, sim)
        assert np.array_equal(actions.reshape(-1), buf.actions[slots, t]), t
        assert np.allclose(sim.step(actions).rewards.reshape(-1), buf.rewards[slots, t],
                           atol=1e-6)
    assert score["coverage_ratio"] == pytest.approx(
        np.mean([sim.episode_metrics(e)["coverage_ratio"] for e in range(2)]))
    # The default is beta = 1: the demonstrations of the dqfd recipe.
    again, _ = collect_demonstrations(model, config, seeds, teacher="epg")
    assert np.array_equal(again.actions, buf.actions)
    assert np.array_equal(again.observations, buf.observations)
    assert np.array_equal(again.states[0], buf.states[0])
    # A beta-mix: the fields EPG executes carry labels equal to the executed actions, the
    # others the DRQN's greedy actions.
    stats = {}
    mixed, _ = collect_demonstrations(model, config, [7, 8, 9, 10], teacher="epg", beta=0.5,
                                      rng=np.random.default_rng(3), stats=stats)
    assert stats["teacher_fields"] and stats["learner_fields"]
    U, T = config.n_uavs, config.horizon
    for e, seed in enumerate([7, 8, 9, 10]):
        sl = np.arange(e * U, (e + 1) * U)
        same = np.array_equal(mixed.labels[sl, :T], mixed.actions[sl, :T])
        if seed in stats["teacher_fields"]:
            assert same, seed
        else:
            assert np.array_equal(mixed.actions[sl, :T], greedy_along(model, mixed, sl, T))


def labelled_buffer(model: DRQN, n_steps: int, action: int, label: int
                    ) -> TrajectoryReplayBuffer:
    """Every UAV executes ``action`` every slot; the stored label is ``label``."""
    return demo_buffer(model, n_steps, action, label=label)


def test_the_margin_loss_uses_the_label_and_td_the_executed_action():
    model = make_model(demo_margin=0.8, demo_weight=1.0)
    buf = labelled_buffer(model, 30, action=REST, label=SERVE)
    model.set_demonstrations(buf)
    raw = buf.sample(4, model.segment_length, np.random.default_rng(0))
    assert (raw.actions == REST).all() and (raw.labels == SERVE).all()
    batch = model.batch_to_tensors(raw)
    demo = th.ones(4, dtype=th.bool)
    _, parts, q_sa = model.dqfd_loss(batch, demo)
    q, target = model.segment_q(batch)
    pb = model.burn_in
    valid = batch.action_masks[pb:model.segment_length]
    # By hand: J_E = max_{a valid or a = SERVE} [Q(o, a) + 0.8 (a != SERVE)] - Q(o, SERVE).
    bonus = th.full((N_ACTIONS,), 0.8)
    bonus[SERVE] = 0.0
    scores = th.where(valid | (th.arange(N_ACTIONS) == SERVE), q + bonus, -th.inf)
    by_hand = (scores.max(dim=-1).values - q[..., SERVE]).mean()
    assert th.allclose(parts["margin"], by_hand)
    # Not the margin of the executed action REST.
    scores_rest = th.where(valid | (th.arange(N_ACTIONS) == REST),
                           q + 0.8 * (th.arange(N_ACTIONS) != REST), -th.inf)
    on_rest = (scores_rest.max(dim=-1).values - q[..., REST]).mean()
    assert not th.allclose(parts["margin"], on_rest)
    # TD: the executed action REST.
    assert th.allclose(q_sa, q[..., REST])
    assert th.allclose(parts["td"], th.nn.functional.smooth_l1_loss(q[..., REST], target))
    # The class weights count the labels (all SERVE), not the executed actions.
    weighted = make_model(demo_class_power=0.5)
    weighted.set_demonstrations(buf)
    w = weighted._demo_action_weights
    assert float(w[SERVE]) == pytest.approx(1.0) and float(w[REST]) == 0.0
    # A mixed batch: self-generated segments (no labels) keep their actions as labels.
    both = concat_batches(buf.sample(2, 10, np.random.default_rng(1))._replace(labels=None),
                          raw)
    assert (both.labels[:2] == REST).all() and (both.labels[2:] == SERVE).all()


def test_concatenated_buffers_hold_every_trajectory_and_labels():
    model = make_model()
    plain = demo_buffer(model, 30, action=REST)
    labelled = labelled_buffer(model, 30, action=REST, label=CHARGE)
    merged = TrajectoryReplayBuffer.concatenate([plain, labelled])
    n_plain, n_lab = int((plain.lengths > 0).sum()), int((labelled.lengths > 0).sum())
    assert merged.n_transitions == plain.n_transitions + labelled.n_transitions
    assert merged.n_trajectories == n_plain + n_lab + 1 and merged.lengths[-1] == 0
    kept = np.flatnonzero(plain.lengths > 0)
    assert np.array_equal(merged.observations[:n_plain], plain.observations[kept])
    assert np.array_equal(merged.action_masks[:n_plain], plain.action_masks[kept])
    assert np.array_equal(merged.states[1][:n_plain], plain.states[1][kept])
    # The plain buffer's labels are its actions; the labelled one's its labels.
    assert (merged.labels[:n_plain, :30] == REST).all()
    assert (merged.labels[n_plain:n_plain + n_lab, :30] == CHARGE).all()
    assert (merged.actions[n_plain:n_plain + n_lab, :30] == REST).all()
    seg = merged.sample(16, 10, np.random.default_rng(0))
    assert seg.labels.shape == seg.actions.shape and (seg.slots < n_plain + n_lab).all()
    model.set_demonstrations(merged)  # fits the model
    model.pretrain(2)
    other = TrajectoryReplayBuffer(2, 20, model.observation_space, model.action_space,
                                   model._state_shapes(), 1)
    with pytest.raises(ValueError, match="max_length"):
        TrajectoryReplayBuffer.concatenate([plain, other])
    with pytest.raises(ValueError, match="buffers"):
        TrajectoryReplayBuffer.concatenate([])


def test_label_agreement_by_class_by_hand():
    labels = np.array([REST, SERVE, SERVE, CHARGE, 3, 4, 4])
    greedy = np.array([REST, SERVE, REST, SERVE, 3, 5, SERVE])
    returning = np.array([0, 0, 0, 0, 1, 1, 0], dtype=bool)
    got = label_agreement(labels, greedy, returning)
    assert got["all"] == {"labels": 7, "agree": round(3 / 7, 4)}
    assert got["serve"] == {"labels": 2, "agree": 0.5}
    assert got["charge"] == {"labels": 1, "agree": 0.0}
    assert got["fly"] == {"labels": 3, "agree": round(1 / 3, 4)}  # the direction counts
    assert got["fly_to_station"] == {"labels": 2, "agree": 0.5}
    assert label_agreement(np.array([SERVE]), np.array([SERVE]))["rest"] == {
        "labels": 0, "agree": None}


def test_dagger_rounds_aggregate_fields_and_keep_the_best_over_rounds():
    th.manual_seed(0)
    model = make_model(learning_rate=3e-3, demo_class_power=0.5)
    config = small_config()
    settings = DemoSettings(n_envs=2, pretrain_steps=20, eval_every=10, eval_seeds="500-501",
                            dagger_rounds=2, dagger_fields=2, dagger_steps=20)
    lines = []
    record = pretrain_from_demonstrations(model, config, settings, log=lines.append)
    per_field = config.n_uavs * config.horizon
    assert record["demo_transitions"] == (2 + 2 + 2) * per_field
    assert model.demo_buffer.labels is not None
    assert model.demo_buffer.n_transitions == 6 * per_field
    rounds = record["dagger"]["rounds"]
    assert [r["fields"] for r in rounds] == ["100002-100003", "100004-100005"]
    assert all(r["learner_fields"] == 2 and r["teacher_fields"] == 0 for r in rounds)
    assert record["dagger"]["kept_on_new_fields"]["fields"] == "100006-100007"
    curve = record["curve"]
    assert [pt["gradient_steps"] for pt in curve] == [0, 10, 20, 30, 40, 50, 60]
    assert [pt["round"] for pt in curve] == [0, 0, 0, 1, 1, 2, 2]
    # The kept weights are the first best measurement over every round, and they score it.
    best = max(curve, key=lambda pt: pt["coverage_ratio"])
    assert record["kept_gradient_steps"] == best["gradient_steps"]
    assert record["dagger"]["kept_round"] == best["round"]
    assert greedy_scores(model, config, settings.eval_seeds)["coverage_ratio"] == \
        best["coverage_ratio"]
    assert "2 DAgger rounds of 2 fields" in record["dagger"]["description"]
    assert any(line.startswith("dagger round 2") for line in lines)


def test_bad_dagger_settings_name_the_field():
    for kwargs, field in (({"dagger_rounds": -1}, "dagger_rounds"),
                          ({"dagger_rounds": 1.5}, "dagger_rounds"),
                          ({"dagger_fields": 0}, "dagger_fields"),
                          ({"dagger_fields": 1001}, "dagger_fields"),
                          ({"dagger_steps": 0}, "dagger_steps"),
                          ({"dagger_beta": 1.5}, "dagger_beta"),
                          ({"dagger_beta": "half"}, "dagger_beta"),
                          ({"dagger_beta": True}, "dagger_beta"),
                          ({"teacher": "greedy", "dagger_rounds": 1}, "teacher"),
                          ({"n_envs": 1000, "dagger_rounds": 100, "dagger_fields": 1000},
                           "dagger_rounds")):
        with pytest.raises(ValueError, match=field):
            DemoSettings(**kwargs)
    # The greedy rule may add demonstrations it executes itself (beta = 1).
    assert DemoSettings(teacher="greedy", dagger_rounds=1, dagger_beta=1.0).dagger_rounds == 1
    assert dagger_field_seeds(1, 16, 8, 2) == list(range(100024, 100032))
    assert DemoSettings(n_envs=16, dagger_fields=8).dagger_seeds(1)[0] == 100016
    with pytest.raises(ValueError, match="round_"):
        dagger_field_seeds(1, 16, 8, 0)
    model = make_model()
    with pytest.raises(ValueError, match="beta"):
        collect_demonstrations(model, small_config(), [7], beta=1.5)
    with pytest.raises(ValueError, match="teacher"):
        collect_demonstrations(model, small_config(), [7], teacher="greedy", beta=0.5)
    plain = TrajectoryReplayBuffer(2, 5, model.observation_space, model.action_space,
                                   model._state_shapes(), 1)
    with pytest.raises(ValueError, match="labels"):
        plain.add(np.zeros((1, *plain.obs_shape)), np.zeros((1, *plain.obs_shape)), [0], [0.0],
                  [False], [False], [np.zeros((1, 1, 32))] * 2, labels=[1])
    with pytest.raises(ValueError, match="store_labels"):
        TrajectoryReplayBuffer(2, 5, model.observation_space, model.action_space,
                               model._state_shapes(), 1, store_labels="yes")


def test_the_dqfd_dagger_recipe_trains_drqn_and_its_card_names_the_rounds(tmp_path,
                                                                          monkeypatch):

    from uavsb3.training import ship
    from uavsb3.training.ship import RECIPES, ShipJob

    job = ShipJob(preset="paper-uniform", charge_kj=1, algo="a2c_lstm", recipe="dqfd_dagger")
    with pytest.raises(ValueError, match="algo"):
        RECIPES["dqfd_dagger"](job, tmp_path / "run")
    assert not (tmp_path / "run").exists()
    seen = {}

    def fake_rl(job, run_dir):
        seen["options"] = dict(job.options)
        return run_dir

    monkeypatch.setattr(ship, "_rl_recipe", fake_rl)
    job = ShipJob(preset="paper-uniform", charge_kj=1, algo="drqn", recipe="dqfd_dagger")
    RECIPES["dqfd_dagger"](job, tmp_path / "run")
    assert seen["options"] == {"warm_start": "epg", "hyperparams_entry": "dqfd_dagger"}


def test_a_dqfd_runs_sentence_names_its_dagger_rounds_when_it_had_some():
    from uavsb3.training.run import dqfd_description

    demo = DemoSettings(n_envs=16, pretrain_steps=3000, dagger_rounds=2)
    record = {"demo_fields": "100000-100015", "kept_gradient_steps": 4000,
              "monitor_seeds": "500-507"}
    assert dqfd_description(demo, record, 0.8) == (
        "DQfD from epg demonstrations (16 fields, seeds 100000-100015; the weights after 4000 "
        "of 3000 pre-training gradient steps, best on seeds 500-507; margin 0.8)")
    # With DAgger rounds, the 4000 steps are 3000 + 1000 of a round: the rounds' sentence.
    record["dagger"] = {"description": "DQfD from epg demonstrations (...), then 2 DAgger "
                                       "rounds ...; the weights after 4000 gradient steps "
                                       "(round 1), best on seeds 500-507"}
    assert dqfd_description(demo, record, 0.8) == record["dagger"]["description"] + \
        " (margin 0.8)"


# ------------------------------------------------------- a shipped policy as the demonstrator
def test_a_shipped_policy_demonstrates_on_its_own_observation():
    model = make_model()
    config = small_config()
    seeds = [7, 8]
    teacher = str(STUDENT)
    buf, score = collect_demonstrations(model, config, seeds, teacher=teacher)
    assert buf.labels is None
    # The policy playing the fields itself, observing its own channels of the same sim; the
    # buffer holds the DRQN's observations of those states.
    policy = load_policy(STUDENT, config)
    sees = observed_config(policy, config)
    assert sees != config and sees.obs_last_action and not config.obs_last_action
    sim = UAVSim(config, n_envs=2)
    sim.reset(seeds=seeds)
    policy.reset(2, seeds=seeds, config=sees)
    slots = np.arange(2 * config.n_uavs)
    for t in range(config.horizon):
        assert np.array_equal(sim.observe().reshape(len(slots), -1),
                              buf.observations[slots, t].reshape(len(slots), -1))
        actions = policy.act(sim.observe(as_config=sees), sim)
        assert np.array_equal(actions.reshape(-1), buf.actions[slots, t]), t
        sim.step(actions)
    assert score["coverage_ratio"] == pytest.approx(
        np.mean([sim.episode_metrics(e)["coverage_ratio"] for e in range(2)]))
    # It labels the DRQN's own states too (it needs nothing but its observation).
    stats = {}
    dagger, _ = collect_demonstrations(model, config, seeds, teacher=teacher, beta=0.0,
                                       stats=stats)
    assert stats["learner_fields"] == seeds and dagger.labels is not None
    executed, labels = dagger.actions[slots, :config.horizon], dagger.labels[slots, :config.horizon]
    assert (executed != labels).any() and (executed == labels).any()
    assert DemoSettings(teacher=teacher, dagger_rounds=1).teacher == teacher


def test_a_demonstrator_that_is_not_a_shipped_policy_is_refused(tmp_path):
    for bad in (str(tmp_path / "missing.zip"), str(STUDENT.with_suffix(".json")), 3):
        with pytest.raises(ValueError, match="teacher: expected one of"):
            DemoSettings(teacher=bad)
    # A zip without its card beside it.
    lone = tmp_path / "lone.zip"
    lone.write_bytes(STUDENT.read_bytes())
    with pytest.raises(ValueError, match="card beside it"):
        DemoSettings(teacher=str(lone))
    # The greedy rule cannot label states another executor reached.
    with pytest.raises(ValueError, match="teacher: labelling"):
        collect_demonstrations(make_model(), small_config(), [7], teacher="greedy", beta=0.0)


def test_dqfd_settings_from_a_mapping_refuse_unknown_and_idle_keys():
    """A run's warm_start mapping: a key that is no DemoSettings field, or a DAgger-round
    field without DAgger rounds (read by nothing), names itself; with rounds it counts."""
    from uavsb3.training.dqfd import demo_settings

    with pytest.raises(ValueError, match=r"warm_start.roundz: not a DQfD setting"):
        demo_settings({"roundz": 1})
    with pytest.raises(ValueError, match=r"warm_start.dagger_fields, warm_start.dagger_beta: "
                                         r"read only by DAgger rounds, and dagger_rounds is 0"):
        demo_settings({"dagger_fields": 4, "dagger_beta": 0.5})
    assert demo_settings({"dagger_rounds": 1, "dagger_fields": 4}).dagger_fields == 4
    assert demo_settings({"pretrain_steps": 5}) == DemoSettings(pretrain_steps=5)
    with pytest.raises(ValueError, match="warm_start: expected a mapping"):
        demo_settings("epg")

"""DualEnergyCnnLstmPolicy and its trunk: gating, state layout, RecurrentPPO training, save/load."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from helpers import assert_same_rollout
from sb3_contrib import RecurrentPPO
from sb3_contrib.common.recurrent.type_aliases import RNNStates

from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.policies import (
    DualEnergyCnnLstmPolicy,
    DualEnergyExtractor,
    DualLSTM,
    GatedHead,
    policy_aliases,
)
from uavsb3.policies.trunk import battery_of

OBS_SPACE = spaces.Box(0.0, 1.0, (4, 9, 9), np.float32)
ACT_SPACE = spaces.Discrete(11)
H = 16  # small LSTM for the unit tests


def make_policy(**kwargs) -> DualEnergyCnnLstmPolicy:
    th.manual_seed(0)
    kwargs = {"lstm_hidden_size": H, "branch_features_dim": 24, "ortho_init": False, **kwargs}
    return DualEnergyCnnLstmPolicy(OBS_SPACE, ACT_SPACE, lambda _: 1e-3, **kwargs)


def random_obs(n: int, battery: float, seed: int = 0) -> th.Tensor:
    rng = np.random.default_rng(seed)
    obs = np.zeros((n, 4, 9, 9), np.float32)
    mask = rng.random((n, 9, 9)) < 0.8
    obs[:, 0] = rng.random((n, 9, 9)) * mask
    obs[:, 1] = (rng.random((n, 9, 9)) < 0.2) * rng.random((n, 9, 9)) * mask
    obs[:, 2] = mask
    obs[:, 3] = battery
    return th.as_tensor(obs)


def random_states(policy: DualEnergyCnnLstmPolicy, n: int, seed: int = 1) -> RNNStates:
    g = th.Generator().manual_seed(seed)
    shape = (1, n, policy.lstm_actor.hidden_size)
    pi = (th.randn(shape, generator=g), th.randn(shape, generator=g))
    vf = (th.randn(shape, generator=g), th.randn(shape, generator=g))
    return RNNStates(pi, vf)


def dist_and_value(policy, obs, states):
    starts = th.zeros(obs.shape[0])
    with th.no_grad():
        dist, _ = policy.get_distribution(obs, states.pi, starts)
        value = policy.predict_values(obs, states.vf, starts)
    return dist.distribution.probs, value


def small_venv(n_envs: int = 1, seed: int = 0):
    # Random initial batteries in [0.5, 1]·b_max, so that with a gate at 0.6 both branches act.
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=64,
                                   initial_battery="random")
    return make_vec_env(config, n_envs=n_envs, seed=seed)


# ---------------------------------------------------------------------- gating
@pytest.mark.parametrize("threshold", [0.3, 0.6])
def test_low_battery_ignores_demand_high_battery_ignores_slots(threshold):
    policy = make_policy(low_energy_threshold=threshold)
    n = 6
    states = random_states(policy, n)
    for battery, ignored, used in ((threshold - 0.05, 0, 1), (threshold + 0.05, 1, 0)):
        obs = random_obs(n, battery)
        probs, value = dist_and_value(policy, obs, states)
        changed_ignored = obs.clone()
        changed_ignored[:, ignored] = random_obs(n, battery, seed=7)[:, ignored]
        p2, v2 = dist_and_value(policy, changed_ignored, states)
        assert th.equal(probs, p2) and th.equal(value, v2), (battery, ignored)
        changed_used = obs.clone()
        changed_used[:, used] = random_obs(n, battery, seed=7)[:, used]
        p3, v3 = dist_and_value(policy, changed_used, states)
        assert not th.allclose(probs, p3) and not th.allclose(value, v3), (battery, used)


def test_gate_is_per_sample_and_strict_below_threshold():
    policy = make_policy(low_energy_threshold=0.3)
    obs = th.cat([random_obs(2, 0.1), random_obs(2, 0.9), random_obs(1, 0.3)])
    assert policy.gate(obs).tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    assert th.equal(battery_of(obs), obs[:, 3, 4, 4])
    # A mixed batch gives each sample what it would get alone.
    states = random_states(policy, 5)
    probs, value = dist_and_value(policy, obs, states)
    for i in range(5):
        one = RNNStates(tuple(s[:, i:i + 1] for s in states.pi),
                        tuple(s[:, i:i + 1] for s in states.vf))
        p_i, v_i = dist_and_value(policy, obs[i:i + 1], one)
        assert th.allclose(p_i, probs[i:i + 1], atol=1e-6)
        assert th.allclose(v_i, value[i:i + 1], atol=1e-6)


def test_gated_head_selects_branch():
    head = GatedHead(3, 2)
    z_high, z_low = th.randn(4, 3), th.randn(4, 3)
    gate = th.tensor([[0.0], [1.0], [0.0], [1.0]])
    out = head(th.cat([z_high, z_low, gate], dim=1))
    expected = th.where(gate > 0.5, head.low(z_low), head.high(z_high))
    assert th.equal(out, expected)
    assert not th.allclose(head.low(z_low)[0], out[0])


# ---------------------------------------------------------------------- state layout
@pytest.mark.parametrize("battery", [0.1, 0.9])
def test_both_lstm_halves_advance_every_step(battery):
    policy = make_policy()
    n = 3
    obs = random_obs(n, battery)
    states = RNNStates(*(2 * [(th.zeros(1, n, 2 * H), th.zeros(1, n, 2 * H))]))
    starts = th.zeros(n)
    with th.no_grad():
        for _ in range(3):
            _, _, _, new = policy(obs, states, starts)
            for old_hc, new_hc in ((states.pi, new.pi), (states.vf, new.vf)):
                for old, cur in zip(old_hc, new_hc, strict=True):
                    assert not th.allclose(old[..., :H], cur[..., :H])  # high-energy half
                    assert not th.allclose(old[..., H:], cur[..., H:])  # low-energy half
            states = new


def test_state_halves_are_the_branch_lstms():
    policy = make_policy()
    n = 4
    obs = random_obs(n, 0.5)
    states = random_states(policy, n)
    with th.no_grad():
        _, (h, c) = policy.get_distribution(obs, states.pi, th.zeros(n))
        feats = policy.features_extractor(obs)[None]
        f = policy.branch_features_dim
        h0, c0 = states.pi
        _, (hh, ch) = policy.lstm_actor.high(feats[..., :f], (h0[..., :H], c0[..., :H]))
        _, (hl, cl) = policy.lstm_actor.low(feats[..., f:2 * f], (h0[..., H:], c0[..., H:]))
    assert th.allclose(h, th.cat([hh, hl], -1)) and th.allclose(c, th.cat([ch, cl], -1))
    assert policy.lstm_actor.hidden_size == 2 * H
    assert policy.lstm_hidden_state_shape == (1, 1, 2 * H)


def test_sequence_with_episode_starts_matches_stepping():
    # sb3-contrib's _process_sequence (used in training) resets both halves at episode starts.
    policy = make_policy()
    n_seq, length = 2, 5
    obs = th.cat([random_obs(length, b, seed=s) for s, b in ((3, 0.2), (4, 0.7))])
    starts = th.zeros(n_seq * length)
    starts[2] = 1.0  # sequence 0 restarts at its third step
    states = random_states(policy, n_seq)
    actions = th.randint(0, 11, (n_seq * length,))
    with th.no_grad():
        _, log_prob, _ = policy.evaluate_actions(obs, actions, states, starts)
        stepped = []
        for k in range(n_seq):
            st = tuple(s[:, k:k + 1] for s in states.pi)
            for t in range(length):
                i = k * length + t
                dist, st = policy.get_distribution(obs[i:i + 1], st, starts[i:i + 1])
                stepped.append(dist.log_prob(actions[i:i + 1]))
    assert th.allclose(log_prob, th.cat(stepped), atol=1e-5)


def test_dual_lstm_shapes_and_bad_kwargs():
    lstm = DualLSTM(5, 7, num_layers=2)
    x = th.randn(3, 4, 11)
    y, (h, c) = lstm(x)
    assert y.shape == (3, 4, 15) and h.shape == c.shape == (2, 4, 14)
    assert th.equal(y[..., -1], x[..., -1])  # the gate column passes through
    with pytest.raises(ValueError, match="batch_first"):
        DualLSTM(5, 7, batch_first=True)
    with pytest.raises(ValueError, match="input"):
        lstm(th.randn(3, 4, 10))


def test_bad_arguments_raise_value_error():
    with pytest.raises(ValueError, match="low_energy_threshold"):
        make_policy(low_energy_threshold=1.5)
    with pytest.raises(ValueError, match="action_space"):
        DualEnergyCnnLstmPolicy(OBS_SPACE, spaces.Box(-1, 1, (2,)), lambda _: 1e-3)
    with pytest.raises(ValueError, match="enable_critic_lstm"):
        make_policy(enable_critic_lstm=False)
    with pytest.raises(ValueError, match="observation_space"):
        DualEnergyExtractor(spaces.Box(0, 1, (3, 9, 9), np.float32))
    with pytest.raises(ValueError, match="low_energy_threshold"):
        make_policy(features_extractor_kwargs={"low_energy_threshold": 0.5})


def test_variants_run():
    obs, n = random_obs(2, 0.2), 2
    for kwargs in ({"shared_lstm": True, "enable_critic_lstm": False},
                   {"share_features_extractor": False},
                   {"net_arch": {"pi": [8], "vf": [8]}},
                   {"n_lstm_layers": 2}):
        policy = make_policy(**kwargs)
        shape = (policy.lstm_hidden_state_shape[0], n, 2 * H)
        z = (th.zeros(shape), th.zeros(shape))
        actions, values, log_prob, _ = policy(obs, RNNStates(z, z), th.ones(n))
        assert actions.shape == (n,) and values.shape == (n, 1), kwargs


# ---------------------------------------------------------------------- RecurrentPPO
def test_alias_and_recurrent_ppo_needs_the_class():
    assert policy_aliases == {"DualEnergyCnnLstmPolicy": DualEnergyCnnLstmPolicy}
    with pytest.raises(ValueError):  # RecurrentPPO's own aliases do not know the name
        RecurrentPPO("DualEnergyCnnLstmPolicy", small_venv())


def test_recurrent_ppo_trains_and_round_trips(tmp_path):
    venv = small_venv(n_envs=1)
    # One rollout of 4 UAVs x 128 slots, 2 epochs of 4 minibatches, on a small net: every
    # part must move (the gate at 0.6 splits the random initial batteries between branches).
    model = RecurrentPPO(DualEnergyCnnLstmPolicy, venv, n_steps=128, batch_size=128, n_epochs=2,
                         seed=0, policy_kwargs={"low_energy_threshold": 0.6,
                                                "lstm_hidden_size": 32,
                                                "branch_features_dim": 32})
    before = {k: v.clone() for k, v in model.policy.state_dict().items()}
    model.learn(512)
    assert model.num_timesteps >= 512 and model._n_updates == 2
    logged = model.logger.name_to_value
    assert np.isfinite(logged["train/value_loss"]) and np.isfinite(logged["train/loss"])
    after = model.policy.state_dict()
    for part in ("lstm_actor.high", "lstm_actor.low", "lstm_critic.high", "lstm_critic.low",
                 "action_net.high", "value_net.high", "features_extractor.high_cnn",
                 "features_extractor.low_cnn"):
        keys = [k for k in after if k.startswith(part)]
        assert keys and any(not th.equal(before[k], after[k]) for k in keys), part

    path = tmp_path / "ppo_dual.zip"
    model.save(path)
    loaded = RecurrentPPO.load(path, env=venv)
    assert isinstance(loaded.policy, DualEnergyCnnLstmPolicy)
    assert loaded.policy.low_energy_threshold == 0.6
    assert loaded.policy.features_extractor.low_energy_threshold == 0.6
    # Identical observations and states give identical actions and states, along a rollout.
    state = assert_same_rollout(model, loaded, venv)
    assert np.abs(state[0]).sum() > 0


def rollout_coverage(venv, act, n_slots: int) -> float:
    """Mean ``coverage_ratio`` of the episodes that end within ``n_slots`` slots."""
    obs, covs = venv.reset(), []
    state, start = None, np.ones(venv.num_envs, dtype=bool)
    for _ in range(n_slots):
        actions, state = act(obs, state, start)
        obs, _, start, infos = venv.step(actions)
        if start.any():
            covs.extend(infos[i]["coverage_ratio"] for i in np.flatnonzero(start))
    return float(np.mean(covs))


@pytest.mark.slow
def test_recurrent_ppo_learns_to_beat_random():
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=64)
    model = RecurrentPPO(DualEnergyCnnLstmPolicy, make_vec_env(config, n_envs=2, seed=0),
                         n_steps=128, batch_size=256, n_epochs=4, learning_rate=1e-3, seed=0)
    # Measured: 20,000 UAV-steps cover 0.123 against random's 0.002 (the bar: random + 0.05),
    # as 40,000 do.
    model.learn(20_000)
    rng = np.random.default_rng(0)
    random_cov = rollout_coverage(make_vec_env(config, n_envs=4, seed=100),
                                  lambda o, s, e: (rng.integers(11, size=len(o)), None), 256)
    trained_cov = rollout_coverage(
        make_vec_env(config, n_envs=4, seed=100),
        lambda o, s, e: model.predict(o, state=s, episode_start=e, deterministic=True), 256)
    assert trained_cov > random_cov + 0.05, (trained_cov, random_cov)

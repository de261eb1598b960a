"""A2CLSTM: burn-in, stored states, segment boundaries, target critic, optimizer groups, learn."""

from __future__ import annotations

import csv
import zipfile

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.logger import configure

from uavsb3 import A2CLSTM, ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env

SMALL = dict(lstm_hidden_size=8)


def small_env(n_uavs: int = 3, horizon: int = 30, n_envs: int = 2, seed: int = 0):
    config = ScenarioConfig.preset("paper-uniform", n_uavs=n_uavs, horizon=horizon)
    return make_vec_env(config, n_envs=n_envs, seed=seed)


def collected_model(policy: str = "MlpLstmPolicy", steps: int = 40, **kwargs) -> A2CLSTM:
    """A model whose replay holds ``steps`` VecEnv steps and which never trained."""
    env = small_env()
    kwargs.setdefault("policy_kwargs", SMALL if policy == "MlpLstmPolicy" else
                      dict(lstm_hidden_size=8, branch_features_dim=8, conv_channels=(4, 4)))
    model = A2CLSTM(policy, env, learning_starts=10**9, buffer_size=12, seed=0, train_freq=1,
                    **kwargs)
    model.learn(steps * env.num_envs)
    assert model._n_updates == 0
    return model


def batch_losses(model: A2CLSTM, tensors: dict) -> dict:
    out = model.segment_losses(**tensors)
    grads = th.autograd.grad(out["loss"], [p for p in model.policy.parameters()],
                             allow_unused=True)
    return {"loss": out["loss"].item(),
            "grads": [None if g is None else g.clone() for g in grads]}


def same_grads(a, b) -> bool:
    return all((x is None and y is None) or (x is not None and y is not None and th.equal(x, y))
               for x, y in zip(a, b, strict=True))


# ---------------------------------------------------------------------- construction
def test_policy_aliases():
    assert set(A2CLSTM.policy_aliases) == {"MlpLstmPolicy", "CnnLstmPolicy",
                                           "DualEnergyCnnLstmPolicy", "MaskableMlpLstmPolicy",
                                           "MaskableCnnLstmPolicy"}
    from uavsb3.policies import DualEnergyCnnLstmPolicy

    assert A2CLSTM.policy_aliases["DualEnergyCnnLstmPolicy"] is DualEnergyCnnLstmPolicy


@pytest.mark.parametrize("kwargs, name", [
    (dict(burn_in=20, segment_length=20), "burn_in"),
    (dict(burn_in=-1), "burn_in"),
    (dict(gamma=1.5), "gamma"),
    (dict(tau=0.0), "tau"),
    (dict(batch_size=0), "batch_size"),
    (dict(buffer_size=5), "buffer_size"),  # fewer slots than the 6 sub-envs
    (dict(gradient_steps=0), "gradient_steps"),
    (dict(reward_scale=0), "reward_scale"),
    (dict(max_grad_norm=-1.0), "max_grad_norm"),
    (dict(exploration_noise=1.5), "exploration_noise"),
])
def test_bad_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        A2CLSTM("MlpLstmPolicy", small_env(), policy_kwargs=SMALL, **kwargs)


@pytest.mark.parametrize("policy", ["MlpLstmPolicy", "DualEnergyCnnLstmPolicy"])
def test_optimizer_groups_actor_and_critic(policy):
    model = collected_model(policy, steps=1)
    opt = model.policy.optimizer
    assert [g["lr"] for g in opt.param_groups] == [1e-3, 2e-3]
    actor = {id(p) for p in opt.param_groups[0]["params"]}
    critic = {id(p) for p in opt.param_groups[1]["params"]}
    pol = model.policy
    assert not actor & critic
    assert actor | critic == {id(p) for p in pol.parameters()}
    assert {id(p) for p in pol.value_net.parameters()} <= critic
    assert {id(p) for p in pol.lstm_critic.parameters()} <= critic
    assert {id(p) for p in pol.action_net.parameters()} <= actor
    assert {id(p) for p in pol.lstm_actor.parameters()} <= actor
    # A features extractor shared by actor and critic belongs to the actor group.
    assert {id(p) for p in pol.features_extractor.parameters()} <= actor


# ---------------------------------------------------------------------- burn-in
@pytest.mark.parametrize("policy", ["MlpLstmPolicy", "DualEnergyCnnLstmPolicy"])
def test_burn_in_steps_carry_no_loss(policy):
    model = collected_model(policy)
    P, Pb = model.segment_length, model.burn_in
    batch = model.replay_buffer.sample(model.batch_size, P, np.random.default_rng(1))
    base = model.batch_to_tensors(batch)
    ref = batch_losses(model, base)

    # Rewards, actions and terminal flags of burn-in steps do not enter loss or gradients.
    perturbed = dict(base)
    perturbed["rewards"] = base["rewards"].clone()
    perturbed["rewards"][:, :Pb] += 100.0
    perturbed["actions"] = base["actions"].clone()
    perturbed["actions"][:, :Pb] = (base["actions"][:, :Pb] + 3) % 11
    perturbed["terminated"] = base["terminated"].clone()
    perturbed["terminated"][:, :Pb] = 1.0
    out = batch_losses(model, perturbed)
    assert out["loss"] == ref["loss"]
    assert same_grads(out["grads"], ref["grads"])

    # ... while those of a trained step do.
    for key, change in (("rewards", lambda x: x + 1.0), ("actions", lambda x: (x + 3) % 11)):
        perturbed = dict(base)
        perturbed[key] = base[key].clone()
        perturbed[key][:, Pb] = change(base[key][:, Pb])
        assert batch_losses(model, perturbed)["loss"] != ref["loss"]


def test_no_gradient_reaches_burn_in_observations():
    model = collected_model()
    P, Pb = model.segment_length, model.burn_in
    batch = model.replay_buffer.sample(model.batch_size, P, np.random.default_rng(2))
    tensors = model.batch_to_tensors(batch)
    obs = tensors["observations"].clone().requires_grad_(True)
    tensors["observations"] = obs
    model.segment_losses(**tensors)["loss"].backward()
    assert th.count_nonzero(obs.grad[:, :Pb]) == 0  # burn-in: unrolled without gradient
    assert th.count_nonzero(obs.grad[:, P]) == 0  # last next-obs: target critic only
    assert th.count_nonzero(obs.grad[:, Pb:P]) > 0  # trained steps


def test_burn_in_refreshes_the_state():
    # The burn-in observations shape the state the trained steps start from.
    model = collected_model()
    Pb = model.burn_in
    batch = model.replay_buffer.sample(model.batch_size, model.segment_length,
                                       np.random.default_rng(3))
    base = model.batch_to_tensors(batch)
    ref = model.segment_losses(**base)["loss"].item()
    perturbed = dict(base)
    perturbed["observations"] = base["observations"].clone()
    perturbed["observations"][:, :Pb] = th.rand_like(base["observations"][:, :Pb])
    assert model.segment_losses(**perturbed)["loss"].item() != ref


# ---------------------------------------------------------------------- stored states
@pytest.mark.parametrize("policy", ["MlpLstmPolicy", "DualEnergyCnnLstmPolicy"])
def test_stored_states_are_the_collection_states(policy):
    model = collected_model(policy, steps=40)
    buf = model.replay_buffer
    pol = model.policy
    for slot in (0, 4):
        n = int(buf.lengths[slot])
        assert n == 30  # a whole first episode (horizon 30)
        states = model._zero_states(1)
        for t in range(n):
            pi_h, pi_c, vf_h, vf_c = buf.states
            for stored, live in ((pi_h, states.pi[0]), (pi_c, states.pi[1]),
                                 (vf_h, states.vf[0]), (vf_c, states.vf[1])):
                np.testing.assert_allclose(stored[slot, t], live[:, 0].numpy(), atol=1e-5)
            with th.no_grad():
                obs = th.as_tensor(buf.observations[slot, t:t + 1])
                masks = None if buf.action_masks is None else buf.action_masks[slot, t:t + 1]
                _, _, _, states = pol(obs, states, th.zeros(1), **(
                    {} if masks is None else {"action_masks": masks}))
    # A sampled segment starts from exactly the stored state of its first step.
    batch = buf.sample(16, model.segment_length, np.random.default_rng(0))
    for i, (slot, t0) in enumerate(zip(batch.slots, batch.starts, strict=True)):
        np.testing.assert_array_equal(batch.states[0][:, i], buf.states[0][slot, t0])
        np.testing.assert_array_equal(batch.states[3][:, i], buf.states[3][slot, t0])
        np.testing.assert_array_equal(batch.observations[i, 0], buf.observations[slot, t0])


def test_episode_start_state_is_zero():
    model = collected_model(steps=40)
    buf = model.replay_buffer
    # Sub-envs restarted at t = 30 into fresh slots; their first stored state is zero.
    for slot in buf.env_slot:
        assert buf.lengths[slot] == 10
        assert not buf.states[0][slot, 0].any() and not buf.states[3][slot, 0].any()
        assert buf.states[0][slot, 1].any()


# ---------------------------------------------------------------------- segment boundaries
# (the shared replay itself: tests/test_recurrent_base.py)
def test_real_env_segments_stay_inside_the_horizon():
    model = A2CLSTM("MlpLstmPolicy", small_env(horizon=24), learning_starts=10**9,
                    buffer_size=24, policy_kwargs=SMALL, seed=0)
    model.learn(60 * 6)
    buf = model.replay_buffer
    assert buf.lengths.max() == 24
    batch = buf.sample(500, 20, np.random.default_rng(0))
    assert batch.starts.max() <= 4
    assert (batch.starts + 20 <= buf.lengths[batch.slots]).all()
    # A segment ending at the horizon bootstraps from the terminal obs, not the reset one.
    full = np.flatnonzero(buf.lengths == 24)
    assert full.size >= 6
    assert not buf.terminated[full].any()


# ---------------------------------------------------------------------- target critic
def test_soft_update_moves_target_by_exactly_tau():
    model = collected_model(steps=1, tau=0.25)
    with th.no_grad():
        for p in model.policy.parameters():
            p.add_(th.randn_like(p))
    online = [p.detach().clone() for p in model.policy.parameters()]
    before = [p.detach().clone() for p in model.policy_target.parameters()]
    assert any(not th.equal(a, b) for a, b in zip(online, before, strict=True))
    model._soft_update()
    for w, old, new in zip(online, before, model.policy_target.parameters(), strict=True):
        th.testing.assert_close(new, 0.25 * w + 0.75 * old)
    # The online parameters are untouched.
    for w, p in zip(online, model.policy.parameters(), strict=True):
        assert th.equal(w, p)


def test_target_critic_gives_the_bootstrap():
    # With gamma > 0 the TD target changes when (only) the target critic changes.
    model = collected_model()
    batch = model.batch_to_tensors(model.replay_buffer.sample(8, 20, np.random.default_rng(0)))
    ref = model.segment_losses(**batch)["critic_loss"].item()
    with th.no_grad():
        for p in model.policy_target.value_net.parameters():
            p.add_(1.0)
    assert model.segment_losses(**batch)["critic_loss"].item() != ref


# ---------------------------------------------------------------------- learn
def test_short_learn_trains_and_logs(tmp_path):
    env = small_env()
    model = A2CLSTM("DualEnergyCnnLstmPolicy", env, learning_starts=0, buffer_size=12,
                    train_freq=5, gradient_steps=2, seed=0,
                    policy_kwargs=dict(lstm_hidden_size=8, branch_features_dim=8,
                                       conv_channels=(4, 4)))
    model.set_logger(configure(str(tmp_path), ["csv"]))
    before = [p.detach().clone() for p in model.policy.parameters()]
    target_before = [p.detach().clone() for p in model.policy_target.parameters()]
    model.learn(65 * env.num_envs, log_interval=1)
    # SB3 counting: every VecEnv step adds num_envs timesteps. 13 rounds of 5 steps; the
    # first segment of 20 transitions exists after round 4, so 10 rounds x 2 updates.
    assert model.num_timesteps == 65 * env.num_envs
    assert model._n_updates == 20
    names = [n for n, _ in model.policy.named_parameters()]
    moved = {n for n, a, b in zip(names, before, model.policy.parameters(), strict=True)
             if not th.equal(a, b)}
    # Batteries stay high in 30-slot episodes, so the dual policy's high-energy branch is the
    # one gated in and trained, end to end (the low one gets gradient only when gated in).
    for prefix in ("features_extractor.high_cnn", "lstm_actor.high", "lstm_critic.high",
                   "action_net.high", "value_net.high"):
        group = [n for n in names if n.startswith(prefix)]
        assert group and set(group) <= moved, prefix
    target_moved = [(a - b).abs().max().item() for a, b in
                    zip(target_before, model.policy_target.parameters(), strict=True)]
    online_moved = [(a - b).abs().max().item() for a, b in
                    zip(before, model.policy.parameters(), strict=True)]
    assert 0 < max(target_moved) < max(online_moved)
    with open(tmp_path / "progress.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) >= 2  # two episode rounds (horizon 30) plus the final dump
    keys = set(rows[-1])
    for tag in ("train/actor_loss", "train/critic_loss", "train/entropy",
                "rollout/ep_coverage_mean", "rollout/ep_residual_energy_mean",
                "rollout/ep_rew_mean", "time/fps"):
        assert tag in keys
    last = rows[-1]
    assert 0.0 <= float(last["rollout/ep_coverage_mean"]) <= 1.0
    assert 0.0 < float(last["rollout/ep_residual_energy_mean"]) <= 1.0
    assert np.isfinite(float(last["train/critic_loss"]))


def test_gradient_steps_auto_keeps_replay_ratio_one():
    model = A2CLSTM("MlpLstmPolicy", small_env(n_envs=4), policy_kwargs=SMALL, train_freq=10,
                    buffer_size=12)
    # 10 steps x 12 sub-envs = 120 new transitions = 8 segments x 15 trained steps.
    assert model._n_gradient_steps() == 1
    model.train_freq = 11
    assert model._n_gradient_steps() == 2


def test_predict_recurrent_interface():
    model = collected_model(steps=1)
    obs = small_env().reset()
    actions, state = model.predict(obs, deterministic=True)
    assert actions.shape == (6,) and ((actions >= 0) & (actions < 11)).all()
    actions2, state2 = model.predict(obs, state=state, episode_start=np.zeros(6, bool),
                                     deterministic=True)
    assert state2[0].shape == state[0].shape


@pytest.mark.parametrize("n_step", [1, 3, 20])
def test_n_step_target_matches_a_direct_sum(n_step):
    model = A2CLSTM("MlpLstmPolicy", small_env(), policy_kwargs=SMALL, buffer_size=12,
                    n_step=n_step, gamma=0.9)
    gen = th.Generator().manual_seed(0)
    B, P, Pb = 4, model.segment_length, model.burn_in
    rewards = th.randn(B, P, generator=gen)
    terminated = th.zeros(B, P)
    terminated[1, -1] = 1.0  # a segment that ends its episode by termination
    target_v = th.randn(B, P + 1, generator=gen)
    got = model._n_step_target(rewards, terminated, target_v)
    for b in range(B):
        for col, k in enumerate(range(Pb, P)):
            m = min(n_step, P - k)
            ret = sum(0.9 ** i * rewards[b, k + i].item() for i in range(m))
            if not terminated[b, k:k + m].any():
                ret += 0.9 ** m * target_v[b, k + m].item()
            assert got[b, col].item() == pytest.approx(ret, rel=1e-5, abs=1e-5)
    if n_step == 1:  # the paper's eq. (14) target
        th.testing.assert_close(got, rewards[:, Pb:] + 0.9 * (1 - terminated[:, Pb:])
                                * target_v[:, Pb + 1:])


def _stored_actions(model: A2CLSTM) -> np.ndarray:
    buf = model.replay_buffer
    return np.concatenate([buf.actions[i, :buf.lengths[i]].ravel()
                           for i in range(buf.n_trajectories) if buf.lengths[i]])


def test_exploration_noise_replaces_actions_with_uniform_ones_and_stores_them():
    # A policy forced onto one action (huge bias on action 4): without noise the replay holds
    # only that action; with noise 1 every stored action is uniform over the 11 ids.
    def forced_run(noise: float) -> np.ndarray:
        model = A2CLSTM("MlpLstmPolicy", small_env(), learning_starts=10**9, buffer_size=12,
                        seed=0, train_freq=1, policy_kwargs=SMALL, exploration_noise=noise)
        with th.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.fill_(-50.0)
            model.policy.action_net.bias[4] = 50.0
        model.learn(25 * model.n_envs)
        return _stored_actions(model).astype(int)

    assert set(np.unique(forced_run(0.0)).tolist()) == {4}
    counts = np.bincount(forced_run(1.0), minlength=11)
    assert counts.sum() == 150 and np.all(counts > 0) and counts[4] < 40


# ---------------------------------------------------------------------- save / load
def _zip_names(path) -> set[str]:
    with zipfile.ZipFile(path) as zf:
        return set(zf.namelist())


def test_a_target_equal_to_the_policy_is_left_out_of_the_zip_and_comes_back(tmp_path):
    model = collected_model(steps=1)
    assert model._target_is_policy()  # nothing trained: the target is the policy's copy
    model.save(tmp_path / "same.zip")
    assert "policy_target.pth" not in _zip_names(tmp_path / "same.zip")
    loaded = A2CLSTM.load(tmp_path / "same.zip", device="cpu")
    assert loaded._target_is_policy()
    for a, b in zip(model.policy.parameters(), loaded.policy_target.parameters(), strict=True):
        assert th.equal(a, b)
    # A target that moved apart (a run mid-training) is saved and comes back exactly.
    with th.no_grad():
        for p in model.policy_target.value_net.parameters():
            p.add_(0.5)
    model.save(tmp_path / "apart.zip")
    assert "policy_target.pth" in _zip_names(tmp_path / "apart.zip")
    back = A2CLSTM.load(tmp_path / "apart.zip", device="cpu")
    assert not back._target_is_policy()
    for a, b in zip(model.policy_target.parameters(), back.policy_target.parameters(),
                    strict=True):
        assert th.equal(a, b)
    # set_parameters reads both kinds, and refuses a zip of another model's parameters.
    back.set_parameters(str(tmp_path / "same.zip"))
    assert back._target_is_policy()
    with pytest.raises(ValueError, match="Names of parameters do not match"):
        back.set_parameters({"policy": model.policy.state_dict()})

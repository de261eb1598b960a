"""Action masks inside the recurrent policies (uavsb3.policies.masking, docs/obs.md §8)."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.type_aliases import RNNStates

from uavsb3.policies import (
    DualEnergyCnnLstmPolicy,
    MaskableCnnLstmPolicy,
    MaskableMlpLstmPolicy,
    mask_logits,
)

OBS_SPACE = spaces.Box(0.0, 1.0, (4, 9, 9), np.float32)
N_ACT = 11
REST = 0


def dual_policy() -> DualEnergyCnnLstmPolicy:
    th.manual_seed(0)
    return DualEnergyCnnLstmPolicy(OBS_SPACE, spaces.Discrete(N_ACT), lambda _: 1e-3,
                                   lstm_hidden_size=16, branch_features_dim=24)


def mlp_policy() -> MaskableMlpLstmPolicy:
    th.manual_seed(0)
    return MaskableMlpLstmPolicy(OBS_SPACE, spaces.Discrete(N_ACT), lambda _: 1e-3,
                                 lstm_hidden_size=16, net_arch=[32])


POLICIES = {"dual": dual_policy, "mlp": mlp_policy}


def random_obs(n: int, seed: int = 0) -> th.Tensor:
    rng = np.random.default_rng(seed)
    obs = rng.random((n, 4, 9, 9)).astype(np.float32)
    obs[:, 3] = rng.random((n, 1, 1))  # per-sample battery: both dual branches act
    return th.as_tensor(obs)


def zero_states(policy, n: int) -> RNNStates:
    shape = (policy.lstm_hidden_state_shape[0], n, policy.lstm_actor.hidden_size)
    z = (th.zeros(shape), th.zeros(shape))
    return RNNStates(z, z)


def random_masks(n: int, seed: int = 0) -> np.ndarray:
    masks = np.random.default_rng(seed).random((n, N_ACT)) < 0.4
    masks[:, REST] = True  # REST is always valid
    masks[: n // 4] = False  # a quarter of the rows: only REST
    masks[: n // 4, REST] = True
    return masks


def all_outputs(policy, obs, masks, deterministic):
    """Actions from forward, get_distribution and predict for the same inputs."""
    n = obs.shape[0]
    states, starts = zero_states(policy, n), th.zeros(n)
    with th.no_grad():
        a_fwd, _, _, _ = policy(obs, states, starts, deterministic=deterministic,
                                action_masks=masks)
        dist, _ = policy.get_distribution(obs, states.pi, starts, action_masks=masks)
        a_dist = dist.get_actions(deterministic=deterministic)
    a_pred, _ = policy.predict(obs.numpy(), deterministic=deterministic, action_masks=masks)
    return [a_fwd.numpy(), a_dist.numpy(), a_pred]


@pytest.mark.parametrize("name", POLICIES)
@pytest.mark.parametrize("deterministic", [True, False])
def test_masked_actions_are_never_taken(name, deterministic):
    policy = POLICIES[name]()
    n = 64
    obs, masks = random_obs(n), random_masks(n)
    for rep in range(1 if deterministic else 20):
        th.manual_seed(rep)
        for actions in all_outputs(policy, obs, masks, deterministic):
            assert actions.shape == (n,)
            assert masks[np.arange(n), actions].all()
            assert (actions[: n // 4] == REST).all()  # only REST valid -> REST


@pytest.mark.parametrize("name", POLICIES)
def test_masks_as_torch_and_numpy_agree_and_single_obs(name):
    policy = POLICIES[name]()
    obs, masks = random_obs(8), random_masks(8, seed=3)
    a_np, _ = policy.predict(obs.numpy(), deterministic=True, action_masks=masks)
    a_th, _ = policy.predict(obs.numpy(), deterministic=True, action_masks=th.as_tensor(masks))
    assert np.array_equal(a_np, a_th)
    one, state = policy.predict(obs[0].numpy(), deterministic=True, action_masks=masks[0])
    assert one.shape == () and int(one) == a_np[0]
    assert state[0].shape == (1, 1, policy.lstm_actor.hidden_size)


@pytest.mark.parametrize("name", POLICIES)
def test_none_mask_changes_nothing_and_all_true_mask_changes_nothing(name):
    policy = POLICIES[name]()
    n = 16
    obs = random_obs(n)
    states, starts = zero_states(policy, n), th.zeros(n)
    actions = th.as_tensor(np.random.default_rng(0).integers(0, N_ACT, n))
    with th.no_grad():
        ref = policy.evaluate_actions(obs, actions, states, starts)
        for masks in (None, np.ones((n, N_ACT), bool)):
            out = policy.evaluate_actions(obs, actions, states, starts, action_masks=masks)
            for a, b in zip(ref, out, strict=True):
                assert th.allclose(a, b, atol=1e-6)


@pytest.mark.parametrize("name", POLICIES)
def test_log_prob_and_entropy_are_those_of_the_renormalised_distribution(name):
    policy = POLICIES[name]()
    n = 32
    obs, masks = random_obs(n, seed=1), random_masks(n, seed=2)
    states, starts = zero_states(policy, n), th.zeros(n)
    rng = np.random.default_rng(5)
    # One valid action per row, drawn uniformly among the valid ones.
    actions = th.as_tensor([rng.choice(np.flatnonzero(m)) for m in masks])
    with th.no_grad():
        dist, _ = policy.get_distribution(obs, states.pi, starts)
        logits = dist.distribution.logits  # unmasked, normalised log-probs
        _, log_prob, entropy = policy.evaluate_actions(obs, actions, states, starts,
                                                       action_masks=masks)
    m = th.as_tensor(masks)
    p = th.where(m, logits.exp(), th.zeros(()))
    p = p / p.sum(1, keepdim=True)
    expected_lp = th.log(p[th.arange(n), actions])
    expected_ent = -(th.where(m, p * th.log(p), th.zeros(()))).sum(1)
    assert th.allclose(log_prob, expected_lp, atol=1e-5)
    assert th.allclose(entropy, expected_ent, atol=1e-5)
    assert th.allclose(entropy[: n // 4], th.zeros(n // 4), atol=1e-6)  # only REST: certain
    assert (log_prob[: n // 4].abs() < 1e-6).all()


@pytest.mark.parametrize("name", POLICIES)
def test_gradient_flows_through_the_masked_policy(name):
    policy = POLICIES[name]()
    n = 16
    obs, masks = random_obs(n), random_masks(n)
    masks[: n // 4] = True  # enough rows with several valid actions
    states, starts = zero_states(policy, n), th.zeros(n)
    actions = th.as_tensor([np.flatnonzero(m)[-1] for m in masks])
    values, log_prob, entropy = policy.evaluate_actions(obs, actions, states, starts,
                                                        action_masks=th.as_tensor(masks))
    (-(log_prob.mean() + 0.1 * entropy.mean()) + values.pow(2).mean()).backward()
    grads = [p.grad for p in policy.action_net.parameters()]
    assert all(g is not None and th.isfinite(g).all() for g in grads)
    assert sum(float(g.abs().sum()) for g in grads) > 0
    lstm_grads = [p.grad for p in policy.lstm_actor.parameters()]
    assert all(g is not None and th.isfinite(g).all() for g in lstm_grads)
    # A masked logit gets no gradient: the rows that have only REST push nothing.
    logits = th.zeros(2, N_ACT, requires_grad=True)
    out = mask_logits(logits, np.eye(N_ACT, dtype=bool)[[REST, 3]])
    out.log_softmax(1)[:, 5].sum().backward()
    assert logits.grad[0, 5] == 0 and logits.grad[1, 5] == 0


def test_mask_logits_rule():
    logits = th.arange(2 * N_ACT, dtype=th.float32).reshape(2, N_ACT)
    assert mask_logits(logits, None) is logits
    masks = np.zeros((2, N_ACT), bool)
    masks[:, [0, 4]] = True
    out = mask_logits(logits, masks)
    assert th.equal(out[:, [0, 4]], logits[:, [0, 4]])
    assert (out[~th.as_tensor(masks)] == -1e8).all()
    assert out.argmax(1).tolist() == [4, 4]


def test_bad_masks_raise_clear_errors():
    policy = dual_policy()
    obs = random_obs(4).numpy()
    with pytest.raises(ValueError, match="action_masks"):
        policy.predict(obs, action_masks=np.ones((4, 10), bool))
    with pytest.raises(ValueError, match="action_masks"):
        policy.predict(obs, action_masks=np.ones((3, N_ACT), bool))
    empty = np.ones((4, N_ACT), bool)
    empty[2] = False
    with pytest.raises(ValueError, match=r"rows \[2\] have no valid action"):
        policy.predict(obs, action_masks=empty)
    with pytest.raises(ValueError, match="Discrete"):
        MaskableMlpLstmPolicy(OBS_SPACE, spaces.Box(-1, 1, (2,)), lambda _: 1e-3)


def test_cnn_variant_masks():
    th.manual_seed(0)
    space = spaces.Box(0, 255, (3, 36, 36), np.uint8)
    policy = MaskableCnnLstmPolicy(space, spaces.Discrete(N_ACT), lambda _: 1e-3,
                                   lstm_hidden_size=16, features_extractor_kwargs={
                                       "features_dim": 32})
    obs = np.random.default_rng(0).integers(0, 256, (6, 3, 36, 36), dtype=np.uint8)
    masks = random_masks(6, seed=4)
    for _ in range(10):
        actions, _ = policy.predict(obs, action_masks=masks)
        assert masks[np.arange(6), actions].all()


@pytest.mark.parametrize("name", sorted(POLICIES))
def test_copy_policy_after_a_forward_with_gradients(name):
    """A forward pass with gradients on leaves autograd history in ``action_dist``, which
    ``copy.deepcopy`` refuses; ``copy_policy`` copies the weights and leaves the cache."""
    import copy

    from uavsb3.schedulers.policy import copy_policy

    policy = POLICIES[name]()
    n = 4
    obs, masks = random_obs(n), random_masks(n)
    policy.evaluate_actions(obs, th.zeros(n, dtype=th.long), zero_states(policy, n),
                            th.zeros(n), action_masks=th.as_tensor(masks))
    with pytest.raises(RuntimeError, match="graph leaves"):
        copy.deepcopy(policy)
    clone = copy_policy(policy)
    assert policy.action_dist.distribution is not None  # the original keeps its cache
    for (k, a), b in zip(policy.state_dict().items(), clone.state_dict().values(), strict=True):
        assert th.equal(a, b) and a.data_ptr() != b.data_ptr(), k
    states = zero_states(clone, n)
    with th.no_grad():
        a_out = policy.evaluate_actions(obs, th.zeros(n, dtype=th.long), states, th.zeros(n),
                                        action_masks=th.as_tensor(masks))
        b_out = clone.evaluate_actions(obs, th.zeros(n, dtype=th.long), states, th.zeros(n),
                                       action_masks=th.as_tensor(masks))
    assert all(th.equal(x, y) for x, y in zip(a_out, b_out, strict=True))

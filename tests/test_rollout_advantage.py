"""The actor update on rollout advantages (uavsb3.training.rollout_advantage), by hand."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th

from uavsb3 import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, REST, SERVE
from uavsb3.training.expert_iteration import ExpertIterationSettings, expert_iteration
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.rollout_advantage import advantage_loss, train_advantage
from uavsb3.training.warm_start import DaggerSettings, TeacherData, collect

TINY = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=50,
                                            grid=(6, 6), n_stations=2))


def test_advantage_loss_by_hand():
    logits = th.zeros(2, N_ACTIONS, requires_grad=True)
    adv = th.zeros(2, N_ACTIONS)
    adv[0, 0], adv[0, 1] = 1.0, -1.0  # row 1 has no candidate and must not count
    cand = th.zeros(2, N_ACTIONS, dtype=th.bool)
    cand[0, :2] = True
    loss, expected = advantage_loss(logits, adv, cand)
    # pi = 1/11 everywhere: E_pi[A] = (1 - 1) / 11 = 0; std(A over candidates) = 1.
    assert loss.item() == pytest.approx(0.0) and expected.tolist() == [0.0, 0.0]
    loss.backward()
    # d(-sum_c pi_c A_c)/d logit_j = -pi_j (A_j - sum_c pi_c A_c): -1/11, +1/11, 0 elsewhere.
    assert logits.grad[0, 0].item() == pytest.approx(-1 / 11)
    assert logits.grad[0, 1].item() == pytest.approx(1 / 11)
    assert logits.grad[0, 2:].abs().max().item() == pytest.approx(0.0, abs=1e-8)
    assert logits.grad[1].abs().max().item() == 0.0
    # No candidate in the batch: a zero loss that still backpropagates.
    loss, _ = advantage_loss(logits, adv, th.zeros_like(cand))
    assert loss.item() == 0.0 and loss.requires_grad


def _serve_over_rest(policy, obs: np.ndarray) -> float:
    with th.no_grad():
        p = th.softmax(policy.get_distribution(th.as_tensor(obs.astype(np.float32)))
                       .distribution.logits, -1)
    return float((p[:, SERVE] / (p[:, SERVE] + p[:, REST])).mean())


def _serve_beats_rest() -> tuple:
    """A fresh MLP student and one EPG field in which 64 UAV-slots with both SERVE and REST
    allowed have the candidates SERVE (advantage +1) and REST (-1)."""
    policy = build_student("mlp", TINY, seed=0).policy
    data = collect(policy, "epg", TINY, [11], beta=1.0, chunk=50)
    flat = data.masks.reshape(-1, N_ACTIONS)
    rows = np.flatnonzero(flat[:, SERVE] & flat[:, REST])[:64]
    adv = np.full(flat.shape, np.nan, dtype=np.float32)
    adv[rows, SERVE], adv[rows, REST] = 1.0, -1.0
    data.advantages = adv.reshape(data.masks.shape)
    return policy, data, rows


def test_the_update_moves_mass_to_the_better_candidate_and_only_on_candidate_rows():
    policy, data, rows = _serve_beats_rest()
    obs = data.obs.reshape(-1, *data.obs.shape[2:])[rows]
    before = _serve_over_rest(policy, obs)
    stats = train_advantage(policy, data, 20, DaggerSettings(learning_rate=3e-3,
                            batch_samples=32, memory=False), np.random.default_rng(0),
                            log=lambda _: None)
    assert stats["rows"] == rows.size
    assert _serve_over_rest(policy, obs) > before + 0.1


def test_the_update_needs_a_rollout_teachers_data():
    policy = build_student("mlp", TINY, seed=0).policy
    data = collect(policy, "epg", TINY, [11], beta=1.0, chunk=50)
    with pytest.raises(ValueError, match="advantages"):
        train_advantage(policy, data, 1, DaggerSettings(memory=False),
                        np.random.default_rng(0))
    with pytest.raises(ValueError, match="advantages"):
        TeacherData.concat([data, TeacherData(**{**vars(data),
                                                  "advantages": np.zeros(data.masks.shape)})])


def test_expert_iteration_with_the_advantage_update():
    policy = build_student("mlp", TINY, seed=0).policy
    settings = ExpertIterationSettings(iterations=1, teacher_fields=1, student_fields=1,
                                       epochs=1, horizon=3, top_k=2, p_sure=0.99,
                                       calib_seeds=(700,), seed=4, update="advantage")
    rows = expert_iteration(policy, TINY, settings, monitor_seeds=[1], log=lambda _: None)
    assert rows[1]["accuracy"] is None and 0 <= rows[1]["best_share"] <= 1
    with pytest.raises(ValueError, match="update"):
        ExpertIterationSettings(update="ppo")


def test_the_trust_region_keeps_the_student_near_its_start():
    def moved(kl_coef: float) -> float:
        policy, data, _ = _serve_beats_rest()
        start = [p.detach().clone() for p in policy.parameters()]
        train_advantage(policy, data, 10, DaggerSettings(learning_rate=3e-3, batch_samples=32,
                        memory=False), np.random.default_rng(0), log=lambda _: None,
                        kl_coef=kl_coef)
        return sum(float((p.detach() - q).norm()) for p, q in zip(policy.parameters(), start))

    assert moved(30.0) < moved(0.0)
    with pytest.raises(ValueError, match="kl_coef"):
        ExpertIterationSettings(kl_coef=-1.0)

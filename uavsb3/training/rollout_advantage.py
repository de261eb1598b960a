"""The actor update of A2C with the rollout advantage in place of the TD error.

A2C's actor ascends ``A(o, a) ∇ log π(a | o)`` with ``A`` the critic's TD error at the one
action taken. The rollout planner (:class:`~uavsb3.schedulers.rollout.RolloutScheduler`)
measures better advantages than a critic can under a 12-UAV team reward: for every uncertain
UAV it scores each candidate action ``c`` by a counterfactual lookahead (the others' actions
fixed, common random numbers), so ``A_c = score_c − mean over the UAV's candidates`` is the
UAV's own contribution, not the team's luck. With every candidate's advantage at hand the
update can use all of them at once (the all-action policy gradient, *Mean Actor-Critic*,
Asadi et al. 2017)::

    ∇ J = Σ_c A_c ∇ π(c | o) = Σ_c π(c | o) A_c ∇ log π(c | o),

i.e. the loss ``−Σ_c π(c | o) Â_c`` with ``Â = A / std(A)`` over the batch's candidates
(A2C's ``normalize_advantage``). Its gradient on a logit is ``π(c) (Â_c − Σ π Â)``: bounded,
zero for a UAV with no candidate (a sure one), so unlike the imitation of
:mod:`~uavsb3.training.expert_iteration` it never pulls the student toward the planner's base
where the planner did not look. The critic is not trained (it does not act).

That is also its weakness: the candidates are a few per cent of the UAV-slots, and a step on
them moves the shared network on all the others unchecked. ``kl_coef`` adds the trust region
of PPO's KL-penalty variant (Schulman et al. 2017, eq. 8): ``kl_coef × KL(π_start ‖ π)``
on as many UAV-slots drawn from all of the data, ``π_start`` the student as the update
found it.

:func:`train_advantage` is the drop-in for :func:`~uavsb3.training.warm_start.train_bc` that
:func:`~uavsb3.training.expert_iteration.expert_iteration` calls with ``update="advantage"``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import torch as th

from uavsb3.core.sim import N_ACTIONS
from uavsb3.policies.masking import mask_logits
from uavsb3.schedulers.policy import copy_policy
from uavsb3.training.warm_start import DaggerSettings, TeacherData, _optimizer, _sample_logits

__all__ = ["advantage_loss", "train_advantage"]


def advantage_loss(logits: th.Tensor, advantages: th.Tensor, candidates: th.Tensor,
                   ) -> tuple[th.Tensor, th.Tensor]:
    """The all-action actor loss ``−Σ_c π(c) Â_c`` averaged over the rows with candidates.

    :param logits: ``(B, 11)`` masked logits of the student.
    :param advantages: ``(B, 11)`` rollout advantages (0 off the candidates).
    :param candidates: ``(B, 11)`` bool, the candidate actions.
    :return: the loss, and ``Σ_c π(c) A_c`` per row (the expected advantage, unnormalised).
    """
    rows = candidates.any(-1)
    pi = th.softmax(logits, dim=-1)
    expected = (pi * advantages * candidates).sum(-1)
    if not bool(rows.any()):
        return logits.sum() * 0.0, expected
    scale = advantages[candidates].std(unbiased=False).clamp(min=1e-6)
    return -(expected[rows] / scale).mean(), expected


def _masked_logits(policy: Any, obs: np.ndarray, masks: np.ndarray) -> th.Tensor:
    return mask_logits(_sample_logits(policy, th.as_tensor(obs.astype(np.float32))), masks)


def _kl(old_logits: th.Tensor, logits: th.Tensor) -> th.Tensor:
    """Mean ``KL(old ‖ new)`` of masked logits (masked actions have probability 0 in both)."""
    p_old = th.softmax(old_logits, -1)
    return (p_old * (th.log_softmax(old_logits, -1) - th.log_softmax(logits, -1))).sum(-1).mean()


def train_advantage(policy: Any, data: TeacherData, epochs: int, settings: DaggerSettings,
                    generator: np.random.Generator,
                    log: Callable[[str], None] = print, kl_coef: float = 0.0,
                    ) -> dict[str, float]:
    """``epochs`` passes of the actor update over ``data``'s UAV-slots with candidates.

    :param policy: a memoryless student (feed-forward, or recurrent with its memory off).
    :param data: a rollout teacher's data (:attr:`TeacherData.advantages` set, NaN off the
        candidates).
    :param settings: its ``learning_rate``, ``batch_samples`` and ``epoch_samples`` are used.
    :param kl_coef: weight of the trust region ``KL(π_start ‖ π)`` (0: none).
    :return: the last epoch's loss, the expected advantage ``Σ π A`` before the epoch's steps
        (``expected_advantage``), and how often the student's top action is the candidate
        with the best score (``best_share``).
    """
    if not kl_coef >= 0:
        raise ValueError(f"kl_coef: expected a number >= 0, got {kl_coef!r}")
    if data.advantages is None:
        raise ValueError("data: the advantage update needs a rollout teacher's data "
                         "(TeacherData.advantages is None)")
    cand_all = ~np.isnan(data.advantages.reshape(-1, N_ACTIONS))
    adv = np.nan_to_num(data.advantages.reshape(-1, N_ACTIONS), nan=0.0)
    rows = np.flatnonzero(cand_all.any(-1))
    obs = data.obs.reshape(-1, *data.obs.shape[2:])
    masks = data.masks.reshape(-1, N_ACTIONS)
    B = settings.batch_samples
    n_batches = max(1, math.ceil(min(rows.size, settings.epoch_samples or rows.size) / B))
    start = copy_policy(policy).requires_grad_(False) if kl_coef else None
    opt, sched = _optimizer(policy, settings, epochs * n_batches)
    stats: dict[str, float] = {}
    for epoch in range(epochs):
        t0, perm = time.time(), rows[generator.permutation(rows.size)]
        total = {"loss": 0.0, "expected_advantage": 0.0, "best": 0.0, "kl": 0.0, "n": 0}
        for i in range(n_batches):
            idx = np.sort(perm[i * B:(i + 1) * B])
            if idx.size == 0:
                break
            logits = _masked_logits(policy, obs[idx], masks[idx])
            a, c = th.as_tensor(adv[idx]), th.as_tensor(cand_all[idx])
            loss, expected = advantage_loss(logits, a, c)
            if start is not None:  # the trust region, on UAV-slots drawn from all the data
                anchor = np.sort(generator.choice(len(masks), size=idx.size, replace=False))
                with th.no_grad():
                    old = _masked_logits(start, obs[anchor], masks[anchor])
                kl = _kl(old, _masked_logits(policy, obs[anchor], masks[anchor]))
                loss = loss + kl_coef * kl
                total["kl"] += kl.item() * idx.size
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            best = a.masked_fill(~c, -math.inf).argmax(-1)
            total["loss"] += loss.item() * idx.size
            total["expected_advantage"] += float(expected.detach().sum())
            total["best"] += float((logits.argmax(-1) == best).sum())
            total["n"] += idx.size
        n = max(total["n"], 1)
        stats = {"loss": total["loss"] / n, "expected_advantage": total["expected_advantage"] / n,
                 "best_share": total["best"] / n, "kl": total["kl"] / n,
                 "rows": float(rows.size)}
        log(f"  epoch {epoch}: loss {stats['loss']:.4f} E_pi[A] {stats['expected_advantage']:.4f} "
            f"top = best candidate {stats['best_share']:.3f} over {rows.size} UAV-slots, "
            f"KL to the start {stats['kl']:.4f} ({time.time() - t0:.1f} s)")
    policy.set_training_mode(False)
    return stats

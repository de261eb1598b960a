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


def train_advantage(policy: Any, data: TeacherData, epochs: int, settings: DaggerSettings,
                    generator: np.random.Generator,
                    log: Callable[[str], None] = print) -> dict[str, float]:
    """``epochs`` passes of the actor update over ``data``'s UAV-slots with candidates.

    :param policy: a memoryless student (feed-forward, or recurrent with its memory off).
    :param data: a rollout teacher's data (:attr:`TeacherData.advantages` set, NaN off the
        candidates).
    :param settings: its ``learning_rate``, ``batch_samples`` and ``epoch_samples`` are used.
    :return: the last epoch's loss, the expected advantage ``Σ π A`` before the epoch's steps
        (``expected_advantage``), and how often the student's top action is the candidate
        with the best score (``best_share``).
    """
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
    opt, sched = _optimizer(policy, settings, epochs * n_batches)
    stats: dict[str, float] = {}
    for epoch in range(epochs):
        t0, perm = time.time(), rows[generator.permutation(rows.size)]
        total = {"loss": 0.0, "expected_advantage": 0.0, "best": 0.0, "n": 0}
        for i in range(n_batches):
            idx = np.sort(perm[i * B:(i + 1) * B])
            if idx.size == 0:
                break
            logits = mask_logits(_sample_logits(policy, th.as_tensor(obs[idx].astype(np.float32))),
                                 masks[idx])
            a, c = th.as_tensor(adv[idx]), th.as_tensor(cand_all[idx])
            loss, expected = advantage_loss(logits, a, c)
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
                 "best_share": total["best"] / n, "rows": float(rows.size)}
        log(f"  epoch {epoch}: loss {stats['loss']:.4f} E_pi[A] {stats['expected_advantage']:.4f} "
            f"top = best candidate {stats['best_share']:.3f} over {rows.size} UAV-slots "
            f"({time.time() - t0:.1f} s)")
    policy.set_training_mode(False)
    return stats

"""Run a bare actor-critic *policy* (no algorithm object), recurrent or feed-forward, as a
Scheduler, with action masks, by argmax or by sampling from a seeded generator.

This is what a student of :mod:`uavsb3.training.warm_start` is while it is being trained, and what a
policy rebuilt from its weights alone is; :class:`~uavsb3.schedulers.SB3Scheduler` runs whole
SB3 models.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.policies.masking import mask_logits
from uavsb3.schedulers.base import check_obs

__all__ = ["PolicyScheduler", "TurnRecord", "copy_policy", "is_q_policy", "is_recurrent",
           "sample_actions"]


def copy_policy(policy: Any) -> Any:
    """A deep copy of ``policy`` without its distribution cache.

    SB3's ``action_dist`` keeps the torch distribution of the last forward pass; after a
    forward with gradients on, its logits carry autograd history, which ``copy.deepcopy``
    refuses ("Only Tensors created explicitly by the user ..."). The cache is rebuilt by the
    next forward pass, so the copy leaves it out (and the original keeps it).
    """
    dist = getattr(policy, "action_dist", None)
    cached = getattr(dist, "distribution", None)
    if cached is None:
        return copy.deepcopy(policy)
    dist.distribution = None
    try:
        return copy.deepcopy(policy)
    finally:
        dist.distribution = cached


def is_q_policy(policy: object) -> bool:
    """Whether ``policy`` is a recurrent Q-network (DRQN's: ``predict_with_state``)."""
    return callable(getattr(policy, "predict_with_state", None))


def is_recurrent(policy: object) -> bool:
    """Whether ``policy`` carries an LSTM state (sb3-contrib's ``RecurrentActorCriticPolicy``)."""
    return isinstance(policy, RecurrentActorCriticPolicy)


class PolicyScheduler:
    """A :class:`~uavsb3.schedulers.Scheduler` over an actor-critic policy: sb3-contrib's
    ``RecurrentActorCriticPolicy`` or a feed-forward one with ``get_distribution(obs)`` (SB3's
    ``ActorCriticPolicy``, sb3-contrib's ``MaskableActorCriticPolicy``).

    A recurrent Q-network (DRQN's ``DualEnergyQPolicy``, with ``predict_with_state``) acts
    greedily on its masked Q-values.

    With a recurrent policy every UAV is one sequence of its LSTM; the state is kept between
    calls and zeroed at :meth:`reset`. Actions are drawn from the masked distribution
    (docs/obs.md §8, masks from ``full_state.action_masks()``).

    On a scenario with ``obs_intents`` (docs/model.md §14.1) the UAVs act in the slot's turn
    order: one forward per turn position, batched across the envs, each UAV observing
    (``full_state.observe_with_intents``) what the earlier UAVs in its disk have just chosen;
    ``obs`` is then not read (it shows the intents empty).

    :param policy: the policy (e.g. :class:`~uavsb3.policies.DualEnergyCnnLstmPolicy`).
    :param deterministic: argmax (True) or sampling (False).
    :param use_masks: apply the action masks of the simulator.
    :param seed: seed of the sampling generator (each :meth:`reset` with seeds re-derives it
        from them, so the same evaluation seeds give the same sampled actions).
    """

    #: It acts in the slot's turn order on a scenario with ``obs_intents``
    #: (:func:`uavsb3.evaluate` refuses that option for a scheduler without this flag).
    acts_in_turn_order = True

    def __init__(self, policy: RecurrentActorCriticPolicy, deterministic: bool = False,
                 use_masks: bool = True, seed: int = 0):
        self.q_policy = is_q_policy(policy)
        if not (self.q_policy or callable(getattr(policy, "get_distribution", None))):
            raise ValueError(f"policy: expected an actor-critic policy with get_distribution() "
                             f"or a Q-policy with predict_with_state(), got "
                             f"{type(policy).__name__}")
        if self.q_policy and not deterministic:
            raise ValueError("deterministic: a Q-policy acts greedily (deterministic=True)")
        self.policy = policy
        self.recurrent = is_recurrent(policy)
        self.deterministic = bool(deterministic)
        self.use_masks = bool(use_masks)
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        # (h, c): torch tensors for an actor-critic LSTM, numpy arrays for a Q-policy.
        self._state: tuple[Any, Any] | None = None
        #: ``(E*U, 11)`` masked logits of the last :meth:`act` (None before the first).
        self.last_logits: np.ndarray | None = None

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        self._state = None
        entropy = [self.seed] + [int(s) for s in (seeds or []) if s is not None]
        self._rng = np.random.default_rng(entropy)

    def logits(self, obs: np.ndarray, masks: np.ndarray | None) -> th.Tensor:
        """Masked logits of one slot, ``(E*U, 11)``; advances the LSTM state."""
        flat = obs.reshape(-1, *obs.shape[2:])
        n = flat.shape[0]
        return self._forward(flat, masks, n)

    def _forward(self, flat: np.ndarray, masks: np.ndarray | None, n: int,
                 rows: np.ndarray | None = None) -> th.Tensor:
        """Masked logits of the observations ``flat``; advances their LSTM state.

        :param n: rows of the whole state (E*U).
        :param rows: which of them ``flat`` holds (all, in order, when None): the state of
            the others is left as it is (the UAVs whose turn has not come).
        """
        if rows is not None:
            return self._forward_rows(flat, masks, n, rows)
        if self.q_policy:
            start = self._state is None or self._state[0].shape[1] != n
            _, self._state, q = self.policy.predict_with_state(
                flat, None if start else self._state, np.full(n, start), action_masks=masks)
            return th.as_tensor(q)
        if not self.recurrent:
            with th.no_grad():
                dist = self.policy.get_distribution(th.as_tensor(flat))
                return mask_logits(dist.distribution.logits, masks)
        if self._state is None or self._state[0].shape[1] != n:
            shape = (self.policy.lstm_hidden_state_shape[0], n,
                     self.policy.lstm_hidden_state_shape[2])
            self._state = (th.zeros(shape), th.zeros(shape))
        with th.no_grad():
            dist, self._state = self.policy.get_distribution(
                th.as_tensor(flat), self._state, th.zeros(n))
            return mask_logits(dist.distribution.logits, masks)

    def _forward_rows(self, flat: np.ndarray, masks: np.ndarray | None, n: int,
                      rows: np.ndarray) -> th.Tensor:
        """:meth:`_forward` of the state rows ``rows`` alone (one turn position)."""
        if not (self.q_policy or self.recurrent):
            return self._forward(flat, masks, len(flat))
        if self.q_policy:
            if self._state is None or self._state[0].shape[1] != n:
                self._state = tuple(s.cpu().numpy() for s in self.policy.initial_state(n))
            part = tuple(s[:, rows] for s in self._state)
        else:
            if self._state is None or self._state[0].shape[1] != n:
                shape = (self.policy.lstm_hidden_state_shape[0], n,
                         self.policy.lstm_hidden_state_shape[2])
                self._state = (th.zeros(shape), th.zeros(shape))
            part = tuple(s[:, th.as_tensor(rows)] for s in self._state)
        full, self._state = self._state, part
        try:
            logits = self._forward(flat, masks, len(flat))
        finally:
            part, self._state = self._state, full
        index = rows if self.q_policy else th.as_tensor(rows)
        for whole, new in zip(self._state, part, strict=True):
            whole[:, index] = new
        return logits

    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        if full_state is not None and full_state.config.obs_intents:
            return self._act_in_turns(obs, full_state)
        E, U = obs.shape[:2]
        masks = None
        if self.use_masks:
            if full_state is None:
                raise ValueError("full_state: PolicyScheduler needs the simulator for the "
                                 "action masks (or use_masks=False)")
            masks = full_state.action_masks().reshape(E * U, N_ACTIONS)
        logits = self.logits(obs, masks).numpy()
        # Kept for a caller that needs the distribution the actions were drawn from (a policy
        # teacher's probabilities in uavsb3.training.warm_start.collect).
        self.last_logits = logits
        return sample_actions(logits, self.deterministic, self._rng).reshape(E, U)

    def _act_in_turns(self, obs: np.ndarray, sim: UAVSim) -> np.ndarray:
        """One slot with ``obs_intents``: the UAVs at turn position k of every env act
        together, on observations showing the choices of positions 0 .. k-1."""
        E, U = obs.shape[:2]
        if (sim.n_envs, sim.n_uavs) != (E, U):
            raise ValueError(f"obs: expected {(sim.n_envs, sim.n_uavs)} envs and UAVs (the "
                             f"simulator's), got {(E, U)}")
        return self.act_in_turns(sim)[0]

    def act_in_turns(self, sim: UAVSim,
                     execute: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
                     | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One slot in the turn order with ``obs_intents``: the UAVs at turn position k of
        every env act together, on observations showing what positions 0 .. k-1 executed.

        :param execute: ``execute(envs, uavs, drawn)`` -> the actions those UAVs execute
            (default: the drawn ones), e.g. DAgger's mix of teacher and student, so that the
            later UAVs see what was executed, not what this policy would have done.
        :return: this policy's draws ``(E, U)``, the observations it acted on ``(E, U, C, W,
            W)`` (the intents filled in), and the executed actions ``(E, U)``.
        """
        turns = TurnRecord.start(sim)
        for _ in range(sim.n_uavs):
            self.act_at_turn(sim, turns, execute)
        self.last_logits = turns.logits
        return turns.drawn, turns.observed, turns.executed

    def act_at_turn(self, sim: UAVSim, turns: TurnRecord,
                    execute: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
                    | None = None) -> np.ndarray:
        """The next turn position of :meth:`act_in_turns` (``turns.position``, then one on):
        its UAVs draw on what the positions before executed; returns what they execute."""
        E, U = sim.n_envs, sim.n_uavs
        envs, k = np.arange(E), turns.position
        if k >= U:
            raise ValueError(f"turns: all {U} positions of this slot have acted")
        uavs = turns.order[:, k]
        seen = sim.observe_with_intents(turns.executed, upto=k, rows=(envs, uavs))
        if turns.observed is None:
            turns.observed = np.empty((E, U, *seen.shape[1:]), dtype=seen.dtype)
        turns.observed[envs, uavs] = seen
        masks = sim.action_masks(rows=(envs, uavs)) if self.use_masks else None
        rows = envs * U + uavs
        step = self._forward(seen, masks, E * U, rows).numpy()
        turns.logits[rows] = step
        drawn = sample_actions(step, self.deterministic, self._rng)
        turns.drawn[envs, uavs] = drawn
        turns.executed[envs, uavs] = drawn if execute is None else execute(envs, uavs, drawn)
        turns.position += 1
        return turns.executed[envs, uavs]

    def __repr__(self) -> str:
        return (f"PolicyScheduler({type(self.policy).__name__}, "
                f"deterministic={self.deterministic}, use_masks={self.use_masks})")


@dataclass
class TurnRecord:
    """One slot played in turn order (``obs_intents``): the order, the next position to act,
    and what every UAV so far drew, executed and observed (its logits too)."""

    order: np.ndarray
    drawn: np.ndarray
    executed: np.ndarray
    logits: np.ndarray
    observed: np.ndarray | None = None
    position: int = 0

    @classmethod
    def start(cls, sim: UAVSim) -> TurnRecord:
        E, U = sim.n_envs, sim.n_uavs
        return cls(order=sim.turn_order(), drawn=np.full((E, U), -1, dtype=np.int64),
                   executed=np.full((E, U), -1, dtype=np.int64),
                   logits=np.empty((E * U, N_ACTIONS), dtype=np.float32))


def sample_actions(logits: np.ndarray, deterministic: bool,
                   rng: np.random.Generator) -> np.ndarray:
    """Argmax or one categorical draw per row of ``logits`` (inverse CDF on ``rng``)."""
    if deterministic:
        return logits.argmax(axis=1).astype(np.int64)
    return draw_at(logits, rng.random(len(logits)))


def draw_at(logits: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The categorical draw of each row of ``logits`` at its uniform number ``u`` in
    ``[0, 1)`` (inverse CDF): the draw :func:`sample_actions` makes, for a caller that
    chooses the numbers itself."""
    p = np.exp(logits - logits.max(axis=1, keepdims=True))
    cdf = np.cumsum(p, axis=1)
    scaled = np.asarray(u, dtype=np.float64).reshape(-1, 1) * cdf[:, -1:]
    return np.minimum((cdf <= scaled).sum(axis=1), logits.shape[1] - 1).astype(np.int64)

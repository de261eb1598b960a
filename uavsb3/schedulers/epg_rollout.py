"""Rollout over EPG: a complete-information lookahead planner whose base policy is EPG itself.

Env doc card
------------

**Observes**: complete information, like EPG (docs/obs.md §11): it reads the
:class:`~uavsb3.core.sim.UAVSim` passed as ``full_state`` (positions, batteries, demand, slot
occupancy, the slot's turn order) and plans on copies of it (:meth:`UAVSim.select`). It never
steps, resets or writes the simulator it is given. A baseline and a teacher, never a
decentralised policy: label it "complete information" in every table.

**What it does each slot** (Bertsekas' rollout operator with EPG as the base policy):

1. EPG (:class:`~uavsb3.schedulers.epg.EPGScheduler`) plays its best-response round on the
   real envs: the profile ``a*``.
2. Each UAV's actions are ranked by EPG's own utility against the others' ``a*`` actions
   (:meth:`EPGScheduler.utilities`). A UAV is *uncertain* when its gap, the utility of its
   ``a*`` action minus the best other legal action's, is at most ``gap`` (0: EPG's ties, of
   which there are many: a lone server's SERVE and most FLYs are worth 0 to the potential);
   with ``gap=None`` every UAV is. A UAV latched by EPG's energy-safety rule (on its way to
   charge) or down (``config.failures``) is never improved: that rule stays binding.
3. At most ``max_improved`` uncertain UAVs per env are drawn (seeded) for rollouts; their
   *candidates* are the ``a*`` action plus the ``top_k - 1`` next best legal actions under
   the action mask by EPG's utility (ties in a random, seeded order).
4. Each candidate is played in a copy of its env for one slot while the other UAVs play
   ``a*``; then an EPG instance of its own (same settings; its standing profile the copy's
   first-slot actions, its safety latch the real one's) plays every UAV of every copy for
   ``horizon - 1`` more slots. EPG is deterministic given the state, so the score has no
   noise: ``SSL`` summed over the ``horizon`` slots (eq. 1, the objective of eq. 10) plus
   ``battery_value`` × the swarm's battery in kJ at the end. The ``a*`` action's score is the
   env's *base rollout* (every UAV on ``a*``), simulated once per env, and it is exactly the
   SSL the real env would collect under EPG over those slots.
5. Each improved UAV takes its best-scoring candidate, and only when it beats ``a*``'s score
   strictly (ties keep EPG's action). ``mode="independent"``: all improved UAVs of a slot at
   once, each against the others' ``a*``; ``mode="sequential"``: one after another in the
   slot's turn order, each against the improved actions of those before it (the multi-agent
   rollout of Bertsekas 2020, whose profile is never worse than the base's by its score).
   EPG is then told the executed profile (:meth:`EPGScheduler.observe_executed`), so its next
   slot starts from it.
6. Every improved UAV's candidates leave their *rollout advantages*
   (:attr:`EPGRolloutScheduler.last_advantages`: score minus the mean score of that UAV's
   candidates, EPG's action included), which expert iteration's actor update learns from
   (``ExpertIterationSettings(expert="epg_rollout", update="advantage")``).

All candidates of all envs of one slot (or of one sequential position) are one copy batch (one
``select`` with repeated env indices), ``max_batch`` copies at a time.

**Cost**: per slot, EPG's round on the real envs, the utilities of every UAV (U vectorised
calls), and ``horizon - 1`` EPG rounds on a batch of ``n_envs × (1 + max_improved ×
(top_k - 1))`` copies or fewer (a Python loop over the U UAVs each, vectorised over the
copies). With the cap it grows as about U² per slot (U copies' UAVs × U decisions of a
round), without it as U³. ``top_k=1`` tries nothing and is EPG exactly.

**Parameters**: see :class:`EPGRolloutScheduler`. ``make_scheduler("epg_rollout", ...)``
builds one; ``uavsb3 table rollout --base epg`` measures it against EPG, paired on the same
seeds (``uavsb3.experiments.rollout_table``).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.schedulers.epg import EPGScheduler
from uavsb3.schedulers.rollout import rollout_advantages

__all__ = ["EPGRolloutScheduler", "EPGRolloutStats", "EPG_ROLLOUT_MODES"]

EPG_ROLLOUT_MODES = ("independent", "sequential")
#: A candidate must beat EPG's action's score by more than this to replace it (the scores
#: are sums of integers plus c × kJ, so this only absorbs rounding).
_TOL = 1e-9


@dataclass
class EPGRolloutStats:
    """Running counts of an :class:`EPGRolloutScheduler` since its last reset."""

    slots: int = 0
    decisions: int = 0  # UAV-slots
    uncertain: int = 0  # UAV-slots within the gap (before the cap)
    improved: int = 0  # UAV-slots that got rollouts
    changed: int = 0  # UAV-slots whose executed action differs from EPG's
    rollouts: int = 0  # candidate copies simulated (base rollouts included)
    copy_slots: int = 0  # env-slots of copies stepped


class EPGRolloutScheduler:
    """Rollout over EPG, complete information (see the module docstring).

    :param horizon: slots simulated per candidate, the first included (H), >= 1.
    :param top_k: candidates per improved UAV, EPG's action included, >= 1 (1: EPG itself).
    :param gap: a UAV gets rollouts when the utility of EPG's action exceeds that of its best
        other legal action by at most this, >= 0 (0: EPG's ties only); None: every UAV not
        latched by the energy-safety rule.
    :param max_improved: at most this many uncertain UAVs of an env get rollouts a slot,
        drawn at random among them (0: all of them); the cap is what keeps large swarms
        affordable.
    :param battery_value: terminal value per kJ left in the swarm's batteries, >= 0 (EPG's
        own SSL per kJ spent, :func:`uavsb3.schedulers.rollout.battery_value_of` on
        calibration seeds, is the measured choice).
    :param mode: ``"independent"`` or ``"sequential"`` (see the module docstring).
    :param epg: the base, an :class:`EPGScheduler` in turn order or simultaneous but with
        ``revise_prob == 1`` (the asynchronous variant draws coins the copies could not
        replay); None: ``EPGScheduler()``, the paper's baseline.
    :param max_batch: at most this many simulator copies are stepped together (memory), >= 1.
    :param seed: seeds the draws of the cap and of the tie order (combined with each reset's
        seeds).
    """

    #: It reads the simulator, never the observations: it plays as on any scenario,
    #: local intent sharing (``obs_intents``) included (uavsb3.evaluate).
    reads_observations = False

    def __init__(self, horizon: int = 10, top_k: int = 3, gap: float | None = 0.0,
                 max_improved: int = 2, battery_value: float = 10.0,
                 mode: str = "independent", epg: EPGScheduler | None = None,
                 max_batch: int = 4096, seed: int = 0):
        for arg, value, lo in (("horizon", horizon, 1), ("top_k", top_k, 1),
                               ("max_improved", max_improved, 0), ("max_batch", max_batch, 1)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
                raise ValueError(f"{arg}: expected an integer >= {lo}, got {value!r}")
        if gap is not None and (isinstance(gap, bool) or not isinstance(gap, (int, float))
                                or math.isnan(gap) or gap < 0):
            raise ValueError(f"gap: expected None or a number >= 0, got {gap!r}")
        if (isinstance(battery_value, bool) or not isinstance(battery_value, (int, float))
                or not 0 <= battery_value < math.inf):
            raise ValueError(f"battery_value: expected a finite number >= 0, got "
                             f"{battery_value!r}")
        if mode not in EPG_ROLLOUT_MODES:
            raise ValueError(f"mode: expected one of {EPG_ROLLOUT_MODES}, got {mode!r}")
        epg = EPGScheduler() if epg is None else epg
        if not isinstance(epg, EPGScheduler):
            raise ValueError(f"epg: expected an EPGScheduler or None, got {type(epg).__name__}")
        if epg.revise_prob < 1:
            raise ValueError("epg: an asynchronous EPG (revise_prob < 1) draws coins that the "
                             "copies cannot replay; use revise_prob=1")
        self.horizon, self.top_k, self.max_improved = int(horizon), int(top_k), int(max_improved)
        self.gap = None if gap is None else float(gap)
        self.battery_value = float(battery_value)
        self.mode = mode
        self.epg = epg
        self.max_batch = int(max_batch)
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self.stats = EPGRolloutStats()
        #: ``(E, U)`` bool: which UAVs got rollouts in the last :meth:`act`.
        self.last_improved: np.ndarray | None = None
        #: ``(E*U, 11)`` each candidate's score (EPG's action's included: its env's base
        #: rollout) minus the mean score of its UAV's candidates in the last :meth:`act`, NaN
        #: for every other action; the rollout advantages an expert-iteration student learns
        #: from (:func:`uavsb3.training.rollout_advantage.train_advantage`).
        self.last_advantages: np.ndarray | None = None

    # ------------------------------------------------------------------ Scheduler
    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        """Start new episodes: EPG's state and the planner's generator (from ``seed`` and
        the envs' seeds, so the same seeds give the same actions)."""
        self.epg.reset(n_envs, seeds, config)
        entropy = [self.seed, 11] + [int(s) for s in (seeds or []) if s is not None]
        self._rng = np.random.default_rng(entropy)
        self.stats = EPGRolloutStats()

    def act(self, obs: np.ndarray | None, full_state: UAVSim) -> np.ndarray:
        if not isinstance(full_state, UAVSim):
            raise ValueError("full_state: the EPG rollout plans on the simulator (a "
                             "complete-information method); pass the UAVSim")
        sim = full_state
        base = self.epg.act(obs, sim)
        actions = base.copy()
        E, U = actions.shape
        steps = int(min(self.horizon, sim.config.horizon - sim.t.max()))
        improved = np.zeros((E, U), dtype=bool)
        scored: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        if self.top_k > 1 and steps >= 1:
            envs, uavs, acts = self._candidates(sim, base, improved)
            for group in self._groups(sim, envs, uavs):
                score, own = self._score(sim, actions, envs[group], uavs[group], acts[group],
                                         steps)
                scored.append(self._with_own(base, envs[group], uavs[group], acts[group],
                                             score, own))
                self._choose(actions, envs[group], uavs[group], acts[group], score, own)
        self.epg.observe_executed(actions)
        self._tally(improved, actions != base)
        self.last_improved = improved
        self.last_advantages = self._advantages(E * U, scored)
        return actions

    def observe_executed(self, actions: np.ndarray) -> None:
        """Another executor acted (DAgger's student-executed fields): EPG's next slot starts
        from what was executed, not from the planner's choice."""
        self.epg.observe_executed(actions)

    # ------------------------------------------------------------------ candidates
    def _candidates(self, sim: UAVSim, base: np.ndarray, improved: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flat ``(env, uav, action)`` of every candidate that is not EPG's action, each
        UAV's by EPG's utility, best first; marks the improved UAVs in ``improved``."""
        util = self._all_utilities(sim, base)
        legal = sim.action_masks()
        E, U = base.shape
        own = np.zeros((E, U, N_ACTIONS), dtype=bool)
        np.put_along_axis(own, base[..., None], True, axis=-1)
        others = legal & ~own
        u_own = np.take_along_axis(util, base[..., None], axis=-1)[..., 0]
        best_other = np.where(others, util, -np.inf).max(axis=-1)
        wanted = others.any(axis=-1) & ~self._held(sim)
        if self.gap is not None:
            wanted &= u_own - best_other <= self.gap + _TOL
        self.stats.uncertain += int(wanted.sum())
        if self.max_improved and (wanted.sum(-1) > self.max_improved).any():
            wanted &= self._draw_capped(wanted)
        improved |= wanted
        # Rank the other legal actions by utility, ties in a random order (lexsort: last key
        # first), and keep the top_k - 1 best.
        tie = self._rng.random(util.shape)
        key = np.where(others, -util, np.inf)
        order = np.lexsort((tie, key), axis=-1)[..., :self.top_k - 1]
        ok = np.take_along_axis(others, order, axis=-1) & wanted[..., None]
        e, u, j = np.nonzero(ok)
        return e, u, order[e, u, j]

    def _all_utilities(self, sim: UAVSim, profile: np.ndarray) -> np.ndarray:
        """``(E, U, 11)`` EPG's utility of every action of every UAV against the others'
        actions in ``profile`` (the env's turn order for the charging credit)."""
        epg = self.epg
        rank = sim.turn_rank()
        n_now, m_next = epg._counts(sim, profile)
        out = np.empty((*profile.shape, N_ACTIONS))
        for u in range(sim.n_uavs):
            uav = np.full(sim.n_envs, u, dtype=np.int64)
            out[:, u] = epg._utilities(sim, profile, uav, rank, n_now, m_next)[0]
        return out

    def _held(self, sim: UAVSim) -> np.ndarray:
        """``(E, U)`` bool: UAVs EPG's energy-safety rule holds to its station path, or down."""
        held = np.zeros((sim.n_envs, sim.n_uavs), dtype=bool)
        if self.epg._returning is not None and self.epg._returning.shape == held.shape:
            held |= self.epg._returning
        if sim.config.failures is not None:
            held |= sim.failed
        return held

    def _draw_capped(self, wanted: np.ndarray) -> np.ndarray:
        """``(E, U)`` bool: ``max_improved`` of each env's wanted UAVs, drawn uniformly."""
        key = np.where(wanted, self._rng.random(wanted.shape), np.inf)
        rank = np.argsort(np.argsort(key, axis=-1, kind="stable"), axis=-1, kind="stable")
        return rank < self.max_improved

    def _groups(self, sim: UAVSim, envs: np.ndarray, uavs: np.ndarray) -> list[np.ndarray]:
        """Candidate indices scored together: all at once (independent), or by their UAV's
        position among its env's improved UAVs in this slot's turn order (sequential)."""
        if envs.size == 0:
            return []
        if self.mode == "independent":
            return [np.arange(envs.size)]
        rank = sim.turn_rank()[envs, uavs]
        pos = np.zeros(envs.size, dtype=np.int64)
        for e in np.unique(envs):
            here = np.flatnonzero(envs == e)
            pos[here] = np.searchsorted(np.unique(rank[here]), rank[here])
        return [np.flatnonzero(pos == k) for k in range(pos.max() + 1)]

    # ------------------------------------------------------------------ the lookahead
    def _score(self, sim: UAVSim, profile: np.ndarray, envs: np.ndarray, uavs: np.ndarray,
               acts: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Scores of the candidates and, per candidate, of its env's base rollout (every UAV
        on ``profile``): one copy per env with candidates plus one per candidate."""
        group_env = np.unique(envs)
        job_env = np.concatenate([group_env, envs])
        job_uav = np.concatenate([np.full(group_env.size, -1), uavs])
        job_act = np.concatenate([np.full(group_env.size, -1), acts])
        score = np.empty(job_env.size)
        for lo in range(0, job_env.size, self.max_batch):
            sl = slice(lo, lo + self.max_batch)
            score[sl] = self._score_batch(sim, profile, job_env[sl], job_uav[sl], job_act[sl],
                                          steps)
        own = score[:group_env.size][np.searchsorted(group_env, envs)]
        return score[group_env.size:], own

    def _score_batch(self, sim: UAVSim, profile: np.ndarray, envs: np.ndarray,
                     uavs: np.ndarray, acts: np.ndarray, steps: int) -> np.ndarray:
        """Scores of one batch of copies: copy ``i`` of env ``envs[i]`` plays ``profile``
        with UAV ``uavs[i]`` on ``acts[i]`` (-1: nobody changed) for one slot, then EPG."""
        roll = sim.select(envs, copy_rngs=False)
        first = profile[envs].copy()
        plays = np.flatnonzero(uavs >= 0)
        first[plays, uavs[plays]] = acts[plays]
        score = roll.step(first, rewards=False).ssl.copy()
        follower = self._follower(envs, first)
        for _ in range(steps - 1):
            score += roll.step(follower.act(None, roll), rewards=False).ssl
        if self.battery_value:
            score += self.battery_value * roll.battery.sum(axis=1)
        self.stats.rollouts += envs.size
        self.stats.copy_slots += envs.size * steps
        return score

    def _follower(self, envs: np.ndarray, first: np.ndarray) -> EPGScheduler:
        """An EPG for the copies in the state the real one would be in after ``first`` was
        executed: its standing profile ``first``, its safety latch the real one's of this
        slot (already updated by this slot's round)."""
        follower = copy.copy(self.epg)  # shares the read-only tables and settings
        follower._standing = first.copy()
        follower._returning = self.epg._returning[envs].copy()
        follower._rngs = []
        return follower

    @staticmethod
    def _choose(actions: np.ndarray, envs: np.ndarray, uavs: np.ndarray, acts: np.ndarray,
                score: np.ndarray, own: np.ndarray) -> None:
        """Each (env, UAV)'s best candidate into ``actions`` where it beats its base
        rollout's score strictly (ties among candidates: the one of higher utility)."""
        better = score > own + _TOL
        if not better.any():
            return
        envs, uavs, acts, score = envs[better], uavs[better], acts[better], score[better]
        pair = envs * actions.shape[1] + uavs
        order = np.lexsort((-score, pair))  # by pair, then score descending, listing order
        first = np.ones(order.size, dtype=bool)
        first[1:] = pair[order][1:] != pair[order][:-1]
        best = order[first]
        actions[envs[best], uavs[best]] = acts[best]

    @staticmethod
    def _with_own(base: np.ndarray, envs: np.ndarray, uavs: np.ndarray, acts: np.ndarray,
                  score: np.ndarray, own: np.ndarray,
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flat ``(pair, action, score)`` of a group's candidates and, once per UAV, of its
        EPG action (scored by its env's base rollout); ``pair = env * U + uav``."""
        pair = envs * base.shape[1] + uavs
        first = np.unique(pair, return_index=True)[1]
        own_pair = pair[first]
        own_act = base[envs[first], uavs[first]]
        return (np.concatenate([pair, own_pair]), np.concatenate([acts, own_act]),
                np.concatenate([score, own[first]]))

    @staticmethod
    def _advantages(n: int, scored: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                    ) -> np.ndarray:
        """``(n, 11)`` score minus the mean over the UAV's candidates, NaN off them."""
        if not scored:
            return np.full((n, N_ACTIONS), np.nan, dtype=np.float32)
        pair, acts, scores = (np.concatenate(parts) for parts in zip(*scored, strict=True))
        return rollout_advantages(n, pair, acts, scores)

    def _tally(self, improved: np.ndarray, changed: np.ndarray) -> None:
        s = self.stats
        s.slots += 1
        s.decisions += improved.size
        s.improved += int(improved.sum())
        s.changed += int(changed.sum())

    def __repr__(self) -> str:
        return (f"EPGRolloutScheduler(H={self.horizon}, top_k={self.top_k}, gap={self.gap}, "
                f"max_improved={self.max_improved}, c={self.battery_value:g}, "
                f"mode={self.mode}, epg={self.epg!r})")

"""Rollout policy improvement over a base policy: a complete-information lookahead scheduler.

Bertsekas' *rollout* operator, batched. At every slot the base policy (a shipped student, any
:class:`~uavsb3.schedulers.policy.PolicyScheduler` without memory) gives each UAV a masked
action distribution ``p``. Every UAV draws its *base action* from ``p``. A UAV is
*uncertain* when ``max p < p_sure``; its *candidates* are its ``top_k`` most probable actions
with ``p >= p_min`` (at least two). Each candidate is tried in a copy of the simulator
(:meth:`UAVSim.select`: one batch of all candidates of all envs) in which the other UAVs take
their base actions; then every UAV of the copy follows the base policy, sampled, for the
rest of ``horizon`` slots. All candidates of one env share their random numbers (one uniform
per UAV and slot: common random numbers, so two candidates differ by their first action and
what it causes, not by luck). A candidate's score is the SSL summed over those slots
(eq. 1, the objective of eq. 10) plus a terminal value of the state reached, averaged over
``n_rollouts`` such rollouts (each with its own common random numbers; the dynamics are
deterministic given the actions, so the base policy's sampling is the only noise; with
``greedy_rollouts`` the copies follow the base's most probable action after the first slot
instead, and the score has no noise at all):
``battery_value`` × the swarm's battery in kJ, and/or a learned ``value_fn``. Each uncertain
UAV then takes its best-scoring candidate.

``mode="independent"`` improves every uncertain UAV against the others' base actions at once
(one batch a slot); ``mode="sequential"`` improves them one after another in this slot's
turn order, each against the improved actions of the UAVs before it (one batch per position,
the multi-agent rollout of Bertsekas 2020, which keeps the cost linear in U).

The scores are computed by one of two engines with the same results (``engine``): the
``"reference"`` one simulates every candidate's copy and evaluates the base policy on all of
its UAVs; the ``"fast"`` one (the default since 2026-12-24) simulates each env's *base
rollout* (the joint base action, which every candidate equal to its UAV's base draw plays)
once, steps all the copies of a slot as one simulator batch without the per-UAV rewards (the
score reads the SSL alone), and every simulated slot runs the base policy once per distinct
(observation, mask) among all the batch's UAV rows, found from the state (a candidate's copy
shares most rows with its base rollout, and copies share rows with one another); every row
then draws with its own uniform (same probabilities, same common random number: the same
draw). ``results/bench_rollout.md`` measures both (``scripts/bench_rollout.py``).

This is a *planner*: it reads the simulator state (and copies it, never writing to it), so
it is a complete-information method like EPG, labelled as such in every table, and a teacher
for the decentralised students (:func:`uavsb3.training.expert_iteration.expert_iteration`).
After each :meth:`RolloutScheduler.act` it leaves :attr:`~RolloutScheduler.last_logits`
(the log of its target distribution: the base distribution where no rollout ran, the chosen
action sharpened where one did) for a student to learn from, the rollout advantage of every
candidate (:attr:`~RolloutScheduler.last_advantages`: its score minus the mean score of its
UAV's candidates, for an actor update, :mod:`uavsb3.training.rollout_advantage`), and
per-slot counts in :attr:`~RolloutScheduler.stats`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.maskable.policies import MaskableActorCriticPolicy
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import preprocess_obs
from torch import nn

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.policies.local import LocalFeaturesExtractor
from uavsb3.policies.masking import mask_logits
from uavsb3.schedulers.base import check_obs, observed_config
from uavsb3.schedulers.policy import PolicyScheduler, is_recurrent

__all__ = ["RolloutScheduler", "RolloutStats", "ROLLOUT_MODES", "ROLLOUT_ENGINES",
           "base_probabilities", "battery_value_of", "rollout_advantages"]

ROLLOUT_MODES = ("independent", "sequential")
#: How the lookahead is computed (:class:`RolloutScheduler`'s ``engine``).
ROLLOUT_ENGINES = ("fast", "reference")
#: Fewer rows than this go through torch's matrix-vector kernels, whose sums round unlike
#: the matrix-matrix ones: the fast engine pads a smaller batch to keep its rows' results
#: those of the batch they would have been part of.
_MIN_ROWS = 8

#: A learned terminal value: the simulator copies after the lookahead -> ``(n_envs,)``.
ValueFn = Callable[[UAVSim], np.ndarray]


def _memory_is_off(policy: Any) -> bool:
    """Whether every LSTM of ``policy`` ignores its past state (recurrent weights 0 and the
    forget gate shut, as :func:`uavsb3.training.warm_start.memory_off` leaves them)."""
    for lstm in (m for m in policy.modules() if isinstance(m, th.nn.LSTM)):
        H = lstm.hidden_size
        for layer in range(lstm.num_layers):
            if getattr(lstm, f"weight_hh_l{layer}").abs().max() > 0:
                return False
            if lstm.bias:
                forget = (getattr(lstm, f"bias_ih_l{layer}")[H:2 * H]
                          + getattr(lstm, f"bias_hh_l{layer}")[H:2 * H])
                if forget.max() > -10:
                    return False
    return True


def base_probabilities(policy: Any, obs: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """``(..., 11)`` masked action probabilities of a memoryless ``policy`` for ``obs`` of
    shape ``(..., C, W, W)`` (a recurrent one from the zero state)."""
    lead = obs.shape[:-3]
    flat = th.as_tensor(obs.reshape(-1, *obs.shape[-3:]))
    with th.no_grad():
        if is_recurrent(policy):
            n_layers, _, hidden = policy.lstm_hidden_state_shape
            zeros = th.zeros(n_layers, flat.shape[0], hidden)
            dist, _ = policy.get_distribution(flat, (zeros, zeros), th.zeros(flat.shape[0]))
        else:
            dist = policy.get_distribution(flat)
        logits = mask_logits(dist.distribution.logits, masks.reshape(-1, N_ACTIONS))
        return th.softmax(logits, dim=-1).numpy().reshape(*lead, N_ACTIONS)


def _fast_probabilities(policy: Any, obs: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """:func:`base_probabilities` of ``(N, C, W, W)`` rows, computed as it computes them (bit
    for bit) but without building the distribution object: an SB3 feed-forward actor-critic's
    actor straight to its normalised logits (what ``Categorical`` stores), masked, softmax.
    Any other policy goes through :func:`base_probabilities`."""
    if (not isinstance(policy, (ActorCriticPolicy, MaskableActorCriticPolicy))
            or is_recurrent(policy)):
        return base_probabilities(policy, obs, masks)
    with th.no_grad():
        x = preprocess_obs(th.as_tensor(obs), policy.observation_space,
                           normalize_images=policy.normalize_images)
        latent = _run_mlp(policy.mlp_extractor.policy_net,
                          _actor_features(policy.pi_features_extractor, x))
        logits = nn.functional.linear(latent, policy.action_net.weight, policy.action_net.bias)
        logits = logits - logits.logsumexp(dim=-1, keepdim=True)
        if isinstance(policy, MaskableActorCriticPolicy):
            # MaskableCategorical normalises twice (built, then rebuilt unmasked), and the
            # second pass moves the last bits: so here too.
            logits = logits - logits.logsumexp(dim=-1, keepdim=True)
        logits = mask_logits(logits, masks.reshape(-1, N_ACTIONS))
        return th.softmax(logits, dim=-1).numpy()


def _actor_features(extractor: nn.Module, x: th.Tensor) -> th.Tensor:
    """``extractor(x)``, the same numbers; a flat :class:`LocalFeaturesExtractor` whose map
    channels come first fills its features in place (one copy of the maps, not two)."""
    maps = getattr(extractor, "_maps", None)
    if (not isinstance(extractor, LocalFeaturesExtractor) or extractor.trunk != "flat"
            or not th.equal(maps, th.arange(maps.numel()))):
        return extractor(x)
    n_map = maps.numel() * x.shape[-2] * x.shape[-1]
    out = th.empty(x.shape[0], extractor.features_dim, dtype=x.dtype)
    out[:, :n_map] = x[:, :maps.numel()].reshape(x.shape[0], n_map)
    out[:, n_map:] = extractor.self_features(x)
    return out


def _run_mlp(net: nn.Module, x: th.Tensor) -> th.Tensor:
    """``net(x)``, the same numbers, for a ``Sequential`` of linear layers and ReLUs without
    the modules' call overhead (the ReLUs in place on the layers' fresh outputs)."""
    if not isinstance(net, nn.Sequential) or not all(
            type(m) in (nn.Linear, nn.ReLU) for m in net):
        return net(x)
    fresh = False
    for m in net:
        if type(m) is nn.Linear:
            x, fresh = nn.functional.linear(x, m.weight, m.bias), True
        else:
            x = th.relu_(x) if fresh else th.relu(x)
    return x


def _padded_probabilities(policy: Any, obs: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """:func:`_fast_probabilities` of at least :data:`_MIN_ROWS` rows (repeating the first)."""
    n = obs.shape[0]
    if n >= _MIN_ROWS:
        return _fast_probabilities(policy, obs, masks)
    pad = np.zeros(_MIN_ROWS, dtype=np.int64)
    pad[:n] = np.arange(n)
    return _fast_probabilities(policy, obs[pad], masks[pad])[:n]




@functools.cache
def _hash_multipliers(m: int) -> np.ndarray:
    """``(m,)`` odd uint64 multipliers of the rows' hashes (:func:`_distinct_rows`), fixed."""
    draw = np.random.default_rng(20261224).integers(0, 2**63, m, dtype=np.int64)
    return draw.view(np.uint64) | np.uint64(1)


def _row_keys(roll: UAVSim, out: dict[str, np.ndarray] | None = None) -> np.ndarray:
    """``(N*U, m)`` int64: one row per UAV of the copies, equal where the base policy sees
    the same observation and the same action mask.

    Read off the state where the observation is a function of it (docs/obs.md §7: the maps
    of remaining demand and free slots over the UAV's window, which its cell fixes, its
    battery, and where observed its last action and what that action did; the mask follows
    from the cell, the battery, whether the cell holds a station and whether the UAV is
    down). With the neighbour channels (the other UAVs over the window) the observations
    and masks themselves are the keys.

    :param out: arrays to write into, kept by the caller from one slot to the next (the
        keys of a large batch are megabytes, and a fresh allocation of that size costs as
        much as filling it): filled in on the first call.
    """
    N, U, n = roll.n_envs, roll.n_uavs, roll.config.n_cells
    if roll.config.obs_neighbours:
        obs = roll.observe().reshape(N * U, -1)
        return np.concatenate([obs.view(np.int32).astype(np.int64),
                               roll.action_masks().reshape(N * U, -1)], axis=1)
    window_cells = roll.geometry.window_cells
    n_own = 3 if roll.config.obs_own_action else 0
    m = 5 + n_own + window_cells.shape[1]
    out = {} if out is None else out
    if "keys" not in out:
        out["keys"] = np.empty((N, U, m), dtype=np.int64)
        out["index"] = np.empty((N, U, window_cells.shape[1]), dtype=np.int64)
    keys, index = out["keys"], out["index"]
    # Each cell's (remaining demand, free slots) as one code, 0 off the grid (the sentinel).
    code = np.zeros((N, n + 1), dtype=np.int64)
    code[:, :n] = (roll.remaining_demand() << 20) + roll.free_slots() + 1
    cell = roll.cell
    keys[..., 0] = cell
    keys[..., 1] = roll.battery.view(np.int64)
    keys[..., 2] = roll.last_action if roll.config.obs_last_action else 0
    keys[..., 3] = np.take_along_axis(roll.slots, cell, axis=1) > 0
    keys[..., 4] = roll.failed if roll.config.failures is not None else 0
    if n_own:
        keys[..., 5:8] = roll.own_last.view(np.int32)
    np.take(window_cells, cell, axis=0, out=index, mode="clip")
    index += (np.arange(N) * (n + 1))[:, None, None]
    np.take(code.ravel(), index, out=keys[..., 5 + n_own:], mode="clip")
    return keys.reshape(N * U, m)


def _distinct_rows(keys: np.ndarray, out: dict[str, np.ndarray] | None = None,
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of ``keys``: the index of each one's first row, and for every row
    the position of its own among them (``keys[first[inverse]] == keys``, checked: rows
    whose hashes collide are kept apart). ``out``: as :func:`_row_keys`'."""
    h = keys.view(np.uint64) @ _hash_multipliers(keys.shape[1])
    _, first, inverse = np.unique(h, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    out = {} if out is None else out
    if out.get("check", np.empty(0)).shape != keys.shape:
        out["check"] = np.empty(keys.shape, dtype=keys.dtype)
        out["unequal"] = np.empty(keys.shape, dtype=bool)
    check, unequal = out["check"], out["unequal"]
    np.take(keys, first[inverse], axis=0, out=check, mode="clip")
    clash = np.flatnonzero(np.not_equal(keys, check, out=unequal).any(axis=1))
    if clash.size:  # a row like no other with its hash: a representative of its own
        inverse[clash] = first.size + np.arange(clash.size)
        first = np.concatenate([first, clash])
    return first, inverse


def _draw(p: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF draw of one action per row of ``p`` (``(..., 11)``) from uniforms ``u``."""
    cdf = np.cumsum(p, axis=-1)
    return np.minimum((cdf < u[..., None] * cdf[..., -1:]).sum(-1), N_ACTIONS - 1)


def battery_value_of(base: PolicyScheduler, config: ScenarioConfig,
                     seeds: Sequence[int]) -> float:
    """The base policy's SSL per kJ spent (serving and flying) over episodes on ``seeds``: what
    one kJ left in a battery is worth to it, the default terminal value per kJ (measured on
    ``config`` observed as the base observes it)."""
    config = observed_config(base, config)
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=list(seeds))
    base.reset(len(seeds), seeds=list(seeds), config=config)
    spent = 0.0
    for _ in range(config.horizon):
        result = sim.step(base.act(sim.observe(), sim))
        spent += float((result.served * config.serve_kj + result.moved * config.fly_kj).sum())
    return float(sim.ssl_sum.sum() / max(spent, 1e-9))


def rollout_advantages(n: int, pair: np.ndarray, acts: np.ndarray, scores: np.ndarray,
                       ) -> np.ndarray:
    """``(n, 11)``: each candidate's score minus the mean score of its UAV's candidates
    (``pair``: the UAV's flat index, ``acts``: the candidate actions), NaN off them; the
    advantages both rollout planners leave for expert iteration's actor update."""
    total = np.bincount(pair, weights=scores, minlength=n)
    count = np.bincount(pair, minlength=n)
    adv = np.full((n, N_ACTIONS), np.nan, dtype=np.float32)
    adv[pair, acts] = scores - total[pair] / np.maximum(count[pair], 1)
    return adv


@dataclass
class RolloutStats:
    """Running counts of a :class:`RolloutScheduler` since its last reset."""

    slots: int = 0
    decisions: int = 0  # UAV-slots
    improved: int = 0  # UAV-slots with a rollout
    changed: int = 0  # UAV-slots whose chosen action differs from the base draw
    rollouts: int = 0  # candidate rollouts simulated
    sim_slots: int = 0  # simulated env-slots (rollouts x their length)
    # What was computed for them: env-slots of simulator copies stepped, and UAV rows the
    # base policy evaluated (the fast engine shares the base rollout and evaluates each
    # distinct row of a simulated slot once, so it computes fewer of both than sim_slots
    # implies).
    copy_slots: int = 0
    policy_rows: int = 0
    hinted: int = 0  # UAV-slots whose hint differed from the base's most probable action
    hint_taken: int = 0  # of those, UAV-slots that took the hint's action
    per_slot: list[int] = field(default_factory=list)


class RolloutScheduler:
    """One-step lookahead with base-policy rollouts (see the module docstring).

    :param base: the base policy as a scheduler (``load_policy(...)`` or a
        :class:`~uavsb3.schedulers.policy.PolicyScheduler`); its policy must be memoryless
        (feed-forward, or recurrent with its memory off); it is never stepped itself.
    :param horizon: slots simulated per candidate, the first included (H).
    :param top_k: candidates per uncertain UAV (its most probable actions).
    :param p_sure: a UAV whose top probability is at least this keeps its base action.
    :param p_min: a candidate must have at least this probability under the base.
    :param battery_value: terminal value per kJ left in the swarm's batteries (the base's
        SSL per kJ spent, :func:`battery_value_of`, is the measured choice); 0 with a
        ``value_fn`` uses the learned value alone.
    :param value_fn: optional learned terminal value of the copies (see :data:`ValueFn`).
    :param mode: ``"independent"`` or ``"sequential"`` (see the module docstring).
    :param sharpen: the target distribution puts ``1 - sharpen`` on the chosen action of an
        improved UAV and ``sharpen`` × the base distribution on all (:attr:`last_logits`).
    :param max_batch: at most this many simulator copies are stepped together (memory).
    :param n_rollouts: rollouts per candidate, its score their mean (the score's noise falls
        as ``1 / sqrt(n_rollouts)`` at ``n_rollouts`` times the cost).
    :param greedy_rollouts: after the first slot the copies follow the base's most probable
        action (a deterministic base: scores without noise) instead of sampling it.
    :param max_improved: at most this many uncertain UAVs of an env get rollouts in a slot,
        drawn at random among them (0: all of them). The others keep their base action and
        their target stays the base distribution. The lookahead's cost grows as the
        candidates times U (each copy simulates the whole swarm), so about as U² without a
        cap and as U with one: the cap is what makes large swarms affordable to label.
    :param seed: seeds the random numbers (combined with each reset's seeds).
    :param hint: optional complete-information scheduler (e.g. ``EPGScheduler()``) asked
        every slot: where its action differs from the base's most probable one, the UAV gets
        rollouts for both (besides its usual candidates), so the lookahead also tries the
        moves the base is sure not to make. It is told the executed actions
        (``observe_executed``), as DAgger tells a teacher.
    :param engine: how the scores are computed, the same scores either way (``"fast"``, the
        default: each env's base rollout, the one of every candidate that is its UAV's base
        action, is simulated once per repeat, and each simulated slot asks the base policy
        once per distinct (observation, mask) among the batch's UAV rows, each row drawing
        with its own uniform; the actor's logits without SB3's distribution object;
        ``"reference"``: every candidate's copy simulated and evaluated in full, the
        computation the fast one is tested against).
    :param torch_threads: torch's intra-op threads while :meth:`act` runs (restored after);
        None: the process's setting (what the planner used before 2026-12-24). Its forward
        passes are matrices of a few thousand rows or fewer: on a few cores that other jobs
        share, a pool of several threads spends most of every operation waiting for its
        threads (the ``today`` and ``reference 1 thread`` rows of
        ``results/bench_rollout.md``: the same computation), so one thread is the default;
        the results do not depend on it. On a machine of its own with many cores, None may
        be faster.
    """

    def __init__(self, base: PolicyScheduler, horizon: int = 20, top_k: int = 4,
                 p_sure: float = 0.97, p_min: float = 0.03, battery_value: float = 10.0,
                 value_fn: ValueFn | None = None, mode: str = "independent",
                 sharpen: float = 0.05, max_batch: int = 4096, n_rollouts: int = 1,
                 greedy_rollouts: bool = False, max_improved: int = 0, seed: int = 0,
                 name: str | None = None, hint: Any = None, engine: str = "fast",
                 torch_threads: int | None = 1):
        if not isinstance(base, PolicyScheduler) or base.q_policy:
            raise ValueError(f"base: expected an actor-critic PolicyScheduler (e.g. "
                             f"load_policy(...)), got {type(base).__name__}")
        if base.recurrent and not _memory_is_off(base.policy):
            raise ValueError("base: a recurrent policy with its memory on cannot be rolled "
                             "out from copies of the simulator alone (its LSTM state would "
                             "have to be copied too); use a memoryless policy")
        for arg, value, lo in (("horizon", horizon, 1), ("top_k", top_k, 2),
                               ("max_batch", max_batch, 1), ("n_rollouts", n_rollouts, 1),
                               ("max_improved", max_improved, 0)):
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise ValueError(f"{arg}: expected an integer >= {lo}, got {value!r}")
        if not 0 < p_sure <= 1:
            raise ValueError(f"p_sure: expected a number in (0, 1], got {p_sure!r}")
        if not 0 <= p_min < 0.5:
            raise ValueError(f"p_min: expected a number in [0, 0.5), got {p_min!r}")
        if not battery_value >= 0:
            raise ValueError(f"battery_value: expected a number >= 0, got {battery_value!r}")
        if mode not in ROLLOUT_MODES:
            raise ValueError(f"mode: expected one of {ROLLOUT_MODES}, got {mode!r}")
        if not 0 <= sharpen < 1:
            raise ValueError(f"sharpen: expected a number in [0, 1), got {sharpen!r}")
        if engine not in ROLLOUT_ENGINES:
            raise ValueError(f"engine: expected one of {ROLLOUT_ENGINES}, got {engine!r}")
        if torch_threads is not None and (isinstance(torch_threads, bool) or not isinstance(
                torch_threads, int) or torch_threads < 1):
            raise ValueError(f"torch_threads: expected None or an integer >= 1, got "
                             f"{torch_threads!r}")
        if value_fn is not None and not callable(value_fn):
            raise ValueError(f"value_fn: expected a callable or None, got {value_fn!r}")
        self.base = base
        self.horizon, self.top_k, self.p_sure, self.p_min = horizon, top_k, p_sure, p_min
        self.battery_value = float(battery_value)
        self.value_fn = value_fn
        self.mode = mode
        self.sharpen = float(sharpen)
        self.max_batch = max_batch
        self.n_rollouts = n_rollouts
        if not isinstance(greedy_rollouts, bool):
            raise ValueError(f"greedy_rollouts: expected a bool, got {greedy_rollouts!r}")
        if greedy_rollouts and n_rollouts > 1:
            # Greedy copies are deterministic: every repeat would score the same.
            raise ValueError(f"n_rollouts: greedy rollouts have no noise to average, so "
                             f"n_rollouts must be 1 with greedy_rollouts=True, got {n_rollouts}")
        self.greedy_rollouts = greedy_rollouts
        self.max_improved = max_improved
        if hint is not None and not (callable(getattr(hint, "act", None))
                                     and callable(getattr(hint, "reset", None))):
            raise ValueError(f"hint: expected a scheduler (reset and act) or None, got "
                             f"{type(hint).__name__}")
        self.hint = hint
        self.engine = engine
        self.torch_threads = torch_threads
        self.seed = int(seed)
        self.name = name or f"rollout[{getattr(base, 'name', type(base.policy).__name__)}]"
        self._rng = np.random.default_rng(self.seed)
        self.stats = RolloutStats()
        #: ``(E*U, 11)`` log target probabilities of the last :meth:`act`.
        self.last_logits: np.ndarray | None = None
        #: ``(E, U)`` bool: which UAVs a rollout decided in the last :meth:`act`.
        self.last_improved: np.ndarray | None = None
        #: ``(E*U, 11)`` each candidate's score minus the mean score of its UAV's candidates
        #: in the last :meth:`act` (the rollout advantage); NaN for every other action (the
        #: candidates are ``~np.isnan(last_advantages)``).
        self.last_advantages: np.ndarray | None = None

    # ------------------------------------------------------------------ Scheduler
    def observation_options(self) -> dict[str, Any]:
        """What the base policy observes (the copies are observed the same way)."""
        declare = getattr(self.base, "observation_options", None)
        return dict(declare()) if callable(declare) else {}

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if config is not None and config.obs_intents:
            raise ValueError("obs_intents: the rollout over a student plays every UAV of its "
                             "copies at once, so no copy shows this slot's intents; on local "
                             "intent sharing use the rollout over EPG (epg_rollout)")
        self.base.reset(n_envs, seeds, config)
        if self.hint is not None:
            self.hint.reset(n_envs, seeds, config)
        entropy = [self.seed, 7] + [int(s) for s in (seeds or []) if s is not None]
        self._rng = np.random.default_rng(entropy)
        self.stats = RolloutStats()

    def act(self, obs: np.ndarray, full_state: UAVSim) -> np.ndarray:
        if self.torch_threads is None:
            return self._act(obs, full_state)
        before = th.get_num_threads()
        th.set_num_threads(self.torch_threads)
        try:
            return self._act(obs, full_state)
        finally:
            th.set_num_threads(before)

    def _act(self, obs: np.ndarray, full_state: UAVSim) -> np.ndarray:
        obs = check_obs(obs)
        if not isinstance(full_state, UAVSim):
            raise ValueError("full_state: the rollout scheduler plans on the simulator "
                             "(a complete-information method); pass the UAVSim")
        sim = full_state
        E, U = obs.shape[:2]
        masks = sim.action_masks()
        if self.engine == "fast":
            p = _fast_probabilities(self.base.policy, obs.reshape(E * U, *obs.shape[2:]),
                                    masks).reshape(E, U, N_ACTIONS)
        else:
            p = base_probabilities(self.base.policy, obs, masks)
        actions = _draw(p, self._rng.random((E, U)))
        base_actions = actions.copy()
        # One uniform per (repeat, env, slot ahead, UAV), shared by all candidates of an env.
        steps = int(min(self.horizon, sim.config.horizon - sim.t.max()))
        crn = self._rng.random((self.n_rollouts, E, max(steps - 1, 0), U))
        hint = hinted = None
        if self.hint is not None:
            hint = np.asarray(self.hint.act(obs, sim), dtype=np.int64)
            hinted = self._hinted(p, masks, hint)
        envs, uavs, acts = self._candidates(p, hint, hinted)
        improved = np.zeros((E, U), dtype=bool)
        scores = np.zeros(envs.size)
        if envs.size:
            if self.mode == "independent":
                groups = [np.arange(envs.size)]
            else:  # by position in this slot's turn order among each env's uncertain UAVs
                groups = self._by_turn(sim.turn_rank(), envs, uavs)
            for group in groups:
                score = self._score(sim, actions, envs[group], uavs[group], acts[group], crn,
                                    steps)
                self._choose(actions, envs[group], uavs[group], acts[group], score)
                scores[group] = score
            improved[envs, uavs] = True
        self._tally(E * U, improved, actions != base_actions, envs.size * self.n_rollouts,
                    steps)
        self.last_improved = improved
        if hint is not None:
            self.stats.hinted += int(hinted.sum())
            self.stats.hint_taken += int((hinted & (actions == hint)).sum())
            self.observe_executed(actions)
        self.last_advantages = rollout_advantages(E * U, envs * U + uavs, acts, scores)
        self.last_logits = self._target_logits(p, actions, improved)
        return actions.astype(np.int64)

    def observe_executed(self, actions: np.ndarray) -> None:
        """Another executor acted (DAgger's student-executed fields): the hint's next slot
        starts from what was executed, not from the planner's choice."""
        tell = getattr(self.hint, "observe_executed", None)
        if callable(tell):
            tell(actions)

    # ------------------------------------------------------------------ the lookahead
    def _candidates(self, p: np.ndarray, hint: np.ndarray | None = None,
                    hinted: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Flat ``(env, uav, action)`` of every candidate, UAV-major within each env, each
        UAV's candidates from the most probable under the base (``hinted``: where ``hint``
        also gets a candidate, :meth:`_hinted`)."""
        order = np.argsort(-p, axis=-1, kind="stable")[..., :self.top_k]
        ok = np.take_along_axis(p, order, axis=-1) >= max(self.p_min, 1e-12)
        uncertain = (p.max(-1) < self.p_sure) & (ok.sum(-1) >= 2)
        hinted = np.zeros_like(uncertain) if hint is None else hinted.copy()
        wanted = uncertain | hinted
        if self.max_improved and (wanted.sum(-1) > self.max_improved).any():
            keep = self._draw_capped(wanted)
            uncertain &= keep
            hinted &= keep
        ok &= uncertain[..., None]
        if hint is None:
            e, u, j = np.nonzero(ok)
            return e, u, order[e, u, j]
        table = np.zeros(p.shape, dtype=bool)
        np.put_along_axis(table, order, ok, axis=-1)
        e, u = np.nonzero(hinted)
        table[e, u, p[e, u].argmax(-1)] = True
        table[e, u, hint[e, u]] = True
        e, u, a = np.nonzero(table)
        listing = np.lexsort((-p[e, u, a], u, e))
        return e[listing], u[listing], a[listing]

    @staticmethod
    def _hinted(p: np.ndarray, masks: np.ndarray, hint: np.ndarray) -> np.ndarray:
        """``(E, U)`` bool: the hint's action is allowed and not the base's most probable."""
        if hint.shape != p.shape[:2]:
            raise ValueError(f"hint: expected actions of shape {p.shape[:2]}, got {hint.shape}")
        allowed = np.take_along_axis(masks, hint[..., None], axis=-1)[..., 0]
        return allowed & (hint != p.argmax(-1))

    def _draw_capped(self, uncertain: np.ndarray) -> np.ndarray:
        """``(E, U)`` bool: ``max_improved`` of each env's uncertain UAVs, drawn uniformly."""
        key = np.where(uncertain, self._rng.random(uncertain.shape), np.inf)
        rank = np.argsort(np.argsort(key, axis=-1, kind="stable"), axis=-1, kind="stable")
        return rank < self.max_improved

    @staticmethod
    def _by_turn(rank: np.ndarray, envs: np.ndarray, uavs: np.ndarray) -> list[np.ndarray]:
        """Candidate indices grouped by their UAV's position among its env's uncertain UAVs
        in turn order (group 0: each env's first uncertain UAV to act)."""
        pos = np.zeros(envs.size, dtype=np.int64)
        for e in np.unique(envs):
            here = np.flatnonzero(envs == e)
            ranks = rank[e, uavs[here]]
            pos[here] = np.searchsorted(np.unique(ranks), ranks)
        return [np.flatnonzero(pos == k) for k in range(pos.max() + 1)]

    def _score(self, sim: UAVSim, actions: np.ndarray, envs: np.ndarray, uavs: np.ndarray,
               acts: np.ndarray, crn: np.ndarray, steps: int) -> np.ndarray:
        """Lookahead score of each candidate (the mean over its ``n_rollouts`` rollouts),
        ``max_batch`` copies at a time, by the scheduler's engine."""
        if self.engine == "fast" and self.max_batch >= 2:
            return self._score_fast(sim, actions, envs, uavs, acts, crn, steps)
        return self._score_reference(sim, actions, envs, uavs, acts, crn, steps)

    def _score_reference(self, sim: UAVSim, actions: np.ndarray, envs: np.ndarray,
                         uavs: np.ndarray, acts: np.ndarray, crn: np.ndarray,
                         steps: int) -> np.ndarray:
        """:meth:`_score` with every rollout simulated and evaluated in full."""
        n, C = self.n_rollouts, envs.size
        repeat = np.repeat(np.arange(n), C)
        envs, uavs, acts = np.tile(envs, n), np.tile(uavs, n), np.tile(acts, n)
        score = np.empty(n * C)
        for lo in range(0, n * C, self.max_batch):
            sl = slice(lo, lo + self.max_batch)
            score[sl] = self._score_batch(sim, actions, envs[sl], uavs[sl], acts[sl],
                                          repeat[sl], crn, steps)
        return score.reshape(n, C).mean(axis=0)

    def _score_batch(self, sim: UAVSim, actions: np.ndarray, envs: np.ndarray,
                     uavs: np.ndarray, acts: np.ndarray, repeat: np.ndarray,
                     crn: np.ndarray, steps: int) -> np.ndarray:
        """Scores of one batch of rollouts, rollout ``i`` drawing its base actions from the
        uniforms ``crn[repeat[i], envs[i]]``."""
        roll = sim.select(envs, copy_rngs=False)
        first = actions[envs].copy()
        first[np.arange(envs.size), uavs] = acts
        score = roll.step(first).ssl.copy()
        for h in range(steps - 1):
            p = base_probabilities(self.base.policy, roll.observe(), roll.action_masks())
            ahead = p.argmax(-1) if self.greedy_rollouts else _draw(p, crn[repeat, envs, h])
            score += roll.step(ahead).ssl
        score += self._terminal(roll)
        self.stats.sim_slots += envs.size * steps
        self.stats.copy_slots += envs.size * steps
        self.stats.policy_rows += envs.size * sim.n_uavs * (steps - 1)
        return score

    def _terminal(self, roll: UAVSim) -> np.ndarray | float:
        """The terminal value of every copy of ``roll`` after the lookahead."""
        value: np.ndarray | float = 0.0
        if self.battery_value:
            value = self.battery_value * roll.battery.sum(axis=1)
        if self.value_fn is not None:
            value = value + np.asarray(self.value_fn(roll),
                                       dtype=np.float64).reshape(roll.n_envs)
        return value

    def _score_fast(self, sim: UAVSim, actions: np.ndarray, envs: np.ndarray,
                    uavs: np.ndarray, acts: np.ndarray, crn: np.ndarray,
                    steps: int) -> np.ndarray:
        """:meth:`_score_reference`'s scores, computing less (the ``engine`` docstring).

        A candidate whose action is its UAV's current one plays its env's joint action: its
        rollout is the env's *base rollout* (same copy, same common random numbers), simulated
        once per repeat and env. Every other candidate's copy is stepped beside its base
        rollout, in one batch (:meth:`_score_batch_fast`), where each slot the base policy
        evaluates every distinct UAV row once: a row equal to the base rollout's gets its
        probabilities, and with its uniform its draw. An env whose only candidate differs
        from the joint action has no base rollout (it would save nothing). A group split
        across batches takes its base copy into the next one as well.
        """
        n, C = self.n_rollouts, envs.size
        own = acts == actions[envs, uavs]
        group_env = np.unique(envs)
        G = group_env.size
        slot_of_env = np.searchsorted(group_env, envs)
        kids = np.flatnonzero(~own)
        n_kids = np.bincount(slot_of_env[kids], minlength=G)
        has_base = np.bincount(slot_of_env[own], minlength=G).astype(bool) | (n_kids > 1)
        # Jobs, one a copy: per group (repeat, env) its base copy (candidate -1) where it has
        # one, then its candidates that differ from the joint action, in listing order.
        bases = np.flatnonzero(np.tile(has_base, n))
        job_group = np.concatenate([bases,
                                    (np.arange(n)[:, None] * G + slot_of_env[kids]).ravel()])
        job_cand = np.concatenate([np.full(bases.size, -1), np.tile(kids, n)])
        order = np.lexsort((job_cand, job_group))
        job_group, job_cand = job_group[order], job_cand[order]
        # A root: a base copy, or a candidate of a group without one (a batch that starts
        # at a candidate of a group with a base copy takes that copy along).
        root = (job_cand < 0) | ~has_base[job_group % G]
        job_score = np.empty(job_group.size)
        lo = 0
        while lo < job_group.size:
            hi = min(lo + self.max_batch - 1, job_group.size)  # room for a split group's base
            idx = np.arange(lo, hi)
            if not root[lo]:  # a group split across batches: its base copy again
                idx = np.concatenate([[np.searchsorted(job_group, job_group[lo])], idx])
            job_score[idx] = self._score_batch_fast(
                sim, actions, group_env[job_group[idx] % G], job_group[idx] // G, uavs, acts,
                job_cand[idx], crn, steps)
            lo = hi
        # Every candidate's score: its own copy's, or its group's base rollout's.
        per = np.empty((n, C))
        base_of = np.full(n * G, -1)
        base_of[job_group[job_cand < 0]] = np.flatnonzero(job_cand < 0)
        owners = np.flatnonzero(own)
        per[:, owners] = job_score[base_of.reshape(n, G)[:, slot_of_env[owners]]]
        played = job_cand >= 0
        per[job_group[played] // G, job_cand[played]] = job_score[played]
        self.stats.sim_slots += n * C * steps
        return per.mean(axis=0)

    def _score_batch_fast(self, sim: UAVSim, actions: np.ndarray, envs: np.ndarray,
                          repeat: np.ndarray, uavs: np.ndarray, acts: np.ndarray,
                          cand: np.ndarray, crn: np.ndarray, steps: int) -> np.ndarray:
        """Scores of one batch of copies: copy ``i`` plays candidate ``cand[i]`` (an index
        into ``uavs``/``acts``; -1: the joint action) in env ``envs[i]`` with the uniforms of
        repeat ``repeat[i]``. Every slot the base policy evaluates each distinct (observation,
        mask) of the batch's UAV rows once (:func:`_row_keys`), and every row draws from its
        own probabilities with its own uniform."""
        N, U = envs.size, sim.n_uavs
        roll = sim.select(envs, copy_rngs=False)
        first = actions[envs].copy()
        plays = np.flatnonzero(cand >= 0)
        first[plays, uavs[cand[plays]]] = acts[cand[plays]]
        score = roll.step(first, rewards=False).ssl.copy()
        uniforms = crn[repeat, envs]  # (N, steps - 1, U)
        rows, buffers = 0, {}
        for h in range(steps - 1):
            one, inverse = _distinct_rows(_row_keys(roll, buffers), buffers)
            where = np.divmod(one, U)
            p = _padded_probabilities(self.base.policy, roll.observe(rows=where),
                                      roll.action_masks(rows=where))[inverse]
            rows += one.size
            ahead = (p.argmax(-1) if self.greedy_rollouts
                     else _draw(p, uniforms[:, h].ravel()))
            score += roll.step(ahead.reshape(N, U), rewards=False).ssl
        score += self._terminal(roll)
        self.stats.copy_slots += N * steps
        self.stats.policy_rows += rows
        return score

    @staticmethod
    def _choose(actions: np.ndarray, envs: np.ndarray, uavs: np.ndarray, acts: np.ndarray,
                score: np.ndarray) -> None:
        """Each (env, UAV)'s best candidate into ``actions`` (ties: the more probable one,
        listed first)."""
        pair = envs * actions.shape[1] + uavs
        # Sort by pair, then by score descending (stable: listing order breaks ties).
        order = np.lexsort((-score, pair))
        first = np.ones(order.size, dtype=bool)
        first[1:] = pair[order][1:] != pair[order][:-1]
        best = order[first]
        actions[envs[best], uavs[best]] = acts[best]

    def _target_logits(self, p: np.ndarray, actions: np.ndarray,
                       improved: np.ndarray) -> np.ndarray:
        """log of the target distribution a student learns (the class docstring)."""
        chosen = np.zeros_like(p)
        np.put_along_axis(chosen, actions[..., None], 1.0, axis=-1)
        target = np.where(improved[..., None], (1 - self.sharpen) * chosen + self.sharpen * p, p)
        with np.errstate(divide="ignore"):
            logits = np.log(target)
        return np.maximum(logits, -1e8).reshape(-1, N_ACTIONS).astype(np.float32)

    def _tally(self, decisions: int, improved: np.ndarray, changed: np.ndarray,
               n_rollouts: int, steps: int) -> None:
        s = self.stats
        s.slots += 1
        s.decisions += decisions
        s.improved += int(improved.sum())
        s.changed += int(changed.sum())
        s.rollouts += n_rollouts
        s.per_slot.append(n_rollouts)

    def __repr__(self) -> str:
        return (f"RolloutScheduler({self.name}, H={self.horizon}, top_k={self.top_k}, "
                f"p_sure={self.p_sure}, c={self.battery_value:g}, mode={self.mode}, "
                f"n_rollouts={self.n_rollouts}, greedy_rollouts={self.greedy_rollouts}, "
                f"max_improved={self.max_improved})")

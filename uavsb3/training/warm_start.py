"""Warm start: behaviour cloning and DAgger into a shared policy, recurrent or feed-forward.

A teacher runs through the same :class:`~uavsb3.schedulers.Scheduler` interface as every
method: the greedy heuristic (same local observations as the student) or EPG (a *privileged*
teacher: complete information, in-slot best response). The student is any sb3-contrib
``RecurrentActorCriticPolicy`` (the paper's :class:`~uavsb3.policies.DualEnergyCnnLstmPolicy`)
or a feed-forward actor-critic policy (:class:`~uavsb3.policies.MaskableLocalMlpPolicy`), sees
only its own observation and acts by sampling from its masked distribution.

Round 0 clones the teacher's own trajectories; each DAgger round k >= 1 lets the student act
(each UAV's executed action is the teacher's with probability ``beta_k = 0.5**k``, the last
round ``0``), labels every visited state with the teacher's action, aggregates and retrains.
Training unrolls the student's LSTM over chunks of the recorded UAV trajectories from the
state it had when the chunk began (stored at collection, as the replay of §V-C stores
``(h, c)``), discards the first ``burn_in`` steps of each chunk and minimises the
cross-entropy of the masked distribution against the teacher's label. A feed-forward student
trains on single samples drawn from all rounds' data (``batch_samples`` per step).

Why DAgger and not plain cloning: with the teacher's states only, 98-99 % accuracy still
strands UAVs (1.5 % of samples are switches of action, and a missed switch to CHARGE leaves
the UAV empty far from a station); DAgger trains on the states the student itself reaches.
"""

from __future__ import annotations

import contextlib
import copy
import math
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
import torch as th
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from sb3_contrib.common.recurrent.type_aliases import RNNStates

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.policies.masking import mask_logits
from uavsb3.schedulers import EPGScheduler, make_scheduler
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.schedulers.policy import PolicyScheduler, TurnRecord, is_recurrent
from uavsb3.schedulers.rollout import RolloutScheduler

__all__ = ["DaggerSettings", "TeacherData", "collect", "critic_only", "critic_parameters",
           "dagger", "dagger_settings", "idle_dagger_settings", "make_teacher", "memory_off",
           "refresh_states", "round_parts", "train_bc", "TEACHERS"]

#: Rule teachers by name (complete information all; ``epg_rollout`` is the rollout over
#: EPG with its defaults, :class:`~uavsb3.schedulers.epg_rollout.EPGRolloutScheduler`;
#: ``epg-respond`` is EPG whose labels, on a scenario with ``obs_intents``, respond to what
#: the UAVs before each one executed: ``EPGScheduler(respond_to_executed=True)``).
TEACHERS = ("greedy", "epg", "epg-raster", "epg-async", "epg-lookahead",
            "epg-lookahead-raster", "epg_rollout", "epg-respond")


@dataclass(frozen=True)
class DaggerSettings:
    """:param rounds: DAgger rounds after the cloning round 0.
    :param n_envs: fields per round (each a full episode of ``horizon`` slots).
    :param chunk: UAV-trajectory chunk length trained on (stored state at its start).
    :param burn_in: leading steps of a chunk only unrolled, not trained on.
    :param batch_chunks: chunks per gradient step.
    :param epochs_first, epochs: passes over the aggregated data after round 0 / later rounds.
    :param learning_rate: Adam learning rate (cosine-annealed within a round).
    :param beta_decay: executed action is the teacher's with probability ``beta_decay**k``
        in round k (the last round: 0, the student alone).
    :param sample: the student samples its actions (True) or takes the argmax.
    :param switch_weight: a sample whose label differs from the UAV's previous executed action
        (a *switch*: serve -> fly to a station, fly -> charge, charge -> serve) weighs
        ``1 + switch_weight``. About 1 % of EPG's labels are switches and the rest repeat the
        last action, so plain cloning (worse with the own-last-action channels, which make
        "repeat" 98 % accurate) learns to repeat and strands the UAV empty far from a station.
    :param keep_best: with an ``evaluate_fn``, end with the weights of the round it scored
        highest, not the last round's: DAgger is not monotone here (as beta reaches 0 the
        teacher labels states it would never reach with moves a local policy cannot follow,
        and the student can lose coverage in its last round).
    :param refresh_states: before each round's training, recompute every stored chunk-start
        state with the current student (:func:`refresh_states`).
    :param class_weight_power: each label's loss is weighted by ``freq(label) ** -power``
        (normalised to mean 1); 0 is the plain cross-entropy. Moves toward a station are 1-2 %
        of EPG's labels, yet a missed one strands the UAV.
    :param batch_samples: samples per gradient step of a feed-forward student.
    :param epoch_samples: an epoch draws at most this many samples of the aggregated data at
        random (whole chunks for a recurrent student; 0: all of it). The data grows every
        round; this keeps a round's training cost fixed (e.g. one round's worth of samples).
    :param seed: seeds the training fields (``seed * 100_000 + 1_000 * round + e`` -- keep
        evaluation seeds out of that range), the sampling and torch.
    :param memory: whether a recurrent student trains with its LSTM state. False: its
        memory is switched off by its weights first (:func:`memory_off`: the state no longer
        reaches any output) and it trains on single samples shuffled over all data, as a
        feed-forward student does (``batch_samples`` a step), which is ~50x more gradient
        steps per pass than chunks of ``chunk`` correlated slots; it acts unchanged through
        the recurrent path.
    :param n_uavs: swarm sizes U of the training fields: every round collects ``n_envs``
        fields of each size and pools them (the per-UAV observation does not depend on U, so
        one student learns the crowded and the sparse regimes of Fig. 2/3's x axis); empty:
        the config's U only. Field ``e`` of the ``i``-th size is ``seed * 100_000 + 1_000 *
        round + i * n_envs + e``, the same fields as before for one size.
    """

    rounds: int = 4
    n_envs: int = 24
    chunk: int = 50
    burn_in: int = 10
    batch_chunks: int = 48
    epochs_first: int = 4
    epochs: int = 3
    learning_rate: float = 1e-3
    beta_decay: float = 0.5
    sample: bool = True
    switch_weight: float = 0.0
    refresh_states: bool = True
    keep_best: bool = True
    class_weight_power: float = 0.0
    batch_samples: int = 1024
    epoch_samples: int = 0
    seed: int = 1
    n_uavs: tuple[int, ...] = ()
    memory: bool = True

    def __post_init__(self) -> None:
        sizes = self.n_uavs
        if isinstance(sizes, int | str) or not all(
                isinstance(u, int) and not isinstance(u, bool) and u >= 1 for u in sizes):
            raise ValueError(f"n_uavs: expected a sequence of integers >= 1, got {sizes!r}")
        object.__setattr__(self, "n_uavs", tuple(int(u) for u in sizes))
        for name in ("n_envs", "chunk", "batch_chunks", "epochs_first", "epochs", "seed",
                     "batch_samples"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {v!r}")
        if isinstance(self.rounds, bool) or not isinstance(self.rounds, int) or self.rounds < 0:
            raise ValueError(f"rounds: expected an integer >= 0, got {self.rounds!r}")
        if not 0 <= self.burn_in < self.chunk:
            raise ValueError(f"burn_in: expected 0 <= burn_in < chunk ({self.chunk}), "
                             f"got {self.burn_in!r}")
        if not self.switch_weight >= 0:
            raise ValueError(f"switch_weight: expected a number >= 0, got {self.switch_weight!r}")
        if (isinstance(self.epoch_samples, bool) or not isinstance(self.epoch_samples, int)
                or self.epoch_samples < 0):
            raise ValueError(f"epoch_samples: expected an integer >= 0, "
                             f"got {self.epoch_samples!r}")
        if not 0 <= self.class_weight_power <= 1:
            raise ValueError(f"class_weight_power: expected a number in [0, 1], "
                             f"got {self.class_weight_power!r}")
        if not 0 < self.beta_decay < 1:
            raise ValueError(f"beta_decay: expected a number in (0, 1), got {self.beta_decay!r}")
        if not isinstance(self.memory, bool):
            raise ValueError(f"memory: expected True or False, got {self.memory!r}")
        if self.n_envs * max(1, len(self.n_uavs)) > 1_000:
            raise ValueError(f"n_envs: at most 1000 fields a round (n_envs x len(n_uavs)), got "
                             f"{self.n_envs} x {max(1, len(self.n_uavs))}")


def dagger_settings(mapping: Mapping[str, Any], recurrent: bool = True) -> DaggerSettings:
    """The :class:`DaggerSettings` of a run's ``warm_start`` mapping (the hyperparameter
    entry's, ``--set warm_start.<field>``), refusing a key that is no field and one that
    would take no effect on this student (:func:`idle_dagger_settings`).

    :param mapping: the settings given.
    :param recurrent: whether the student is recurrent (its LSTM trained on chunks).
    :raises ValueError: naming the key and what would make it take effect.
    """
    if not isinstance(mapping, Mapping):
        raise ValueError(f"warm_start: expected a mapping of DaggerSettings fields, got "
                         f"{type(mapping).__name__}")
    known = [f.name for f in fields(DaggerSettings)]
    unknown = sorted(set(mapping) - set(known))
    if unknown:
        raise ValueError(f"warm_start.{unknown[0]}: not a DAgger setting (DaggerSettings "
                         f"fields: {known})")
    settings = DaggerSettings(**mapping)
    idle = idle_dagger_settings(mapping, settings, recurrent)
    if idle:
        raise ValueError("; ".join(f"warm_start.{k}: {why}" for k, why in idle.items()))
    return settings


def idle_dagger_settings(given: Iterable[str], settings: DaggerSettings,
                         recurrent: bool = True) -> dict[str, str]:
    """The settings among ``given`` that :func:`dagger` would not read with ``settings`` on
    a student that is ``recurrent`` or not, each with what would make it take effect."""
    given = set(given)
    out: dict[str, str] = {}
    if settings.rounds == 0:
        for name in ("epochs", "beta_decay"):
            if name in given:
                out[name] = ("read only by DAgger rounds after round 0, and rounds is 0; set "
                             "warm_start.rounds >= 1 or drop it")
    elif settings.rounds == 1 and "beta_decay" in given:
        out["beta_decay"] = ("with rounds 1 the only DAgger round is the student's alone "
                             "(beta 0); it takes effect with warm_start.rounds >= 2")
    chunks = recurrent and settings.memory
    for name in ("batch_chunks", "burn_in", "refresh_states"):
        if name in given and not chunks:
            out[name] = ("read only when a recurrent student trains with its memory on "
                         "chunks; this one trains on single samples ("
                         + ("memory false" if recurrent else "a feed-forward student")
                         + "): drop it, or use batch_samples")
    if "batch_samples" in given and chunks:
        out["batch_samples"] = ("read only when the student trains on single samples "
                                "(warm_start.memory false, or a feed-forward student); "
                                "this recurrent student trains on chunks: use batch_chunks")
    if "memory" in given and not recurrent:
        out["memory"] = "the student is feed-forward (it has no memory to switch): drop it"
    return out


@dataclass
class TeacherData:
    """Chunks of UAV trajectories labelled by the teacher.

    :ivar obs: ``(K, chunk, C, W, W)`` float16 observations.
    :ivar masks: ``(K, chunk, 11)`` bool action masks.
    :ivar labels: ``(K, chunk)`` teacher actions.
    :ivar prev: ``(K, chunk)`` the action the UAV executed the slot before (REST at t = 0).
    :ivar states: ``(2, n_layers, K, H)`` the student's actor LSTM ``(h, c)`` at each chunk's
        first step (zeros at an episode start).
    :ivar n_seq: UAV trajectories per chunk position (chunk ``i`` is position ``i // n_seq``
        of trajectory ``i % n_seq``); 0 for concatenated data.
    :ivar probs: ``(K, chunk, 11)`` float16 action probabilities of a *policy* teacher (its
        masked distribution; the label is a draw from it), None for a rule teacher. With
        them the student is trained on the whole distribution (policy distillation).
    :ivar advantages: ``(K, chunk, 11)`` float32 rollout advantages of a rollout teacher
        (:attr:`~uavsb3.schedulers.rollout.RolloutScheduler.last_advantages` or
        :attr:`~uavsb3.schedulers.epg_rollout.EPGRolloutScheduler.last_advantages`), NaN off
        its candidates; None for any other teacher.
    """

    obs: np.ndarray
    masks: np.ndarray
    labels: np.ndarray
    prev: np.ndarray
    states: np.ndarray
    coverage: list[float] = field(default_factory=list)
    n_seq: int = 0
    probs: np.ndarray | None = None
    advantages: np.ndarray | None = None

    def __len__(self) -> int:
        return self.labels.shape[0]

    @staticmethod
    def concat(parts: Sequence[TeacherData]) -> TeacherData:
        soft = [p.probs is not None for p in parts]
        if any(soft) and not all(soft):
            raise ValueError("parts: cannot pool a policy teacher's data (probabilities) "
                             "with a rule teacher's (labels only)")
        return TeacherData(np.concatenate([p.obs for p in parts]),
                           np.concatenate([p.masks for p in parts]),
                           np.concatenate([p.labels for p in parts]),
                           np.concatenate([p.prev for p in parts]),
                           np.concatenate([p.states for p in parts], axis=2),
                           [c for p in parts for c in p.coverage],
                           probs=np.concatenate([p.probs for p in parts]) if all(soft) else None,
                           advantages=_concat_optional([p.advantages for p in parts]))


def _concat_optional(parts: list[np.ndarray | None]) -> np.ndarray | None:
    """Concatenated when every part has the array, None when none has it."""
    present = [p is not None for p in parts]
    if any(present) and not all(present):
        raise ValueError("parts: cannot pool a rollout teacher's data (advantages) with "
                         "another teacher's")
    return np.concatenate(parts) if parts and all(present) else None


def tell_teacher(teacher: object, executed: np.ndarray) -> None:
    """Make a stateful teacher believe the executed (possibly the student's) actions were its
    own: EPG's standing profile, the greedy rule's last action, a rollout expert's hint."""
    tell = getattr(teacher, "observe_executed", None)
    if callable(tell):
        tell(executed)
        return
    for attr in ("_standing", "_last_action"):
        if getattr(teacher, attr, None) is not None:
            setattr(teacher, attr, executed.copy())


Teacher = str | PolicyScheduler | RolloutScheduler | EPGRolloutScheduler

#: The planners whose every ``act`` leaves its candidates' rollout advantages
#: (``last_advantages``), which :func:`collect` records for the advantage update.
PLANNERS = (RolloutScheduler, EPGRolloutScheduler)


def is_distribution_teacher(teacher: object) -> bool:
    """Whether ``teacher`` leaves the distribution its actions came from after every ``act``
    (``last_logits``: a policy, or a rollout planner's sharpened target), which a student then
    learns whole instead of the drawn label."""
    return isinstance(teacher, PolicyScheduler | RolloutScheduler)


def make_teacher(teacher: Teacher) -> Any:
    """A rule teacher by name (:data:`TEACHERS`), or a distribution teacher as it is: a
    :class:`~uavsb3.schedulers.policy.PolicyScheduler` (e.g. a shipped student from
    :func:`~uavsb3.schedulers.card.load_policy`) or a
    :class:`~uavsb3.schedulers.rollout.RolloutScheduler` or
    :class:`~uavsb3.schedulers.epg_rollout.EPGRolloutScheduler` (the experts of expert
    iteration; the latter's labels are its actions, it has no distribution)."""
    if isinstance(teacher, PLANNERS):
        return teacher
    if isinstance(teacher, PolicyScheduler):
        if teacher.q_policy:
            raise ValueError("teacher: a Q-policy has no action distribution to distil")
        return teacher
    if teacher not in TEACHERS:
        raise ValueError(f"teacher: expected one of {TEACHERS}, a PolicyScheduler or a "
                         f"RolloutScheduler, got {teacher!r}")
    if teacher == "epg-respond":
        return EPGScheduler(respond_to_executed=True)
    return make_scheduler(teacher)


def collect(policy: RecurrentActorCriticPolicy, teacher_name: Teacher, config: ScenarioConfig,
            seeds: Sequence[int], beta: float, chunk: int, sample: bool = True,
            rng_seed: int = 0) -> TeacherData:
    """One episode per seed; each UAV executes the teacher's action with probability ``beta``,
    else the student's; every step is labelled with the teacher's action (and, for a policy
    teacher, the teacher's action probabilities)."""
    teacher = make_teacher(teacher_name)
    responding = getattr(teacher, "respond_to_executed", False)
    if responding and not config.obs_intents:
        raise ValueError("teacher: epg-respond's labels respond to the intents a student "
                         "observes, and this scenario has none (obs_intents is off); use epg")
    soft = is_distribution_teacher(teacher)
    E, U, T = len(seeds), config.n_uavs, config.horizon
    if T % chunk:
        raise ValueError(f"chunk: expected a divisor of the horizon {T}, got {chunk}")
    sim = UAVSim(config, n_envs=E)
    sim.reset(seeds=list(seeds))
    teacher.reset(E, seeds=list(seeds), config=config)
    student = PolicyScheduler(policy, deterministic=not sample, seed=rng_seed)
    student.reset(E, seeds=list(seeds), config=config)
    rng = np.random.default_rng([rng_seed, 7])
    N = E * U
    obs_shape = sim.observe().shape[2:]
    obs_buf = np.empty((T, N, *obs_shape), dtype=np.float16)
    mask_buf = np.empty((T, N, N_ACTIONS), dtype=bool)
    label_buf = np.empty((T, N), dtype=np.int64)
    prev_buf = np.zeros((T, N), dtype=np.int64)
    prob_buf = np.empty((T, N, N_ACTIONS), dtype=np.float16) if soft else None
    planner = isinstance(teacher, PLANNERS)
    adv_buf = np.full((T, N, N_ACTIONS), np.nan, dtype=np.float32) if planner else None
    # A feed-forward student has no state: one placeholder unit keeps the layout.
    n_layers, _, H = policy.lstm_hidden_state_shape if student.recurrent else (1, 0, 1)
    state_buf = np.zeros((2, n_layers, T // chunk, N, H), dtype=np.float32)
    policy.set_training_mode(False)
    for t in range(T):
        obs = sim.observe()
        masks = sim.action_masks()
        if t % chunk == 0 and student._state is not None:
            state_buf[0, :, t // chunk] = student._state[0].numpy()
            state_buf[1, :, t // chunk] = student._state[1].numpy()
        executes = rng.random((E, U)) < beta
        if responding:  # on obs_intents (checked above): EPG's labels and the student's
            # turns interleave (EPGScheduler.label_in_turns)
            a_teacher, obs, executed = _respond_in_turns(student, teacher, sim, executes)
        else:
            a_teacher = teacher.act(obs, sim)
            if soft:  # the masked distribution the teacher's label was drawn from
                prob_buf[t] = th.softmax(th.as_tensor(teacher.last_logits), dim=-1).numpy()
            if adv_buf is not None:
                adv_buf[t] = teacher.last_advantages
            if config.obs_intents:  # the student acts in turn order on what was executed
                obs, executed = _student_in_turns(student, sim, a_teacher, executes)
            else:
                executed = np.where(executes, a_teacher, student.act(obs, sim))
        obs_buf[t] = obs.reshape(N, *obs_shape)
        mask_buf[t], label_buf[t] = masks.reshape(N, -1), a_teacher.ravel()
        if t + 1 < T:
            prev_buf[t + 1] = executed.ravel()
        tell_teacher(teacher, executed)
        sim.step(executed)
    coverage = [sim.episode_metrics(e)["coverage_ratio"] for e in range(E)]
    K = T // chunk

    def chunks(x: np.ndarray) -> np.ndarray:  # (T, N, ...) -> (K*N, chunk, ...), chunk-major
        x = x.reshape(K, chunk, N, *x.shape[2:]).swapaxes(1, 2)
        return x.reshape(K * N, chunk, *x.shape[3:])

    states = state_buf.reshape(2, n_layers, K * N, H)
    return TeacherData(chunks(obs_buf), chunks(mask_buf), chunks(label_buf), chunks(prev_buf),
                       states, coverage, n_seq=N,
                       probs=None if prob_buf is None else chunks(prob_buf),
                       advantages=None if adv_buf is None else chunks(adv_buf))


def _student_in_turns(student: PolicyScheduler, sim: UAVSim, a_teacher: np.ndarray,
                      teacher_executes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One slot of local intent sharing (``obs_intents``): the student acts in the slot's
    turn order, each UAV observing what the UAVs before it executed (the teacher's action
    where ``teacher_executes``, else the student's); those observations, the ones it is
    labelled on, and the executed actions."""
    def execute(envs: np.ndarray, uavs: np.ndarray, drawn: np.ndarray) -> np.ndarray:
        return np.where(teacher_executes[envs, uavs], a_teacher[envs, uavs], drawn)

    _, seen, executed = student.act_in_turns(sim, execute)
    return seen, executed


def _respond_in_turns(student: PolicyScheduler, teacher: EPGScheduler, sim: UAVSim,
                      teacher_executes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One slot of local intent sharing whose labels respond to what was executed: at each
    turn position EPG labels its UAVs given what the positions before executed, then the
    student draws on the same (its intents filled in) and the teacher's label is executed
    where ``teacher_executes``, else the student's draw. The labels, the observations and the
    executed actions."""
    turns = TurnRecord.start(sim)

    def commit(uavs: np.ndarray, choice: np.ndarray) -> np.ndarray:
        # EPG decides in the env's turn order, so its UAVs are the student's next position's
        if not np.array_equal(uavs, turns.order[:, turns.position]):
            raise RuntimeError("epg-respond: EPG's decision order left the slot's turn order")

        def execute(envs: np.ndarray, uavs: np.ndarray, drawn: np.ndarray) -> np.ndarray:
            return np.where(teacher_executes[envs, uavs], choice, drawn)
        return student.act_at_turn(sim, turns, execute)

    labels = teacher.label_in_turns(sim, commit)
    student.last_logits = turns.logits
    return labels, turns.observed, turns.executed


def refresh_states(policy: RecurrentActorCriticPolicy, data: TeacherData,
                   batch: int = 512) -> None:
    """Recompute the stored chunk-start states with the current policy, in place, by
    unrolling its actor LSTM along each recorded trajectory (chunk after chunk).

    Stored states go stale as the policy trains (round 0's come from the untrained
    student); a stale start state is a train/test mismatch the short burn-in cannot undo,
    since at evaluation the LSTM runs the whole episode from zero.
    """
    if not is_recurrent(policy):
        return
    if not data.n_seq:
        raise ValueError("data: refresh_states needs one collected part (n_seq > 0)")
    N, L = data.n_seq, data.obs.shape[1]
    K = len(data) // N
    n_layers, _, H = policy.lstm_hidden_state_shape
    policy.set_training_mode(False)
    with th.no_grad():
        for lo in range(0, N, batch):
            seqs = np.arange(lo, min(lo + batch, N))
            h = th.zeros(n_layers, len(seqs), H)
            c = th.zeros_like(h)
            for k in range(K):
                idx = k * N + seqs
                data.states[0][:, idx], data.states[1][:, idx] = h.numpy(), c.numpy()
                obs = th.as_tensor(data.obs[idx].astype(np.float32))
                _, (h, c) = policy.get_distribution(obs.reshape(-1, *obs.shape[2:]), (h, c),
                                                    th.zeros(len(seqs) * L))


#: Called after every gradient step with the step count (from 1); returning False stops the
#: training there (e.g. a learning curve that measures the clone at chosen steps).
StepHook = Callable[[int], bool | None]


def _after_step(policy: Any, on_step: StepHook | None, step: int) -> bool:
    """Run the hook (which may evaluate the policy) and put the policy back in training mode;
    whether to go on."""
    if on_step is None:
        return True
    go_on = on_step(step) is not False
    policy.set_training_mode(True)
    return go_on


def train_bc(policy: RecurrentActorCriticPolicy, data: TeacherData, epochs: int,
             settings: DaggerSettings, generator: np.random.Generator,
             log: Callable[[str], None] = print,
             on_step: StepHook | None = None) -> dict[str, float]:
    """Minimise the cross-entropy of the masked policy against the teacher's labels over
    ``epochs`` passes of ``data``; returns the last epoch's loss and label accuracy.

    :param on_step: see :data:`StepHook`.
    """
    if not is_recurrent(policy) or not settings.memory:
        return _train_bc_samples(policy, data, epochs, settings, generator, log, on_step)
    B, L, Pb = settings.batch_chunks, settings.chunk, settings.burn_in
    n_chunks = len(data)
    if settings.epoch_samples:
        n_chunks = min(n_chunks, max(1, settings.epoch_samples // L))
    n_batches = max(1, n_chunks // B)
    opt, sched = _optimizer(policy, settings, epochs * n_batches)
    class_w = _class_weights(data.labels, settings.class_weight_power)
    stats: dict[str, float] = {}
    stopped = False
    for epoch in range(epochs):
        t0, perm, tally = time.time(), generator.permutation(len(data)), _Tally()
        for i in range(n_batches):
            idx = np.sort(perm[i * B:(i + 1) * B])
            obs = th.as_tensor(data.obs[idx].astype(np.float32)).reshape(-1, *data.obs.shape[2:])
            state = (th.as_tensor(data.states[0][:, idx]), th.as_tensor(data.states[1][:, idx]))
            dist, _ = policy.get_distribution(obs, state, th.zeros(len(idx) * L))
            logits = mask_logits(dist.distribution.logits, data.masks[idx].reshape(-1, N_ACTIONS))
            logits = logits.reshape(len(idx), L, N_ACTIONS)[:, Pb:]
            labels = th.as_tensor(data.labels[idx][:, Pb:])
            # A teacher action the mask rules out (EPG may pick one) cannot be imitated.
            valid = th.as_tensor(np.take_along_axis(data.masks[idx][:, Pb:],
                                                    data.labels[idx][:, Pb:, None], 2)[..., 0])
            switch = th.as_tensor(data.labels[idx][:, Pb:] != data.prev[idx][:, Pb:])
            probs = None if data.probs is None else th.as_tensor(
                data.probs[idx][:, Pb:].astype(np.float32))
            loss = _weighted_ce(logits, labels, valid, switch, class_w, settings.switch_weight,
                                probs)
            opt.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
            opt.step()
            sched.step()
            tally.add(loss, len(idx), logits, labels, valid, switch)
            if not _after_step(policy, on_step, epoch * n_batches + i + 1):
                stopped = True
                break
        stats = tally.report(epoch, time.time() - t0, log)
        if stopped:
            break
    policy.set_training_mode(False)
    return stats


def _optimizer(policy: Any, settings: DaggerSettings, n_steps: int
               ) -> tuple[th.optim.Optimizer, th.optim.lr_scheduler.LRScheduler]:
    """Adam over the trainable parameters, cosine-annealed over ``n_steps``; the policy is put
    in training mode."""
    opt = th.optim.Adam([p for p in policy.parameters() if p.requires_grad],
                        lr=settings.learning_rate)
    policy.set_training_mode(True)
    return opt, th.optim.lr_scheduler.CosineAnnealingLR(opt, n_steps)


def _weighted_ce(logits: th.Tensor, labels: th.Tensor, valid: th.Tensor, switch: th.Tensor,
                 class_w: th.Tensor, switch_weight: float,
                 probs: th.Tensor | None = None) -> th.Tensor:
    """Masked cross-entropy against the teacher, each label weighted by its class weight and
    ``1 + switch_weight`` where it switches action; labels the mask rules out weigh 0. With
    a policy teacher's ``probs`` the target is its whole distribution (the KL divergence to
    it up to a constant) instead of the one drawn label."""
    if probs is None:
        logp = th.log_softmax(logits, dim=-1).gather(-1, labels[..., None])[..., 0]
    else:  # masked logits are -1e8 where the teacher's probability is 0: 0 * -1e8 = 0
        logp = (probs * th.log_softmax(logits, dim=-1)).sum(-1)
    weight = valid * class_w[labels] * (1.0 + switch_weight * switch)
    return -(logp * weight).sum() / weight.sum().clamp(min=1e-8)


class _Tally:
    """One epoch's loss and label accuracy (overall and on switches)."""

    def __init__(self) -> None:
        self.loss = self.n = self.correct = self.count = self.sw_correct = self.sw_count = 0.0

    def add(self, loss: th.Tensor, n: int, logits: th.Tensor, labels: th.Tensor,
            valid: th.Tensor, switch: th.Tensor) -> None:
        hit = (logits.argmax(-1) == labels) & valid
        self.loss += loss.item() * n
        self.n += n
        self.correct += float(hit.sum())
        self.count += float(valid.sum())
        self.sw_correct += float((hit & switch).sum())
        self.sw_count += float((valid & switch).sum())

    def report(self, epoch: int, seconds: float, log: Callable[[str], None]) -> dict[str, float]:
        stats = {"loss": self.loss / max(self.n, 1.0),
                 "accuracy": self.correct / max(self.count, 1.0),
                 "switch_accuracy": self.sw_correct / max(self.sw_count, 1.0),
                 "switch_share": self.sw_count / max(self.count, 1.0)}
        log(f"  epoch {epoch}: loss {stats['loss']:.4f} accuracy {stats['accuracy']:.4f} "
            f"switches {stats['switch_share']:.4f} of labels, accuracy "
            f"{stats['switch_accuracy']:.4f} ({seconds:.1f} s)")
        return stats


def _class_weights(labels: np.ndarray, power: float) -> th.Tensor:
    """``freq(label) ** -power`` per action, normalised to a mean weight of 1 over ``labels``."""
    counts = np.bincount(labels.ravel(), minlength=N_ACTIONS).astype(np.float64)
    class_w = np.where(counts > 0, (counts / counts.sum()) ** -power, 0.0)
    return th.as_tensor(class_w / (class_w * counts).sum() * counts.sum(), dtype=th.float32)


def _sample_logits(policy: Any, obs: th.Tensor) -> th.Tensor:
    """Logits of single samples: a feed-forward policy's, or a recurrent one's from the zero
    state (its memoryless form, see :func:`memory_off`)."""
    if not is_recurrent(policy):
        return policy.get_distribution(obs).distribution.logits
    n_layers, _, hidden = policy.lstm_hidden_state_shape
    zeros = th.zeros(n_layers, obs.shape[0], hidden)
    dist, _ = policy.get_distribution(obs, (zeros, zeros), th.zeros(obs.shape[0]))
    return dist.distribution.logits


def _train_bc_samples(policy: Any, data: TeacherData, epochs: int,
                      settings: DaggerSettings, generator: np.random.Generator,
                      log: Callable[[str], None],
                      on_step: StepHook | None = None) -> dict[str, float]:
    """:func:`train_bc` on single samples, shuffled over all data: a feed-forward student,
    or a recurrent one without memory (``settings.memory`` False)."""
    obs = data.obs.reshape(-1, *data.obs.shape[2:])  # views: chunks are contiguous
    masks, labels = data.masks.reshape(-1, N_ACTIONS), data.labels.reshape(-1)
    probs_all = None if data.probs is None else data.probs.reshape(-1, N_ACTIONS)
    switch_all = labels != data.prev.reshape(-1)
    valid_all = np.take_along_axis(masks, labels[:, None], 1)[:, 0]
    B, N = settings.batch_samples, len(labels)
    n_batches = max(1, math.ceil(min(N, settings.epoch_samples or N) / B))
    opt, sched = _optimizer(policy, settings, epochs * n_batches)
    class_w = _class_weights(labels, settings.class_weight_power)
    stats: dict[str, float] = {}
    stopped = False
    for epoch in range(epochs):
        t0, perm, tally = time.time(), generator.permutation(N), _Tally()
        for i in range(n_batches):
            idx = np.sort(perm[i * B:(i + 1) * B])
            logits = mask_logits(_sample_logits(policy, th.as_tensor(obs[idx].astype(np.float32))),
                                 masks[idx])
            y = th.as_tensor(labels[idx])
            valid, switch = th.as_tensor(valid_all[idx]), th.as_tensor(switch_all[idx])
            probs = None if probs_all is None else th.as_tensor(
                probs_all[idx].astype(np.float32))
            loss = _weighted_ce(logits, y, valid, switch, class_w, settings.switch_weight, probs)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tally.add(loss, len(idx), logits, y, valid, switch)
            if not _after_step(policy, on_step, epoch * n_batches + i + 1):
                stopped = True
                break
        stats = tally.report(epoch, time.time() - t0, log)
        if stopped:
            break
    policy.set_training_mode(False)
    return stats


def round_parts(policy: RecurrentActorCriticPolicy, teacher: Teacher, config: ScenarioConfig,
                settings: DaggerSettings, k: int, beta: float) -> list[TeacherData]:
    """Round ``k``'s labelled data: ``settings.n_envs`` fields of each training swarm size
    (``settings.n_uavs``, else the config's U), one :class:`TeacherData` per size."""
    parts = []
    for i, n_uavs in enumerate(settings.n_uavs or (config.n_uavs,)):
        cfg = config if n_uavs == config.n_uavs else config.replace(n_uavs=n_uavs)
        seeds = [settings.seed * 100_000 + 1_000 * k + i * settings.n_envs + e
                 for e in range(settings.n_envs)]
        parts.append(collect(policy, teacher, cfg, seeds, beta, settings.chunk,
                             sample=settings.sample, rng_seed=settings.seed * 1_000 + k + 100 * i))
    return parts


#: Forget-gate pre-activation bias of a memory-off LSTM: sigmoid(-20) = 2e-9 of the old cell
#: state survives a step.
FORGET_OFF_BIAS = -20.0


def memory_off(policy: Any) -> int:
    """Switch off the memory of every LSTM in ``policy``, in place: recurrent weights 0 and the
    forget gate closed (bias :data:`FORGET_OFF_BIAS`), so that neither ``h`` nor ``c`` of the
    last step reaches any output and the policy acting through its recurrent path is the
    function it is from the zero state. Training from the zero state leaves those weights
    where they are (their gradients are 0 there). Returns the number of LSTMs changed."""
    n = 0
    with th.no_grad():
        for lstm in (m for m in policy.modules() if isinstance(m, th.nn.LSTM)):
            H = lstm.hidden_size
            for layer in range(lstm.num_layers):
                getattr(lstm, f"weight_hh_l{layer}").zero_()
                if lstm.bias:
                    getattr(lstm, f"bias_hh_l{layer}")[H:2 * H] = 0.0  # gate order i, f, g, o
                    getattr(lstm, f"bias_ih_l{layer}")[H:2 * H] = FORGET_OFF_BIAS
            n += 1
    return n


def dagger(policy: RecurrentActorCriticPolicy, config: ScenarioConfig, teacher: Teacher = "epg",
           settings: DaggerSettings | None = None,
           evaluate_fn: Callable[[RecurrentActorCriticPolicy], float] | None = None,
           log: Callable[[str], None] = print,
           parts: list[TeacherData] | None = None) -> list[dict[str, float]]:
    """Clone ``teacher`` into ``policy`` (round 0), then ``settings.rounds`` DAgger rounds.

    :param policy: the student, trained in place.
    :param config: the training scenario.
    :param teacher: ``"greedy"``, ``"epg"`` or a policy teacher (:func:`make_teacher`).
    :param evaluate_fn: called after every round with the policy (e.g. coverage on
        validation seeds); its value is logged as ``eval``.
    :param parts: when given, every round's labelled data is appended to it (the aggregated
        DAgger data, e.g. the demonstrations of a fine-tuning run).
    :return: one dict per round (beta, data size, rollout coverage, loss, accuracy, eval).
    """
    settings = settings or DaggerSettings()
    th.manual_seed(settings.seed)
    generator = np.random.default_rng(settings.seed)
    parts = [] if parts is None else parts
    memoryless = is_recurrent(policy) and not settings.memory
    if memoryless:
        log(f"memory off: {memory_off(policy)} LSTMs (recurrent weights 0, forget gate shut)")
    history = []
    best: tuple[float, int, dict | None] = (-np.inf, -1, None)
    for k in range(settings.rounds + 1):
        beta = 1.0 if k == 0 else (0.0 if k == settings.rounds else settings.beta_decay ** k)
        t0 = time.time()
        new = round_parts(policy, teacher, config, settings, k, beta)
        parts.extend(new)
        t_collect = time.time() - t0
        rollout = float(np.mean([c for part in new for c in part.coverage]))
        log(f"round {k}: beta {beta:.3f}, rollout coverage {rollout:.4f} ({t_collect:.1f} s)")
        if settings.refresh_states and not memoryless:
            for old in parts:
                refresh_states(policy, old)
        stats = train_bc(policy, TeacherData.concat(parts),
                         settings.epochs_first if k == 0 else settings.epochs, settings,
                         generator, log)
        row = {"round": k, "beta": beta, "chunks": sum(len(p) for p in parts),
               "rollout_coverage": rollout, **stats,
               "collect_s": t_collect, "total_s": time.time() - t0}
        if evaluate_fn is not None:
            row["eval"] = float(evaluate_fn(policy))
            log(f"round {k}: eval {row['eval']:.4f}")
        history.append(row)
        if settings.keep_best and "eval" in row and row["eval"] > best[0]:
            best = (row["eval"], k, copy.deepcopy(policy.state_dict()))
    if settings.keep_best and best[2] is not None:
        policy.load_state_dict(best[2])
        for row in history:
            row["kept"] = row["round"] == best[1]
        log(f"kept round {best[1]} (eval {best[0]:.4f})")
    return history


def critic_parameters(policy: RecurrentActorCriticPolicy) -> list[th.nn.Parameter]:
    """The parameters only the value depends on (not the action distribution), found by
    graph reachability on one probe forward pass."""
    params = [p for p in policy.parameters() if p.requires_grad]
    obs = th.as_tensor(np.stack([policy.observation_space.sample() for _ in range(2)]))
    actions = th.zeros(2, dtype=th.long)
    if is_recurrent(policy):
        n_layers, _, hidden = policy.lstm_hidden_state_shape
        zeros = th.zeros(n_layers, 2, hidden)
        states = RNNStates((zeros, zeros), (zeros, zeros))
        values, log_prob, _ = policy.evaluate_actions(obs, actions, states, th.zeros(2))
    else:
        values, log_prob, _ = policy.evaluate_actions(obs, actions)
    pi = th.autograd.grad(log_prob.sum(), params, allow_unused=True, retain_graph=True)
    vf = th.autograd.grad(values.sum(), params, allow_unused=True)
    return [p for p, g_pi, g_vf in zip(params, pi, vf, strict=True)
            if g_pi is None and g_vf is not None]


@contextlib.contextmanager
def critic_only(policy: RecurrentActorCriticPolicy) -> Iterator[None]:
    """Freeze every parameter the action distribution depends on (a shared trunk too), so
    that RL inside the block fits the critic to the current policy's returns only."""
    keep = {id(p) for p in critic_parameters(policy)}
    frozen = [p for p in policy.parameters() if p.requires_grad and id(p) not in keep]
    for p in frozen:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p in frozen:
            p.requires_grad_(True)

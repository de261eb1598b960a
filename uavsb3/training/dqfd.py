"""DRQN from demonstrations: DQfD (Hester et al. 2018, "Deep Q-learning from Demonstrations").

The actor-critic students learn EPG's schedule by DAgger (:mod:`uavsb3.training.warm_start`);
a Q-learner can learn from the same teacher without labels on its own states. DQfD:

1. **Demonstrations** (:func:`collect_demonstrations`): the teacher (EPG by default, a
   privileged, complete-information scheduler) plays whole episodes on training fields; every
   UAV's trajectory -- its observations, the teacher's action ``a_E``, the reward the training
   scenario gives for it (times the model's ``reward_scale``), the action masks -- is stored in
   a :class:`~uavsb3.algorithms.recurrent.TrajectoryReplayBuffer` like the DRQN's own replay,
   with the DRQN network's LSTM state at every step.
2. **Pre-training** (:func:`pretrain_from_demonstrations`): :meth:`uavsb3.DRQN.pretrain` on the
   demonstrations alone, ``J_TD + λ_E J_E + λ_2 ||θ||²`` (n-step TD plus the large-margin loss
   ``J_E = max_{a valid} [Q(o, a) + l(a_E, a)] − Q(o, a_E)``, DQfD eq. 2 and 5), the greedy Q
   policy measured on monitor seeds every ``eval_every`` gradient steps (the learning curve),
   the stored states refreshed with the current network after each block, the best block's
   weights kept.
2b. **DAgger rounds** (optional, ``dagger_rounds``; Ross et al. 2011, applied to DQfD's
   large-margin loss): the demonstrations come from the teacher executing, and the DRQN then
   drifts into states the teacher never visits (low battery far from a station) where it has
   no label. Round ``r >= 1`` plays ``dagger_fields`` new training fields with the current
   DRQN's greedy (masked) action executed (or, per field with probability ``dagger_beta``,
   the teacher's), stores the teacher's action at each of those states as a separate
   *label* (:func:`collect_demonstrations` with ``beta < 1``), aggregates the fields with the
   previous rounds' and pre-trains again from the kept weights; TD uses the executed actions
   and their rewards, the large-margin loss the labels.
3. **Continued training** (optional): ``DRQN.learn`` with the demonstration replay kept, each
   batch ``demo_fraction`` demonstration segments (TD + margin) and the rest self-generated (TD
   only); :class:`MonitorCallback` measures the greedy policy on the same monitor seeds.

``scripts/train.py --algo drqn --warm-start epg`` runs 2 then 3 (knobs: the hyperparameter
entry's ``warm_start`` mapping, :class:`DemoSettings` fields, or ``--set warm_start.<field>``).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

from uavsb3.algorithms.drqn import DRQN
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_save_model
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE, UAVSim
from uavsb3.evaluation import evaluate, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import load_policy
from uavsb3.schedulers.policy import PolicyScheduler

__all__ = ["DemoSettings", "MonitorCallback", "collect_demonstrations", "demo_field_seeds",
           "dagger_description", "dagger_field_seeds", "greedy_scores", "label_agreement",
           "pretrain_from_demonstrations", "DEMO_TEACHERS", "LABELLING_TEACHERS",
           "check_teacher", "is_policy_teacher", "demo_settings"]

#: Rule teachers a DRQN can learn from (their actions, with the env's rewards).
DEMO_TEACHERS = ("epg", "greedy")
#: Teachers that can label states another executor reached (``beta < 1``). EPG's per-episode
#: memory is the last slot's profile (its standing profile, and the charging slots it counts
#: as held) and the return-to-charge latch, a function of the batteries and positions; after
#: a slot someone else executed, its profile is set to the executed actions
#: (:func:`_teacher_saw`). The greedy rule keeps its own last action, charging flag, heading
#: and random streams, which follow its own past actions: it cannot label another's states.
LABELLING_TEACHERS = ("epg",)
#: Field seeds of one block: ``seed * 100_000 + e`` for ``e`` below this.
_FIELD_BLOCK = 100_000


def is_policy_teacher(teacher: str) -> bool:
    """Whether ``teacher`` names a shipped policy (``<name>.zip`` with its ``<name>.json``
    card beside it) rather than one of the rules of :data:`DEMO_TEACHERS`. A shipped
    policy acts on its own observation, so it can label any state another executor reached."""
    if teacher in DEMO_TEACHERS or not str(teacher).endswith(".zip"):
        return False
    path = Path(teacher)
    return path.is_file() and path.with_suffix(".json").is_file()


def check_teacher(teacher: Any, labelling: bool = False) -> None:
    """Refuse a ``teacher`` that is neither a rule of :data:`DEMO_TEACHERS` nor a shipped
    policy, or (``labelling``: it must label states others executed) a rule that cannot."""
    if not isinstance(teacher, str) or not (teacher in DEMO_TEACHERS
                                            or is_policy_teacher(teacher)):
        raise ValueError(f"teacher: expected one of {DEMO_TEACHERS} or a shipped policy's .zip "
                         f"with its .json card beside it, got {teacher!r}")
    if labelling and teacher in DEMO_TEACHERS and teacher not in LABELLING_TEACHERS:
        raise ValueError(f"teacher: labelling states another executor reached needs one of "
                         f"{LABELLING_TEACHERS} or a shipped policy, got {teacher!r}")


def _demo_teacher(teacher: str, config: ScenarioConfig) -> tuple[Any, ScenarioConfig | None]:
    """The teacher as a scheduler, and the scenario it observes when that is not the
    learner's (a shipped policy reads its card's channels: ``sim.observe(as_config=...)``)."""
    if teacher in DEMO_TEACHERS:
        return make_scheduler(teacher), None
    policy = load_policy(teacher, config)
    return policy, observed_config(policy, config)


@dataclass(frozen=True)
class DemoSettings:
    """Knobs of DQfD's demonstration phase (the loss weights are the DRQN's ``demo_*``).

    :param teacher: the demonstrator, ``"epg"`` (default), ``"greedy"``, or a shipped
        policy's ``.zip`` (its card beside it; it acts as its card says, on its own
        observation: a decentralised demonstrator whose choices the DRQN's window can see).
    :param n_envs: demonstration fields (whole episodes of ``horizon`` slots, all UAVs).
    :param seed: the fields are seeds ``seed * 100_000 + e`` (``seed >= 1`` keeps them at or
        above 100000, away from every evaluation and monitor seed).
    :param pretrain_steps: gradient steps of pre-training on the demonstrations alone.
    :param eval_every: gradient steps between two measurements of the greedy Q policy on
        ``eval_seeds`` during pre-training (and the stored-state refresh).
    :param eval_seeds: monitor seeds of those measurements (default 500-507).
    :param keep_best: end pre-training with the weights of the measurement that scored the
        highest coverage on ``eval_seeds`` (else the last).
    :param refresh_states: recompute the demonstrations' stored LSTM states with the current
        network after every ``eval_every`` block.
    :param batch_size: segments per pre-training step (0: the DRQN's ``batch_size``).
    :param finetune_eval_freq: UAV-steps between measurements of the greedy policy on
        ``eval_seeds`` during continued training (:class:`MonitorCallback`; 0: none).
    :param dagger_rounds: DAgger rounds after the pre-training on the teacher's own
        demonstrations (round 0); 0: none (DQfD alone). Round ``r`` collects
        ``dagger_fields`` fields (seeds :func:`dagger_field_seeds`) executed by the current
        (kept) DRQN's greedy policy and labelled by the teacher, adds them to the
        demonstrations and pre-trains ``dagger_steps`` more gradient steps, measured every
        ``eval_every`` steps; ``keep_best`` keeps the best measurement over every round.
        After the last round the kept weights play one more round's fields (not trained on)
        to measure their agreement with the teacher's labels on their own states.
    :param dagger_fields: fields collected per DAgger round.
    :param dagger_steps: pre-training gradient steps per DAgger round.
    :param dagger_beta: per field of a DAgger round, the probability that the teacher
        executes instead of the DRQN (Ross et al.'s beta-mix; the teacher labels either way);
        0: the DRQN executes every field.
    """

    teacher: str = "epg"
    n_envs: int = 16
    seed: int = 1
    pretrain_steps: int = 4000
    eval_every: int = 500
    eval_seeds: tuple[int, ...] = field(default_factory=lambda: tuple(range(500, 508)))
    keep_best: bool = True
    refresh_states: bool = True
    batch_size: int = 0
    finetune_eval_freq: int = 0
    dagger_rounds: int = 0
    dagger_fields: int = 8
    dagger_steps: int = 1000
    dagger_beta: float = 0.0

    def __post_init__(self) -> None:
        check_teacher(self.teacher)
        for name, lo in (("n_envs", 1), ("seed", 1), ("pretrain_steps", 0), ("eval_every", 1),
                         ("batch_size", 0), ("finetune_eval_freq", 0), ("dagger_rounds", 0),
                         ("dagger_fields", 1), ("dagger_steps", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"{name}: expected an integer >= {lo}, got {v!r}")
        if self.n_envs > 1_000:
            raise ValueError(f"n_envs: at most 1000 demonstration fields, got {self.n_envs}")
        if self.dagger_fields > 1_000:
            raise ValueError(f"dagger_fields: at most 1000 fields a round, got "
                             f"{self.dagger_fields}")
        # The rounds' fields, and one more round's for the closing check, stay in the block.
        if self.n_envs + (self.dagger_rounds + 1) * self.dagger_fields > _FIELD_BLOCK:
            raise ValueError(f"dagger_rounds: n_envs + (dagger_rounds + 1) x dagger_fields "
                             f"must stay <= {_FIELD_BLOCK} (the fields of seed {self.seed}), "
                             f"got {self.n_envs} + {self.dagger_rounds + 1} x "
                             f"{self.dagger_fields}")
        beta = self.dagger_beta
        if isinstance(beta, bool) or not isinstance(beta, int | float) or not 0 <= beta <= 1:
            raise ValueError(f"dagger_beta: expected a number in [0, 1], got {beta!r}")
        object.__setattr__(self, "dagger_beta", float(beta))
        if (self.dagger_rounds and self.dagger_beta < 1 and self.teacher in DEMO_TEACHERS
                and self.teacher not in LABELLING_TEACHERS):
            raise ValueError(f"teacher: DAgger rounds (dagger_rounds={self.dagger_rounds}, "
                             f"dagger_beta={self.dagger_beta:g}) need a teacher that labels "
                             f"states others executed, one of {LABELLING_TEACHERS} or a shipped "
                             f"policy; got {self.teacher!r}")
        seeds = tuple(parse_seeds(self.eval_seeds))
        if not seeds:
            raise ValueError("eval_seeds: expected at least one seed")
        object.__setattr__(self, "eval_seeds", seeds)
        for name in ("keep_best", "refresh_states"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}: expected True or False, got {getattr(self, name)!r}")

    def field_seeds(self) -> list[int]:
        """The demonstration fields' seeds."""
        return demo_field_seeds(self.seed, self.n_envs)

    def dagger_seeds(self, round_: int) -> list[int]:
        """The fields of DAgger round ``round_`` (>= 1)."""
        return dagger_field_seeds(self.seed, self.n_envs, self.dagger_fields, round_)


#: DemoSettings fields read only by DAgger rounds (``dagger_rounds >= 1``).
_DAGGER_FIELDS = ("dagger_fields", "dagger_steps", "dagger_beta")


def demo_settings(mapping: Mapping[str, Any]) -> DemoSettings:
    """The :class:`DemoSettings` of a run's ``warm_start`` mapping (the hyperparameter
    entry's, ``--set warm_start.<field>``), refusing a key that is no field and one that
    would take no effect: ``dagger_fields``, ``dagger_steps`` or ``dagger_beta`` without
    DAgger rounds.

    :raises ValueError: naming the key and what would make it take effect.
    """
    if not isinstance(mapping, Mapping):
        raise ValueError(f"warm_start: expected a mapping of DemoSettings fields, got "
                         f"{type(mapping).__name__}")
    known = [f.name for f in fields(DemoSettings)]
    unknown = sorted(set(mapping) - set(known))
    if unknown:
        raise ValueError(f"warm_start.{unknown[0]}: not a DQfD setting (DemoSettings "
                         f"fields: {known})")
    settings = DemoSettings(**mapping)
    idle = [k for k in _DAGGER_FIELDS if k in mapping]
    if idle and settings.dagger_rounds == 0:
        raise ValueError(f"{', '.join('warm_start.' + k for k in idle)}: read only by DAgger "
                         f"rounds, and dagger_rounds is 0; set warm_start.dagger_rounds >= 1 "
                         f"or drop them")
    return settings


def demo_field_seeds(seed: int, n_envs: int) -> list[int]:
    """``seed * 100_000 + e`` for ``e < n_envs``."""
    return [seed * _FIELD_BLOCK + e for e in range(n_envs)]


def dagger_field_seeds(seed: int, n_envs: int, n_fields: int, round_: int) -> list[int]:
    """The ``n_fields`` fields of DAgger round ``round_ >= 1``: the next ones of the block
    after the ``n_envs`` demonstration fields and the earlier rounds', ``seed * 100_000 +
    n_envs + (round_ - 1) * n_fields + e`` (all >= 100000 for ``seed >= 1``)."""
    if isinstance(round_, bool) or not isinstance(round_, int) or round_ < 1:
        raise ValueError(f"round_: expected an integer >= 1, got {round_!r}")
    lo = seed * _FIELD_BLOCK + n_envs + (round_ - 1) * n_fields
    return list(range(lo, lo + n_fields))


def _teacher_saw(rule: Any, executed: np.ndarray) -> None:
    """Tell a labelling teacher what was executed this slot: EPG's standing profile (what a
    UAV does unless it revises, and which UAVs hold a charging slot) is the last slot's
    actions, which are the executed ones, not its labels, when another executor acted."""
    if not callable(getattr(rule, "observe_executed", None)):
        raise ValueError(f"teacher: {type(rule).__name__} cannot label states another "
                         f"executor reached")
    rule.observe_executed(executed)


def label_agreement(labels: np.ndarray, greedy: np.ndarray,
                    returning: np.ndarray | None = None) -> dict[str, Any]:
    """How often ``greedy`` (the DRQN's greedy actions) equals ``labels`` (the teacher's), by
    label class: ``rest``, ``serve``, ``charge``, ``fly`` (any of the 8 directions; the exact
    direction must match) and, with ``returning`` (the teacher's return-to-charge latch at
    each label), ``fly_to_station`` (FLY labels while returning); ``all`` over every label.

    :return: ``{class: {"labels": count, "agree": share or None}}``.
    """
    labels, greedy = np.asarray(labels).ravel(), np.asarray(greedy).ravel()
    if labels.shape != greedy.shape:
        raise ValueError(f"greedy: shape {greedy.shape}, labels {labels.shape}")
    fly = labels > CHARGE
    classes = {"all": np.ones_like(fly), "rest": labels == REST, "serve": labels == SERVE,
               "charge": labels == CHARGE, "fly": fly}
    if returning is not None:
        classes["fly_to_station"] = fly & np.asarray(returning, dtype=bool).ravel()
    out = {}
    for name, sel in classes.items():
        n = int(sel.sum())
        out[name] = {"labels": n, "agree": None if n == 0 else
                     round(float((labels[sel] == greedy[sel]).mean()), 4)}
    return out


def collect_demonstrations(model: DRQN, config: ScenarioConfig, seeds: Sequence[int],
                           teacher: str = "epg", beta: float = 1.0,
                           rng: np.random.Generator | None = None,
                           stats: dict[str, Any] | None = None
                           ) -> tuple[TrajectoryReplayBuffer, dict[str, float]]:
    """Play one episode on each field of ``seeds`` and store every UAV's trajectory as one
    slot of a replay the model can learn from.

    With ``beta = 1`` (default) the teacher executes every field and the stored actions are
    its own (DQfD's demonstrations). With ``beta < 1`` each field is executed, with
    probability ``beta`` (drawn per field from ``rng``), by the teacher, else by the model's
    greedy Q policy (argmax over the valid actions of its own observation, its LSTM state
    unrolled along the field; what :class:`~uavsb3.schedulers.policy.PolicyScheduler`
    deploys); the teacher's action at every state is stored as the slot's *label* (the
    buffer ``store_labels``), the executed action and its reward as the transition
    (DAgger-style demonstrations). The teacher must then be one of
    :data:`LABELLING_TEACHERS`: after each slot its memory of the last profile is set to the
    executed actions (:func:`_teacher_saw`).

    The rewards are those ``config`` gives (the model's training scenario: its shaping
    included) times ``model.reward_scale``; the stored LSTM states are ``model``'s network
    unrolled along the trajectory (zero at the start); the episode ends by the time limit, so
    its last transition bootstraps (not terminated), from the terminal observation.

    :param model: the DRQN that will learn (its observation space, masks and state shapes).
    :param config: the training scenario, observed as the model observes it.
    :param seeds: one field each.
    :param teacher: ``"epg"``, ``"greedy"`` or a shipped policy's ``.zip``
        (:func:`is_policy_teacher`).
    :param beta: per field, the probability that the teacher executes, in [0, 1].
    :param rng: the generator of those draws (default: seeded by the first field's seed).
    :param stats: when given, filled with ``teacher_fields`` / ``learner_fields`` (the
        fields each executed) and ``agreement`` (:func:`label_agreement` of the model's greedy
        action against the teacher's label, over the states each executor reached:
        ``teacher_executed`` and ``learner_executed``, the latter where the model acted).
    :return: the replay and the executed play's mean ``coverage_ratio`` and
        ``residual_energy_ratio`` on these fields.
    """
    if isinstance(beta, bool) or not isinstance(beta, int | float) or not 0 <= beta <= 1:
        raise ValueError(f"beta: expected a number in [0, 1], got {beta!r}")
    check_teacher(teacher, labelling=beta < 1)
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds: expected at least one demonstration field")
    E, U, T = len(seeds), config.n_uavs, config.horizon
    N = E * U
    sim = UAVSim(config, n_envs=E)
    sim.reset(seeds=list(seeds))
    obs_shape = tuple(sim.observe().shape[2:])
    if obs_shape != tuple(model.observation_space.shape):
        raise ValueError(f"config: observations of shape {obs_shape}, the model's are "
                         f"{tuple(model.observation_space.shape)} (train and demonstrate in "
                         f"the same scenario)")
    rule, rule_sees = _demo_teacher(teacher, config)
    rule.reset(E, seeds=list(seeds), config=config if rule_sees is None else rule_sees)
    labelled = beta < 1
    if rng is None:
        rng = np.random.default_rng(seeds[0])
    teacher_runs = (np.ones(E, dtype=bool) if not labelled else rng.random(E) < beta)
    learner_uav = np.repeat(~teacher_runs, U)  # (N,)
    # Twice the slots: closing the N trajectories at the end moves each UAV on to an empty
    # one, which must not be a slot just filled.
    buf = TrajectoryReplayBuffer(2 * N, T, model.observation_space, model.action_space,
                                 model._state_shapes(), N,
                                 n_action_masks=N_ACTIONS if model.use_masks else None,
                                 prefault=False, store_labels=labelled)
    q_net = model.policy.q_net
    model.policy.set_training_mode(False)
    h, c = (th.zeros((layers, N, hidden), device=model.device)
            for layers, hidden in model._state_shapes())
    obs = sim.observe().reshape(N, *obs_shape)
    masks = sim.action_masks().reshape(N, -1)
    no_end = np.zeros(N, dtype=bool)
    record = stats is not None
    all_labels, all_greedy, all_returning = [], [], []
    for t in range(T):
        seen = (obs.reshape(E, U, *obs_shape) if rule_sees is None
                else sim.observe(as_config=rule_sees))
        labels = rule.act(seen, sim).reshape(N)
        states = [h.cpu(), c.cpu()]
        with th.no_grad():
            q, (h, c) = q_net(th.as_tensor(obs[None], dtype=th.float32, device=model.device),
                              (h, c))
        if labelled or record:
            greedy = np.where(masks, q[0].cpu().numpy(), -np.inf).argmax(axis=1)
        actions = np.where(learner_uav, greedy, labels) if labelled else labels
        if record:
            all_labels.append(labels)
            all_greedy.append(greedy)
            returning = getattr(rule, "_returning", None)
            all_returning.append(np.zeros(N, dtype=bool) if returning is None
                                 else np.asarray(returning).reshape(N).copy())
        if labelled and rule_sees is None:  # a policy reads the executed slot off the sim
            _teacher_saw(rule, actions.reshape(E, U))
        result = sim.step(actions.reshape(E, U))
        next_obs = sim.observe().reshape(N, *obs_shape)
        next_masks = sim.action_masks().reshape(N, -1)
        last = t == T - 1
        buf.add(obs, next_obs, actions, result.rewards.reshape(N).astype(np.float32)
                * model.reward_scale, no_end, np.full(N, last), states,
                masks if model.use_masks else None, next_masks if model.use_masks else None,
                labels=labels if labelled else None)
        obs, masks = next_obs, next_masks
    metrics = [sim.episode_metrics(e) for e in range(E)]
    if record:
        lab, gre, ret = (np.stack(x) for x in (all_labels, all_greedy, all_returning))
        stats["teacher_fields"] = [s for s, run in zip(seeds, teacher_runs, strict=True) if run]
        stats["learner_fields"] = [s for s, run in zip(seeds, teacher_runs, strict=True)
                                   if not run]
        stats["agreement"] = {}
        for name, sel in (("teacher_executed", ~learner_uav), ("learner_executed", learner_uav)):
            if sel.any():
                stats["agreement"][name] = label_agreement(lab[:, sel], gre[:, sel],
                                                           ret[:, sel])
    return buf, {"coverage_ratio": float(np.mean([m["coverage_ratio"] for m in metrics])),
                 "residual_energy_ratio": float(np.mean([m["residual_energy_ratio"]
                                                         for m in metrics]))}


def greedy_scores(model: DRQN, config: ScenarioConfig, seeds: Sequence[int]) -> dict[str, float]:
    """Mean ``coverage_ratio`` and ``residual_energy_ratio`` of the model's greedy Q policy
    (argmax over the valid actions) on ``seeds`` (``uavsb3.evaluate``)."""
    result = evaluate(PolicyScheduler(model.policy, deterministic=True), config, list(seeds))
    model.policy.set_training_mode(False)
    return {"coverage_ratio": round(float(np.mean(result.values("coverage_ratio"))), 4),
            "residual_energy_ratio": round(float(np.mean(
                result.values("residual_energy_ratio"))), 4)}


def _baselines(config: ScenarioConfig, seeds: Sequence[int]) -> dict[str, dict[str, float]]:
    out = {}
    for name in ("serve", "epg", "greedy"):
        result = evaluate(make_scheduler(name), config, list(seeds))
        out[name] = {"coverage_ratio": round(float(np.mean(result.values("coverage_ratio"))), 4),
                     "residual_energy_ratio": round(float(np.mean(
                         result.values("residual_energy_ratio"))), 4)}
    return out


def pretrain_from_demonstrations(model: DRQN, config: ScenarioConfig, settings: DemoSettings,
                                 log: Callable[[str], None] = print) -> dict[str, Any]:
    """Collect the teacher's demonstrations into ``model`` (:meth:`DRQN.set_demonstrations`)
    and pre-train it on them (:meth:`DRQN.pretrain`), measuring the greedy Q policy on
    ``settings.eval_seeds`` before the first and after every ``eval_every`` steps; then, with
    ``settings.dagger_rounds``, the DAgger rounds (module docstring, 2b): each starts from the
    kept weights (the best measurement so far with ``keep_best``, else the last), collects
    ``dagger_fields`` fields the DRQN executes and the teacher labels, adds them to the
    demonstrations and pre-trains ``dagger_steps`` more steps, measured like round 0.

    The demonstration replay stays set on the model, so a following ``model.learn`` mixes it
    into every batch (``demo_fraction``).

    :return: the record of the phase: settings, demonstration fields and the teacher's score
        on them, always-SERVE / EPG / greedy on the monitor seeds, the ``curve`` (one point per
        measurement: round, gradient steps, losses, coverage, residual energy, wall seconds),
        the gradient steps (and round) whose weights were kept, and per DAgger round its
        fields, the DRQN's score on them and its agreement with the teacher's labels.
    """
    if not isinstance(model, DRQN):
        raise ValueError(f"model: expected a DRQN, got {type(model).__name__}")
    t0 = time.perf_counter()
    seeds = settings.field_seeds()
    buf, teacher_score = collect_demonstrations(model, config, seeds, settings.teacher)
    model.set_demonstrations(buf)
    log(f"demonstrations: {settings.teacher} on {len(seeds)} fields ({seeds[0]}-{seeds[-1]}), "
        f"{buf.n_transitions} transitions, coverage {teacher_score['coverage_ratio']:.4f}, "
        f"{time.perf_counter() - t0:.0f} s")
    baselines = _baselines(config, settings.eval_seeds)
    curve: list[dict[str, Any]] = []

    def measure(steps: int, losses: dict[str, float] | None, round_: int) -> float:
        score = greedy_scores(model, config, settings.eval_seeds)
        point = {"gradient_steps": steps, "uav_steps": 0, **score,
                 **({k: round(v, 5) for k, v in losses.items()} if losses else {}),
                 "wall_s": round(time.perf_counter() - t0, 1)}
        if settings.dagger_rounds:
            point["round"] = round_
        curve.append(point)
        log(f"pretrain {steps}: {point}")
        return score["coverage_ratio"]

    best = (measure(0, None, 0), 0, copy.deepcopy(model.policy.state_dict()), 0)
    done = 0
    batch = settings.batch_size or None

    def train(steps: int, round_: int) -> None:
        nonlocal best, done
        end = done + steps
        while done < end:
            block = min(settings.eval_every, end - done)
            losses = model.pretrain(block, batch_size=batch)
            done += block
            if settings.refresh_states:
                model.refresh_demonstration_states()
            cov = measure(done, losses, round_)
            if cov > best[0]:
                best = (cov, done, copy.deepcopy(model.policy.state_dict()), round_)

    def keep() -> tuple[int, int]:
        """Load the best weights (``keep_best``); the kept gradient steps and round."""
        if settings.keep_best and best[1] != done:
            model.policy.load_state_dict(best[2])
            if settings.refresh_states:
                model.refresh_demonstration_states()
            return best[1], best[3]
        return done, last_round

    last_round = 0
    train(settings.pretrain_steps, 0)
    kept, kept_round = keep()
    rounds: list[dict[str, Any]] = []
    for r in range(1, settings.dagger_rounds + 1):
        t1 = time.perf_counter()
        fields = settings.dagger_seeds(r)
        stats: dict[str, Any] = {}
        new, score = collect_demonstrations(
            model, config, fields, settings.teacher, beta=settings.dagger_beta,
            rng=np.random.default_rng([settings.seed, r]), stats=stats)
        buf = TrajectoryReplayBuffer.concatenate([buf, new])
        del new
        model.set_demonstrations(buf)
        agree = stats["agreement"]
        learner = agree.get("learner_executed", {})
        log(f"dagger round {r}: fields {fields[0]}-{fields[-1]} from the weights of step "
            f"{kept} (round {kept_round}), executed by the DRQN on "
            f"{len(stats['learner_fields'])}, the teacher on {len(stats['teacher_fields'])}; "
            f"executed coverage {score['coverage_ratio']:.4f}; greedy = label on the DRQN's "
            f"states: " + ", ".join(f"{k} {v['agree']} of {v['labels']}"
                                    for k, v in learner.items())
            + f"; {buf.n_transitions} transitions in all, {time.perf_counter() - t1:.0f} s")
        if settings.refresh_states:
            model.refresh_demonstration_states()
        start = done
        last_round = r
        train(settings.dagger_steps, r)
        rounds.append({"round": r, "fields": f"{fields[0]}-{fields[-1]}",
                       "start_gradient_steps": int(kept), "start_round": int(kept_round),
                       "learner_fields": len(stats["learner_fields"]),
                       "teacher_fields": len(stats["teacher_fields"]),
                       "executed_on_fields": {k: round(v, 4) for k, v in score.items()},
                       "agreement": agree, "demo_transitions": buf.n_transitions,
                       "gradient_steps": [start, done],
                       "best_coverage": max(pt["coverage_ratio"] for pt in curve
                                            if pt.get("round") == r),
                       "wall_s": round(time.perf_counter() - t1, 1)})
        kept, kept_round = keep()
    final: dict[str, Any] = {}
    if settings.dagger_rounds:
        # The kept weights on fields no round trained on: how many labels they now get right.
        fields = settings.dagger_seeds(settings.dagger_rounds + 1)
        stats = {}
        _, score = collect_demonstrations(model, config, fields, settings.teacher, beta=0.0,
                                          stats=stats)
        final = {"fields": f"{fields[0]}-{fields[-1]}",
                 "executed_on_fields": {k: round(v, 4) for k, v in score.items()},
                 "agreement": stats["agreement"]["learner_executed"]}
        log(f"kept weights on fields {final['fields']} (not trained on): coverage "
            f"{score['coverage_ratio']:.4f}; greedy = label: " + ", ".join(
                f"{k} {v['agree']} of {v['labels']}" for k, v in final["agreement"].items()))
    out = {"teacher": settings.teacher, "method": "dqfd",
           "settings": {k: (list(v) if isinstance(v, tuple) else v)
                        for k, v in asdict(settings).items()},
           "loss": {"demo_margin": model.demo_margin, "demo_weight": model.demo_weight,
                    "demo_l2": model.demo_l2, "demo_fraction": model.demo_fraction,
                    "n_step": model.n_step, "gamma": model.gamma},
           "demo_fields": f"{seeds[0]}-{seeds[-1]}", "demo_transitions": buf.n_transitions,
           "teacher_on_demo_fields": {k: round(v, 4) for k, v in teacher_score.items()},
           "monitor_seeds": f"{settings.eval_seeds[0]}-{settings.eval_seeds[-1]}",
           "baselines": baselines, "curve": curve, "kept_gradient_steps": kept,
           "pretrain_wall_s": round(time.perf_counter() - t0, 1)}
    if settings.dagger_rounds:
        out["dagger"] = {"rounds": rounds, "kept_round": int(kept_round),
                         "beta": settings.dagger_beta, "kept_on_new_fields": final,
                         "description": dagger_description(settings, out, rounds,
                                                           kept_round)}
    return out


def dagger_description(settings: DemoSettings, record: dict[str, Any],
                       rounds: Sequence[dict[str, Any]], kept_round: int) -> str:
    """One sentence on how a DQfD + DAgger pre-training went (a card's ``warm_start``)."""
    last = rounds[-1]["fields"].split("-")[-1] if rounds else record["demo_fields"]
    who = ("the DRQN's greedy policy" if settings.dagger_beta == 0 else
           f"the DRQN's greedy policy (the teacher with probability {settings.dagger_beta:g} "
           f"per field)")
    return (f"DQfD from {settings.teacher} demonstrations ({settings.n_envs} fields, seeds "
            f"{record['demo_fields']}, {settings.pretrain_steps} pre-training gradient steps), "
            f"then {settings.dagger_rounds} DAgger rounds of {settings.dagger_fields} fields "
            f"(seeds to {last}) executed by {who} and labelled by {settings.teacher}, "
            f"{settings.dagger_steps} gradient steps each; the weights after "
            f"{record['kept_gradient_steps']} gradient steps (round {kept_round}), best on "
            f"seeds {record['monitor_seeds']}")


class MonitorCallback(BaseCallback):
    """During ``DRQN.learn``: every ``eval_freq`` UAV-steps (and at the end) measure the
    greedy Q policy on ``seeds`` and append the point to ``curve``; the best one's model is
    saved as ``best_path`` (when given).

    :param config: the scenario to measure in.
    :param seeds: monitor seeds.
    :param eval_freq: UAV-steps between measurements (>= 1).
    :param curve: the list the points are appended to (e.g. the pre-training record's).
    :param best_path: where the model of the best measurement is saved (None: not saved).
    :param log: called with one line per point.
    """

    def __init__(self, config: ScenarioConfig, seeds: Sequence[int], eval_freq: int,
                 curve: list[dict[str, Any]], best_path: str | Path | None = None,
                 log: Callable[[str], None] = print):
        super().__init__()
        if isinstance(eval_freq, bool) or not isinstance(eval_freq, int) or eval_freq < 1:
            raise ValueError(f"eval_freq: expected an integer >= 1, got {eval_freq!r}")
        self.config, self.seeds, self.eval_freq = config, list(seeds), eval_freq
        self.curve, self.best_path, self.log = curve, best_path, log
        self.best = -np.inf
        self._next = eval_freq
        self._t0 = time.perf_counter()
        self._start_updates = 0

    def _on_training_start(self) -> None:
        self._next = self.num_timesteps + self.eval_freq
        self._start_updates = int(self.model._n_updates)

    def _measure(self) -> None:
        model = self.model
        score = greedy_scores(model, self.config, self.seeds)
        point = {"gradient_steps": int(model._n_updates), "uav_steps": int(self.num_timesteps),
                 **score, "wall_s": round(time.perf_counter() - self._t0, 1), "phase": "learn"}
        self.curve.append(point)
        self.logger.record("eval/monitor_coverage_ratio", score["coverage_ratio"])
        self.log(f"learn {self.num_timesteps}: {point}")
        if score["coverage_ratio"] > self.best:
            self.best = score["coverage_ratio"]
            if self.best_path is not None:
                atomic_save_model(model, Path(self.best_path))

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._next += self.eval_freq
            self._measure()
        return True

    def _on_training_end(self) -> None:
        if not self.curve or self.curve[-1].get("uav_steps") != int(self.num_timesteps):
            self._measure()

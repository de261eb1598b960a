"""Expert iteration: approximate policy iteration from a rollout planner into a student.

Each iteration ``i``:

1. the *expert* is the :class:`~uavsb3.schedulers.rollout.RolloutScheduler` over a frozen copy
   of the current student (complete information: it plans on copies of the simulator), over
   a fixed ``expert_base``, or (``expert="epg_rollout"``) the rollout over EPG itself,
   :class:`~uavsb3.schedulers.epg_rollout.EPGRolloutScheduler`, the planner above EPG where
   EPG is near the bound;
2. it labels ``teacher_fields`` episodes it executes itself and ``student_fields`` episodes
   the student executes (the DAgger states), through
   :func:`~uavsb3.training.warm_start.collect`. The target of every UAV-slot is the expert's
   distribution: the student's own where no rollout ran (the UAV was sure), the chosen action
   sharpened where one did (:attr:`RolloutScheduler.last_logits`);
3. the student (decentralised: its own observation only) trains on the targets of this
   iteration, and of all earlier ones when ``aggregate``: by imitation (``update=
   "imitation"``, cross-entropy to the targets) or by A2C's actor update with the rollout
   advantages of the candidates in place of the TD error (``update="advantage"``,
   :mod:`uavsb3.training.rollout_advantage`: no pull toward the targets where no rollout ran);
4. the student and its expert are measured closed-loop on the monitor seeds; with ``ratchet``
   the next iteration starts from the best student so far (the iteration is not monotone:
   a round that loses is undone, its data kept).

What a student can take in of its expert is bounded by what its observation holds: the
expert's choice depends on the whole field (other UAVs' batteries and positions, the turn
order to come), the student's only on its 9 × 9 window.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.evaluation import evaluate
from uavsb3.schedulers import VARIANTS, make_scheduler
from uavsb3.schedulers.epg import EPGScheduler
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.schedulers.policy import PolicyScheduler, copy_policy
from uavsb3.schedulers.rollout import ROLLOUT_MODES, RolloutScheduler, battery_value_of
from uavsb3.training.imitation import clone_coverage, monitor_sizes
from uavsb3.training.rollout_advantage import train_advantage
from uavsb3.training.warm_start import DaggerSettings, TeacherData, collect, train_bc

__all__ = ["EXPERTS", "ExpertIterationSettings", "UPDATES", "expert_iteration", "make_expert"]

#: How a student learns from its expert (:attr:`ExpertIterationSettings.update`).
UPDATES = ("imitation", "advantage")
#: Which planner is the expert (:attr:`ExpertIterationSettings.expert`): the rollout over a
#: student (the current one, or a fixed ``expert_base``), or the rollout over EPG itself.
EXPERTS = ("student", "epg_rollout")
#: Settings of the rollout over a student that the rollout over EPG has no use for: given
#: with ``expert="epg_rollout"`` they are refused, not ignored.
_STUDENT_EXPERT_ONLY = ("p_sure", "p_min", "sharpen", "n_rollouts", "greedy_rollouts", "hint")


@dataclass(frozen=True)
class ExpertIterationSettings:
    """:param iterations: expert iterations.
    :param teacher_fields, student_fields: episodes an iteration labels, executed by the
        expert / by the student.
    :param epochs: passes over the training data per iteration.
    :param learning_rate: Adam learning rate (cosine-annealed within an iteration).
    :param batch_samples: samples per gradient step.
    :param epoch_samples: an epoch draws at most this many samples of the training data at
        random (0: all of it), so that a dear student's iteration costs the same every time.
    :param aggregate: train on every iteration's data (True) or this iteration's only.
    :param ratchet: start each iteration from the best student measured so far.
    :param expert: ``"student"``: the expert is the rollout planner over the student
        (:class:`~uavsb3.schedulers.rollout.RolloutScheduler`); ``"epg_rollout"``: the rollout
        over EPG (:class:`~uavsb3.schedulers.epg_rollout.EPGRolloutScheduler`, EPG's ties get
        rollouts), fixed for the whole run like an ``expert_base``, the teacher above EPG
        where EPG is near the bound. Its labels are its actions (no distribution); with
        ``update="advantage"`` the student learns its candidates' advantages.
    :param horizon, top_k, p_sure, p_min, mode, sharpen, n_rollouts, greedy_rollouts,
        max_improved: the expert's (:class:`~uavsb3.schedulers.rollout.RolloutScheduler`);
        with ``expert="epg_rollout"`` only ``horizon``, ``top_k``, ``mode`` and
        ``max_improved`` apply (the others must keep their defaults).
    :param hint: None, or the name of a complete-information teacher (``epg`` or one of
        :data:`~uavsb3.schedulers.VARIANTS`) whose action, where it differs from the
        student's most probable one, the expert also tries (``RolloutScheduler(hint=...)``).
    :param battery_value: the expert's terminal value per kJ; None: measured on the current
        student every iteration (:func:`battery_value_of` on ``calib_seeds``).
    :param calib_seeds: episodes ``battery_value`` is measured on.
    :param update: ``"imitation"`` (cross-entropy to the expert's targets) or
        ``"advantage"`` (the all-action actor update on the rollout advantages).
    :param kl_coef: with ``update="advantage"``, the weight of its trust region
        ``KL(π_start ‖ π)`` (:func:`~uavsb3.training.rollout_advantage.train_advantage`).
    :param n_uavs: swarm sizes U of the training fields (mixed U): every iteration labels
        ``teacher_fields`` and ``student_fields`` fields of each size, each with its own
        expert (its terminal value measured at that size), and the student and its expert are
        monitored at the smallest, middle and largest size (the mean over them); empty: the
        config's U only.
    :param monitor_expert: measure the expert on the monitor seeds too (False: its column is
        left empty; an expert of several rollouts a candidate over the dual costs most of an
        iteration there).
    :param seed: training fields are ``seed * 100_000 + 1_000 * i + 20 * j + e`` (iteration
        ``i`` from 1, size ``j``; the student's fields from ``+ 500``): keep evaluation seeds
        out of that range.
    """

    iterations: int = 4
    teacher_fields: int = 6
    student_fields: int = 6
    epochs: int = 3
    learning_rate: float = 3e-4
    batch_samples: int = 1024
    epoch_samples: int = 0
    aggregate: bool = True
    ratchet: bool = True
    horizon: int = 20
    top_k: int = 4
    p_sure: float = 0.97
    p_min: float = 0.03
    mode: str = "independent"
    sharpen: float = 0.05
    n_rollouts: int = 1
    greedy_rollouts: bool = False
    max_improved: int = 0
    hint: str | None = None
    battery_value: float | None = None
    calib_seeds: tuple[int, ...] = (700, 701)
    update: str = "imitation"
    kl_coef: float = 0.0
    expert: str = "student"
    n_uavs: tuple[int, ...] = ()
    monitor_expert: bool = True
    seed: int = 3

    def __post_init__(self) -> None:
        for name in ("iterations", "epochs", "batch_samples", "seed", "n_rollouts"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {v!r}")
        for name in ("teacher_fields", "student_fields", "max_improved"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name}: expected an integer >= 0, got {v!r}")
        if (isinstance(self.epoch_samples, bool) or not isinstance(self.epoch_samples, int)
                or self.epoch_samples < 0):
            raise ValueError(f"epoch_samples: expected an integer >= 0, "
                             f"got {self.epoch_samples!r}")
        if self.hint is not None and self.hint not in ("epg", *VARIANTS):
            raise ValueError(f"hint: expected None, 'epg' or one of {VARIANTS}, got "
                             f"{self.hint!r}")
        if not isinstance(self.monitor_expert, bool):
            raise ValueError(f"monitor_expert: expected true or false, got {self.monitor_expert!r}")
        if self.teacher_fields + self.student_fields == 0:
            raise ValueError("teacher_fields, student_fields: an iteration needs a field")
        if not self.learning_rate > 0:
            raise ValueError(f"learning_rate: expected a number > 0, got {self.learning_rate!r}")
        if not self.kl_coef >= 0:
            raise ValueError(f"kl_coef: expected a number >= 0, got {self.kl_coef!r}")
        if self.update not in UPDATES:
            raise ValueError(f"update: expected one of {UPDATES}, got {self.update!r}")
        if self.mode not in ROLLOUT_MODES:
            raise ValueError(f"mode: expected one of {ROLLOUT_MODES}, got {self.mode!r}")
        if self.expert not in EXPERTS:
            raise ValueError(f"expert: expected one of {EXPERTS}, got {self.expert!r}")
        if self.expert == "epg_rollout":
            for f in fields(self):
                if f.name in _STUDENT_EXPERT_ONLY and getattr(self, f.name) != f.default:
                    raise ValueError(f"{f.name}: a setting of the rollout over a student; the "
                                     "rollout over EPG (expert epg_rollout) does not read it: "
                                     "drop it")
        object.__setattr__(self, "calib_seeds", tuple(int(s) for s in self.calib_seeds))
        sizes = self.n_uavs
        if (not isinstance(sizes, (tuple, list)) or any(
                isinstance(u, bool) or not isinstance(u, int) or u < 1 for u in sizes)):
            raise ValueError(f"n_uavs: expected a sequence of integers >= 1, got {sizes!r}")
        if len(set(sizes)) != len(sizes):
            raise ValueError(f"n_uavs: expected distinct sizes, got {sizes!r}")
        # Fields of one size are numbered within a block of 20 (20 * j + e), below the
        # student's fields at + 500: at most 20 fields and 25 sizes keep them apart.
        if max(self.teacher_fields, self.student_fields) > 20 and len(sizes) > 1:
            raise ValueError("teacher_fields, student_fields: at most 20 fields a size with "
                             f"mixed U, got {self.teacher_fields}, {self.student_fields}")
        if len(sizes) > 25:
            raise ValueError(f"n_uavs: at most 25 sizes (their fields' seeds would overlap), "
                             f"got {len(sizes)}")
        object.__setattr__(self, "n_uavs", tuple(int(u) for u in sizes))

    def as_dict(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def make_expert(policy: Any, config: ScenarioConfig, settings: ExpertIterationSettings,
                ) -> RolloutScheduler | EPGRolloutScheduler:
    """The rollout expert over a frozen copy of ``policy`` (sampled base), or with
    ``settings.expert == "epg_rollout"`` the rollout over EPG (``policy`` unused)."""
    if settings.expert == "epg_rollout":
        c = (settings.battery_value if settings.battery_value is not None
             else battery_value_of(EPGScheduler(), config, settings.calib_seeds))
        return EPGRolloutScheduler(horizon=settings.horizon, top_k=settings.top_k,
                                   max_improved=settings.max_improved, battery_value=c,
                                   mode=settings.mode, seed=settings.seed)
    if config.obs_intents:
        raise ValueError("expert: the rollout over a student cannot plan on local intent "
                         "sharing (obs_intents: its copies play every UAV at once); use "
                         "expert=epg_rollout")
    base = PolicyScheduler(copy_policy(policy), deterministic=False)
    c = (settings.battery_value if settings.battery_value is not None
         else battery_value_of(base, config, settings.calib_seeds))
    return RolloutScheduler(base, horizon=settings.horizon, top_k=settings.top_k,
                            p_sure=settings.p_sure, p_min=settings.p_min, battery_value=c,
                            mode=settings.mode, sharpen=settings.sharpen,
                            n_rollouts=settings.n_rollouts,
                            greedy_rollouts=settings.greedy_rollouts,
                            max_improved=settings.max_improved,
                            hint=None if settings.hint is None else make_scheduler(settings.hint))


def _show(coverage: float | None) -> str:
    return "not measured" if coverage is None else f"{coverage:.4f}"


def _coverage(scheduler: Any, config: ScenarioConfig, seeds: Sequence[int]) -> float:
    return float(evaluate(scheduler, config, list(seeds)).values("coverage_ratio").mean())


def _fields(settings: ExpertIterationSettings, i: int, j: int = 0,
            ) -> tuple[list[int], list[int]]:
    first = settings.seed * 100_000 + 1_000 * i + 20 * j
    return ([first + e for e in range(settings.teacher_fields)],
            [first + 500 + e for e in range(settings.student_fields)])


def _label(policy: Any, expert: RolloutScheduler, config: ScenarioConfig, seeds: list[int],
           beta: float, rng_seed: int) -> tuple[TeacherData | None, dict[str, float]]:
    """Label ``seeds`` with the expert (``beta`` 1: it executes; 0: the student does)."""
    if not seeds:
        return None, {"seconds": 0.0, "decisions": 0, "rollout_labels": 0}
    t0 = time.perf_counter()
    data = collect(policy, expert, config, seeds, beta, chunk=50, rng_seed=rng_seed)
    return data, {"seconds": time.perf_counter() - t0, "decisions": expert.stats.decisions,
                  "rollout_labels": expert.stats.improved}


def _battery_value(experts: dict[int, RolloutScheduler]) -> float:
    """The experts' terminal value per kJ (their mean over the sizes with mixed U)."""
    return float(np.mean([e.battery_value for e in experts.values()]))


def _label_iteration(policy: Any, experts: dict[int, RolloutScheduler],
                     configs: dict[int, ScenarioConfig], settings: ExpertIterationSettings,
                     i: int) -> tuple[list[TeacherData], dict[str, float]]:
    """Iteration ``i``'s labels: at each size, its fields executed by the expert, then those
    executed by the student; the labelling cost summed."""
    new, cost = [], {"seconds": 0.0, "decisions": 0, "rollout_labels": 0}
    for j, u in enumerate(configs):
        teacher_seeds, student_seeds = _fields(settings, i, j)
        for seeds, beta, offset in ((teacher_seeds, 1.0, 0), (student_seeds, 0.0, 1)):
            data, part_cost = _label(policy, experts[u], configs[u], seeds, beta,
                                     settings.seed * 1_000 + 2 * i + offset + 100 * j)
            if data is not None:
                new.append(data)
            for key in cost:
                cost[key] += part_cost[key]
    return new, cost


def expert_iteration(policy: Any, config: ScenarioConfig,
                     settings: ExpertIterationSettings | None = None,
                     monitor_seeds: Sequence[int] = tuple(range(500, 508)),
                     log: Callable[[str], None] = print,
                     on_iteration: Callable[[dict[str, Any], Any], None] | None = None,
                     expert_base: Any | None = None) -> list[dict[str, Any]]:
    """Improve ``policy`` (a memoryless student, trained in place) by expert iteration.

    :param config: the training scenario, observed as the student observes it.
    :param expert_base: a fixed policy the expert plans over instead of the current student
        (e.g. an improved MLP student whose rollouts cost a ninth of the dual's): the student
        then learns one fixed expert by DAgger, its iterations being rounds.
        Not with ``settings.expert="epg_rollout"``, whose expert is also fixed.
    :param monitor_seeds: the student and its expert are measured here every iteration (keep
        them apart from the seeds a result is reported on).
    :param on_iteration: called with each iteration's row and the policy (e.g. to save it),
        iteration 0's included, so a run killed part-way keeps its starting row.
    :return: one row per iteration, iteration 0 being the starting student: its monitor
        coverage (``student``), its expert's (``expert``), EPG's, the labels and their cost.
    """
    settings = settings or ExpertIterationSettings()
    th.manual_seed(settings.seed)
    generator = np.random.default_rng(settings.seed)
    train = DaggerSettings(learning_rate=settings.learning_rate,
                           batch_samples=settings.batch_samples, memory=False,
                           epoch_samples=settings.epoch_samples, seed=settings.seed)
    sizes = settings.n_uavs or (config.n_uavs,)
    configs = {u: config if u == config.n_uavs else config.replace(n_uavs=u) for u in sizes}
    # A mixed-U student is monitored at the smallest, middle and largest size, the mean.
    watched = monitor_sizes(sizes) if settings.n_uavs else (config.n_uavs,)

    def monitored(schedulers: dict[int, Any]) -> float:
        return float(np.mean([_coverage(schedulers[u], configs[u], monitor_seeds)
                              for u in watched]))

    def experts_over(base: Any) -> dict[int, RolloutScheduler]:
        return {u: make_expert(base, configs[u], settings) for u in sizes}

    if expert_base is not None and settings.expert != "student":
        raise ValueError(f"expert_base: the expert is the rollout over EPG (expert "
                         f"{settings.expert!r}), which plans over no policy; drop one of them")
    epg = monitored({u: EPGScheduler() for u in watched})
    # A fixed expert (a given base, or EPG's rollout) is built once and never follows the
    # student.
    fixed = expert_base is not None or settings.expert != "student"
    experts = experts_over(expert_base if expert_base is not None else policy)
    row = {"iteration": 0,
           "student": clone_coverage(policy, config, monitor_seeds, n_uavs=watched),
           "expert": monitored(experts) if settings.monitor_expert else None, "epg": epg,
           "battery_value": _battery_value(experts)}
    log(f"iteration 0: student {row['student']:.4f} expert {_show(row['expert'])} "
        f"epg {epg:.4f}")
    rows = [row]
    if on_iteration is not None:
        on_iteration(row, policy)
    best = (row["student"], 0, copy.deepcopy(policy.state_dict()))
    parts: list[TeacherData] = []
    for i in range(1, settings.iterations + 1):
        start = i - 1
        if settings.ratchet and best[1] != i - 1:
            policy.load_state_dict(best[2])
            start = best[1]
            if not fixed:
                experts = experts_over(policy)
        t0 = time.perf_counter()
        new, cost = _label_iteration(policy, experts, configs, settings, i)
        label_cov = float(np.mean([c for part in new for c in part.coverage]))
        parts = [*parts, *new] if settings.aggregate else new
        pooled = TeacherData.concat(parts)
        if settings.update == "advantage":
            stats = train_advantage(policy, pooled, settings.epochs, train, generator, log,
                                    kl_coef=settings.kl_coef)
        else:
            stats = train_bc(policy, pooled, settings.epochs, train, generator, log)
        student = clone_coverage(policy, config, monitor_seeds, n_uavs=watched)
        if not fixed:
            experts = experts_over(policy)
            expert_cov = monitored(experts) if settings.monitor_expert else None
        else:  # the same expert as iteration 0
            expert_cov = rows[0]["expert"]
        row = {"iteration": i, "start": start, "student": student, "expert": expert_cov,
               "epg": epg,
               "battery_value": _battery_value(experts), "label_fields_coverage": label_cov,
               "samples": int(sum(p.labels.size for p in parts)),
               "labels_per_s": cost["decisions"] / max(cost["seconds"], 1e-9),
               "rollout_share": cost["rollout_labels"] / max(cost["decisions"], 1),
               "label_s": cost["seconds"], "loss": stats.get("loss"),
               "accuracy": stats.get("accuracy"), "best_share": stats.get("best_share"),
               "kl": stats.get("kl"),
               "iteration_s": time.perf_counter() - t0}
        log(f"iteration {i}: student {student:.4f} expert {_show(row['expert'])} (labels "
            f"{row['labels_per_s']:.0f}/s, {row['rollout_share']:.3f} by rollout, "
            f"{row['iteration_s']:.0f} s)")
        rows.append(row)
        if on_iteration is not None:
            on_iteration(row, policy)
        if student > best[0]:
            best = (student, i, copy.deepcopy(policy.state_dict()))
    policy.load_state_dict(best[2])
    for r in rows:
        r["kept"] = r["iteration"] == best[1]
    log(f"kept iteration {best[1]} (student {best[0]:.4f})")
    return rows

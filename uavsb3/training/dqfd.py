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
3. **Continued training** (optional): ``DRQN.learn`` with the demonstration replay kept, each
   batch ``demo_fraction`` demonstration segments (TD + margin) and the rest self-generated (TD
   only); :class:`MonitorCallback` measures the greedy policy on the same monitor seeds.

``scripts/train.py --algo drqn --warm-start epg`` runs 2 then 3 (knobs: the hyperparameter
entry's ``warm_start`` mapping, :class:`DemoSettings` fields, or ``--set warm_start.<field>``).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

from uavsb3.algorithms.drqn import DRQN
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_save_model
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.evaluation import evaluate, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.policy import PolicyScheduler

__all__ = ["DemoSettings", "MonitorCallback", "collect_demonstrations", "demo_field_seeds",
           "greedy_scores", "pretrain_from_demonstrations", "DEMO_TEACHERS"]

#: Rule teachers a DRQN can learn from (their actions, with the env's rewards).
DEMO_TEACHERS = ("epg", "greedy")


@dataclass(frozen=True)
class DemoSettings:
    """Knobs of DQfD's demonstration phase (the loss weights are the DRQN's ``demo_*``).

    :param teacher: the demonstrator, ``"epg"`` (default) or ``"greedy"``.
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

    def __post_init__(self) -> None:
        if self.teacher not in DEMO_TEACHERS:
            raise ValueError(f"teacher: expected one of {DEMO_TEACHERS}, got {self.teacher!r}")
        for name, lo in (("n_envs", 1), ("seed", 1), ("pretrain_steps", 0), ("eval_every", 1),
                         ("batch_size", 0), ("finetune_eval_freq", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"{name}: expected an integer >= {lo}, got {v!r}")
        if self.n_envs > 1_000:
            raise ValueError(f"n_envs: at most 1000 demonstration fields, got {self.n_envs}")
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


def demo_field_seeds(seed: int, n_envs: int) -> list[int]:
    """``seed * 100_000 + e`` for ``e < n_envs``."""
    return [seed * 100_000 + e for e in range(n_envs)]


def collect_demonstrations(model: DRQN, config: ScenarioConfig, seeds: Sequence[int],
                           teacher: str = "epg") -> tuple[TrajectoryReplayBuffer,
                                                         dict[str, float]]:
    """Run ``teacher`` for one episode on each field of ``seeds`` and store every UAV's
    trajectory as one slot of a replay the model can learn from.

    The rewards are those ``config`` gives (the model's training scenario: its shaping
    included) times ``model.reward_scale``; the stored LSTM states are ``model``'s network
    unrolled along the trajectory (zero at the start); the episode ends by the time limit, so
    its last transition bootstraps (not terminated), from the terminal observation.

    :param model: the DRQN that will learn (its observation space, masks and state shapes).
    :param config: the training scenario, observed as the model observes it.
    :param seeds: one field each.
    :param teacher: ``"epg"`` or ``"greedy"``.
    :return: the replay and the teacher's mean ``coverage_ratio`` and
        ``residual_energy_ratio`` on these fields.
    """
    if teacher not in DEMO_TEACHERS:
        raise ValueError(f"teacher: expected one of {DEMO_TEACHERS}, got {teacher!r}")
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
    rule = make_scheduler(teacher)
    rule.reset(E, seeds=list(seeds), config=config)
    # Twice the slots: closing the N trajectories at the end moves each UAV on to an empty
    # one, which must not be a slot just filled.
    buf = TrajectoryReplayBuffer(2 * N, T, model.observation_space, model.action_space,
                                 model._state_shapes(), N,
                                 n_action_masks=N_ACTIONS if model.use_masks else None,
                                 prefault=False)
    q_net = model.policy.q_net
    model.policy.set_training_mode(False)
    h, c = (th.zeros((layers, N, hidden), device=model.device)
            for layers, hidden in model._state_shapes())
    obs = sim.observe().reshape(N, *obs_shape)
    masks = sim.action_masks().reshape(N, -1)
    no_end = np.zeros(N, dtype=bool)
    for t in range(T):
        actions = rule.act(obs.reshape(E, U, *obs_shape), sim)
        states = [h.cpu(), c.cpu()]
        with th.no_grad():
            _, (h, c) = q_net(th.as_tensor(obs[None], dtype=th.float32, device=model.device),
                              (h, c))
        result = sim.step(actions)
        next_obs = sim.observe().reshape(N, *obs_shape)
        next_masks = sim.action_masks().reshape(N, -1)
        last = t == T - 1
        buf.add(obs, next_obs, actions.reshape(N), result.rewards.reshape(N).astype(np.float32)
                * model.reward_scale, no_end, np.full(N, last), states,
                masks if model.use_masks else None, next_masks if model.use_masks else None)
        obs, masks = next_obs, next_masks
    metrics = [sim.episode_metrics(e) for e in range(E)]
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
    ``settings.eval_seeds`` before the first and after every ``eval_every`` steps.

    The demonstration replay stays set on the model, so a following ``model.learn`` mixes it
    into every batch (``demo_fraction``).

    :return: the record of the phase: settings, demonstration fields and the teacher's score
        on them, always-SERVE / EPG / greedy on the monitor seeds, the ``curve`` (one point per
        measurement: gradient steps, losses, coverage, residual energy, wall seconds) and the
        gradient steps whose weights were kept.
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

    def measure(steps: int, losses: dict[str, float] | None) -> float:
        score = greedy_scores(model, config, settings.eval_seeds)
        point = {"gradient_steps": steps, "uav_steps": 0, **score,
                 **({k: round(v, 5) for k, v in losses.items()} if losses else {}),
                 "wall_s": round(time.perf_counter() - t0, 1)}
        curve.append(point)
        log(f"pretrain {steps}: {point}")
        return score["coverage_ratio"]

    best = (measure(0, None), 0, copy.deepcopy(model.policy.state_dict()))
    done = 0
    batch = settings.batch_size or None
    while done < settings.pretrain_steps:
        block = min(settings.eval_every, settings.pretrain_steps - done)
        losses = model.pretrain(block, batch_size=batch)
        done += block
        if settings.refresh_states:
            model.refresh_demonstration_states()
        cov = measure(done, losses)
        if cov > best[0]:
            best = (cov, done, copy.deepcopy(model.policy.state_dict()))
    kept = done
    if settings.keep_best and best[1] != done:
        model.policy.load_state_dict(best[2])
        kept = best[1]
        if settings.refresh_states:
            model.refresh_demonstration_states()
    return {"teacher": settings.teacher, "method": "dqfd",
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

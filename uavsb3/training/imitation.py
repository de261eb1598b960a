"""Imitation runs: a shared student cloned from a teacher by DAgger, saved as an SB3 model.

The students of the ladder MLP → CNN trunk → LSTM → dual high/low-energy CNN-LSTM
(docs/a2c_lstm.md, "From the imitation point that works to the dual CNN-LSTM") are built by
:func:`build_student` as the SB3 / sb3-contrib algorithm that would fine-tune them, so the
clone is saved, shipped with a card and loaded like any trained model. :func:`imitate` runs
:func:`~uavsb3.training.warm_start.dagger` into the student, measuring the sampling clone on
monitoring seeds after every round, and writes a run folder that ``scripts/ship_policy.py``
reads: ``config.yml`` (algo, scenario, settings, command), ``warm_start.yml`` (the rounds),
``summary.yml`` (wall time) and ``model.zip``.

Every student observes with ``obs_last_action=True`` (the id of the action the UAV chose last
slot, docs/obs.md §7): the imitation probe measured the previous action as the input that
lifts a cloned EPG from 0.17 to 0.27 coverage before DAgger.
"""

from __future__ import annotations

import datetime as _dt
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib import MaskablePPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from uavsb3.algorithms.a2c_lstm import A2CLSTM
from uavsb3.algorithms.ppo_mask_demo import MaskablePPODemo
from uavsb3.algorithms.ppo_mask_recurrent import MaskableRecurrentPPO
from uavsb3.core.config import RewardConfig, ScenarioConfig
from uavsb3.core.io import atomic_save_model, atomic_write_yaml
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.evaluation import evaluate
from uavsb3.policies.dual_energy import DualEnergyCnnLstmPolicy
from uavsb3.policies.local import (
    MaskableLocalLstmPolicy,
    MaskableLocalMlpPolicy,
    local_policy_kwargs,
)
from uavsb3.schedulers.card import load_policy
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.training.warm_start import (
    DaggerSettings,
    TeacherData,
    collect,
    critic_only,
    dagger,
)

__all__ = ["STUDENTS", "DUAL_STUDENT_KWARGS", "RECIPE_DAGGER", "recipe_dagger", "FINETUNE_REWARDS",
           "build_student", "imitate", "finetune", "demonstrations", "student_config",
           "MonitorCallback"]

#: Student name -> (algorithm that fine-tunes it, what it is).
STUDENTS: dict[str, tuple[str, str]] = {
    "mlp": ("maskable_ppo", "window flattened + last action + battery codes, 256x256 MLP"),
    "cnn": ("maskable_ppo", "two 3x3 convolutions instead of the flattened window"),
    "lstm": ("maskable_recurrent_ppo", "the CNN trunk, then an LSTM of 256 units"),
    "dual": ("a2c_lstm", "the paper's dual high/low-energy CNN-LSTM (DualEnergyCnnLstmPolicy)"),
}


#: The dual student: per branch a 256-unit FC after the convolutions, a 256-unit LSTM and
#: one 256-unit layer before each head (the LSTM student's widths), and PyTorch's default
#: initialisation: with SB3's orthogonal one and 128-unit memory the dual clone reaches 0.92
#: label accuracy where every other student reaches 0.985 (docs/a2c_lstm.md, "The imitation
#: ladder").
DUAL_STUDENT_KWARGS: dict[str, Any] = {"branch_features_dim": 256, "lstm_hidden_size": 256,
                                       "net_arch": [256], "ortho_init": False}
#: The DAgger settings of the imitation recipe (scripts/imitate.py's defaults): 36 fields a
#: round, 6 epochs after round 0 and 4 after the others, over all the aggregated data.
RECIPE_DAGGER: dict[str, Any] = {"rounds": 4, "n_envs": 36, "epochs_first": 6, "epochs": 4,
                                 "epoch_samples": 0, "seed": 1}
#: A recurrent student's epoch draws one round's worth of samples (432,000) from the
#: aggregated data instead, so every round costs the same and it trains in about an hour on
#: one core (a feed-forward one needs all of it: docs/a2c_lstm.md, "The imitation ladder").
RECURRENT_EPOCH_SAMPLES = 432_000


def recipe_dagger(student: str) -> dict[str, Any]:
    """The imitation recipe's DAgger settings for ``student``."""
    recurrent = STUDENTS[student][0] != "maskable_ppo"
    return {**RECIPE_DAGGER, "epoch_samples": RECURRENT_EPOCH_SAMPLES if recurrent else 0}


def student_config(config: ScenarioConfig) -> ScenarioConfig:
    """``config`` observed as the students observe it (with the last-action channel)."""
    return config if config.obs_last_action else config.replace(obs_last_action=True)


class _SpacesOnly(gym.Env):
    """The spaces of a scenario, for an SB3 model that is built and trained by imitation but
    never stepped in a VecEnv (local intent sharing, which the VecEnv refuses)."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space):
        self.observation_space, self.action_space = observation_space, action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> Any:
        raise RuntimeError("obs_intents: this student's model has no environment to step; "
                           "the UAVs act in turn order through PolicyScheduler (evaluate, "
                           "DAgger), never at once in the SB3 VecEnv")

    def step(self, action: Any) -> Any:
        return self.reset()


def student_env(config: ScenarioConfig, seed: int = 0) -> Any:
    """The env a student's SB3 model is built on: the VecEnv of ``config``, or with local
    intent sharing (``obs_intents``, where every UAV cannot act at once) an env of its
    spaces only (the model is trained by imitation and acts through PolicyScheduler)."""
    if not config.obs_intents:
        return make_vec_env(config, n_envs=1, seed=seed)
    shape = UAVSim(config, 1).observe().shape[2:]
    obs = spaces.Box(0.0, 1.0, shape, np.float32)
    return DummyVecEnv([lambda: _SpacesOnly(obs, spaces.Discrete(N_ACTIONS))])


def sync_target(model: Any) -> None:
    """Set an A2CLSTM model's target critic to its policy (a student trained by imitation or
    expert iteration starts any later A2C fine-tune from itself); other models have none."""
    target = getattr(model, "policy_target", None)
    if target is not None:
        target.load_state_dict(model.policy.state_dict())


def build_student(name: str, config: ScenarioConfig, seed: int = 0,
                  policy_kwargs: dict[str, Any] | None = None) -> Any:
    """The SB3 model whose policy is student ``name`` (one of :data:`STUDENTS`) on ``config``
    (which must observe the last action: see :func:`student_config`).

    :param policy_kwargs: merged over the student's defaults.
    """
    if name not in STUDENTS:
        raise ValueError(f"student: expected one of {sorted(STUDENTS)}, got {name!r}")
    if not config.obs_last_action:
        raise ValueError("config: a student observes its last action: pass "
                         "student_config(config) (obs_last_action=True)")
    venv = student_env(config, seed)
    extra = dict(policy_kwargs or {})
    if name in ("mlp", "cnn"):
        kwargs = {**local_policy_kwargs(config, "flat" if name == "mlp" else "cnn"), **extra}
        return MaskablePPO(MaskableLocalMlpPolicy, venv, policy_kwargs=kwargs, seed=seed)
    if name == "lstm":
        kwargs = {**local_policy_kwargs(config, "cnn"), **extra}
        return MaskableRecurrentPPO(MaskableLocalLstmPolicy, venv, policy_kwargs=kwargs,
                                    seed=seed)
    fe = local_policy_kwargs(config, "cnn")["features_extractor_kwargs"]
    kwargs = {"features_extractor_kwargs": {
        "branch_inputs": "all", "battery_encoding": "thermometer",
        "last_action_channel": fe["last_action_channel"], "battery_kj": fe["battery_kj"]},
        **DUAL_STUDENT_KWARGS, **extra}
    return A2CLSTM(DualEnergyCnnLstmPolicy, venv, policy_kwargs=kwargs, seed=seed)


def clone_coverage(policy: Any, config: ScenarioConfig, seeds: Sequence[int],
                   deterministic: bool = False, n_uavs: Sequence[int] = ()) -> float:
    """Mean coverage of ``policy`` acting alone on ``seeds`` (sampled unless deterministic),
    averaged over the swarm sizes ``n_uavs`` (empty: the config's U)."""
    values = [np.mean(evaluate(PolicyScheduler(policy, deterministic=deterministic),
                               config.replace(n_uavs=u), seeds).values("coverage_ratio"))
              for u in (n_uavs or (config.n_uavs,))]
    return float(np.mean(values))


def monitor_sizes(train_sizes: Sequence[int]) -> tuple[int, ...]:
    """The swarm sizes a mixed-U clone is monitored at: the smallest, middle and largest
    training size (a U = 12 clone: none, i.e. the config's U)."""
    sizes = sorted(set(int(u) for u in train_sizes))
    if len(sizes) <= 3:
        return tuple(sizes)
    return (sizes[0], sizes[len(sizes) // 2], sizes[-1])


def imitate(student: str, config: ScenarioConfig, run_dir: str | Path,
            teacher: str | Path = "epg",
            settings: DaggerSettings | None = None, monitor_seeds: Sequence[int] = (500, 501,
                                                                                     502, 503),
            preset: str | None = None, seed: int = 0, torch_threads: int | None = 1,
            policy_kwargs: dict[str, Any] | None = None, argv: Sequence[str] | None = None,
            log: Callable[[str], None] = print,
            parts: list[TeacherData] | None = None) -> Path:
    """Clone ``teacher`` into student ``student`` by DAgger and write the run folder.

    :param config: the training scenario (the last-action channel is added).
    :param teacher: ``"epg"``, ``"greedy"`` or a shipped policy's ``.zip`` (a policy teacher:
        the student learns its whole action distribution, :class:`TeacherData`'s ``probs``).
    :param run_dir: the run folder (must not exist or be empty).
    :param settings: the DAgger knobs (default :class:`DaggerSettings`).
    :param monitor_seeds: the sampling clone is measured here after every round (keep these
        apart from the seeds a result is reported on).
    :param parts: when given, receives every round's labelled data (for :func:`finetune`).
    :return: the run folder.
    """
    settings = settings or DaggerSettings()
    config = student_config(config)
    run = Path(run_dir)
    if run.exists() and any(run.iterdir()):
        raise ValueError(f"run_dir: {str(run)!r} exists and is not empty")
    if torch_threads is not None:
        th.set_num_threads(int(torch_threads))
    model = build_student(student, config, seed=seed, policy_kwargs=policy_kwargs)
    tutor = load_policy(teacher, config) if str(teacher).endswith(".zip") else teacher
    algo = STUDENTS[student][0]
    run.mkdir(parents=True, exist_ok=True)
    settings_dict = {k: list(v) if isinstance(v, tuple) else v
                     for k, v in ((k, getattr(settings, k))
                                  for k in settings.__dataclass_fields__)}
    sizes = monitor_sizes(settings.n_uavs)
    atomic_write_yaml(run / "config.yml", {
        "algo": algo, "student": student, "preset": preset, "seed": int(seed),
        "teacher": str(teacher), "command": list(argv) if argv is not None else sys.argv,
        "started": _dt.datetime.now().isoformat(timespec="seconds"),
        "scenario": config.to_dict(), "dagger": settings_dict,
        "policy_kwargs": dict(policy_kwargs or {}),
        "monitor_seeds": [int(s) for s in monitor_seeds],
        "monitor_n_uavs": list(sizes) or [config.n_uavs]})
    lines: list[str] = []

    def logged(line: str) -> None:
        lines.append(line)
        log(line)

    t0 = time.perf_counter()
    history = dagger(model.policy, config, tutor, settings,
                     evaluate_fn=lambda p: clone_coverage(p, config, monitor_seeds,
                                                          n_uavs=sizes),
                     log=logged, parts=parts)
    wall = time.perf_counter() - t0
    sync_target(model)
    atomic_save_model(model, run / "model.zip")
    atomic_write_yaml(run / "warm_start.yml", {
        "teacher": str(teacher), "settings": settings_dict,
        "eval_seeds": [int(s) for s in monitor_seeds],
        "eval_n_uavs": list(sizes) or [config.n_uavs],
        "rounds": [{k: (float(v) if isinstance(v, (float, np.floating)) else v)
                    for k, v in row.items()} for row in history],
        "dagger_wall_s": round(wall, 1), "log": lines})
    atomic_write_yaml(run / "summary.yml", {
        "wall_s": round(wall, 1), "num_timesteps": int(model.num_timesteps),
        "finished": _dt.datetime.now().isoformat(timespec="seconds")})
    return run


#: Reward choices of a fine-tuning run (the clone is trained on labels, not rewards).
FINETUNE_REWARDS: dict[str, dict[str, float]] = {
    # the paper's per-UAV reward (the package default)
    "paper": {},
    # the slot's satisfied demand shared by every UAV, nothing else (scaled to O(0.1) a slot)
    "team": {"serve_scale": 0.0, "fly": 0.0, "off_grid": 0.0, "no_energy": 0.0, "charge": 0.0,
             "charge_fail": 0.0, "team_coverage": 0.02},
}


class MonitorCallback(BaseCallback):
    """Every ``every`` timesteps: the sampling policy's coverage on ``seeds``; the best one is
    saved to ``best_path`` (atomically). Values land in :attr:`history` and TensorBoard
    (``eval/coverage_ratio``)."""

    def __init__(self, config: ScenarioConfig, seeds: Sequence[int], every: int,
                 best_path: Path, log: Callable[[str], None] = print):
        super().__init__()
        self.config, self.seeds, self.every = config, list(seeds), int(every)
        self.best_path, self.log = best_path, log
        self.history: list[dict[str, float]] = []
        self.best = -1.0
        self._next = 0

    def measure(self) -> float:
        cov = clone_coverage(self.model.policy, self.config, self.seeds)
        self.history.append({"timesteps": int(self.model.num_timesteps), "coverage": cov})
        if getattr(self.model, "_logger", None) is not None:  # set by learn()
            self.logger.record("eval/coverage_ratio", cov)
        self.log(f"  {self.model.num_timesteps} UAV-steps: monitor coverage {cov:.4f}")
        if cov > self.best:
            self.best = cov
            atomic_save_model(self.model, self.best_path)
        return cov

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self._next:
            self._next = self.model.num_timesteps + self.every
            self.measure()
        return True


def finetune(clone: Any, config: ScenarioConfig, run: str | Path, demos: TeacherData | None,
             timesteps: int, *, reward: str = "team", critic_warmup: int = 0,
             monitor_seeds: Sequence[int] = (500, 501, 502, 503), monitor_every: int = 500_000,
             n_envs: int = 16, seed: int = 0, hyperparams: dict[str, Any] | None = None,
             log: Callable[[str], None] = print) -> dict[str, Any]:
    """PPO fine-tuning of a cloned feed-forward student (:class:`MaskablePPODemo`; with
    ``demos`` the aggregated DAgger data is its demonstration loss, else plain MaskablePPO).

    :param clone: the cloned model (its policy's weights are the starting point).
    :param reward: a key of :data:`FINETUNE_REWARDS`.
    :param critic_warmup: UAV-steps of PPO with the actor frozen before the actor moves.
    :param hyperparams: ``MaskablePPODemo`` arguments over the defaults below.
    :return: the record written to ``finetune.yml`` (monitor history, wall times).
    """
    if reward not in FINETUNE_REWARDS:
        raise ValueError(f"reward: expected one of {sorted(FINETUNE_REWARDS)}, got {reward!r}")
    run = Path(run)
    if run.exists() and any(run.iterdir()):
        raise ValueError(f"run_dir: {str(run)!r} exists and is not empty")
    run.mkdir(parents=True, exist_ok=True)
    train_cfg = config.replace(rewards=RewardConfig(**FINETUNE_REWARDS[reward]))
    hp = {"n_steps": 250, "batch_size": 8192, "n_epochs": 2, "learning_rate": 3e-5,
          "gamma": 0.999, "gae_lambda": 0.95, "clip_range": 0.1, "ent_coef": 0.0,
          "demo_coef": 1.0 if demos is not None else 0.0, **(hyperparams or {})}
    venv = make_vec_env(train_cfg, n_envs=n_envs, seed=seed)
    model = MaskablePPODemo(type(clone.policy), venv, policy_kwargs=clone.policy_kwargs,
                            tensorboard_log=str(run / "tb"), seed=seed, **hp)
    model.policy.load_state_dict(clone.policy.state_dict())
    if demos is not None:
        model.set_demonstrations(demos.obs.reshape(-1, *demos.obs.shape[2:]),
                                 demos.masks.reshape(-1, demos.masks.shape[-1]),
                                 demos.labels.reshape(-1))
    monitor = MonitorCallback(config, monitor_seeds, monitor_every, run / "best_model.zip", log)
    monitor.init_callback(model)
    start = monitor.measure()
    t0 = time.perf_counter()
    if critic_warmup > 0:
        with critic_only(model.policy):
            model.learn(critic_warmup, tb_log_name="critic_warmup")
        log(f"  critic warm-up: {critic_warmup} UAV-steps, explained variance "
            f"{model.logger.name_to_value.get('train/explained_variance', float('nan')):.3f}")
    t1 = time.perf_counter()
    model.learn(timesteps, callback=monitor, tb_log_name="finetune",
                reset_num_timesteps=critic_warmup == 0)
    monitor.measure()
    atomic_save_model(model, run / "model.zip")
    record = {"reward": reward, "critic_warmup": int(critic_warmup), "timesteps": int(timesteps),
              "n_envs": int(n_envs), "hyperparams": dict(hp),
              "demonstrations": None if demos is None else int(demos.labels.size),
              "monitor_seeds": [int(s) for s in monitor_seeds], "clone_coverage": start,
              "monitor": monitor.history, "best_monitor_coverage": monitor.best,
              "warmup_wall_s": round(t1 - t0, 1),
              "finetune_wall_s": round(time.perf_counter() - t1, 1)}
    atomic_write_yaml(run / "finetune.yml", record)
    # config.yml + summary.yml: the layout scripts/ship_policy.py and imitation_table.py read.
    atomic_write_yaml(run / "config.yml", {
        "algo": "maskable_ppo_demo", "student": "finetuned", "seed": int(seed),
        "scenario": config.to_dict(), "command": sys.argv, "finetune": record})
    atomic_write_yaml(run / "summary.yml", {"wall_s": record["warmup_wall_s"]
                                            + record["finetune_wall_s"],
                                            "num_timesteps": int(model.num_timesteps)})
    atomic_write_yaml(run / "warm_start.yml", {"rounds": [
        {"round": i, "eval": h["coverage"]} for i, h in enumerate(monitor.history)],
        "dagger_wall_s": None})
    venv.close()
    return record


def demonstrations(policy: Any, config: ScenarioConfig, teacher: str = "epg",
                   betas: Sequence[float] = (1.0, 0.0), n_envs: int = 36, seed: int = 1,
                   chunk: int = 50) -> TeacherData:
    """Teacher-labelled states for a fine-tuning run of a saved clone: one episode per field
    for each ``beta`` (the executed action is the teacher's with that probability, else the
    clone's sampled one), every state labelled by ``teacher``. ``(1, 0)``: the teacher's own
    trajectories and the clone's. Fields ``seed * 100_000 + 50_000 + 1_000 i + e``, apart from
    the DAgger rounds' and from evaluation seeds."""
    parts = [collect(policy, teacher, config,
                     [seed * 100_000 + 50_000 + 1_000 * i + e for e in range(n_envs)],
                     float(beta), chunk, sample=True, rng_seed=seed * 1_000 + 500 + i)
             for i, beta in enumerate(betas)]
    return TeacherData.concat(parts)

"""MAPPO and IPPO on the swarm with TorchRL's own parts (docs/marl_libraries.md).

Written the way TorchRL's multi-agent PPO tutorial writes it: a ``Collector`` over the batched
:class:`~uavsb3.integrations.torchrl.UAVTorchRLEnv` (``RewardScaling`` on the UAVs' rewards),
a shared-parameter ``MultiAgentMLP`` actor with ``MaskedCategorical`` on the action masks,
``ClipPPOLoss`` with GAE, and a ``ReplayBuffer`` of the batch for the PPO epochs. MAPPO's
critic is centralised (the global ``state`` beside each UAV's own observation); IPPO's reads
the UAV's observation only. The actor is decentralised in both.

``train(TorchRLConfig(...), out)`` writes a run folder:

``config.yml``     the resolved training config, the scenario (``ScenarioConfig.to_dict()``)
                   and the library versions (rewritten by each invocation);
``checkpoint.pt``  everything a resume needs, written atomically every ``checkpoint_every``
                   batches, at the wall-clock limit and at the end: actor, critic, loss and
                   Adam state, the replay sampler's permutation, torch's RNG state, the
                   simulator's full state (every per-field array and each field's numpy
                   generator), the batch and frame counters, the training time so far and the
                   curve up to that batch. Read with ``torch.load(weights_only=True)``;
``curve.csv``      one row per collected batch: frames, UAV-steps, training wall time, mean
                   reward per UAV-step, finished training episodes and their mean coverage
                   (written every batch, so it may run a few batches ahead of the
                   checkpoint; a resume cuts it back to the checkpoint's curve);
``actor.pt``       the checkpoint's actor ``state_dict``, written after each checkpoint.

**Resuming.** The same ``train`` call (the same command line) on the same folder continues
from ``checkpoint.pt``; ``frames``, ``max_wall_s`` and ``checkpoint_every`` may differ (a
larger ``frames`` extends a run), any other field is an error naming it. The resumption is
exact on the same machine, library versions and thread count: the resumed run collects the
same fields and actions and ends with the same weights and the same curve (wall times aside)
as the run that was never stopped (``tests/test_torchrl.py`` checks it bit for bit). A save
that fails leaves the previous ``checkpoint.pt`` as it was. ``max_wall_s`` limits one
invocation; ``wall_s`` in the curve counts training time over all of them.

:func:`load_run` rebuilds the actor as a :class:`~uavsb3.integrations.torchrl.TorchRLScheduler`
for :func:`uavsb3.evaluate`; :func:`write_report` measures a run beside EPG, greedy,
always-SERVE and the shipped A2C-LSTM and dual CNN-LSTM (expert iteration) cards of the cell,
with paired differences against EPG; :func:`write_summary` merges several reports into one
table; :func:`slot_profile` shows what the UAVs could and did do, slot block by slot block.

CLI: ``python -m uavsb3.integrations.torchrl_mappo train --out runs/mappo --frames 100000``
(``scripts/train_torchrl.py`` is the same), ``... report --run runs/mappo --out
results/torchrl_mappo_uniform``, ``... summary --reports results/torchrl_*_uniform.csv ...
--out results/torchrl_marl``, ``... profile --run runs/mappo``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import math
import platform
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import tensordict
import torch
import torchrl
import yaml
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers.samplers import SamplerWithoutReplacement
from torchrl.envs import RewardScaling, TransformedEnv
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.core.io import (
    atomic_write_bytes,
    atomic_write_csv,
    atomic_write_text,
    atomic_write_yaml,
)
from uavsb3.core.sim import CHARGE, REST, SERVE, UAVSim
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.evaluation.runner import paired_columns_vs_epg
from uavsb3.experiments.figures.cells import FAMILIES, METHODS
from uavsb3.integrations.torchrl import (
    GROUP,
    TorchRLScheduler,
    UAVTorchRLEnv,
    make_actor,
    make_critic,
)
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import CardError, load_shipped

__all__ = ["ALGOS", "BASELINES", "CARD_FAMILIES", "TorchRLConfig", "load_run", "main",
           "read_checkpoint", "slot_profile", "train", "write_report", "write_summary"]

ALGOS = ("mappo", "ippo")
#: The baselines every report measures beside the run (``uavsb3.make_scheduler`` names).
BASELINES = ("epg", "greedy", "serve")
#: The learned families whose shipped card (``policies/manifest.yml``) a report measures.
CARD_FAMILIES = ("a2c_lstm", "dual_exit")
#: Config fields a resumed run may change (the rest must match the checkpoint's).
RESUME_FIELDS = ("frames", "max_wall_s", "checkpoint_every")
CHECKPOINT = "checkpoint.pt"
CHECKPOINT_FORMAT = 1

CURVE_FIELDS = ("batch", "frames", "uav_steps", "wall_s", "reward_per_uav_step",
                "episodes", "train_coverage")


@dataclasses.dataclass(frozen=True)
class TorchRLConfig:
    """One MAPPO / IPPO run.

    :param algo: ``"mappo"`` (centralised critic on the global state) or ``"ippo"``.
    :param preset: the scenario preset; ``n_uavs``, ``charge_kj``, ``horizon`` and
        ``scenario`` (other :class:`ScenarioConfig` fields) change it.
    :param frames: budget in env-steps of one field (``uav_steps = frames * n_uavs``).
    :param n_envs: fields stepped together; ``frames_per_batch`` must be a multiple of it.
    :param frames_per_batch: frames collected per PPO update.
    :param epochs: passes over a batch; ``minibatch_size``: frames per gradient step.
    :param lr: Adam's step size; ``max_grad_norm``: gradient clip.
    :param gamma: discount; ``lmbda``: GAE's lambda.
    :param clip_epsilon: PPO's clip; ``entropy_coef``: entropy bonus.
    :param reward_scale: ``RewardScaling`` factor on the UAVs' rewards (the paper's serve
        reward is tens per slot; the critic trains better on smaller targets).
    :param num_cells: hidden width; ``depth``: hidden layers (actor and critic alike).
    :param seed: torch's seed and the envs' (env ``e`` resets with ``seed + e``).
    :param device: torch device of the networks and the loss.
    :param max_wall_s: stop this invocation after the first batch that ends past this many
        seconds of its training, with a checkpoint (None: only ``frames`` stops it); the
        same call again resumes (module doc).
    :param torch_threads: ``torch.set_num_threads`` for the run. 1 by default: on a small
        shared CPU, torch's thread pool spinning against other processes made one actor
        forward pass 20-40 x slower than a single thread did (measured 2026-12-24 on the
        project's 2-core machine under load).
    :param checkpoint_every: write ``checkpoint.pt`` after every this many batches (and at
        the wall-clock limit and at the end).
    """

    algo: str = "mappo"
    preset: str = "paper-uniform"
    n_uavs: int = 12
    charge_kj: float = 1.0
    horizon: int = 1000
    scenario: dict[str, Any] = dataclasses.field(default_factory=dict)
    frames: int = 100_000
    n_envs: int = 16
    frames_per_batch: int = 4000
    epochs: int = 4
    minibatch_size: int = 1000
    lr: float = 3e-4
    max_grad_norm: float = 1.0
    gamma: float = 0.99
    lmbda: float = 0.95
    clip_epsilon: float = 0.2
    entropy_coef: float = 0.01
    reward_scale: float = 0.1
    num_cells: int = 128
    depth: int = 2
    seed: int = 0
    device: str = "cpu"
    max_wall_s: float | None = None
    torch_threads: int = 1
    checkpoint_every: int = 4

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"algo: expected one of {ALGOS}, got {self.algo!r}")
        if self.preset not in PRESETS:
            raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {self.preset!r}")
        for name in ("frames", "n_envs", "frames_per_batch", "epochs", "minibatch_size",
                     "num_cells", "depth", "torch_threads", "checkpoint_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {value!r}")
        if self.frames_per_batch % self.n_envs:
            raise ValueError(f"frames_per_batch: expected a multiple of n_envs = "
                             f"{self.n_envs}, got {self.frames_per_batch}")
        if self.minibatch_size > self.frames_per_batch:
            raise ValueError(f"minibatch_size: expected at most frames_per_batch = "
                             f"{self.frames_per_batch}, got {self.minibatch_size}")
        for name, lo, hi in (("lr", 0, None), ("max_grad_norm", 0, None), ("gamma", 0, 1),
                             ("lmbda", 0, 1), ("clip_epsilon", 0, None),
                             ("reward_scale", 0, None)):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or isinstance(value, bool) \
                    or not math.isfinite(value) or value <= lo or (hi is not None and value > hi):
                bounds = f"in ({lo}, {hi}]" if hi is not None else f"> {lo}"
                raise ValueError(f"{name}: expected a number {bounds}, got {value!r}")
        if self.max_wall_s is not None and (not isinstance(self.max_wall_s, (int, float))
                                            or not self.max_wall_s > 0):
            raise ValueError(f"max_wall_s: expected a number > 0 or None, got "
                             f"{self.max_wall_s!r}")
        if not isinstance(self.entropy_coef, (int, float)) or self.entropy_coef < 0:
            raise ValueError(f"entropy_coef: expected a number >= 0, got {self.entropy_coef!r}")
        if not isinstance(self.scenario, dict):
            raise ValueError(f"scenario: expected a mapping of ScenarioConfig fields, got "
                             f"{type(self.scenario).__name__}")
        self.scenario_config()  # a bad scenario field fails here, naming the field

    def scenario_config(self) -> ScenarioConfig:
        """The scenario of the run (the preset with the overrides)."""
        return ScenarioConfig.preset(self.preset, **{
            **self.scenario, "n_uavs": self.n_uavs, "charge_kj": self.charge_kj,
            "horizon": self.horizon})


def _versions() -> dict[str, str]:
    return {"torch": str(torch.__version__), "torchrl": str(torchrl.__version__),
            "tensordict": str(tensordict.__version__), "python": platform.python_version()}


# ------------------------------------------------------------------ simulator state
def _sim_state(sim: UAVSim) -> dict[str, Any]:
    """Every per-field array of ``sim`` as a tensor and each field's generator state: what
    the next slots and resets of a :class:`UAVSim` depend on (its config aside)."""
    arrays = {}
    for name in UAVSim.PER_ENV_ARRAYS:
        arr = np.ascontiguousarray(getattr(sim, name))
        # torch keeps no unsigned 64-bit tensors in every build: store the bits as int64.
        arrays[name] = torch.from_numpy(arr.view(np.int64) if arr.dtype == np.uint64
                                        else arr.copy())
    return {"arrays": arrays,
            "dtypes": {n: str(getattr(sim, n).dtype) for n in UAVSim.PER_ENV_ARRAYS},
            "rngs": [rng.bit_generator.state for rng in sim.rngs]}


def _restore_sim(sim: UAVSim, state: dict[str, Any]) -> None:
    """Put :func:`_sim_state`'s ``state`` back into ``sim`` (same config and ``n_envs``)."""
    if len(state["rngs"]) != sim.n_envs:
        raise ValueError(f"checkpoint: {len(state['rngs'])} fields saved, the run has "
                         f"{sim.n_envs}")
    for name in UAVSim.PER_ENV_ARRAYS:
        arr = state["arrays"][name].numpy().view(np.dtype(state["dtypes"][name]))
        setattr(sim, name, arr.copy())
    for rng, saved in zip(sim.rngs, state["rngs"], strict=True):
        rng.bit_generator.state = saved


class _ResumableEnv(UAVTorchRLEnv):
    """:class:`UAVTorchRLEnv` whose next full reset can put a saved simulator state back
    instead of drawing new fields: the collector's first reset after a resume then hands the
    policy the observation the stopped run would have seen next."""

    pending: dict[str, Any] | None = None

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> Any:
        partial = tensordict is not None and tensordict.get("_reset", None) is not None
        if self.pending is None or partial:
            return super()._reset(tensordict, **kwargs)
        _restore_sim(self.sim, self.pending)
        self.pending = None
        return self._output(np.zeros(self.sim.n_envs, dtype=bool), rewards=None)


# ------------------------------------------------------------------ training
@dataclasses.dataclass
class _Parts:
    """What one run trains with (built by :func:`_build`)."""

    base: _ResumableEnv
    actor: Any
    critic: Any
    collector: Collector
    buffer: ReplayBuffer
    loss: ClipPPOLoss
    optim: torch.optim.Optimizer


def _build(cfg: TorchRLConfig, scenario: ScenarioConfig, frames_left: int,
           sim_state: dict[str, Any] | None = None) -> _Parts:
    """The run's env, networks, collector, buffer, loss and optimiser; with ``sim_state``
    the env starts from that saved simulator state (the collector resets it while it is
    built, so the state must be pending before)."""
    device = torch.device(cfg.device)
    base = _ResumableEnv(scenario, n_envs=cfg.n_envs, seed=cfg.seed)
    base.pending = sim_state
    env = TransformedEnv(base, RewardScaling(loc=0.0, scale=cfg.reward_scale,
                                             in_keys=[(GROUP, "reward")]))
    actor = make_actor(scenario, env.full_action_spec, cfg.num_cells, cfg.depth).to(device)
    critic = make_critic(scenario, cfg.algo == "mappo", cfg.num_cells, cfg.depth).to(device)
    collector = Collector(env, actor, frames_per_batch=cfg.frames_per_batch,
                          total_frames=frames_left, device=device,
                          auto_register_policy_transforms=False)  # the actor needs none
    buffer = ReplayBuffer(storage=LazyTensorStorage(cfg.frames_per_batch, device=device),
                          sampler=SamplerWithoutReplacement(), batch_size=cfg.minibatch_size)
    loss = ClipPPOLoss(actor, critic, clip_epsilon=cfg.clip_epsilon,
                       entropy_coeff=cfg.entropy_coef, normalize_advantage=True)
    loss.set_keys(reward=(GROUP, "reward"), action=(GROUP, "action"),
                  value=(GROUP, "state_value"), done=(GROUP, "done"),
                  terminated=(GROUP, "terminated"), sample_log_prob=(GROUP, "action_log_prob"))
    loss.make_value_estimator(ValueEstimators.GAE, gamma=cfg.gamma, lmbda=cfg.lmbda)
    optim = torch.optim.Adam(loss.parameters(), lr=cfg.lr)
    return _Parts(base, actor, critic, collector, buffer, loss, optim)


def _ppo_update(cfg: TorchRLConfig, parts: _Parts, data: TensorDictBase) -> None:
    """GAE on the batch, then ``epochs`` passes of minibatch PPO steps."""
    loss, optim = parts.loss, parts.optim
    with torch.no_grad():
        loss.value_estimator(data, params=loss.critic_network_params,
                             target_params=loss.target_critic_network_params)
    parts.buffer.extend(data.reshape(-1))
    for _ in range(cfg.epochs):
        for _ in range(cfg.frames_per_batch // cfg.minibatch_size):
            out = loss(parts.buffer.sample())
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            optim.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(loss.parameters(), cfg.max_grad_norm)
            optim.step()


def _checkpoint(cfg: TorchRLConfig, parts: _Parts, batch: int, frames: int, wall_s: float,
                rows: list[dict[str, Any]]) -> dict[str, Any]:
    return {"format": CHECKPOINT_FORMAT, "config": dataclasses.asdict(cfg),
            "next_batch": batch, "frames": frames, "wall_s": wall_s, "curve": list(rows),
            "actor": parts.actor.state_dict(), "critic": parts.critic.state_dict(),
            "loss": parts.loss.state_dict(), "optim": parts.optim.state_dict(),
            "sampler": parts.buffer.sampler.state_dict(), "torch_rng": torch.get_rng_state(),
            "sim": _sim_state(parts.base.sim)}


def _save(out: Path, ckpt: dict[str, Any]) -> None:
    """``checkpoint.pt``, then ``actor.pt``, each replaced atomically: serialising happens in
    memory first and the file is swapped in only when written whole, so a save that fails
    at any point leaves the last good checkpoint as it was."""
    data = io.BytesIO()
    torch.save(ckpt, data)
    atomic_write_bytes(out / CHECKPOINT, data.getvalue())
    actor = io.BytesIO()
    torch.save(ckpt["actor"], actor)
    atomic_write_bytes(out / "actor.pt", actor.getvalue())


def read_checkpoint(run: str | Path) -> dict[str, Any] | None:
    """A run folder's ``checkpoint.pt`` (``torch.load(weights_only=True)``), or None.

    :raises ValueError: when the file is not a checkpoint of this module's format.
    """
    path = Path(run) / CHECKPOINT
    if not path.is_file():
        return None
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a torn or foreign file: say which, never train over it
        raise ValueError(f"run: {path} is not a readable checkpoint ({err})") from err
    if not isinstance(ckpt, dict) or ckpt.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"run: {path} is not a torchrl_mappo checkpoint of format "
                         f"{CHECKPOINT_FORMAT}")
    return ckpt


def _resume_point(cfg: TorchRLConfig, out: Path) -> dict[str, Any] | None:
    """The checkpoint to continue from (None: a new run), checked against ``cfg``."""
    ckpt = read_checkpoint(out)
    if ckpt is None:
        if (out / "actor.pt").exists():
            raise ValueError(f"out: {out} already holds a run (actor.pt) without a "
                             f"{CHECKPOINT} to resume from; pick another folder")
        return None
    saved, now = ckpt["config"], dataclasses.asdict(cfg)
    differ = sorted(k for k in now if k not in RESUME_FIELDS and saved.get(k) != now[k])
    if differ:
        raise ValueError(f"out: {out} holds a run with other settings: "
                         + ", ".join(f"{k} = {saved.get(k)!r} there, {now[k]!r} here"
                                     for k in differ)
                         + f" (only {', '.join(RESUME_FIELDS)} may change on a resume)")
    return ckpt


def _restore(parts: _Parts, ckpt: dict[str, Any]) -> None:
    parts.actor.load_state_dict(ckpt["actor"])
    parts.critic.load_state_dict(ckpt["critic"])
    parts.loss.load_state_dict(ckpt["loss"])
    parts.optim.load_state_dict(ckpt["optim"])
    parts.buffer.sampler.load_state_dict(ckpt["sampler"])


def _curve_row(cfg: TorchRLConfig, parts: _Parts, data: TensorDictBase, batch: int,
               frames: int, wall_s: float) -> dict[str, Any]:
    # The rewards as the env paid them (before RewardScaling), for the curve.
    reward = float(data.get(("next", GROUP, "reward")).mean()) / cfg.reward_scale
    finished, parts.base.episode_metrics = parts.base.episode_metrics, []
    cover = float(np.mean([m["coverage_ratio"] for m in finished])) if finished else None
    return {"batch": batch, "frames": frames, "uav_steps": frames * cfg.n_uavs,
            "wall_s": round(wall_s, 2), "reward_per_uav_step": round(reward, 5),
            "episodes": len(finished), "train_coverage": "" if cover is None else round(cover, 5)}


def train(cfg: TorchRLConfig, out: str | Path, log: Any = print) -> Path:
    """Train one run into ``out``, or resume it from its checkpoint (see the module doc).

    :param cfg: the run.
    :param out: the run folder: new, or one this function wrote with a ``checkpoint.pt``
        (then it resumes; a run whose budget is spent returns at once).
    :param log: called with one line per batch (None: silent).
    :return: the run folder.
    :raises ValueError: ``out`` holds a run without a checkpoint, or one with other settings.
    """
    out = Path(out)
    ckpt = _resume_point(cfg, out)
    frames_done = 0 if ckpt is None else int(ckpt["frames"])
    if frames_done >= cfg.frames:
        if log is not None:
            log(f"{out}: {frames_done} frames done, the budget is {cfg.frames}: nothing to do")
        return out
    out.mkdir(parents=True, exist_ok=True)
    scenario = cfg.scenario_config()
    atomic_write_yaml(out / "config.yml", {"torchrl": dataclasses.asdict(cfg),
                                           "scenario": scenario.to_dict(),
                                           "versions": _versions()})
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    parts = _build(cfg, scenario, cfg.frames - frames_done,
                   None if ckpt is None else ckpt["sim"])
    rows: list[dict[str, Any]] = []
    first, wall0 = 0, 0.0
    if ckpt is not None:
        _restore(parts, ckpt)
        rows, first, wall0 = list(ckpt["curve"]), int(ckpt["next_batch"]), float(ckpt["wall_s"])
        torch.set_rng_state(ckpt["torch_rng"])
        atomic_write_csv(out / "curve.csv", rows, CURVE_FIELDS)  # cut back to the checkpoint
    frames, start, saved = frames_done, time.perf_counter(), first
    for batch, data in enumerate(parts.collector, start=first):
        if parts.base.pending is not None:  # a collector that never reset its env
            raise RuntimeError("resume: the collector did not reset its env, so the saved "
                               "simulator state was not used")
        frames += data.numel()
        _ppo_update(cfg, parts, data)
        parts.collector.update_policy_weights_()
        elapsed = time.perf_counter() - start
        rows.append(_curve_row(cfg, parts, data, batch, frames, wall0 + elapsed))
        atomic_write_csv(out / "curve.csv", rows, CURVE_FIELDS)
        stop = cfg.max_wall_s is not None and elapsed >= cfg.max_wall_s
        if stop or (batch + 1) % cfg.checkpoint_every == 0:
            _save(out, _checkpoint(cfg, parts, batch + 1, frames, wall0 + elapsed, rows))
            saved = batch + 1
        if log is not None:
            log(" ".join(f"{k}={v}" for k, v in rows[-1].items()))
        if stop:
            break
    if rows and saved != int(rows[-1]["batch"]) + 1:  # the budget ran out between saves
        _save(out, _checkpoint(cfg, parts, int(rows[-1]["batch"]) + 1, frames,
                               float(rows[-1]["wall_s"]), rows))
    parts.collector.shutdown()
    return out


def load_run(run: str | Path, deterministic: bool = True) -> tuple[TorchRLScheduler,
                                                                   ScenarioConfig]:
    """The actor of a run folder as a :class:`TorchRLScheduler`, with the run's scenario:
    the checkpoint's actor (the one its curve ends with), or ``actor.pt`` for a run written
    before checkpoints.

    :param run: a folder written by :func:`train`.
    :param deterministic: the most likely valid action (True) or a sample.
    :raises ValueError: when the folder lacks ``config.yml`` or has no actor.
    """
    run = Path(run)
    if not (run / "config.yml").is_file():
        raise ValueError(f"run: {run} has no config.yml (not a torchrl_mappo run)")
    ckpt = read_checkpoint(run)
    if ckpt is None and not (run / "actor.pt").is_file():
        raise ValueError(f"run: {run} has no {CHECKPOINT} and no actor.pt (not a trained "
                         f"torchrl_mappo run)")
    saved = yaml.safe_load((run / "config.yml").read_text(encoding="utf-8"))
    cfg = TorchRLConfig(**saved["torchrl"])
    scenario = ScenarioConfig.from_dict(saved["scenario"])
    actor = make_actor(scenario, None, cfg.num_cells, cfg.depth)
    state = (ckpt["actor"] if ckpt is not None
             else torch.load(run / "actor.pt", map_location="cpu", weights_only=True))
    actor.load_state_dict(state)
    return TorchRLScheduler(actor, scenario.n_uavs, deterministic=deterministic), scenario


def _run_curve(run: Path) -> list[dict[str, Any]]:
    """The curve that goes with the run's actor: the checkpoint's, else ``curve.csv``."""
    ckpt = read_checkpoint(run)
    if ckpt is not None:
        return [{k: str(v) for k, v in row.items()} for row in ckpt["curve"]]
    return _read_curve(run / "curve.csv")


# ------------------------------------------------------------------ what the UAVs do
PROFILE_FIELDS = ("slots", "reward_per_uav_step", "share_empty", "share_rest_only",
                  "share_rest", "share_serve", "share_charge", "share_fly")


def slot_profile(scheduler: Any, scenario: ScenarioConfig, seeds: str | Sequence[int],
                 block: int) -> list[dict[str, Any]]:
    """Play ``scheduler`` on one field per seed (seeded as :func:`uavsb3.evaluate` seeds
    them) and report, per block of ``block`` slots, the mean reward per UAV-step and the
    share of UAV-steps with a battery below ``serve_kj`` (``share_empty``), with REST the
    only valid action (``share_rest_only``) and of each action chosen.

    :param scheduler: any :class:`~uavsb3.schedulers.base.Scheduler`.
    :param block: slots per row (a trainer's ``frames_per_batch / n_envs`` lines the rows up
        with its curve's batches).
    """
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise ValueError(f"block: expected an integer >= 1, got {block!r}")
    seed_list = parse_seeds(seeds)
    sim = UAVSim(scenario, len(seed_list))
    sim.reset(seeds=seed_list)
    scheduler.reset(len(seed_list), seeds=seed_list, config=scenario)
    sums: list[np.ndarray] = []
    for t in range(scenario.horizon):
        masks = sim.action_masks()
        empty = sim.battery < scenario.serve_kj
        actions = scheduler.act(sim.observe(), sim)
        rewards = sim.step(actions).rewards
        if t % block == 0:
            sums.append(np.zeros(len(PROFILE_FIELDS)))
        sums[-1] += [1.0, rewards.mean(), empty.mean(), (masks.sum(-1) == 1).mean(),
                     (actions == REST).mean(), (actions == SERVE).mean(),
                     (actions == CHARGE).mean(), (actions > CHARGE).mean()]
    rows = []
    for i, s in enumerate(sums):
        n = int(s[0])
        rows.append({"slots": f"{i * block}-{i * block + n - 1}",
                     **{k: round(float(v) / n, 4) for k, v in zip(PROFILE_FIELDS[1:], s[1:])}})
    return rows


def _profile_md(rows: list[dict[str, Any]]) -> list[str]:
    lines = ["| slots | reward / UAV-step | battery < serve_kj | only REST valid | REST | "
             "SERVE | CHARGE | FLY |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    lines += ["| " + " | ".join(str(r[k]) for k in PROFILE_FIELDS) + " |" for r in rows]
    return lines


# ------------------------------------------------------------------ report
REPORT_FIELDS = ("method", "kind", "algo", "preset", "n_uavs", "charge_kj", "horizon",
                 "frames", "uav_steps", "train_wall_s", "budget_reached", "curve", "seeds",
                 "n", "coverage_mean", "coverage_ci95_lo", "coverage_ci95_hi",
                 "residual_energy_mean", "share_rest", "share_charge", "share_fly",
                 "ratio_to_epg", "diff_vs_epg", "diff_ci_lo", "diff_ci_hi", "wilcoxon_p",
                 "seeds_above_epg", "source", "note")


@dataclasses.dataclass
class _Method:
    """One row of a report: a scheduler to evaluate, or a row skipped with a note."""

    name: str
    kind: str  # "learned" (this run), "card" (a shipped card), "baseline"
    scheduler: Any
    source: str
    note: str = ""


def _card_methods(cfg: TorchRLConfig, scenario: ScenarioConfig,
                  policies_dir: str | Path) -> list[_Method]:
    """The shipped cards of :data:`CARD_FAMILIES` the manifest names for the run's cell,
    found and loaded as the figures' cells do it (``Family.find``, ``load_shipped``)."""
    methods = []
    for key in CARD_FAMILIES:
        fam = FAMILIES[key]
        try:
            path = fam.find(scenario, policies_dir, cfg.preset)
            if path is None:
                methods.append(_Method(fam.label, "card", None, "", (
                    f"no {key} card in {policies_dir}/ for {cfg.preset}, k = "
                    f"{cfg.charge_kj:g}, U = {cfg.n_uavs}")))
                continue
            methods.append(_Method(fam.label, "card", load_shipped(path, scenario), str(path)))
        except CardError as err:  # a card that does not fit this scenario: say so, go on
            methods.append(_Method(fam.label, "card", None, "", f"{key}: {err}"))
    return methods


def _methods(cfg: TorchRLConfig, run: Path, policies_dir: str | Path
             ) -> tuple[list[_Method], ScenarioConfig]:
    methods = []
    for deterministic in (True, False):
        sched, scenario = load_run(run, deterministic=deterministic)
        methods.append(_Method(f"{cfg.algo} ({'argmax' if deterministic else 'sampled'})",
                               "learned", sched, str(run)))
    methods += _card_methods(cfg, scenario, policies_dir)
    for key in BASELINES:
        sched = make_scheduler(key)
        methods.append(_Method(METHODS[key], "baseline", sched, repr(sched)))
    return methods, scenario


def _report_row(cfg: TorchRLConfig, m: _Method, res: Any, epg: np.ndarray,
                curve: list[dict[str, Any]], seed_list: list[int]) -> dict[str, Any]:
    learned = m.kind == "learned"
    last = curve[-1]
    row: dict[str, Any] = {k: "" for k in REPORT_FIELDS}
    row.update(method=m.name, kind=m.kind, algo=cfg.algo if learned else "",
               preset=cfg.preset, n_uavs=cfg.n_uavs, charge_kj=cfg.charge_kj,
               horizon=cfg.horizon, seeds=f"{seed_list[0]}-{seed_list[-1]}",
               n=len(seed_list), source=m.source, note=m.note)
    if learned:
        row.update(frames=last["frames"], uav_steps=last["uav_steps"],
                   train_wall_s=last["wall_s"],
                   budget_reached="yes" if int(last["frames"]) >= cfg.frames else "no",
                   curve=_verdict(cfg, curve))
    if res is None:
        return row
    cover = res.values("coverage_ratio")
    mean, lo, hi = mean_ci(cover)
    row.update(coverage_mean=round(mean, 4), coverage_ci95_lo=round(lo, 4),
               coverage_ci95_hi=round(hi, 4),
               residual_energy_mean=round(float(res.values("residual_energy_ratio").mean()), 4),
               **{k: round(float(res.values(k).mean()), 4)
                  for k in ("share_rest", "share_charge", "share_fly")},
               ratio_to_epg=round(mean / float(epg.mean()), 3) if epg.mean() > 0 else "")
    if m.name != "EPG" and len(seed_list) >= 2:
        row.update(paired_columns_vs_epg(cover, epg))
    return row


def write_report(run: str | Path, out: str | Path, seeds: str | Sequence[int] = "9000-9007",
                 command: str = "", policies_dir: str | Path = "policies"
                 ) -> list[dict[str, Any]]:
    """Measure a run's actor (argmax and sampled) beside the shipped A2C-LSTM and dual
    CNN-LSTM (expert iteration) cards of its cell, EPG, greedy and always-SERVE with
    :func:`evaluate` on the same seeds, and write ``<out>.md``, ``<out>.csv`` (one row per
    method, paired differences against EPG with n and the 95 % interval) and
    ``<out>_curve.csv`` (the run's curve).

    :param run: the run folder; ``out``: the report's path without suffix.
    :param seeds: ``"9000-9007"`` or a list; one field each, the same for every method
        (at least 2 for the paired columns).
    :param command: the command line that produced the run and the report (for the page).
    :param policies_dir: where the shipped cards and their ``manifest.yml`` are.
    :return: the rows written to the CSV.
    """
    run, out = Path(run), Path(out)
    seed_list = parse_seeds(seeds)
    saved = yaml.safe_load((run / "config.yml").read_text(encoding="utf-8"))
    cfg = TorchRLConfig(**saved["torchrl"])
    curve = _run_curve(run)
    methods, scenario = _methods(cfg, run, policies_dir)
    results = {m.name: None if m.scheduler is None else evaluate(m.scheduler, scenario,
                                                                 seed_list)
               for m in methods}
    epg = results["EPG"].values("coverage_ratio")
    rows = [_report_row(cfg, m, results[m.name], epg, curve, seed_list) for m in methods]
    block = cfg.frames_per_batch // cfg.n_envs
    sampled = next(m for m in methods if m.name.endswith("(sampled)"))
    profile = slot_profile(sampled.scheduler, scenario, seed_list, block)
    atomic_write_csv(out.with_suffix(".csv"), rows, REPORT_FIELDS)
    atomic_write_csv(out.with_name(f"{out.name}_curve.csv"), curve, CURVE_FIELDS)
    atomic_write_text(out.with_suffix(".md"), _report_md(cfg, curve, rows, profile, command))
    return rows


def _read_curve(path: Path) -> list[dict[str, Any]]:
    lines = path.read_text(encoding="utf-8").strip().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, line.split(","))) for line in lines[1:]]


def _slot_matched(cfg: TorchRLConfig, curve: list[dict[str, Any]]
                  ) -> tuple[int, float, float] | None:
    """(slots compared, mean reward over them in the last episode, the same slots one
    episode earlier), or None when the curve is too short or batches straddle episodes."""
    steps = cfg.frames_per_batch // cfg.n_envs
    reward = [float(r["reward_per_uav_step"]) for r in curve]
    if cfg.horizon % steps or len(reward) <= cfg.horizon // steps:
        return None
    period = cfg.horizon // steps
    n = (len(reward) - 1) % period + 1  # the batches of the last (maybe partial) episode
    last, before = reward[-n:], reward[-n - period:-period]
    return n * steps, float(np.mean(last)), float(np.mean(before))


def _verdict(cfg: TorchRLConfig, curve: list[dict[str, Any]]) -> str:
    """``"still rising"``, ``"not rising"`` or ``"not shown"`` (see :func:`_rising`)."""
    matched = _slot_matched(cfg, curve)
    if matched is None:
        return "not shown"
    return "still rising" if matched[1] > matched[2] else "not rising"


def _rising(cfg: TorchRLConfig, curve: list[dict[str, Any]]) -> str:
    """Whether the run was still improving when it stopped, in plain words.

    Every field is reset together, so a batch's mean reward depends on where in the episode
    its slots lie (full batteries early, flat ones late). The last episode's batches are
    therefore compared with the batches at the same slots one episode earlier; the training
    coverage of each round of finished episodes is listed beside."""
    rounds = [f"{float(r['train_coverage']):.4f}" for r in curve if r["train_coverage"] != ""]
    cover = (f"training coverage per round of finished episodes: {', '.join(rounds)}"
             if rounds else "no training episode finished")
    matched = _slot_matched(cfg, curve)
    if matched is None:
        return (f"{cover}; fewer batches than one episode and a half, so no slot-matched "
                f"comparison of the reward: not shown to be rising or flat")
    slots, last, before = matched
    return (f"mean reward per UAV-step over slots 0-{slots} of the last episode "
            f"{last:.4f} vs the same slots one episode earlier "
            f"{before:.4f}: {_verdict(cfg, curve)}; {cover}")


def _cell(r: dict[str, Any], key: str, lo: str, hi: str) -> str:
    if r[key] == "":
        return "–"
    return f"{float(r[key]):+.4f} [{float(r[lo]):+.4f}, {float(r[hi]):+.4f}]" \
        if key.startswith("diff") else \
        f"{float(r[key]):.4f} [{float(r[lo]):.4f}, {float(r[hi]):.4f}]"


def _report_md(cfg: TorchRLConfig, curve: list[dict[str, Any]], rows: list[dict[str, Any]],
               profile: list[dict[str, Any]], command: str) -> str:
    last = curve[-1]
    budget = ("the budget was reached" if int(last["frames"]) >= cfg.frames else
              f"stopped before the budget of {cfg.frames} frames (wall-clock limit); "
              f"the same train command resumes it")
    lines = [
        f"# TorchRL {cfg.algo.upper()} on {cfg.preset}, U = {cfg.n_uavs}, k = {cfg.charge_kj}",
        "",
        "Written by `uavsb3.integrations.torchrl_mappo.write_report`; every number below comes "
        "from the run's checkpoint (its curve) and from `uavsb3.evaluate` on the seeds named "
        "(one field each, the same fields for every method).",
        "",
    ]
    if command:
        lines += ["Command:", "", "```", command, "```", ""]
    lines += [
        f"Budget: {last['frames']} frames = {last['uav_steps']} UAV-steps in "
        f"{last['wall_s']} s of training ({len(curve)} PPO batches of "
        f"{cfg.frames_per_batch} frames, {cfg.n_envs} fields, {cfg.epochs} epochs), "
        f"{cfg.torch_threads} torch thread(s): "
        f"{float(last['uav_steps']) / max(float(last['wall_s']), 1e-9):,.0f} UAV-steps per "
        f"second of training, collection and PPO updates together; {budget}. Report written "
        f"on {platform.machine()}, Python {platform.python_version()}, torch "
        f"{torch.__version__}. The wall time depends on what else the machine runs.",
        "",
        f"Curve: {_rising(cfg, curve)}.",
        "",
        f"Paired differences: method − EPG on the same {rows[0]['n']} fields (seeds "
        f"{rows[0]['seeds']}), mean and 95 % t interval; `above` counts the fields where the "
        f"method beats EPG.",
        "",
        "| method | coverage (95 % t interval) | − EPG (95 % interval) | above | × EPG | "
        "residual energy | REST | CHARGE | FLY | source |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["coverage_mean"] == "":
            lines.append(f"| {r['method']} | not measured: {r['note']} | | | | | | | | |")
            continue
        lines.append(
            f"| {r['method']} | {_cell(r, 'coverage_mean', 'coverage_ci95_lo', 'coverage_ci95_hi')}"
            f" | {_cell(r, 'diff_vs_epg', 'diff_ci_lo', 'diff_ci_hi')} | "
            f"{r['seeds_above_epg'] or '–'} | {r['ratio_to_epg']} | "
            f"{r['residual_energy_mean']:.4f} | {r['share_rest']:.3f} | "
            f"{r['share_charge']:.3f} | {r['share_fly']:.3f} | `{Path(r['source']).name}` |")
    lines += ["", f"What the {cfg.algo} policy (sampled, as in training) does, per block of "
              f"{cfg.frames_per_batch // cfg.n_envs} slots (one curve batch) on the same "
              f"fields (`slot_profile`):", "", *_profile_md(profile)]
    lines += ["", "Training curve (reward as the env paid it, before `RewardScaling`; coverage "
              "of the training episodes that ended in the batch, sampled actions):", "",
              "| batch | frames | UAV-steps | wall s | reward / UAV-step | train coverage |",
              "|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r['batch']} | {r['frames']} | {r['uav_steps']} | {r['wall_s']} | "
              f"{r['reward_per_uav_step']} | {r['train_coverage'] or '–'} |" for r in curve]
    lines += ["", "Config: " + ", ".join(f"{k}={v}" for k, v in dataclasses.asdict(cfg).items()),
              ""]
    return "\n".join(lines)


# ------------------------------------------------------------------ summary of several runs
SUMMARY_FIELDS = ("preset", "method", "kind", "n_uavs", "charge_kj", "horizon", "uav_steps",
                  "train_wall_s", "budget_reached", "curve", "seeds", "n", "coverage_mean",
                  "coverage_ci95_lo", "coverage_ci95_hi", "ratio_to_epg", "diff_vs_epg",
                  "diff_ci_lo", "diff_ci_hi", "seeds_above_epg", "wilcoxon_p",
                  "residual_energy_mean", "share_rest", "share_charge", "share_fly", "source",
                  "report")
_KIND_ORDER = {"learned": 0, "card": 1, "baseline": 2}
#: What must agree when two reports measured the same method on the same preset.
_SAME = ("n_uavs", "charge_kj", "horizon", "seeds", "coverage_mean", "source")


def write_summary(reports: Sequence[str | Path], out: str | Path,
                  command: str = "") -> list[dict[str, Any]]:
    """Merge several :func:`write_report` CSVs into ``<out>.csv`` and ``<out>.md``: one row
    per method and preset (the runs' learned rows, each card and baseline once per preset).

    :param reports: the reports' ``.csv`` files.
    :param out: the summary's path without suffix.
    :param command: the command line, for the page.
    :raises ValueError: a file is missing or not a report, two runs of one algorithm on one
        preset, or two reports measured a card or baseline differently (other seeds, U, k,
        horizon or result).
    """
    if not reports:
        raise ValueError("reports: expected at least one report CSV")
    merged: dict[tuple[str, str], dict[str, Any]] = {}
    for path in map(Path, reports):
        for row in _read_report(path):
            key = (row["preset"], row["method"])
            if key not in merged:
                merged[key] = {**{k: row.get(k, "") for k in SUMMARY_FIELDS}, "report": path.stem}
                continue
            first = merged[key]
            if row["kind"] == "learned":
                raise ValueError(f"reports: {row['method']} on {row['preset']} is in both "
                                 f"{first['report']} and {path.stem}; give one run each")
            differ = [k for k in _SAME if str(first[k]) != str(row[k])]
            if differ:
                raise ValueError(f"reports: {row['method']} on {row['preset']} differs between "
                                 f"{first['report']} and {path.stem} in {', '.join(differ)}")
    presets = list(dict.fromkeys(k[0] for k in merged))
    rows = sorted(merged.values(), key=lambda r: (
        presets.index(r["preset"]), _KIND_ORDER.get(r["kind"], 3),
        _algo_rank(r["method"]) if r["kind"] == "learned" else 0))
    atomic_write_csv(Path(out).with_suffix(".csv"), rows, SUMMARY_FIELDS)
    atomic_write_text(Path(out).with_suffix(".md"), _summary_md(rows, reports, command))
    return rows


def _algo_rank(method: str) -> int:
    algo = method.split(" ")[0]
    return ALGOS.index(algo) if algo in ALGOS else len(ALGOS)


def _read_report(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        raise ValueError(f"reports: no such file {str(path)!r}")
    with path.open(encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    missing = [k for k in ("method", "kind", "preset", *_SAME) if rows and k not in rows[0]]
    if not rows or missing:
        raise ValueError(f"reports: {path} is not a torchrl_mappo report CSV (missing "
                         f"{missing or 'rows'})")
    return rows


def _summary_md(rows: list[dict[str, Any]], reports: Sequence[str | Path], command: str) -> str:
    lines = ["# TorchRL MAPPO and IPPO beside our methods", "",
             "Written by `uavsb3.integrations.torchrl_mappo.write_summary` from the per-run "
             "reports " + ", ".join(f"`{Path(p).as_posix()}`" for p in reports)
             + " (each has its curve, its slot profile and its command). Coverage with its "
             "95 % t interval; − EPG: the paired difference on the same fields with its 95 % "
             "interval and n; `above`: fields where the method beats EPG. Learned rows: "
             "UAV-steps and training wall time of the run, whether its budget was reached and "
             "whether its curve was still rising (slot-matched reward, see the report).", ""]
    if command:
        lines += ["Command:", "", "```", command, "```", ""]
    for preset in dict.fromkeys(r["preset"] for r in rows):
        lines += [f"## {preset}", "",
                  "| method | coverage (95 % t interval) | − EPG (95 % interval) | n | above | "
                  "× EPG | UAV-steps | train wall s | budget reached | curve |",
                  "|---|---|---|---:|---|---|---:|---:|---|---|"]
        for r in (r for r in rows if r["preset"] == preset):
            if r["coverage_mean"] == "":
                lines.append(f"| {r['method']} | not measured | | | | | | | | |")
                continue
            lines.append(
                f"| {r['method']} | "
                f"{_cell(r, 'coverage_mean', 'coverage_ci95_lo', 'coverage_ci95_hi')} | "
                f"{_cell(r, 'diff_vs_epg', 'diff_ci_lo', 'diff_ci_hi')} | {r['n']} | "
                f"{r['seeds_above_epg'] or '–'} | {r['ratio_to_epg']} | "
                f"{r['uav_steps'] or '–'} | {r['train_wall_s'] or '–'} | "
                f"{r['budget_reached'] or '–'} | {r['curve'] or '–'} |")
        lines.append("")
    return "\n".join(lines)


# ------------------------------------------------------------------ command line
def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="uavsb3.integrations.torchrl_mappo",
                                description="MAPPO / IPPO with TorchRL on the UAV swarm")
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train", help="train one run into --out, or resume the run there")
    t.add_argument("--out", required=True)
    for f in dataclasses.fields(TorchRLConfig):
        if f.name == "scenario":
            continue
        default = f.default
        kind = float if f.name == "max_wall_s" else type(default)
        t.add_argument(f"--{f.name.replace('_', '-')}", type=kind, default=default)
    r = sub.add_parser("report", help="measure a run beside EPG, greedy, always-SERVE and the "
                                      "shipped cards; write --out .md, .csv and _curve.csv")
    r.add_argument("--run", required=True)
    r.add_argument("--out", required=True, help="e.g. results/torchrl_mappo_uniform")
    r.add_argument("--seeds", default="9000-9007")
    r.add_argument("--policies-dir", default="policies")
    r.add_argument("--command", default="", help="the command line to print on the page")
    s = sub.add_parser("summary", help="merge report CSVs into one table --out .md and .csv")
    s.add_argument("--reports", nargs="+", required=True)
    s.add_argument("--out", default="results/torchrl_marl")
    s.add_argument("--command", default="", help="the command line to print on the page")
    q = sub.add_parser("profile", help="print what a run's policy does per block of slots")
    q.add_argument("--run", required=True)
    q.add_argument("--seeds", default="9000-9003")
    q.add_argument("--block", type=int, default=None,
                   help="slots per row (default: one curve batch, frames_per_batch / n_envs)")
    q.add_argument("--argmax", action="store_true", help="argmax instead of sampled actions")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``train``, ``report``, ``summary`` or ``profile`` (see the module doc)."""
    args = _parser().parse_args(argv)
    if args.cmd == "train":
        kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(TorchRLConfig)
              if f.name != "scenario"}
        train(TorchRLConfig(**kw), args.out)
    elif args.cmd == "report":
        rows = write_report(args.run, args.out, args.seeds, args.command, args.policies_dir)
        for row in rows:
            print(row["method"], row["coverage_mean"], row["ratio_to_epg"], row["diff_vs_epg"])
    elif args.cmd == "summary":
        rows = write_summary(args.reports, args.out, args.command)
        print(f"{len(rows)} rows -> {Path(args.out).with_suffix('.md')}")
    else:
        saved = yaml.safe_load((Path(args.run) / "config.yml").read_text(encoding="utf-8"))
        cfg = TorchRLConfig(**saved["torchrl"])
        sched, scenario = load_run(args.run, deterministic=args.argmax)
        block = args.block or cfg.frames_per_batch // cfg.n_envs
        print("\n".join(_profile_md(slot_profile(sched, scenario, args.seeds, block))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

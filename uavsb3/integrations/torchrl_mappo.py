"""MAPPO and IPPO on the swarm with TorchRL's own parts (docs/marl_libraries.md).

Written the way TorchRL's multi-agent PPO tutorial writes it: a ``Collector`` over the batched
:class:`~uavsb3.integrations.torchrl.UAVTorchRLEnv` (``RewardScaling`` on the UAVs' rewards),
a shared-parameter ``MultiAgentMLP`` actor with ``MaskedCategorical`` on the action masks,
``ClipPPOLoss`` with GAE, and a ``ReplayBuffer`` of the batch for the PPO epochs. MAPPO's
critic is centralised (the global ``state`` beside each UAV's own observation); IPPO's reads
the UAV's observation only. The actor is decentralised in both.

``train(TorchRLConfig(...), out)`` writes a run folder:

``config.yml``   the resolved training config, the scenario (``ScenarioConfig.to_dict()``)
                 and the library versions;
``curve.csv``    one row per collected batch: frames, UAV-steps, wall time, mean reward per
                 UAV-step, finished training episodes and their mean coverage;
``actor.pt``     the actor's ``state_dict`` (read back with ``torch.load(weights_only=True)``).

:func:`load_run` rebuilds the actor as a :class:`~uavsb3.integrations.torchrl.TorchRLScheduler`
for :func:`uavsb3.evaluate`; :func:`write_report` measures a run beside EPG.

CLI: ``python -m uavsb3.integrations.torchrl_mappo train --out runs/mappo --frames 100000``
(``scripts/train_torchrl.py`` is the same), ``... report --run runs/mappo``.
"""

from __future__ import annotations

import argparse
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
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.integrations.torchrl import (
    GROUP,
    TorchRLScheduler,
    UAVTorchRLEnv,
    make_actor,
    make_critic,
)
from uavsb3.schedulers.epg import EPGScheduler

__all__ = ["ALGOS", "TorchRLConfig", "load_run", "main", "train", "write_report"]

ALGOS = ("mappo", "ippo")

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
    :param max_wall_s: stop after the first batch that ends past this many seconds of
        training (None: only ``frames`` stops it); the curve records what was done.
    :param torch_threads: ``torch.set_num_threads`` for the run. 1 by default: on a small
        shared CPU, torch's thread pool spinning against other processes made one actor
        forward pass 20-40 x slower than a single thread did (measured 2026-12-24 on the
        project's 2-core machine under load).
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

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"algo: expected one of {ALGOS}, got {self.algo!r}")
        if self.preset not in PRESETS:
            raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {self.preset!r}")
        for name in ("frames", "n_envs", "frames_per_batch", "epochs", "minibatch_size",
                     "num_cells", "depth", "torch_threads"):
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


def train(cfg: TorchRLConfig, out: str | Path, log: Any = print) -> Path:
    """Train one run and write its folder (see the module doc).

    :param cfg: the run.
    :param out: the run folder; must not hold a finished run (``actor.pt``) already.
    :param log: called with one line per batch (None: silent).
    :return: the run folder.
    """
    out = Path(out)
    if (out / "actor.pt").exists():
        raise ValueError(f"out: {out} already holds a run (actor.pt); pick another folder")
    out.mkdir(parents=True, exist_ok=True)
    scenario = cfg.scenario_config()
    atomic_write_yaml(out / "config.yml", {"torchrl": dataclasses.asdict(cfg),
                                           "scenario": scenario.to_dict(),
                                           "versions": _versions()})
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    device = torch.device(cfg.device)
    base = UAVTorchRLEnv(scenario, n_envs=cfg.n_envs, seed=cfg.seed)
    env = TransformedEnv(base, RewardScaling(loc=0.0, scale=cfg.reward_scale,
                                             in_keys=[(GROUP, "reward")]))
    actor = make_actor(scenario, env.full_action_spec, cfg.num_cells, cfg.depth).to(device)
    critic = make_critic(scenario, cfg.algo == "mappo", cfg.num_cells, cfg.depth).to(device)
    collector = Collector(env, actor, frames_per_batch=cfg.frames_per_batch,
                          total_frames=cfg.frames, device=device,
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

    rows: list[dict[str, Any]] = []
    frames, start = 0, time.perf_counter()
    for batch, data in enumerate(collector):
        frames += data.numel()
        # The rewards as the env paid them (before RewardScaling), for the curve.
        reward = float(data.get(("next", GROUP, "reward")).mean()) / cfg.reward_scale
        with torch.no_grad():
            loss.value_estimator(data, params=loss.critic_network_params,
                                 target_params=loss.target_critic_network_params)
        buffer.extend(data.reshape(-1))
        for _ in range(cfg.epochs):
            for _ in range(cfg.frames_per_batch // cfg.minibatch_size):
                parts = loss(buffer.sample())
                total = parts["loss_objective"] + parts["loss_critic"] + parts["loss_entropy"]
                optim.zero_grad()
                total.backward()
                torch.nn.utils.clip_grad_norm_(loss.parameters(), cfg.max_grad_norm)
                optim.step()
        collector.update_policy_weights_()
        finished, base.episode_metrics = base.episode_metrics, []
        row = {"batch": batch, "frames": frames, "uav_steps": frames * cfg.n_uavs,
               "wall_s": round(time.perf_counter() - start, 2),
               "reward_per_uav_step": round(reward, 5), "episodes": len(finished),
               "train_coverage": (round(float(np.mean([m["coverage_ratio"] for m in finished])),
                                        5) if finished else "")}
        rows.append(row)
        atomic_write_csv(out / "curve.csv", rows, CURVE_FIELDS)
        if log is not None:
            log(" ".join(f"{k}={v}" for k, v in row.items()))
        if cfg.max_wall_s is not None and row["wall_s"] >= cfg.max_wall_s:
            break
    collector.shutdown()
    buffer_bytes = io.BytesIO()
    torch.save(actor.state_dict(), buffer_bytes)
    atomic_write_bytes(out / "actor.pt", buffer_bytes.getvalue())
    return out


def load_run(run: str | Path, deterministic: bool = True) -> tuple[TorchRLScheduler,
                                                                   ScenarioConfig]:
    """The actor of a run folder as a :class:`TorchRLScheduler`, with the run's scenario.

    :param run: a folder written by :func:`train`.
    :param deterministic: the most likely valid action (True) or a sample.
    :raises ValueError: when the folder lacks ``config.yml`` or ``actor.pt``.
    """
    run = Path(run)
    for name in ("config.yml", "actor.pt"):
        if not (run / name).is_file():
            raise ValueError(f"run: {run} has no {name} (not a finished torchrl_mappo run)")
    saved = yaml.safe_load((run / "config.yml").read_text(encoding="utf-8"))
    cfg = TorchRLConfig(**saved["torchrl"])
    scenario = ScenarioConfig.from_dict(saved["scenario"])
    actor = make_actor(scenario, None, cfg.num_cells, cfg.depth)
    actor.load_state_dict(torch.load(run / "actor.pt", map_location="cpu", weights_only=True))
    return TorchRLScheduler(actor, scenario.n_uavs, deterministic=deterministic), scenario


REPORT_FIELDS = ("method", "algo", "preset", "n_uavs", "charge_kj", "frames", "uav_steps",
                 "train_wall_s", "seeds", "coverage_mean", "coverage_ci95_lo",
                 "coverage_ci95_hi", "residual_energy_mean", "ratio_to_epg")


def write_report(run: str | Path, out: str | Path, seeds: str | Sequence[int] = "9000-9007",
                 command: str = "") -> list[dict[str, Any]]:
    """Measure a run's actor (deterministic and sampled) beside EPG with :func:`evaluate` on
    the same seeds, and write ``<out>.md`` and ``<out>.csv``.

    :param run: the run folder; ``out``: the report's path without suffix.
    :param seeds: ``"9000-9007"`` or a list; one field each, the same for every method.
    :param command: the command line that produced the run and the report (for the page).
    :return: the rows written to the CSV.
    """
    run, out = Path(run), Path(out)
    seed_list = parse_seeds(seeds)
    saved = yaml.safe_load((run / "config.yml").read_text(encoding="utf-8"))
    cfg = TorchRLConfig(**saved["torchrl"])
    curve = _read_curve(run / "curve.csv")
    methods: list[tuple[str, Any, ScenarioConfig]] = []
    for deterministic in (True, False):
        sched, scenario = load_run(run, deterministic=deterministic)
        methods.append((f"{cfg.algo} ({'argmax' if deterministic else 'sampled'})", sched,
                        scenario))
    methods.append(("EPG", EPGScheduler(), scenario))
    results = {name: evaluate(s, sc, seed_list) for name, s, sc in methods}
    epg_mean = float(results["EPG"].values("coverage_ratio").mean())
    rows = []
    last = curve[-1]
    for name, res in results.items():
        mean, lo, hi = mean_ci(res.values("coverage_ratio"))
        learned = name != "EPG"
        rows.append({
            "method": name, "algo": cfg.algo if learned else "", "preset": cfg.preset,
            "n_uavs": cfg.n_uavs, "charge_kj": cfg.charge_kj,
            "frames": last["frames"] if learned else "",
            "uav_steps": last["uav_steps"] if learned else "",
            "train_wall_s": last["wall_s"] if learned else "",
            "seeds": f"{seed_list[0]}-{seed_list[-1]}", "coverage_mean": round(mean, 4),
            "coverage_ci95_lo": round(lo, 4), "coverage_ci95_hi": round(hi, 4),
            "residual_energy_mean": round(float(
                res.values("residual_energy_ratio").mean()), 4),
            "ratio_to_epg": round(mean / epg_mean, 3) if epg_mean > 0 else ""})
    atomic_write_csv(out.with_suffix(".csv"), rows, REPORT_FIELDS)
    atomic_write_text(out.with_suffix(".md"), _report_md(cfg, curve, rows, command))
    return rows


def _read_curve(path: Path) -> list[dict[str, Any]]:
    lines = path.read_text(encoding="utf-8").strip().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, line.split(","))) for line in lines[1:]]


def _rising(cfg: TorchRLConfig, curve: list[dict[str, Any]]) -> str:
    """Whether the run was still improving when it stopped, in plain words.

    Every field is reset together, so a batch's mean reward depends on where in the episode
    its slots lie (full batteries early, flat ones late). The last episode's batches are
    therefore compared with the batches at the same slots one episode earlier; the training
    coverage of each round of finished episodes is listed beside."""
    steps = cfg.frames_per_batch // cfg.n_envs
    reward = [float(r["reward_per_uav_step"]) for r in curve]
    rounds = [f"{float(r['train_coverage']):.4f}" for r in curve if r["train_coverage"] != ""]
    cover = (f"training coverage per round of finished episodes: {', '.join(rounds)}"
             if rounds else "no training episode finished")
    if cfg.horizon % steps or len(reward) <= cfg.horizon // steps:
        return (f"{cover}; fewer batches than one episode and a half, so no slot-matched "
                f"comparison of the reward: not shown to be rising or flat")
    period = cfg.horizon // steps
    n = (len(reward) - 1) % period + 1  # the batches of the last (maybe partial) episode
    last, before = reward[-n:], reward[-n - period:-period]
    verdict = "still rising" if np.mean(last) > np.mean(before) else "not rising"
    return (f"mean reward per UAV-step over slots 0-{n * steps} of the last episode "
            f"{np.mean(last):.4f} vs the same slots one episode earlier "
            f"{np.mean(before):.4f}: {verdict}; {cover}")


def _report_md(cfg: TorchRLConfig, curve: list[dict[str, Any]], rows: list[dict[str, Any]],
               command: str) -> str:
    lines = [
        f"# TorchRL {cfg.algo.upper()} on {cfg.preset}, U = {cfg.n_uavs}, k = {cfg.charge_kj}",
        "",
        "Written by `uavsb3.integrations.torchrl_mappo.write_report`; every number below comes "
        "from the run's `curve.csv` and from `uavsb3.evaluate` on the seeds named (one field "
        "each, the same fields for every method).",
        "",
    ]
    if command:
        lines += ["Command:", "", "```", command, "```", ""]
    lines += [
        f"Budget: {curve[-1]['frames']} frames = {curve[-1]['uav_steps']} UAV-steps in "
        f"{curve[-1]['wall_s']} s of training ({len(curve)} PPO batches of "
        f"{cfg.frames_per_batch} frames, {cfg.n_envs} fields, {cfg.epochs} epochs), "
        f"{cfg.torch_threads} torch thread(s): "
        f"{float(curve[-1]['uav_steps']) / float(curve[-1]['wall_s']):,.0f} UAV-steps per "
        f"second of training, collection and PPO updates together; report written on "
        f"{platform.machine()}, "
        f"Python {platform.python_version()}, torch {torch.__version__}. The wall time "
        f"depends on what else the machine runs.",
        "",
        f"Curve: {_rising(cfg, curve)}.",
        "",
        "| method | coverage (95 % t interval) | residual energy | × EPG |",
        "|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['method']} | {r['coverage_mean']:.4f} [{r['coverage_ci95_lo']:.4f}, "
                     f"{r['coverage_ci95_hi']:.4f}] | {r['residual_energy_mean']:.4f} | "
                     f"{r['ratio_to_epg']} |")
    lines += ["", "Training curve (`curve.csv` of the run; reward as the env paid it, before "
              "`RewardScaling`; coverage of the training episodes that ended in the batch, "
              "sampled actions):", "",
              "| batch | frames | UAV-steps | wall s | reward / UAV-step | train coverage |",
              "|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r['batch']} | {r['frames']} | {r['uav_steps']} | {r['wall_s']} | "
              f"{r['reward_per_uav_step']} | {r['train_coverage'] or '–'} |" for r in curve]
    lines += ["", "Config: " + ", ".join(f"{k}={v}" for k, v in dataclasses.asdict(cfg).items()),
              ""]
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="uavsb3.integrations.torchrl_mappo",
                                description="MAPPO / IPPO with TorchRL on the UAV swarm")
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train", help="train one run into --out")
    t.add_argument("--out", required=True)
    for f in dataclasses.fields(TorchRLConfig):
        if f.name == "scenario":
            continue
        default = f.default
        kind = float if f.name == "max_wall_s" else type(default)
        t.add_argument(f"--{f.name.replace('_', '-')}", type=kind, default=default)
    r = sub.add_parser("report", help="measure a run beside EPG; write --out .md and .csv")
    r.add_argument("--run", required=True)
    r.add_argument("--out", default="results/torchrl_mappo")
    r.add_argument("--seeds", default="9000-9007")
    r.add_argument("--command", default="", help="the command line to print on the page")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``train`` or ``report`` (see the module doc)."""
    args = _parser().parse_args(argv)
    if args.cmd == "train":
        kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(TorchRLConfig)
              if f.name != "scenario"}
        train(TorchRLConfig(**kw), args.out)
    else:
        rows = write_report(args.run, args.out, args.seeds, args.command)
        for row in rows:
            print(row["method"], row["coverage_mean"], row["ratio_to_epg"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

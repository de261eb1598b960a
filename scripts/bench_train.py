#!/usr/bin/env python
"""Training throughput of A2CLSTM and RecurrentPPO (+ dual policy) on this CPU.

Times the two halves of ``learn`` separately (by wrapping ``collect_rollouts`` and ``train``
on the model instance), reports UAV-steps/s of each, projects the wall time of the paper's
protocol (U = 12, 100 episodes x 1000 slots = 1.2M UAV-steps) and profiles A2CLSTM with
cProfile. Writes Markdown (with the command line and machine info) to ``--out``.

    python scripts/bench_train.py --out results/bench_train.md
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import platform
import pstats
import sys
import time
from pathlib import Path

import torch as th

from uavsb3.config import ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.io import atomic_write_text
from uavsb3.training import build_model, load_hyperparams

PAPER_UAV_STEPS = 100 * 1000 * 12


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def timed_learn(algo: str, n_envs: int, timesteps: int, threads: int, seed: int,
                overrides: dict) -> dict:
    """Build ``algo`` from its package hyperparameters and time one ``learn``."""
    th.set_num_threads(threads)
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    hp = load_hyperparams(algo, "paper-uniform")
    hp.update(overrides)
    venv = make_vec_env(config, n_envs=n_envs, seed=seed)
    model = build_model(algo, venv, hp, seed=seed)
    clock = {"collect": 0.0, "train": 0.0}

    def wrap(name: str, key: str) -> None:
        inner = getattr(model, name)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                clock[key] += time.perf_counter() - t0

        setattr(model, name, timed)

    wrap("collect_rollouts", "collect")
    wrap("train", "train")
    t0 = time.perf_counter()
    model.learn(timesteps)
    wall = time.perf_counter() - t0
    n = model.num_timesteps
    return {"algo": algo, "n_envs": n_envs, "num_envs": venv.num_envs, "threads": threads,
            "timesteps": n, "wall": wall, "collect": clock["collect"], "train": clock["train"],
            "collect_rate": n / clock["collect"], "train_rate": n / max(clock["train"], 1e-9),
            "overall_rate": n / wall, "projected_min": PAPER_UAV_STEPS / (n / wall) / 60}


def profile_a2c(n_envs: int, timesteps: int, threads: int, top: int) -> str:
    th.set_num_threads(threads)
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    hp = load_hyperparams("a2c_lstm", "paper-uniform")
    hp["learning_starts"] = 0
    model = build_model("a2c_lstm", make_vec_env(config, n_envs=n_envs, seed=0), hp, seed=0)
    prof = cProfile.Profile()
    prof.enable()
    model.learn(timesteps)
    prof.disable()
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out)
    total = sum(v[2] for v in stats.stats.values())  # type: ignore[attr-defined]
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]  # type: ignore[attr-defined]
    lines = ["| tottime (s) | share | calls | function |", "|---:|---:|---:|---|"]
    for (file, line, func), (_, ncalls, tottime, _cum, _) in rows:
        where = f"{Path(file).name}:{line}({func})" if file != "~" else func
        lines.append(f"| {tottime:.2f} | {100 * tottime / total:.0f}% | {ncalls} | "
                     f"`{where}` |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("results/bench_train.md"))
    p.add_argument("--n-envs", type=int, default=4)
    p.add_argument("--a2c-timesteps", type=int, default=48_000)
    p.add_argument("--ppo-rollouts", type=int, default=2,
                   help="RecurrentPPO rollouts to time (each n_steps x num_envs UAV-steps)")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                   help="torch thread counts to compare")
    p.add_argument("--profile-timesteps", type=int, default=24_000)
    p.add_argument("--top", type=int, default=15)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    if args.n_envs < 1 or args.a2c_timesteps < 1 or args.ppo_rollouts < 1:
        p.error("--n-envs, --a2c-timesteps and --ppo-rollouts must be >= 1")

    load_before = os.getloadavg()
    rows = []
    ppo_hp = load_hyperparams("recurrent_ppo", "paper-uniform")
    ppo_steps = args.ppo_rollouts * ppo_hp["n_steps"] * args.n_envs * 12
    for threads in args.threads:
        rows.append(timed_learn("a2c_lstm", args.n_envs, args.a2c_timesteps, threads,
                                args.seed, {"learning_starts": 0}))
        rows.append(timed_learn("recurrent_ppo", args.n_envs, ppo_steps, threads, args.seed,
                                {}))
    profile = profile_a2c(args.n_envs, args.profile_timesteps, min(args.threads), args.top)
    load_after = os.getloadavg()

    hp = load_hyperparams("a2c_lstm", "paper-uniform")
    md = [
        "# Training throughput (written by `scripts/bench_train.py`)",
        "",
        f"Command: `python scripts/bench_train.py {' '.join(argv or sys.argv[1:])}`".rstrip(),
        "",
        f"Machine: {cpu_name()}, {os.cpu_count()} logical CPUs, {platform.platform()}, "
        f"Python {platform.python_version()}, torch {th.__version__}. Load average "
        f"(1/5/15 min) before: {load_before[0]:.2f}/{load_before[1]:.2f}/{load_before[2]:.2f}, "
        f"after: {load_after[0]:.2f}/{load_after[1]:.2f}/{load_after[2]:.2f} (a load above "
        f"the core count means other processes shared the CPU and the rates are lower bounds).",
        "",
        f"Scenario: `paper-uniform`, U = 12, k = 1 kJ, n_envs = {args.n_envs} "
        f"({args.n_envs * 12} UAV sub-envs). Hyperparameters: the package files "
        f"(`uavsb3/hyperparams/*.yml`); A2CLSTM with `learning_starts=0` so that every "
        f"collected chunk is followed by its updates (train_freq = {hp['train_freq']} slots, "
        f"gradient_steps = {hp['gradient_steps']} = replay ratio 1, "
        f"B = {hp['batch_size']}, P = {hp['segment_length']}, P' = {hp['burn_in']}).",
        "",
        "UAV-steps/s: collection = timesteps / time in `collect_rollouts`; updates = "
        "timesteps / time in `train` (the rate at which the update side consumes collected "
        "UAV-steps); overall = timesteps / wall time of `learn`. Projection: the paper's "
        f"protocol, {PAPER_UAV_STEPS:,} UAV-steps, at the overall rate.",
        "",
        "| algorithm | torch threads | timesteps | collection UAV-steps/s | "
        "update UAV-steps/s | overall UAV-steps/s | paper protocol (projected) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        md.append(f"| {r['algo']} | {r['threads']} | {r['timesteps']:,} | "
                  f"{r['collect_rate']:,.0f} | {r['train_rate']:,.0f} | "
                  f"{r['overall_rate']:,.0f} | {r['projected_min']:.1f} min |")
    md += [
        "",
        f"## Where A2CLSTM's time goes (cProfile, {args.profile_timesteps:,} timesteps, "
        f"{min(args.threads)} torch thread(s), top {args.top} by own time)",
        "",
        profile,
        "",
    ]
    atomic_write_text(args.out, "\n".join(md))
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Environment throughput, measured side by side in one run.

UAV-steps per second (one UAV acting for one slot = one UAV-step) with uniformly random actions,
for the raw PettingZoo env (``n_envs`` ParallelEnv copies stepped in a Python loop), the SuperSuit
VecEnv (``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1``), the native VecEnv, and the
bare batched core (``UAVSim.step`` + ``observe``, what the native VecEnv adds its SB3 plumbing
to). Everything runs in this one process, i.e. on one core.

A second table times a masked learner's step: the native VecEnv's step plus reading the masks
of the new observation with ``venv.action_masks()`` (what the recurrent algorithms call),
served from the one mask computation the step made for its infos, beside the same step plus a
second ``UAVSim.action_masks()`` computation (what the VecEnv did before it cached the masks).

    uavsb3 bench env --out results/bench_env.md

``python scripts/bench_env.py`` runs the same command from a checkout.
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

import numpy as np

from uavsb3.core import UAVSim
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text
from uavsb3.envs.parallel import parallel_env
from uavsb3.envs.vec_env import make_vec_env

__all__ = ["main"]


def _timed(step_once, budget_s: float, steps_per_call: int) -> float:
    """UAV-steps/s of ``step_once`` run repeatedly for about ``budget_s`` seconds."""
    step_once()  # warm-up (first reset, caches)
    calls, start = 0, time.perf_counter()
    while True:
        step_once()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= budget_s and calls >= 3:
            return calls * steps_per_call / elapsed


def bench_pettingzoo(cfg: ScenarioConfig, n_envs: int, budget: float, rng) -> float:
    envs = [parallel_env(cfg) for _ in range(n_envs)]
    for i, env in enumerate(envs):
        env.reset(seed=i)
    agents = envs[0].possible_agents

    def once():
        for env in envs:
            acts = rng.integers(0, 11, size=len(agents))
            env.step(dict(zip(agents, acts.tolist())))
            if not env.agents:
                env.reset()

    return _timed(once, budget, n_envs * cfg.n_uavs)


def bench_vec(cfg: ScenarioConfig, n_envs: int, backend: str, budget: float, rng) -> float:
    venv = make_vec_env(cfg, n_envs, backend=backend, seed=0)
    venv.reset()
    n = venv.num_envs

    def once():
        venv.step_async(rng.integers(0, 11, size=n))
        venv.step_wait()

    return _timed(once, budget, n)


def bench_masked_step(cfg: ScenarioConfig, n_envs: int, budget: float, rng,
                      recompute: bool) -> float:
    """Native VecEnv step + the masks of the new observation: from the step's one computation
    (``venv.action_masks()``), or, with ``recompute``, from a second one (the former path)."""
    venv = make_vec_env(cfg, n_envs, backend="native", seed=0)
    venv.reset()
    n = venv.num_envs

    def once():
        venv.step_async(rng.integers(0, 11, size=n))
        venv.step_wait()
        if recompute:
            venv.sim.action_masks().reshape(n, -1)
        else:
            venv.action_masks()

    return _timed(once, budget, n)


def bench_core(cfg: ScenarioConfig, n_envs: int, budget: float, rng) -> float:
    sim = UAVSim(cfg, n_envs)
    sim.reset(seeds=list(range(n_envs)))

    def once():
        sim.step(rng.integers(0, 11, size=(n_envs, cfg.n_uavs)))
        sim.observe()
        if sim.needs_reset.any():
            sim.reset(np.flatnonzero(sim.needs_reset))

    return _timed(once, budget, n_envs * cfg.n_uavs)


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), measure, write ``--out``; the exit code."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--uavs", type=int, nargs="+", default=[12, 40])
    p.add_argument("--n-envs", type=int, nargs="+", default=[1, 16, 64])
    p.add_argument("--native-extra", type=int, nargs="*", default=[256],
                   help="extra batch sizes for the native backend and core only")
    p.add_argument("--seconds", type=float, default=1.5, help="time budget per measurement")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--out", type=Path, default=Path("results/bench_env.md"))
    p.add_argument("--profile-uavs", type=int, default=40)
    p.add_argument("--profile-envs", type=int, default=64)
    args = p.parse_args(argv)
    if args.seconds <= 0:
        p.error("--seconds must be > 0")
    rng = np.random.default_rng(0)
    rows = []
    for U in args.uavs:
        cfg = ScenarioConfig.preset(args.preset, n_uavs=U)
        for E in sorted(set(args.n_envs) | set(args.native_extra)):
            full = E in args.n_envs
            pz = bench_pettingzoo(cfg, E, args.seconds, rng) if full else float("nan")
            ss = bench_vec(cfg, E, "supersuit", args.seconds, rng) if full else float("nan")
            nat = bench_vec(cfg, E, "native", args.seconds, rng)
            core = bench_core(cfg, E, args.seconds, rng)
            rows.append((U, E, pz, ss, nat, core))
            print(f"U={U:3d} n_envs={E:4d}  pettingzoo={pz:12,.0f}  supersuit={ss:12,.0f}  "
                  f"native={nat:12,.0f}  core={core:12,.0f}  native/supersuit={nat / ss:6.1f}x",
                  flush=True)
    mask_rows = []
    for U in args.uavs:
        cfg = ScenarioConfig.preset(args.preset, n_uavs=U)
        for E in args.n_envs:
            once = bench_masked_step(cfg, E, args.seconds, rng, recompute=False)
            twice = bench_masked_step(cfg, E, args.seconds, rng, recompute=True)
            mask_rows.append((U, E, once, twice))
            print(f"U={U:3d} n_envs={E:4d}  step+masks (one computation)={once:12,.0f}  "
                  f"(two computations)={twice:12,.0f}  ratio={once / twice:5.2f}x", flush=True)
    command = " ".join(sys.argv[1:] if argv is None else argv)
    text = (_report(rows, args, command) + _mask_report(mask_rows)
            + _profile(args.profile_uavs, args.profile_envs, args.preset))
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0


def _profile(U: int, E: int, preset: str, slots: int = 200) -> str:
    """Where the native VecEnv's time goes: cProfile over ``slots`` steps, top functions."""
    venv = make_vec_env(ScenarioConfig.preset(preset, n_uavs=U), E, seed=0)
    venv.reset()
    actions = np.random.default_rng(1).integers(0, 11, size=(slots, venv.num_envs))
    prof = cProfile.Profile()
    prof.enable()
    for a in actions:
        venv.step_async(a)
        venv.step_wait()
    prof.disable()
    stats = pstats.Stats(prof, stream=io.StringIO())
    total = sum(v[2] for v in stats.stats.values())  # own time of every function
    rows = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])[:10]
    lines = ["", f"## Where the native VecEnv's time goes (cProfile, U = {U}, n_envs = {E}, "
             f"{slots} slots, top 10 by own time)", "",
             "| own time per slot (ms) | share | function |", "|---:|---:|---|"]
    for (file, line, name), (_, _, tottime, _, _) in rows:
        where = f"{Path(file).name}:{line}({name})" if line else name
        lines.append(f"| {1e3 * tottime / slots:.3f} | {tottime / total:.0%} | `{where}` |")
    return "\n".join(lines) + "\n"


def _mask_report(rows) -> str:
    lines = ["", "## A masked learner's step (UAV-steps per second)", "",
             "Native VecEnv step plus the masks of the new observation, read with "
             "`venv.action_masks()` (what the recurrent algorithms call each step): from the "
             "one `UAVSim.action_masks()` computation the step shares with its infos, beside "
             "the same step plus a second computation (the VecEnv before the masks were "
             "cached). Both measured in this run, one right after the other.", "",
             "| U | n_envs | one mask computation per step | two (before) | ratio |",
             "|---:|---:|---:|---:|---:|"]
    for U, E, once, twice in rows:
        lines.append(f"| {U} | {E} | {_fmt(once)} | {_fmt(twice)} | {once / twice:.2f}× |")
    return "\n".join(lines) + "\n"


def _fmt(x: float) -> str:
    return "–" if np.isnan(x) else f"{x:,.0f}"


def _report(rows, args, command: str) -> str:
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    best = max(rows, key=lambda r: r[4])
    lines = [
        "# Environment throughput (UAV-steps per second)",
        "",
        f"Produced by `python scripts/bench_env.py {command}`".rstrip() + "; "
        "random actions, one process (one core), every backend measured in the same run.",
        "",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"Python {platform.python_version()}, numpy {np.__version__}; "
        f"load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} "
        "(other jobs on the machine slow every column alike, not the ratios).",
        "",
        "| U | n_envs | PettingZoo loop | SuperSuit VecEnv | native VecEnv | core only "
        "| native / SuperSuit |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for U, E, pz, ss, nat, core in rows:
        ratio = "–" if np.isnan(ss) else f"{nat / ss:.1f}×"
        lines.append(f"| {U} | {E} | {_fmt(pz)} | {_fmt(ss)} | {_fmt(nat)} | {_fmt(core)} "
                     f"| {ratio} |")
    lines += [
        "",
        f"Best native VecEnv rate: {best[4]:,.0f} UAV-steps/s at U = {best[0]}, "
        f"n_envs = {best[1]}.",
        "",
        "Columns: *PettingZoo loop* steps `n_envs` `ParallelEnv` copies with action dicts; "
        "*SuperSuit VecEnv* is `make_vec_env(..., backend=\"supersuit\")`; *native VecEnv* is "
        "`make_vec_env(..., backend=\"native\")` (infos built lazily, on first read); "
        "*core only* is `UAVSim.step` + `UAVSim.observe`.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())

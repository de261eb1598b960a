"""Training throughput of A2CLSTM on this CPU: the paper's settings (before) and the recipe's
fast settings (after) side by side, and the ratio each lever gives on the way.

Every row builds A2CLSTM through ``uavsb3.training.run.build_model`` from an entry of
``uavsb3/hyperparams/a2c_lstm.yml`` -- ``paper`` (B = 8, n_envs = 4: 48 UAV sub-envs, the
full-size dual policy) for *before*, ``default`` (the recipe) for *after* -- plus the levers of
that row, and times one ``learn`` on ``paper-uniform``, U = 12, k = 1 with ``learning_starts =
0`` (every collected chunk is followed by its updates, at the entry's replay ratio), wrapping
``collect_rollouts`` and ``train`` to split the time. UAV-steps/s: collection = timesteps /
time in ``collect_rollouts``; updates = timesteps / time in ``train``; overall = timesteps /
wall time of ``learn``. The ladder rows change one lever at a time, from *before* to *after*;
the ratio column is each row's overall rate over the previous row's. Optionally profiles the
*after* settings with cProfile. Writes Markdown (with the command line, the machine and its
load) to ``--out``.

    uavsb3 bench train --out results/bench_train.md

``python scripts/bench_train.py`` runs the same command from a checkout.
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
from typing import Any

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.training.run import apply_sets, build_model, load_hyperparams

__all__ = ["main"]

PAPER_UAV_STEPS = 100 * 1000 * 12


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def merged(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    out = {**base, **{k: v for k, v in overrides.items() if k != "policy_kwargs"}}
    if "policy_kwargs" in overrides:
        out["policy_kwargs"] = {**base.get("policy_kwargs", {}), **overrides["policy_kwargs"]}
    return out


def _flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def build(hp: dict[str, Any], seed: int) -> Any:
    """A2CLSTM on ``paper-uniform`` (U = 12, k = 1) from a hyperparameter entry; an entry's
    ``scenario`` mapping changes the scenario (as ``uavsb3.training.run.train`` does), its
    ``warm_start`` mapping is not used (only RL is timed)."""
    hp = {k: v for k, v in hp.items() if k != "warm_start"}
    scenario = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0).to_dict()
    recipe_scenario = hp.pop("scenario", None) or {}
    apply_sets(hp, scenario, {f"scenario.{k}": v for k, v in _flatten(recipe_scenario).items()})
    venv = make_vec_env(ScenarioConfig.from_dict(scenario), n_envs=int(hp["n_envs"]), seed=seed)
    return build_model("a2c_lstm", venv, {**hp, "learning_starts": 0}, seed=seed)


def timed_learn(hp: dict[str, Any], threads: int, timesteps: int, seed: int) -> dict[str, Any]:
    """Build A2CLSTM from ``hp``, fill its replay until segments can be drawn (untimed), then
    time one ``learn`` of at least ``timesteps`` (the steady state: every chunk trains)."""
    th.set_num_threads(threads)
    model = build(hp, seed)
    chunk = model.train_freq * model.n_envs
    model.learn(-(-model.segment_length // model.train_freq) * chunk)
    updates0 = model._n_updates
    clock = {"collect_rollouts": 0.0, "train": 0.0}

    def wrap(name: str) -> None:
        inner = getattr(model, name)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                clock[name] += time.perf_counter() - t0

        setattr(model, name, timed)

    wrap("collect_rollouts")
    wrap("train")
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    start = model.num_timesteps
    model.learn(timesteps, reset_num_timesteps=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = model.num_timesteps - start
    trained = ((model._n_updates - updates0) * model.batch_size
               * (model.segment_length - model.burn_in))
    return {"num_envs": model.n_envs, "threads": threads, "timesteps": n, "wall": wall,
            "collect_rate": n / clock["collect_rollouts"],
            "train_rate": n / max(clock["train"], 1e-9), "overall_rate": n / wall,
            "cpu_rate": n / cpu, "cpu_share": cpu / wall,
            "replay_ratio": trained / n, "load": (load0 + os.getloadavg()[0]) / 2}


def profile(hp: dict[str, Any], threads: int, timesteps: int, top: int) -> str:
    th.set_num_threads(threads)
    model = build(hp, 0)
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


def ladder(paper: dict[str, Any], default: dict[str, Any], threads_after: int
           ) -> list[tuple[str, dict[str, Any], int]]:
    """Rows from *before* (``paper``) to *after* (``default``), one lever at a time:
    ``(label, hyperparameters, torch threads)``."""
    speed_keys = ("n_envs", "batch_size", "segment_length", "burn_in", "train_freq",
                  "gradient_steps")
    rows = [("before: `paper` entry", paper, 1)]
    hp = dict(paper)
    hp = merged(hp, {"n_envs": default["n_envs"]})
    rows.append((f"+ n_envs {paper['n_envs']} -> {default['n_envs']} "
                 f"({12 * default['n_envs']} UAV sub-envs)", hp, 1))
    seg = {k: default[k] for k in speed_keys if k != "n_envs" and default[k] != paper[k]}
    if seg:
        hp = merged(hp, seg)
        rows.append(("+ segments " + ", ".join(f"{k} {paper[k]} -> {v}" for k, v in seg.items()),
                     hp, 1))
    pk = {k: v for k, v in default.get("policy_kwargs", {}).items()
          if paper.get("policy_kwargs", {}).get(k) != v}
    if pk:
        hp = merged(hp, {"policy_kwargs": pk})
        rows.append(("+ policy " + ", ".join(f"{k}={v}" for k, v in pk.items()), hp, 1))
    rest = {k: v for k, v in default.items() if k != "policy_kwargs" and hp.get(k) != v}
    if rest:
        hp = merged(hp, rest)
        rows.append(("+ " + ", ".join(f"{k}={v}" for k, v in rest.items()), hp, 1))
    if threads_after != 1:
        rows.append((f"+ torch threads 1 -> {threads_after}", hp, threads_after))
    label, last, threads = rows[-1]
    if last == default and threads == threads_after:  # the ladder ends at the recipe
        rows[-1] = (f"after: `default` entry ({label.lstrip('+ ')})", default, threads)
    else:
        rows.append(("after: `default` entry", default, threads_after))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), measure, write ``--out``; the exit code."""
    given = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("results/bench_train.md"))
    p.add_argument("--timesteps", type=int, default=96_000,
                   help="UAV-steps per timed learn (rounded up to whole collection chunks)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads of the *after* row (the before rows use 1)")
    p.add_argument("--profile-timesteps", type=int, default=0,
                   help="cProfile the after settings for this many UAV-steps (0: no profile)")
    p.add_argument("--top", type=int, default=15)
    p.add_argument("--recipe", type=Path, action="append", default=[],
                   help="also time the `default` entry of this hyperparameter file (e.g. "
                        "uavsb3/hyperparams/a2c_lstm_recipe.yml, with its scenario changes); "
                        "may be repeated")
    p.add_argument("--repeats", type=int, default=3,
                   help="timed runs per row (interleaved); the table shows the fastest run "
                        "(the least disturbed by other processes) and the median")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    if (args.timesteps < 1 or args.threads < 1 or args.repeats < 1
            or args.profile_timesteps < 0):
        p.error("--timesteps, --threads and --repeats must be >= 1, --profile-timesteps >= 0")

    paper = load_hyperparams("a2c_lstm", "paper")
    default = load_hyperparams("a2c_lstm", "default")
    load_before = os.getloadavg()
    results = []
    rows = ladder(paper, default, args.threads)
    for path in args.recipe:
        rows.append((f"`{path}` (`default` entry)",
                     load_hyperparams("a2c_lstm", "default", path=path), args.threads))
    runs: list[list[dict[str, Any]]] = [[] for _ in rows]
    for rep in range(args.repeats):  # interleaved, so a burst of load hits every row alike
        for i, (label, hp, threads) in enumerate(rows):
            r = timed_learn(hp, threads, args.timesteps, args.seed)
            runs[i].append(r)
            print(f"[{rep + 1}/{args.repeats}] {label}: {r['overall_rate']:,.0f} UAV-steps/s "
                  f"overall (collect {r['collect_rate']:,.0f}, update {r['train_rate']:,.0f}; "
                  f"{r['cpu_rate']:,.0f} per CPU-second; load {r['load']:.2f})", flush=True)
    for (label, _, _), reps in zip(rows, runs, strict=True):
        best = dict(max(reps, key=lambda r: r["overall_rate"]))
        best["label"] = label
        best["median_rate"] = float(np.median([r["overall_rate"] for r in reps]))
        best["best_cpu_rate"] = max(r["cpu_rate"] for r in reps)
        results.append(best)
    prof = (profile(default, args.threads, args.profile_timesteps, args.top)
            if args.profile_timesteps else None)
    load_after = os.getloadavg()

    n_ladder = len(rows) - len(args.recipe)
    before, after = results[0], results[n_ladder - 1]
    md = [
        "# Training throughput of A2CLSTM (written by `scripts/bench_train.py`)",
        "",
        f"Command: `python scripts/bench_train.py {' '.join(given)}`".rstrip(),
        "",
        f"Machine: {cpu_name()}, {os.cpu_count()} logical CPUs, {platform.platform()}, "
        f"Python {platform.python_version()}, torch {th.__version__}. Load average "
        f"(1/5/15 min) before: {load_before[0]:.2f}/{load_before[1]:.2f}/{load_before[2]:.2f}, "
        f"after: {load_after[0]:.2f}/{load_after[1]:.2f}/{load_after[2]:.2f}; the `load` "
        f"column is the 1-minute load average around each row (this process counts 1; above "
        f"{os.cpu_count()} other processes shared the cores and that row's rates are lower "
        f"bounds).",
        "",
        "Scenario: `paper-uniform`, U = 12, k = 1 kJ, masks on (the env offers them). Every "
        "row builds A2CLSTM from `uavsb3/hyperparams/a2c_lstm.yml` -- entry `paper` (before: "
        "the paper's B = 8, 4 fields, the package's full-size dual policy) or `default` "
        "(after: the recipe) -- with `learning_starts = 0`, fills the replay until segments "
        "exist (untimed), then times `learn` of "
        f"{args.timesteps:,} UAV-steps: collection + updates at the entry's replay ratio "
        "(trained steps per collected UAV-step, measured). The rows between change one lever "
        "at a time. Each row ran "
        f"{args.repeats} times, interleaved with the others; the table shows the fastest run "
        "(the one least disturbed by the other processes on the machine) and the median. "
        "*Per CPU-second* is timesteps / CPU time of this process: the rate with a core to "
        "itself (one torch thread), less sensitive to the load than the wall-clock rates.",
        "",
        f"**Before: {before['overall_rate']:,.0f} UAV-steps/s overall; after: "
        f"{after['overall_rate']:,.0f} UAV-steps/s overall "
        f"({after['overall_rate'] / before['overall_rate']:.1f}x).** The paper's protocol "
        f"({PAPER_UAV_STEPS:,} UAV-steps) projects to "
        f"{PAPER_UAV_STEPS / before['overall_rate'] / 60:.1f} min before and "
        f"{PAPER_UAV_STEPS / after['overall_rate'] / 60:.1f} min after.",
        *[f"`{path}` (its `default` entry, scenario changes included): "
          f"{r['overall_rate']:,.0f} UAV-steps/s overall, {r['best_cpu_rate']:,.0f} per "
          f"CPU-second." for path, r in zip(args.recipe, results[n_ladder:], strict=True)],
        "",
        "| settings | sub-envs | B x P (P') | policy (F, H, convs) | replay ratio | "
        "collection UAV-steps/s | update UAV-steps/s | overall UAV-steps/s (best) | "
        "overall (median) | per CPU-second (best) | ratio to previous row | load |",
        "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    prev = None
    for r, (_, hp, _) in zip(results, rows, strict=True):
        ratio = "" if prev is None else f"{r['overall_rate'] / prev['overall_rate']:.2f}x"
        pk = hp.get("policy_kwargs", {})
        net = (f"{pk.get('branch_features_dim', 64)}, {pk.get('lstm_hidden_size', 64)}, "
               f"{tuple(pk.get('conv_channels', (16, 32)))}"
               + "".join(f", {k}={v}" for k, v in
                         pk.get("features_extractor_kwargs", {}).items()))
        md.append(f"| {r['label']} | {r['num_envs']} | {hp['batch_size']} x "
                  f"{hp['segment_length']} ({hp['burn_in']}) | {net} | "
                  f"{r['replay_ratio']:.2f} | {r['collect_rate']:,.0f} | "
                  f"{r['train_rate']:,.0f} | {r['overall_rate']:,.0f} | "
                  f"{r['median_rate']:,.0f} | {r['best_cpu_rate']:,.0f} | {ratio} | "
                  f"{r['load']:.2f} |")
        prev = r
    md.append("")
    if prof is not None:
        md += [f"## Where the after settings' time goes (cProfile, "
               f"{args.profile_timesteps:,} timesteps, top {args.top} by own time)", "",
               prof, ""]
    atomic_write_text(args.out, "\n".join(md))
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())

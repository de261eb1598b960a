"""Measure imitation run folders (``scripts/imitate.py``) beside EPG and greedy, on the same
evaluation seeds: ``results/imitation.csv`` + ``results/imitation.md``.

Each clone acts by sampling from its masked distribution (:class:`PolicyScheduler`, generator
seeded from the evaluation seeds, so a rerun gives the same numbers). The seeds must be ones no
DAgger round trained on (those are ``seed * 100_000 + 1_000 k + e``) nor monitored on.

Example::

    uavsb3 table imitation --runs runs/imitate/mlp-uniform runs/imitate/cnn-uniform \\
        --seeds 9000-9019 --out results/imitation

``python scripts/imitation_table.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.policy import PolicyScheduler

__all__ = ["main"]


def _row(name: str, kind: str, preset: str, result: Any, extra: dict[str, Any]) -> dict[str, Any]:
    mean, lo, hi = mean_ci(result.values("coverage_ratio"))
    shares = {k: round(float(result.values(k).mean()), 4)
              for k in ("share_serve", "share_charge", "share_fly", "share_rest")}
    return {"name": name, "kind": kind, "preset": preset, "coverage": round(mean, 4),
            "ci_low": round(lo, 4), "ci_high": round(hi, 4), **shares, **extra}


def measure_run(spec: str, seeds: list[int]) -> dict[str, Any]:
    """``RUN`` or ``RUN:FILE`` (a model file in the run folder other than model.zip)."""
    folder, _, model_file = str(spec).partition(":")
    run, model_file = Path(folder), model_file or "model.zip"
    record = yaml.safe_load((run / "config.yml").read_text())
    ws = yaml.safe_load((run / "warm_start.yml").read_text())
    config = ScenarioConfig.from_dict(record["scenario"])
    policy = algo_class(record["algo"]).load(run / model_file, device="cpu").policy
    result = evaluate(PolicyScheduler(policy, deterministic=False, seed=0), config, seeds)
    monitor = " / ".join(f"{r['eval']:.3f}" + ("*" if r.get("kept") else "")
                         for r in ws["rounds"] if "eval" in r)
    dagger = record.get("dagger") or {}
    settings = (f"{dagger.get('n_envs')} fields, {dagger.get('epochs_first')}/"
                f"{dagger.get('epochs')} epochs of {dagger.get('epoch_samples') or 'all'}"
                if dagger else "")
    name = run.name if model_file == "model.zip" else f"{run.name} ({model_file})"
    return _row(name, record.get("student", record["algo"]), record.get("preset") or "-",
                result, {"dagger_wall_s": ws.get("dagger_wall_s"), "monitor_by_round": monitor,
                         "dagger": settings,
                         "command": " ".join(map(str, record.get("command", [])))})


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", nargs="+", required=True,
                   help="run folders, each RUN or RUN:FILE (e.g. RUN:best_model.zip)")
    p.add_argument("--seeds", default="9000-9019")
    p.add_argument("--baselines", nargs="*", default=["epg", "greedy"])
    p.add_argument("--out", type=Path, default=Path("results/imitation"),
                   help="output stem: <out>.csv and <out>.md")
    args = p.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    t0 = time.perf_counter()
    rows = [measure_run(run, seeds) for run in args.runs]
    for preset in sorted({r["preset"] for r in rows if r["preset"] != "-"}):
        config = ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0)
        for name in args.baselines:
            rows.append(_row(name, "baseline", preset, evaluate(make_scheduler(name), config,
                                                                 seeds), {}))
    atomic_write_csv(args.out.with_suffix(".csv"), rows)
    cli = " ".join(sys.argv[1:] if argv is None else argv)
    lines = [f"# Imitation clones beside the baselines (seeds {args.seeds})", "",
             f"Written by `python scripts/imitation_table.py {cli}` "
             f"in {time.perf_counter() - t0:.0f} s. Clones act by sampling (seeded); coverage is "
             "the mean over the seeds with its 95 % t-interval; monitor = the clone's coverage "
             "on the monitoring seeds after each DAgger round.", "",
             "| run | student | preset | coverage [95 % CI] | serve / charge / fly / rest | "
             "DAgger s | DAgger data | monitor by round (* kept) |",
             "|---|---|---|---|---|---:|---|---|"]
    for r in rows:
        lines.append(f"| {r['name']} | {r['kind']} | {r['preset']} | {r['coverage']:.4f} "
                     f"[{r['ci_low']:.4f}, {r['ci_high']:.4f}] | {r['share_serve']:.2f} / "
                     f"{r['share_charge']:.2f} / {r['share_fly']:.2f} / {r['share_rest']:.2f} | "
                     f"{r.get('dagger_wall_s') or ''} | {r.get('dagger', '')} | "
                     f"{r.get('monitor_by_round', '')} |")
    commands = [f"- `{r['name']}`: `{r['command']}`" for r in rows if r.get("command")]
    lines += ["", "Commands:", "", *commands, ""]
    atomic_write_text(args.out.with_suffix(".md"), "\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Tabulate the baselines (EPG, greedy, random, always-serve) beside the certified bound.

Runs every scheduler through :func:`uavsb3.evaluate` on ``paper-uniform`` and
``paper-clustered`` for U in {4, 12, 24, 40} at k = 1 (by default), and writes
``results/baselines.csv`` (one row per preset, U and scheduler: means and 95 % t-intervals)
and ``results/baselines.md`` (the tables and the command that made them). The bound column is
the mean over the seeds of ``uavsb3.coverage_upper_bound`` of each seed's own field.
Run from the repository root:

    uavsb3 table baseline                                            # T = 1000, seeds 0-2
    uavsb3 table baseline --seeds 0-9 --horizon 1000 --out results

``python scripts/baseline_table.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.schedulers import make_scheduler

__all__ = ["main"]

SCHEDULERS = ("epg", "greedy", "random", "serve")
NAMES = {"epg": "EPG", "greedy": "greedy", "random": "random", "serve": "always-serve"}
PRESETS = ("paper-uniform", "paper-clustered")


def _bounds(cfg: ScenarioConfig, seeds: list[int], time_limit: float | None) -> np.ndarray:
    return np.array([coverage_upper_bound(cfg, seed=s, time_limit=time_limit).value
                     for s in seeds])


def _ci(values: np.ndarray) -> dict[str, float]:
    mean, lo, hi = mean_ci(values)
    return {"mean": mean, "lo": lo, "hi": hi}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-2", help="episode seeds, e.g. 0-9 (default 0-2)")
    parser.add_argument("--horizon", type=int, default=1000, help="T (default: the paper's 1000)")
    parser.add_argument("--uavs", type=int, nargs="+", default=[4, 12, 24, 40])
    parser.add_argument("--charge-kj", type=float, default=1.0)
    parser.add_argument("--presets", nargs="+", choices=PRESETS, default=list(PRESETS))
    parser.add_argument("--schedulers", nargs="+", choices=SCHEDULERS, default=list(SCHEDULERS))
    parser.add_argument("--bound-time-limit", type=float, default=None,
                        help="seconds per HiGHS solve of F(n) (the bound stays valid: it "
                             "uses the solver's proven dual bound); default: solve to optimality")
    parser.add_argument("--no-bound", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("results"))
    args = parser.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as err:
        parser.error(str(err))
    args.out.mkdir(parents=True, exist_ok=True)
    given = sys.argv[1:] if argv is None else argv
    command = "python scripts/baseline_table.py " + " ".join(shlex.quote(a) for a in given)

    rows: list[dict[str, Any]] = []
    t_start = time.perf_counter()
    for preset in args.presets:
        # Largest swarm first: the bound's F(n) cache then serves the smaller ones.
        for U in sorted(args.uavs, reverse=True):
            cfg = ScenarioConfig.preset(preset, n_uavs=U, charge_kj=args.charge_kj,
                                        horizon=args.horizon)
            t0 = time.perf_counter()
            bounds = None if args.no_bound else _bounds(cfg, seeds, args.bound_time_limit)
            t_bound = time.perf_counter() - t0
            for name in args.schedulers:
                t0 = time.perf_counter()
                res = evaluate(make_scheduler(name), cfg, seeds)
                secs = time.perf_counter() - t0
                row: dict[str, Any] = {"preset": preset, "n_uavs": U,
                                       "charge_kj": args.charge_kj, "horizon": args.horizon,
                                       "seeds": args.seeds, "n_seeds": len(seeds),
                                       "scheduler": name}
                for metric, key in (("coverage_ratio", "coverage"),
                                    ("residual_energy_ratio", "residual")):
                    ci = _ci(res.values(metric))
                    row.update({key: ci["mean"], f"{key}_ci_low": ci["lo"],
                                f"{key}_ci_high": ci["hi"]})
                for metric in ("share_serve", "share_charge", "share_fly", "share_rest",
                               "no_energy_count", "off_grid_count", "charge_fail_count"):
                    row[metric] = float(res.values(metric).mean())
                row["bound"] = float(bounds.mean()) if bounds is not None else float("nan")
                row["bound_min_gap"] = (float((bounds - res.values("coverage_ratio")).min())
                                        if bounds is not None else float("nan"))
                row["seconds"] = secs
                row["bound_seconds"] = t_bound
                rows.append(row)
                print(f"{preset:16s} U={U:2d} {name:7s} cov={row['coverage']:.4f} "
                      f"res={row['residual']:.4f} bound={row['bound']:.4f} ({secs:.1f} s)",
                      flush=True)
    total = time.perf_counter() - t_start
    rows.sort(key=lambda r: (args.presets.index(r["preset"]), r["n_uavs"],
                             args.schedulers.index(r["scheduler"])))

    atomic_write_csv(args.out / "baselines.csv", rows)
    atomic_write_text(args.out / "baselines.md", _markdown(rows, args, command, total))
    print(f"wrote {args.out / 'baselines.csv'} and {args.out / 'baselines.md'} "
          f"({total:.0f} s)")
    return 0


def _markdown(rows: list[dict[str, Any]], args: argparse.Namespace, command: str,
              total: float) -> str:
    by = {(r["preset"], r["n_uavs"], r["scheduler"]): r for r in rows}
    scheds = args.schedulers
    has_bound = not all(np.isnan(r["bound"]) for r in rows)
    out = [
        "# Baselines: coverage and residual energy",
        "",
        "Every number comes from `uavsb3.evaluate` (one env per seed, metrics from "
        "`UAVSim.episode_metrics`); the same seeds give every method the same fields. "
        "Mean over the seeds, 95 % Student-t interval in brackets. "
        + ("The bound is `uavsb3.evaluation.bound.coverage_upper_bound` of each seed's own field, "
           "averaged over the seeds (no schedule can exceed it on that field)."
           if has_bound else "Bound: n/a (uavsb3.evaluation.bound missing)."),
        "",
        f"Produced by `{command}` "
        f"(T = {args.horizon}, seeds {args.seeds}, k = {args.charge_kj:g} kJ/slot) "
        f"in {total:.0f} s on {platform.machine()} / Python {platform.python_version()}.",
        "",
    ]

    def fmt(r: dict[str, Any], key: str) -> str:
        lo, hi = r[f"{key}_ci_low"], r[f"{key}_ci_high"]
        ci = "" if np.isnan(lo) else f" [{lo:.3f}, {hi:.3f}]"
        return f"{r[key]:.3f}{ci}"

    for title, key in (("Coverage ratio", "coverage"), ("Residual energy ratio", "residual")):
        head = ["preset", "U"] + (["bound"] if has_bound and key == "coverage" else [])
        head += [NAMES[s] for s in scheds]
        out += [f"## {title}", "", "| " + " | ".join(head) + " |",
                "|" + "---|" * len(head)]
        for preset in args.presets:
            for U in sorted(args.uavs):
                cells = [preset, str(U)]
                first = by[(preset, U, scheds[0])]
                if has_bound and key == "coverage":
                    cells.append(f"{first['bound']:.3f}")
                cells += [fmt(by[(preset, U, s)], key) for s in scheds]
                out.append("| " + " | ".join(cells) + " |")
        out.append("")

    out += ["## Action shares and failures (means per episode)", "",
            "| preset | U | method | serve | charge | fly | rest | no-energy | off-grid | "
            "charge fails |", "|" + "---|" * 10]
    for preset in args.presets:
        for U in sorted(args.uavs):
            for s in scheds:
                r = by[(preset, U, s)]
                out.append(f"| {preset} | {U} | {NAMES[s]} | {r['share_serve']:.3f} | "
                           f"{r['share_charge']:.3f} | {r['share_fly']:.3f} | "
                           f"{r['share_rest']:.3f} | {r['no_energy_count']:.1f} | "
                           f"{r['off_grid_count']:.1f} | {r['charge_fail_count']:.1f} |")
    out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())

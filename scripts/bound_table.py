"""Tabulate the certified coverage upper bound for the paper's scenarios.

Writes ``results/bounds.csv`` and ``results/bounds.md``: the bound of ``paper-uniform`` (over
every field the config can draw, and per seed) and ``paper-clustered`` (per seed: the cluster
centres are drawn per episode) for U ∈ {4, 12, 24, 40} and k ∈ {0.5, 1, 2}, plus the HiGHS
solve times of the F(n) tables. Run from the repository root:

    .venv/bin/python scripts/bound_table.py            # seeds 0..4
    .venv/bin/python scripts/bound_table.py --seeds 0 1 2 --out results
"""

from __future__ import annotations

import argparse
import csv
import platform
import sys
import time
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig
from uavsb3.bound import coverage_upper_bound

UAVS = (4, 12, 24, 40)
RATES = (0.5, 1.0, 2.0)
PRESETS = ("paper-uniform", "paper-clustered")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(5)),
                        help="episode seeds of the per-field bounds (default 0..4)")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    rows: list[dict] = []
    timings: list[dict] = []  # one per demand map: the F(0..max U) table's HiGHS time
    start = time.perf_counter()
    for preset in PRESETS:
        timed: set[int | None] = set()
        # Largest U first, so each demand map's whole F table is solved (and timed) once and
        # the smaller swarms reuse it from the cache.
        for U in sorted(UAVS, reverse=True):
            for k in RATES:
                cfg = ScenarioConfig.preset(preset, n_uavs=U, charge_kj=k)
                config_level = (coverage_upper_bound(cfg) if preset == "paper-uniform"
                                else None)
                per_seed = [coverage_upper_bound(cfg, seed=s) for s in args.seeds]
                T = cfg.horizon
                for b in ([config_level] if config_level else []) + per_seed:
                    key = None if preset == "paper-uniform" else b.seed
                    if max(UAVS) == U and key not in timed:
                        timed.add(key)
                        sat = (b.f_table.index(b.total_demand)
                               if b.total_demand in b.f_table else None)
                        timings.append({
                            "preset": preset, "map": "fixed" if key is None else f"seed {key}",
                            "ilp_seconds": b.ilp_seconds,
                            "slowest_n": int(np.argmax(b.ilp_seconds_per_n)),
                            "slowest_seconds": max(b.ilp_seconds_per_n),
                            "solves": sum(t > 0 for t in b.ilp_seconds_per_n),
                            "saturates_at": sat, "optimal": b.optimal,
                        })
                vals = np.array([b.value for b in per_seed])
                rows.append({
                    "preset": preset, "n_uavs": U, "charge_kj": k,
                    "bound_all_fields": (f"{config_level.value:.4f}" if config_level else ""),
                    "bound_seed_mean": f"{vals.mean():.4f}",
                    "bound_seed_min": f"{vals.min():.4f}",
                    "bound_seed_max": f"{vals.max():.4f}",
                    "jensen_seed_mean": f"{np.mean([b.jensen_value for b in per_seed]):.4f}",
                    "serve_share_mean": f"{np.mean([b.n_max for b in per_seed]) / (U * T):.4f}",
                    "charging_slots_mean": f"{np.mean([b.charging_slots for b in per_seed]):.1f}",
                    "seeds": " ".join(map(str, args.seeds)),
                })
    total = time.perf_counter() - start
    rows.sort(key=lambda r: (PRESETS.index(r["preset"]), r["n_uavs"], r["charge_kj"]))

    with open(args.out / "bounds.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)

    cmd = "python scripts/bound_table.py" + (
        "" if args.seeds == list(range(5)) else " --seeds " + " ".join(map(str, args.seeds)))
    md = [
        "# Certified coverage upper bounds",
        "",
        f"Written by `{cmd}` (uavsb3.coverage_upper_bound; derivation in "
        "`docs/upper_bound.md`). No schedule under DESIGN §3 can exceed these coverage ratios.",
        f"Per-seed bounds use the field `UAVSim(config, 1).reset(seeds=[s])` draws, seeds "
        f"{', '.join(map(str, args.seeds))}; `all fields` is the bound over every field the "
        "config can draw (uniform demand only: clustered centres are drawn per episode).",
        "`serve share` is N_max / (U·T), the most serving UAV-slots energy and charging allow.",
        "",
        "| preset | U | k (kJ/slot) | all fields | seed mean | seed min | seed max "
        "| Jensen form (mean) | serve share | Σ l_m (mean) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(f"| {r['preset']} | {r['n_uavs']} | {r['charge_kj']:g} | "
                  f"{r['bound_all_fields'] or '—'} | {r['bound_seed_mean']} | "
                  f"{r['bound_seed_min']} | {r['bound_seed_max']} | {r['jensen_seed_mean']} | "
                  f"{r['serve_share_mean']} | {r['charging_slots_mean']} |")
    md += [
        "",
        f"## HiGHS solve times of F(0..{max(UAVS)}) per demand map",
        "",
        f"Machine: {platform.processor() or platform.machine()}, Python "
        f"{sys.version.split()[0]}; wall time of `scipy.optimize.milp` (HiGHS), mip_rel_gap = 0. "
        f"Whole script: {total:.1f} s.",
        "",
        "| preset | map | ILP solves | total s | slowest n | slowest s | F saturates at n "
        "| all proven optimal |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for t in timings:
        md.append(f"| {t['preset']} | {t['map']} | {t['solves']} | {t['ilp_seconds']:.2f} | "
                  f"{t['slowest_n']} | {t['slowest_seconds']:.2f} | "
                  f"{t['saturates_at'] if t['saturates_at'] is not None else '> 40'} | "
                  f"{'yes' if t['optimal'] else 'no'} |")
    (args.out / "bounds.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()

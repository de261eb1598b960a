"""Tabulate the certified coverage upper bound for the paper's scenarios.

Writes ``results/bounds.csv`` and ``results/bounds.md``: the bound of ``paper-uniform`` (over
every field the config can draw, and per seed) and ``paper-clustered`` (per seed: the cluster
centres are drawn per episode) for U ∈ {4, 12, 24, 40} and k ∈ {0.5, 1, 2}, plus the HiGHS
solve times of the F(n) tables. Run from the repository root:

    uavsb3 table bound                                 # seeds 0..4
    uavsb3 table bound --prove-all                        # + time fully proven F tables
    uavsb3 table bound --seeds 0 1 2 --out results

``python scripts/bound_table.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.bound import (
    _QUICK_SECONDS,
    _solve_f,
    coverage_upper_bound,
    max_satisfied_demand,
)

__all__ = ["main"]

UAVS = (4, 12, 24, 40)
RATES = (0.5, 1.0, 2.0)
PRESETS = ("paper-uniform", "paper-clustered")


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), write the tables; the exit code (0)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(5)),
                        help="episode seeds of the per-field bounds (default 0..4)")
    parser.add_argument("--prove-all", action="store_true",
                        help="also time a fully proven F(0..40) table per demand map")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    rows: list[dict] = []
    wall: dict[tuple[str, str], float] = {}  # (preset, map) -> seconds of its bound calls
    start = time.perf_counter()

    def timed_bound(cfg: ScenarioConfig, seed: int | None, preset: str):
        t0 = time.perf_counter()
        b = coverage_upper_bound(cfg, seed=seed)
        key = (preset, "fixed" if cfg.demand != "clustered" else f"seed {seed}")
        wall[key] = wall.get(key, 0.0) + time.perf_counter() - t0
        return b

    for preset in PRESETS:
        # Largest U first, so the smaller swarms reuse the cached F(n) of each demand map.
        for U in sorted(UAVS, reverse=True):
            for k in RATES:
                cfg = ScenarioConfig.preset(preset, n_uavs=U, charge_kj=k)
                config_level = (timed_bound(cfg, None, preset) if preset == "paper-uniform"
                                else None)
                per_seed = [timed_bound(cfg, s, preset) for s in args.seeds]
                T = cfg.horizon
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
    timings: list[dict] = [{"preset": p, "map": m, "bound_seconds": t, "prove": None}
                           for (p, m), t in wall.items()]
    if args.prove_all:
        # Time a complete, proven F(0..max U) table per map from an empty cache.
        _solve_f.cache_clear()
        for t in timings:
            seed = None if t["map"] == "fixed" else int(t["map"].split()[1])
            cfg = ScenarioConfig.preset(t["preset"], n_uavs=max(UAVS))
            demand = None
            if seed is not None:
                sim = UAVSim(cfg, 1)
                sim.reset(seeds=[seed])
                demand = sim.demand[0]
            full = int((cfg.demand_array() if demand is None else demand).sum())
            per_n, f = [], -1
            for n in range(max(UAVS) + 1):
                t0 = time.perf_counter()
                f = max_satisfied_demand(cfg, n, demand=demand)
                per_n.append(time.perf_counter() - t0)
                if f == full:
                    break
            t["prove"] = {"seconds": sum(per_n), "slowest_n": int(np.argmax(per_n)),
                          "slowest_seconds": max(per_n),
                          "saturates_at": len(per_n) - 1 if f == full else None}
    total = time.perf_counter() - start
    rows.sort(key=lambda r: (PRESETS.index(r["preset"]), r["n_uavs"], r["charge_kj"]))

    atomic_write_csv(args.out / "bounds.csv", rows)

    cmd = "python scripts/bound_table.py" + (
        "" if args.seeds == list(range(5)) else " --seeds " + " ".join(map(str, args.seeds))) + (
        " --prove-all" if args.prove_all else "")
    md = [
        "# Certified coverage upper bounds",
        "",
        f"Written by `{cmd}` (uavsb3.coverage_upper_bound; derivation in "
        "`docs/upper_bound.md`). No schedule under the rules of `docs/model.md` §5 can exceed "
        "these coverage ratios.",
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
        "## Solve times per demand map",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores (shared with other jobs while "
        f"this ran), Python {sys.version.split()[0]}, HiGHS via `scipy.optimize.milp`, "
        f"mip_rel_gap = 0. Whole script: {total:.1f} s. `bound s` is the wall time of all the "
        f"`coverage_upper_bound` calls of the map above ({len(UAVS) * len(RATES)} (U, k) "
        "pairs; uniform: config-level and every seed), with its lazy refinement (a "
        f"{_QUICK_SECONDS:g} s first pass per F(n), then full solves only where the bound "
        "can move).",
    ]
    if args.prove_all:
        md[-1] += (f" `proven F(0..{max(UAVS)}) s` is a complete table solved to optimality "
                   "from an empty cache (stopping once F reaches Σ d_a).")
        md += ["", "| preset | map | bound s | proven F table s | slowest n | slowest s "
               "| F saturates at n |", "|---|---|---|---|---|---|---|"]
        for t in timings:
            pr = t["prove"]
            md.append(f"| {t['preset']} | {t['map']} | {t['bound_seconds']:.1f} | "
                      f"{pr['seconds']:.1f} | {pr['slowest_n']} | {pr['slowest_seconds']:.1f} | "
                      f"{pr['saturates_at'] if pr['saturates_at'] is not None else '> 40'} |")
    else:
        md += ["", "| preset | map | bound s |", "|---|---|---|"]
        md += [f"| {t['preset']} | {t['map']} | {t['bound_seconds']:.1f} |" for t in timings]
    atomic_write_text(args.out / "bounds.md", "\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())

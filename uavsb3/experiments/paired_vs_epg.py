"""Shipped policies against EPG, paired on the same fields.

A card's coverage and EPG's are two intervals over the same seeds; where they overlap, the
per-seed difference says more: each policy (decentralised, as its card acts) and EPG
(complete information) run on every seed through ``uavsb3.evaluate``, and the difference
policy − EPG gets its mean, 95 % t-interval, Wilcoxon signed-rank p and the count of seeds
above EPG. Writes ``<out>.csv`` and ``<out>.md``.

    uavsb3 table paired-vs-epg --policies policies/dual_exit-paper-uniform-U12-k1.zip \\
        policies/dual_exit-paper-clustered-U12-k1.zip --seeds 9000-9039 \\
        --out results/paired_vs_epg

``python scripts/paired_vs_epg.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch as th

from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, mean_ci, paired_columns_vs_epg, parse_seeds
from uavsb3.schedulers import EPGScheduler
from uavsb3.schedulers.card import card_preset_config, load_policy, read_card

__all__ = ["main"]

FIELDS = ["policy", "preset", "n_uavs", "charge_kj", "seeds", "coverage", "ci_lo", "ci_hi",
          "epg_coverage", "epg_ci_lo", "epg_ci_hi", "ratio_vs_epg", "diff_vs_epg", "diff_ci_lo",
          "diff_ci_hi", "wilcoxon_p", "seeds_above_epg"]


def row(path: Path, seeds: list[int], epg_cache: dict[tuple, np.ndarray]) -> dict[str, object]:
    card = read_card(path)
    config = card_preset_config(card)
    policy = evaluate(load_policy(path, config), config, seeds).values("coverage_ratio")
    key = (card["scenario"]["preset"], config.n_uavs, config.charge_kj)
    if key not in epg_cache:
        epg_cache[key] = evaluate(EPGScheduler(), config, seeds).values("coverage_ratio")
    epg = epg_cache[key]
    (m, lo, hi), (em, elo, ehi) = mean_ci(policy), mean_ci(epg)
    return {"policy": path.stem, "preset": key[0], "n_uavs": key[1], "charge_kj": key[2],
            "seeds": f"{seeds[0]}-{seeds[-1]}", "coverage": round(m, 4), "ci_lo": round(lo, 4),
            "ci_hi": round(hi, 4), "epg_coverage": round(em, 4), "epg_ci_lo": round(elo, 4),
            "epg_ci_hi": round(ehi, 4), "ratio_vs_epg": round(m / em, 3),
            **paired_columns_vs_epg(policy, epg)}


def markdown(rows: list[dict[str, object]], command: str) -> str:
    lines = ["# Shipped policies against EPG, paired on the same fields", "",
             f"Written by `{command}`. Each policy acts as its card says (decentralised: its "
             "own observation only); EPG is complete-information. `difference`: the per-seed "
             "policy − EPG with its 95 % t-interval; `p`: Wilcoxon signed-rank.", "",
             "| policy | seeds | policy [95 % CI] | EPG [95 % CI] | × EPG | difference [95 % CI] "
             "| p | seeds above EPG |", "|---|---|---|---|---:|---|---:|---:|"]
    for r in rows:
        lines.append(f"| `{r['policy']}` | {r['seeds']} | {r['coverage']} [{r['ci_lo']}, "
                     f"{r['ci_hi']}] | {r['epg_coverage']} [{r['epg_ci_lo']}, {r['epg_ci_hi']}] "
                     f"| {r['ratio_vs_epg']} | {r['diff_vs_epg']:+} [{r['diff_ci_lo']}, "
                     f"{r['diff_ci_hi']}] | {r['wilcoxon_p']} | {r['seeds_above_epg']} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", type=Path, nargs="+", required=True,
                   help="shipped policies' .zip files (each with its card .json)")
    p.add_argument("--seeds", default="9000-9039")
    p.add_argument("--out", type=Path, required=True, help="output prefix (.csv and .md)")
    p.add_argument("--torch-threads", type=int, default=1)
    args = p.parse_args(argv)
    th.set_num_threads(args.torch_threads)
    seeds = parse_seeds(args.seeds)
    if len(seeds) < 2:
        p.error(f"--seeds: a paired test needs at least 2 seeds, got {args.seeds!r}")
    missing = [str(x) for x in args.policies if not x.is_file()]
    if missing:
        p.error(f"--policies: no such file: {' '.join(missing)}")
    cache: dict[tuple, np.ndarray] = {}
    rows = []
    for path in args.policies:
        rows.append(row(path, seeds, cache))
        print(f"{path.stem}: {rows[-1]['coverage']} vs EPG {rows[-1]['epg_coverage']} "
              f"(difference {rows[-1]['diff_vs_epg']:+}, p {rows[-1]['wilcoxon_p']})")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_csv(args.out.with_suffix(".csv"), rows, FIELDS)
    command = "python scripts/paired_vs_epg.py " + " ".join(sys.argv[1:] if argv is None
                                                            else argv)
    atomic_write_text(args.out.with_suffix(".md"), markdown(rows, command))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Students paired with EPG and with one another on the fields their cards were measured on.

Each ``--card`` is a shipped card (``uavsb3 ship-run`` writes each seed's coverage, its own and
EPG's, as ``per_seed``); each ``--policy`` is evaluated on the same seeds and scenario as the
first card (its swarm size, preset and k). Every pair (each policy − EPG, and each pair of
policies) gets the mean per-seed difference, its 95 % t-interval, the Wilcoxon p and the count
of seeds above. Printed as a Markdown table and written to ``--out`` (.md and .yml).

Run: ``python research/probes/students_vs_epg.py
--card runs/research/shipped/mlp_epgr-paper-uniform-U24-k1.zip
--card runs/research/shipped/mlp_epg-paper-uniform-U24-k1.zip
--policy policies/dual_exit-paper-uniform-U4-40-k1.zip
--out research/results/2026-12-24/students_u24_uniform``
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

from uavsb3 import evaluate, load_policy
from uavsb3.core.io import atomic_write_text, atomic_write_yaml
from uavsb3.evaluation import paired_difference, parse_seeds
from uavsb3.schedulers.card import read_card
from uavsb3.training.ship import eval_config, measured_per_seed


def card_values(path: Path) -> tuple[list[int], dict, list[float], list[float]]:
    card = read_card(path)
    seeds = card["coverage"]["seeds"]
    seeds = parse_seeds(seeds) if isinstance(seeds, str) else list(seeds)
    own = measured_per_seed(card["coverage"], seeds)
    epg = measured_per_seed(card["baselines"]["epg"], seeds)
    if own is None or epg is None:
        raise SystemExit(f"{path}: its card holds no per-seed coverage (ship it again)")
    return seeds, card["scenario"]["config"], own, epg


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--card", type=Path, action="append", required=True)
    p.add_argument("--policy", type=Path, action="append", default=[])
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    values: dict[str, list[float]] = {}
    seeds, scenario, epg = None, None, None
    for path in args.card:
        s, sc, own, e = card_values(path)
        if seeds is None:
            seeds, scenario, epg = s, sc, e
        elif s != seeds or sc != scenario or e != epg:
            raise SystemExit(f"{path}: measured on other fields or another scenario")
        values[path.stem] = own
    config = eval_config(scenario)
    for path in args.policy:
        values[path.stem] = [float(v) for v in evaluate(load_policy(path, config), config,
                                                         seeds).values("coverage_ratio")]
    rows = []
    pairs = [(name, "EPG") for name in values] + list(itertools.combinations(values, 2))
    for a, b in pairs:
        va, vb = values[a], (epg if b == "EPG" else values[b])
        d = paired_difference(va, vb)
        rows.append({"a": a, "b": b, "n": len(seeds),
                     "a_mean": round(float(sum(va) / len(va)), 4),
                     "b_mean": round(float(sum(vb) / len(vb)), 4),
                     "diff": round(float(d["mean"]), 4),
                     "ci_lo": round(float(d["ci_lo"]), 4), "ci_hi": round(float(d["ci_hi"]), 4),
                     "wilcoxon_p": float(f"{d['wilcoxon_p']:.2g}"),
                     "above": f"{sum(x > y for x, y in zip(va, vb))}/{len(va)}"})
    lines = [f"# Paired on seeds {seeds[0]}-{seeds[-1]} (n = {len(seeds)}), U = "
             f"{config.n_uavs}, k = {config.charge_kj:g}", "",
             "Written by `python research/probes/students_vs_epg.py` (" +
             " ".join(f"--card {c}" for c in args.card) + " " +
             " ".join(f"--policy {c}" for c in args.policy) + ").", "",
             "| a | b | n | a | b | a − b [95 %] | p | a above |",
             "|---|---|---:|---:|---:|---|---:|---|"]
    lines += [f"| `{r['a']}` | {r['b'] if r['b'] == 'EPG' else '`' + r['b'] + '`'} | {r['n']} | "
              f"{r['a_mean']} | {r['b_mean']} | {r['diff']:+.4f} [{r['ci_lo']:+.4f}, "
              f"{r['ci_hi']:+.4f}] | {r['wilcoxon_p']} | {r['above']} |" for r in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    atomic_write_text(args.out.with_suffix(".md"), text)
    atomic_write_yaml(args.out.with_suffix(".yml"), {"seeds": seeds, "rows": rows,
                                                     "per_seed": values, "epg": epg})


if __name__ == "__main__":
    main()

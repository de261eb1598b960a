"""Two shipped policies paired on the same fields (does a change to one help?).

Each policy acts as its card says, through ``uavsb3.evaluate`` on every seed of ``--seeds``;
the per-seed difference ``a - b`` gets its mean, 95 % t-interval, Wilcoxon p and the count of
seeds where ``a`` is above. Printed and written to ``--out`` (YAML).

Run: ``python research/probes/paired_policies.py
--a policies/compared/mlp_exit-neigh-paper-uniform-U12-k1.zip
--b policies/mlp_exit-paper-uniform-U12-k1.zip --seeds 9000-9039
--out research/results/2026-12-17/paired_neigh_exit_uniform.yml``; ``--n-uavs 4 12 24 40``
pairs two mixed-U cards at each size.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavsb3 import evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation import mean_ci, paired_difference, parse_seeds
from uavsb3.schedulers.card import card_preset_config, read_card, with_card_window


def coverage(path: Path, seeds: list[int], n_uavs: int | None = None):
    card = read_card(path)
    config, s = card_preset_config(card), dict(card["scenario"])
    # A card trained with a wider window is measured with it (same fields, same rules).
    config = with_card_window(card, config)
    if n_uavs is not None:  # a mixed-U card measured at another size it serves
        config, s["n_uavs"] = config.replace(n_uavs=n_uavs), n_uavs
    return evaluate(load_policy(path, config), config, seeds).values("coverage_ratio"), s


def pair(a_path: Path, b_path: Path, seeds: list[int], n_uavs: int | None) -> dict:
    (a, sa), (b, sb) = coverage(a_path, seeds, n_uavs), coverage(b_path, seeds, n_uavs)
    if (sa["preset"], sa["n_uavs"], sa["charge_kj"]) != (sb["preset"], sb["n_uavs"],
                                                         sb["charge_kj"]):
        raise SystemExit(f"--a, --b: different scenarios: {sa} vs {sb}")
    diff = paired_difference(a, b)
    return {"n_uavs": sa["n_uavs"],
            "a_coverage": [round(float(x), 4) for x in mean_ci(a)],
            "b_coverage": [round(float(x), 4) for x in mean_ci(b)],
            "difference": {k: (round(float(v), 4) if isinstance(v, float) else int(v))
                           for k, v in diff.items()}}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--a", type=Path, required=True)
    p.add_argument("--b", type=Path, required=True)
    p.add_argument("--seeds", default="9000-9039")
    p.add_argument("--n-uavs", type=int, nargs="+", default=None,
                   help="pair at each of these swarm sizes (default: the cards' own)")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    seeds = parse_seeds(args.seeds)
    sizes = args.n_uavs or [None]
    pairs = []
    for u in sizes:
        pairs.append(pair(args.a, args.b, seeds, u))
        print(pairs[-1], flush=True)
    out = {"a": str(args.a), "b": str(args.b), "seeds": args.seeds,
           **(pairs[0] if len(pairs) == 1 else {"by_n_uavs": pairs})}
    atomic_write_yaml(args.out, out)


if __name__ == "__main__":
    main()

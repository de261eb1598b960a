"""Do the teacher's relocations that a clone misses pay off from the clone's own states?

In closed loop the clones keep their own action at 90-93 % of the slots where EPG would
switch (``clone_disagreement.py``), and the rollout planner never tries those switches: the
clone is sure, so its UAV is not uncertain. With ``RolloutScheduler(hint=EPGScheduler())``
every UAV whose EPG action differs from the base's most probable one also gets rollouts for
both. This probe plays the planner with and without the hint over the same base on the same
seeds (paired), and counts how often the hint's action won its rollouts. Complete-information
methods, both: the planner reads the simulator, and so does its hint.

Run: ``python research/probes/rollout_hint.py --base policies/mlp_dagger-paper-uniform-U12-k1.zip
--seeds 500-507 --out research/results/2026-12-18/rollout_hint_uniform.yml``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation import mean_ci, paired_difference, parse_seeds
from uavsb3.schedulers import VARIANTS, make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.rollout import ROLLOUT_MODES, RolloutScheduler, battery_value_of


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--base", required=True, help="a shipped memoryless card (the planner's base)")
    p.add_argument("--hint", default="epg", choices=("epg", *VARIANTS))
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="500-507")
    p.add_argument("--calib-seeds", default="700-703")
    p.add_argument("--mode", choices=ROLLOUT_MODES, default="independent")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    base = load_policy(args.base, config, deterministic=False)
    c = battery_value_of(base, observed_config(base, config), parse_seeds(args.calib_seeds))
    rows, coverage = [], {}
    for label, hint in (("no hint", None), (f"hint {args.hint}", make_scheduler(args.hint))):
        planner = RolloutScheduler(load_policy(args.base, config, deterministic=False),
                                   battery_value=c, hint=hint, mode=args.mode)
        start = time.time()
        coverage[label] = evaluate(planner, config, seeds).values("coverage_ratio")
        mean, lo, hi = mean_ci(coverage[label])
        s = planner.stats
        rows.append({"planner": label, "coverage": round(float(mean), 4),
                     "ci95": [round(float(lo), 4), round(float(hi), 4)],
                     "improved_share": round(s.improved / max(s.decisions, 1), 4),
                     "hinted_share": round(s.hinted / max(s.decisions, 1), 4),
                     "hint_taken_of_hinted": round(s.hint_taken / max(s.hinted, 1), 4),
                     "rollouts_per_episode": round(s.rollouts / len(seeds)),
                     "s_per_episode": round((time.time() - start) / len(seeds), 1)})
        print(rows[-1], flush=True)
    diff = paired_difference(coverage[rows[1]["planner"]], coverage["no hint"])
    atomic_write_yaml(args.out, {"base": args.base, "preset": args.preset,
                                 "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
                                 "seeds": args.seeds, "mode": args.mode,
                                 "battery_value": round(float(c), 3),
                                 "rows": rows,
                                 "hint_minus_no_hint": {k: float(v) for k, v in diff.items()}})


if __name__ == "__main__":
    main()

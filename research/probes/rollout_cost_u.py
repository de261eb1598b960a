"""Cost and coverage of the rollout planner by swarm size, with and without a cap on the
UAVs improved per slot (``RolloutScheduler(max_improved=...)``).

    python research/probes/rollout_cost_u.py \
        --base policies/mlp_dagger-paper-uniform-U4-40-k1.zip --n-uavs 40 12 --caps 2 0 \
        --seeds 530 531 532 533 534 535 536 537 \
        --out research/results/2026-12-17/rollout_cost_u12.yml

Prints per (U, cap): the base's and the planner's coverage on the seeds, seconds per
episode, rollouts per slot and the share of UAV-slots improved.
"""

from __future__ import annotations

import argparse
import time

import yaml

from uavsb3 import load_policy
from uavsb3.core.config import ScenarioConfig
from uavsb3.evaluation import evaluate
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--base", required=True)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--n-uavs", type=int, nargs="+", default=[12, 40])
    p.add_argument("--caps", type=int, nargs="+", default=[0, 2])
    p.add_argument("--seeds", type=int, nargs="+", default=[530, 531])
    p.add_argument("--calib-seeds", type=int, nargs="+", default=[700, 701])
    p.add_argument("--out", default=None)
    args = p.parse_args()
    rows = []
    for u in args.n_uavs:
        config = ScenarioConfig.preset(args.preset, n_uavs=u, charge_kj=args.charge_kj)
        base = load_policy(args.base, config)
        c = battery_value_of(base, config, args.calib_seeds)
        base_cov = float(evaluate(base, config, args.seeds).values("coverage_ratio").mean())
        for cap in args.caps:
            planner = RolloutScheduler(base, battery_value=c, max_improved=cap)
            t0 = time.perf_counter()
            cov = float(evaluate(planner, config, args.seeds).values("coverage_ratio").mean())
            s = planner.stats  # the last episode's counts
            row = {"n_uavs": u, "cap": cap, "base": round(base_cov, 4),
                   "planner": round(cov, 4), "battery_value": round(c, 3),
                   "s_per_episode": round((time.perf_counter() - t0) / len(args.seeds), 1),
                   "rollouts_per_slot": round(s.rollouts / max(s.slots, 1), 2),
                   "improved_share": round(s.improved / max(s.decisions, 1), 4)}
            print(row, flush=True)
            rows.append(row)
            if args.out:  # after every row: a run stopped early keeps what it measured
                with open(args.out, "w") as f:
                    yaml.safe_dump({"command": vars(args), "rows": rows}, f, sort_keys=False)


if __name__ == "__main__":
    main()

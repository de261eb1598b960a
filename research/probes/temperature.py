"""Does a shipped sampled policy gain from acting at another temperature?

The policy's masked logits are divided by each temperature tau before the draw (tau = 0 is
argmax, tau = 1 the card's sampling); the policy still acts on its own observation. Coverage on
``--seeds`` (tuning seeds, never the card seeds 9000-9039) is printed and written to ``--out``.

Run: ``python research/probes/temperature.py --policy policies/dual_exit-paper-uniform-U12-k1.zip
--preset paper-uniform --seeds 520-551 --temperatures 0 0.5 0.7 1 1.1 1.2 1.3 1.4 1.5
--out research/results/2026-12-17/temperature_dual_uniform.yml``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation.runner import mean_ci, parse_seeds


def at_temperature(path: str, config: ScenarioConfig, tau: float):
    """The card's policy acting at temperature ``tau`` (0: argmax)."""
    scheduler = load_policy(path, config, deterministic=tau == 0)
    if tau not in (0, 1):
        logits = scheduler.logits
        scheduler.logits = lambda obs, masks: logits(obs, masks) / tau
    return scheduler


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", required=True)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="520-551")
    p.add_argument("--temperatures", type=float, nargs="+", required=True)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    rows = []
    for tau in args.temperatures:
        if tau < 0:
            raise SystemExit(f"--temperatures: expected values >= 0, got {tau}")
        start = time.time()
        cov = evaluate(at_temperature(args.policy, config, tau), config, seeds
                       ).values("coverage_ratio")
        mean, lo, hi = mean_ci(cov)
        rows.append({"temperature": tau, "coverage": round(float(mean), 4),
                     "ci95": [round(float(lo), 4), round(float(hi), 4)],
                     "wall_s": round(time.time() - start, 1)})
        print(rows[-1], flush=True)
    atomic_write_yaml(args.out, {"policy": args.policy, "preset": args.preset,
                                 "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
                                 "seeds": args.seeds, "rows": rows,
                                 "spread": float(np.ptp([r["coverage"] for r in rows]))})


if __name__ == "__main__":
    main()

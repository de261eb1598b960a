"""What a shipped policy does with its UAV-slots, beside EPG on the same fields.

Every metric of ``uavsb3.evaluate`` (coverage, the shares of REST / SERVE / CHARGE / FLY, the
failed charges …), mean over ``--seeds``, for the policy (decentralised, sampled as its card
says) and EPG (complete information). It says where a policy's coverage goes: serving as often
as EPG but covering less means serving where others already serve.

Run: ``python research/probes/action_shares.py --policy
policies/dual_exit-paper-uniform-U4-40-k1.zip --n-uavs 40 --seeds 500-505 --out
research/results/2026-12-22/action_shares_uniform_u40.yml``
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation import METRICS, parse_seeds
from uavsb3.schedulers import EPGScheduler


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", required=True)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="500-505")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    rows = {}
    for label, scheduler in (("policy", load_policy(args.policy, config)),
                             ("epg", EPGScheduler())):
        result = evaluate(scheduler, config, seeds)
        rows[label] = {m: round(float(result.values(m).mean()), 4) for m in METRICS}
        print(label, rows[label], flush=True)
    atomic_write_yaml(args.out, {"policy": args.policy, "preset": args.preset,
                                 "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
                                 "seeds": args.seeds, **rows})


if __name__ == "__main__":
    main()

"""How sharp is a sampled student where it acts? (does an iteration sharpen it?)

Each policy plays ``--seeds`` on its own observations, sampled as its card says; at every
UAV-slot the masked action distribution it drew from is recorded. Printed and written to
``--out``: coverage, the mean entropy (nats), the mean top probability, and the share of
UAV-slots the rollout planner would call uncertain (top probability < ``--p-sure``, its
default 0.97). A policy given as a run folder's ``latest.zip`` borrows ``--card``'s card (same
architecture; the card's numbers are not used).

Run: ``python research/probes/sharpness.py --policies policies/mlp_exit-paper-uniform-U12-k1.zip
runs/exit/mlp-uniform-n4/latest.zip --card policies/mlp_exit-paper-uniform-U12-k1.json
--seeds 500-507 --out research/results/2026-12-18/sharpness_mlp_n4.yml``
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation.runner import mean_ci, parse_seeds


def recorded(path: Path, config: ScenarioConfig, card: Path | None):
    """The policy at ``path`` with a hook that keeps every slot's masked probabilities."""
    if not path.with_suffix(".json").is_file():
        if card is None:
            raise SystemExit(f"--policies: {path} has no card; pass --card")
        tmp = Path(tempfile.mkdtemp())
        shutil.copy(path, tmp / "policy.zip")
        shutil.copy(card, tmp / "policy.json")
        path = tmp / "policy.zip"
    scheduler = load_policy(path, config)
    seen: list[np.ndarray] = []
    logits = scheduler.logits

    def hook(obs, masks):
        out = logits(obs, masks)
        z = out.numpy().astype(np.float64)
        p = np.exp(z - z.max(axis=1, keepdims=True))
        seen.append(p / p.sum(axis=1, keepdims=True))
        return out

    scheduler.logits = hook
    return scheduler, seen


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", type=Path, nargs="+", required=True)
    p.add_argument("--card", type=Path, help="card for a policy zip that has none")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="500-507")
    p.add_argument("--p-sure", type=float, default=0.97)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    rows = []
    for path in args.policies:
        scheduler, seen = recorded(path, config, args.card)
        cov = evaluate(scheduler, config, seeds).values("coverage_ratio")
        probs = np.concatenate(seen)
        top = probs.max(axis=1)
        entropy = -(probs * np.log(np.clip(probs, 1e-12, None))).sum(axis=1)
        mean, lo, hi = mean_ci(cov)
        rows.append({"policy": str(path), "coverage": round(float(mean), 4),
                     "ci95": [round(float(lo), 4), round(float(hi), 4)],
                     "entropy": round(float(entropy.mean()), 4),
                     "top_probability": round(float(top.mean()), 4),
                     "uncertain_share": round(float((top < args.p_sure).mean()), 4),
                     "uav_slots": int(len(top))})
        print(rows[-1], flush=True)
    atomic_write_yaml(args.out, {"preset": args.preset, "n_uavs": args.n_uavs,
                                 "charge_kj": args.charge_kj, "seeds": args.seeds,
                                 "p_sure": args.p_sure, "rows": rows})


if __name__ == "__main__":
    main()

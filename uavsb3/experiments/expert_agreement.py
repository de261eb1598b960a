"""How much of the rollout expert's corrections a student takes in: agreement on held-out fields.

The expert (the rollout planner over a base student, complete information) plays held-out
fields. At every UAV-slot where a rollout ran it either kept the base's draw or *corrected*
it. For each student named (e.g. the base before expert iteration and the student after it),
this reports, on the corrections and on the rest: how often the student's most probable
action is the expert's, and the probability the student gives the expert's action. A
student that could see what the expert sees would take in every correction; the gap is what
its 9 x 9 window does not hold (other UAVs' batteries and plans, the turn order to come).

    uavsb3 expert-agreement --preset paper-uniform \\
        --expert-base policies/mlp_dagger-paper-uniform-U12-k1.zip \\
        --students policies/mlp_dagger-paper-uniform-U12-k1.zip \\
                   policies/mlp_exit-paper-uniform-U12-k1.zip --out results/expert_agreement

``python scripts/expert_agreement.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation import parse_seeds
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import load_policy
from uavsb3.schedulers.rollout import RolloutScheduler, base_probabilities, battery_value_of

__all__ = ["main"]

FIELDS = ["preset", "expert_base", "student", "seeds", "corrections", "correction_share",
          "argmax_agree_corrected", "prob_expert_action_corrected", "argmax_agree_kept",
          "prob_expert_action_kept"]


def measure(preset: str, expert_base: Path, students: list[Path], seeds: list[int]
            ) -> list[dict[str, object]]:
    config = ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0)
    base = load_policy(expert_base, config, deterministic=False)
    config = observed_config(base, config)
    expert = RolloutScheduler(base, battery_value=battery_value_of(base, config, [700, 701]))
    models = [load_policy(p, config, deterministic=False).policy for p in students]
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=seeds)
    expert.reset(len(seeds), seeds=seeds, config=config)
    tallies = [{"corr": [], "kept": []} for _ in students]
    for _ in range(config.horizon):
        obs, masks = sim.observe(), sim.action_masks()
        actions = expert.act(obs, sim)
        base_p = base_probabilities(base.policy, obs, masks)
        corrected = expert.last_improved & (base_p.argmax(-1) != actions)
        kept = expert.last_improved & ~corrected
        for model, tally in zip(models, tallies):
            p = base_probabilities(model, obs, masks)
            hit = p.argmax(-1) == actions
            prob = np.take_along_axis(p, actions[..., None], -1)[..., 0]
            tally["corr"].append(np.stack([hit[corrected], prob[corrected]], 1))
            tally["kept"].append(np.stack([hit[kept], prob[kept]], 1))
        sim.step(actions)
    rows = []
    for path, tally in zip(students, tallies):
        corr, kept = np.concatenate(tally["corr"]), np.concatenate(tally["kept"])
        rows.append({"preset": preset, "expert_base": expert_base.stem, "student": path.stem,
                     "seeds": f"{seeds[0]}-{seeds[-1]}", "corrections": len(corr),
                     "correction_share": round(len(corr) / (len(corr) + len(kept)), 4),
                     "argmax_agree_corrected": round(float(corr[:, 0].mean()), 4),
                     "prob_expert_action_corrected": round(float(corr[:, 1].mean()), 4),
                     "argmax_agree_kept": round(float(kept[:, 0].mean()), 4),
                     "prob_expert_action_kept": round(float(kept[:, 1].mean()), 4)})
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", required=True)
    p.add_argument("--expert-base", type=Path, required=True)
    p.add_argument("--students", type=Path, nargs="+", required=True)
    p.add_argument("--seeds", default="800-803", help="held-out fields (no training, no tuning)")
    p.add_argument("--out", type=Path, default=Path("results/expert_agreement"))
    args = p.parse_args(argv)
    th.set_num_threads(1)
    try:
        rows = measure(args.preset, args.expert_base, args.students, parse_seeds(args.seeds))
    except ValueError as err:
        print(f"expert_agreement.py: error: {err}", file=sys.stderr)
        return 2
    csv_path = args.out.with_suffix(".csv")
    old = list(csv.DictReader(csv_path.open())) if csv_path.exists() else []
    old = [r for r in old if not (r["preset"] == args.preset
                                  and r["expert_base"] == args.expert_base.stem)]
    atomic_write_csv(csv_path, [*old, *rows], FIELDS)
    lines = ["# How much of the rollout expert's corrections a student takes in", "",
             "Written by `scripts/expert_agreement.py` from `expert_agreement.csv`. The expert "
             "(rollout over `expert_base`, complete information) plays held-out fields; on the "
             "UAV-slots where a rollout ran, a *correction* is a chosen action other than the "
             "base's most probable one. For each student: how often its most probable action "
             "is the expert's (argmax agrees) and the probability it gives that action, on the "
             "corrections and on the rollout decisions that kept the base's choice.", "",
             "| preset | expert over | student | fields | corrections | share of rollout "
             "decisions | argmax agrees (corrections) | p(expert's action) (corrections) | "
             "argmax agrees (kept) | p (kept) |", "|---|---|---|---|---:|---:|---:|---:|---:|"
             "---:|"]
    for r in [*old, *rows]:
        lines.append(f"| {r['preset']} | `{r['expert_base']}` | `{r['student']}` | "
                     f"{r['seeds']} | {r['corrections']} | {r['correction_share']} | "
                     f"{r['argmax_agree_corrected']} | {r['prob_expert_action_corrected']} | "
                     f"{r['argmax_agree_kept']} | {r['prob_expert_action_kept']} |")
    atomic_write_text(args.out.with_suffix(".md"), "\n".join(lines) + "\n")
    for r in rows:
        print(r)
    return 0


if __name__ == "__main__":
    sys.exit(main())

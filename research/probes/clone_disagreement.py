"""How often does a clone, acting on its own, choose other than its teacher would?

The clone (a shipped card, sampled as its card says) executes every action; at each slot its
complete-information teacher labels the same state, told what was executed last slot as DAgger
tells it (``warm_start.tell_teacher``). The share of UAV-slots where the two differ is the
clone's closed-loop error rate, the ε of ``teacher_noise.py``; it is split by whether the
teacher's label repeats the UAV's previous executed action (``hold``) or changes it
(``switch``). Each card is measured on its own observation (``observed_config``).

Run: ``python research/probes/clone_disagreement.py --pairs
policies/mlp_dagger-paper-uniform-U12-k1.zip=epg
policies/compared/mlp_dagger-raster-paper-uniform-U12-k1.zip=epg-raster --seeds 520-527
--out research/results/2026-12-18/clone_disagreement_uniform.yml``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.runner import parse_seeds
from uavsb3.schedulers import VARIANTS, make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import read_card, with_card_window
from uavsb3.training.warm_start import tell_teacher

KINDS = ("REST", "SERVE", "CHARGE", "FLY")  # action ids 0, 1, 2 and 3-10


def disagreement(card: str, teacher_name: str, config: ScenarioConfig,
                 seeds: list[int]) -> dict:
    """The clone's closed-loop disagreement with its teacher on ``seeds`` (see the doc)."""
    # A card trained with a wider window is measured with it (same fields, same rules).
    config = with_card_window(read_card(card), config)
    student = load_policy(card, config)
    config = observed_config(student, config)
    teacher = make_scheduler(teacher_name)
    E = len(seeds)
    sim = UAVSim(config, n_envs=E)
    sim.reset(seeds=seeds)
    student.reset(E, seeds=seeds, config=config)
    teacher.reset(E, seeds=seeds, config=config)
    previous = np.zeros((E, config.n_uavs), dtype=np.int64)  # REST before the first slot
    differ = hold_differ = holds = 0
    kinds = np.zeros((4, 4), dtype=np.int64)  # label kind x executed kind (REST/SERVE/CHARGE/FLY)
    obs = sim.observe()
    for _ in range(config.horizon):
        label = np.asarray(teacher.act(obs, sim), dtype=np.int64)
        executed = np.asarray(student.act(obs, sim), dtype=np.int64)
        hold = label == previous
        differ += int((label != executed).sum())
        hold_differ += int(((label != executed) & hold).sum())
        holds += int(hold.sum())
        np.add.at(kinds, (np.minimum(label, 3), np.minimum(executed, 3)), 1)
        tell_teacher(teacher, executed)
        sim.step(executed)
        previous = executed
        obs = sim.observe()
    total = E * config.n_uavs * config.horizon
    switches = total - holds
    return {"card": card, "teacher": teacher_name,
            "disagreement": round(differ / total, 5),
            "on_hold_labels": round(hold_differ / max(holds, 1), 5),
            "on_switch_labels": round((differ - hold_differ) / max(switches, 1), 5),
            "switch_share": round(switches / total, 5),
            # share of all UAV-slots by (teacher's kind, clone's kind), where they differ
            "by_kind": {f"{KINDS[i]}->{KINDS[j]}": round(int(kinds[i, j]) / total, 5)
                        for i in range(4) for j in range(4) if i != j and kinds[i, j]},
            "coverage": round(float(np.mean([sim.episode_metrics(e)["coverage_ratio"]
                                             for e in range(E)])), 4)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--pairs", nargs="+", required=True, metavar="CARD=TEACHER",
                   help=f"a shipped card and its teacher (epg, {', '.join(VARIANTS)})")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="520-527")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    rows = []
    for pair in args.pairs:
        card, sep, teacher = pair.rpartition("=")
        if not sep or teacher not in ("epg", *VARIANTS):
            raise SystemExit(f"--pairs: expected CARD=TEACHER with a teacher of epg, "
                             f"{', '.join(VARIANTS)}, got {pair!r}")
        start = time.time()
        rows.append({**disagreement(card, teacher, config, seeds),
                     "wall_s": round(time.time() - start, 1)})
        print(rows[-1], flush=True)
    atomic_write_yaml(args.out, {"preset": args.preset, "n_uavs": args.n_uavs,
                                 "charge_kj": args.charge_kj, "seeds": args.seeds,
                                 "rows": rows})


if __name__ == "__main__":
    main()

"""How a method's servers stand: co-located pairs or overlapping offsets.

On uniform demand 2 a cell is satisfied by two servers whose disks (21 cells) both hold it, so
two servers on one cell satisfy 21 cells and two servers one cell apart only their overlap
(16). Per slot, over ``--seeds``: UAVs serving, serving UAVs that share their cell with another
server, satisfied cells, and the FLY and REST shares. Methods: EPG variants by name, or
shipped cards (each acts on its own observation). Printed and written to ``--out`` (YAML).

Run: ``python research/probes/formation.py --methods epg epg-raster epg-lookahead
policies/mlp_dagger-paper-uniform-U12-k1.zip --seeds 520-523
--out research/results/2026-12-18/formation_uniform.yml``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.core.sim import REST, SERVE, UAVSim
from uavsb3.evaluation import parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import card_preset_config, read_card


def scheduler_and_config(method: str, base: ScenarioConfig):
    if method.endswith(".zip"):
        config = card_preset_config(read_card(Path(method)))
        scheduler = load_policy(method, config)
        return scheduler, observed_config(scheduler, config)
    return make_scheduler(method), base


def formation(method: str, base: ScenarioConfig, seeds: list[int]) -> dict[str, float]:
    scheduler, config = scheduler_and_config(method, base)
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=seeds)
    scheduler.reset(len(seeds), seeds=seeds, config=config)
    disks = sim.geometry.serve_table.astype(np.int64)
    serving, paired, satisfied, fly, rest = [], [], [], [], []
    for _ in range(config.horizon):
        actions = scheduler.act(sim.observe(), sim)
        serve = actions == SERVE
        for e in range(len(seeds)):
            cells = sim.cell[e][serve[e]]
            _, counts = np.unique(cells, return_counts=True)
            servers = disks[cells].sum(axis=0)
            serving.append(serve[e].sum())
            paired.append(counts[counts >= 2].sum())
            satisfied.append(((servers >= sim.demand[e]) & (sim.demand[e] > 0)).sum())
        fly.append((actions >= 3).mean())
        rest.append((actions == REST).mean())
        sim.step(actions)
    return {"serving": float(np.mean(serving)), "serving_on_a_shared_cell": float(np.mean(paired)),
            "satisfied_cells": float(np.mean(satisfied)), "share_fly": float(np.mean(fly)),
            "share_rest": float(np.mean(rest))}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--methods", nargs="+", required=True)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="520-523")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    seeds = parse_seeds(args.seeds)
    base = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    rows = {}
    for method in args.methods:
        rows[method] = {k: round(v, 4) for k, v in formation(method, base, seeds).items()}
        print(method, rows[method], flush=True)
    atomic_write_yaml(args.out, {"preset": args.preset, "n_uavs": args.n_uavs,
                                 "charge_kj": args.charge_kj, "seeds": args.seeds,
                                 "per_slot_means": rows})


if __name__ == "__main__":
    main()

"""How the rollout over EPG's cost per field-slot changes with the fields of one batch.

The 2026-12-24 DAgger run at U = 24 labelled 8 fields a round in 115 s but had not finished
round 0 of 36 fields after 27 minutes, which read as a cost that grows faster than the
fields. This probe times the two pieces on the same machine in one run, interleaved:
``EPGRolloutScheduler.act`` alone (slots 5-14 of an episode) and DAgger's ``collect`` of
short episodes (``horizon`` slots), at each batch size, and prints milliseconds per
field-slot. Its defaults are the DAgger teacher's (``make_scheduler("epg_rollout")``).

Run: ``python research/probes/epg_rollout_batch_cost.py --fields 4 8 16 36
> research/results/2026-12-24/epg_rollout_batch_cost.txt``
"""

from __future__ import annotations

import argparse
import time

import torch as th

from uavsb3 import ScenarioConfig
from uavsb3.core import UAVSim
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.warm_start import collect


def act_ms(config: ScenarioConfig, n_fields: int, warm: int = 5, slots: int = 10) -> float:
    """Milliseconds per field-slot of ``act`` on slots ``warm`` .. ``warm + slots``."""
    seeds = list(range(9600, 9600 + n_fields))
    sim = UAVSim(config, n_fields)
    sim.reset(seeds=seeds)
    planner = EPGRolloutScheduler()
    planner.reset(n_fields, seeds=seeds, config=config)
    for _ in range(warm):
        sim.step(planner.act(None, sim))
    t0 = time.perf_counter()
    for _ in range(slots):
        sim.step(planner.act(None, sim))
    return (time.perf_counter() - t0) / (slots * n_fields) * 1e3


def collect_ms(config: ScenarioConfig, n_fields: int, policy) -> float:
    """Milliseconds per field-slot of DAgger's ``collect`` (the planner executes)."""
    t0 = time.perf_counter()
    collect(policy, EPGRolloutScheduler(), config, list(range(9600, 9600 + n_fields)),
            beta=1.0, chunk=config.horizon)
    return (time.perf_counter() - t0) / (config.horizon * n_fields) * 1e3


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fields", type=int, nargs="+", default=[4, 8, 16, 36])
    p.add_argument("--n-uavs", type=int, default=24)
    p.add_argument("--horizon", type=int, default=50, help="slots of collect's episodes")
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    th.set_num_threads(1)
    full = ScenarioConfig.preset("paper-uniform", n_uavs=args.n_uavs, charge_kj=1.0)
    short = student_config(full.replace(horizon=args.horizon))
    policy = build_student("mlp", short, seed=0).policy
    print(f"U = {args.n_uavs}, paper-uniform, k = 1; ms per field-slot, repeats interleaved")
    print(f"| fields | act (slots 5-14) | collect (T = {args.horizon}) |")
    print("|---:|---:|---:|")
    for _ in range(args.repeats):
        for n in args.fields:
            print(f"| {n} | {act_ms(full, n):.1f} | {collect_ms(short, n, policy):.1f} |",
                  flush=True)


if __name__ == "__main__":
    main()

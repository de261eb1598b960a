"""Write a GIF of one episode under a scheduler.

    uavsb3 render --preset paper-uniform --n-uavs 12 --slots 60 \
        --scheduler random --out results/demo/episode.gif

``python scripts/render_episode.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from uavsb3.core import UAVSim
from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.render import render_ansi, write_episode_gif
from uavsb3.schedulers import make_scheduler

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), write the GIF; the exit code (0)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--slots", type=int, default=60, help="slots to render")
    p.add_argument("--every", type=int, default=1, help="render every k-th slot")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scheduler", default="random",
                   help="random | serve | greedy | epg")
    p.add_argument("--fps", type=float, default=5.0)
    p.add_argument("--out", type=Path, default=Path("results/demo/episode.gif"))
    p.add_argument("--ansi", action="store_true", help="also print the last frame as text")
    args = p.parse_args(argv)
    if args.slots < 1 or args.every < 1:
        p.error("--slots and --every must be >= 1")

    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    sim = UAVSim(config, n_envs=1)
    sim.reset(seeds=[args.seed])
    frames = write_episode_gif(sim, _scheduler(args.scheduler, sim, args.seed), args.out,
                       args.slots, every=args.every, fps=args.fps)
    if args.ansi:
        print(render_ansi(sim))
    print(f"wrote {args.out} ({len(frames)} frames)")
    return 0


def _scheduler(name: str, sim: UAVSim, seed: int):
    rng = np.random.default_rng(seed)
    shape = (sim.n_envs, sim.n_uavs)
    if name == "random":
        return lambda obs: rng.integers(0, 11, size=shape)
    if name == "serve":
        return lambda obs: np.ones(shape, dtype=np.int64)
    sched = make_scheduler(name)
    sched.reset(sim.n_envs, [seed], sim.config)
    return lambda obs: sched.act(obs, sim)


if __name__ == "__main__":
    sys.exit(main())

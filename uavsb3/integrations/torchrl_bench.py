"""Step rate of the TorchRL faces, side by side in one process (docs/marl_libraries.md).

``python -m uavsb3.integrations.torchrl_bench --n-uavs 12 --slots 300`` prints a Markdown
table of UAV-steps per second, random valid actions (each env's masked action spec), for:
the bare PettingZoo ``ParallelEnv`` loop (no TorchRL), TorchRL's ``PettingZooWrapper`` over it,
and the native batched :class:`~uavsb3.integrations.torchrl.UAVTorchRLEnv` at each
``--n-envs``; then each TorchRL face's rate over the wrapper's. All are timed in the same run,
one after the other, so other load on the machine slows them alike.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Sequence

import numpy as np
import pettingzoo
import torch

from uavsb3.integrations.torchrl import UAVTorchRLEnv, make_pettingzoo_env

__all__ = ["bench", "main"]


def _rate(fn, uav_steps: int) -> float:
    start = time.perf_counter()
    fn()
    return uav_steps / (time.perf_counter() - start)


def bench(n_uavs: int = 12, slots: int = 300, n_envs: Sequence[int] = (1, 16),
          preset: str = "paper-uniform", seed: int = 0) -> list[dict[str, object]]:
    """UAV-steps per second of each face (rows: ``face``, ``n_envs``, ``uav_steps_per_s``).

    :param n_uavs: swarm size U; ``slots``: steps timed per face (after one warm-up reset).
    :param n_envs: the native env's batch sizes to time.
    """
    env_id = f"uavsb3/{preset}-v0"
    rows = []
    pz = pettingzoo.make("parallel", env_id, n_uavs=n_uavs)
    _, infos = pz.reset(seed=seed)
    rng = np.random.default_rng(seed)

    def bare() -> None:
        nonlocal infos
        for _ in range(slots):
            acts = {a: int(rng.choice(np.flatnonzero(infos[a]["action_mask"])))
                    for a in pz.agents}
            _, _, _, trunc, infos = pz.step(acts)
            if any(trunc.values()):
                _, infos = pz.reset()

    rows.append({"face": "PettingZoo ParallelEnv loop (no TorchRL)", "n_envs": 1,
                 "uav_steps_per_s": _rate(bare, slots * n_uavs)})
    wrapped = make_pettingzoo_env(env_id, seed=seed, n_uavs=n_uavs)
    wrapped.reset()
    rows.append({"face": "TorchRL PettingZooWrapper", "n_envs": 1, "uav_steps_per_s": _rate(
        lambda: wrapped.rollout(slots, break_when_any_done=False), slots * n_uavs)})
    for e in n_envs:
        native = UAVTorchRLEnv(preset, n_envs=e, seed=seed, n_uavs=n_uavs)
        native.reset()
        rows.append({"face": "native UAVTorchRLEnv", "n_envs": e, "uav_steps_per_s": _rate(
            lambda native=native: native.rollout(slots, break_when_any_done=False),
            slots * n_uavs * e)})
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="uavsb3.integrations.torchrl_bench", description=__doc__)
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--slots", type=int, default=300)
    p.add_argument("--n-envs", type=int, nargs="+", default=[1, 16])
    p.add_argument("--preset", default="paper-uniform")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    rows = bench(args.n_uavs, args.slots, args.n_envs, args.preset)
    wrapper = rows[1]["uav_steps_per_s"]
    print(f"U = {args.n_uavs}, {args.slots} slots per face, {args.preset}; "
          f"{platform.machine()}, Python {platform.python_version()}, torch "
          f"{torch.__version__}, 1 torch thread\n")
    print("| face | n_envs | UAV-steps/s | × wrapper |")
    print("|---|---:|---:|---:|")
    for row in rows:
        print(f"| {row['face']} | {row['n_envs']} | {row['uav_steps_per_s']:,.0f} | "
              f"{row['uav_steps_per_s'] / wrapper:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Fine-tune a saved feed-forward clone (a ``scripts/imitate.py`` run folder) with PPO.

Writes ``<out>/`` (``finetune.yml`` with the clone's and the fine-tuned policy's coverage on
the monitoring seeds as UAV-steps go by, ``model.zip``, ``best_model.zip``, ``config.yml``,
``summary.yml``, TensorBoard logs). With ``--demos`` the teacher stays in the loop:
teacher-labelled states (its own trajectories and the clone's,
:func:`uavsb3.training.imitation.demonstrations`) are :class:`MaskablePPODemo`'s
demonstration loss.

Example::

    uavsb3 finetune --run runs/imitate/mlp-uniform --timesteps 3000000 \\
        --critic-warmup 1000000 --reward team --demos --out runs/finetune/mlp-uniform-demo

``python scripts/finetune.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch as th
import yaml

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.evaluation import parse_seeds
from uavsb3.training.imitation import FINETUNE_REWARDS, demonstrations, finetune
from uavsb3.training.run import parse_set

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", type=Path, required=True, help="an imitation run folder")
    p.add_argument("--timesteps", type=float, required=True, help="UAV-steps of fine-tuning")
    p.add_argument("--critic-warmup", type=float, default=0,
                   help="UAV-steps of PPO with the actor frozen first")
    p.add_argument("--reward", choices=sorted(FINETUNE_REWARDS), default="team")
    p.add_argument("--demos", action="store_true",
                   help="keep the teacher in the loop (demonstration loss)")
    p.add_argument("--demo-fields", type=int, default=36, help="fields per demonstration set")
    p.add_argument("--demo-betas", type=float, nargs="+", default=[1.0, 0.5, 0.25],
                   help="one demonstration set per beta (EPG's action executed with this "
                        "probability, else the clone's); the default mirrors DAgger rounds 0-2")
    p.add_argument("--monitor-seeds", default="500-503")
    p.add_argument("--monitor-every", type=float, default=500_000)
    p.add_argument("--n-envs", type=int, default=16, help="fields stepped together")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="MaskablePPODemo arguments, e.g. learning_rate=1e-4 demo_coef=0.5")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    try:
        th.set_num_threads(1)
        record = yaml.safe_load((args.run / "config.yml").read_text())
        config = ScenarioConfig.from_dict(record["scenario"])
        clone = algo_class(record["algo"]).load(args.run / "model.zip", device="cpu")
        demos = None
        if args.demos:
            demos = demonstrations(clone.policy, config, teacher=record.get("teacher", "epg"),
                                   betas=args.demo_betas, n_envs=args.demo_fields,
                                   seed=args.seed)
        finetune(clone, config, args.out, demos, int(args.timesteps), reward=args.reward,
                 critic_warmup=int(args.critic_warmup),
                 monitor_seeds=parse_seeds(args.monitor_seeds),
                 monitor_every=int(args.monitor_every), n_envs=args.n_envs, seed=args.seed,
                 hyperparams=parse_set(args.set))
    except (OSError, ValueError, TypeError, KeyError) as err:
        print(f"finetune.py: error: {err}", file=sys.stderr)
        return 2
    print(f"run folder: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Clone a teacher (EPG or greedy) into a shared student policy by DAgger; write a run folder.

The run folder (``config.yml``, ``warm_start.yml`` with the clone's coverage after every round
on the monitoring seeds, ``summary.yml``, ``model.zip``) ships with ``scripts/ship_policy.py``
(``uavsb3 imitate``; ``scripts/imitate.py`` runs the same command from a checkout).
Students: ``mlp``, ``cnn``, ``lstm``, ``dual`` (:data:`uavsb3.training.imitation.STUDENTS`).

Example (about 7 minutes on one core)::

    uavsb3 imitate --student mlp --preset paper-uniform --n-uavs 12 --charge-kj 1 \\
        --rounds 4 --n-envs 36 --out runs/imitate/mlp-uniform
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.evaluation import parse_seeds
from uavsb3.training.imitation import (
    FINETUNE_REWARDS,
    RECIPE_DAGGER,
    RECURRENT_EPOCH_SAMPLES,
    STUDENTS,
    finetune,
    imitate,
    recipe_dagger,
)
from uavsb3.training.run import parse_set
from uavsb3.training.warm_start import TEACHERS, DaggerSettings, TeacherData


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--student", choices=sorted(STUDENTS), required=True)
    p.add_argument("--teacher", default="epg",
                   help=f"one of {', '.join(TEACHERS)}, or a shipped policy's .zip to distil "
                        "(its whole action distribution is the target)")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--train-n-uavs", type=int, nargs="+", default=[], metavar="U",
                   help="train on --n-envs fields of each of these swarm sizes a round (mixed "
                        "U; the clone is monitored at the smallest, middle and largest)")
    p.add_argument("--rounds", type=int, default=RECIPE_DAGGER["rounds"],
                   help="DAgger rounds after the cloning round")
    p.add_argument("--n-envs", type=int, default=RECIPE_DAGGER["n_envs"],
                   help="fields (episodes) per round")
    p.add_argument("--epochs-first", type=int, default=RECIPE_DAGGER["epochs_first"])
    p.add_argument("--epochs", type=int, default=RECIPE_DAGGER["epochs"])
    p.add_argument("--epoch-samples", type=int, default=None,
                   help="samples drawn per epoch from the aggregated data (0: all; default: "
                        f"all for a feed-forward student, {RECURRENT_EPOCH_SAMPLES} for a "
                        "recurrent one)")
    p.add_argument("--seed", type=int, default=RECIPE_DAGGER["seed"],
                   help="seeds the training fields and torch")
    p.add_argument("--monitor-seeds", default="500-503",
                   help="the clone is measured here after every round")
    p.add_argument("--scenario-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="ScenarioConfig fields over the preset's, e.g. obs_neighbours=true "
                        "(an observation option: docs/obs.md §7)")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="more DaggerSettings fields, e.g. chunk=50 burn_in=10")
    p.add_argument("--policy-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="policy_kwargs over the student's defaults, e.g. lstm_hidden_size=128")
    p.add_argument("--out", type=Path, required=True, help="the run folder")
    p.add_argument("--finetune", type=float, default=0,
                   help="then fine-tune the clone with PPO for this many UAV-steps (into "
                        "<out>/finetune; feed-forward students)")
    p.add_argument("--finetune-reward", choices=sorted(FINETUNE_REWARDS), default="team")
    p.add_argument("--critic-warmup", type=float, default=0,
                   help="UAV-steps of PPO with the actor frozen before fine-tuning")
    p.add_argument("--no-demos", action="store_true",
                   help="fine-tune without the DAgger data as demonstration loss")
    p.add_argument("--finetune-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="MaskablePPODemo arguments, e.g. learning_rate=1e-4 demo_coef=0.5")
    p.add_argument("--monitor-every", type=float, default=500_000)
    args = p.parse_args(argv)
    try:
        config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj,
                                       **parse_set(args.scenario_set))
        settings = DaggerSettings(rounds=args.rounds, n_envs=args.n_envs,
                                  epochs_first=args.epochs_first, epochs=args.epochs,
                                  epoch_samples=(recipe_dagger(args.student)["epoch_samples"]
                                                 if args.epoch_samples is None
                                                 else args.epoch_samples), seed=args.seed,
                                  n_uavs=tuple(args.train_n_uavs),
                                  **parse_set(args.set))
        parts: list = []
        monitor = parse_seeds(args.monitor_seeds)
        run = imitate(args.student, config, args.out, teacher=args.teacher, settings=settings,
                      monitor_seeds=monitor, preset=args.preset, seed=args.seed,
                      argv=sys.argv if argv is None else argv, parts=parts,
                      policy_kwargs=parse_set(args.policy_set))
        if args.finetune > 0:
            record = yaml.safe_load((run / "config.yml").read_text())
            clone = algo_class(record["algo"]).load(run / "model.zip", device="cpu")
            demos = None if args.no_demos else TeacherData.concat(parts)
            parts.clear()
            finetune(clone, ScenarioConfig.from_dict(record["scenario"]), run / "finetune",
                     demos, int(args.finetune), reward=args.finetune_reward,
                     critic_warmup=int(args.critic_warmup), monitor_seeds=monitor,
                     monitor_every=int(args.monitor_every), seed=args.seed,
                     hyperparams=parse_set(args.finetune_set))
    except (ValueError, TypeError) as err:
        print(f"imitate.py: error: {err}", file=sys.stderr)
        return 2
    print(f"run folder: {run}")
    return 0

"""Train and ship policies: one job per (preset, k, algo), each a policy + card in --out.

Each job trains by its recipe (``--recipe rl``: ``uavsb3.training.run.train`` with the
algorithm's recipe hyperparameters, ``uavsb3/hyperparams/<algo>_recipe.yml``) and ships the run
as ``scripts/ship_policy.py`` does: ``<out>/<algo>-<preset>-U<n>-k<k>.zip`` plus its card,
measured through ``load_policy`` on evaluation seeds 9000-9039 beside EPG and greedy; both
files are written atomically as each job finishes. ``--backend local`` runs the jobs here one
after another; ``--backend ray`` runs each as a Ray task (``pip install -e '.[ray]'``; a local
Ray by default, ``--ray-address`` for a cluster). Run folders stay under ``--runs-root``.

``uavsb3-ship`` (installed by ``pip install -e .``), or ``python scripts/ship_policies.py`` from
a checkout. Example (the A2CLSTM policies of Fig. 2 and Fig. 3 at k = 1, in parallel on a
local Ray)::

    uavsb3-ship --preset paper-uniform paper-clustered --k 1 \\
        --algo a2c_lstm --backend ray --timesteps 3000000 --out policies/
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uavsb3.core.config import PRESETS
from uavsb3.evaluation import parse_seeds
from uavsb3.training.cli import positive_float, positive_int
from uavsb3.training.run import parse_set
from uavsb3.training.ship import BACKENDS, RECIPES, SHIPPABLE, ShipJob, run_ship_jobs


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", nargs="+", required=True, choices=sorted(PRESETS))
    p.add_argument("--k", nargs="+", required=True, type=positive_float, metavar="K",
                   help="charging rates k_u (kJ/slot)")
    p.add_argument("--algo", nargs="+", required=True, choices=sorted(SHIPPABLE))
    p.add_argument("--recipe", default="rl", choices=sorted(RECIPES),
                   help="how each job trains (default rl: train() with the recipe "
                        "hyperparameters)")
    p.add_argument("--backend", default="local", choices=BACKENDS)
    p.add_argument("--ray-address", help="ray.init(address=...) (default: a local Ray)")
    p.add_argument("--cpus-per-job", type=positive_float, default=1.0,
                   help="Ray num_cpus of each job (default 1: one torch thread)")
    p.add_argument("--timesteps", type=positive_int,
                   help="UAV-steps per job (default: the recipe's n_timesteps)")
    p.add_argument("--seed", type=int, default=500_000)
    p.add_argument("--n-uavs", type=positive_int, default=12, help="U of training (12)")
    p.add_argument("--horizon", type=positive_int,
                   help="slots per episode, training and evaluation (default: the preset's)")
    p.add_argument("--n-envs", type=positive_int, help="physical training envs")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="hyperparameter or scenario.<field> override, as scripts/train.py")
    p.add_argument("--eval-seeds", default="9000-9039", help="the cards' evaluation seeds")
    p.add_argument("--sizes", type=positive_int, nargs="*", default=[], metavar="U",
                   help="also measure each policy and EPG at these swarm sizes")
    p.add_argument("--size-seeds", default="9000-9009", help="seeds of the --sizes rows")
    p.add_argument("--deterministic", action="store_true",
                   help="the cards say argmax (default: DRQN argmax, the others sample)")
    p.add_argument("--runs-root", type=Path, default=Path("runs/ship"))
    p.add_argument("--out", type=Path, default=Path("policies"))
    return p


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the jobs; 1 if one failed, else 0."""
    p = parser()
    args = p.parse_args(argv)
    try:
        sets = parse_set(args.sets)
        jobs = [ShipJob(preset=preset, charge_kj=k, algo=algo, recipe=args.recipe,
                        timesteps=args.timesteps, seed=args.seed, n_uavs=args.n_uavs,
                        horizon=args.horizon, n_envs=args.n_envs, sets=sets,
                        eval_seeds=tuple(parse_seeds(args.eval_seeds)),
                        size_n_uavs=tuple(args.sizes),
                        size_seeds=tuple(parse_seeds(args.size_seeds)),
                        deterministic=args.deterministic or None, runs_root=str(args.runs_root))
                for preset in args.preset for k in args.k for algo in args.algo]
    except ValueError as err:
        p.error(str(err))
    print(f"{len(jobs)} job(s), backend {args.backend}: "
          + ", ".join(job.policy_name for job in jobs), flush=True)

    def report(summary: dict) -> None:
        if summary["error"] is not None:
            print(f"{summary['name']}: FAILED\n{summary['error']}", file=sys.stderr, flush=True)
            return
        cov, base = summary["coverage"], summary["baselines"]
        print(f"{summary['zip_path']}: coverage {cov['mean']} {cov['ci95']} | EPG "
              f"{base['epg']['mean']} | greedy {base['greedy']['mean']} | trained "
              f"{summary['train_s']} s on {summary['host']} ({summary['run_dir']})", flush=True)

    try:
        results = run_ship_jobs(jobs, args.out, backend=args.backend,
                                ray_address=args.ray_address, cpus_per_job=args.cpus_per_job,
                                on_result=report)
    except ValueError as err:
        print(f"{p.prog}: error: {err}", file=sys.stderr)
        return 2
    failed = [r["name"] for r in results if r["error"] is not None]
    if failed:
        print(f"{p.prog}: {len(failed)} of {len(jobs)} job(s) failed: {failed}",
              file=sys.stderr)
        return 1
    return 0

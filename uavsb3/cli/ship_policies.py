"""Train and ship policies: a learned family's recipe from EPG, or one job per (preset, k, algo).

``--recipe FAMILY`` (one of ``mlp_dagger``, ``mlp_exit``, ``dual_dagger``, ``dual_exit``,
``drqn``, ``a2c_lstm``) runs that family's recipe file (``uavsb3/hyperparams/recipes/``) for
each (preset, k) at one swarm size (``--n-uavs 12``) or across sizes (``--train-n-uavs
4-40``): every stage from EPG, resumable (the same command, started again, reuses the finished
stages and reruns a killed one from its seed), each shipped card with its provenance
(:mod:`uavsb3.training.recipes`). ``--adopt`` then pairs each shipped card with the card the
manifest uses for its cell on the evaluation seeds and replaces it where it is not worse
(:func:`uavsb3.training.recipes.adopt`)::

    uavsb3-ship --recipe dual_exit --preset paper-uniform --k 1 --n-uavs 12 --adopt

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
import time
from pathlib import Path

from uavsb3.core.config import PRESETS
from uavsb3.evaluation import parse_seeds
from uavsb3.schedulers.manifest import parse_sizes
from uavsb3.training.cli import positive_float, positive_int
from uavsb3.training.recipes import FAMILIES, RecipeCell, adopt, run_recipe_cells
from uavsb3.training.run import parse_set
from uavsb3.training.ship import (
    BACKENDS,
    MIXED_SIZE_ROWS,
    RECIPES,
    SHIPPABLE,
    ShipJob,
    run_ship_jobs,
    size_rows_wanted,
)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", nargs="+", required=True, choices=sorted(PRESETS))
    p.add_argument("--k", nargs="+", required=True, type=positive_float, metavar="K",
                   help="charging rates k_u (kJ/slot)")
    p.add_argument("--algo", nargs="+", choices=sorted(SHIPPABLE),
                   help="with --recipe rl/imitate/dqfd/dqfd_dagger: the algorithms to train")
    p.add_argument("--recipe", default="rl", choices=[*FAMILIES, *sorted(RECIPES)],
                   help="a learned family (its recipe file builds it from EPG, every stage), "
                        "or how each --algo job trains (default rl: train() with the recipe "
                        "hyperparameters)")
    p.add_argument("--train-n-uavs", metavar="A-B",
                   help="with a family recipe: its mixed-U cell (e.g. 4-40) instead of "
                        "--n-uavs")
    p.add_argument("--adopt", action="store_true",
                   help="with a family recipe: pair each shipped card with the manifest's card "
                        "of that name on --eval-seeds and replace it where it is not worse")
    p.add_argument("--last-only", action="store_true",
                   help="with a family recipe: ship only the family's own card, not the earlier "
                        "stages that are other families' cards")
    p.add_argument("--stage-cache", type=Path, default=None,
                   help="with a family recipe: copy each finished stage here and take missing "
                        "ones from here (e.g. policies/stages, committed, so another checkout "
                        "goes on where this one stopped)")
    p.add_argument("--policies", type=Path, default=Path("policies"),
                   help="the shipped policies and their manifest (--adopt)")
    p.add_argument("--pairs-table", type=Path, default=Path("results/rebuild_pairs"),
                   help="--adopt writes its pairs to this .csv/.md")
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
    p.add_argument("--sizes", type=positive_int, nargs="*", default=None, metavar="U",
                   help="also measure each policy and EPG at these swarm sizes (default: "
                        "none; a family recipe's mixed-U cell: "
                        + " ".join(map(str, MIXED_SIZE_ROWS)) + " within --train-n-uavs)")
    p.add_argument("--size-seeds", default="9000-9009", help="seeds of the --sizes rows")
    p.add_argument("--deterministic", action="store_true",
                   help="the cards say argmax (default: DRQN argmax, the others sample)")
    p.add_argument("--runs-root", type=Path, default=None,
                   help="run folders (default runs/ship; a family recipe: runs/recipes)")
    p.add_argument("--out", type=Path, default=None,
                   help="where the cards go (default policies/; a family recipe: "
                        "<runs-root>/<cell>/shipped, then --adopt)")
    return p


def _recipe_main(p: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``--recipe FAMILY``: each (preset, k) cell built by the family's recipe, shipped,
    and with ``--adopt`` paired against the manifest's cards."""
    if args.algo:
        p.error("--algo: a family recipe names its own algorithm; drop --algo")
    try:
        span = None if args.train_n_uavs is None else parse_sizes(args.train_n_uavs,
                                                                  "--train-n-uavs")
        cells = [RecipeCell(preset, k, n_uavs=None if span else args.n_uavs,
                            train_n_uavs=(span[0], span[-1]) if span else None,
                            scenario={"horizon": args.horizon} if args.horizon else {})
                 for preset in args.preset for k in args.k]
    except ValueError as err:
        p.error(str(err))
    runs_root = args.runs_root or Path("runs/recipes")
    status = 0

    def log(line: str) -> None:
        print(f"{time.strftime('%H:%M:%S')} {line}", flush=True)

    kwargs = {"runs_root": runs_root, "out": args.out,
              "eval_seeds": parse_seeds(args.eval_seeds),
              "size_n_uavs": size_rows_wanted(args.sizes, span),
              "size_seeds": parse_seeds(args.size_seeds), "stage_cache": args.stage_cache,
              "last_only": args.last_only,
              "log": log}
    # Each card names its own cell's command line (recipe_command); on Ray the cells train
    # at once, one task each.
    results = run_recipe_cells(args.recipe, cells, backend=args.backend,
                               ray_address=args.ray_address, cpus_per_cell=args.cpus_per_job,
                               **kwargs)
    for cell, result in zip(cells, results):
        if isinstance(result, BaseException):
            print(f"{p.prog}: {cell.label}: error: {result}", file=sys.stderr)
            status = 1
            continue
        if args.adopt:
            try:
                adopt([Path(result["out"]) / f"{name}.zip" for name in result["shipped"]],
                      args.policies, parse_seeds(args.eval_seeds), args.pairs_table, log=log)
            except (ValueError, OSError) as err:
                print(f"{p.prog}: {cell.label}: --adopt: {err}", file=sys.stderr)
                status = 1
    return status


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the jobs; 1 if one failed, else 0."""
    p = parser()
    args = p.parse_args(argv)
    if args.recipe in FAMILIES:
        return _recipe_main(p, args)
    if not args.algo:
        p.error(f"--algo: required with --recipe {args.recipe}")
    if args.train_n_uavs or args.adopt or args.stage_cache or args.last_only:
        p.error("--train-n-uavs / --adopt / --stage-cache / --last-only: only with a family "
                "recipe "
                f"({', '.join(FAMILIES)})")
    args.runs_root = args.runs_root or Path("runs/ship")
    args.out = args.out or Path("policies")
    try:
        sets = parse_set(args.sets)
        jobs = [ShipJob(preset=preset, charge_kj=k, algo=algo, recipe=args.recipe,
                        timesteps=args.timesteps, seed=args.seed, n_uavs=args.n_uavs,
                        horizon=args.horizon, n_envs=args.n_envs, sets=sets,
                        eval_seeds=tuple(parse_seeds(args.eval_seeds)),
                        size_n_uavs=tuple(args.sizes or ()),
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

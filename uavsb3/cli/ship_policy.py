"""Ship a trained run as a policy: ``policies/<name>.zip`` + ``policies/<name>.json``.

The card holds what :func:`uavsb3.load_policy` needs to rebuild the policy without unpickling,
the exact training command, UAV-steps, wall time (warm start included), commit, and the
coverage measured *through* ``load_policy`` on evaluation seeds (never trained or tuned on)
beside EPG and greedy on the same seeds; with ``--n-uavs`` also the coverage at other swarm
sizes beside EPG (the paper's "one shared policy serves any swarm size"). The work is
:func:`uavsb3.training.ship.ship_run`; ``scripts/ship_policies.py`` trains and ships many.

Example::

    uavsb3 ship-run --run runs/a2c_lstm_paper-uniform_... \\
        --name a2c_lstm-paper-uniform-U12-k1 --eval-seeds 9000-9039 --n-uavs 4 8 12 16 24 40

``--policy policies/<name>.zip --n-uavs 4 12 24 40`` measures an already shipped policy at
more swarm sizes and adds those rows to its card (:func:`uavsb3.training.ship.add_size_rows`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uavsb3.training.ship import add_size_rows, ship_run


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--run", type=Path, help="run folder of scripts/train.py")
    what.add_argument("--policy", type=Path,
                      help="a shipped policy's .zip: only add --n-uavs rows to its card")
    p.add_argument("--name", help="policy name (file stem in --out); required with --run")
    p.add_argument("--out", type=Path, default=Path("policies"))
    p.add_argument("--model", default="model.zip", help="file in the run folder to ship")
    p.add_argument("--eval-seeds", default="9000-9039")
    p.add_argument("--n-uavs", type=int, nargs="*", default=[],
                   help="also measure the shipped policy and EPG at these swarm sizes")
    p.add_argument("--size-seeds", default="9000-9009", help="seeds of the --n-uavs rows")
    p.add_argument("--deterministic", action="store_true",
                   help="the card says argmax (default: DRQN argmax, the others sample)")
    args = p.parse_args(argv)
    if args.policy is not None:
        if not args.n_uavs:
            p.error("--policy: give the swarm sizes to add with --n-uavs")
        try:
            add_size_rows(args.policy, args.n_uavs, args.size_seeds,
                          log=lambda line: print(line, flush=True))
        except ValueError as err:
            print(f"ship_policy.py: error: --policy: {err}", file=sys.stderr)
            return 2
        return 0
    if args.name is None:
        p.error("--name is required with --run")
    try:
        card = ship_run(args.run, args.name, args.out, model_file=args.model,
                        eval_seeds=args.eval_seeds, n_uavs=args.n_uavs,
                        size_seeds=args.size_seeds, deterministic=args.deterministic or None,
                        log=lambda line: print(line, flush=True))
    except ValueError as err:
        print(f"ship_policy.py: error: --run: {err}", file=sys.stderr)
        return 2
    coverage, baselines = card["coverage"], card["baselines"]
    print(f"{args.out / f'{args.name}.zip'}: coverage {coverage['mean']} {coverage['ci95']} | "
          f"EPG {baselines['epg']['mean']} | greedy {baselines['greedy']['mean']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Evaluate one scheduler (a baseline or a saved model) through the one evaluation path.

Prints a summary table (mean and 95 % t-interval over the seeds) of coverage, residual
energy, action shares and failure counts, with the certified coverage upper bound
(``uavsb3.bound``, per seed's field) beside it. Run from the repository root:

    .venv/bin/python scripts/evaluate.py --scheduler epg --preset paper-uniform \\
        --n-uavs 12 --charge-kj 1 --seeds 0-9
    .venv/bin/python scripts/evaluate.py --scheduler model --model policies/a2c.zip \\
        --n-uavs 12 --seeds 0-9 --csv results/a2c_u12.csv

``--model`` is loaded by :func:`uavsb3.load_policy` (its card ``<name>.json`` beside the zip,
weights through ``torch.load(weights_only=True)``; nothing in the zip is unpickled). A zip
without a card (a run folder's ``model.zip``) needs ``--trust-pickle --algo ALGO``.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3 import PRESETS, ScenarioConfig
from uavsb3.evaluation import EvaluationResult, evaluate, mean_ci, parse_seeds
from uavsb3.schedulers import SB3Scheduler, Scheduler, make_scheduler
from uavsb3.schedulers.base import ALGOS

SCHEDULERS = ("epg", "greedy", "random", "serve", "model")


def build_config(preset: str, n_uavs: int, charge_kj: float, horizon: int | None
                 ) -> ScenarioConfig:
    overrides: dict[str, Any] = {"n_uavs": n_uavs, "charge_kj": charge_kj}
    if horizon is not None:
        overrides["horizon"] = horizon
    return ScenarioConfig.preset(preset, **overrides)


def build_scheduler(name: str, model: str | None = None, algo: str | None = None,
                    stochastic: bool = False, trust_pickle: bool = False,
                    config: ScenarioConfig | None = None) -> Scheduler:
    """A baseline by name, or ``--model``: by default through :func:`uavsb3.load_policy`
    (weights and card only, nothing unpickled; acts with the card's ``deterministic`` unless
    ``stochastic``); ``trust_pickle`` loads the zip the SB3 way instead (runs its pickles)."""
    if name == "model":
        if model is None:
            raise ValueError("--model: required with --scheduler model")
        if trust_pickle:
            return SB3Scheduler.load(model, algo=algo, deterministic=not stochastic)
        from uavsb3.policy_card import load_policy

        try:
            return load_policy(model, config, deterministic=False if stochastic else None)
        except ValueError as err:
            raise ValueError(f"--model: {err}. A zip without a card can only be loaded the "
                             "SB3 way, which runs the pickles inside it: pass --trust-pickle "
                             "for a file you trust") from None
    return make_scheduler(name)


def bounds_for(result: EvaluationResult) -> np.ndarray | None:
    """The certified bound of each evaluated episode's own field, or None without
    ``uavsb3.bound``."""
    if importlib.util.find_spec("uavsb3.bound") is None:
        return None
    from uavsb3.bound import coverage_upper_bound

    return np.array([coverage_upper_bound(result.config, state=r.initial_state).value
                     for r in result.records])


ROWS = (("coverage_ratio", "coverage", True), ("residual_energy_ratio", "residual energy", True),
        ("share_serve", "share serve", True), ("share_charge", "share charge", True),
        ("share_fly", "share fly", True), ("share_rest", "share rest", True),
        ("no_energy_count", "no-energy / episode", False),
        ("off_grid_count", "off-grid / episode", False),
        ("charge_fail_count", "charge fails / episode", False))


def _fmt(mean: float, lo: float, hi: float, ratio: bool) -> tuple[str, str]:
    if ratio:
        ci = "n/a" if np.isnan(lo) else f"[{lo:.4f}, {hi:.4f}]"
        return f"{mean:.4f}", ci
    ci = "n/a" if np.isnan(lo) else f"[{lo:.1f}, {hi:.1f}]"
    return f"{mean:.1f}", ci


def print_summary(result: EvaluationResult, bounds: np.ndarray | None, title: str,
                  seconds: float) -> None:
    from rich.console import Console
    from rich.table import Table

    summ = result.summary()
    table = Table(title=title)
    table.add_column("metric")
    table.add_column("mean", justify="right")
    table.add_column("95% CI", justify="right")
    for key, label, ratio in ROWS:
        s = summ[key]
        table.add_row(label, *_fmt(s["mean"], s["ci_low"], s["ci_high"], ratio))
    if bounds is None:
        table.add_row("bound", "n/a (uavsb3.bound missing)", "")
    else:
        table.add_row("coverage upper bound", *_fmt(*mean_ci(bounds), True))
        gap = bounds - result.values("coverage_ratio")
        table.add_row("bound - coverage", *_fmt(*mean_ci(gap), True))
    console = Console()
    console.print(table)
    console.print(f"{len(result.records)} episode(s) of T = {result.config.horizon}, "
                  f"U = {result.config.n_uavs}, k = {result.config.charge_kj:g}; "
                  f"{result.scheduler}; {seconds:.1f} s")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", choices=SCHEDULERS, required=True)
    parser.add_argument("--model", help="saved SB3 .zip (with --scheduler model)")
    parser.add_argument("--algo", choices=sorted(ALGOS),
                        help="algorithm class of --model (inferred where unambiguous)")
    parser.add_argument("--stochastic", action="store_true",
                        help="sample the model's actions (default: the card's choice; greedy "
                             "with --trust-pickle)")
    parser.add_argument("--trust-pickle", action="store_true",
                        help="load --model with SB3 (unpickles the zip: trusted files only) "
                             "instead of from its card")
    parser.add_argument("--preset", choices=sorted(PRESETS), default="paper-uniform")
    parser.add_argument("--n-uavs", type=int, default=12)
    parser.add_argument("--charge-kj", type=float, default=1.0)
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5 (one env each)")
    parser.add_argument("--horizon", type=int, default=None, help="T (default: the preset's)")
    parser.add_argument("--csv", type=Path, help="write the per-episode rows here")
    parser.add_argument("--no-bound", action="store_true", help="skip the upper bound")
    args = parser.parse_args(argv)
    try:
        cfg = build_config(args.preset, args.n_uavs, args.charge_kj, args.horizon)
        scheduler = build_scheduler(args.scheduler, args.model, args.algo, args.stochastic,
                                    args.trust_pickle, cfg)
        seeds = parse_seeds(args.seeds)
        if args.csv is not None and args.csv.is_dir():
            raise ValueError(f"--csv: {str(args.csv)!r} is a folder; give a file name")
    except ValueError as err:
        parser.error(str(err))
    start = time.perf_counter()
    result = evaluate(scheduler, cfg, seeds)
    seconds = time.perf_counter() - start
    bounds = None if args.no_bound else bounds_for(result)
    if args.csv is not None:
        result.to_csv(args.csv)
    title = (f"{args.scheduler} on {args.preset}, U={args.n_uavs}, k={args.charge_kj:g}, "
             f"seeds {args.seeds}")
    print_summary(result, bounds, title, seconds)
    if args.csv is not None:
        print(f"per-episode rows: {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

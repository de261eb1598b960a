"""Evaluate one scheduler (a baseline or a saved model) through the one evaluation path.

Prints a summary table (mean and 95 % t-interval over the seeds) of coverage, residual
energy, action shares and failure counts, with the certified coverage upper bound
(``uavsb3.evaluation.bound``, per seed's field) beside it. ``uavsb3-evaluate`` (installed by
``pip install -e .``), or ``python scripts/evaluate.py`` from a checkout; run from the
repository root:

    uavsb3-evaluate --scheduler epg --preset paper-uniform --n-uavs 12 --charge-kj 1 \\
        --seeds 0-9
    uavsb3-evaluate --scheduler model --model policies/a2c.zip --n-uavs 12 --seeds 0-9 \\
        --csv results/a2c_u12.csv
    uavsb3-evaluate --policy policies/a2c.zip --n-uavs 4 8 12 24 40 --seeds 0-4

``--policy`` evaluates a shipped policy (loaded through its card, as ``--model``) at every
``--n-uavs`` beside EPG, greedy and the certified bound on the same seeds, prints one table
and writes one CSV row per (U, method) (default ``results/eval_<policy name>.csv``). The
scenario defaults to the card's (preset, k; U = the training U); a policy whose observation
space, action space or channel layout does not fit the scenario is refused with the reason.

``--model`` is loaded by :func:`uavsb3.load_policy` (its card ``<name>.json`` beside the zip,
weights through ``torch.load(weights_only=True)``; nothing in the zip is unpickled). A zip
without a card (a run folder's ``model.zip``) needs ``--trust-pickle --algo ALGO``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from uavsb3.algorithms.registry import ALGOS
from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.evaluation import EvaluationResult, evaluate, mean_ci, parse_seeds
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.experiments.figures import write_csv
from uavsb3.schedulers import VARIANTS, SB3Scheduler, Scheduler, make_scheduler
from uavsb3.schedulers.card import load_policy, read_card

BASELINES = ("epg", *VARIANTS, "greedy", "random", "serve")
SCHEDULERS = (*BASELINES, "model")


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
        try:
            return load_policy(model, config, deterministic=False if stochastic else None)
        except ValueError as err:
            raise ValueError(f"--model: {err}. A zip without a card can only be loaded the "
                             "SB3 way, which runs the pickles inside it: pass --trust-pickle "
                             "for a file you trust") from None
    return make_scheduler(name)


def bounds_for(result: EvaluationResult) -> np.ndarray:
    """The certified bound of each evaluated episode's own field."""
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
    summ = result.summary()
    table = Table(title=title)
    table.add_column("metric")
    table.add_column("mean", justify="right")
    table.add_column("95% CI", justify="right")
    for key, label, ratio in ROWS:
        s = summ[key]
        table.add_row(label, *_fmt(s["mean"], s["ci_low"], s["ci_high"], ratio))
    if bounds is None:
        table.add_row("bound", "n/a (--no-bound)", "")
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
    """Parse ``argv`` (default ``sys.argv[1:]``), evaluate, print the table; the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--scheduler", choices=SCHEDULERS)
    mode.add_argument("--policy", type=Path,
                      help="shipped policy .zip (with its card .json): evaluate it beside "
                           "EPG, greedy and the bound at each --n-uavs")
    parser.add_argument("--baselines", nargs="*", default=["epg", "greedy"],
                        choices=BASELINES,
                        help="with --policy: the baselines beside it (default epg greedy)")
    parser.add_argument("--model", help="saved SB3 .zip (with --scheduler model)")
    parser.add_argument("--algo", choices=sorted(ALGOS),
                        help="algorithm class of --model (inferred where unambiguous)")
    parser.add_argument("--stochastic", action="store_true",
                        help="sample the model's actions (default: the card's choice; greedy "
                             "with --trust-pickle)")
    parser.add_argument("--trust-pickle", action="store_true",
                        help="load --model with SB3 (unpickles the zip: trusted files only) "
                             "instead of from its card")
    parser.add_argument("--preset", choices=sorted(PRESETS),
                        help="scenario preset (default: the card's with --policy, else "
                             "paper-uniform)")
    parser.add_argument("--n-uavs", type=int, nargs="+",
                        help="U, one or more (default: the card's with --policy, else 12)")
    parser.add_argument("--charge-kj", type=float,
                        help="k in kJ/slot (default: the card's with --policy, else 1)")
    parser.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5 (one env each)")
    parser.add_argument("--horizon", type=int, default=None, help="T (default: the preset's)")
    parser.add_argument("--csv", type=Path, help="write the per-episode rows here")
    parser.add_argument("--no-bound", action="store_true", help="skip the upper bound")
    args = parser.parse_args(argv)
    if args.policy is not None:
        return evaluate_policy(parser, args)
    args.preset = args.preset or "paper-uniform"
    args.charge_kj = 1.0 if args.charge_kj is None else args.charge_kj
    for n_uavs in args.n_uavs or [12]:
        args.n_uavs_one = n_uavs
        _run_scheduler(parser, args)
    return 0


def _run_scheduler(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    try:
        cfg = build_config(args.preset, args.n_uavs_one, args.charge_kj, args.horizon)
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
    csv_path = args.csv
    if csv_path is not None and len(args.n_uavs or [12]) > 1:  # one file per U
        csv_path = csv_path.with_name(f"{csv_path.stem}_U{args.n_uavs_one}{csv_path.suffix}")
    if csv_path is not None:
        result.to_csv(csv_path)
    title = (f"{args.scheduler} on {args.preset}, U={args.n_uavs_one}, "
             f"k={args.charge_kj:g}, seeds {args.seeds}")
    print_summary(result, bounds, title, seconds)
    if csv_path is not None:
        print(f"per-episode rows: {csv_path}")


def evaluate_policy(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``--policy``: the shipped policy beside the baselines and the bound at every U."""
    path = args.policy if args.policy.suffix == ".zip" else args.policy.with_suffix(".zip")
    try:
        if not path.is_file():
            raise ValueError(f"--policy: no such file {str(path)!r}")
        card = read_card(path)
        scen = card["scenario"]
        preset = args.preset or (scen.get("preset") if scen.get("preset") in PRESETS
                                 else "paper-uniform")
        k = float(scen["charge_kj"] if args.charge_kj is None else args.charge_kj)
        uavs = args.n_uavs or [int(scen["n_uavs"])]
        seeds = parse_seeds(args.seeds)
        configs = [build_config(preset, u, k, args.horizon) for u in uavs]
        # Refuse before evaluating anything: every U must fit (spaces, channel layout). The
        # policy observes with its card's observation options (evaluate() applies them).
        policies = [load_policy(path, cfg, deterministic=False if args.stochastic else None)
                    for cfg in configs]
        baselines = {name: make_scheduler(name) for name in args.baselines}
        if args.csv is not None and args.csv.is_dir():
            raise ValueError(f"--csv: {str(args.csv)!r} is a folder; give a file name")
    except ValueError as err:
        parser.error(f"{path.name}: {err}" if "policy" in str(err) else str(err))
    csv_path = args.csv or Path("results") / f"eval_{path.stem}.csv"
    label = path.stem
    rows: list[dict[str, Any]] = []
    start = time.perf_counter()
    for cfg, policy in zip(configs, policies, strict=True):
        results = {label: evaluate(policy, cfg, seeds)}
        for name, scheduler in baselines.items():
            results[name] = evaluate(scheduler, cfg, seeds)
        first = results[label]
        bounds = None if args.no_bound else bounds_for(first)
        for name, res in results.items():
            rows.append(_summary_row(path, preset, cfg, name, res.values("coverage_ratio"),
                                     res.values("residual_energy_ratio"), seeds))
        if bounds is not None:
            rows.append(_summary_row(path, preset, cfg, "bound", bounds, None, seeds))
    seconds = time.perf_counter() - start
    write_csv(rows, csv_path)

    methods = list(dict.fromkeys(r["method"] for r in rows))
    table = Table(title=f"{label} ({card['algo']}, trained on {scen.get('preset')} U="
                        f"{scen['n_uavs']} k={scen['charge_kj']:g}) on {preset}, k={k:g}, "
                        f"T={configs[0].horizon}, seeds {args.seeds}: coverage ratio "
                        "(mean ± 95% half-width)")
    table.add_column("U", justify="right")
    for m in methods:
        table.add_column("policy" if m == label else m, justify="right", no_wrap=True)
    table.add_column("policy residual energy", justify="right", no_wrap=True)
    for u in uavs:
        by = {r["method"]: r for r in rows if r["n_uavs"] == u}
        table.add_row(str(u), *(_pm(by[m], "coverage_ratio") for m in methods),
                      _pm(by[label], "residual_energy_ratio"))
    console = Console(width=max(120, Console().width))
    console.print(table)
    if scen.get("preset") not in (None, preset):
        console.print(f"note: the policy was trained on {scen.get('preset')}, evaluated on "
                      f"{preset}")
    console.print(f"{len(seeds)} seed(s) x {len(uavs)} swarm size(s) in {seconds:.1f} s; "
                  f"rows: {csv_path}")
    return 0


def _summary_row(path: Path, preset: str, cfg: ScenarioConfig, method: str,
                 coverage: np.ndarray, energy: np.ndarray | None, seeds: list[int]
                 ) -> dict[str, Any]:
    row: dict[str, Any] = {"policy": str(path), "preset": preset, "charge_kj": cfg.charge_kj,
                           "horizon": cfg.horizon, "n_uavs": cfg.n_uavs, "method": method,
                           "n_seeds": len(seeds), "seeds": " ".join(map(str, seeds))}
    for name, values in (("coverage_ratio", coverage), ("residual_energy_ratio", energy)):
        if values is None:
            mean = lo = hi = float("nan")
        else:
            mean, lo, hi = mean_ci(values)
        row[f"{name}_mean"], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = mean, lo, hi
    return row


def _pm(row: dict[str, Any], metric: str) -> str:
    mean, lo, hi = (row[f"{metric}_{x}"] for x in ("mean", "ci_low", "ci_high"))
    if np.isnan(mean):
        return "—"
    return f"{mean:.4f}" if np.isnan(lo) else f"{mean:.4f} ± {(hi - lo) / 2:.4f}"

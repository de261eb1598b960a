"""UAV drop-out: the shipped policies, EPG and greedy with UAVs failing at mid-episode.

Every method plays the same fields (one env per seed) with no failure and with each
``--fractions`` share of the UAVs failing at slot ``--at-slot`` (default T/2; the failed UAVs
are drawn per episode from the env's seeded generator, after every other draw, so the fields
are the same with and without failures). A failed UAV stops acting, serving and charging for
the rest of the episode (``ScenarioConfig.failures``, docs/obs.md §12).

Writes ``<out>.md`` (the table and the command that made it) and ``<out>.csv`` (one row per
method and fraction). Coverage is the episode's (docs/obs.md §10); ``after`` is the
coverage of the slots from the failure on, ``before`` that of the slots before it. Shipped
policies are every ``<name>.zip`` + ``<name>.json`` card in ``--policies``, loaded with
:func:`uavsb3.load_policy` (nothing unpickled); none, or one that does not fit the scenario,
is noted in the table. Run from the repository root:

    uavsb3 dropout --seeds 0-9 --out results/dropout

``python scripts/dropout.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.schedulers import VARIANTS, make_scheduler
from uavsb3.schedulers.card import load_policy

__all__ = ["main"]


def _fractions(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected fractions like 0.1,0.25, got {text!r}"
                                         ) from None
    if not values or not all(0 < v <= 1 for v in values):
        raise argparse.ArgumentTypeError(f"expected fractions in (0, 1], got {text!r}")
    return values


def shipped_policies(folder: Path, config: ScenarioConfig) -> tuple[dict[str, Any], list[str]]:
    """``{name: scheduler}`` of the loadable shipped policies and notes on the others."""
    found, notes = {}, []
    cards = sorted(folder.glob("*.json")) if folder.is_dir() else []
    for card in cards:
        try:
            # The policy declares its card's observation options; evaluate() applies them.
            found[card.stem] = load_policy(card.with_suffix(".zip"), config)
        except ValueError as err:
            notes.append(f"`{card.stem}` skipped: {err}")
    if not cards:
        notes.append(f"no shipped policy in `{folder}/` yet (a `<name>.zip` with its "
                     "`<name>.json` card): only the baselines are tabulated")
    return found, notes


def _split_coverage(result, at: int) -> tuple[np.ndarray, np.ndarray]:
    before, after = [], []
    for r in result.records:
        total = float(np.asarray(r.initial_state["demand"]).sum())
        ssl = np.asarray(r.ssl, dtype=np.float64)
        before.append(ssl[:at].sum() / (max(at, 1) * total) if total else 0.0)
        after.append(ssl[at:].sum() / (max(len(ssl) - at, 1) * total) if total else 0.0)
    return np.array(before), np.array(after)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", choices=sorted(PRESETS), default="paper-uniform")
    parser.add_argument("--n-uavs", type=int, default=12)
    parser.add_argument("--charge-kj", type=float, default=1.0)
    parser.add_argument("--horizon", type=int, default=None, help="T (default: the preset's)")
    parser.add_argument("--seeds", default="0-2", help="episode seeds, e.g. 0-9")
    parser.add_argument("--fractions", type=_fractions, default=[0.1, 0.25],
                        help="shares of the UAVs that fail (default 0.1,0.25)")
    parser.add_argument("--at-slot", type=int, default=None,
                        help="slot at which they fail (default: T // 2)")
    parser.add_argument("--policies", type=Path, default=Path("policies"))
    parser.add_argument("--baselines", nargs="*", default=["epg", "greedy"],
                        choices=["epg", *VARIANTS, "greedy", "random", "serve"])
    parser.add_argument("--out", type=Path, default=Path("results/dropout"),
                        help="writes <out>.md and <out>.csv")
    args = parser.parse_args(argv)
    try:
        overrides: dict[str, Any] = {"n_uavs": args.n_uavs, "charge_kj": args.charge_kj}
        if args.horizon is not None:
            overrides["horizon"] = args.horizon
        config = ScenarioConfig.preset(args.preset, **overrides)
        at = config.horizon // 2 if args.at_slot is None else args.at_slot
        for f in args.fractions:
            config.replace(failures={"at_slot": at, "fraction": f})  # validates at and f
        seeds = parse_seeds(args.seeds)
    except ValueError as err:
        parser.error(str(err))
    command = "python scripts/dropout.py " + shlex.join(argv if argv is not None
                                                         else sys.argv[1:])
    methods, notes = shipped_policies(args.policies, config)
    methods.update({name: make_scheduler(name) for name in args.baselines})
    levels = [0.0, *args.fractions]
    rows: list[dict[str, Any]] = []
    start = time.perf_counter()
    for name, scheduler in methods.items():
        for f in levels:
            cfg = config if f == 0 else config.replace(failures={"at_slot": at, "fraction": f})
            t0 = time.perf_counter()
            result = evaluate(scheduler, cfg, seeds, record_ssl=True)
            cov = result.values("coverage_ratio")
            before, after = _split_coverage(result, at)
            mean, lo, hi = mean_ci(cov)
            failed = [r.metrics.get("failed_uavs", 0) for r in result.records]
            rows.append({"method": name, "fraction": f, "failed_uavs": float(np.mean(failed)),
                         "coverage": mean, "coverage_lo": lo, "coverage_hi": hi,
                         "coverage_before": float(before.mean()),
                         "coverage_after": float(after.mean()),
                         "residual_energy": float(result.values("residual_energy_ratio").mean()),
                         "seeds": len(seeds), "seconds": round(time.perf_counter() - t0, 1)})
            print(f"{name:12s} fail {f:4.0%}: coverage {mean:.4f} (after {after.mean():.4f})",
                  flush=True)
    total = time.perf_counter() - start
    for r in rows:
        base = next(b for b in rows if b["method"] == r["method"] and b["fraction"] == 0)
        r["coverage_after_change"] = r["coverage_after"] - base["coverage_after"]
    atomic_write_csv(args.out.with_suffix(".csv"), rows)
    atomic_write_text(args.out.with_suffix(".md"), _markdown(rows, notes, config, at, seeds,
                                                             command, total, args.preset))
    print(f"wrote {args.out.with_suffix('.md')} and {args.out.with_suffix('.csv')} "
          f"({total:.0f} s)")
    return 0


def _markdown(rows, notes, config, at, seeds, command, total, preset) -> str:
    ci = lambda r: ("" if np.isnan(r["coverage_lo"])  # noqa: E731
                    else f" [{r['coverage_lo']:.4f}, {r['coverage_hi']:.4f}]")
    lines = [
        "# UAV drop-out",
        "",
        f"Written by `{command.strip()}`. Scenario `{preset}`, U = "
        f"{config.n_uavs}, k = {config.charge_kj:g} kJ/slot, T = {config.horizon}; the failed "
        f"UAVs (round(fraction · U), drawn per episode) stop acting, serving and charging from "
        f"slot {at} on. Seeds {seeds[0]}–{seeds[-1]} ({len(seeds)} episodes, the same fields "
        "for every row). `before` / `after`: coverage of the slots before / from the failure; "
        "`Δ after` is `after` minus the same method's no-failure `after`. Residual energy "
        "counts the working UAVs only (a failed UAV's battery is out of reach).",
        "",
        "| method | failing | failed UAVs | coverage [95% CI] | before | after | Δ after "
        "| residual energy |",
        "|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['method']} | {r['fraction']:.0%} | {r['failed_uavs']:g} | "
                     f"{r['coverage']:.4f}{ci(r)} | {r['coverage_before']:.4f} | "
                     f"{r['coverage_after']:.4f} | {r['coverage_after_change']:+.4f} | "
                     f"{r['residual_energy']:.4f} |")
    lines += ["", *(f"- {n}" for n in notes), "" if notes else "",
              f"Whole script: {total:.0f} s on this machine.", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())

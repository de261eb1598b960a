"""The rollout scheduler against EPG and its own base policy, paired on the same fields.

For each preset: the base policy (a shipped student, sampled), the rollout scheduler over it
(:class:`uavsb3.schedulers.rollout.RolloutScheduler`, complete information) and EPG (complete
information), all through ``uavsb3.evaluate`` on the same seeds, plus the paired per-seed
difference rollout − EPG (mean, 95 % t-interval, Wilcoxon signed-rank p). The terminal value
per kJ is measured on calibration seeds (:func:`battery_value_of`), never on the table's.
Appends one row per (preset, variant) to ``<out>.csv`` and rewrites ``<out>.md`` from it.

    uavsb3 table rollout --presets paper-uniform paper-clustered \\
        --seeds 9000-9039 --out results/rollout

``--base epg`` measures the rollout over EPG itself instead
(:class:`uavsb3.schedulers.epg_rollout.EPGRolloutScheduler`, complete information), paired
against EPG on the same seeds; its terminal value per kJ is EPG's own SSL per kJ spent on the
calibration seeds, and ``--gap`` says which UAVs get rollouts:

    uavsb3 table rollout --base epg --n-uavs 24 --presets paper-uniform paper-clustered \\
        --seeds 600-607 --horizon 10 --top-k 3 --max-improved 2 --out results/epg_rollout

``python scripts/rollout_table.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, mean_ci, paired_columns_vs_epg, parse_seeds
from uavsb3.schedulers import VARIANTS, EPGScheduler, make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import load_policy
from uavsb3.schedulers.epg_rollout import EPG_ROLLOUT_MODES, EPGRolloutScheduler
from uavsb3.schedulers.rollout import ROLLOUT_MODES, RolloutScheduler, battery_value_of
from uavsb3.training.rollout_value import fit_team_value

__all__ = ["main"]

FIELDS = ["preset", "n_uavs", "charge_kj", "base", "seeds", "mode", "horizon", "top_k",
          "p_sure", "continuation", "terminal", "max_improved", "hint", "battery_value",
          "base_coverage",
          "rollout_coverage",
          "rollout_ci_lo", "rollout_ci_hi", "epg_coverage", "epg_ci_lo", "epg_ci_hi", "diff_vs_epg",
          "diff_ci_lo", "diff_ci_hi", "wilcoxon_p", "seeds_above_epg", "ratio_vs_epg",
          "s_per_episode", "rollouts_per_episode", "share_changed"]


def default_base(preset: str, n_uavs: int, charge_kj: float) -> Path:
    kj = f"{charge_kj:g}"
    return Path("policies") / f"mlp_dagger-{preset}-U{n_uavs}-k{kj}.zip"


def is_epg_base(args: argparse.Namespace) -> bool:
    """Whether ``--base epg`` asks for the rollout over EPG itself."""
    return args.base is not None and str(args.base) == "epg"


def epg_table_row(preset: str, args: argparse.Namespace, seeds: list[int],
                  epg_cache: dict[str, np.ndarray]) -> dict[str, object]:
    """The row of the rollout over EPG (``--base epg``): its base is EPG, so the base and
    EPG columns are one measurement; ``p_sure`` has no meaning (``-``) and ``continuation``
    says which UAVs got rollouts."""
    config = ScenarioConfig.preset(preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    c = (battery_value_of(EPGScheduler(), config, parse_seeds(args.calib_seeds))
         if args.battery_value is None else args.battery_value)
    planner = EPGRolloutScheduler(horizon=args.horizon, top_k=args.top_k, gap=args.gap,
                                  max_improved=args.max_improved, battery_value=c,
                                  mode=args.mode)
    t0 = time.perf_counter()
    rollout = evaluate(planner, config, seeds).values("coverage_ratio")
    seconds = (time.perf_counter() - t0) / len(seeds)
    if preset not in epg_cache:
        epg_cache[preset] = evaluate(EPGScheduler(), config, seeds).values("coverage_ratio")
    epg = epg_cache[preset]
    who = "every UAV" if args.gap is None else f"gap <= {args.gap:g}"
    return {"preset": preset, "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
            "base": "epg", "seeds": args.seeds, "mode": args.mode,
            "horizon": args.horizon, "top_k": args.top_k, "p_sure": "-",
            "continuation": f"EPG, {who}", "terminal": "battery",
            "max_improved": args.max_improved, "hint": "none", "battery_value": round(c, 3),
            **measured_columns(rollout, epg, epg, seconds, planner.stats, len(seeds))}


def measured_columns(rollout: np.ndarray, epg: np.ndarray, base: np.ndarray, seconds: float,
                     stats: Any, n_seeds: int) -> dict[str, object]:
    """The measured columns of a row: base, rollout and EPG coverage, the paired difference,
    and the planner's cost (``stats``: its ``rollouts``, ``changed`` and ``decisions``)."""
    r_mean, r_lo, r_hi = mean_ci(rollout)
    e_mean, e_lo, e_hi = mean_ci(epg)
    return {"base_coverage": round(float(np.mean(base)), 4),
            "rollout_coverage": round(r_mean, 4), "rollout_ci_lo": round(r_lo, 4),
            "rollout_ci_hi": round(r_hi, 4), "epg_coverage": round(e_mean, 4),
            "epg_ci_lo": round(e_lo, 4), "epg_ci_hi": round(e_hi, 4),
            **paired_columns_vs_epg(rollout, epg),
            "ratio_vs_epg": round(r_mean / e_mean, 3), "s_per_episode": round(seconds, 1),
            "rollouts_per_episode": round(stats.rollouts / n_seeds),
            "share_changed": round(stats.changed / max(stats.decisions, 1), 4)}


def table_row(preset: str, args: argparse.Namespace, seeds: list[int],
              epg_cache: dict[str, np.ndarray]) -> dict[str, object]:
    if is_epg_base(args):
        return epg_table_row(preset, args, seeds, epg_cache)
    config = ScenarioConfig.preset(preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    base_path = args.base or default_base(preset, args.n_uavs, args.charge_kj)
    base = load_policy(base_path, config, deterministic=False)
    observed = observed_config(base, config)
    c = (battery_value_of(base, observed, parse_seeds(args.calib_seeds))
         if args.battery_value is None else args.battery_value)
    value_fn = None
    if args.terminal != "battery":  # a critic fitted on the base's own episodes
        value_fn = fit_team_value(base, observed, parse_seeds(args.value_seeds))
    if args.terminal == "learned":
        c = 0.0
    planner = RolloutScheduler(base, horizon=args.horizon, top_k=args.top_k,
                               p_sure=args.p_sure, battery_value=c, value_fn=value_fn,
                               mode=args.mode, n_rollouts=args.n_rollouts,
                               greedy_rollouts=args.greedy_rollouts,
                               max_improved=args.max_improved,
                               hint=make_scheduler(args.hint) if args.hint else None)
    t0 = time.perf_counter()
    rollout = evaluate(planner, config, seeds).values("coverage_ratio")
    seconds = (time.perf_counter() - t0) / len(seeds)
    stats = planner.stats
    base_cov = evaluate(load_policy(base_path, config, deterministic=False), config,
                        seeds).values("coverage_ratio")
    if preset not in epg_cache:
        epg_cache[preset] = evaluate(EPGScheduler(), config, seeds).values("coverage_ratio")
    epg = epg_cache[preset]
    return {"preset": preset, "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
            "base": Path(base_path).stem, "seeds": args.seeds, "mode": args.mode,
            "horizon": args.horizon, "top_k": args.top_k, "p_sure": args.p_sure,
            "continuation": continuation(args),
            "terminal": args.terminal, "max_improved": args.max_improved,
            "hint": args.hint or "none", "battery_value": round(c, 3),
            **measured_columns(rollout, epg, base_cov, seconds, stats, len(seeds))}


def gap_arg(text: str) -> float | None:
    """``--gap``: a number >= 0, or ``all`` (None: every UAV gets rollouts)."""
    if text == "all":
        return None
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0 or 'all', got {text!r}")
    return value


def continuation(args: argparse.Namespace) -> str:
    """How the copies follow the base after the first slot, and how many rollouts a
    candidate's score averages."""
    if args.greedy_rollouts:
        return "argmax"
    return "sampled" if args.n_rollouts == 1 else f"sampled, mean of {args.n_rollouts}"


def append_row(csv_path: Path, row: dict[str, object]) -> None:
    """Append ``row``; rows of an older layout are rewritten in :data:`FIELDS` (a column they
    lack: ``terminal`` is ``battery``, ``continuation`` is ``sampled``, ``max_improved`` is
    0 and ``hint`` is ``none``: the only ones there were)."""
    old: list[dict[str, str]] = []
    if csv_path.exists():
        with csv_path.open() as f:
            old = list(csv.DictReader(f))
    for r in old:
        r.setdefault("terminal", "battery")
        r.setdefault("continuation", "sampled")
        r.setdefault("max_improved", "0")
        r.setdefault("hint", "none")
    atomic_write_csv(csv_path, [*old, row], FIELDS)


def write_markdown(csv_path: Path, md_path: Path) -> None:
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    lines = ["# The rollout scheduler against EPG (complete-information methods both)", "",
             f"Written by `scripts/rollout_table.py` from `{csv_path.name}`. Coverage ratio, "
             "sampled base policy; the difference is paired per seed (rollout − EPG, 95 % "
             "t-interval, Wilcoxon signed-rank p). `c` is the terminal value per kJ, measured "
             "on calibration seeds 700-703 (the base's SSL per kJ spent) unless set. A row "
             "whose base is `epg` is the rollout over EPG itself (EPGRolloutScheduler: the "
             "copies follow EPG, deterministic; its continuation says which UAVs got "
             "rollouts, by EPG's utility gap; its base column is EPG).", "",
             "| preset | U | k | base | seeds | mode | H | top k | p_sure | continuation | "
             "terminal | cap | hint | c | base | "
             "rollout [95 % CI] | EPG [95 % CI] | rollout − EPG [95 % CI] | p | seeds above EPG | "
             "× EPG | s / episode | rollouts / episode |",
             "|---|---:|---:|---|---|---|---:|---:|---:|---|---|---:|---|"
             "---:|---:|---|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| {r['preset']} | {r['n_uavs']} | {float(r['charge_kj']):g} | `{r['base']}` | "
            f"{r['seeds']} | {r['mode']} | {r['horizon']} | {r['top_k']} | {r['p_sure']} | "
            f"{r.get('continuation') or 'sampled'} | {r.get('terminal') or 'battery'} | "
            f"{r.get('max_improved') or 0} | {r.get('hint') or 'none'} | "
            f"{r['battery_value']} | {r['base_coverage']} | "
            f"**{r['rollout_coverage']}** "
            f"[{r['rollout_ci_lo']}, {r['rollout_ci_hi']}] | {r['epg_coverage']} "
            f"[{r['epg_ci_lo']}, {r['epg_ci_hi']}] | {r['diff_vs_epg']} [{r['diff_ci_lo']}, "
            f"{r['diff_ci_hi']}] | {r['wilcoxon_p']} | {r['seeds_above_epg']} | "
            f"{r['ratio_vs_epg']} | {r['s_per_episode']} | {r['rollouts_per_episode']} |")
    atomic_write_text(md_path, "\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--presets", nargs="+", default=["paper-uniform", "paper-clustered"])
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--base", type=Path, default=None,
                   help="the base policy's .zip (default: policies/mlp_dagger-<preset>-U-k), "
                        "or 'epg': the rollout over EPG itself (EPGRolloutScheduler)")
    p.add_argument("--seeds", default="9000-9039")
    p.add_argument("--calib-seeds", default="700-703")
    p.add_argument("--mode", choices=sorted({*ROLLOUT_MODES, *EPG_ROLLOUT_MODES}),
                   default="independent")
    p.add_argument("--horizon", type=int, default=20)
    p.add_argument("--top-k", type=int, default=4)
    p.add_argument("--p-sure", type=float, default=0.97)
    p.add_argument("--n-rollouts", type=int, default=1,
                   help="rollouts per candidate, its score their mean")
    p.add_argument("--greedy-rollouts", action="store_true",
                   help="after the first slot the copies take the base's most probable action")
    p.add_argument("--battery-value", type=float, default=None,
                   help="terminal value per kJ (default: measured on --calib-seeds)")
    p.add_argument("--terminal", choices=["battery", "learned", "both"], default="battery",
                   help="terminal value: c x battery, a critic fitted on the base's returns "
                        "(training/rollout_value.py, on --value-seeds), or their sum")
    p.add_argument("--value-seeds", default="710-717")
    p.add_argument("--max-improved", type=int, default=0,
                   help="at most this many uncertain UAVs of a field get rollouts a slot "
                        "(0: all; what makes large swarms affordable)")
    p.add_argument("--hint", choices=("epg", *VARIANTS), default=None,
                   help="a complete-information scheduler whose action, where it differs "
                        "from the base's most probable one, is also tried")
    p.add_argument("--gap", type=gap_arg, default=0.0,
                   help="with --base epg: a UAV gets rollouts when EPG's action beats its next "
                        "best by at most this utility (0: EPG's ties); 'all': every UAV")
    p.add_argument("--out", type=Path, default=Path("results/rollout"))
    args = p.parse_args(argv)
    th.set_num_threads(1)
    try:
        seeds = parse_seeds(args.seeds)
        csv_path, md_path = args.out.with_suffix(".csv"), args.out.with_suffix(".md")
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        epg_cache: dict[str, np.ndarray] = {}
        for preset in args.presets:
            row = table_row(preset, args, seeds, epg_cache)
            print(row, flush=True)
            append_row(csv_path, row)
            write_markdown(csv_path, md_path)
    except ValueError as err:
        print(f"rollout_table.py: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Reproduce the paper's Fig. 2 (paper-uniform) or Fig. 3 (paper-clustered) in one command.

Cells k ∈ {0.5, 1, 2} × U ∈ {4, 8, …, 40} for the learned families (the MLP student by DAgger
and by expert iteration, the dual CNN-LSTM by DAgger and by expert iteration, A2CLSTM, DRQN:
a shipped policy of ``policies/`` for the figure's preset and k, chosen by the
rule of :mod:`uavsb3.experiments.figures`, a mixed-U card covering the cell's U before one
trained at U = 12; skipped with a note when absent), EPG, greedy, always-SERVE, EPG with
simultaneous best responses, the rollout scheduler over the cell's MLP student (a
complete-information planner like EPG, listed apart from the learned families; only at U ≤ 12
unless ``--rollout-uavs`` / ``--rollout-rates`` say where) and the certified bound. Writes
``<out>/fig2.csv`` (one row per cell, with the policy file in ``source``),
``fig2_episodes.csv`` (one row per seed), ``fig2.png`` (panels (a)-(c) coverage per k, (d)
residual energy, 95 % bands over seeds) and ``figures.md`` (our numbers against the paper's
claims, cell by cell for every learned family, for every figure whose CSV is in ``<out>``;
claim (c) when both are). Finished cells are cached in ``<out>/cache/fig2/``, so a rerun after
a crash skips them. ``uavsb3-reproduce`` (installed by ``pip install -e .``), or ``python
scripts/reproduce.py`` from a checkout; run from the repository root:

    uavsb3-reproduce --figure 2                 # full sweep, 5 seeds
    uavsb3-reproduce --figure 3 --seeds 10 --backend ray
    uavsb3-reproduce --figure 2 --quick         # tiny: seconds
    uavsb3-reproduce --figure 2 --rollout-uavs 4 8 12 16 20   # the rollout row up to U = 20

``--quick`` runs k = 1, U ∈ {4, 8}, T = 60, 3 seeds into ``fig2_quick.*`` and
``figures_quick.md`` (never over the full sweep's files). figures.md's verdicts are made on the
per-seed values (``fig<N>_episodes.csv``: paired differences within a cell); ``--report-only``
rebuilds it from the CSVs already in ``<out>`` without evaluating anything:

    uavsb3-reproduce --report-only              # results/figures.md from fig2/fig3 CSVs
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

from uavsb3.core.io import atomic_write_text
from uavsb3.experiments.figures import (
    FIGURES,
    METHODS,
    RATES,
    ROLLOUT_MAX_U,
    UAVS,
    figures_markdown,
    make_cells,
    plot_figure,
    run_cells,
    summarise,
    write_csv,
)
from uavsb3.experiments.figures.tables import episode_rows, read_episodes, read_summary
from uavsb3.training.cli import positive_int

QUICK = {"rates": (1.0,), "uavs": (4, 8), "horizon": 60, "seeds": 3}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--figure", type=int, choices=sorted(FIGURES),
                   help="the figure to run (required unless --report-only)")
    p.add_argument("--report-only", action="store_true",
                   help="evaluate nothing: rebuild figures.md (figures_quick.md with --quick) "
                        "from the fig<N>.csv and fig<N>_episodes.csv of every figure in --out")
    p.add_argument("--quick", action="store_true",
                   help="tiny sweep (k = 1, U 4 and 8, T = 60, 3 seeds) into *_quick files")
    p.add_argument("--seeds", type=positive_int, help="seeds per cell (default 5; quick: 3)")
    p.add_argument("--seed-start", type=int, default=0,
                   help="first seed (cells use seed-start … seed-start+N-1)")
    p.add_argument("--horizon", type=positive_int, help="T (default 1000; quick: 60)")
    p.add_argument("--rates", type=float, nargs="+", help=f"k values (default {RATES})")
    p.add_argument("--uavs", type=positive_int, nargs="+", help="U values (default 4 … 40)")
    p.add_argument("--methods", nargs="+", choices=list(METHODS),
                   help="methods (default: all)")
    p.add_argument("--rollout-uavs", type=positive_int, nargs="+", metavar="U",
                   help="U values (of --uavs) at which the rollout row runs (default: U ≤ "
                        f"{ROLLOUT_MAX_U}). It is a complete-information planner over the "
                        "cell's MLP student and costs far more than the other rows: with 5 "
                        "seeds about 9 s per 1000-slot episode at U = 4 and 20 s at U = 12 "
                        "on one core of a busy 2-core machine (about 3 s + 1.5 s x U), "
                        "i.e. 50 s and 105 s a cell")
    p.add_argument("--rollout-rates", type=float, nargs="+", metavar="K",
                   help="k values (of --rates) at which the rollout row runs (default: all)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--ray-address", help="ray.init(address=...) (default: local Ray)")
    p.add_argument("--policies", type=Path, default=Path("policies"),
                   help="folder of shipped policies (<name>.zip + <name>.json)")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--no-progress", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the figure's cells, write its files."""
    argv = sys.argv[1:] if argv is None else argv
    p = parser()
    args = p.parse_args(argv)
    if args.report_only:
        return _report_only(args.out, "_quick" if args.quick else "", argv)
    if args.figure is None:
        p.error("--figure: required unless --report-only")
    quick = args.quick
    n_seeds = args.seeds or (QUICK["seeds"] if quick else 5)
    horizon = args.horizon or (QUICK["horizon"] if quick else 1000)
    rates = tuple(args.rates or (QUICK["rates"] if quick else RATES))
    uavs = tuple(args.uavs or (QUICK["uavs"] if quick else UAVS))
    methods = tuple(args.methods or METHODS)
    seeds = range(args.seed_start, args.seed_start + n_seeds)
    suffix = "_quick" if quick else ""
    fig = args.figure
    out: Path = args.out
    try:
        cells = make_cells(fig, rates=rates, uavs=uavs, methods=methods, seeds=seeds,
                           horizon=horizon, policies_dir=args.policies,
                           rollout_uavs=args.rollout_uavs, rollout_rates=args.rollout_rates)
        if not cells:
            raise ValueError("no cells to run: the rollout row runs only at the U of "
                             f"--rollout-uavs (default U ≤ {ROLLOUT_MAX_U}) and the k of "
                             "--rollout-rates that are among --uavs and --rates")
        start = time.perf_counter()
        records = run_cells(cells, out / "cache" / f"fig{fig}{suffix}", backend=args.backend,
                            progress=not args.no_progress, ray_address=args.ray_address)
    except ValueError as err:
        print(f"{p.prog}: error: {err}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    rows = summarise(records)
    csv_path = write_csv(rows, out / f"fig{fig}{suffix}.csv")
    write_csv(episode_rows(records), out / f"fig{fig}{suffix}_episodes.csv")
    png = plot_figure(rows, out / f"fig{fig}{suffix}.png", fig,
                      title_note=f" (T = {horizon}, {n_seeds} seeds)")

    # Each figure's tables name the command that made them (its own file beside its CSV).
    atomic_write_text(out / f"fig{fig}{suffix}_command.txt",
                      "python scripts/reproduce.py " + shlex.join(argv) + "\n")
    # figures.md covers every figure whose summary CSV is in <out>.
    md_path = _write_report(out, suffix, {fig: rows}, {fig: episode_rows(records)})
    fresh = sum(not r.get("cached") for r in records)
    skipped = sorted({f"{METHODS[r['method']]} k={r['charge_kj']:g}" for r in records
                      if r["status"] != "ok"})
    print(f"{len(records)} cells ({fresh} run now, {len(records) - fresh} from the cache) "
          f"in {wall:.1f} s -> {csv_path}, {png}, {md_path}")
    if skipped:
        print("skipped (no shipped policy): " + ", ".join(skipped))
    return 0


def _write_report(out: Path, suffix: str, rows: dict[int, list[dict]],
                  episodes: dict[int, list[dict]], rebuilt_by: str | None = None) -> Path:
    """Write ``<out>/figures<suffix>.md`` for every figure in ``rows`` or with a summary CSV in
    ``out`` (its per-seed values from ``episodes`` or its episodes CSV)."""
    tables: dict[int, list[dict]] = {}
    eps: list[dict] = []
    walls: dict[int, float] = {}
    for f in sorted(FIGURES):
        path = out / f"fig{f}{suffix}.csv"
        if f in rows:
            tables[f] = rows[f]
        elif path.is_file():
            tables[f] = read_summary(path)
        else:
            continue
        ep_path = out / f"fig{f}{suffix}_episodes.csv"
        if f in episodes:
            eps += episodes[f]
        elif ep_path.is_file():
            eps += read_episodes(ep_path)
        walls[f] = sum(float(r["seconds"]) for r in tables[f]
                       if str(r["seconds"]) not in ("", "nan"))
    commands = {f: (out / f"fig{f}{suffix}_command.txt").read_text().strip()
                for f in tables if (out / f"fig{f}{suffix}_command.txt").is_file()}
    md = figures_markdown(tables, commands, walls, episodes=eps, rebuilt_by=rebuilt_by)
    md_path = out / f"figures{suffix}.md"
    atomic_write_text(md_path, md)
    return md_path


def _report_only(out: Path, suffix: str, argv: list[str]) -> int:
    """``--report-only``: figures.md from the CSVs in ``out``, nothing evaluated."""
    found = [f for f in sorted(FIGURES) if (out / f"fig{f}{suffix}.csv").is_file()]
    if not found:
        print(f"uavsb3-reproduce: error: --report-only: no fig<N>{suffix}.csv in {out}",
              file=sys.stderr)
        return 2
    missing = [f"fig{f}{suffix}_episodes.csv" for f in found
               if not (out / f"fig{f}{suffix}_episodes.csv").is_file()]
    if missing:
        print(f"uavsb3-reproduce: error: --report-only: the verdicts need the per-seed values "
              f"of {', '.join(missing)} in {out}", file=sys.stderr)
        return 2
    try:
        md_path = _write_report(out, suffix, {}, {},
                                "python scripts/reproduce.py " + shlex.join(argv))
    except ValueError as err:
        print(f"uavsb3-reproduce: error: {err}", file=sys.stderr)
        return 2
    print(f"figures{suffix}.md rebuilt from Fig. {', '.join(map(str, found))}'s CSVs "
          f"-> {md_path}")
    return 0

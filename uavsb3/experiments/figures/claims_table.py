"""Claim (b) on paired fields: the figure's dual CNN-LSTM card against EPG, cell by cell.

The paper's claim (b): the dual CNN-LSTM "matches or beats EPG from U = 12 when k ≥ 1", i.e.
16 cells per preset (U = 12, 16, …, 40 × k = 1, 2). For each cell asked for, the card the
figure uses there (:meth:`Cell.policy`: ``policies/manifest.yml``) and EPG are evaluated on
the same fields (default seeds 9600-9623, 24 fields) through :func:`run_cells`, each (method,
cell) cached in its own file under ``--cache`` (``results/cache/claims_b/fig<N>/``,
gitignored), so a stopped run resumes where it stopped. ``results/claims_b.csv`` / ``.md``
list every claim-(b) cell: measured ones with n, both means, the paired difference
dual − EPG with its 95 % t-interval, the Wilcoxon signed-rank p, the verdict
(:class:`~.claims.Diff`: ``>`` / ``<`` only where the interval excludes 0) and the standard
deviation of the differences with the n that would give a ±0.01 interval; the others as not
measured (cells run earlier with the same seeds and policy are read from the cache without
being asked for again). A cell's seeds run and are cached in blocks of ``--seed-block``
(:data:`SEED_BLOCK`, 24) consecutive seeds, so a table on more seeds (``--seeds 9600-9671``)
runs only the blocks not yet cached. Run from the repository root::

    python scripts/claims_table.py --uavs 12 24 40      # 12 cells: both presets, k = 1, 2
    python scripts/claims_table.py --uavs 16 20          # more cells; the table keeps all
"""

from __future__ import annotations

import argparse
import csv
import math
import shlex
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from uavsb3.core.io import atomic_write_text, file_sha256
from uavsb3.experiments.figures.cells import FAMILIES, FIGURES, Cell, cached_record, run_cells
from uavsb3.experiments.figures.claims import CLAIM_B, Diff, n_for_half_width, paired
from uavsb3.experiments.figures.tables import write_csv
from uavsb3.training.cli import positive_int

__all__ = ["CLAIM_B_RATES", "CLAIM_B_UAVS", "PLANNER_TABLES", "SEED_BLOCK", "best_planners",
           "block_cells", "claim_b_cells", "claim_b_rows", "carry_over", "claims_b_markdown",
           "main", "merge_records", "seed_blocks", "with_best_planner"]

#: The k and U of claim (b)'s cells.
CLAIM_B_RATES: tuple[float, ...] = (1.0, 2.0)
CLAIM_B_UAVS: tuple[int, ...] = tuple(range(12, 41, 4))
#: The half-width of the paired 95 % interval the n column is for.
HALF_WIDTH = 0.01
#: A cell's seeds are evaluated and cached in blocks of this many consecutive seeds of its
#: list. An episode of a sampled policy depends on the other fields of its batch (one action
#: generator per batch), so the blocks are fixed by the seed list alone: more seeds add
#: blocks, and the blocks already cached are not run again.
SEED_BLOCK = 24
#: The committed planner tables (``uavsb3 table rollout``, paired against EPG on their own
#: seeds) the best-planner column reads: the rollout over a student, the rollout over EPG.
PLANNER_TABLES: tuple[str, ...] = ("results/rollout.csv", "results/epg_rollout.csv")
#: The best-planner columns of a row (empty where no planner table measured the cell).
_PLANNER_KEYS = ("planner", "planner_ratio", "planner_difference", "planner_ci_low",
                 "planner_ci_high", "planner_seeds", "planner_table")


def claim_b_cells(family: str, seeds: Sequence[int], horizon: int = 1000,
                  policies_dir: str | Path = "policies",
                  rates: Sequence[float] = CLAIM_B_RATES, uavs: Sequence[int] = CLAIM_B_UAVS
                  ) -> list[tuple[Cell, Cell]]:
    """(family cell, EPG cell) per (figure, k, U), figure-major, then k, then U."""
    if family not in FAMILIES:
        raise ValueError(f"family: expected one of {list(FAMILIES)}, got {family!r}")
    seeds = tuple(int(s) for s in seeds)
    return [(Cell(fig, family, float(k), int(u), horizon, seeds, str(policies_dir)),
             Cell(fig, "epg", float(k), int(u), horizon, seeds, str(policies_dir)))
            for fig in sorted(FIGURES) for k in rates for u in uavs]


def seed_blocks(seeds: Sequence[int], block: int = SEED_BLOCK) -> list[tuple[int, ...]]:
    """``seeds`` cut into consecutive blocks of ``block`` (the last may be shorter)."""
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise ValueError(f"block: expected an integer >= 1, got {block!r}")
    seeds = tuple(int(s) for s in seeds)
    return [seeds[i:i + block] for i in range(0, len(seeds), block)]


def block_cells(cell: Cell, block: int = SEED_BLOCK) -> list[Cell]:
    """The cell once per block of its seeds (:func:`seed_blocks`), each evaluated and cached
    on its own."""
    return [replace(cell, seeds=b) for b in seed_blocks(cell.seeds, block)]


def merge_records(records: Sequence[dict[str, Any] | None]) -> dict[str, Any] | None:
    """One record of a cell from those of its seed blocks: the episodes of the blocks that
    ran (None where none did); a block that was skipped makes the cell skipped."""
    present = [r for r in records if r is not None]
    if not present:
        return None
    skipped = next((r for r in present if r.get("status") != "ok"), None)
    if skipped is not None:
        return skipped
    out = dict(present[0])
    out["episodes"] = [e for r in present for e in r["episodes"]]
    out["seeds"] = [s for r in present for s in r.get("seeds", [])]
    out["seconds"] = sum(float(r.get("seconds", math.nan)) for r in present)
    return out


def _coverage(rec: dict[str, Any] | None) -> dict[int, float] | None:
    if rec is None or rec.get("status") != "ok":
        return None
    return {int(e["seed"]): float(e["coverage_ratio"]) for e in rec["episodes"]}


def claim_b_rows(pairs: Sequence[tuple[dict[str, Any] | None, dict[str, Any] | None]],
                 cells: Sequence[tuple[Cell, Cell]]) -> list[dict[str, Any]]:
    """One row per cell from its (family, EPG) records (None: not measured)."""
    rows = []
    for (rec, epg), (cell, _) in zip(pairs, cells, strict=True):
        row: dict[str, Any] = {"preset": cell.preset, "k": cell.charge_kj, "U": cell.n_uavs,
                               "method": cell.method}
        a, b = _coverage(rec), _coverage(epg)
        d: Diff | None = paired(a, b)
        if rec is not None and rec.get("status") != "ok":
            row.update(card="", measured="no", verdict=rec.get("note") or "skipped")
        elif d is None:
            row.update(card="", measured="no", verdict="not measured")
        else:
            seeds = sorted(set(a) & set(b))
            diffs = [a[s] - b[s] for s in seeds]
            sd = float(_sd(diffs))
            row.update(
                card=Path(rec["source"]).stem, measured="yes",
                card_sha256=(rec.get("fingerprint") or {}).get("policy_sha256") or "",
                horizon=cell.horizon, n=d.n,
                seeds=f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1))
                else " ".join(map(str, seeds)),
                dual=sum(a[s] for s in seeds) / d.n, epg=sum(b[s] for s in seeds) / d.n,
                difference=d.mean, ci_low=d.low, ci_high=d.high, wilcoxon_p=d.wilcoxon_p,
                above=sum(x > 0 for x in diffs), symbol=d.symbol, verdict=_verdict(d),
                sd_difference=sd, n_for_half_width=n_for_half_width(sd, HALF_WIDTH),
                seconds=float(rec.get("seconds", math.nan)) + float(epg.get("seconds", math.nan)))
        rows.append(row)
    return rows


def carry_over(rows: Sequence[dict[str, Any]], cells: Sequence[tuple[Cell, Cell]],
               previous: str | Path) -> list[dict[str, Any]]:
    """``rows`` with each cell not measured now taken from the ``previous`` table (its CSV),
    where that table measured it with the same family, seeds, T and card (name and sha256),
    so a cell whose cache files are gone is not dropped from the table; such rows say
    ``from = previous table``. A row written before the table recorded the card's sha256
    takes the card's current one (the first table, 2026-12-24, whose cards were unchanged
    when it was rebuilt); every later carry-over checks it."""
    path = Path(previous)
    if not path.is_file():
        return [{**r, "from": "this run or the cache"} for r in rows]
    with open(path, newline="") as fh:
        old = {(r["preset"], float(r["k"]), int(r["U"]), r["method"]): r
               for r in csv.DictReader(fh) if r.get("measured") == "yes"}
    out = []
    for row, (cell, _) in zip(rows, cells, strict=True):
        prev = old.get((row["preset"], float(row["k"]), int(row["U"]), row["method"]))
        if row["measured"] == "yes" or prev is None:
            out.append({**row, "from": "this run or the cache"})
            continue
        policy = cell.policy()
        seeds = f"{cell.seeds[0]}-{cell.seeds[-1]}" if list(cell.seeds) == list(
            range(cell.seeds[0], cell.seeds[-1] + 1)) else " ".join(map(str, cell.seeds))
        sha = "" if policy is None else file_sha256(policy)
        same = (policy is not None and prev.get("card") == policy.stem
                and prev.get("seeds") == seeds
                and int(prev.get("horizon") or 1000) == cell.horizon
                and prev.get("card_sha256", "") in ("", sha))
        if not same:
            out.append({**row, "from": "this run or the cache"})
            continue
        typed: dict[str, Any] = dict(prev)
        for k in ("k", "dual", "epg", "difference", "ci_low", "ci_high", "wilcoxon_p",
                  "sd_difference", "seconds"):
            typed[k] = float(prev[k])
        for k in ("U", "n", "above", "n_for_half_width"):
            typed[k] = int(prev[k])
        out.append({**typed, "card_sha256": sha, "from": "previous table"})
    return out


def _planner_name(row: dict[str, str]) -> str:
    """How a planner table's row names its planner (its base and settings)."""
    base = "EPG" if row["base"] == "epg" else f"`{row['base']}`"
    cap = f", cap {row['max_improved']}" if row.get("max_improved") not in (None, "", "0") else ""
    return (f"rollout over {base} (H {row['horizon']}, top {row['top_k']}{cap}, "
            f"{row['mode']})")


def best_planners(paths: Sequence[str | Path]) -> dict[tuple[str, float, int], dict[str, Any]]:
    """Per (preset, k, U): the planner of highest coverage over EPG among the rows of the
    planner tables ``paths`` (``uavsb3 table rollout`` CSVs; a missing file is skipped), with
    its paired difference against EPG on its own seeds."""
    best: dict[tuple[str, float, int], dict[str, Any]] = {}
    for path in map(Path, paths):
        if not path.is_file():
            continue
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                key = (r["preset"], float(r["charge_kj"]), int(r["n_uavs"]))
                row = {"planner": _planner_name(r), "planner_ratio": float(r["ratio_vs_epg"]),
                       "planner_difference": float(r["diff_vs_epg"]),
                       "planner_ci_low": float(r["diff_ci_lo"]),
                       "planner_ci_high": float(r["diff_ci_hi"]),
                       "planner_seeds": r["seeds"], "planner_table": path.as_posix()}
                if key not in best or row["planner_ratio"] > best[key]["planner_ratio"]:
                    best[key] = row
    return best


def with_best_planner(rows: Sequence[dict[str, Any]],
                      planners: dict[tuple[str, float, int], dict[str, Any]],
                      ) -> list[dict[str, Any]]:
    """``rows`` with the best planner of their cell (:func:`best_planners`), or its columns
    empty where no planner table measured that cell."""
    empty = dict.fromkeys(_PLANNER_KEYS, "")
    return [{**r, **planners.get((r["preset"], float(r["k"]), int(r["U"])), empty)}
            for r in rows]


def _planner_cell(r: dict[str, Any]) -> str:
    if r.get("planner") in (None, ""):
        return "not measured"
    return (f"{r['planner']}: {float(r['planner_ratio']):.3f} × EPG, "
            f"{float(r['planner_difference']):+.4f} [{float(r['planner_ci_low']):+.4f}, "
            f"{float(r['planner_ci_high']):+.4f}] on {r['planner_seeds']}")


def _sd(values: Sequence[float]) -> float:
    m = sum(values) / len(values)
    return math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))


def _verdict(d: Diff) -> str:
    """Claim (b) ("matches or beats") from the paired interval."""
    if d.symbol == ">":
        return "holds: beats EPG (interval above 0)"
    if d.symbol == "≈":
        return "holds as no difference shown (interval contains 0)"
    return "does not hold: below EPG (interval below 0)"


def claims_b_markdown(rows: Sequence[dict[str, Any]], command: str, family: str,
                      horizon: int = 1000) -> str:
    """``results/claims_b.md`` from :func:`claim_b_rows` (``horizon``: the episodes' T)."""
    fam = FAMILIES[family]
    measured = [r for r in rows if r["measured"] == "yes"]
    md = [f"# Claim (b) on paired fields: {fam.label} against EPG", "",
          f"Written by `{command}` (uavsb3.experiments.figures.claims_table). Claim (b) of the "
          f"paper: \"{CLAIM_B}\" (§VI), the cells U = {CLAIM_B_UAVS[0]}, "
          f"{CLAIM_B_UAVS[1]}, …, {CLAIM_B_UAVS[-1]} × k = "
          + ", ".join(f"{k:g}" for k in CLAIM_B_RATES) + " of each preset. In each cell the "
          f"{fam.label} card the figure uses there (`{fam.prefix}-…`, named in the card "
          "column; `policies/manifest.yml`) and EPG run on the same fields (the seeds "
          "column); `difference` is the mean of the paired per-field differences "
          "dual − EPG with its 95 % t-interval, `p` the Wilcoxon signed-rank p-value, "
          "`above` on how many fields the dual is higher. Verdict: `>` / `<` only where the "
          "interval excludes 0; `≈` where it contains 0 (the claim's \"matches\" is then "
          "not contradicted, and not shown to within the interval either). `sd` is the "
          "standard deviation of the differences and `n ±0.01` the fields a paired 95 % "
          f"interval of half-width {HALF_WIDTH:g} would need at that sd. T = {horizon}. A "
          "row `from the previous table` was measured by an earlier run whose cache files are "
          "gone; it is kept from that run's claims_b.csv (same card, seeds and T). `best "
          "planner` is the complete-information planner (a teacher, never a decentralised "
          "policy) of highest coverage over EPG that the committed planner tables ("
          + ", ".join(f"`{t}`" for t in PLANNER_TABLES) + ", `uavsb3 table rollout`) measured "
          "in the cell, paired against EPG on its own seeds (the first of the cell's fields, "
          "fewer of them): where it is above EPG the cell has a teacher above EPG.", "",
          f"Measured: {len(measured)} of {len(rows)} cells"
          + (", evaluation time " + f"{sum(r['seconds'] for r in measured):.0f} s (the cells' "
             "own times, one process)" if measured else "") + ".", "",
          "| preset | k | U | card | n | dual | EPG | difference [95 % CI] | p | above | "
          "verdict | sd | n ±0.01 | from | best planner (complete information) |",
          "|---" * 15 + "|"]
    for r in rows:
        if r["measured"] != "yes":
            md.append(f"| {r['preset']} | {r['k']:g} | {r['U']} | – | – | – | – | – | – | – | "
                      f"{r['verdict']} | – | – | | {_planner_cell(r)} |")
            continue
        md.append(f"| {r['preset']} | {r['k']:g} | {r['U']} | `{r['card']}` | {r['n']} | "
                  f"{r['dual']:.4f} | {r['epg']:.4f} | {r['difference']:+.4f} "
                  f"[{r['ci_low']:+.4f}, {r['ci_high']:+.4f}] | {r['wilcoxon_p']:.2g} | "
                  f"{r['above']}/{r['n']} | {r['symbol']} {r['verdict']} | "
                  f"{r['sd_difference']:.4f} | {r['n_for_half_width']} |"
                  + (" |" if r.get("from") != "previous table" else " from the previous table |")
                  + f" {_planner_cell(r)} |")
    md += ["", "## Summary", ""]
    for preset in FIGURES.values():
        mine = [r for r in measured if r["preset"] == preset]
        if not mine:
            md.append(f"- {preset}: no cell measured.")
            continue
        counts = {s: sum(r["symbol"] == s for r in mine) for s in (">", "≈", "<")}
        md.append(f"- {preset}: claim (b) holds (`>` or `≈`) in {counts['>'] + counts['≈']} of "
                  f"{len(mine)} measured cells (`>` {counts['>']}, `≈` {counts['≈']}, `<` "
                  f"{counts['<']}); measured: "
                  + "; ".join(f"k = {k:g}: U = " + ", ".join(
                      str(r["U"]) for r in mine if r["k"] == k)
                      for k in sorted({r["k"] for r in mine})) + ".")
    return "\n".join(md) + "\n"


def _seed_range(text: str) -> list[int]:
    lo, sep, hi = text.partition("-")
    try:
        seeds = list(range(int(lo), int(hi) + 1)) if sep else [int(lo)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a seed or a range A-B, got {text!r}") \
            from None
    if not seeds:
        raise argparse.ArgumentTypeError(f"empty seed range {text!r}")
    return seeds


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--family", choices=list(FAMILIES), default="dual_exit",
                   help="the learned family whose card is measured (default: dual_exit, the "
                        "figure's dual CNN-LSTM)")
    p.add_argument("--seeds", type=_seed_range, default=_seed_range("9600-9623"),
                   help="evaluation fields, a range A-B (default 9600-9623)")
    p.add_argument("--uavs", type=positive_int, nargs="+", default=list(CLAIM_B_UAVS),
                   help="the U to measure now (default all of claim (b)'s)")
    p.add_argument("--rates", type=float, nargs="+", default=list(CLAIM_B_RATES),
                   help="the k to measure now (default 1 2)")
    p.add_argument("--presets", nargs="+", choices=list(FIGURES.values()),
                   default=list(FIGURES.values()))
    p.add_argument("--horizon", type=positive_int, default=1000)
    p.add_argument("--policies", type=Path, default=Path("policies"))
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--cache", type=Path, help="default <out>/cache/claims_b")
    p.add_argument("--seed-block", type=positive_int, default=SEED_BLOCK,
                   help=f"seeds evaluated and cached together (default {SEED_BLOCK}): more "
                        "seeds add blocks without rerunning those cached")
    p.add_argument("--planner-tables", type=Path, nargs="*",
                   default=[Path(t) for t in PLANNER_TABLES],
                   help="planner tables (uavsb3 table rollout CSVs) the best-planner column "
                        "reads (default: " + " ".join(PLANNER_TABLES) + ")")
    p.add_argument("--no-progress", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    """Measure the cells asked for, then write the table of every claim-(b) cell."""
    argv = sys.argv[1:] if argv is None else argv
    p = parser()
    args = p.parse_args(argv)
    for u in args.uavs:
        if u not in CLAIM_B_UAVS:
            p.error(f"--uavs: {u} is not a claim-(b) U (expected some of {list(CLAIM_B_UAVS)})")
    for k in args.rates:
        if k not in CLAIM_B_RATES:
            p.error(f"--rates: {k:g} is not a claim-(b) k (expected some of "
                    f"{list(CLAIM_B_RATES)})")
    cache = args.cache or args.out / "cache" / "claims_b"
    cells = claim_b_cells(args.family, args.seeds, args.horizon, args.policies)
    wanted = [i for i, (c, _) in enumerate(cells) if c.preset in args.presets
              and c.charge_kj in args.rates and c.n_uavs in args.uavs]
    # The asked cells run (or come from the cache); every other cell only from the cache.
    # A cell's key does not name its figure (the sweep keeps a cache folder per figure), so
    # each figure's cells have their own folder too.
    todo = [b for i in wanted for c in cells[i] for b in block_cells(c, args.seed_block)]
    start = time.perf_counter()
    done = []
    for fig in sorted({c.figure for c in todo}):
        done += run_cells([c for c in todo if c.figure == fig], cache / f"fig{fig}",
                          progress=not args.no_progress)
    # A record's cell key names its method, k, U, T and seeds (its block), not its figure.
    by_key = {(r["figure"], r["cell"]): r for r in done}

    def record(cell: Cell) -> dict[str, Any] | None:
        return (by_key.get((cell.figure, cell.key()))
                or cached_record(cell, cache / f"fig{cell.figure}"))

    pairs = [tuple(merge_records([record(b) for b in block_cells(x, args.seed_block)])
                   for x in (c, e)) for c, e in cells]
    rows = with_best_planner(carry_over(claim_b_rows(pairs, cells), cells,
                                        args.out / "claims_b.csv"),
                             best_planners(args.planner_tables))
    command = ("python scripts/claims_table.py " + shlex.join(argv)).strip()
    write_csv(rows, args.out / "claims_b.csv")
    md_path = args.out / "claims_b.md"
    atomic_write_text(md_path, claims_b_markdown(rows, command, args.family,
                                                    args.horizon))
    fresh = sum(not r.get("cached") for r in done)
    print(f"{len(todo)} evaluations asked ({fresh} run now) in "
          f"{time.perf_counter() - start:.0f} s; {sum(r['measured'] == 'yes' for r in rows)} "
          f"of {len(rows)} cells measured -> {md_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The cost of rebuilding a cell from EPG, stage by stage: ``results/rebuild_cost.{csv,md}``.

Reads the ``cost-<family>.json`` that ``uavsb3 ship --recipe FAMILY ...`` writes into each
cell's run folder (:func:`uavsb3.training.recipes.run_recipe`): every stage's wall time as it
was built, the machine's load when it ended, and each card's shipping (evaluation) time. The
times are this machine's under the load they ran with, not a benchmark: the load column says
how many other processes shared its two cores.

    python -m uavsb3.experiments.rebuild_cost runs/recipes/*/cost-*.json --out results/rebuild_cost
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from uavsb3.core.io import atomic_write_csv, atomic_write_text

__all__ = ["cost_rows", "newest_records", "write_cost_table", "main"]

#: The pipeline's goal for one U = 12, k = 1 cell, EPG to the shipped card, on the 2 cores.
GOAL_S = 3600.0

COLUMNS = ["family", "cell", "step", "kind", "wall_s", "cumulative_s", "load_1min", "finished"]


def cost_rows(record: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per stage, then per shipped card, with the running total."""
    cell = record["cell"]
    span = (f"U{cell['n_uavs']}" if cell.get("n_uavs") else f"U{cell['train_n_uavs']}")
    label = f"{cell['preset']} {span} k {cell['k']:g}"
    rows, total = [], 0.0
    for stage in record["stages"]:
        total += float(stage["wall_s"])
        load = stage.get("load") or [None]
        rows.append({"family": record["family"], "cell": label, "step": stage["stage"],
                     "kind": stage["kind"], "wall_s": stage["wall_s"],
                     "cumulative_s": round(total, 1), "load_1min": load[0],
                     "finished": stage.get("finished")})
    for name, seconds in (record.get("ship_s") or {}).items():
        total += float(seconds)
        rows.append({"family": record["family"], "cell": label, "step": f"ship {name}",
                     "kind": "evaluate", "wall_s": seconds, "cumulative_s": round(total, 1),
                     "load_1min": None, "finished": record.get("written")})
    return rows


def newest_records(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One record per (family, cell): the newest by its ``written`` time (the same cell's
    folder may be globbed twice, or a cell rebuilt), in first-seen order."""
    newest: dict[tuple, dict[str, Any]] = {}
    for record in records:
        key = (record["family"], json.dumps(record["cell"], sort_keys=True))
        if key not in newest or str(record.get("written")) > str(newest[key].get("written")):
            newest[key] = record
    return list(newest.values())


def _totals(record: dict[str, Any]) -> str:
    train = sum(float(s["wall_s"]) for s in record["stages"])
    ship = sum(float(v) for v in (record.get("ship_s") or {}).values())
    loads = [s["load"][0] for s in record["stages"] if s.get("load")]
    load = f", 1-minute load {min(loads):g}-{max(loads):g} at the stages' ends" if loads else ""
    n = len(record["stages"])
    return (f"- {record['family']}, {cost_rows(record)[0]['cell']}: {n} "
            f"stage{'s' if n != 1 else ''} {train:,.0f} s + shipping {ship:,.0f} s = "
            f"{train + ship:,.0f} s "
            f"({(train + ship) / 3600:.2f} h; {(train + ship) / GOAL_S:.2f} x the "
            f"{GOAL_S / 3600:g} h goal){load}")


def write_cost_table(records: Sequence[dict[str, Any]], out: str | Path) -> list[dict]:
    """Write ``out``.csv and ``out``.md from the cells' cost records (the newest per family
    and cell); return the rows."""
    records = newest_records(records)
    rows = [row for record in records for row in cost_rows(record)]
    prefix = Path(out)
    atomic_write_csv(prefix.with_suffix(".csv"), rows, COLUMNS)
    md = ["# Rebuilding a cell from EPG: the pipeline's cost, stage by stage", "",
          "Written by `python -m uavsb3.experiments.rebuild_cost runs/recipes/*/cost-*.json "
          "--out results/rebuild_cost` from the `cost-<family>.json` of each `uavsb3 ship "
          "--recipe` run (the commands below). Wall seconds on this machine (2 cores) under "
          "the load given: the 1-minute load average when the stage ended (about 1 means the "
          "stage had a core to itself; more means it shared the two with other jobs). A stage "
          "reused from an earlier run keeps the time of the run that built it. `ship` rows "
          "measure the card on the evaluation seeds beside EPG and greedy.", ""]
    for record in records:
        md += [f"`{record['command']}`", ""]
    md += ["## Totals, EPG to the shipped card", ""] + [_totals(r) for r in records] + [
        "", "## Stage by stage", ""]
    md += ["| family | cell | step | kind | wall s | cumulative s | load (1 min) | finished |",
           "|---|---|---|---|---:|---:|---:|---|"]
    for r in rows:
        md.append(f"| {r['family']} | {r['cell']} | {r['step']} | {r['kind']} | {r['wall_s']} "
                  f"| {r['cumulative_s']} | {'' if r['load_1min'] is None else r['load_1min']} "
                  f"| {r['finished'] or ''} |")
    atomic_write_text(prefix.with_suffix(".md"), "\n".join(md) + "\n")
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("cost_files", nargs="+", type=Path,
                   help="cost-<family>.json files of recipe runs")
    p.add_argument("--out", type=Path, default=Path("results/rebuild_cost"))
    args = p.parse_args(argv)
    try:
        records = [json.loads(path.read_text()) for path in args.cost_files]
        rows = write_cost_table(records, args.out)
    except (OSError, json.JSONDecodeError, KeyError) as err:
        print(f"rebuild_cost: error: {err}", file=sys.stderr)
        return 2
    print(f"{len(rows)} rows -> {args.out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Which manifest cards are made by their recipe command: ``results/rebuild_status.{csv,md}``.

For every card of ``policies/manifest.yml`` (the cards the figures and the demo use): whether
its card names a recipe (``provenance``, written by ``uavsb3 ship --recipe``) and the one
command that builds it from EPG (the card's own where a recipe made it, else the command that
would, :func:`uavsb3.training.recipes.recipe_command`), with the wall time of its stages when
a recipe made it, and whether today's recipe still computes the stages that made it (the
same stage keys: the command rebuilds the same weights). Read from the cards and the recipe
files, so any checkout regenerates it.

    python -m uavsb3.experiments.rebuild_status --out results/rebuild_status
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.schedulers.card import read_card
from uavsb3.schedulers.manifest import ManifestEntry, read_lineage, read_manifest
from uavsb3.training.recipes import RecipeCell, recipe_command, stale_stages

__all__ = ["status_rows", "write_status_table", "main"]

COLUMNS = ["family", "preset", "k", "sizes", "card", "by_recipe", "current", "stages_s",
           "command"]


def _cell(entry: ManifestEntry) -> RecipeCell:
    if entry.is_range:
        return RecipeCell(entry.preset, entry.k, n_uavs=None,
                          train_n_uavs=(entry.sizes[0], entry.sizes[-1]))
    return RecipeCell(entry.preset, entry.k, n_uavs=entry.sizes[0])


def status_rows(policies_dir: str | Path = "policies") -> list[dict[str, Any]]:
    """One row per manifest entry, in the manifest's order."""
    folder = Path(policies_dir)
    rows = []
    for entry in read_manifest(folder):
        card = read_card(folder / f"{entry.card}.zip")
        prov = card.get("provenance") or {}
        made = bool(prov.get("recipe")) and str(card.get("command", "")).startswith(
            "uavsb3 ship --recipe")
        stages = prov.get("stages") or []
        rows.append({"family": entry.family, "preset": entry.preset, "k": entry.k,
                     "sizes": (f"{entry.sizes[0]}-{entry.sizes[-1]}" if entry.is_range
                               else " ".join(map(str, entry.sizes))),
                     "card": entry.card, "by_recipe": "yes" if made else "no",
                     "current": _current(prov) if made else "",
                     "stages_s": (round(sum(float(s.get("wall_s") or 0) for s in stages), 1)
                                  if made else ""),
                     "command": card["command"] if made
                     else recipe_command(entry.family, _cell(entry))})
    return rows


def _current(provenance: dict[str, Any]) -> str:
    """``yes`` when today's recipe computes the card's stages again (same keys), else the
    stages it would compute differently."""
    stale = stale_stages(provenance)
    return "yes" if not stale else "no: " + " ".join(stale)


def write_status_table(rows: list[dict[str, Any]], out: str | Path,
                       lineage: Sequence[str] = ()) -> None:
    """``out``.csv and ``out``.md of :func:`status_rows`; ``lineage``: the names of the
    manifest's lineage cards (parents that serve no cell), listed under the table."""
    out = Path(out)
    atomic_write_csv(out.with_suffix(".csv"), rows, COLUMNS)
    made = sum(r["by_recipe"] == "yes" for r in rows)
    current = sum(r["current"] == "yes" for r in rows)
    lines = ["# The manifest's cards and the recipe command of each", "",
             "Written by `python -m uavsb3.experiments.rebuild_status --out "
             "results/rebuild_status` from `policies/manifest.yml` and the cards. `by recipe`: "
             "the card was made by the command shown (`uavsb3 ship --recipe ...`, from EPG, its "
             "parents by sha256 in the card); `no`: a card made by hand before the recipes, "
             "and the command that would rebuild it. `stages s`: the wall seconds of the "
             "stages that made it (this machine, 2 cores, under the load they ran with). "
             "`current`: today's recipe file computes the same stages (by key: kind, "
             "arguments, cell and the keys of the stages read), so the command rebuilds the "
             "same weights; `no`: the stages it would compute differently.", "",
             f"{made} of {len(rows)} cards are made by their recipe command; {current} of "
             "those are rebuilt by today's recipe.", "",
             "| family | preset | k | U | card | by recipe | current | stages s | command |",
             "|---|---|---:|---|---|---|---|---:|---|"]
    lines += [f"| {r['family']} | {r['preset']} | {r['k']:g} | {r['sizes']} | `{r['card']}` | "
              f"{r['by_recipe']} | {r['current']} | {r['stages_s']} | `{r['command']}` |"
              for r in rows]
    if lineage:
        lines += ["", f"Lineage: {len(lineage)} parent card(s) of these that serve no cell, in "
                  "`policies/lineage/` (made by the command of the card they lead to): "
                  + ", ".join(f"`{name}`" for name in lineage) + "."]
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", default="policies", help="the manifest's folder")
    p.add_argument("--out", default="results/rebuild_status")
    args = p.parse_args(argv)
    try:
        rows = status_rows(args.policies)
    except (OSError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    write_status_table(rows, args.out, [e.card for e in read_lineage(args.policies)])
    print(f"{sum(r['by_recipe'] == 'yes' for r in rows)} of {len(rows)} cards made by their "
          f"recipe command -> {args.out}.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())

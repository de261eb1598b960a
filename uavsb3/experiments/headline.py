"""The README's headline table: the shipped policies against EPG, rendered from their cards.

Each learned family of the figures (:data:`~uavsb3.experiments.figures.FAMILIES`) has one row;
its cell for a preset is the card the figures use at U = 12, k = 1
(:meth:`~uavsb3.experiments.figures.Family.find`: the entry of ``policies/manifest.yml``,
sha256-checked, or the folder rule where there is no manifest), with the coverage its card
measured and that coverage over EPG's on the same seeds (the card's ``baselines``). EPG and
greedy come from the same cards' ``baselines``, which must agree across the cards of a preset
(they are the same fields), or the table is refused. Nothing is evaluated here: the table is
what the cards say, so ``tests/test_readme_headline.py`` compares the README with it in a
fraction of a second.

``python -m uavsb3.experiments.headline README.md`` rewrites the table between
:data:`START` and :data:`END` in place (atomically); ``--check`` only reports a difference.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text
from uavsb3.experiments.figures import FAMILIES
from uavsb3.schedulers.card import read_card

__all__ = ["START", "END", "PRESETS", "headline_rows", "headline_table", "readme_table",
           "replace_table", "main"]

#: The markers the table sits between in the README.
START = "<!-- headline:start -->"
END = "<!-- headline:end -->"
#: The table's columns: the figures' two presets (Fig. 2, Fig. 3).
PRESETS: tuple[str, ...] = ("paper-uniform", "paper-clustered")
#: The complete-information and heuristic rows, read from the cards' ``baselines``.
BASELINES: dict[str, str] = {"epg": "EPG (complete information)",
                             "greedy": "greedy (own window)"}


def _baseline(cards: Sequence[dict[str, Any]], name: str, preset: str) -> dict[str, Any]:
    """The baseline ``name`` the cards of one preset report; they must all report the same."""
    seen = {(c["baselines"][name]["mean"], c["baselines"][name].get("seeds")) for c in cards
            if name in c.get("baselines", {})}
    if len(seen) != 1:
        raise ValueError(f"headline: the {preset} cards disagree on baselines.{name} "
                         f"({sorted(seen, key=str)}); expected one value on one seed set")
    mean, seeds = seen.pop()
    return {"mean": float(mean), "seeds": seeds}


def headline_rows(policies_dir: str | Path = "policies", *, n_uavs: int = 12,
                  charge_kj: float = 1.0, presets: Sequence[str] = PRESETS
                  ) -> list[dict[str, Any]]:
    """One row per learned family, then EPG and greedy, from the shipped cards.

    :param policies_dir: the folder of shipped ``<name>.zip`` + ``<name>.json``.
    :param n_uavs: the swarm size whose cards are shown (the figures' choice at that U).
    :param charge_kj: the charging rate k.
    :param presets: the columns.
    :returns: dicts with ``label``, ``family`` (None for a baseline) and, per preset, a
        ``cells[preset]`` dict (``name``, ``mean``, ``ci95``, ``epg``, ``seeds``) or None
        when no card fits.
    :raises ValueError: a preset where no family has a card, or cards that disagree on a
        baseline.
    """
    rows: list[dict[str, Any]] = [{"label": f.label, "family": m, "cells": {}}
                                  for m, f in FAMILIES.items()]
    base: dict[str, dict[str, dict[str, Any]]] = {name: {} for name in BASELINES}
    for preset in presets:
        config = ScenarioConfig.preset(preset, n_uavs=n_uavs, charge_kj=charge_kj)
        cards = []
        for row in rows:
            path = FAMILIES[row["family"]].find(config, policies_dir, preset)
            if path is None:
                row["cells"][preset] = None
                continue
            card = read_card(path)
            cards.append(card)
            cov = card["coverage"]
            row["cells"][preset] = {"name": Path(path).stem, "mean": float(cov["mean"]),
                                    "ci95": cov.get("ci95"), "seeds": cov.get("seeds"),
                                    "epg": float(card["baselines"]["epg"]["mean"])}
        if not cards:
            raise ValueError(f"headline: no shipped card in {str(policies_dir)!r} fits "
                             f"{preset} at U = {n_uavs}, k = {charge_kj:g}")
        for name in BASELINES:
            base[name][preset] = _baseline(cards, name, preset)
    for name, label in BASELINES.items():
        rows.append({"label": label, "family": None, "cells": {
            p: {"name": None, "mean": b["mean"], "ci95": None, "seeds": b["seeds"],
                "epg": base["epg"][p]["mean"]} for p, b in base[name].items()}})
    return rows


def _cards_text(names: Sequence[str | None], presets: Sequence[str]) -> str:
    """The cards of a row: one pattern when the names differ only by preset."""
    named = [(n, p) for n, p in zip(names, presets) if n]
    if not named:
        return ""
    patterns = {n.replace(p, "*", 1) for n, p in named}
    if len(patterns) == 1:
        return f"`{patterns.pop()}`"
    return ", ".join(f"`{n}`" for n, _ in named)


def headline_table(policies_dir: str | Path = "policies", *, n_uavs: int = 12,
                   charge_kj: float = 1.0, presets: Sequence[str] = PRESETS) -> str:
    """The Markdown table of :func:`headline_rows` (no trailing newline).

    Each cell is the card's mean coverage and, in brackets, that over EPG's on the same
    seeds; the bold cells are those above EPG.
    """
    rows = headline_rows(policies_dir, n_uavs=n_uavs, charge_kj=charge_kj, presets=presets)
    seeds = sorted({str(c["seeds"]) for r in rows for c in r["cells"].values() if c})
    head = [f"policy (U = {n_uavs}, k = {charge_kj:g})", *presets, "cards"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = []
        for p in presets:
            c = row["cells"].get(p)
            if c is None:
                cells.append("no shipped policy")
                continue
            ratio = c["mean"] / c["epg"] if c["epg"] else float("nan")
            text = f"{c['mean']:.4f} ({ratio:.3f} × EPG)"
            cells.append(f"**{text}**" if row["family"] and ratio > 1 else text)
        names = [(row["cells"].get(p) or {}).get("name") for p in presets]
        lines.append("| " + " | ".join([row["label"], *cells, _cards_text(names, presets)])
                     + " |")
    lines.append("")
    lines.append(f"Mean coverage ratio on seeds {', '.join(seeds)} as each card records it "
                 "(`python -m uavsb3.experiments.headline README.md` rewrites this table).")
    return "\n".join(lines)


def readme_table(text: str) -> str:
    """The text between the README's :data:`START` and :data:`END` markers, stripped.

    :raises ValueError: a marker missing, repeated or out of order.
    """
    if text.count(START) != 1 or text.count(END) != 1:
        raise ValueError(f"headline: the README needs exactly one {START!r} and one {END!r}")
    before, _, rest = text.partition(START)
    inside, _, _ = rest.partition(END)
    if END in before:
        raise ValueError(f"headline: {END!r} comes before {START!r}")
    return inside.strip()


def replace_table(text: str, table: str) -> str:
    """``text`` with the table between the markers replaced by ``table``."""
    readme_table(text)  # validates the markers
    before, _, rest = text.partition(START)
    _, _, after = rest.partition(END)
    return f"{before}{START}\n{table}\n{END}{after}"


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite (or, with ``--check``, compare) a README's headline table; 1 when it differs."""
    parser = argparse.ArgumentParser(prog="python -m uavsb3.experiments.headline",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("readme", type=Path, help="the Markdown file with the markers")
    parser.add_argument("--policies", type=Path, default=Path("policies"),
                        help="the folder of shipped cards (default: policies)")
    parser.add_argument("--check", action="store_true",
                        help="only report whether the file's table is the generated one")
    args = parser.parse_args(argv)
    text = args.readme.read_text(encoding="utf-8")
    table = headline_table(args.policies)
    if readme_table(text) == table:
        return 0
    if args.check:
        print(f"{args.readme}: the headline table differs from the cards' "
              f"(run python -m uavsb3.experiments.headline {args.readme})", file=sys.stderr)
        return 1
    atomic_write_text(args.readme, replace_table(text, table))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

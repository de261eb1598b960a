"""One Markdown table of the shipped policies, from their cards (``policies/*.json``):
coverage with its 95 % interval on the evaluation seeds beside EPG and greedy on the same
seeds, the warm start, UAV-steps, wall time and the per-U rows; then, for every (family,
preset, k) with both a policy trained at U = 12 and one trained on fields of mixed U
(``train_n_uavs`` on its card; looked for in ``policies/`` and ``policies/compared/``), the
two side by side at each U of their size rows (``--sizes`` when shipped) with EPG. Example::

    uavsb3 table policy --out results/policies.md

``python scripts/policy_table.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from uavsb3.core.io import atomic_write_text
from uavsb3.experiments.figures import FAMILIES, Family
from uavsb3.schedulers.card import TRAIN_UAVS, card_train_uavs, read_card

__all__ = ["main"]

#: Where compared-away policies go (read for the transfer tables only).
COMPARED = "compared"

Card = tuple[str, dict[str, Any]]


def _ci(entry: dict) -> str:
    lo, hi = entry.get("ci95", [None, None])
    return f"{entry['mean']:.4f} [{lo:.4f}, {hi:.4f}]" if lo is not None else f"{entry['mean']:.4f}"


def _cards(folder: Path) -> list[Card]:
    """(file stem, card) of every ``*.json`` in ``folder`` (none when it does not exist)."""
    return [(path.stem, read_card(path)) for path in sorted(folder.glob("*.json"))]


def _trained_at(card: dict[str, Any]) -> str:
    sizes = card_train_uavs(card)
    return ", ".join(map(str, sizes)) if sizes else str(card["scenario"]["n_uavs"])


def _summary(cards: list[Card]) -> list[str]:
    """The table of the shipped policies, their size rows and their commands."""
    lines = ["| policy | algo | warm start | acts | UAV-steps | wall (s) | coverage [95 % CI] "
             "| EPG | greedy | residual energy |", "|---|---|---|---|---:|---:|---|---|---|---:|"]
    for name, card in cards:
        cov, base = card.get("coverage") or {}, card.get("baselines") or {}
        if not cov:
            continue
        lines.append(
            f"| `{name}` | {card['algo']} | {card.get('warm_start') or '-'} | "
            f"{'argmax' if card['deterministic'] else 'sampled'} | {card['uav_steps']:,} | "
            f"{card['wall_time_s']} | {_ci(cov)} | {_ci(base['epg'])} | {_ci(base['greedy'])} | "
            f"{cov.get('residual_energy_ratio', float('nan')):.3f} |")
    lines += ["", "Seeds: " + ", ".join(sorted({str((c.get('coverage') or {}).get('seeds'))
                                                 for _, c in cards})), ""]
    for name, card in cards:
        rows = card.get("coverage_by_n_uavs") or []
        if rows:
            lines += [f"## `{name}` at other swarm sizes (trained at U = {_trained_at(card)})",
                      "", "| U | policy | EPG |", "|---:|---:|---:|"]
            lines += [f"| {r['n_uavs']} | {r['coverage']:.4f} | {r['epg']:.4f} |" for r in rows]
            lines.append("")
    lines += [f"- `{name}`: `{card['command']}`" for name, card in cards]
    return lines


# ------------------------------------------------------------------------- transfer tables
def _kind(card: dict[str, Any]) -> str | None:
    """``"mixed"`` (``train_n_uavs`` of two or more U), ``"u12"`` (trained at U = 12 only)
    or None."""
    sizes = card_train_uavs(card)
    if sizes is not None and len(sizes) > 1:
        return "mixed"
    at = sizes[0] if sizes else card["scenario"].get("n_uavs")
    return "u12" if at == TRAIN_UAVS else None


def transfer_groups(cards: list[Card]) -> list[tuple[Family, str, float, Card, Card]]:
    """(family, preset, k, U = 12 card, mixed-U card) for every pair of one family, preset
    and k; in family, preset, k, then name order."""
    groups: dict[tuple[str, str, float], dict[str, list[Card]]] = {}
    for name, card in cards:
        fam = next((f for f in FAMILIES.values() if f.owns(Path(name).name, card)), None)
        kind = _kind(card)
        if fam is None or kind is None:
            continue
        scen = card["scenario"]
        key = (fam.method, str(scen["preset"]), float(scen["charge_kj"]))
        groups.setdefault(key, {}).setdefault(kind, []).append((name, card))
    order = list(FAMILIES)
    out = []
    for (m, preset, k), kinds in sorted(groups.items(),
                                        key=lambda g: (order.index(g[0][0]), g[0][1:])):
        for u12 in kinds.get("u12", []):
            out += [(FAMILIES[m], preset, k, u12, mixed) for mixed in kinds.get("mixed", [])]
    return out


def _size_rows(card: dict[str, Any]) -> dict[int, dict[str, float]]:
    return {int(r["n_uavs"]): r for r in card.get("coverage_by_n_uavs") or []}


def _num(value: float | None, digits: int = 4) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _over(row: dict[str, float] | None) -> float | None:
    """A size row's coverage over its EPG (None without a row or with EPG at 0)."""
    if row is None or not row.get("epg"):
        return None
    return row["coverage"] / row["epg"]


def _epg_text(a: dict[str, float] | None, b: dict[str, float] | None) -> str:
    vals = [r["epg"] for r in (a, b) if r is not None]
    if len(vals) == 2 and not math.isclose(vals[0], vals[1], abs_tol=5e-5):
        return f"{vals[0]:.4f} / {vals[1]:.4f}"
    return _num(vals[0]) if vals else "–"


def transfer_table(family: Family, preset: str, k: float, u12: Card, mixed: Card
                   ) -> list[str]:
    """One U = 12 policy against one mixed-U policy at each U of their size rows."""
    (n12, c12), (nmx, cmx) = u12, mixed
    r12, rmx = _size_rows(c12), _size_rows(cmx)
    lines = [f"### {family.label}, {preset}, k = {k:g}: `{n12}` against `{nmx}`", "",
             f"`{nmx}` trained at U = {_trained_at(cmx)}. EPG on each card's size seeds "
             "(two values: the U = 12 card's / the mixed-U card's, when they differ); each "
             "ratio is the policy's mean coverage over its own card's EPG.", ""]
    if not r12 and not rmx:
        return [*lines, "Neither card has size rows (ship with `--sizes`).", ""]
    lines += ["| U | U = 12 policy | mixed-U policy | EPG | U = 12 / EPG | mixed-U / EPG |",
              "|---:|---:|---:|---:|---:|---:|"]
    for u in sorted(set(r12) | set(rmx)):
        a, b = r12.get(u), rmx.get(u)
        lines.append(f"| {u} | {_num(a and a['coverage'])} | {_num(b and b['coverage'])} | "
                     f"{_epg_text(a, b)} | {_num(_over(a), 3)} | {_num(_over(b), 3)} |")
    return [*lines, ""]


def transfer_section(cards: list[Card]) -> list[str]:
    """The comparison of U = 12 and mixed-U training, one table per pair."""
    groups = transfer_groups(cards)
    lines = ["## Trained at U = 12 against trained on mixed U", "",
             "Every (family, preset, k) with a U = 12 card and a mixed-U card "
             "(`train_n_uavs`), in `policies/` or `policies/compared/`, from the cards' size "
             "rows (`coverage_by_n_uavs`).", ""]
    if not groups:
        return [*lines, "No such pair yet.", ""]
    for group in groups:
        lines += transfer_table(*group)
    return lines


def main(argv: list[str] | None = None) -> int:
    """Write the table of the shipped policies (``--policies``) to ``--out``."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policies", type=Path, default=Path("policies"))
    p.add_argument("--out", type=Path, default=Path("results/policies.md"))
    args = p.parse_args(argv)
    cards = _cards(args.policies)
    compared = [(f"{COMPARED}/{name}", card)
                for name, card in _cards(args.policies / COMPARED)]
    lines = ["# Shipped policies (written by `scripts/policy_table.py` from the cards)", "",
             "Coverage measured through `uavsb3.load_policy` (sampled or greedy actions as the "
             "card says) on the card's evaluation seeds, EPG and greedy on the same seeds.", "",
             *_summary(cards), "", *transfer_section(cards + compared)]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out, "\n".join(lines) + "\n")
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

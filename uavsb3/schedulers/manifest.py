"""Which shipped card each figure cell and the demo use: ``policies/manifest.yml``.

A card's file name does not identify its weights (one name has held several policies over
time), and a choice made by folder position or file-name prefix changes when a file moves. So
the choice is data: one manifest beside the cards, a list of entries, each

.. code-block:: yaml

    - family: dual_exit          # a learned family of the figures (or "demo")
      preset: paper-uniform
      k: 1                       # the charging rate k of the cells it serves
      n_uavs: [12]               # the swarm sizes it serves: a list, or a range "4-40"
      card: dual_exit-paper-uniform-U12-k1
      sha256: 5b0f...            # of <card>.zip: the weights, not the name

For a cell (family, preset, k, U) the *first* entry in file order that matches serves it, so a
specialist is listed before the mixed-U card that covers the other sizes.

A card's parents need not serve a cell themselves: a specialist ``dual_exit`` that beats the
mixed-U card at its U may descend from a specialist ``mlp_dagger`` that does not. Such a
parent is kept as *lineage*: its zip and card in ``<policies_dir>/lineage/`` (out of the folder
that tables and figures read), listed by name and sha256 under ``lineage:``, serving nothing.
A lineage card must be an ancestor of a card of the manifest; once none descends from it, it
is pruned (:func:`unused_lineage`). :func:`manifest_policy`
returns that card's zip after checking its sha256: a zip replaced without the manifest being
updated is an error naming both hashes, never a silent change of a figure.
:func:`manifest_problems` lists what is wrong with a manifest (missing cards, hash mismatches,
duplicate cells, and, for cards that carry ``provenance``, parents that are missing, not in the
manifest or its lineage, or lead back to the card itself; lineage that no card descends from);
``tests/test_manifest.py`` asserts it is empty.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from filelock import FileLock

from uavsb3.core.io import atomic_write_text, file_sha256
from uavsb3.schedulers.card import CardError, read_card

__all__ = ["MANIFEST_FILE", "LINEAGE_DIR", "ManifestEntry", "LineageEntry", "read_manifest",
           "read_lineage", "write_manifest", "manifest_lock", "manifest_policy", "manifest_entry",
           "manifest_problems", "unused_lineage", "card_parents", "parse_sizes"]

#: The manifest's file name inside a policies folder.
MANIFEST_FILE = "manifest.yml"
#: The folder (inside a policies folder) of the lineage cards: parents that serve no cell.
LINEAGE_DIR = "lineage"
_FIELDS = ("family", "preset", "k", "n_uavs", "card", "sha256")
_LINEAGE_FIELDS = ("card", "sha256")


def parse_sizes(value: Any, where: str = "n_uavs") -> tuple[int, ...]:
    """``[12]``, ``[4, 8]`` or ``"4-40"`` (every U of the figures' axis in that range is served:
    the range is kept as its two ends) -> sorted sizes; a range gives ``(lo, hi)``."""
    if isinstance(value, str):
        lo, sep, hi = value.partition("-")
        if not sep or not lo.strip().isdigit() or not hi.strip().isdigit():
            raise CardError(f"{where}: expected a list of swarm sizes or a range 'A-B', "
                            f"got {value!r}")
        a, b = int(lo), int(hi)
        if not 0 < a <= b:
            raise CardError(f"{where}: range {value!r} must be 0 < A <= B")
        return (a, b)
    if (not isinstance(value, list) or not value
            or not all(isinstance(u, int) and not isinstance(u, bool) and u > 0 for u in value)):
        raise CardError(f"{where}: expected a non-empty list of positive swarm sizes or a range "
                        f"'A-B', got {value!r}")
    return tuple(sorted(set(value)))


@dataclass(frozen=True)
class ManifestEntry:
    """One line of the manifest (see the module docstring).

    :ivar sizes: the served sizes; with ``is_range`` the two ends of a range.
    """

    family: str
    preset: str
    k: float
    sizes: tuple[int, ...]
    is_range: bool
    card: str
    sha256: str

    def serves(self, family: str, preset: str, charge_kj: float, n_uavs: int) -> bool:
        """Whether this entry is a candidate for the cell (family, preset, k, U)."""
        if family != self.family or preset != self.preset:
            return False
        if not math.isclose(float(charge_kj), self.k):
            return False
        if self.is_range:
            return self.sizes[0] <= int(n_uavs) <= self.sizes[-1]
        return int(n_uavs) in self.sizes

    def as_dict(self) -> dict[str, Any]:
        sizes: Any = (f"{self.sizes[0]}-{self.sizes[-1]}" if self.is_range
                      else list(self.sizes))
        return {"family": self.family, "preset": self.preset, "k": self.k, "n_uavs": sizes,
                "card": self.card, "sha256": self.sha256}


@dataclass(frozen=True)
class LineageEntry:
    """A parent kept for the lineage of manifest cards; it serves no cell. Its files are
    ``<policies_dir>/lineage/<card>.zip`` and ``.json``."""

    card: str
    sha256: str

    def zip_path(self, policies_dir: str | Path) -> Path:
        return Path(policies_dir) / LINEAGE_DIR / f"{self.card}.zip"

    def as_dict(self) -> dict[str, Any]:
        return {"card": self.card, "sha256": self.sha256}


def _check_sha(value: Any, where: str) -> None:
    if not isinstance(value, str) or len(value) != 64:
        raise CardError(f"{where}: sha256 must be 64 hex digits, got {value!r}")


def _lineage_entry(raw: Any, i: int) -> LineageEntry:
    where = f"manifest lineage entry {i}"
    if not isinstance(raw, dict) or set(raw) != set(_LINEAGE_FIELDS):
        raise CardError(f"{where}: expected a mapping with exactly {list(_LINEAGE_FIELDS)}, "
                        f"got {raw!r:.80}")
    if not isinstance(raw["card"], str) or not raw["card"]:
        raise CardError(f"{where}: card must be a non-empty string, got {raw['card']!r}")
    _check_sha(raw["sha256"], where)
    return LineageEntry(raw["card"], raw["sha256"])


def _entry(raw: Any, i: int) -> ManifestEntry:
    where = f"manifest entry {i}"
    if not isinstance(raw, dict):
        raise CardError(f"{where}: expected a mapping with {list(_FIELDS)}, got {raw!r:.80}")
    missing = [f for f in _FIELDS if f not in raw]
    unknown = sorted(set(raw) - set(_FIELDS))
    if missing or unknown:
        raise CardError(f"{where}: missing {missing}, unknown {unknown}; expected exactly "
                        f"{list(_FIELDS)}")
    for key in ("family", "preset", "card", "sha256"):
        if not isinstance(raw[key], str) or not raw[key]:
            raise CardError(f"{where}: {key} must be a non-empty string, got {raw[key]!r}")
    if isinstance(raw["k"], bool) or not isinstance(raw["k"], int | float) or raw["k"] <= 0:
        raise CardError(f"{where}: k must be a positive number, got {raw['k']!r}")
    _check_sha(raw["sha256"], where)
    sizes = parse_sizes(raw["n_uavs"], f"{where}: n_uavs")
    return ManifestEntry(raw["family"], raw["preset"], float(raw["k"]), sizes,
                         isinstance(raw["n_uavs"], str), raw["card"], raw["sha256"])


def _load(policies_dir: str | Path) -> dict[str, Any]:
    path = Path(policies_dir) / MANIFEST_FILE
    if not path.is_file():
        raise CardError(f"manifest: no such file {str(path)!r} (it says which card each figure "
                        "cell uses; see uavsb3.schedulers.manifest)")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as err:
        raise CardError(f"manifest: {path} is not valid YAML ({err})") from err
    if not isinstance(data, dict) or not isinstance(data.get("cards"), list):
        raise CardError(f"manifest: {path} must be a mapping with a list 'cards'")
    if not isinstance(data.get("lineage", []), list):
        raise CardError(f"manifest: {path}: 'lineage' must be a list, got "
                        f"{data['lineage']!r:.80}")
    return data


def read_manifest(policies_dir: str | Path = "policies") -> list[ManifestEntry]:
    """The entries of ``<policies_dir>/manifest.yml`` in file order.

    :raises CardError: no manifest, not YAML, or a malformed entry (naming it).
    """
    return [_entry(r, i) for i, r in enumerate(_load(policies_dir)["cards"])]


def read_lineage(policies_dir: str | Path = "policies") -> list[LineageEntry]:
    """The manifest's lineage entries (parents that serve no cell), in file order."""
    return [_lineage_entry(r, i) for i, r in enumerate(_load(policies_dir).get("lineage", []))]


_HEADER = """\
# Which shipped card each figure cell and the demo use (uavsb3.schedulers.manifest).
# For a cell (family, preset, k, U) the first entry that matches serves it; sha256 is the
# zip's, so a replaced zip fails loudly instead of changing a figure. Written by
# uavsb3.schedulers.manifest.write_manifest; tests/test_manifest.py checks it.
# 'lineage' lists parents of those cards that serve no cell (their files are in lineage/).
"""


def _lines(entries: Sequence[ManifestEntry | LineageEntry]) -> str:
    # One entry a line, in order: the order is the choice, so a diff shows it at a glance.
    return "".join("- " + yaml.safe_dump(e.as_dict(), sort_keys=False, default_flow_style=True,
                                         width=10_000).strip() + "\n" for e in entries)


def write_manifest(entries: Sequence[ManifestEntry], policies_dir: str | Path = "policies",
                   lineage: Sequence[LineageEntry] | None = None) -> Path:
    """Write ``entries`` (in order) and ``lineage`` as ``<policies_dir>/manifest.yml``,
    atomically; ``lineage=None`` keeps the lineage the file has now (none for a new file)."""
    folder = Path(policies_dir)
    if lineage is None:
        lineage = read_lineage(folder) if (folder / MANIFEST_FILE).is_file() else []
    body = "version: 1\ncards:\n" + _lines(entries)
    if lineage:
        body += "lineage:\n" + _lines(lineage)
    return atomic_write_text(folder / MANIFEST_FILE, _HEADER + body)


@contextmanager
def manifest_lock(policies_dir: str | Path = "policies") -> Iterator[None]:
    """Hold ``<policies_dir>/.manifest.lock`` (git-ignored) while reading, changing and
    writing the manifest: two adopting commands at once would otherwise each write back the
    manifest they read, and the later one would undo the earlier one's change."""
    with FileLock(str(Path(policies_dir) / ".manifest.lock")):
        yield


_HASHES: dict[tuple[str, int, int], str] = {}


def _zip_sha256(path: Path) -> str:
    """``file_sha256(path)``, remembered while the file's size and mtime stay the same (a
    figure asks for the same 24 MB zip in every cell it serves)."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _HASHES:
        _HASHES[key] = file_sha256(path)
    return _HASHES[key]


def manifest_entry(family: str, preset: str, charge_kj: float, n_uavs: int,
                   policies_dir: str | Path = "policies") -> ManifestEntry | None:
    """The entry that serves the cell, or None (no manifest file counts as no entry)."""
    if not (Path(policies_dir) / MANIFEST_FILE).is_file():
        return None
    return next((e for e in read_manifest(policies_dir)
                 if e.serves(family, preset, charge_kj, n_uavs)), None)


def manifest_policy(family: str, preset: str, charge_kj: float, n_uavs: int,
                    policies_dir: str | Path = "policies") -> Path | None:
    """The zip of the card that serves (family, preset, k, U), checked against its sha256;
    None when no entry serves the cell.

    :raises CardError: the entry's zip is missing or holds other weights than the manifest
        says.
    """
    entry = manifest_entry(family, preset, charge_kj, n_uavs, policies_dir)
    if entry is None:
        return None
    zip_path = Path(policies_dir) / f"{entry.card}.zip"
    if not zip_path.is_file():
        raise CardError(f"manifest: card {entry.card!r} ({family}, {preset}, k {charge_kj:g}) "
                        f"has no zip {str(zip_path)!r}")
    actual = _zip_sha256(zip_path)
    if actual != entry.sha256:
        raise CardError(f"manifest: {zip_path} has sha256 {actual[:12]}..., the manifest says "
                        f"{entry.sha256[:12]}...: the zip was replaced without updating "
                        f"{MANIFEST_FILE}")
    return zip_path


def card_parents(card: Mapping[str, Any]) -> Iterator[dict[str, Any]]:
    """The parent references (``name``, ``sha256``, ...) of a card's ``provenance``."""
    prov = card.get("provenance")
    if isinstance(prov, dict):
        for parent in prov.get("parents") or []:
            if isinstance(parent, dict):
                yield parent


def _ancestors(start: str, cards: dict[str, dict[str, Any]], by_sha: dict[str, str]
               ) -> tuple[set[str], str | None]:
    """The names of ``start``'s ancestors among ``cards`` (by their sha256 in ``by_sha``),
    and the card through which its parents lead back to ``start`` (None: no loop)."""
    stack, seen = [start], set()
    while stack:
        current = stack.pop()
        for parent in card_parents(cards.get(current, {})):
            nxt = by_sha.get(str(parent.get("sha256")))
            if nxt == start:
                return seen, current
            if nxt is not None and nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return seen, None


def _read_cards(folder: Path, named: Sequence[tuple[str, str, Path]], problems: list[str]
                ) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """Each (name, sha256, zip)'s card and the name of each zip's actual sha256; what is
    missing or does not match goes to ``problems``."""
    cards: dict[str, dict[str, Any]] = {}
    by_sha: dict[str, str] = {}
    for name, sha, zip_path in named:
        if not zip_path.is_file():
            problems.append(f"{name}: no zip {zip_path}")
            continue
        actual = _zip_sha256(zip_path)
        if actual != sha:
            problems.append(f"{name}: zip sha256 {actual[:12]}..., manifest {sha[:12]}...")
        try:
            cards[name] = read_card(zip_path)
        except CardError as err:
            problems.append(f"{name}: {err}")
            continue
        by_sha[actual] = name
    return cards, by_sha


def unused_lineage(policies_dir: str | Path = "policies",
                   entries: Sequence[ManifestEntry] | None = None,
                   lineage: Sequence[LineageEntry] | None = None) -> list[LineageEntry]:
    """The lineage entries that no card of the manifest descends from (by sha256).
    ``entries`` and ``lineage`` stand for the file's (a manifest about to be written)."""
    folder = Path(policies_dir)
    entries = read_manifest(folder) if entries is None else entries
    lineage = read_lineage(folder) if lineage is None else lineage
    cards, by_sha = _read_cards(folder, [(e.card, e.sha256, folder / f"{e.card}.zip")
                                         for e in entries]
                                + [(e.card, e.sha256, e.zip_path(folder)) for e in lineage], [])
    used: set[str] = set()
    for e in entries:
        used |= _ancestors(e.card, cards, by_sha)[0]
    return [e for e in lineage if e.card not in used]


def manifest_problems(policies_dir: str | Path = "policies") -> list[str]:
    """Everything wrong with the manifest of ``policies_dir`` (empty: all is well).

    Checks: each entry's zip and card exist and the zip's sha256 is the entry's (lineage
    entries' in ``lineage/``); no two entries are identical cells; no lineage card shares a
    name with a manifest card; for each card with ``provenance``: each parent (by sha256) is
    a card of the manifest or its lineage, and following parents never leads back to the
    card; and each lineage card is an ancestor of a manifest card.
    """
    folder = Path(policies_dir)
    try:
        entries, lineage = read_manifest(folder), read_lineage(folder)
    except CardError as err:
        return [str(err)]
    problems: list[str] = []
    seen: set[tuple[str, str, float, tuple[int, ...], bool]] = set()
    for e in entries:
        cell = (e.family, e.preset, e.k, e.sizes, e.is_range)
        if cell in seen:
            problems.append(f"{e.card}: a second entry for the same cells {cell}")
        seen.add(cell)
    names = {e.card for e in entries}
    problems += [f"{e.card}: a lineage card with the name of a manifest card"
                 for e in lineage if e.card in names]
    cards, by_sha = _read_cards(folder, [(e.card, e.sha256, folder / f"{e.card}.zip")
                                         for e in entries]
                                + [(e.card, e.sha256, e.zip_path(folder)) for e in lineage],
                                problems)
    for name, card in cards.items():
        for parent in card_parents(card):
            sha = str(parent.get("sha256"))
            if sha not in by_sha:
                problems.append(f"{name}: parent {parent.get('name')!r} (sha256 {sha[:12]}...) "
                                "is not a card of the manifest or its lineage")
    used: set[str] = set()
    for name in cards:
        ancestors, via = _ancestors(name, cards, by_sha)
        if via is not None:
            problems.append(f"{name}: its parents lead back to itself (via {via})")
        if name in names:
            used |= ancestors
    problems += [f"{e.card}: a lineage card that no manifest card descends from"
                 for e in lineage if e.card in cards and e.card not in used]
    return problems

"""policies/manifest.yml: which card serves each figure cell, pinned by sha256, and its
lineage rules (a parent missing, outside the manifest, or leading back to the card fails)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import file_sha256
from uavsb3.experiments.figures import FAMILIES, FIGURES, RATES, UAVS
from uavsb3.schedulers.card import CardError, find_policy
from uavsb3.schedulers.manifest import (
    LineageEntry,
    ManifestEntry,
    manifest_policy,
    manifest_problems,
    read_lineage,
    read_manifest,
    unused_lineage,
    write_manifest,
)

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"
SOURCE = "mlp_dagger-paper-uniform-U12-k1"  # a small shipped card to copy into fixtures


def test_shipped_manifest_has_no_problems():
    assert manifest_problems(POLICIES) == []


def test_every_manifest_card_is_a_top_level_shipped_card():
    for entry in read_manifest(POLICIES):
        assert (POLICIES / f"{entry.card}.json").is_file(), entry.card


def test_manifest_serves_the_cells_the_folder_rule_chose():
    """The manifest was written from the folder rule of find_policy; while no rebuilt card
    replaces one, both must pick the same file in the figure cells (a family with no card
    for a cell has no entry either); the ends of the U axis and the specialists' U = 12."""
    for family in FAMILIES.values():
        for preset in FIGURES.values():
            for k in RATES:
                for u in (UAVS[0], 8, 12, 16, UAVS[-1]):
                    cfg = ScenarioConfig.preset(preset, n_uavs=u, charge_kj=k)
                    by_rule = find_policy(family.algo, cfg, POLICIES, preset=preset,
                                          prefix=family.prefix)
                    by_manifest = manifest_policy(family.method, preset, k, u, POLICIES)
                    assert by_manifest == by_rule, (family.method, preset, k, u)


def _card(folder: Path, name: str, parents: list[dict] | None = None) -> ManifestEntry:
    """Copy the source card as ``name`` (its zip made distinct by one appended byte, so
    each fixture card has its own sha256), with the given provenance parents."""
    zip_path = folder / f"{name}.zip"
    zip_path.write_bytes((POLICIES / f"{SOURCE}.zip").read_bytes() + name.encode())
    card = json.loads((POLICIES / f"{SOURCE}.json").read_text())
    if parents is not None:
        card["provenance"] = {"recipe": "test", "stage": name, "parents": parents}
    (folder / f"{name}.json").write_text(json.dumps(card))
    return ManifestEntry("mlp_dagger", "paper-uniform", 1.0, (12,), False, name,
                         file_sha256(zip_path))


def _ref(entry: ManifestEntry) -> dict:
    return {"role": "base", "name": entry.card, "sha256": entry.sha256}


def test_a_clean_lineage_passes(tmp_path):
    a = _card(tmp_path, "a", [])
    b = _card(tmp_path, "b", [_ref(a)])
    write_manifest([a, b.__class__(**{**b.__dict__, "sizes": (24,)})], tmp_path)
    assert manifest_problems(tmp_path) == []


def test_a_parent_outside_the_manifest_fails(tmp_path):
    a = _card(tmp_path, "a", [])
    b = _card(tmp_path, "b", [_ref(a)])
    write_manifest([b], tmp_path)
    problems = manifest_problems(tmp_path)
    assert len(problems) == 1 and "is not a card of the manifest" in problems[0]


def test_a_missing_parent_fails(tmp_path):
    b = _card(tmp_path, "b", [{"role": "base", "name": "gone", "sha256": "0" * 64}])
    write_manifest([b], tmp_path)
    assert any("'gone'" in p for p in manifest_problems(tmp_path))


def test_a_card_that_is_its_own_ancestor_fails(tmp_path):
    a = _card(tmp_path, "a", [])
    b = _card(tmp_path, "b", [_ref(a)])
    # a now names b as its parent: a -> b -> a
    card = json.loads((tmp_path / "a.json").read_text())
    card["provenance"]["parents"] = [_ref(b)]
    (tmp_path / "a.json").write_text(json.dumps(card))
    write_manifest([a, b.__class__(**{**b.__dict__, "sizes": (24,)})], tmp_path)
    assert any("lead back to itself" in p for p in manifest_problems(tmp_path))


def _lineage(folder: Path, name: str, parents: list[dict]) -> LineageEntry:
    """A fixture card moved into ``lineage/``: a parent that serves no cell."""
    entry = _card(folder, name, parents)
    (folder / "lineage").mkdir(exist_ok=True)
    for suffix in (".zip", ".json"):
        (folder / f"{name}{suffix}").rename(folder / "lineage" / f"{name}{suffix}")
    return LineageEntry(name, entry.sha256)


def test_a_parent_kept_as_lineage_passes_and_serves_no_cell(tmp_path):
    root = _lineage(tmp_path, "root", [])
    mid = _lineage(tmp_path, "mid", [{"role": "base", "name": "root", "sha256": root.sha256}])
    b = _card(tmp_path, "b", [{"role": "base", "name": "mid", "sha256": mid.sha256}])
    write_manifest([b], tmp_path, lineage=[root, mid])
    assert manifest_problems(tmp_path) == [] and unused_lineage(tmp_path) == []
    assert read_lineage(tmp_path) == [root, mid]
    write_manifest([b], tmp_path)  # lineage=None keeps the file's lineage
    assert read_lineage(tmp_path) == [root, mid]
    assert manifest_policy("mlp_dagger", "paper-uniform", 1, 12, tmp_path).stem == "b"


def test_lineage_no_card_descends_from_fails(tmp_path):
    stray = _lineage(tmp_path, "stray", [])
    a = _card(tmp_path, "a", [])
    write_manifest([a], tmp_path, lineage=[stray])
    assert unused_lineage(tmp_path) == [stray]
    assert manifest_problems(tmp_path) == [
        "stray: a lineage card that no manifest card descends from"]


def test_a_lineage_card_with_a_manifest_cards_name_or_a_wrong_hash_fails(tmp_path):
    a = _card(tmp_path, "a", [])
    twin = _lineage(tmp_path, "twin", [])
    (tmp_path / "lineage" / "twin.zip").rename(tmp_path / "lineage" / "a.zip")
    (tmp_path / "lineage" / "twin.json").rename(tmp_path / "lineage" / "a.json")
    b = _card(tmp_path, "b", [{"role": "base", "name": "a", "sha256": twin.sha256}])
    write_manifest([a, b.__class__(**{**b.__dict__, "sizes": (24,)})], tmp_path,
                   lineage=[LineageEntry("a", twin.sha256)])
    assert manifest_problems(tmp_path) == ["a: a lineage card with the name of a manifest card"]
    write_manifest([b], tmp_path, lineage=[LineageEntry("a", "0" * 64)])
    problems = manifest_problems(tmp_path)
    assert any("a: zip sha256" in p for p in problems)


def test_a_malformed_lineage_entry_is_named(tmp_path):
    import yaml

    good = {"family": "x", "preset": "p", "k": 1, "n_uavs": [12], "card": "c",
            "sha256": "0" * 64}
    (tmp_path / "manifest.yml").write_text(yaml.safe_dump(
        {"cards": [good], "lineage": [{"card": "c2"}]}))
    with pytest.raises(CardError, match="lineage entry 0: expected a mapping with exactly"):
        read_lineage(tmp_path)
    (tmp_path / "manifest.yml").write_text(yaml.safe_dump({"cards": [good], "lineage": "c2"}))
    with pytest.raises(CardError, match="'lineage' must be a list"):
        read_manifest(tmp_path)


def test_a_replaced_zip_is_refused_naming_both_hashes(tmp_path):
    a = _card(tmp_path, "a", [])
    write_manifest([a], tmp_path)
    assert manifest_policy("mlp_dagger", "paper-uniform", 1, 12, tmp_path) == tmp_path / "a.zip"
    (tmp_path / "a.zip").write_bytes((tmp_path / "a.zip").read_bytes() + b"x")
    with pytest.raises(CardError, match="replaced without updating"):
        manifest_policy("mlp_dagger", "paper-uniform", 1, 12, tmp_path)
    assert any("zip sha256" in p for p in manifest_problems(tmp_path))


def test_first_matching_entry_serves_and_ranges_cover(tmp_path):
    special = _card(tmp_path, "special", [])
    wide = _card(tmp_path, "wide", [])
    wide = wide.__class__(**{**wide.__dict__, "sizes": (4, 40), "is_range": True})
    write_manifest([special, wide], tmp_path)
    pick = lambda u: manifest_policy("mlp_dagger", "paper-uniform", 1, u, tmp_path)  # noqa: E731
    assert pick(12).stem == "special"
    assert pick(4).stem == pick(40).stem == "wide"
    assert pick(44) is None
    assert manifest_policy("mlp_dagger", "paper-uniform", 2, 12, tmp_path) is None


@pytest.mark.parametrize("bad, match", [
    ({"family": "x"}, "missing"),
    ({"family": "x", "preset": "p", "k": 1, "n_uavs": "40-4", "card": "c", "sha256": "0" * 64},
     "0 < A <= B"),
    ({"family": "x", "preset": "p", "k": -1, "n_uavs": [12], "card": "c", "sha256": "0" * 64},
     "k must be a positive number"),
    ({"family": "x", "preset": "p", "k": 1, "n_uavs": [12], "card": "c", "sha256": "abc"},
     "64 hex digits"),
    ({"family": "x", "preset": "p", "k": 1, "n_uavs": [12], "card": "c", "sha256": "0" * 64,
      "extra": 1}, "unknown"),
])
def test_a_malformed_entry_is_named(tmp_path, bad, match):
    import yaml

    (tmp_path / "manifest.yml").write_text(yaml.safe_dump({"cards": [bad]}))
    with pytest.raises(CardError, match=match):
        read_manifest(tmp_path)


def test_no_manifest_is_a_clear_error(tmp_path):
    with pytest.raises(CardError, match="no such file"):
        read_manifest(tmp_path)
    shutil.rmtree(tmp_path)

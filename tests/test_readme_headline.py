"""The README's headline table is the one the shipped cards give (uavsb3.experiments.headline).

A card shipped, replaced or moved to ``policies/compared/`` changes the generated table, and
this test then fails until ``python -m uavsb3.experiments.headline README.md`` is rerun."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from uavsb3.experiments.headline import (
    END,
    START,
    headline_rows,
    headline_table,
    main,
    readme_table,
    replace_table,
)
from uavsb3.schedulers.manifest import MANIFEST_FILE, read_manifest, write_manifest

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"


def test_the_readme_table_is_the_generated_one():
    readme = readme_table((ROOT / "README.md").read_text(encoding="utf-8"))
    generated = headline_table(POLICIES)
    assert readme == generated, (
        "README.md's headline table differs from the cards' "
        "(run: python -m uavsb3.experiments.headline README.md)\n" + generated)


def _copy_cards(dst: Path) -> Path:
    """The top of ``policies/`` in ``dst``: cards and manifest copied (so they can be edited),
    zips linked."""
    dst.mkdir()
    for card in POLICIES.glob("*.json"):
        shutil.copy(card, dst / card.name)
        (dst / f"{card.stem}.zip").symlink_to(card.with_suffix(".zip"))
    if (POLICIES / MANIFEST_FILE).is_file():
        shutil.copy(POLICIES / MANIFEST_FILE, dst / MANIFEST_FILE)
    return dst


def test_a_changed_card_changes_the_table(tmp_path):
    folder = _copy_cards(tmp_path / "policies")
    before = headline_table(folder)
    card_path = folder / "dual_exit-paper-uniform-U12-k1.json"
    card = json.loads(card_path.read_text(encoding="utf-8"))
    card["coverage"]["mean"] = 0.3
    card_path.write_text(json.dumps(card), encoding="utf-8")
    after = headline_table(folder)
    assert before != after and "0.3000 (0.721 × EPG)" in after


def test_a_family_without_a_card_is_reported_not_filled_in(tmp_path):
    folder = _copy_cards(tmp_path / "policies")
    for suffix in (".json", ".zip"):
        (folder / f"drqn-paper-clustered-U12-k1{suffix}").unlink()
    if (folder / MANIFEST_FILE).is_file():
        write_manifest([e for e in read_manifest(folder)
                        if e.card != "drqn-paper-clustered-U12-k1"], folder)
    rows = {r["family"]: r for r in headline_rows(folder)}
    assert rows["drqn"]["cells"]["paper-clustered"] is None
    assert "| DRQN | " in headline_table(folder) and "no shipped policy" in headline_table(folder)


def test_cards_that_disagree_on_epg_are_refused(tmp_path):
    folder = _copy_cards(tmp_path / "policies")
    card_path = folder / "mlp_dagger-paper-uniform-U12-k1.json"
    card = json.loads(card_path.read_text(encoding="utf-8"))
    card["baselines"]["epg"]["mean"] = 0.5
    card_path.write_text(json.dumps(card), encoding="utf-8")
    with pytest.raises(ValueError, match="disagree on baselines.epg"):
        headline_rows(folder)


def test_markers_and_the_rewrite(tmp_path):
    with pytest.raises(ValueError, match="exactly one"):
        readme_table("no markers here")
    with pytest.raises(ValueError, match="comes before"):
        readme_table(f"{END}\n{START}")
    text = f"# t\n{START}\nold\n{END}\nafter\n"
    assert replace_table(text, "new") == f"# t\n{START}\nnew\n{END}\nafter\n"
    readme = tmp_path / "README.md"
    readme.write_text(text, encoding="utf-8")
    assert main([str(readme), "--policies", str(POLICIES), "--check"]) == 1
    assert main([str(readme), "--policies", str(POLICIES)]) == 0
    assert readme_table(readme.read_text(encoding="utf-8")) == headline_table(POLICIES)
    assert main([str(readme), "--policies", str(POLICIES), "--check"]) == 0

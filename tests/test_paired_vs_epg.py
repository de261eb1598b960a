"""uavsb3 table paired-vs-epg (uavsb3.experiments.paired_vs_epg) on a shipped MLP card and two
fields."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from uavsb3.experiments import paired_vs_epg

ROOT = Path(__file__).resolve().parents[1]
CARD = ROOT / "policies" / "mlp_exit-paper-uniform-U12-k1.zip"


def _script():
    return paired_vs_epg


def test_the_table_pairs_the_policy_with_epg_on_the_same_seeds(tmp_path):
    script = _script()
    out = tmp_path / "paired"
    assert script.main(["--policies", str(CARD), "--seeds", "9000-9001", "--out", str(out)]) == 0
    (row,) = list(csv.DictReader(out.with_suffix(".csv").open()))
    assert row["policy"] == CARD.stem and row["seeds"] == "9000-9001"
    diff = float(row["coverage"]) - float(row["epg_coverage"])
    assert float(row["diff_vs_epg"]) == pytest.approx(diff, abs=2e-4)
    assert row["seeds_above_epg"].endswith("/2")
    assert "`mlp_exit-paper-uniform-U12-k1`" in out.with_suffix(".md").read_text()


def test_bad_arguments_name_themselves(tmp_path):
    script = _script()
    with pytest.raises(SystemExit):
        script.main(["--policies", str(tmp_path / "none.zip"), "--out", str(tmp_path / "x")])
    with pytest.raises(SystemExit):
        script.main(["--policies", str(CARD), "--seeds", "9000", "--out", str(tmp_path / "x")])

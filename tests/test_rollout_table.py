"""uavsb3 table rollout (uavsb3.experiments.rollout_table): the planner it measures is built
from its options, and its table keeps one layout when rows of an older layout are in the CSV."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from uavsb3.experiments import rollout_table
from uavsb3.schedulers import EPGScheduler
from uavsb3.schedulers.rollout import RolloutScheduler

BASE = Path(__file__).resolve().parents[1] / "policies" / "mlp_dagger-paper-uniform-U12-k1.zip"


class _Result:
    def __init__(self, n: int, value: float):
        self._values = np.full(n, value)

    def values(self, metric: str) -> np.ndarray:
        assert metric == "coverage_ratio"
        return self._values


@pytest.fixture()
def table(monkeypatch):
    """The script with ``evaluate`` replaced by a recorder (no episode is played)."""
    module = rollout_table
    seen: list[object] = []

    def fake_evaluate(scheduler, config, seeds):
        seen.append(scheduler)
        return _Result(len(seeds), 0.5 if isinstance(scheduler, RolloutScheduler) else 0.4)

    monkeypatch.setattr(module, "evaluate", fake_evaluate)
    return module, seen


def _rows(out: Path) -> list[dict[str, str]]:
    with out.with_suffix(".csv").open() as f:
        return list(csv.DictReader(f))


def test_cap_and_hint_reach_the_planner_and_the_row(table, tmp_path: Path):
    module, seen = table
    out = tmp_path / "rollout"
    assert module.main(["--presets", "paper-uniform", "--base", str(BASE), "--seeds", "1-3",
                        "--battery-value", "10", "--max-improved", "3", "--hint", "epg",
                        "--out", str(out)]) == 0
    planner = next(s for s in seen if isinstance(s, RolloutScheduler))
    assert planner.max_improved == 3
    assert isinstance(planner.hint, EPGScheduler)
    row = _rows(out)[0]
    assert (row["max_improved"], row["hint"]) == ("3", "epg")
    assert float(row["rollout_coverage"]) == 0.5


def test_default_planner_has_no_cap_and_no_hint(table, tmp_path: Path):
    module, seen = table
    out = tmp_path / "rollout"
    module.main(["--presets", "paper-uniform", "--base", str(BASE), "--seeds", "1-2",
                 "--battery-value", "10", "--out", str(out)])
    planner = next(s for s in seen if isinstance(s, RolloutScheduler))
    assert planner.max_improved == 0 and planner.hint is None
    assert (_rows(out)[0]["max_improved"], _rows(out)[0]["hint"]) == ("0", "none")


def test_older_rows_are_filled_in_and_every_table_line_has_the_header_s_cells(table,
                                                                             tmp_path: Path):
    module, _ = table
    out = tmp_path / "rollout"
    module.main(["--presets", "paper-uniform", "--base", str(BASE), "--seeds", "1-2",
                 "--battery-value", "10", "--out", str(out)])
    # An older layout: no terminal, continuation, cap or hint column.
    old = {k: v for k, v in _rows(out)[0].items()
           if k not in ("terminal", "continuation", "max_improved", "hint")}
    csv_path = out.with_suffix(".csv")
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(old))
        writer.writeheader()
        writer.writerow(old)
    module.main(["--presets", "paper-uniform", "--base", str(BASE), "--seeds", "1-2",
                 "--battery-value", "10", "--max-improved", "2", "--out", str(out)])
    rows = _rows(out)
    assert [(r["terminal"], r["continuation"], r["max_improved"], r["hint"]) for r in rows] \
        == [("battery", "sampled", "0", "none"), ("battery", "sampled", "2", "none")]
    lines = [ln for ln in out.with_suffix(".md").read_text().splitlines() if ln.startswith("|")]
    assert len(lines) == 4  # header, separator, two rows
    assert len({ln.count("|") for ln in lines}) == 1

"""scripts/bench_rollout.py (uavsb3.experiments.bench_rollout) on a tiny run: what it writes,
and that its planners agree label for label (no time is asserted)."""

from __future__ import annotations

import csv

import pytest

from uavsb3.experiments.bench_rollout import PLANNERS, main


def test_a_tiny_benchmark_writes_its_tables_and_the_planners_agree(tmp_path):
    out = tmp_path / "bench"
    assert main(["--fields", "9000", "--starts", "0", "3", "--slots", "1",
                 "--coverage-fields", "9000-9001", "--coverage-horizon", "2",
                 "--profile-slots", "1", "--top", "3", "--battery-value", "11.8",
                 "--out", str(out)]) == 0
    text = (tmp_path / "bench.md").read_text()
    assert "python scripts/bench_rollout.py --fields 9000 " in text
    assert "load average" in text and "Top costs" in text and "fast − reference" in text
    rows = list(csv.DictReader((tmp_path / "bench.csv").open()))
    labels = {r["planner"]: r for r in rows if r["kind"] == "labels"}
    assert set(labels) == set(PLANNERS)
    for row in labels.values():  # 2 starts x 1 slot x 1 field x 12 UAVs
        assert int(row["labels"]) == 24 and int(row["same_slots"]) == int(row["slots"]) == 2
    assert int(labels["fast"]["policy_rows"]) < int(labels["today"]["policy_rows"])
    episodes = {r["planner"]: r for r in rows if r["kind"] == "episodes"}
    assert set(episodes) == {"reference", "fast"}
    assert all(int(r["same_slots"]) == int(r["slots"]) == 2 for r in episodes.values())
    cov = [r for r in rows if r["kind"] == "coverage"]
    assert [r["field"] for r in cov] == ["9000", "9000", "9001", "9001"]
    assert cov[0]["coverage"] == cov[1]["coverage"] and cov[2]["coverage"] == cov[3]["coverage"]


@pytest.mark.parametrize("bad", [["--slots", "0"], ["--starts", "-1"],
                                 ["--starts", "999", "--slots", "5"],
                                 ["--coverage-fields", "9000"], ["--battery-value", "-1"]])
def test_bad_options_are_refused_by_name(bad, tmp_path, capsys):
    with pytest.raises(SystemExit):
        main([*bad, "--out", str(tmp_path / "x"), "--profile-slots", "0"])
    assert bad[0] in capsys.readouterr().err

"""The verdicts of figures.md and the claim-(b) tables on hand-made records whose answer is
known: paired differences (``>`` / ``<`` only where the paired interval excludes 0), the Welch
interval across cells, the rliable-style aggregate (IQM, probability of improvement) against
its definitions, the fields needed for a ±0.01 interval, and the claim-(b) table's rows,
cache and errors."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from uavsb3.experiments.figures import figures_markdown, summarise
from uavsb3.experiments.figures.claims import (
    Diff,
    aggregate_vs_epg,
    n_for_half_width,
    paired,
    welch,
)
from uavsb3.experiments.figures.claims_power import power_markdown, power_rows
from uavsb3.experiments.figures.claims_table import (
    best_planners,
    carry_over,
    claim_b_cells,
    claim_b_rows,
    claims_b_markdown,
    main,
    merge_records,
    seed_blocks,
    with_best_planner,
)
from uavsb3.experiments.figures.tables import episode_rows, read_episodes, write_csv


# ------------------------------------------------------------------------ paired and Welch
def test_paired_difference_symbols_and_common_seeds():
    a = {0: 0.50, 1: 0.60, 2: 0.70, 3: 0.80}
    b = {0: 0.49, 1: 0.59, 2: 0.69, 9: 0.10}  # seed 9 has no partner: left out
    d = paired(a, b)
    assert d.n == 3 and d.mean == pytest.approx(0.01)
    assert d.low == pytest.approx(0.01) and d.high == pytest.approx(0.01)  # no spread
    assert d.symbol == ">" and paired(b, a).symbol == "<"
    mixed = paired({0: 0.5, 1: 0.5, 2: 0.5}, {0: 0.4, 1: 0.6, 2: 0.45})
    assert mixed.symbol == "≈" and mixed.low < 0 < mixed.high
    half = stats.t.ppf(0.975, 2) * np.std([0.1, -0.1, 0.05], ddof=1) / math.sqrt(3)
    assert mixed.high - mixed.mean == pytest.approx(half)
    assert mixed.interval() == f"[{mixed.low:+.3f}, {mixed.high:+.3f}]"
    assert mixed.text().endswith(", n 3")
    assert paired({0: 0.5}, {0: 0.4}) is None  # one pair: no interval
    assert paired(None, b) is None and paired(a, {}) is None


def test_paired_wilcoxon_p_is_scipys():
    rng = np.random.default_rng(3)
    x = rng.random(24)
    y = x - 0.02 + 0.01 * rng.standard_normal(24)
    d = paired(dict(enumerate(x)), dict(enumerate(y)))
    assert d.wilcoxon_p == pytest.approx(stats.wilcoxon(x - y).pvalue)
    assert d.n == 24 and d.symbol == ">"


def test_welch_is_scipys_two_sample_interval():
    a, b = [0.50, 0.55, 0.61, 0.47, 0.52], [0.40, 0.46, 0.43, 0.49, 0.38, 0.44]
    d = welch(a, b)
    ci = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert (d.low, d.high) == (pytest.approx(ci.low), pytest.approx(ci.high))
    assert d.symbol == ">" and not d.paired and d.n == 5 and "Welch" in d.text()
    assert welch([0.5], b) is None
    assert welch([0.3, 0.3], [0.5, 0.5]).symbol == "<"  # no spread: the difference itself


def test_diff_symbol_rule():
    assert Diff(0.01, 0.001, 0.02, 5).symbol == ">"
    assert Diff(-0.01, -0.02, -0.001, 5).symbol == "<"
    assert Diff(0.01, -0.001, 0.02, 5).symbol == "≈"
    assert Diff(0.0, 0.0, 0.0, 5).symbol == "≈"


# ---------------------------------------------------------------- figures.md, paired
def _rec(method: str, covs: list[float], k: float = 1.0, u: int = 24, figure: int = 2) -> dict:
    return {"figure": figure, "preset": "paper-uniform" if figure == 2 else "paper-clustered",
            "method": method, "charge_kj": k, "n_uavs": u, "horizon": 10,
            "seeds": list(range(len(covs))), "status": "ok", "note": "",
            "source": f"policies/{method}-paper-uniform-U4-40-k1.zip", "seconds": 1.0,
            "episodes": [{"seed": s, "coverage_ratio": c, "residual_energy_ratio": 0.5}
                         for s, c in enumerate(covs)]}


def test_figures_md_paired_verdict_where_the_intervals_overlap():
    """Fields of very different difficulty, the dual 0.01 above EPG on every one: the two
    seed-mean intervals overlap (the old unpaired rule said ≈), the paired one says >; a
    dual 0.01 below on every field but one is < or ≈ as its paired interval says."""
    fields = [0.30, 0.45, 0.60, 0.75, 0.90]
    above = [c + 0.01 for c in fields]
    records = [_rec("epg", fields), _rec("dual_exit", above),
               _rec("epg", fields, k=2.0), _rec("dual_exit", [0.29, 0.44, 0.59, 0.74, 0.95],
                                                  k=2.0)]
    rows = summarise(records)
    epg, dual = rows[0], rows[1]
    assert dual["coverage_ratio_ci_low"] < epg["coverage_ratio_ci_high"]  # they overlap
    md = figures_markdown({2: rows}, "pytest", episodes=episode_rows(records))
    table = md.split("### The paper's claims (a) and (b)")[1].split("\n- (a)")[0]
    assert "| 1 | 24 | – | > | 1.017 |" in table
    d2 = paired({s: c for s, c in enumerate([0.29, 0.44, 0.59, 0.74, 0.95])},
                dict(enumerate(fields)))
    assert d2.symbol == "≈"
    assert f"| 2 | 24 | – | ≈ {d2.interval()} |" in table
    assert "n = 5 seeds a cell" in md
    assert "for dual CNN-LSTM (expert iteration), in the cells with k ≥ 1 and U ≥ 12: holds " \
        "in 2 of 2 cells." in md
    # Without the per-seed values no verdict is made from the summary intervals.
    bare = figures_markdown({2: rows}, "pytest")
    assert "| 1 | 24 | – | – | 1.017 |" in bare


def test_figures_md_aggregate_section():
    records = [_rec("epg", [0.5, 0.6, 0.7]), _rec("dual_exit", [0.55, 0.66, 0.77])]
    md = figures_markdown({2: summarise(records)}, "pytest", episodes=episode_rows(records))
    agg = md.split("### Aggregate over the cells")[1].split("###")[0]
    # Every ratio is 1.1; the probability of improvement is over all (dual, EPG) seed pairs.
    p = stats.mannwhitneyu([0.55, 0.66, 0.77], [0.5, 0.6, 0.7]).statistic / 9
    assert f"| dual CNN-LSTM (expert iteration) | 1 (3 runs) | 1.100 [1.100, 1.100] | " \
        f"{p:.2f} [" in agg


# ------------------------------------------------------------------------------ aggregate
def test_aggregate_matches_its_definitions():
    rng = np.random.default_rng(0)
    cells = []
    for _ in range(6):
        e = rng.uniform(0.3, 0.9, 5)
        cells.append((e * rng.uniform(0.9, 1.1, 5), e))
    agg = aggregate_vs_epg(cells, n_resamples=500, seed=1)
    ratios = np.concatenate([f / e for f, e in cells])
    assert agg.iqm == pytest.approx(stats.trim_mean(ratios, 0.25))
    # rliable's probability of improvement: per task the Mann-Whitney U over n·m, averaged
    poi = np.mean([stats.mannwhitneyu(f, e).statistic / 25 for f, e in cells])
    assert agg.poi == pytest.approx(poi)
    assert agg.iqm_low <= agg.iqm <= agg.iqm_high and agg.poi_low <= agg.poi <= agg.poi_high
    assert (agg.cells, agg.runs) == (6, 30)
    assert aggregate_vs_epg(cells, n_resamples=500, seed=1) == agg  # reproducible
    same = aggregate_vs_epg([(e, e) for _, e in cells], n_resamples=200)
    assert (same.iqm, same.iqm_low, same.iqm_high) == (1.0, 1.0, 1.0) and same.poi == 0.5


def test_aggregate_resamples_within_cells():
    """Stratified: a cell's seeds are drawn only from that cell, so with the family 2× EPG in
    one cell and 1× in another, no resample has a cell of 2× ratios on both sides."""
    cells = [([0.2, 0.2, 0.2], [0.1, 0.1, 0.1]), ([0.5, 0.6, 0.7], [0.5, 0.6, 0.7])]
    agg = aggregate_vs_epg(cells, n_resamples=300)
    assert agg.iqm == pytest.approx(1.5)  # one of six cut each side: mean of 1, 1, 2, 2
    assert agg.iqm_low == pytest.approx(1.5) and agg.iqm_high == pytest.approx(1.5)


def test_aggregate_drops_epg_zero_and_checks_shapes():
    agg = aggregate_vs_epg([([0.1, 0.2], [0.0, 0.1])], n_resamples=50)
    assert agg.runs == 1 and agg.iqm == pytest.approx(2.0) and math.isnan(agg.iqm_low)
    assert aggregate_vs_epg([([0.1], [0.0])]) is None
    with pytest.raises(ValueError, match=r"cells\[0\]: expected two equally long"):
        aggregate_vs_epg([([0.1, 0.2], [0.1])])


POLICIES = Path(__file__).resolve().parents[1] / "policies"


# ---------------------------------------------------------------------------------- power
def test_n_for_half_width():
    n = n_for_half_width(0.05, 0.01)
    t = stats.t.ppf(0.975, [n - 2, n - 1])
    assert t[1] * 0.05 / math.sqrt(n) <= 0.01 < t[0] * 0.05 / math.sqrt(n - 1)
    assert n_for_half_width(0.0) == 2
    assert n_for_half_width(0.02, 0.01) < n_for_half_width(0.04, 0.01)
    with pytest.raises(ValueError, match="sd: expected"):
        n_for_half_width(float("nan"))
    with pytest.raises(ValueError, match="half_width: expected a positive"):
        n_for_half_width(0.1, 0.0)


def _episodes(method: str, covs: dict[int, float], figure: int = 2, k: float = 1.0,
              u: int = 12) -> list[dict]:
    return [{"figure": figure, "method": method, "charge_kj": k, "n_uavs": u, "seed": s,
             "coverage_ratio": c} for s, c in covs.items()]


def test_power_rows_on_known_differences(tmp_path):
    diffs = [0.02, -0.01, 0.03, 0.0, 0.01]
    epg = {s: 0.5 + 0.05 * s for s in range(5)}
    eps = _episodes("epg", epg) + _episodes("dual_exit", {s: epg[s] + d
                                                          for s, d in enumerate(diffs)})
    rows = power_rows(eps)
    assert len(rows) == 2 * 2 * 8  # presets x k x U of claim (b)
    r = rows[0]
    assert (r["preset"], r["k"], r["U"], r["n"]) == ("paper-uniform", 1.0, 12, 5)
    sd = float(np.std(diffs, ddof=1))
    assert r["sd_difference"] == pytest.approx(sd)
    assert r["n_for_half_width"] == n_for_half_width(sd, 0.01)
    assert r["sd_upper"] > sd and r["n_at_sd_upper"] >= r["n_for_half_width"]
    assert rows[1]["note"] == "fewer than 2 seeds with both methods"  # U = 16: no episodes
    md = power_markdown(rows, "pytest", "dual_exit", ["x.csv"])
    assert "| paper-uniform | 1 | 12 | 5 | +0.0100 [" in md and f"| {sd:.4f} |" in md
    # Read back from a CSV as scripts/reproduce.py writes it.
    path = write_csv([{**e, "preset": "paper-uniform", "horizon": 10} for e in eps],
                     tmp_path / "fig2_episodes.csv")
    assert power_rows(read_episodes(path))[0]["sd_difference"] == pytest.approx(sd)
    (tmp_path / "bad.csv").write_text("figure,method\n2,epg\n")
    with pytest.raises(ValueError, match="missing"):
        read_episodes(tmp_path / "bad.csv")
    with pytest.raises(ValueError, match="family: expected one of"):
        power_rows(eps, family="nope")


# ---------------------------------------------------------------------- claim-(b) table
def test_claim_b_rows_verdicts_and_unmeasured_cells():
    cells = claim_b_cells("dual_exit", range(4), horizon=10, uavs=(12, 16), rates=(1.0,))
    assert [(c.figure, c.method, c.n_uavs) for c, _ in cells] == [
        (2, "dual_exit", 12), (2, "dual_exit", 16), (3, "dual_exit", 12), (3, "dual_exit", 16)]
    assert all(e.method == "epg" and e.seeds == c.seeds for c, e in cells)
    epg = _rec("epg", [0.5, 0.6, 0.7, 0.8], u=12)
    above = _rec("dual_exit", [0.52, 0.62, 0.72, 0.82], u=12)
    below = _rec("dual_exit", [0.48, 0.58, 0.68, 0.78], u=12)
    close = _rec("dual_exit", [0.52, 0.58, 0.71, 0.79], u=12)
    skipped = {**above, "status": "skipped", "note": "no shipped policy: no card"}
    rows = claim_b_rows([(above, epg), (below, epg), (close, epg), (skipped, None)], cells)
    assert [r["symbol"] for r in rows[:3]] == [">", "<", "≈"]
    assert rows[0]["verdict"].startswith("holds: beats EPG")
    assert rows[1]["verdict"].startswith("does not hold")
    assert rows[2]["verdict"].startswith("holds as no difference shown")
    assert rows[0]["card"] == "dual_exit-paper-uniform-U4-40-k1" and rows[0]["seeds"] == "0-3"
    assert rows[0]["difference"] == pytest.approx(0.02) and rows[0]["above"] == 4
    assert rows[3]["measured"] == "no" and rows[3]["verdict"] == "no shipped policy: no card"
    not_run = claim_b_rows([(None, None)], cells[:1])[0]
    assert not_run["measured"] == "no" and not_run["verdict"] == "not measured"
    md = claims_b_markdown(rows, "pytest", "dual_exit", horizon=10)
    assert "Measured: 3 of 4 cells" in md and "T = 10." in md
    assert "- paper-uniform: claim (b) holds (`>` or `≈`) in 1 of 2 measured cells (`>` 1, " \
        "`≈` 0, `<` 1); measured: k = 1: U = 12, 16." in md
    with pytest.raises(ValueError, match="family: expected one of"):
        claim_b_cells("nope", range(2))


def test_claims_table_runs_resumes_and_refuses_other_cells(tmp_path, capsys):
    """Tiny episodes of the shipped dual_exit card and EPG at one cell: the table is written,
    a rerun evaluates nothing (the per-cell cache), and a U outside claim (b) is an error."""
    common = ["--seeds", "0-1", "--horizon", "5", "--uavs", "12", "--rates", "1", "--out",
              str(tmp_path), "--no-progress"]
    assert main(common) == 0  # both presets: the same cell keys in two figures
    assert "4 evaluations asked (4 run now)" in capsys.readouterr().out
    md = (tmp_path / "claims_b.md").read_text()
    assert "Measured: 2 of 32 cells" in md
    assert "| paper-uniform | 1 | 12 | `dual_exit-paper-uniform-U12-k1` | 2 |" in md
    assert "| paper-clustered | 1 | 12 | `dual_exit-paper-clustered-U12-k1` | 2 |" in md
    for fig in (2, 3):  # one folder per figure: neither overwrites the other's files
        assert len(list((tmp_path / "cache" / "claims_b" / f"fig{fig}").glob("*.json"))) == 2
    assert main(common) == 0
    assert "4 evaluations asked (0 run now)" in capsys.readouterr().out
    # The other cells are read from the cache only: asking for another lists these too.
    assert main([*common[:4], "--uavs", "16", "--rates", "1", "--presets", "paper-clustered",
                 "--out", str(tmp_path), "--no-progress"]) == 0
    assert "2 evaluations asked (2 run now)" in capsys.readouterr().out
    md = (tmp_path / "claims_b.md").read_text()
    assert "Measured: 3 of 32 cells" in md  # the new cell and the two cached ones
    assert "| paper-uniform | 1 | 12 | `dual_exit-paper-uniform-U12-k1` | 2 |" in md
    with pytest.raises(SystemExit):
        main([*common, "--uavs", "13"])
    assert "--uavs: 13 is not a claim-(b) U" in capsys.readouterr().err


def test_carry_over_keeps_rows_whose_cache_is_gone(tmp_path):
    """A cell measured by an earlier table but missing from the cache now keeps its row, if
    the card, seeds and T are the same; another card or other seeds drop it."""
    cells = claim_b_cells("dual_exit", range(4), horizon=10, uavs=(12, 16), rates=(1.0,),
                          policies_dir=POLICIES)[:2]
    epg = _rec("epg", [0.5, 0.6, 0.7, 0.8], u=12)
    dual = {**_rec("dual_exit", [0.52, 0.62, 0.72, 0.82], u=12),
            "source": str(POLICIES / "dual_exit-paper-uniform-U12-k1.zip")}
    measured = claim_b_rows([(dual, epg), (None, None)], cells)
    assert measured[0]["card_sha256"] == ""  # the hand-made record has no fingerprint
    write_csv(carry_over(measured, cells, tmp_path / "none.csv"), tmp_path / "claims_b.csv")
    now = claim_b_rows([(None, None), (None, None)], cells)  # the cache is gone
    kept = carry_over(now, cells, tmp_path / "claims_b.csv")
    assert kept[0]["from"] == "previous table" and kept[0]["measured"] == "yes"
    assert kept[0]["difference"] == pytest.approx(0.02) and kept[0]["n"] == 4
    sha = kept[0]["card_sha256"]
    assert len(sha) == 64  # taken from the card now; later carry-overs check it
    write_csv([{**kept[0], "card_sha256": "0" * 64}, kept[1]], tmp_path / "other_card.csv")
    assert carry_over(now, cells, tmp_path / "other_card.csv")[0]["measured"] == "no"
    assert kept[1]["measured"] == "no" and kept[1]["from"] == "this run or the cache"
    md = claims_b_markdown(kept, "pytest", "dual_exit", horizon=10)
    assert "| from the previous table |" in md and "Measured: 1 of 2 cells" in md
    other_seeds = claim_b_cells("dual_exit", range(5), horizon=10, uavs=(12, 16), rates=(1.0,),
                                policies_dir=POLICIES)[:2]
    assert carry_over(now, other_seeds, tmp_path / "claims_b.csv")[0]["measured"] == "no"
    other_t = claim_b_cells("dual_exit", range(4), horizon=20, uavs=(12, 16), rates=(1.0,),
                            policies_dir=POLICIES)[:2]
    assert carry_over(now, other_t, tmp_path / "claims_b.csv")[0]["measured"] == "no"


def test_the_best_planner_of_a_cell_is_the_highest_over_epg_of_the_planner_tables(tmp_path):
    head = ("preset,n_uavs,charge_kj,base,seeds,mode,horizon,top_k,max_improved,ratio_vs_epg,"
            "diff_vs_epg,diff_ci_lo,diff_ci_hi\n")
    (tmp_path / "a.csv").write_text(
        head + "paper-uniform,12,1.0,mlp_dagger-x,9000-9039,independent,20,4,,1.065,0.0269,"
        "0.0171,0.0367\n")
    (tmp_path / "b.csv").write_text(
        head + "paper-uniform,12,1.0,epg,9600-9607,independent,10,3,2,1.070,0.0290,0.0100,"
        "0.0480\npaper-uniform,24,2.0,epg,9600-9607,sequential,10,3,2,0.990,-0.0070,-0.0100,"
        "-0.0040\n")
    best = best_planners([tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "missing.csv"])
    assert best[("paper-uniform", 1.0, 12)]["planner"] == \
        "rollout over EPG (H 10, top 3, cap 2, independent)"
    assert best[("paper-uniform", 1.0, 12)]["planner_ratio"] == pytest.approx(1.07)
    assert best[("paper-uniform", 2.0, 24)]["planner_difference"] == pytest.approx(-0.007)
    cells = claim_b_cells("dual_exit", range(4), horizon=10, uavs=(12, 16), rates=(1.0,),
                          policies_dir=POLICIES)[:2]
    rows = with_best_planner(claim_b_rows([(None, None), (None, None)], cells), best)
    assert rows[0]["planner_seeds"] == "9600-9607" and rows[1]["planner"] == ""
    md = claims_b_markdown(rows, "pytest", "dual_exit", horizon=10)
    assert ("rollout over EPG (H 10, top 3, cap 2, independent): 1.070 × EPG, +0.0290 "
            "[+0.0100, +0.0480] on 9600-9607 |") in md
    u16 = next(line for line in md.splitlines() if line.startswith("| paper-uniform | 1 | 16 |"))
    assert u16.endswith("| | not measured |")  # no planner table has U = 16


def test_seed_blocks_cache_apart_so_more_seeds_run_only_the_new_blocks(tmp_path, capsys):
    assert seed_blocks(range(5), 2) == [(0, 1), (2, 3), (4,)]
    with pytest.raises(ValueError, match="block"):
        seed_blocks(range(5), 0)
    a = {**_rec("epg", [0.5, 0.6], u=12), "seeds": [0, 1], "seconds": 1.0}
    b = {**_rec("epg", [0.7, 0.8], u=12), "seeds": [2, 3], "seconds": 2.0}
    for i, e in enumerate(b["episodes"]):
        e["seed"] = 2 + i
    merged = merge_records([a, None, b])
    assert [e["seed"] for e in merged["episodes"]] == [0, 1, 2, 3]
    assert merged["seconds"] == 3.0 and merge_records([None, None]) is None
    assert merge_records([a, {**b, "status": "skipped"}])["status"] == "skipped"
    common = ["--horizon", "5", "--uavs", "12", "--rates", "1", "--presets", "paper-uniform",
              "--seed-block", "2", "--out", str(tmp_path), "--no-progress"]
    assert main(["--seeds", "0-3", *common]) == 0
    assert "4 evaluations asked (4 run now)" in capsys.readouterr().out  # 2 blocks x 2
    assert main(["--seeds", "0-5", *common]) == 0
    assert "6 evaluations asked (2 run now)" in capsys.readouterr().out  # one new block each
    row = next(r for r in csv.DictReader((tmp_path / "claims_b.csv").open())
               if r["preset"] == "paper-uniform" and r["U"] == "12" and float(r["k"]) == 1)
    assert row["n"] == "6" and row["seeds"] == "0-5"

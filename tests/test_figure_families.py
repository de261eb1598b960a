"""The learned families of the Fig. 2 / Fig. 3 sweep: which shipped card a cell uses (the
family's algo and file-name prefix, mixed-U cards first, never ``policies/compared/``), the
claims tables of figures.md (symbols, counts, ratios to EPG, claim (c) on coverage / bound),
the rollout row (a complete-information method over the cell's MLP student, only in the cells
asked for, never among the learned families' claims) and the U = 12 against mixed-U tables of
scripts/policy_table.py, on tiny synthetic cards and records."""

from __future__ import annotations

import importlib.util
import json
import math
import shutil
from pathlib import Path

import pytest

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.experiments.figures import (
    COMPLETE_INFO,
    FAMILIES,
    LEARNED,
    METHODS,
    ROLLOUT,
    Cell,
    _claims_ab,
    _symbol,
    _table,
    figures_markdown,
    make_cells,
    rollout_runs,
    run_cell,
    summarise,
)
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import card_train_uavs, find_policy, policy_name_fits, write_card
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"
MIXED = list(range(4, 41, 4))


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def card_like(folder: Path, name: str, source: str = "mlp_dagger-paper-uniform-U12-k1", *,
              charge_kj: float | None = None, n_uavs: int | None = None,
              train_n_uavs: list[int] | None = None, sizes: list[dict] | None = None) -> Path:
    """A synthetic shipped policy: a copy of a shipped card (changed as asked) beside an
    empty zip (the lookup reads only the card)."""
    card = json.loads((POLICIES / f"{source}.json").read_text())
    scen = card["scenario"]
    if charge_kj is not None:
        scen["charge_kj"] = scen["config"]["charge_kj"] = charge_kj
    if n_uavs is not None:
        scen["n_uavs"] = scen["config"]["n_uavs"] = n_uavs
    if train_n_uavs is not None:
        card["train_n_uavs"] = train_n_uavs
    if sizes is not None:
        card["coverage_by_n_uavs"] = sizes
    folder.mkdir(parents=True, exist_ok=True)
    write_card(folder / f"{name}.json", card)
    (folder / f"{name}.zip").write_bytes(b"")
    return folder / f"{name}.zip"


def _cfg(u: int, k: float = 1.0, preset: str = "paper-uniform") -> ScenarioConfig:
    return ScenarioConfig.preset(preset, n_uavs=u, charge_kj=k, horizon=10)


# ------------------------------------------------------------------------------- families
def test_families_and_methods():
    assert LEARNED == ("mlp_dagger", "dual_dagger", "a2c_lstm", "drqn")
    assert FAMILIES["mlp_dagger"].algo == "maskable_ppo"
    assert FAMILIES["dual_dagger"].algo == "a2c_lstm"  # the dual clone's model class
    assert not policy_name_fits("dual_dagger-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")
    assert {m: FAMILIES[m].prefix for m in LEARNED} == {m: m for m in LEARNED}
    assert all(m in METHODS for m in LEARNED)
    assert policy_name_fits("a2c_lstm-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")
    assert policy_name_fits("a2c_lstm_paper-uniform_k1", "a2c_lstm", "paper-uniform")
    assert not policy_name_fits("a2c_lstm-scratch-paper-uniform-U12-k1", "a2c_lstm",
                                "paper-uniform")
    assert not policy_name_fits("a2c_lstm-paper-uniformish-U12", "a2c_lstm", "paper-uniform")
    assert not policy_name_fits("mlp_dagger-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")


def _shipped_pick(family: str, preset: str) -> Path | None:
    """The card a k = 1 cell of ``family`` should use among the shipped ones: the mixed-U one
    (U = 4-40) where it is shipped, else the U = 12 one, else none."""
    for name in (f"{family}-{preset}-U4-40-k1.zip", f"{family}-{preset}-U12-k1.zip"):
        if (POLICIES / name).is_file():
            return POLICIES / name
    return None


def test_shipped_policies_each_family_finds_its_own():
    """What the figures used before the families (the a2c_lstm row: the DAgger-warm-started
    policy, never a2c_lstm-scratch-…) and the new MLP student row (mixed-U first)."""
    for preset in ("paper-uniform", "paper-clustered"):
        cfg = _cfg(12, preset=preset)
        for m in LEARNED:
            assert FAMILIES[m].find(cfg, POLICIES, preset) == _shipped_pick(m, preset)
    # Without a prefix: algo, then a mixed-U card covering U, then U = 12, then name.
    cfg = _cfg(12)
    assert find_policy("a2c_lstm", cfg, POLICIES, preset="paper-uniform") == \
        POLICIES / "a2c_lstm-paper-uniform-U12-k1.zip"
    assert find_policy("maskable_ppo", cfg, POLICIES, preset="paper-uniform") == \
        _shipped_pick("mlp_dagger", "paper-uniform")


def test_scratch_policy_is_never_the_a2c_lstm_row(tmp_path):
    src = "a2c_lstm-scratch-paper-uniform-U12-k1"
    card_like(tmp_path, src, src)
    fam, cfg = FAMILIES["a2c_lstm"], _cfg(12)
    assert fam.find(cfg, tmp_path, "paper-uniform") is None
    assert find_policy("a2c_lstm", cfg, tmp_path, preset="paper-uniform") is not None
    rec = run_cell(Cell(2, "a2c_lstm", 1.0, 12, 10, (0,), str(tmp_path)))
    assert rec["status"] == "skipped" and rec["source"] == ""
    assert "a2c_lstm-paper-uniform-" in rec["note"] and "k = 1" in rec["note"]


def test_card_rule_mixed_u_then_u12_then_name(tmp_path):
    fam = FAMILIES["mlp_dagger"]
    u12 = card_like(tmp_path, "mlp_dagger-paper-uniform-U12-k1")
    u8 = card_like(tmp_path, "mlp_dagger-paper-uniform-U8-k1", n_uavs=8)
    narrow = card_like(tmp_path, "mlp_dagger-paper-uniform-U16-24-k1", train_n_uavs=[24, 16, 20])
    # Not candidates: another k, another family's name, a compared-away policy.
    card_like(tmp_path, "mlp_dagger-paper-uniform-U4-40-k0.5", charge_kj=0.5,
              train_n_uavs=MIXED)
    card_like(tmp_path, "a2c_lstm-paper-uniform-U4-40-k1", train_n_uavs=MIXED)
    card_like(tmp_path / "compared", "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED)
    assert card_train_uavs(json.loads(narrow.with_suffix(".json").read_text())) == (16, 20, 24)

    def pick(u: int, k: float = 1.0) -> str | None:
        path = fam.find(_cfg(u, k), tmp_path, "paper-uniform")
        return None if path is None else path.name

    assert pick(20) == narrow.name  # the mixed-U card covers 20 (16 … 24)
    assert Cell(2, "mlp_dagger", 1.0, 20, 10, (0,), str(tmp_path)).policy() == narrow
    assert pick(18) == narrow.name  # its range covers 18, though it was not a training U
    assert pick(8) == u12.name  # outside its range: U = 12 before any other (U = 8)
    assert pick(40) == u12.name
    assert pick(4, k=0.5) == "mlp_dagger-paper-uniform-U4-40-k0.5.zip"
    wide = card_like(tmp_path, "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED)
    assert pick(8) == pick(40) == wide.name
    assert pick(20) == narrow.name  # both cover 20: by name
    u12.unlink()
    wide.unlink()
    # A mixed card not covering U ranks with the cards of other U, by name ("U16-24" < "U8").
    assert pick(8) == narrow.name
    narrow.unlink()
    assert pick(8) == u8.name
    assert pick(20) == u8.name


def test_cell_record_names_the_policy_it_used():
    rec = run_cell(Cell(2, "mlp_dagger", 1.0, 4, 6, (0, 1), str(POLICIES)))
    assert rec["status"] == "ok"
    assert rec["source"] == str(_shipped_pick("mlp_dagger", "paper-uniform"))
    assert len(rec["episodes"]) == 2
    row = summarise([rec])[0]
    assert row["label"] == "MLP student (DAgger)" and row["source"] == rec["source"]
    skipped = run_cell(Cell(2, "mlp_dagger", 0.75, 4, 6, (0,), str(POLICIES)))  # no k = 0.75 card
    assert skipped["status"] == "skipped"
    assert "MLP student (DAgger) card (algo maskable_ppo" in skipped["note"]


# ------------------------------------------------------------------------------- records
def _row(method: str, k: float, u: int, mean: float | None, half: float = 0.01,
         figure: int = 2, of_bound: float | None = None) -> dict:
    """A synthetic summary row (``mean`` None: a skipped cell)."""
    nan = float("nan")
    ok = mean is not None
    r = {"figure": figure, "preset": "paper-uniform" if figure == 2 else "paper-clustered",
         "method": method, "charge_kj": k, "n_uavs": u, "horizon": 10, "seeds": "0 1",
         "status": "ok" if ok else "skipped",
         "note": "" if ok else f"no shipped policy: no {METHODS[method]} card",
         "source": f"policies/{method}-x.zip" if ok and method in LEARNED else "",
         "seconds": 1.0}
    for metric, value in (("coverage_ratio", mean), ("residual_energy_ratio", 0.5 if ok else None),
                          ("coverage_of_bound", of_bound)):
        v = nan if value is None else value
        r[f"{metric}_mean"], r[f"{metric}_ci_low"], r[f"{metric}_ci_high"] = v, v - half, v + half
    return r


def test_symbol_overlap_non_overlap_and_skipped():
    a, b = _row("a2c_lstm", 1, 12, 0.50, 0.02), _row("epg", 1, 12, 0.45, 0.02)
    assert _symbol(a, b) == ">" and _symbol(b, a) == "<"
    assert _symbol(_row("a2c_lstm", 1, 12, 0.47, 0.02), b) == "≈"  # 0.45-0.49 vs 0.43-0.47
    assert _symbol(_row("a2c_lstm", 1, 12, None), b) == "–"
    assert _symbol(None, b) == "–"
    assert _symbol(a, _row("epg", 1, 12, 0.45), "coverage_of_bound") == "–"  # no column
    one = _row("epg", 1, 12, 0.45, 0.02)
    one["coverage_ratio_ci_low"] = one["coverage_ratio_ci_high"] = float("nan")  # one seed
    assert _symbol(a, one) == ">"


def _claims_rows() -> list[dict]:
    rows = []
    for u, (mlp, a2c, drqn, epg) in {4: (0.30, 0.20, 0.10, 0.40),   # all below EPG
                                     12: (0.50, 0.505, 0.10, 0.50),  # a2c ≈ EPG
                                     20: (0.70, 0.80, 0.85, 0.60)}.items():  # a2c < drqn
        rows += [_row("mlp_dagger", 1, u, mlp), _row("a2c_lstm", 1, u, a2c),
                 _row("drqn", 1, u, drqn), _row("epg", 1, u, epg)]
    rows += [_row(m, 0.5, 12, None) for m in LEARNED] + [_row("epg", 0.5, 12, 0.3)]
    return rows


def test_claims_ab_cell_by_cell():
    md = "\n".join(_claims_ab(_table(_claims_rows()), [0.5, 1.0], [4, 12, 20]))
    assert "| 1 | 4 | > | < | 0.750 | – | – | < | 0.500 | < | 0.250 |" in md
    assert "| 1 | 12 | > | ≈ | 1.000 | – | – | ≈ | 1.010 | < | 0.200 |" in md
    assert "| 1 | 20 | < | > | 1.167 | – | – | > | 1.333 | > | 1.417 |" in md
    assert "| 0.5 | 12 | – | – | – | – | – | – | – | – | – |" in md
    assert '(a) "A2C-LSTM beats DRQN everywhere": holds in 2 of 3 cells (`<` in 1, ' \
        "3 skipped)" in md
    assert "U ≥ 12: holds in 2 of 2 cells." in md  # (b): U = 12 ≈, U = 20 >
    assert "- A2CLSTM matches or beats EPG (`>` or `≈`): holds in 2 of 3 cells (`<` in 1, " \
        "3 skipped)" in md
    assert "- MLP student (DAgger): k = 1, U = 4 (0.750) (1 of 3 cells)" in md
    assert "- DRQN: k = 1, U = 4 (0.250); k = 1, U = 12 (0.200) (2 of 3 cells)" in md
    assert "- A2CLSTM, k = 0.5: no shipped policy: no A2CLSTM card" in md


def test_figures_markdown_claim_c_on_coverage_over_bound():
    rows2 = [_row("epg", 1, 12, 0.60, of_bound=0.80), _row("a2c_lstm", 1, 12, 0.40, of_bound=0.50),
             _row("mlp_dagger", 1, 12, 0.50, of_bound=0.66), _row("bound", 1, 12, 0.75, 0.0)]
    rows3 = [_row("epg", 1, 12, 0.30, figure=3, of_bound=0.60),
             _row("a2c_lstm", 1, 12, 0.25, figure=3, of_bound=0.515),
             _row("mlp_dagger", 1, 12, 0.30, figure=3, of_bound=0.55),
             _row("bound", 1, 12, 0.50, 0.0, figure=3)]
    md = figures_markdown({2: rows2, 3: rows3}, "python scripts/reproduce.py --figure 3")
    assert "## Claim (c)" in md and "lower one in 1 of the 1 (k, U) cells" in md
    assert "| 1 | 12 | 0.800 ± 0.010 → 0.600 ± 0.010 | < | 0.660 ± 0.010 → 0.550 ± 0.010 | < " \
        "| 0.500 ± 0.010 → 0.515 ± 0.010 | ≈ |" in md
    assert "- EPG degrades (`<`): on coverage / bound holds in 1 of 1 cells; on raw coverage " \
        "holds in 1 of 1 cells." in md
    assert "- (c) for A2CLSTM (EPG degrades and A2CLSTM does not, on coverage / bound): holds " \
        "in 1 of 1 cells." in md
    assert "- (c) for MLP student (DAgger) (EPG degrades and MLP student (DAgger) does not, " \
        "on coverage / bound): holds in 0 of 1 cells." in md
    assert "Not run: dual CNN-LSTM (DAgger), DRQN." in md
    assert "- A2CLSTM, k = 1: `policies/a2c_lstm-x.zip` (U = 12)" in md


def test_summarise_coverage_over_the_bound_per_seed():
    def rec(method: str, covs: list[float]) -> dict:
        return {"figure": 2, "preset": "paper-uniform", "method": method, "charge_kj": 1.0,
                "n_uavs": 8, "horizon": 10, "seeds": [0, 1], "status": "ok", "note": "",
                "source": "", "episodes": [{"seed": s, "coverage_ratio": c}
                                           for s, c in zip((0, 1), covs, strict=True)]}

    rows = summarise([rec("bound", [0.5, 0.25]), rec("epg", [0.25, 0.25])])
    epg = rows[1]
    assert epg["coverage_of_bound_mean"] == pytest.approx(0.75)  # (0.5 + 1.0) / 2
    assert epg["coverage_of_bound_ci_low"] < 0.75 < epg["coverage_of_bound_ci_high"]
    assert math.isnan(rows[0]["coverage_of_bound_mean"])
    assert math.isnan(summarise([rec("epg", [0.2, 0.3])])[0]["coverage_of_bound_mean"])


# ---------------------------------------------------------------------------- rollout row
def test_rollout_is_a_complete_information_method_not_a_learned_family():
    assert "rollout" in METHODS and "rollout" in COMPLETE_INFO
    assert "rollout" not in LEARNED and "rollout" not in FAMILIES
    assert "complete info" in METHODS["rollout"] and "MLP student" in METHODS["rollout"]
    assert ROLLOUT["base"] == "mlp_dagger" and ROLLOUT["calib_seeds"] == [700, 701, 702, 703]
    assert (ROLLOUT["horizon"], ROLLOUT["top_k"], ROLLOUT["p_sure"], ROLLOUT["mode"]) == \
        (20, 4, 0.97, "independent")


def test_rollout_cells_only_where_asked():
    kw = dict(rates=(0.5, 1.0), uavs=(4, 8, 12, 16), methods=("epg", "rollout"), seeds=(0,),
              horizon=10)
    where = [(c.charge_kj, c.n_uavs) for c in make_cells(2, **kw) if c.method == "rollout"]
    assert where == [(k, u) for k in (0.5, 1.0) for u in (4, 8, 12)]  # default: U <= 12
    cells = make_cells(2, **kw, rollout_uavs=(8, 16, 20), rollout_rates=(1.0,))
    assert [(c.charge_kj, c.n_uavs) for c in cells if c.method == "rollout"] == \
        [(1.0, 8), (1.0, 16)]  # U = 20 is not among --uavs
    # The other methods' cells are the same whatever the rollout runs at.
    epg = [c.key() for c in make_cells(2, **{**kw, "methods": ("epg",)})]
    assert [c.key() for c in cells if c.method == "epg"] == epg
    assert rollout_runs(1.0, 12) and not rollout_runs(1.0, 16)
    assert rollout_runs(2.0, 40, rollout_uavs=[40]) and not rollout_runs(2.0, 40, [40], [1.0])


def test_rollout_cell_uses_the_mlp_students_card_and_keeps_other_fingerprints():
    for preset, fig in (("paper-uniform", 2), ("paper-clustered", 3)):
        for k, u in ((1.0, 4), (1.0, 12), (0.5, 8)):
            roll = Cell(fig, "rollout", k, u, 10, (0,), str(POLICIES))
            mlp = Cell(fig, "mlp_dagger", k, u, 10, (0,), str(POLICIES))
            assert roll.policy() == mlp.policy() == FAMILIES["mlp_dagger"].find(
                roll.config(), POLICIES, preset)
            fp, fp_mlp = roll.fingerprint(), mlp.fingerprint()
            assert fp["rollout"] == ROLLOUT and "rollout" not in fp_mlp
            assert fp["policy_sha256"] == fp_mlp["policy_sha256"] is not None
    # Another method's fingerprint (and so its cached cells) is as before the rollout row.
    assert set(Cell(2, "epg", 1.0, 4, 10, (0,)).fingerprint()) == {
        "version", "figure", "method", "charge_kj", "n_uavs", "horizon", "seeds",
        "policy_sha256"}


def test_rollout_cell_runs_the_planner_over_the_student():
    cell = Cell(2, "rollout", 1.0, 4, 24, (0, 1), str(POLICIES))
    rec = run_cell(cell)
    assert rec["status"] == "ok" and rec["source"] == str(cell.policy())
    assert rec["note"].startswith("complete information (reads the simulator): rollout over "
                                  f"{cell.policy().stem} (sampled), H = 20, top 4")
    assert rec["rollout"]["rollouts_per_episode"] > 0 and rec["rollout"]["battery_value"] > 0
    # The same numbers as the planner built by hand (scripts/rollout_table.py's way).
    cfg = cell.config()
    base = load_policy(cell.policy(), cfg, deterministic=False)
    c = battery_value_of(base, observed_config(base, cfg), [700, 701, 702, 703])
    assert rec["rollout"]["battery_value"] == pytest.approx(c)
    want = evaluate(RolloutScheduler(base, horizon=20, top_k=4, p_sure=0.97, battery_value=c,
                                     mode="independent"), cfg, [0, 1])
    assert [e["coverage_ratio"] for e in rec["episodes"]] == pytest.approx(
        list(want.values("coverage_ratio")))
    row = summarise([rec])[0]
    assert row["label"] == METHODS["rollout"] and "complete info" in row["label"]


def test_rollout_cell_without_a_student_card_is_skipped(tmp_path):
    card_like(tmp_path, "a2c_lstm-paper-uniform-U12-k1", "a2c_lstm-paper-uniform-U12-k1")
    rec = run_cell(Cell(2, "rollout", 1.0, 4, 10, (0,), str(tmp_path)))
    assert rec["status"] == "skipped" and rec["source"] == ""
    assert rec["note"].startswith("no shipped policy: no MLP student (DAgger) card (the "
                                  "rollout's base policy)")


def _with_rollout(figure: int = 2) -> list[dict]:
    """Synthetic rows where the rollout covers the most: it must still not be a learner."""
    rows = []
    for u, (mlp, a2c, drqn, epg, roll) in {4: (0.30, 0.20, 0.10, 0.40, 0.45),
                                           12: (0.50, 0.505, 0.10, 0.50, 0.60),
                                           20: (0.70, 0.80, 0.85, 0.60, None)}.items():
        rows += [_row("mlp_dagger", 1, u, mlp, figure=figure, of_bound=mlp),
                 _row("a2c_lstm", 1, u, a2c, figure=figure, of_bound=a2c),
                 _row("drqn", 1, u, drqn, figure=figure, of_bound=drqn),
                 _row("epg", 1, u, epg, figure=figure, of_bound=epg),
                 _row("bound", 1, u, 0.99, 0.0, figure=figure)]
        if roll is not None:  # the rollout ran at U <= 12 only
            rows.append(_row("rollout", 1, u, roll, figure=figure, of_bound=roll))
            rows[-1]["source"] = "policies/mlp_dagger-x.zip"
    return rows


def test_figures_markdown_lists_the_rollout_among_complete_information_methods():
    rows2 = _with_rollout()
    rows3 = [{**r, "preset": "paper-clustered"} for r in _with_rollout(3)]
    md = figures_markdown({2: rows2, 3: rows3}, "python scripts/reproduce.py --figure 3")
    label = METHODS["rollout"]
    assert "Complete-information methods (they read the simulator's state" in md
    assert f"EPG, EPG (simult.), {label}." in md
    assert f"- {label}, k = 1: base policy `policies/mlp_dagger-x.zip` (U = 4, 12)" in md
    # Not a learner: absent from claims (a)/(b) and (c) and from the "best of the learned".
    for figure in ("## Fig. 2", "## Fig. 3"):
        section = md.split(figure)[1].split("\n## ")[0]
        claims = section.split("### The paper's claims (a) and (b)")[1].split("### ")[0]
        assert label not in claims
        cov = section.split("### k = 1 kJ/slot: coverage ratio")[1].split("### ")[0]
        assert f"| {label} |" in cov.splitlines()[2]  # its column is in the coverage table
        lines = {ln.split("|")[1].strip(): ln for ln in cov.splitlines() if ln.startswith("| ")}
        # "best of the learned and EPG": never the rollout, though it covers the most.
        assert lines["4"].endswith("| EPG | 0.590 |")
        assert lines["12"].endswith("| A2CLSTM | 0.485 |")
        assert "| 0.600 ± 0.010 |" in lines["12"]  # the rollout's own column
        column = [c.strip() for c in lines["U"].split("|")].index(label)
        assert lines["20"].split("|")[column].strip() == "—"  # not run at U = 20
    claim_c = md.split("## Claim (c)")[1]
    assert label not in claim_c
    info = md.split("### Complete-information methods: the rollout row")[1].split("### ")[0]
    assert "(not among the learned families' claims)" in info
    assert "| 1 | 4 | 0.450 ± 0.010 | > | 1.125 | > | 1.500 |" in info
    assert "| 1 | 12 | 0.600 ± 0.010 | > | 1.200 | > | 1.200 |" in info
    assert "| 1 | 20 |" not in info
    assert "- Ran at: k = 1: U = 4, 12 (`--rollout-uavs`, `--rollout-rates`)" in info
    assert f"- {label} beats EPG (`>`): holds in 2 of 2 cells" in info


# ------------------------------------------------------------------------- policy table
def _sizes(covs: dict[int, tuple[float, float]]) -> list[dict]:
    return [{"n_uavs": u, "coverage": c, "epg": e} for u, (c, e) in covs.items()]


def test_policy_table_transfer_section(tmp_path):
    pol = tmp_path / "policies"
    card_like(pol, "mlp_dagger-paper-uniform-U12-k1",
              sizes=_sizes({4: (0.10, 0.20), 12: (0.40, 0.42), 40: (0.50, 1.00)}))
    card_like(pol / "compared", "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED,
              sizes=_sizes({4: (0.19, 0.20), 12: (0.41, 0.42), 40: (0.90, 1.00)}))
    # No pair: a U = 12 card alone (another k), a scratch policy beside a mixed a2c_lstm.
    card_like(pol, "mlp_dagger-paper-uniform-U12-k2", charge_kj=2.0, sizes=_sizes({4: (1, 1)}))
    src = "a2c_lstm-scratch-paper-uniform-U12-k1"
    card_like(pol, src, src)
    card_like(pol, "a2c_lstm-paper-uniform-U4-40-k1", "a2c_lstm-paper-uniform-U12-k1",
              train_n_uavs=MIXED)
    out = tmp_path / "policies.md"
    assert _script("policy_table").main(["--policies", str(pol), "--out", str(out)]) == 0
    md = out.read_text()
    assert md.count("### ") == 1
    assert "### MLP student (DAgger), paper-uniform, k = 1: `mlp_dagger-paper-uniform-U12-k1` " \
        "against `compared/mlp_dagger-paper-uniform-U4-40-k1`" in md
    assert "| 4 | 0.1000 | 0.1900 | 0.2000 | 0.500 | 0.950 |" in md
    assert "| 40 | 0.5000 | 0.9000 | 1.0000 | 0.500 | 0.900 |" in md
    assert "trained at U = 4, 8, 12" in md
    assert "compared/" not in md.split("## Trained at U = 12")[0]  # main table: policies/ only


def test_policy_table_without_size_rows_and_differing_epg(tmp_path):
    pol = tmp_path / "policies"
    card_like(pol, "drqn-paper-uniform-U12-k1", "drqn-paper-uniform-U12-k1")
    card_like(pol, "drqn-paper-uniform-U4-40-k1", "drqn-paper-uniform-U12-k1",
              train_n_uavs=MIXED)
    card_like(pol, "mlp_dagger-paper-uniform-U12-k1", sizes=_sizes({8: (0.2, 0.4)}))
    card_like(pol, "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED,
              sizes=_sizes({8: (0.3, 0.5), 16: (0.5, 0.6)}))
    out = tmp_path / "policies.md"
    _script("policy_table").main(["--policies", str(pol), "--out", str(out)])
    md = out.read_text()
    assert "Neither card has size rows (ship with `--sizes`)." in md
    assert "| 8 | 0.2000 | 0.3000 | 0.4000 / 0.5000 | 0.500 | 0.600 |" in md
    assert "| 16 | – | 0.5000 | 0.6000 | – | 0.833 |" in md
    shutil.rmtree(pol)

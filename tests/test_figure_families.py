"""The learned families of the Fig. 2 / Fig. 3 sweep: which shipped card a cell uses (the
family's algo and file-name prefix, the cell's specialist then mixed-U cards first, never
``policies/compared/``), the
claims tables of figures.md (symbols, counts, ratios to EPG, claim (c) on coverage / bound),
the rollout row (a complete-information method over the cell's MLP student, only in the cells
asked for, never among the learned families' claims), the expert-iteration families
(``mlp_exit``, ``dual_exit``: learned, found by prefix, ``dual_exit`` counted for claim (b)
like every family of the paper's dual CNN-LSTM, other cells' cache keys unchanged) and the
U = 12 against mixed-U tables of scripts/policy_table.py, on tiny synthetic cards and records."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import shutil
from pathlib import Path

import pytest

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import file_sha256
from uavsb3.experiments.figures import (
    _STYLE,
    CACHE_VERSION,
    COMPLETE_INFO,
    FAMILIES,
    LEARNED,
    METHODS,
    PAPER_POLICY,
    ROLLOUT,
    Cell,
    _claims_ab,
    _symbol,
    _table,
    figures_markdown,
    make_cells,
    plot_figure,
    rollout_runs,
    run_cell,
    summarise,
)
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import (
    CardError,
    card_train_uavs,
    find_policy,
    policy_name_fits,
    write_card,
)
from uavsb3.schedulers.manifest import ManifestEntry, write_manifest
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"
MIXED = list(range(4, 41, 4))
#: The learned families before the expert-iteration ones.
OLD_LEARNED = ("mlp_dagger", "dual_dagger", "a2c_lstm", "drqn")
#: An expert-iteration card's warm start (scripts/expert_iteration.py's words).
EXIT_WARM = ("expert iteration from policies/mlp_dagger-paper-uniform-U12-k1.zip: 5 iterations "
             "of the rollout planner over the current student (H 20, top 4 below 0.97), "
             "iteration 4 kept on seeds 500-507")
#: The shipped card each learned family's synthetic cards are copied from (its algo's).
SOURCE = {"mlp_dagger": "mlp_dagger-paper-uniform-U12-k1",
          "mlp_exit": "mlp_dagger-paper-uniform-U12-k1",
          "dual_dagger": "dual_dagger-paper-uniform-U12-k1",
          "dual_exit": "dual_dagger-paper-uniform-U12-k1",
          "a2c_lstm": "a2c_lstm-paper-uniform-U12-k1", "drqn": "drqn-paper-uniform-U12-k1"}


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def card_like(folder: Path, name: str, source: str = "mlp_dagger-paper-uniform-U12-k1", *,
              charge_kj: float | None = None, n_uavs: int | None = None,
              train_n_uavs: list[int] | None = None, sizes: list[dict] | None = None,
              warm_start: str | None = None, weights: bool = False) -> Path:
    """A synthetic shipped policy: a copy of a shipped card (changed as asked) beside an
    empty zip (the lookup reads only the card), or with ``weights`` a copy of its zip."""
    card = json.loads((POLICIES / f"{source}.json").read_text())
    if warm_start is not None:
        card["warm_start"] = warm_start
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
    (folder / f"{name}.zip").write_bytes((POLICIES / f"{source}.zip").read_bytes() if weights
                                         else b"")
    return folder / f"{name}.zip"


def _cfg(u: int, k: float = 1.0, preset: str = "paper-uniform") -> ScenarioConfig:
    return ScenarioConfig.preset(preset, n_uavs=u, charge_kj=k, horizon=10)


# ------------------------------------------------------------------------------- families
def test_families_and_methods():
    assert LEARNED == ("mlp_dagger", "mlp_exit", "dual_dagger", "dual_exit", "a2c_lstm", "drqn")
    assert FAMILIES["mlp_dagger"].algo == FAMILIES["mlp_exit"].algo == "maskable_ppo"
    # the dual clones' model class
    assert FAMILIES["dual_dagger"].algo == FAMILIES["dual_exit"].algo == "a2c_lstm"
    assert not policy_name_fits("dual_dagger-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")
    for a, b in (("mlp_exit", "mlp_dagger"), ("dual_exit", "dual_dagger"),
                 ("dual_exit", "a2c_lstm")):  # one family's file is never another's
        assert not policy_name_fits(f"{a}-paper-uniform-U12-k1", b, "paper-uniform")
        assert not policy_name_fits(f"{b}-paper-uniform-U12-k1", a, "paper-uniform")
    assert policy_name_fits("mlp_exit-paper-clustered-U4-40-k1", "mlp_exit", "paper-clustered")
    assert METHODS["mlp_exit"] == "MLP student (expert iteration)"
    assert METHODS["dual_exit"] == "dual CNN-LSTM (expert iteration)"
    assert {m: FAMILIES[m].prefix for m in LEARNED} == {m: m for m in LEARNED}
    assert all(m in METHODS for m in LEARNED)
    assert policy_name_fits("a2c_lstm-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")
    assert policy_name_fits("a2c_lstm_paper-uniform_k1", "a2c_lstm", "paper-uniform")
    assert not policy_name_fits("a2c_lstm-scratch-paper-uniform-U12-k1", "a2c_lstm",
                                "paper-uniform")
    assert not policy_name_fits("a2c_lstm-paper-uniformish-U12", "a2c_lstm", "paper-uniform")
    assert not policy_name_fits("mlp_dagger-paper-uniform-U12-k1", "a2c_lstm", "paper-uniform")


def _shipped_pick(family: str, preset: str, n_uavs: int = 12) -> Path | None:
    """The card a k = 1 cell of ``family`` should use among the shipped ones: the specialist
    of its U where one is shipped; else at U = 12 the mixed-U one (U = 4-40); at another U
    the mixed-U one, else the U = 12 one; else none."""
    order = ("U12", "U4-40") if n_uavs == 12 else (f"U{n_uavs}", "U4-40", "U12")
    for name in (f"{family}-{preset}-{tag}-k1.zip" for tag in order):
        if (POLICIES / name).is_file():
            return POLICIES / name
    return None


def test_shipped_policies_each_family_finds_its_own():
    """What the figures used before the families (the a2c_lstm row: the DAgger-warm-started
    policy, never a2c_lstm-scratch-…) and the new MLP student row (mixed-U first)."""
    for preset in ("paper-uniform", "paper-clustered"):
        for u in (12, 24):
            cfg = _cfg(u, preset=preset)
            for m in LEARNED:
                assert FAMILIES[m].find(cfg, POLICIES, preset) == _shipped_pick(m, preset, u)
    # Without a prefix: algo, then the specialist of U, a mixed-U card covering U, U = 12,
    # then name: at U = 12 the U = 12 cards of every family of the algo tie, and a2c_lstm-…
    # comes first by name; at U = 24 a U = 24 specialist held by an A2CLSTM model, else the
    # mixed-U dual_dagger card, outranks a2c_lstm-…-U12.
    assert find_policy("a2c_lstm", _cfg(12), POLICIES, preset="paper-uniform") == \
        POLICIES / "a2c_lstm-paper-uniform-U12-k1.zip"

    def of_algo(pattern: str) -> list[Path]:
        return [c.with_suffix(".zip") for c in sorted(POLICIES.glob(pattern))
                if json.loads(c.read_text())["algo"] == "a2c_lstm"]

    at_24 = of_algo("*-paper-uniform-U24-k1.json") + of_algo("*-paper-uniform-U4-40-k1.json")
    assert find_policy("a2c_lstm", _cfg(24), POLICIES, preset="paper-uniform") == (
        at_24[0] if at_24 else POLICIES / "a2c_lstm-paper-uniform-U12-k1.zip")
    assert find_policy("maskable_ppo", _cfg(12), POLICIES, preset="paper-uniform") == \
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


@pytest.mark.parametrize("method", ["mlp_dagger", "mlp_exit", "dual_exit"])
def test_card_rule_specialist_then_mixed_u_then_u12_then_name(tmp_path, method):
    """The same rule for every family (the expert-iteration ones as for ``mlp_dagger``); no
    other family's card is ever a candidate, though its algo is the same."""
    fam, src = FAMILIES[method], SOURCE[method]
    u12 = card_like(tmp_path, f"{method}-paper-uniform-U12-k1", src)
    u8 = card_like(tmp_path, f"{method}-paper-uniform-U8-k1", src, n_uavs=8)
    narrow = card_like(tmp_path, f"{method}-paper-uniform-U16-24-k1", src,
                       train_n_uavs=[24, 16, 20])
    # Not candidates: another k, another family's name, a compared-away policy.
    card_like(tmp_path, f"{method}-paper-uniform-U4-40-k0.5", src, charge_kj=0.5,
              train_n_uavs=MIXED)
    for other in LEARNED:
        if other != method:
            card_like(tmp_path, f"{other}-paper-uniform-U4-40-k1", src, train_n_uavs=MIXED)
    card_like(tmp_path / "compared", f"{method}-paper-uniform-U4-40-k1", src,
              train_n_uavs=MIXED)
    assert card_train_uavs(json.loads(narrow.with_suffix(".json").read_text())) == (16, 20, 24)

    def pick(u: int, k: float = 1.0) -> str | None:
        path = fam.find(_cfg(u, k), tmp_path, "paper-uniform")
        return None if path is None else path.name

    assert pick(20) == narrow.name  # the mixed-U card covers 20 (16 … 24)
    assert Cell(2, method, 1.0, 20, 10, (0,), str(tmp_path)).policy() == narrow
    assert pick(18) == narrow.name  # its range covers 18, though it was not a training U
    assert pick(8) == u8.name  # the specialist of U = 8 first
    assert pick(40) == u12.name  # no card covers 40: U = 12 before any other (U = 8)
    assert pick(4, k=0.5) == f"{method}-paper-uniform-U4-40-k0.5.zip"
    wide = card_like(tmp_path, f"{method}-paper-uniform-U4-40-k1", src, train_n_uavs=MIXED)
    assert pick(40) == pick(4) == wide.name
    assert pick(8) == u8.name and pick(12) == u12.name  # the specialists still come first
    assert pick(20) == narrow.name  # both cover 20: by name
    u12.unlink()
    u8.unlink()
    wide.unlink()
    # A mixed card not covering U ranks with the cards of other U, by name ("U16-24" < "U8").
    u8 = card_like(tmp_path, f"{method}-paper-uniform-U8-k1", src, n_uavs=8)
    assert pick(4) == narrow.name
    narrow.unlink()
    assert pick(4) == u8.name
    assert pick(20) == u8.name


def test_cell_record_names_the_policy_it_used():
    rec = run_cell(Cell(2, "mlp_dagger", 1.0, 4, 6, (0, 1), str(POLICIES)))
    assert rec["status"] == "ok"
    assert rec["source"] == str(_shipped_pick("mlp_dagger", "paper-uniform", 4))
    assert len(rec["episodes"]) == 2
    row = summarise([rec])[0]
    assert row["label"] == "MLP student (DAgger)" and row["source"] == rec["source"]
    skipped = run_cell(Cell(2, "mlp_dagger", 0.75, 4, 6, (0,), str(POLICIES)))  # no k = 0.75 card
    assert skipped["status"] == "skipped"
    assert "MLP student (DAgger) card (algo maskable_ppo" in skipped["note"]



def test_cell_policy_follows_the_manifest_where_there_is_one(tmp_path):
    """With ``manifest.yml`` in the folder, the card it names serves the cell (here against the
    folder rule: the mixed-U card at U = 12), its zip checked by sha256; without one, the folder
    rule; on today's tree both give the same card in every claim-(b) cell of the figures."""
    u12 = card_like(tmp_path, "dual_exit-paper-uniform-U12-k1", SOURCE["dual_exit"])
    wide = card_like(tmp_path, "dual_exit-paper-uniform-U4-40-k1", SOURCE["dual_exit"],
                     train_n_uavs=MIXED)
    wide.write_bytes(b"other weights")  # each zip its own sha256
    cell = Cell(2, "dual_exit", 1.0, 12, 10, (0,), str(tmp_path))
    assert cell.policy() == u12  # no manifest: the specialist first
    write_manifest([ManifestEntry("dual_exit", "paper-uniform", 1.0, (4, 40), True, wide.stem,
                                  file_sha256(wide))], tmp_path)
    assert cell.policy() == wide
    assert Cell(2, "dual_exit", 2.0, 12, 10, (0,), str(tmp_path)).policy() is None
    assert Cell(2, "dual_dagger", 1.0, 12, 10, (0,), str(tmp_path)).policy() is None
    wide.write_bytes(b"replaced")
    with pytest.raises(CardError, match="replaced without updating"):
        cell.policy()
    for fig in (2, 3):
        for c in make_cells(fig, rates=(1.0, 2.0), uavs=range(12, 41, 4),
                            methods=PAPER_POLICY, policies_dir=str(POLICIES)):
            fam = c.family()
            assert c.policy() == find_policy(fam.algo, c.config(), POLICIES, preset=c.preset,
                                             prefix=fam.prefix), c.key()


# ------------------------------------------------------------------------------- records
#: The synthetic rows' seeds and each method's per-seed offsets (× ``half``) from its mean:
#: EPG and the bound have none, DRQN another pattern than the rest, so a method minus EPG
#: has the differences Δ ± half (paired 95 % half-width 1.84 × half on these 4 seeds) and
#: A2CLSTM minus DRQN Δ + half × (0, −2, 2, 0) (half-width 2.6 × half).
SEEDS = (0, 1, 2, 3)
NOISE = {"epg": (0, 0, 0, 0), "bound": (0, 0, 0, 0), "drqn": (1, 1, -1, -1)}
NOISE_OTHER = (1, -1, 1, -1)


def _row(method: str, k: float, u: int, mean: float | None, half: float = 0.01,
         figure: int = 2, of_bound: float | None = None) -> dict:
    """A synthetic summary row (``mean`` None: a skipped cell) with its per-seed values
    (``per_seed``: the mean plus the method's :data:`NOISE` × ``half``)."""
    nan = float("nan")
    ok = mean is not None
    r = {"figure": figure, "preset": "paper-uniform" if figure == 2 else "paper-clustered",
         "method": method, "charge_kj": k, "n_uavs": u, "horizon": 10,
         "seeds": " ".join(map(str, SEEDS)), "status": "ok" if ok else "skipped",
         "note": "" if ok else f"no shipped policy: no {METHODS[method]} card",
         "source": f"policies/{method}-x.zip" if ok and method in LEARNED else "",
         "seconds": 1.0, "per_seed": {}}
    noise = NOISE.get(method, NOISE_OTHER)
    for metric, value in (("coverage_ratio", mean), ("residual_energy_ratio", 0.5 if ok else None),
                          ("coverage_of_bound", of_bound)):
        v = nan if value is None else value
        r[f"{metric}_mean"], r[f"{metric}_ci_low"], r[f"{metric}_ci_high"] = v, v - half, v + half
        if value is not None:
            r["per_seed"][metric] = {s: value + half * z for s, z in zip(SEEDS, noise,
                                                                          strict=True)}
    return r


def test_symbol_overlap_non_overlap_and_skipped():
    a, b = _row("a2c_lstm", 1, 12, 0.50, 0.02), _row("epg", 1, 12, 0.45, 0.02)
    assert _symbol(a, b) == ">" and _symbol(b, a) == "<"
    assert _symbol(_row("a2c_lstm", 1, 12, 0.47, 0.02), b) == "≈"  # 0.45-0.49 vs 0.43-0.47
    assert _symbol(_row("a2c_lstm", 1, 12, None), b) == "–"
    assert _symbol(None, b) == "–"
    assert _symbol(a, _row("epg", 1, 12, 0.45), "coverage_of_bound") == "–"  # no column
    one = _row("epg", 1, 12, 0.45, 0.02)
    one["per_seed"]["coverage_ratio"] = {0: 0.45}  # one seed: no paired interval
    assert _symbol(a, one) == "–"
    # Paired, not by overlap: the summary intervals (± 0.02) overlap, the paired one does not.
    close = _row("a2c_lstm", 1, 12, 0.47, 0.0)  # the same offsets as EPG's: Δ = 0.02 exactly
    close["coverage_ratio_ci_low"], close["coverage_ratio_ci_high"] = 0.45, 0.49
    assert _symbol(close, b) == ">" and _symbol(b, close) == "<"
    no_pairs = {**a, "per_seed": {}}  # a row without per-seed values is never compared
    assert _symbol(no_pairs, b) == "–"


def _claims_rows() -> list[dict]:
    rows = []
    for u, (mlp, a2c, drqn, epg) in {4: (0.30, 0.20, 0.10, 0.40),   # all below EPG
                                     12: (0.50, 0.505, 0.10, 0.50),  # a2c ≈ EPG
                                     20: (0.70, 0.80, 0.85, 0.60)}.items():  # a2c < drqn
        rows += [_row("mlp_dagger", 1, u, mlp), _row("a2c_lstm", 1, u, a2c),
                 _row("drqn", 1, u, drqn), _row("epg", 1, u, epg)]
    rows += [_row(m, 0.5, 12, None) for m in OLD_LEARNED] + [_row("epg", 0.5, 12, 0.3)]
    return rows


def test_claims_ab_cell_by_cell():
    md = "\n".join(_claims_ab(_table(_claims_rows()), [0.5, 1.0], [4, 12, 20]))
    assert "| 1 | 4 | > | < | 0.750 | – | – | < | 0.500 | < | 0.250 |" in md
    # ≈ with the paired interval: Δ 0 and 0.005 on differences ± 0.01 (4 seeds)
    assert "| 1 | 12 | > | ≈ [-0.018, +0.018] | 1.000 | – | – | ≈ [-0.013, +0.023] | 1.010 | " \
        "< | 0.200 |" in md
    assert "| 1 | 20 | < | > | 1.167 | – | – | > | 1.333 | > | 1.417 |" in md
    assert "| 0.5 | 12 | – | – | – | – | – | – | – | – | – |" in md
    assert '(a) "A2C-LSTM beats DRQN everywhere" (A2CLSTM against DRQN): holds in 2 of 3 ' \
        "cells (`<` in 1, 3 skipped)" in md
    assert "for A2CLSTM, in the cells with k ≥ 1 and U ≥ 12: holds in 2 of 2 cells." in md  # (b)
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
    # Across presets no seed pairs the fields: Welch on 4 + 4 seeds (A2CLSTM: Δ 0.015, the
    # per-seed spread ± 0.01 on both sides, 6 degrees of freedom).
    assert "| 1 | 12 | 0.800 ± 0.010 → 0.600 ± 0.010 | < | 0.660 ± 0.010 → 0.550 ± 0.010 | < " \
        "| 0.500 ± 0.010 → 0.515 ± 0.010 | ≈ [-0.005, +0.035] |" in md
    assert "- EPG degrades (`<`): on coverage / bound holds in 1 of 1 cells; on raw coverage " \
        "holds in 1 of 1 cells." in md
    assert "- (c) for A2CLSTM (EPG degrades and A2CLSTM does not, on coverage / bound): holds " \
        "in 1 of 1 cells." in md
    assert "- (c) for MLP student (DAgger) (EPG degrades and MLP student (DAgger) does not, " \
        "on coverage / bound): holds in 0 of 1 cells." in md
    assert "Not run: MLP student (expert iteration), dual CNN-LSTM (DAgger), dual CNN-LSTM " \
        "(expert iteration), DRQN." in md
    assert "- A2CLSTM, k = 1: `policies/a2c_lstm-x.zip` (U = 12)" in md
    # Each figure names the command that made its tables; one not recorded says so.
    md = figures_markdown({2: rows2, 3: rows3}, {2: "python scripts/reproduce.py --figure 2",
                                                 3: "python scripts/reproduce.py --figure 3"})
    assert ("Written by `python scripts/reproduce.py --figure 2` (Fig. 2), `python "
            "scripts/reproduce.py --figure 3` (Fig. 3) (scripts/reproduce.py)") in md
    md = figures_markdown({2: rows2, 3: rows3}, {3: "python scripts/reproduce.py --figure 3"})
    assert "Written by a command not recorded (Fig. 2), `python scripts/reproduce.py " \
        "--figure 3` (Fig. 3)" in md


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


# -------------------------------------------------------------- expert-iteration families
def test_exit_families_are_learned_not_complete_information():
    for m in ("mlp_exit", "dual_exit"):
        assert m in LEARNED and m in FAMILIES and m in METHODS
        assert m not in COMPLETE_INFO and "complete info" not in METHODS[m]
        assert FAMILIES[m].prefix == m
    # Claim (b) is about the paper's dual CNN-LSTM: every family of that network counts, the
    # A2C-trained one first; the MLP students are another network.
    assert PAPER_POLICY == ("a2c_lstm", "dual_dagger", "dual_exit")
    assert "mlp_exit" not in PAPER_POLICY and "mlp_dagger" not in PAPER_POLICY
    assert ROLLOUT["base"] == "mlp_dagger"  # the rollout row still plans over the DAgger student


def test_exit_cells_found_by_prefix_run_and_else_say_no_shipped_policy(tmp_path):
    """Real weights under the expert-iteration names: each family finds its own card (never
    the DAgger one beside it, nor the other way round), evaluates it, and a cell without a
    card is skipped as "no shipped policy"."""
    for method in ("mlp_dagger", "mlp_exit", "dual_dagger", "dual_exit", "a2c_lstm"):
        card_like(tmp_path, f"{method}-paper-uniform-U12-k1", SOURCE[method],
                  warm_start=EXIT_WARM if method.endswith("_exit") else None, weights=True)
    cfg = _cfg(4)
    for method in ("mlp_dagger", "mlp_exit", "dual_dagger", "dual_exit", "a2c_lstm"):
        assert FAMILIES[method].find(cfg, tmp_path, "paper-uniform") == \
            tmp_path / f"{method}-paper-uniform-U12-k1.zip"
    records = []
    for method in ("mlp_exit", "dual_exit"):
        rec = run_cell(Cell(2, method, 1.0, 4, 6, (0,), str(tmp_path)))
        assert rec["status"] == "ok", rec["note"]
        assert rec["source"] == str(tmp_path / f"{method}-paper-uniform-U12-k1.zip")
        assert len(rec["episodes"]) == 1 and 0 <= rec["episodes"][0]["coverage_ratio"] <= 1
        label = FAMILIES[method].label
        assert summarise([rec])[0]["label"] == label
        for fig, k in ((2, 0.5), (3, 1.0)):  # no card at this k, or for this preset
            skipped = run_cell(Cell(fig, method, k, 4, 6, (0,), str(tmp_path)))
            assert skipped["status"] == "skipped" and skipped["source"] == ""
            preset = "paper-uniform" if fig == 2 else "paper-clustered"
            assert skipped["note"].startswith(
                f"no shipped policy: no {label} card (algo {FAMILIES[method].algo}, "
                f"{method}-{preset}-…)")
            records.append(skipped)
        records.append(rec)
    rows = summarise([r for r in records if r["figure"] == 2])
    md = figures_markdown({2: rows}, "pytest")
    assert "- MLP student (expert iteration), k = 0.5: **no shipped policy** (rows skipped)" in md
    assert "- dual CNN-LSTM (expert iteration), k = 1: " \
        f"`{tmp_path}/dual_exit-paper-uniform-U12-k1.zip` (U = 4)" in md
    cov = md.split("### k = 0.5 kJ/slot: coverage ratio")[1].split("### ")[0]
    assert "| 4 | no shipped policy | no shipped policy |" in cov


def _old_cells(policies: Path) -> list[Cell]:
    old = (*OLD_LEARNED, "epg", "epg-simultaneous", "rollout", "greedy", "serve", "bound")
    return [c for fig in (2, 3) for c in make_cells(
        fig, rates=(0.5, 1.0), uavs=(4, 12, 40), methods=old, seeds=(0, 1), horizon=10,
        policies_dir=str(policies))]


def test_exit_families_leave_other_cells_keys_and_fingerprints_unchanged(tmp_path):
    for method in OLD_LEARNED:
        card_like(tmp_path, f"{method}-paper-uniform-U12-k1", SOURCE[method])
    card_like(tmp_path, "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED)
    card_like(tmp_path, "dual_dagger-paper-clustered-U12-k1", "dual_dagger-paper-clustered-U12-k1")
    before = {(c.figure, c.key()): (c.fingerprint(), c.policy()) for c in _old_cells(tmp_path)}
    assert len(before) == len(_old_cells(tmp_path))  # one key per cell (a cache per figure)
    # The expert-iteration cards arrive, a mixed-U one and one the old families' algo's too.
    card_like(tmp_path, "mlp_exit-paper-uniform-U12-k1", warm_start=EXIT_WARM)
    card_like(tmp_path, "mlp_exit-paper-uniform-U4-40-k1", warm_start=EXIT_WARM,
              train_n_uavs=MIXED)
    card_like(tmp_path, "dual_exit-paper-uniform-U12-k1", SOURCE["dual_exit"],
              warm_start=EXIT_WARM)
    card_like(tmp_path, "dual_exit-paper-uniform-U4-40-k1", SOURCE["dual_exit"],
              warm_start=EXIT_WARM, train_n_uavs=MIXED)
    card_like(tmp_path, "dual_exit-paper-clustered-U12-k1", "dual_dagger-paper-clustered-U12-k1",
              warm_start=EXIT_WARM)
    after = {(c.figure, c.key()): (c.fingerprint(), c.policy()) for c in _old_cells(tmp_path)}
    assert after == before
    # Every old cell is among the cells of all the methods, with the same key.
    every = {(fig, c.key()) for fig in (2, 3) for c in make_cells(
        fig, rates=(0.5, 1.0), uavs=(4, 12, 40), seeds=(0, 1), horizon=10,
        policies_dir=str(tmp_path))}
    assert set(before) < every
    assert {k.split("_k")[0] for _, k in every - set(before)} == {"mlp_exit", "dual_exit"}
    # The key and fingerprint formats themselves are as before (cached sweeps stay valid).
    cell = Cell(2, "mlp_dagger", 1.0, 12, 10, (0, 1), str(tmp_path))
    assert CACHE_VERSION == 1
    assert cell.key() == "mlp_dagger_k1_U12_T10_n2-" + hashlib.sha1(b"0,1").hexdigest()[:8]
    assert set(cell.fingerprint()) == {"version", "figure", "method", "charge_kj", "n_uavs",
                                       "horizon", "seeds", "policy_sha256", "card_sha256"}
    assert cell.policy() == tmp_path / "mlp_dagger-paper-uniform-U12-k1.zip"  # specialist


def _exit_rows(figure: int = 2) -> list[dict]:
    """Every learned family at k = 1, U in {4, 12, 20}: the expert-iteration ones ahead."""
    rows = []
    for u, (mlp, mexit, dual, dexit, a2c, drqn, epg) in {
            4: (0.30, 0.35, 0.25, 0.38, 0.20, 0.10, 0.40),
            12: (0.50, 0.56, 0.45, 0.55, 0.505, 0.10, 0.50),
            20: (0.70, 0.75, 0.55, 0.62, 0.80, 0.85, 0.60)}.items():
        for m, v in (("mlp_dagger", mlp), ("mlp_exit", mexit), ("dual_dagger", dual),
                     ("dual_exit", dexit), ("a2c_lstm", a2c), ("drqn", drqn), ("epg", epg)):
            rows.append(_row(m, 1, u, v, figure=figure, of_bound=v))
        rows.append(_row("bound", 1, u, 0.99, 0.0, figure=figure))
    rows += [_row(m, 0.5, 12, None, figure=figure) for m in LEARNED]
    rows.append(_row("epg", 0.5, 12, 0.3, figure=figure))
    return rows


def test_claims_use_dual_exit_where_they_use_the_dual():
    md = "\n".join(_claims_ab(_table(_exit_rows()), [0.5, 1.0], [4, 12, 20]))
    # The table: (a) from A2CLSTM and DRQN, then every family against EPG, in LEARNED order.
    head = next(ln for ln in md.splitlines() if ln.startswith("| k | U |"))
    assert head.startswith("| k | U | (a) A2CLSTM vs DRQN | MLP student (DAgger) vs EPG | ")
    assert [c.strip() for c in head.split("|")][4:-1:2] == [f"{METHODS[m]} vs EPG"
                                                          for m in LEARNED]
    # U = 12: mlp_exit 0.56 >, dual_exit 0.55 > EPG 0.50 (± 0.01); the DAgger dual < EPG.
    assert "| 1 | 12 | > | ≈ [-0.018, +0.018] | 1.000 | > | 1.120 | < | 0.900 | > | 1.100 | " \
        "≈ [-0.013, +0.023] | 1.010 | < | 0.200 |" in md
    # Which family each claim row uses, in the text.
    assert "the A2CLSTM (`a2c_lstm-…`) row against the DRQN (`drqn-…`) row" in md
    assert "A2CLSTM (`a2c_lstm-…`), dual CNN-LSTM (DAgger) (`dual_dagger-…`), dual CNN-LSTM " \
        "(expert iteration) (`dual_exit-…`) (A2CLSTM trained by A2C as in the paper, dual " \
        "CNN-LSTM (DAgger) by imitation, dual CNN-LSTM (expert iteration) by expert " \
        "iteration (the actor update on a lookahead planner's advantages)" in md
    assert "the other families (MLP student (DAgger) (`mlp_dagger-…`), MLP student (expert " \
        "iteration) (`mlp_exit-…`), DRQN (`drqn-…`))" in md
    # (a): A2CLSTM against DRQN only (U = 4, 12: >; U = 20: <).
    assert '- (a) "A2C-LSTM beats DRQN everywhere" (A2CLSTM against DRQN): holds in 2 of 3 ' \
        "cells (`<` in 1, 3 skipped)." in md
    # (b): one line per family of the paper's dual CNN-LSTM, never for an MLP student.
    b = "- (b) \"A2C-LSTM matches or beats EPG from U = 12 when k ≥ 1\" for "
    assert f"{b}A2CLSTM, in the cells with k ≥ 1 and U ≥ 12: holds in 2 of 2 cells." in md
    assert f"{b}dual CNN-LSTM (DAgger), in the cells with k ≥ 1 and U ≥ 12: holds in 0 of 2 " \
        "cells (`<` in 2)." in md
    assert f"{b}dual CNN-LSTM (expert iteration), in the cells with k ≥ 1 and U ≥ 12: holds " \
        "in 2 of 2 cells." in md
    assert f"{b}MLP student" not in md and f"{b}DRQN" not in md
    assert [ln.split('" for ')[1].split(",")[0] for ln in md.splitlines()
            if ln.startswith(b)] == [METHODS[m] for m in PAPER_POLICY]
    # Every learned family's own line against EPG, the expert-iteration ones included.
    assert "- MLP student (expert iteration) matches or beats EPG (`>` or `≈`): holds in 2 of 3 " \
        "cells (`<` in 1, 3 skipped); in (b)'s cells (k ≥ 1, U ≥ 12): holds in 2 of 2 cells; " \
        "beats EPG (`>`): holds in 2 of 3 cells" in md
    assert "- dual CNN-LSTM (expert iteration): none (0 of 3 cells)" in md  # 0.95 is not below
    assert "- dual CNN-LSTM (expert iteration), k = 0.5: no shipped policy" in md


def test_figures_markdown_with_the_exit_families(tmp_path):
    rows2 = _exit_rows()
    png = plot_figure(rows2, tmp_path / "fig2.png", 2)  # their own styles in the plot
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert {"mlp_exit", "dual_dagger", "dual_exit"} <= set(_STYLE)
    rows3 = [{**r, "preset": "paper-clustered"} for r in _exit_rows(3)]
    md = figures_markdown({2: rows2, 3: rows3}, "python scripts/reproduce.py --figure 3")
    assert "MLP student (expert iteration) (cards with algo `maskable_ppo`, files " \
        "`mlp_exit-<preset>-…`)" in md
    assert "dual CNN-LSTM (expert iteration) (cards with algo `a2c_lstm`, files " \
        "`dual_exit-<preset>-…`)" in md
    complete = md.split("Complete-information methods (they read")[1].split("\n")[0]
    assert "expert iteration" not in complete  # learned, not complete information
    assert "Not run:" not in md
    # A learned family: the best of the learned and EPG may be an expert-iteration one.
    cov = md.split("## Fig. 2")[1].split("### k = 1 kJ/slot: coverage ratio")[1].split("### ")[0]
    lines = {ln.split("|")[1].strip(): ln for ln in cov.splitlines() if ln.startswith("| ")}
    assert lines["12"].endswith("| MLP student (expert iteration) | 0.430 |")
    # Claim (c): every learned family, the expert-iteration ones included.
    claim_c = md.split("## Claim (c)")[1]
    for m in ("mlp_exit", "dual_exit"):
        assert f"- (c) for {METHODS[m]} (EPG degrades and {METHODS[m]} does not" in claim_c
    # The other claims name the family they use.
    assert "A2C and DRQN in these claims are the A2CLSTM (`a2c_lstm-…`) and DRQN (`drqn-…`) " \
        "rows" in md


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


def test_policy_table_lists_the_exit_families_with_their_own_words(tmp_path):
    pol = tmp_path / "policies"
    card_like(pol, "mlp_exit-paper-uniform-U12-k1", warm_start=EXIT_WARM,
              sizes=_sizes({4: (0.2, 0.25), 12: (0.45, 0.42)}))
    card_like(pol, "mlp_exit-paper-uniform-U4-40-k1", warm_start=EXIT_WARM, train_n_uavs=MIXED,
              sizes=_sizes({4: (0.24, 0.25), 12: (0.44, 0.42)}))
    card_like(pol, "dual_exit-paper-uniform-U12-k1", SOURCE["dual_exit"], warm_start=EXIT_WARM)
    # A mixed-U card of another family pairs with no expert-iteration card.
    card_like(pol, "mlp_dagger-paper-uniform-U4-40-k1", train_n_uavs=MIXED,
              sizes=_sizes({4: (0.1, 0.25)}))
    card_like(pol, "dual_dagger-paper-uniform-U4-40-k1", SOURCE["dual_dagger"],
              train_n_uavs=MIXED)
    out = tmp_path / "policies.md"
    assert _script("policy_table").main(["--policies", str(pol), "--out", str(out)]) == 0
    md = out.read_text()
    main = md.split("## Trained at U = 12")[0]
    assert f"| `mlp_exit-paper-uniform-U12-k1` | maskable_ppo | {EXIT_WARM} |" in main
    assert f"| `dual_exit-paper-uniform-U12-k1` | a2c_lstm | {EXIT_WARM} |" in main
    assert md.count("### ") == 1
    assert "### MLP student (expert iteration), paper-uniform, k = 1: " \
        "`mlp_exit-paper-uniform-U12-k1` against `mlp_exit-paper-uniform-U4-40-k1`" in md
    assert "| 4 | 0.2000 | 0.2400 | 0.2500 | 0.800 | 0.960 |" in md

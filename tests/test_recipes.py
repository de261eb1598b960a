"""Recipes as data (uavsb3.training.recipes): every manifest card's cell has a recipe; a tiny
recipe runs from EPG through an imitation and an expert-iteration stage; a killed stage reruns
to the same weights; the cards name their recipe, stages and parents by sha256."""

from __future__ import annotations

import json
import re
import shutil
import zipfile
from dataclasses import replace
from pathlib import Path

import pytest

import uavsb3.training.recipes as recipes_module
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import file_sha256
from uavsb3.experiments.rebuild_cost import cost_rows, write_cost_table
from uavsb3.experiments.rebuild_status import status_rows, write_status_table
from uavsb3.schedulers.card import load_policy, read_card, write_card
from uavsb3.schedulers.manifest import (
    LineageEntry,
    ManifestEntry,
    manifest_problems,
    read_lineage,
    read_manifest,
    write_manifest,
)
from uavsb3.training.recipes import (
    FAMILIES,
    RecipeCell,
    adopt,
    cell_stages,
    recipe_path,
    run_recipe,
    stage_keys,
    stale_stages,
)
from uavsb3.training.ship import measured_per_seed

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"n_uavs": 3, "grid": [6, 6], "n_stations": 2}
TINY_RECIPE = """\
family: tiny
cells:
  - match: {}
    stages:
      - name: clone
        kind: imitate
        ships: clone_family
        args: {student: mlp, teacher: epg, rounds: 0, n_envs: 1, epochs_first: 1, epochs: 1,
               epoch_samples: 0, seed: 3, monitor_seeds: 500-500}
      - name: improve
        kind: exit
        args: {base: "@clone", monitor_seeds: 500-500,
               set: {iterations: 1, teacher_fields: 1, student_fields: 1, epochs: 1,
                     horizon: 3, top_k: 2, p_sure: 0.99, calib_seeds: [700], seed: 4}}
"""


def _redated(src: Path, dst: Path) -> None:
    """``src``'s members in another zip file, re-dated: the same weights, other bytes (an
    "old" card to pair a rebuilt one with)."""
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for info in a.infolist():
            b.writestr(zipfile.ZipInfo(info.filename, (2000, 1, 1, 0, 0, 0)), a.read(info))


def _weights(zip_path: Path) -> bytes:
    with zipfile.ZipFile(zip_path) as archive:
        return archive.read("policy.pth")


def _cell_of(card: str) -> RecipeCell:
    preset, lo, hi, k = re.fullmatch(r"[a-z0-9_]+?-(paper-[a-z]+)-U(\d+)(?:-(\d+))?-k([\d.]+)",
                                     card).groups()
    if hi:
        return RecipeCell(preset, float(k), n_uavs=None, train_n_uavs=(int(lo), int(hi)))
    return RecipeCell(preset, float(k), n_uavs=int(lo))


def test_every_family_has_a_recipe_file():
    for family in FAMILIES:
        assert recipe_path(family).is_file()


def test_every_manifest_card_has_a_recipe_cell_ending_in_its_family():
    for entry in read_manifest(ROOT / "policies"):
        stages = cell_stages(entry.family, _cell_of(entry.card))
        assert stages, entry.card
        assert stages[-1].kind in ("imitate", "exit", "train")


def test_the_uniform_dual_recipe_is_the_chain_that_made_the_card():
    stages = cell_stages("dual_exit", RecipeCell("paper-uniform", 1.0, n_uavs=12))
    assert [s.name for s in stages] == ["mlp_dagger", "dual_dagger", "exit_imitation",
                                        "exit_kl3", "exit_kl05_hint"]
    last = stages[-1]
    assert last.args["set"]["kl_coef"] == 0.5 and last.args["set"]["hint"] == "epg"
    assert last.refs() == {"base": "exit_kl3", "expert_base": "mlp_dagger"}


def test_a_prefix_recipe_shares_its_stage_keys():
    cell = RecipeCell("paper-uniform", 1.0, n_uavs=12)
    mlp = stage_keys(cell_stages("mlp_dagger", cell), cell)
    dual = stage_keys(cell_stages("dual_exit", cell), cell)
    assert mlp["mlp_dagger"] == dual["mlp_dagger"]  # built once, whichever command runs


def test_a_cell_no_recipe_covers_is_named():
    with pytest.raises(ValueError, match="no cell matches"):
        cell_stages("a2c_lstm", RecipeCell("paper-uniform", 1.0, n_uavs=None,
                                           train_n_uavs=(4, 40)))


@pytest.mark.parametrize("bad, match", [
    ({"n_uavs": None}, "give exactly one"),
    ({"preset": "nowhere"}, "preset"),
    ({"charge_kj": 0}, "positive"),
    ({"scenario": {"no_such_field": 1}}, "no_such_field"),
])
def test_a_bad_cell_is_named(bad, match):
    kw = {"preset": "paper-uniform", "charge_kj": 1.0, "n_uavs": 12, **bad}
    with pytest.raises((ValueError, TypeError), match=match):
        RecipeCell(**kw)


def test_a_stage_reading_a_later_stage_is_refused(tmp_path):
    (tmp_path / "tiny.yml").write_text(TINY_RECIPE.replace('"@clone"', '"@improve"'))
    with pytest.raises(ValueError, match="not an earlier stage"):
        cell_stages("tiny", RecipeCell("paper-uniform", 1.0, n_uavs=3), tmp_path)


def test_an_unknown_stage_argument_is_named(tmp_path):
    (tmp_path / "tiny.yml").write_text(TINY_RECIPE.replace("rounds: 0", "roundz: 0"))
    with pytest.raises(ValueError, match="roundz"):
        cell_stages("tiny", RecipeCell("paper-uniform", 1.0, n_uavs=3), tmp_path)


def test_a_tiny_recipe_runs_resumes_and_records_provenance(tmp_path, monkeypatch):
    (tmp_path / "tiny.yml").write_text(TINY_RECIPE)
    cell = RecipeCell("paper-uniform", 1.0, n_uavs=3, scenario={"horizon": 50, **{
        k: v for k, v in SMALL.items() if k != "n_uavs"}})
    kw = {"runs_root": tmp_path / "runs", "recipes_dir": tmp_path, "eval_seeds": [9000, 9001],
          "log": lambda _: None}
    first = run_recipe("tiny", cell, **kw)
    out = Path(first["out"])
    cost = json.loads(next((tmp_path / "runs").glob("*/cost-tiny.json")).read_text())
    assert [s["stage"] for s in cost["stages"]] == ["clone", "improve"]
    assert set(cost["ship_s"]) == {"clone_family-paper-uniform-U3-k1", "tiny-paper-uniform-U3-k1"}
    assert len(write_cost_table([cost], tmp_path / "cost")) == 4
    assert "| tiny | paper-uniform U3 k 1 | improve | exit |" in (tmp_path / "cost.md").read_text()
    names = sorted(p.stem for p in out.glob("*.zip"))
    assert names == ["clone_family-paper-uniform-U3-k1", "tiny-paper-uniform-U3-k1"]
    clone, final = (json.loads((out / f"{n}.json").read_text()) for n in names)
    prov = final["provenance"]
    assert prov["recipe"] == "tiny" and prov["stage"] == "improve"
    assert [s["stage"] for s in prov["stages"]] == ["clone", "improve"]
    assert all(s["wall_s"] >= 0 for s in prov["stages"])
    clone_sha = file_sha256(out / f"{names[0]}.zip")
    assert prov["parents"] == [{"role": "base", "stage": "clone", "name": names[0],
                                "sha256": clone_sha}]
    assert clone["provenance"]["parents"] == []  # EPG is its only input
    assert final["command"].startswith("uavsb3 ship --recipe tiny")
    assert final["coverage"]["seeds"] == "9000-9001"
    load_policy(out / names[1])  # the shipped card loads
    # Today's recipe computes the same stages; an edit is caught in the stage it changes and
    # in every stage downstream (keys read the keys of the stages they read).
    assert stale_stages(prov, tmp_path) == []
    edited = tmp_path / "edited"
    edited.mkdir()
    (edited / "tiny.yml").write_text(TINY_RECIPE.replace("seed: 4", "seed: 5"))
    assert stale_stages(prov, edited) == ["improve"]
    (edited / "tiny.yml").write_text(TINY_RECIPE.replace("seed: 3", "seed: 5"))
    assert stale_stages(prov, edited) == ["clone", "improve"]
    (edited / "tiny.yml").write_text(TINY_RECIPE.replace("name: improve", "name: better")
                                     .replace("ships: clone_family", ""))
    assert stale_stages(prov, edited) == ["improve"]  # the card's stage is gone

    # Killed during the last stage: its folder lacks stage.json. Rerun: the first stage is
    # reused, the last runs again from its seed to the same weights.
    final_weights = _weights(out / f"{names[1]}.zip")
    stage_dir = next((tmp_path / "runs").glob("paper-uniform-U3-k1/improve-*"))
    (stage_dir / "stage.json").unlink()
    (stage_dir / "leftover.tmp").write_text("partial")
    logs: list[str] = []
    again = run_recipe("tiny", cell, **{**kw, "log": logs.append})
    assert any("clone: done before" in line for line in logs)
    assert not (stage_dir / "leftover.tmp").exists()
    # The same weights (an SB3 zip's bytes also hold the time it was written).
    assert _weights(out / f"{names[1]}.zip") == final_weights
    assert again["stages"][0] == first["stages"][0]

    # Adopting: the manifest's cards of those names are the same policies (same weights, so
    # every paired difference is 0): adopted, parents first; the manifest pins the new zips.
    policies = tmp_path / "policies"
    policies.mkdir()
    for name in names:
        shutil.copy(out / f"{name}.json", policies / f"{name}.json")
        _redated(out / f"{name}.zip", policies / f"{name}.zip")
    write_manifest([ManifestEntry(fam, "paper-uniform", 1.0, (3,), False, n,
                                  file_sha256(policies / f"{n}.zip"))
                    for fam, n in zip(["clone_family", "tiny"], names)], policies)
    # Every card here was measured on these fields when shipped (its per-seed values, and
    # EPG's): pairing reuses them and runs no episode.
    assert final["coverage"]["per_seed"] and final["baselines"]["epg"]["per_seed"]

    def no_episodes(*_args, **_kwargs):
        raise AssertionError("adopt ran episodes its cards already hold")

    # Another command adopts a card while this one pairs its first: this one's write keeps
    # that change (it reads the manifest again under the lock), not the manifest it read.
    real_epg = recipes_module._epg_coverages
    seen: list[str] = []

    def meanwhile(card, config, seeds):
        on_disk = {e.card: e.sha256 for e in read_manifest(policies)}
        seen.append(on_disk[names[1]])
        if len(seen) == 1:
            write_manifest([replace(e, sha256="f" * 64) if e.card == names[1] else e
                            for e in read_manifest(policies)], policies)
        return real_epg(card, config, seeds)

    with monkeypatch.context() as patch:
        patch.setattr(recipes_module, "evaluate", no_episodes)
        patch.setattr(recipes_module, "_epg_coverages", meanwhile)
        rows = adopt([out / f"{n}.zip" for n in names], policies, [9000, 9001],
                     tmp_path / "pairs", log=lambda _: None)
    assert seen[1] == "f" * 64  # the other command's change outlived the first adoption
    assert [r["decision"] for r in rows] == ["adopted", "adopted"]
    assert [r["diff"] for r in rows] == [0.0, 0.0]
    # On other fields (or a card measured without per-seed values) nothing is reused.
    assert measured_per_seed(final["coverage"], [9000, 9001]) == final["coverage"]["per_seed"]
    assert measured_per_seed(final["coverage"], [9000, 9002]) is None
    assert measured_per_seed(final["coverage"], [9001, 9000]) is None
    assert measured_per_seed({**final["coverage"], "per_seed": None}, [9000, 9001]) is None
    assert manifest_problems(policies) == []
    assert "| tiny-paper-uniform-U3-k1 | 2 |" in (tmp_path / "pairs.md").read_text()

    # A stage cache (committed, say) lets a fresh checkout go on: with the run folders gone,
    # the stages come from the cache, not from training again.
    cache = tmp_path / "cache"
    run_recipe("tiny", cell, **{**kw, "stage_cache": cache, "ship": False})
    shutil.rmtree(tmp_path / "runs")
    logs.clear()
    cached = run_recipe("tiny", cell, **{**kw, "stage_cache": cache, "log": logs.append,
                                         "out": tmp_path / "from_cache"})
    assert sum("done before" in line for line in logs) == 2
    assert _weights(tmp_path / "from_cache" / f"{names[1]}.zip") == final_weights
    assert [s["sha256"] for s in cached["stages"]] == [s["sha256"] for s in again["stages"]]

    # --last-only ships the family's own card alone.
    last = run_recipe("tiny", cell, **{**kw, "stage_cache": cache, "last_only": True,
                                       "out": tmp_path / "last_only"})
    assert sorted(last["shipped"]) == [names[1]]

    # Adopting the same weights again pairs nothing (a prefix stage already adopted).
    assert adopt([tmp_path / "from_cache" / f"{names[0]}.zip"], policies, [9000, 9001], None,
                 log=lambda _: None) == []

    # A child whose parent is not in the manifest is held, never adopted alone.
    _redated(policies / f"{names[0]}.zip", policies / f"{names[1]}.zip")  # another old card
    # ... whose card names the weights its zip now holds (load_policy refuses a mismatch)
    write_card(policies / f"{names[1]}.json", read_card(policies / f"{names[1]}.json"))
    write_manifest([ManifestEntry("tiny", "paper-uniform", 1.0, (3,), False, names[1],
                                  file_sha256(policies / f"{names[1]}.zip"))], policies)
    held = adopt([tmp_path / "from_cache" / f"{names[1]}.zip"], policies, [9000, 9001], None,
                 log=lambda _: None)
    assert held[0]["decision"].startswith("held: parent")


def test_the_cost_table_lists_stages_then_shipping():
    record = {"family": "dual_exit", "command": "uavsb3 ship --recipe dual_exit ...",
              "cell": {"preset": "paper-uniform", "k": 1.0, "n_uavs": 12,
                       "train_n_uavs": None},
              "stages": [{"stage": "a", "kind": "imitate", "wall_s": 10.0, "load": [1.5]},
                         {"stage": "b", "kind": "exit", "wall_s": 5.5}],
              "ship_s": {"dual_exit-paper-uniform-U12-k1": 2.0}, "written": "now"}
    rows = cost_rows(record)
    assert [r["step"] for r in rows] == ["a", "b", "ship dual_exit-paper-uniform-U12-k1"]
    assert [r["cumulative_s"] for r in rows] == [10.0, 15.5, 17.5]
    assert rows[0]["load_1min"] == 1.5 and rows[1]["load_1min"] is None


@pytest.mark.parametrize(("family", "last_only", "runs"), [
    ("dual_dagger", False, ["mlp_dagger_sizes", "dual_dagger_sizes"]),
    ("mlp_dagger", True, ["mlp_dagger_sizes4"]),
    ("mlp_dagger", False, ["mlp_dagger_sizes", "dual_dagger_sizes", "mlp_dagger_sizes4"]),
    ("mlp_exit", True, ["mlp_dagger", "mlp_exit"]),
    ("dual_exit", False, ["mlp_dagger", "dual_dagger", "mlp_dagger_sizes", "dual_dagger_sizes",
                          "mlp_dagger_sizes4", "exit"]),
])
def test_a_command_runs_only_the_stages_its_cards_are_built_from(family, last_only, runs):
    # The uniform k = 1 mixed-U cell has two DAgger chains: a prefix recipe takes in stages
    # of the other chain, which its cards are not built from.
    cell = RecipeCell("paper-uniform", 1.0, n_uavs=None, train_n_uavs=(4, 40))
    stages = cell_stages(family, cell)
    needed = recipes_module._needed(stages, {s.name: s for s in stages}, last_only)
    assert [s.name for s in needed] == runs


def test_todays_recipes_rebuild_every_manifest_card_they_made():
    # A recipe edit that changes a stage of a shipped card's chain leaves that card made by a
    # command that no longer makes it: rebuild it (or leave that cell alone).
    for entry in read_manifest(ROOT / "policies"):
        prov = read_card(ROOT / "policies" / f"{entry.card}.zip").get("provenance")
        if prov:
            assert stale_stages(prov) == [], entry.card


def test_the_rebuild_status_names_every_manifest_card_and_its_command(tmp_path):
    rows = status_rows(ROOT / "policies")
    assert [r["card"] for r in rows] == [e.card for e in read_manifest(ROOT / "policies")]
    for row in rows:
        card = read_card(ROOT / "policies" / f"{row['card']}.zip")
        assert (row["by_recipe"] == "yes") == ("provenance" in card)
        assert row["current"] == ("yes" if row["by_recipe"] == "yes" else "")
        if row["by_recipe"] == "yes":  # the command that made it: its family's, or a recipe
            recipe = card["provenance"]["recipe"]  # whose prefix stage ships this family
            assert row["command"].startswith(f"uavsb3 ship --recipe {recipe} ")
            stages = cell_stages(recipe, _cell_of(row["card"]))
            assert row["family"] in {recipe, *(s.ships for s in stages if s.ships)}
        else:
            assert row["command"].startswith(f"uavsb3 ship --recipe {row['family']} ")
        assert f"--preset {row['preset']} " in row["command"]
    write_status_table(rows, tmp_path / "status", ["mlp_dagger-paper-uniform-U24-k1-0123"])
    made = sum(r["by_recipe"] == "yes" for r in rows)
    text = (tmp_path / "status.md").read_text()
    assert f"{made} of {len(rows)} cards" in text
    assert "Lineage: 1 parent card(s)" in text and "`mlp_dagger-paper-uniform-U24-k1-0123`" in text


@pytest.mark.parametrize("n_uavs", [24, 40])
def test_the_specialists_at_24_and_40_train_the_mixed_cells_fields_at_one_size(n_uavs):
    cell = RecipeCell("paper-clustered", 2.0, n_uavs=n_uavs)
    stages = cell_stages("dual_exit", cell)
    # At U = 24 expert iteration goes on from the rollout over EPG (above EPG there).
    more = ["exit_epgr"] if n_uavs == 24 else []
    assert [s.name for s in stages] == ["mlp_dagger", "dual_dagger", "exit", *more]
    if more:
        assert stages[3].args["base"] == "@exit"
        assert stages[3].args["set"]["expert"] == "epg_rollout"
    mixed = cell_stages("dual_exit", RecipeCell("paper-clustered", 2.0, n_uavs=None,
                                                train_n_uavs=(4, 40)))
    for mine, theirs in zip(stages[:3], mixed, strict=True):
        sizes = theirs.args.get("train_n_uavs") or theirs.args["set"]["n_uavs"]
        assert "train_n_uavs" not in mine.args and "n_uavs" not in mine.args.get("set", {})
        if mine.kind == "imitate":  # as many fields a round, all of the one size
            assert mine.args["n_envs"] == theirs.args["n_envs"] * len(sizes)
        else:
            assert mine.args["set"]["teacher_fields"] == \
                theirs.args["set"]["teacher_fields"] * len(sizes)
    assert [s.name for s in cell_stages("mlp_exit", cell)] == ["mlp_dagger", "mlp_exit"]
    # The shipped U = 12 chain is untouched; other sizes keep the fallback.
    assert len(cell_stages("dual_exit", RecipeCell("paper-uniform", 1.0, n_uavs=12))) == 5
    assert len(cell_stages("dual_exit", RecipeCell("paper-uniform", 1.0, n_uavs=16))) == 5


def test_a_mixed_u_card_is_paired_at_every_size_it_serves_until_one_is_worse(monkeypatch):
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12)
    assert recipes_module._other_sizes({"train_n_uavs": [4, 12, 24, 40]}, config) == [4, 24, 40]
    assert recipes_module._other_sizes({"train_n_uavs": None}, config) == []  # a specialist
    # Rebuilt: level with the old card at U = 4, worse at U = 24 (then U = 40 is not run).
    values = {("new", 4): [0.5, 0.6, 0.7], ("old", 4): [0.5, 0.61, 0.69],
              ("new", 24): [0.5, 0.55, 0.6], ("old", 24): [0.55, 0.6, 0.65]}
    asked = []

    def coverages(zip_path, at, seeds, stats=None):
        assert list(seeds) == [1, 2, 3]  # the same fields for both cards at every size
        asked.append((zip_path.stem, at.n_uavs))
        return values[(zip_path.stem, at.n_uavs)]

    monkeypatch.setattr(recipes_module, "_coverages", coverages)
    text, worse_at = recipes_module._pair_sizes(Path("new.zip"), Path("old.zip"), config,
                                                [1, 2, 3], [4, 24, 40], log=lambda _: None)
    assert worse_at == 24 and asked == [("new", 4), ("old", 4), ("new", 24), ("old", 24)]
    assert text.startswith("U4 +0.0000 [") and "; U24 -0.0500 [-0.0500, -0.0500]" in text


def test_a_shipped_card_is_kept_across_commits_but_not_across_stages_seeds_or_sizes():
    prov = {"recipe": "tiny", "recipe_sha256": "r1", "commit": "c1", "stage": "improve",
            "stages": [{"stage": "clone", "key": "k1", "sha256": "s1", "wall_s": 1.0}]}
    old = {"provenance": prov, "coverage": {"seeds": "9000-9001", "per_seed": [0.5, 0.6]},
           "coverage_by_n_uavs": [{"n_uavs": 4}, {"n_uavs": 24}]}
    kept = recipes_module._shipped_before
    # A later commit, or an edit to another cell of the recipe file: the same build.
    assert kept(old, {**prov, "commit": "c2", "recipe_sha256": "r2"}, [9000, 9001], [4, 24])
    other_stage = {**prov, "stages": [{**prov["stages"][0], "sha256": "s2"}]}
    assert not kept(old, other_stage, [9000, 9001], [4, 24])
    assert not kept(old, prov, [9000, 9002], [4, 24])  # other evaluation fields
    assert not kept(old, prov, [9000, 9001], [4, 24, 40])  # a size row it lacks
    assert not kept({**old, "coverage": None}, prov, [9000, 9001], [4, 24])


def test_a_specialist_enters_the_manifest_before_the_mixed_card_only_where_better(
        tmp_path, monkeypatch):
    (tmp_path / "tiny.yml").write_text(TINY_RECIPE)
    cell = RecipeCell("paper-uniform", 1.0, n_uavs=3, scenario={"horizon": 50, **{
        k: v for k, v in SMALL.items() if k != "n_uavs"}})
    result = run_recipe("tiny", cell, runs_root=tmp_path / "runs", recipes_dir=tmp_path,
                        eval_seeds=[9000, 9001], log=lambda _: None)
    out = Path(result["out"])
    specialists = [out / "clone_family-paper-uniform-U3-k1.zip",
                   out / "tiny-paper-uniform-U3-k1.zip"]
    clone, tiny = ("clone_family-paper-uniform-U3-k1", "tiny-paper-uniform-U3-k1")
    clone_mixed, tiny_mixed = ("clone_family-paper-uniform-U2-4-k1", "tiny-paper-uniform-U2-4-k1")

    def fresh_policies() -> Path:
        # "Mixed-U" cards serving U = 2-4: the same policies under other names, so every
        # paired difference is 0 unless ``shift`` moves a specialist's coverage.
        policies = tmp_path / "policies"
        shutil.rmtree(policies, ignore_errors=True)
        policies.mkdir()
        entries = []
        for fam, zip_path in zip(["clone_family", "tiny"], specialists):
            mixed = f"{fam}-paper-uniform-U2-4-k1"
            shutil.copy(zip_path, policies / f"{mixed}.zip")
            shutil.copy(zip_path.with_suffix(".json"), policies / f"{mixed}.json")
            entries.append(ManifestEntry(fam, "paper-uniform", 1.0, (2, 4), True, mixed,
                                         file_sha256(policies / f"{mixed}.zip")))
        write_manifest(entries, policies)
        return policies

    real = recipes_module._coverages
    shift: dict[Path, float] = {}

    def shifted(zip_path, config, seeds, stats=None):
        return [v + shift.get(zip_path, 0.0) for v in real(zip_path, config, seeds, stats)]

    monkeypatch.setattr(recipes_module, "_coverages", shifted)
    quiet = {"log": lambda _: None}

    # A tie keeps the one card that serves every U: a specialist enters only where better.
    policies = fresh_policies()
    rows = adopt(specialists, policies, [9000, 9001], None, **quiet)
    assert [r["decision"] for r in rows] == [
        f"specialist not better than {clone_mixed} at U = 3: not entered",
        f"specialist not better than {tiny_mixed} at U = 3: not entered"]
    shift.update({specialists[0]: 0.05, specialists[1]: 0.05})
    rows = adopt(specialists, policies, [9000, 9001], None, **quiet)
    assert [r["decision"] for r in rows] == [
        f"specialist: entered before {clone_mixed} at U = 3",
        f"specialist: entered before {tiny_mixed} at U = 3"]
    assert [e.card for e in read_manifest(policies)] == [clone, clone_mixed, tiny, tiny_mixed]
    cards = {u: next(e.card for e in read_manifest(policies)
                     if e.serves("tiny", "paper-uniform", 1.0, u)) for u in (2, 3, 4)}
    assert cards == {2: tiny_mixed, 3: tiny, 4: tiny_mixed}
    assert manifest_problems(policies) == []

    # Adopted again, a specialist in the manifest is paired again: one no longer better
    # leaves the cells, kept as lineage while a manifest card descends from it (tiny from
    # the clone), for good otherwise.
    shift[specialists[0]] = 0.0
    rows = adopt(specialists, policies, [9000, 9001], None, **quiet)
    assert [r["decision"] for r in rows] == [
        f"specialist not better than {clone_mixed} at U = 3: withdrawn, kept as lineage",
        f"specialist: stays before {tiny_mixed} at U = 3"]
    assert [e.card for e in read_manifest(policies)] == [clone_mixed, tiny, tiny_mixed]
    assert [e.card for e in read_lineage(policies)] == [
        f"{clone}-{file_sha256(specialists[0])[:12]}"]
    assert not (policies / f"{clone}.zip").exists()
    assert manifest_problems(policies) == []
    shift[specialists[1]] = 0.0
    rows = adopt(specialists[1:], policies, [9000, 9001], None, **quiet)
    assert rows[0]["decision"] == (f"specialist not better than {tiny_mixed} at U = 3: "
                                   "withdrawn")
    assert [e.card for e in read_manifest(policies)] == [clone_mixed, tiny_mixed]
    assert not (policies / f"{tiny}.zip").exists()
    assert manifest_problems(policies) == []

    # Worse at its U: the clone stays out of the cells, and its child, not worse, enters
    # with the clone as its lineage (in lineage/, named by its hash, serving no cell).
    policies = fresh_policies()
    shift.update({specialists[0]: -0.1, specialists[1]: 0.05})
    # The child's parent is the specialist clone, which is not the mixed card's hash here.
    with zipfile.ZipFile(policies / "clone_family-paper-uniform-U2-4-k1.zip", "a") as z:
        z.writestr("note.txt", "other bytes, same weights")
    write_manifest([replace(e, sha256=file_sha256(policies / f"{e.card}.zip"))
                    for e in read_manifest(policies)], policies)
    rows = adopt(specialists, policies, [9000, 9001], None, log=lambda _: None)
    assert rows[0]["decision"] == (f"specialist not better than {clone_mixed} at U = 3: "
                                   "not entered")
    assert rows[0]["diff"] == -0.1
    clone_sha = file_sha256(specialists[0])
    lineage_name = f"clone_family-paper-uniform-U3-k1-{clone_sha[:12]}"
    assert rows[1]["decision"] == ("specialist: entered before tiny-paper-uniform-U2-4-k1 at "
                                   "U = 3; parent(s) ['clone_family-paper-uniform-U3-k1'] "
                                   "kept as lineage")
    assert [e.card for e in read_manifest(policies)] == [
        "clone_family-paper-uniform-U2-4-k1", "tiny-paper-uniform-U3-k1",
        "tiny-paper-uniform-U2-4-k1"]
    assert read_lineage(policies) == [LineageEntry(lineage_name, clone_sha)]
    assert file_sha256(policies / "lineage" / f"{lineage_name}.zip") == clone_sha
    assert not (policies / "clone_family-paper-uniform-U3-k1.zip").exists()
    assert manifest_problems(policies) == []
    # Lineage leaves with its last descendants: the specialist out of the manifest and the
    # mixed tiny card (here a copy of the specialist, so a child of the clone too) replaced
    # by one whose parent is the mixed clone: the lineage card is pruned, files and all.
    mixed = policies / "tiny-paper-uniform-U2-4-k1.zip"
    mixed_clone = policies / "clone_family-paper-uniform-U2-4-k1.zip"
    mixed_card = read_card(mixed)
    mixed_card["provenance"]["parents"] = [{"role": "base", "name": mixed_clone.stem,
                                            "sha256": file_sha256(mixed_clone)}]
    recipes_module._install(mixed, mixed_card, policies, lambda current, sha: [
        e for e in current if e.card != "tiny-paper-uniform-U3-k1"])
    assert read_lineage(policies) == []
    assert not (policies / "lineage" / f"{lineage_name}.zip").exists()
    assert manifest_problems(policies) == []
    # Without its parent in the same call the child is held, as before.
    rows = adopt(specialists[1:], policies, [9000, 9001], None, log=lambda _: None)
    assert rows[0]["decision"].startswith("held: parent")
    assert len(read_manifest(policies)) == 2


def test_the_intent_sharing_recipe_observes_intents_at_every_stage():
    stages = cell_stages("dual_exit_intents", RecipeCell("paper-uniform", 1.0, n_uavs=12))
    assert [s.name for s in stages] == ["mlp_dagger", "dual_dagger", "exit"]
    assert all(s.args["scenario_set"] == {"obs_intents": True} for s in stages[:2])
    assert all(s.args["teacher"] == "epg" for s in stages[:2])  # EPG acts in turns
    assert stages[2].args["set"]["expert"] == "epg_rollout"  # the exit base's card says intents


TINY_INTENTS_RECIPE = """\
family: tinyi
cells:
  - match: {}
    stages:
      - name: clone
        kind: imitate
        ships: clone_intents
        args: {student: mlp, teacher: epg, rounds: 1, n_envs: 1, epochs_first: 1, epochs: 1,
               epoch_samples: 0, seed: 3, monitor_seeds: 500-500,
               scenario_set: {obs_intents: true}}
      - name: improve
        kind: exit
        args: {base: "@clone", monitor_seeds: 500-500,
               set: {expert: epg_rollout, update: advantage, kl_coef: 3.0, iterations: 1,
                     teacher_fields: 1, student_fields: 1, epochs: 1, horizon: 3, top_k: 2,
                     max_improved: 1, calib_seeds: [700], seed: 4, monitor_expert: false}}
"""


def test_a_tiny_intent_sharing_recipe_runs_from_epg_to_an_expert_iteration_card(tmp_path):
    (tmp_path / "tinyi.yml").write_text(TINY_INTENTS_RECIPE)
    cell = RecipeCell("paper-uniform", 1.0, n_uavs=3, scenario={"horizon": 50, **{
        k: v for k, v in SMALL.items() if k != "n_uavs"}})
    result = run_recipe("tinyi", cell, runs_root=tmp_path / "runs", recipes_dir=tmp_path,
                        eval_seeds=[9000, 9001], log=lambda _: None)
    assert sorted(result["shipped"]) == ["clone_intents-paper-uniform-U3-k1",
                                         "tinyi-paper-uniform-U3-k1"]
    for card in result["shipped"].values():
        assert card["scenario"]["config"]["obs_intents"] is True
        assert "intent_fly" in card["obs_channels"]
        # EPG beside it on the same fields, acting for every UAV at once as it always does
        assert card["baselines"]["epg"]["seeds"] == "9000-9001"
    final = result["shipped"]["tinyi-paper-uniform-U3-k1"]
    assert final["provenance"]["parents"][0]["name"] == "clone_intents-paper-uniform-U3-k1"

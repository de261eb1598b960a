"""uavsb3 demo (``make demo``; uavsb3.experiments.demo) on a tiny budget: the short run, the
shipped policies and the baselines on both presets (the rollout row beside EPG, complete
information), the bound, the GIF, and the closing sentence from the card; ``--no-rollout``
leaves the rollout out."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from uavsb3.experiments import demo as demo_module
from uavsb3.schedulers.card import read_card
from uavsb3.schedulers.manifest import manifest_entry, read_manifest

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "policies").glob("*.json"))


def _demo():
    return demo_module


def test_command_of_a_card_is_shell_quoted():
    demo = _demo()
    card = {"command": "scripts/train.py --seed 1 --set=policy_kwargs.conv_channels=[16, 32] "
                       "--no-progress"}
    assert demo._command(card) == (".venv/bin/python scripts/train.py --seed 1 "
                                   "'--set=policy_kwargs.conv_channels=[16, 32]' --no-progress")


@pytest.mark.skipif(not SHIPPED, reason="no shipped policy in policies/")
def test_demo_on_a_tiny_budget(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the run folder goes under tmp_path/runs
    out = tmp_path / "demo"
    _demo().main(["--out", str(out), "--timesteps", "200", "--horizon", "20", "--seeds", "0-1",
                  "--gif-every", "10", "--workers", "0", "--bound-time-limit", "0.05",
                  "--policies", str(ROOT / "policies")])
    for name in ("summary.md", "summary.csv", "model.zip", "episode.gif", "episode_last.png"):
        assert (out / name).is_file(), name
    rows = list(csv.DictReader((out / "summary.csv").open()))
    by = {(r["preset"], r["method"]) for r in rows}
    every = {p.stem: read_card(p) for p in SHIPPED}
    summary = (out / "summary.md").read_text()
    # The manifest's card of each family for the demo's cell (U = 12, k = 1), on its preset;
    # a card the manifest does not name for that cell is not in the table.
    in_cell: dict[str, set[str]] = {}
    for preset in ("paper-uniform", "paper-clustered"):
        named = {e.card for e in read_manifest(ROOT / "policies") if e.preset == preset
                 and manifest_entry(e.family, preset, 1.0, 12, ROOT / "policies") == e}
        in_cell[preset] = named
        assert named
        for stem in named:
            if every[stem].get("coverage") is None:  # a card still being measured is named
                assert f"`{stem}`: its card has no coverage" in summary
            else:
                assert (preset, stem) in by
        others = {s for s, c in every.items() if s not in named
                  and c["scenario"]["preset"] == preset}
        assert not {(preset, s) for s in others} & by
    cards = {s: c for s, c in every.items() if c.get("coverage") is not None}
    for preset in ("paper-uniform", "paper-clustered"):
        for method in ("EPG (complete information)", "always-SERVE", "certified upper bound"):
            assert (preset, method) in by
    assert ("paper-uniform", "A2C-LSTM, this run") in by
    # The rollout row: right after EPG's, complete information, over the best MLP student.
    demo = demo_module
    for preset in ("paper-uniform", "paper-clustered"):
        here = [r for r in rows if r["preset"] == preset]
        names = [r["method"] for r in here]
        i = names.index("EPG (complete information)")
        assert names[i + 1] == demo.ROLLOUT_LABEL and "complete information" in names[i + 1]
        student = max((s for s, c in cards.items() if s.startswith(f"mlp_dagger-{preset}-")
                       and c["scenario"]["charge_kj"] == 1.0),
                      key=lambda s: cards[s]["coverage"]["mean"])
        assert f"`{student}`" in here[i + 1]["kind"]
        assert "complete-information planner" in here[i + 1]["kind"]
        assert 0 <= float(here[i + 1]["coverage"]) <= 1 and int(here[i + 1]["seeds"]) == 2
        assert f"a complete-information method like EPG (it reads and copies the simulator: " \
            f"a planner and teacher, not a decentralised policy), over `{student}`" in summary
    text = (out / "summary.md").read_text()
    assert "T = 20 is shorter than the preset's T = 1000" in text
    last = text.strip().splitlines()[-1]
    assert last == capsys.readouterr().out.strip().splitlines()[-1]  # stdout ends with it too
    # the best of the demo's cards (those serving its cell: a U = 24 specialist's coverage is
    # another cell's)
    best = max((s for s in in_cell["paper-uniform"] if s in cards),
               key=lambda s: cards[s]["coverage"]["mean"])
    assert last.startswith("A longer run") and f"`{best}`" in last
    card = cards[best]
    if card["uav_steps"]:
        assert f"{card['uav_steps']:,} UAV-steps" in last
    else:  # a policy without RL says what it was trained on, never "0 UAV-steps"
        assert card["warm_start"].startswith(("dagger from ", "expert iteration from "))
        assert ("trained by DAgger from" in last if card["warm_start"].startswith("dagger")
                else "trained by expert iteration from" in last)
        assert "0 UAV-steps" not in last


def test_budget_of_an_rl_card_and_of_a_clone():
    demo = _demo()
    assert demo._budget({"uav_steps": 1904640, "wall_time_s": 2144.0,
                         "warm_start": "dagger from greedy (5 rounds, 57600 trajectory chunks)"}
                        ) == "1,904,640 UAV-steps, 2,144 s"
    clone = {"uav_steps": 0, "wall_time_s": 665.6,
             "warm_start": "dagger from epg (5 rounds, 43200 trajectory chunks)"}
    assert demo._budget(clone) == ("trained by DAgger from EPG: 5 rounds, 43,200 trajectory "
                                   "chunks, 666 s")
    assert demo._origin(clone) == "warm start: dagger from epg (5 rounds, 43200 trajectory " \
        "chunks)"
    assert demo._origin({"warm_start": None}) == "from scratch"


def test_budget_of_an_expert_iteration_card():
    """An expert-iteration card (``mlp_exit-…``, ``dual_exit-…``) is described as what it is,
    never as a DAgger clone or "trained by imitation"."""
    demo = _demo()
    warm = ("expert iteration from policies/mlp_dagger-paper-clustered-U12-k1.zip: 5 iterations "
            "of the rollout planner over the current student (H 20, top 4 below 0.97), "
            "iteration 4 kept on seeds 500-507")
    card = {"uav_steps": 0, "wall_time_s": 2045.3, "warm_start": warm, "algo": "maskable_ppo"}
    assert demo._budget(card) == f"trained by {warm}, 2,045 s"
    assert "500-507" in demo._budget(card)  # seeds are no counts: no thousands separator
    assert demo._origin(card) == ("expert iteration from "
                                  "policies/mlp_dagger-paper-clustered-U12-k1.zip")
    for text in (demo._budget(card), demo._origin(card)):
        assert "DAgger" not in text and "dagger from" not in text and "imitation" not in text


@pytest.mark.skipif(not SHIPPED, reason="no shipped policy in policies/")
def test_demo_without_rollout_and_the_best_student():
    demo = _demo()
    cfg = demo._config("paper-uniform", demo.argparse.Namespace(n_uavs=4, charge_kj=1.0,
                                                                 horizon=20))
    found, _ = demo._shipped(ROOT / "policies", "paper-uniform", cfg)
    best = demo._best_student(found)
    students = [s for s in found if s["name"].startswith("mlp_dagger-paper-uniform-")]
    assert best is not None and best["name"] == max(
        students, key=lambda s: s["card"]["coverage"]["mean"])["name"]
    assert demo._best_student([s for s in found if s not in students]) is None
    assert demo._rollout_note("paper-uniform", [], None, True) == \
        "- No rollout row (`--no-rollout`)."
    assert "no shipped MLP student" in demo._rollout_note("paper-uniform", [], None, False)

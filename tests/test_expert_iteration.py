"""Expert iteration (uavsb3/training/expert_iteration.py) on a tiny scenario: the loop, its
rows, keep-best, its run folder and table, and its settings' errors."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml

from uavsb3 import ScenarioConfig
from uavsb3.cli import exit as exit_cli
from uavsb3.schedulers.epg import EPGScheduler
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.training import exit_run
from uavsb3.training.expert_iteration import (
    ExpertIterationSettings,
    expert_iteration,
    make_expert,
)
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.warm_start import collect, tell_teacher

ROOT = Path(__file__).resolve().parents[1]
TINY = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=50,
                                            grid=(6, 6), n_stations=2))
FAST = {"iterations": 2, "teacher_fields": 1, "student_fields": 1, "epochs": 1,
        "horizon": 3, "top_k": 2, "p_sure": 0.99, "calib_seeds": (700,), "seed": 4}


def test_rows_keep_the_best_student_and_the_expert_labels_with_its_target():
    policy = build_student("mlp", TINY, seed=0).policy
    seen = []
    rows = expert_iteration(policy, TINY, ExpertIterationSettings(**FAST),
                            monitor_seeds=[1, 2], log=lambda _: None,
                            on_iteration=lambda row, p: seen.append(row["iteration"]))
    assert [r["iteration"] for r in rows] == [0, 1, 2] and seen == [0, 1, 2]
    assert sum(r["kept"] for r in rows) == 1
    kept = next(r for r in rows if r["kept"])
    assert kept["student"] == max(r["student"] for r in rows)
    assert all(0 <= r["student"] <= 1 and 0 <= r["expert"] <= 1 for r in rows)
    assert rows[2]["samples"] == 2 * rows[1]["samples"]  # aggregated: two iterations' data
    assert 0 < rows[1]["rollout_share"] <= 1 and rows[1]["labels_per_s"] > 0


def test_the_expert_is_a_frozen_copy_and_its_labels_are_distributions():
    policy = build_student("mlp", TINY, seed=0).policy
    expert = make_expert(policy, TINY, ExpertIterationSettings(**FAST, max_improved=3))
    assert expert.base.policy is not policy and expert.max_improved == 3
    with th.no_grad():
        next(policy.parameters()).add_(1.0)  # the student moves on, the expert does not
    assert not th.equal(next(policy.parameters()), next(expert.base.policy.parameters()))
    data = collect(policy, expert, TINY, [11], beta=1.0, chunk=50)
    assert data.probs is not None
    assert np.allclose(data.probs.astype(np.float32).sum(-1), 1.0, atol=1e-2)
    # The label is the action the expert took; its target puts the most mass on it where a
    # rollout decided (sharpened), and the label is always allowed.
    assert np.take_along_axis(data.masks, data.labels[..., None], -1).all()


def test_a_hinted_expert_asks_epg_and_epg_follows_the_executed_actions():
    policy = build_student("mlp", TINY, seed=0).policy
    expert = make_expert(policy, TINY, ExpertIterationSettings(**FAST, hint="epg"))
    assert isinstance(expert.hint, EPGScheduler)
    collect(policy, expert, TINY, [11], beta=0.0, chunk=50)
    assert expert.stats.hinted > 0
    # On the student's fields DAgger tells the expert what was executed; the expert passes
    # it on, so EPG's next standing profile is the executed one, not the planner's choice.
    executed = np.zeros((1, TINY.n_uavs), dtype=np.int64)  # everyone RESTs
    tell_teacher(expert, executed)
    assert np.array_equal(expert.hint._standing, executed)


@pytest.mark.parametrize("field, value, match", [
    ("iterations", 0, "iterations"), ("teacher_fields", -1, "teacher_fields"),
    ("mode", "joint", "mode"), ("learning_rate", 0.0, "learning_rate"),
    ("max_improved", -2, "max_improved"), ("monitor_expert", "no", "monitor_expert"),
    ("hint", "oracle", "hint")])
def test_bad_settings_name_the_field(field, value, match):
    with pytest.raises(ValueError, match=match):
        ExpertIterationSettings(**{field: value})
    with pytest.raises(ValueError, match="needs a field"):
        ExpertIterationSettings(teacher_fields=0, student_fields=0)


@pytest.mark.parametrize("neighbours, sizes, monitor_expert",
                         [(False, None, True), (True, [2, 3], True), (False, None, False)])
def test_the_script_writes_a_run_folder_and_its_table(tmp_path, monkeypatch, neighbours,
                                                      sizes, monitor_expert):
    script = exit_cli
    monkeypatch.setattr(exit_run, "student_config", lambda cfg: TINY)
    from uavsb3.training.imitation import build_student as build

    # A base trained with an observation option is planned over and trained as it observes.
    trained = TINY.replace(obs_neighbours=neighbours)
    zip_path = tmp_path / "student.zip"
    model = build("mlp", trained, seed=0)
    model.save(zip_path)
    card = {"algo": "maskable_ppo", "scenario": {"config": trained.to_dict()}}
    monkeypatch.setattr(exit_run, "read_card", lambda path: card)
    sets = [f"{k}={list(v) if isinstance(v, tuple) else v}" for k, v in FAST.items()]
    sets += [f"n_uavs={sizes}", "max_improved=1"] if sizes else []
    sets += [] if monitor_expert else ["monitor_expert=false"]
    out = tmp_path / "run"
    assert script.main(["--base", str(zip_path), "--out", str(out), "--monitor-seeds", "1-2",
                        "--set", *sets]) == 0
    for name in ("config.yml", "warm_start.yml", "summary.yml", "model.zip", "latest.zip",
                 "iterations.csv"):
        assert (out / name).is_file(), name
    assert yaml.safe_load((out / "config.yml").read_text())["scenario"]["obs_neighbours"] \
        is neighbours
    # Shipped, the card names the sizes a mixed-U student trained on.
    from uavsb3.training.ship import ship_run

    shipped = ship_run(out, "exit", tmp_path / "policies", eval_seeds=[1, 2])
    assert shipped.get("train_n_uavs") == sizes
    warm = yaml.safe_load((out / "warm_start.yml").read_text())["description"]
    # the card says how the student learnt from its expert
    assert "; imitation of the expert's targets)" in warm and "as a hint" not in warm
    if sizes:
        assert "fields at U = 2, 3" in warm and "at U = 2, 3" in warm.split("kept")[1]
        assert "at most 1 UAVs of a field improved a slot" in warm
    assert script.main(["--table", str(tmp_path / "table"), str(out)]) == 0
    rows = list(csv.DictReader((tmp_path / "table.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]
    # An expert left unmeasured is an empty cell, never a number.
    assert all((r["expert_coverage"] != "") is monitor_expert for r in rows)
    assert all((r["expert_vs_epg"] != "") is monitor_expert for r in rows)
    md = (tmp_path / "table.md").read_text()
    assert md.count("| run | monitored at | update | iteration |") == 1
    at = f"U = {' / '.join(map(str, sizes))}" if sizes else f"U = {TINY.n_uavs}"
    # monitored on 1-2, not the table's default seeds: the rows say so
    assert md.count(f"| {at}, k = {TINY.charge_kj:g}; seeds 1-2 |") == 3
    assert (tmp_path / "table.png").stat().st_size > 0
    # --keep-rows: a run whose folder is gone keeps its rows; a run given again is replaced.
    gone = tmp_path / "table.csv"
    text = gone.read_text()
    gone.write_text(text + "".join(line.replace("run,", "gone-run,", 1) + "\n"
                                   for line in text.splitlines()[1:]))
    assert script.main(["--table", str(tmp_path / "table"), "--keep-rows", str(out)]) == 0
    rows = list(csv.DictReader((tmp_path / "table.csv").open()))
    assert [r["run"] for r in rows] == ["run"] * 3 + ["gone-run"] * 3
    assert script.main(["--table", str(tmp_path / "table"), str(out)]) == 0
    assert len(list(csv.DictReader((tmp_path / "table.csv").open()))) == 3


def test_a_fixed_expert_base_is_learned_by_dagger_rounds():
    student = build_student("mlp", TINY, seed=0).policy
    fixed = build_student("mlp", TINY, seed=1).policy
    before = [p.clone() for p in fixed.parameters()]
    rows = expert_iteration(student, TINY, ExpertIterationSettings(**FAST),
                            monitor_seeds=[1], log=lambda _: None, expert_base=fixed)
    assert len({r["expert"] for r in rows}) == 1  # one expert, measured once
    assert all(th.equal(a, b) for a, b in zip(before, fixed.parameters()))


def test_mixed_u_labels_fields_of_every_size_with_its_own_expert(monkeypatch):
    import uavsb3.training.expert_iteration as ei

    calls = []
    label = ei._label

    def spy(policy, expert, config, seeds, beta, rng_seed):
        calls.append((config.n_uavs, tuple(seeds), beta, id(expert)))
        return label(policy, expert, config, seeds, beta, rng_seed)

    monkeypatch.setattr(ei, "_label", spy)
    student = build_student("mlp", TINY, seed=0).policy
    rows = expert_iteration(student, TINY, ExpertIterationSettings(
        **{**FAST, "iterations": 1, "n_uavs": (2, 3)}), monitor_seeds=[1], log=lambda _: None)
    assert [(u, b) for u, _, b, _ in calls] == [(2, 1.0), (2, 0.0), (3, 1.0), (3, 0.0)]
    assert len({s for _, seeds, _, _ in calls for s in seeds}) == 4  # four distinct fields
    assert len({e for *_, e in calls}) == 2  # one expert a size
    assert rows[1]["samples"] == 2 * 50 * 2 + 2 * 50 * 3  # every UAV-slot of the four fields


def test_the_warm_start_names_the_update_and_its_trust_region():
    text = exit_run.update_text
    assert text(ExpertIterationSettings()) == "imitation of the expert's targets"
    assert (text(ExpertIterationSettings(update="advantage", kl_coef=1.0))
            == "the actor update on the rollout advantages, KL 1")
    assert (text(ExpertIterationSettings(update="advantage", kl_coef=0.0))
            == "the actor update on the rollout advantages")


def test_monitored_at_names_seeds_other_than_the_default():
    script = exit_cli
    record = {"scenario": {"n_uavs": 12, "charge_kj": 1.0}}
    assert script._monitored_at(record, {}) == "U = 12, k = 1"  # runs before the field
    record["monitor_seeds"] = list(range(500, 508))
    assert script._monitored_at(record, {}) == "U = 12, k = 1"
    record["monitor_seeds"] = list(range(500, 516))
    assert script._monitored_at(record, {}) == "U = 12, k = 1; seeds 500-515"
    record["monitor_seeds"] = [3, 7]
    assert script._monitored_at(record, {}) == "U = 12, k = 1; seeds 3, 7"


@pytest.mark.parametrize("sizes, match", [((0, 4), "n_uavs"), ((4, 4), "distinct"),
                                          ("12", "n_uavs"),
                                          (tuple(range(1, 27)), "at most 25 sizes")])
def test_bad_sizes_name_the_field(sizes, match):
    with pytest.raises(ValueError, match=match):
        ExpertIterationSettings(n_uavs=sizes)


EPG_EXPERT = {"iterations": 1, "teacher_fields": 1, "student_fields": 1, "epochs": 1,
              "horizon": 3, "top_k": 3, "max_improved": 2, "calib_seeds": (700,), "seed": 4,
              "expert": "epg_rollout", "update": "advantage", "kl_coef": 1.0}


def test_the_rollout_over_epg_is_a_fixed_expert_whose_advantages_train_the_student():
    student = build_student("mlp", TINY, seed=0).policy
    before = [p.clone() for p in student.parameters()]
    expert = make_expert(student, TINY, ExpertIterationSettings(**EPG_EXPERT))
    assert isinstance(expert, EPGRolloutScheduler) and expert.max_improved == 2
    data = collect(student, expert, TINY, [11], beta=1.0, chunk=50)
    assert data.probs is None and data.advantages is not None  # labels, and advantages
    assert (~np.isnan(data.advantages)).any()
    rows = expert_iteration(student, TINY, ExpertIterationSettings(**EPG_EXPERT),
                            monitor_seeds=[1], log=lambda _: None)
    assert [r["iteration"] for r in rows] == [0, 1]
    assert rows[1]["expert"] == rows[0]["expert"]  # one expert, measured once
    assert 0 < rows[1]["rollout_share"] < 1
    assert rows[1]["loss"] is not None
    # The update moved the student (the end keeps the best one, maybe iteration 0's).
    moved = []
    expert_iteration(build_student("mlp", TINY, seed=0).policy, TINY,
                     ExpertIterationSettings(**EPG_EXPERT), monitor_seeds=[1],
                     log=lambda _: None,
                     on_iteration=lambda row, p: moved.append(
                         [q.detach().clone() for q in p.parameters()]))
    assert all(th.equal(a, b) for a, b in zip(before, moved[0]))
    assert not all(th.equal(a, b) for a, b in zip(before, moved[1]))


@pytest.mark.parametrize(("field", "value"), [("p_sure", 0.9), ("hint", "epg"),
                                              ("n_rollouts", 2), ("sharpen", 0.2)])
def test_the_rollout_over_epg_refuses_the_student_planners_settings(field, value):
    with pytest.raises(ValueError, match=field):
        ExpertIterationSettings(expert="epg_rollout", **{field: value})
    with pytest.raises(ValueError, match="expert"):
        ExpertIterationSettings(expert="mcts")


def test_the_rollout_over_epg_takes_no_expert_base():
    student = build_student("mlp", TINY, seed=0).policy
    with pytest.raises(ValueError, match="expert_base"):
        expert_iteration(student, TINY, ExpertIterationSettings(**EPG_EXPERT),
                         monitor_seeds=[1], log=lambda _: None, expert_base=student)

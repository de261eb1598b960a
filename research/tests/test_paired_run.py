"""research/probes/paired_run.py: a run folder's student is measured as its card would be,
at the run's swarm size or at the one ``--n-uavs`` names."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from probe import ROOT, load_probe

from uavsb3 import evaluate, load_policy

CARD = ROOT / "policies" / "mlp_dagger-paper-uniform-U4-40-k1"


@pytest.fixture()
def run_folder(tmp_path: Path) -> Path:
    """A run folder as expert_iteration.py leaves it, holding a shipped card's model."""
    card = json.loads(CARD.with_suffix(".json").read_text())
    run = tmp_path / "run"
    run.mkdir()
    shutil.copyfile(CARD.with_suffix(".zip"), run / "model.zip")
    (run / "config.yml").write_text(yaml.safe_dump({
        "algo": card["algo"], "preset": card["scenario"]["preset"],
        "command": ["scripts/expert_iteration.py"], "scenario": card["scenario"]["config"]}))
    return run


@pytest.mark.parametrize("n_uavs", [None, 4])
def test_the_students_scenario_is_the_runs_at_the_size_asked(run_folder, tmp_path, n_uavs):
    paired_run = load_probe("paired_run")
    student, config = paired_run.run_student(run_folder, "model.zip", tmp_path, n_uavs)
    record = yaml.safe_load((run_folder / "config.yml").read_text())
    assert config.n_uavs == (record["scenario"]["n_uavs"] if n_uavs is None else n_uavs)
    # The student is the card's policy, sampled as the card says, at that size.
    config = config.replace(horizon=30)
    card = load_policy(CARD.with_suffix(".zip"), config)
    ours = evaluate(student, config, [3, 4]).values("coverage_ratio")
    assert np.array_equal(ours, evaluate(card, config, [3, 4]).values("coverage_ratio"))

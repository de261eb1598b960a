"""uavsb3 curve checkpoint (uavsb3.experiments.checkpoint_curve): a run's kept checkpoints,
and what it refuses."""

from __future__ import annotations

import pytest

from uavsb3.experiments import checkpoint_curve as script


def test_checkpoints_are_listed_oldest_first_and_other_files_ignored(tmp_path):
    folder = tmp_path / "checkpoints"
    folder.mkdir()
    for name in ("model_2000_steps.zip", "model_500_steps.zip", "model_x_steps.zip",
                 "replay_buffer_500_steps.pkl", "model_10000_steps.zip.tmp"):
        (folder / name).write_bytes(b"")
    assert [n for n, _ in script.checkpoints(tmp_path)] == [500, 2000]


def test_a_folder_without_config_or_checkpoints_is_refused_by_name(tmp_path):
    with pytest.raises(SystemExit):
        script.main(["--run", str(tmp_path), "--out", str(tmp_path / "c")])
    (tmp_path / "config.yml").write_text("algo: a2c_lstm\n")
    with pytest.raises(SystemExit):
        script.main(["--run", str(tmp_path), "--out", str(tmp_path / "c")])

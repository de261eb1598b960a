"""research/probes/soup.py: the weight average of students, written as a run folder."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import pytest
import torch as th
import yaml
from probe import ROOT, load_probe

from uavsb3.algorithms.registry import algo_class

CARD = ROOT / "policies" / "mlp_dagger-paper-uniform-U12-k1"


@pytest.fixture(scope="module")
def soup():
    return load_probe("soup")


def _weights(zip_path: Path) -> dict[str, th.Tensor]:
    with zipfile.ZipFile(zip_path) as z:
        return th.load(io.BytesIO(z.read("policy.pth")), weights_only=True)


def test_mean_state_is_the_weighted_mean_and_keeps_shared_tensors_shared(soup):
    shared = th.tensor([1.0, 2.0])
    a = {"x": shared, "y": shared, "n": th.tensor(3)}
    b = {"x": th.tensor([4.0, 8.0]), "y": th.tensor([4.0, 8.0]), "n": th.tensor(9)}
    out = soup.mean_state([a, b], [3.0, 1.0])
    assert th.allclose(out["x"], th.tensor([1.75, 3.5]))
    assert out["y"] is out["x"]  # one tensor, as in member 0
    assert int(out["n"]) == 3  # a counter is member 0's, not averaged


def test_relative_distance_is_the_norm_of_the_move_over_the_start(soup):
    a = {"x": th.tensor([3.0, 4.0]), "n": th.tensor(7)}
    b = {"x": th.tensor([3.0, 4.5]), "n": th.tensor(1)}  # counters do not count
    assert soup.relative_distance(a, b) == pytest.approx(0.1)


def test_mean_state_names_the_tensor_that_differs(soup):
    a = {"x": th.zeros(2)}
    with pytest.raises(ValueError, match="'x' of member 1"):
        soup.mean_state([a, {"x": th.zeros(3)}], [1.0, 1.0])
    with pytest.raises(ValueError, match="member 1 has other tensors"):
        soup.mean_state([a, {"z": th.zeros(2)}], [1.0, 1.0])


@pytest.fixture()
def run_folder(tmp_path: Path) -> Path:
    card = json.loads(CARD.with_suffix(".json").read_text())
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yml").write_text(yaml.safe_dump({
        "algo": card["algo"], "preset": card["scenario"]["preset"],
        "command": ["scripts/imitate.py"], "scenario": card["scenario"]["config"]}))
    return run


def test_a_soup_of_one_policy_with_itself_is_that_policy_and_a_run_folder(soup, run_folder,
                                                                           tmp_path: Path):
    out = tmp_path / "soup"
    zip_path = CARD.with_suffix(".zip")
    assert soup.main(["--members", str(zip_path), str(zip_path), "--weights", "1", "3",
                      "--run", str(run_folder), "--out", str(out)]) == 0
    card, mixed = _weights(zip_path), _weights(out / "model.zip")
    assert list(card) == list(mixed)
    assert all(th.allclose(card[k], mixed[k]) for k in card)
    algo_class("maskable_ppo").load(out / "model.zip", device="cpu")  # SB3 still reads it
    record = yaml.safe_load((out / "config.yml").read_text())
    assert record["command"][0] == "research/probes/soup.py"
    assert record["soup_weights"] == [1.0, 3.0] and record["algo"] == "maskable_ppo"
    assert record["soup_distance_from_first"] == [0.0, 0.0]
    assert "weight average of 2 students" in (out / "warm_start.yml").read_text()
    assert yaml.safe_load((out / "summary.yml").read_text())["wall_s"] == 0.0


@pytest.mark.parametrize(("extra", "message"), [
    ([], "at least two zips"),
    (["--weights", "1"], "weights: expected 2"),
])
def test_bad_input_is_refused_by_name(soup, run_folder, tmp_path: Path, capsys, extra,
                                     message):
    members = [str(CARD.with_suffix(".zip"))] * (1 if not extra else 2)
    rc = soup.main(["--members", *members, *extra, "--run", str(run_folder),
                    "--out", str(tmp_path / "soup")])
    assert rc == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "soup").exists()


def test_members_of_other_networks_leave_nothing_on_disk(soup, run_folder, tmp_path: Path,
                                                         capsys):
    dual = ROOT / "policies" / "dual_exit-paper-uniform-U12-k1.zip"
    out = tmp_path / "soup"
    rc = soup.main(["--members", str(dual), str(CARD.with_suffix(".zip")),
                    "--run", str(run_folder), "--out", str(out)])
    assert rc == 2
    assert "members:" in capsys.readouterr().err
    assert not out.exists()

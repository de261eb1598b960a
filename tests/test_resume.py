"""Interrupted training resumes (issue 9, item 1): checkpoints hold the model, the replay, the
RNG and env states and the step count; a killed run resumed from its newest complete
checkpoint ends with the same parameters as an uninterrupted run with the same seed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch as th
import yaml

from uavsb3 import ScenarioConfig
from uavsb3.algorithms.registry import algo_class
from uavsb3.training.resume import (
    ResumableCheckpointCallback,
    _valid,
    latest_checkpoint,
    resume_run,
)
from uavsb3.training.run import train

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ScenarioConfig.preset("paper-uniform", n_uavs=3, charge_kj=2.0, horizon=40)
SETS = {
    "a2c_lstm": {"learning_starts": 0, "buffer_size": 6, "policy_kwargs.lstm_hidden_size": 8},
    "drqn": {"learning_starts": 30, "buffer_size": 600, "gradient_steps": 1,
             "policy_kwargs.lstm_hidden_size": 8},
    "recurrent_ppo": {"n_steps": 10, "batch_size": 15, "n_epochs": 1,
                      "policy_kwargs.lstm_hidden_size": 8},
}
STEPS, FREQ = 240, 60


class Killed(Exception):
    pass


def kill_at(monkeypatch, steps: int) -> None:
    """Make training die (raise :class:`Killed`) once ``steps`` timesteps have passed."""
    original = ResumableCheckpointCallback._on_step

    def dying(self):
        if self.model.num_timesteps >= steps:
            raise Killed(f"killed at {self.model.num_timesteps}")
        return original(self)

    monkeypatch.setattr(ResumableCheckpointCallback, "_on_step", dying)


def run(algo: str, folder: Path, kill_after: int | None = None, monkeypatch=None) -> Path:
    if kill_after is not None:
        kill_at(monkeypatch, kill_after)
    return train(algo, CONFIG, STEPS, seed=3, n_envs=1, run_dir=folder, checkpoint_freq=FREQ,
                 sets=dict(SETS[algo]))


def params(algo: str, path: Path) -> dict[str, th.Tensor]:
    model = algo_class(algo).load(path)
    assert model.num_timesteps == STEPS
    return model.policy.state_dict()


def assert_same(a: dict[str, th.Tensor], b: dict[str, th.Tensor]) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert th.equal(a[k], b[k]), k


@pytest.fixture(scope="module")
def a2c_whole(tmp_path_factory) -> Path:
    """The uninterrupted A2CLSTM run, trained once for the module and only read by its tests."""
    return run("a2c_lstm", tmp_path_factory.mktemp("a2c") / "whole")


@pytest.mark.parametrize("algo", ["a2c_lstm", "drqn", "recurrent_ppo"])
def test_killed_run_resumes_to_the_uninterrupted_parameters(algo, tmp_path, monkeypatch,
                                                            request):
    whole = (request.getfixturevalue("a2c_whole") if algo == "a2c_lstm"
             else run(algo, tmp_path / "whole"))
    with pytest.raises(Killed):
        run(algo, tmp_path / "killed", kill_after=150, monkeypatch=monkeypatch)
    monkeypatch.undo()
    killed = tmp_path / "killed"
    assert not (killed / "model.zip").exists()
    manifest, _ = latest_checkpoint(killed / "checkpoints")
    assert FREQ <= manifest["num_timesteps"] < 150
    assert set(manifest["files"]) >= {"model", "resume"}
    assert resume_run(killed) == killed
    assert_same(params(algo, whole / "model.zip"), params(algo, killed / "model.zip"))
    # Every checkpoint the two runs share is the same; none is left half-written.
    assert not list(killed.rglob("*.tmp")) and not list(killed.rglob(".*"))
    for path in (killed / "checkpoints").glob("model_*_steps.zip"):
        assert_same(algo_class(algo).load(path).policy.state_dict(),
                    algo_class(algo).load(whole / "checkpoints" / path.name).policy.state_dict())
    assert "resumed_from" in (killed / "summary.yml").read_text()


def test_a_corrupt_newest_checkpoint_is_skipped(tmp_path, monkeypatch, a2c_whole):
    whole = a2c_whole
    with pytest.raises(Killed):
        run("a2c_lstm", tmp_path / "killed", kill_after=200, monkeypatch=monkeypatch)
    monkeypatch.undo()
    folder = tmp_path / "killed" / "checkpoints"
    newest, path = latest_checkpoint(folder)
    replay = folder / newest["files"]["replay_buffer"]["name"]
    replay.write_bytes(replay.read_bytes()[:100])  # a disk error / truncated copy
    older, _ = latest_checkpoint(folder)
    assert older["num_timesteps"] < newest["num_timesteps"]
    # A checkpoint killed before its manifest was written is incomplete, also skipped.
    (folder / "model_999_steps.zip").write_bytes(b"partial")
    assert latest_checkpoint(folder)[0] == older
    resume_run(tmp_path / "killed")
    assert_same(params("a2c_lstm", whole / "model.zip"),
                params("a2c_lstm", tmp_path / "killed" / "model.zip"))


def test_old_checkpoints_keep_only_their_model(a2c_whole):
    folder = a2c_whole / "checkpoints"
    manifests = sorted(folder.glob("checkpoint_*_steps.json"))
    assert len(manifests) == 2  # keep_last
    # Rounds of A2CLSTM's train_freq 10 VecEnv steps x 3 UAVs = 30 timesteps: checkpoints at
    # the round starts 60, 120, 180 and at the end.
    assert sorted(p.name for p in folder.glob("model_*_steps.zip")) == [
        "model_120_steps.zip", "model_180_steps.zip", "model_240_steps.zip", "model_60_steps.zip"]
    assert len(list(folder.glob("resume_*_steps.pkl"))) == 2
    assert sorted(json.loads(m.read_text())["num_timesteps"] for m in manifests) == [180, 240]


def test_resume_refusals(tmp_path):
    with pytest.raises(ValueError, match="not a run folder"):
        resume_run(tmp_path)
    (tmp_path / "config.yml").write_text("algo: a2c_lstm\ntimesteps: 10\n")
    with pytest.raises(ValueError, match="no complete checkpoint"):
        resume_run(tmp_path)


def test_finished_run_is_left_alone(a2c_whole):
    folder = a2c_whole
    before = {p: p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}
    resume_run(folder)
    assert {p: p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()} == before


TRAIN = [sys.executable, str(ROOT / "scripts" / "train.py"), "--algo", "a2c_lstm",
         "--n-uavs", "3", "--charge-kj", "2", "--n-envs", "1", "--no-progress", "--seed", "3",
         "--set", "scenario.horizon=40", "--set", "learning_starts=0", "--set", "buffer_size=6",
         "--set", "policy_kwargs.lstm_hidden_size=8", "--eval-freq", "0"]


@pytest.mark.slow
def test_sigkill_then_resume_subprocess(tmp_path):
    """A real ``scripts/train.py`` SIGKILLed after its second checkpoint, then
    ``--resume``d: it reaches the requested step count, its checkpoints load, and it ends
    with the parameters of an uninterrupted run."""
    steps = ["--timesteps", "3000", "--checkpoint-freq", "300"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    subprocess.run([*TRAIN, *steps, "--run-dir", str(tmp_path / "whole")], check=True,
                   env=env, cwd=tmp_path, capture_output=True, timeout=1200)
    killed = tmp_path / "killed"
    proc = subprocess.Popen([*TRAIN, *steps, "--run-dir", str(killed)], env=env, cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 1200
        while time.time() < deadline and proc.poll() is None:
            if len(list((killed / "checkpoints").glob("checkpoint_*_steps.json"))) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run finished before it could be killed"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not (killed / "model.zip").exists()
    (killed / "checkpoints" / ".model_9_steps.zip.abc.tmp").write_bytes(b"half")  # a kill's
    out = subprocess.run([*TRAIN[:2], "--resume", str(killed), "--no-progress"], env=env,
                         cwd=tmp_path, capture_output=True, text=True, timeout=1200)
    assert out.returncode == 0, out.stderr
    from uavsb3 import A2CLSTM

    resumed = A2CLSTM.load(killed / "model.zip")
    assert resumed.num_timesteps == 3000
    for m in (killed / "checkpoints").glob("checkpoint_*_steps.json"):
        assert _valid(m) is not None, f"{m.name}: a file does not match its hash"
        n = json.loads(m.read_text())["num_timesteps"]
        assert A2CLSTM.load(killed / "checkpoints" / f"model_{n}_steps.zip").num_timesteps == n
    assert_same(A2CLSTM.load(tmp_path / "whole" / "model.zip").policy.state_dict(),
                resumed.policy.state_dict())
    assert not list(killed.rglob(".*.tmp*"))  # the kill's temporary files are gone


def test_warm_started_run_resumes_after_its_critic_warmup(tmp_path, monkeypatch):
    """DAgger + 60 UAV-steps of critic warm-up, then 120 of RL (counted on from 60): killed
    in the RL phase, resumed to 180, it ends with the uninterrupted parameters."""
    hp = {"policy": "DualEnergyCnnLstmPolicy", "learning_starts": 0, "buffer_size": 6,
          "policy_kwargs": {"lstm_hidden_size": 8},
          "warm_start": {"rounds": 1, "n_envs": 1, "chunk": 10, "burn_in": 2,
                         "batch_chunks": 2, "epochs_first": 1, "epochs": 1}}
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, grid=(5, 5), horizon=20)

    def go(folder: Path) -> Path:
        return train("a2c_lstm", cfg, 120, seed=1, n_envs=1, hyperparams=hp, run_dir=folder,
                     warm_start="greedy", critic_warmup=60, checkpoint_freq=FREQ)

    whole = go(tmp_path / "whole")
    kill_at(monkeypatch, 150)
    with pytest.raises(Killed):
        go(tmp_path / "killed")
    monkeypatch.undo()
    assert latest_checkpoint(tmp_path / "killed" / "checkpoints")[0]["num_timesteps"] == 120
    resume_run(tmp_path / "killed")
    a, b = (algo_class("a2c_lstm").load(r / "model.zip") for r in (whole, tmp_path / "killed"))
    assert a.num_timesteps == b.num_timesteps == 180
    assert_same(a.policy.state_dict(), b.policy.state_dict())


def test_resumed_run_evaluates_again_and_keeps_its_best(tmp_path, monkeypatch, a2c_whole):
    """A run trained with ``eval_freq`` records it in config.yml; resumed, it evaluates on
    (every FREQ from the checkpoint, and at the end), ``best_model.zip`` is replaced only by
    a better model, and the evaluations leave the parameters those of an unbroken run."""
    from uavsb3.training.callbacks import BaselineEvalCallback

    seen: list[tuple[int, float]] = []
    original = BaselineEvalCallback._evaluate

    def recording(self):
        original(self)
        seen.append((self.evaluations[-1]["timestep"], self.evaluations[-1]["coverage_ratio"]))

    monkeypatch.setattr(BaselineEvalCallback, "_evaluate", recording)
    living = ResumableCheckpointCallback._on_step
    kill_at(monkeypatch, 150)
    killed = tmp_path / "killed"
    with pytest.raises(Killed):
        train("a2c_lstm", CONFIG, STEPS, seed=3, n_envs=1, run_dir=killed, checkpoint_freq=FREQ,
              sets=dict(SETS["a2c_lstm"]), eval_freq=FREQ, eval_seeds=[11])
    monkeypatch.setattr(ResumableCheckpointCallback, "_on_step", living)
    record = yaml.safe_load((killed / "config.yml").read_text())
    assert record["eval"] == {"eval_freq": FREQ, "seeds": [11], "policies_dir": "policies"}
    before = list(seen)
    assert [t for t, _ in before] == [60, 120]
    resume_run(killed)
    after = [t for t, _ in seen[len(before):]]
    assert after == [180, 240]  # from the checkpoint at 120: every FREQ, then the end
    best = json.loads((killed / "best_model_eval.json").read_text())
    assert best["coverage_ratio"] == max(c for _, c in seen)
    assert_same(params("a2c_lstm", a2c_whole / "model.zip"),
                params("a2c_lstm", killed / "model.zip"))

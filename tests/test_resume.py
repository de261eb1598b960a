"""Interrupted training resumes: checkpoints hold the model, the replay, the RNG and env states
and the step count; a killed run resumed from its newest complete checkpoint ends with the
same parameters as an uninterrupted run with the same seed. The replays pickle as their
filled part, compressed (a checkpoint's size follows what the run stored, not the capacity),
a failed checkpoint leaves the last good one, and one this uavsb3 cannot read says so."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces

from uavsb3 import ScenarioConfig
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.algorithms.registry import algo_class
from uavsb3.core.io import atomic_write, file_sha256
from uavsb3.experiments.resume_size import legacy_layout
from uavsb3.training import resume as resume_module
from uavsb3.training.resume import (
    RESUME_VERSION,
    ResumableCheckpointCallback,
    _valid,
    checkpoint_files,
    latest_checkpoint,
    restore_checkpoint,
    resume_run,
    save_checkpoint,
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


# ---------------------------------------------------------------------- resume state size
DQFD_HP = {"policy": "DualEnergyCnnLstmPolicy", "learning_starts": 30, "buffer_size": 600,
           "gradient_steps": 1, "demo_fraction": 0.5, "policy_kwargs": {"lstm_hidden_size": 8},
           "warm_start": {"n_envs": 1, "pretrain_steps": 2, "eval_every": 2,
                          "eval_seeds": [500]}}


def dqfd_run(folder: Path, kill_after: int | None = None, monkeypatch=None) -> Path:
    """DRQN from EPG demonstrations whose learn() mixes them into every batch: the
    demonstration replay travels in the resume pickle, the replay in its own."""
    if kill_after is not None:
        kill_at(monkeypatch, kill_after)
    return train("drqn", CONFIG, STEPS, seed=3, n_envs=1, hyperparams=DQFD_HP,
                 run_dir=folder, checkpoint_freq=FREQ, warm_start="epg")


def small_buffer(capacity: int, labels: bool = True) -> TrajectoryReplayBuffer:
    return TrajectoryReplayBuffer(capacity, 8, spaces.Box(0, 1, (4, 9, 9), np.float32),
                                  spaces.Discrete(11), [(1, 4), (1, 4)], n_envs=2,
                                  n_action_masks=11, store_labels=labels, prefault=False)


def fill(buf: TrajectoryReplayBuffer, steps: int, seed: int) -> None:
    """``steps`` steps of random (incompressible) data, some episodes ending early."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        buf.add(rng.random((2, 4, 9, 9), dtype=np.float32),
                rng.random((2, 4, 9, 9), dtype=np.float32), rng.integers(0, 11, 2),
                rng.random(2), rng.random(2) < 0.05, rng.random(2) < 0.15,
                [rng.random((1, 2, 4)), rng.random((1, 2, 4))], rng.random((2, 11)) < 0.7,
                rng.random((2, 11)) < 0.7,
                labels=None if buf.labels is None else rng.integers(0, 11, 2))


def assert_same_buffer(a: TrajectoryReplayBuffer, b: TrajectoryReplayBuffer) -> None:
    """Same bookkeeping and the same values wherever a slot is filled (nothing else is read)."""
    for name in ("lengths", "env_slot", "in_use"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a._next, a.n_closed, a.n_trajectories) == (b._next, b.n_closed, b.n_trajectories)
    obs_rows, step_rows = a._filled()
    for name, rows in (("observations", obs_rows), ("action_masks", obs_rows),
                       ("actions", step_rows), ("rewards", step_rows),
                       ("terminated", step_rows), ("labels", step_rows)):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype, name
        assert np.array_equal(x[rows], y[rows]), name
    for x, y in zip(a.states, b.states, strict=True):
        assert x.shape == y.shape and np.array_equal(x[step_rows], y[step_rows])


def test_a_pickled_replay_is_its_filled_part_whatever_the_capacity():
    """The pickle of a replay grows with the transitions it holds, not with its capacity."""
    sizes = {}
    for capacity in (60, 3000):
        for steps in (0, 20, 40):
            buf = small_buffer(capacity)
            fill(buf, steps, seed=1)
            assert buf.n_closed + 2 <= capacity  # every trajectory still held
            sizes[capacity, steps] = len(pickle.dumps(buf))
    with legacy_layout():
        full = len(pickle.dumps(buf))
    # 50 x the capacity: the same size within a kilobyte.
    for steps in (0, 20, 40):
        assert abs(sizes[3000, steps] - sizes[60, steps]) < 1000, steps
    # Twice the transitions (random data): twice the bytes over the empty replay's.
    for capacity in (60, 3000):
        grown = (sizes[capacity, 40] - sizes[capacity, 0]) / (sizes[capacity, 20]
                                                              - sizes[capacity, 0])
        assert 1.8 < grown < 2.2, (capacity, grown)
    assert sizes[3000, 40] < full / 50  # the layout before 2026-12-24: every array in full


def test_an_unpickled_replay_continues_exactly():
    """Pickled mid-episode and unpickled, a replay holds the same values, takes the same
    writes and gives the same segments as the one that was never pickled."""
    buf = small_buffer(6)
    fill(buf, 23, seed=2)  # slots reused: cleared slots still hold old data past their length
    copy = pickle.loads(pickle.dumps(buf))
    assert_same_buffer(buf, copy)
    fill(buf, 9, seed=3)
    fill(copy, 9, seed=3)
    assert_same_buffer(buf, copy)
    a, b = (x.sample(16, 4, np.random.default_rng(0)) for x in (buf, copy))
    for name in a._fields:
        x, y = getattr(a, name), getattr(b, name)
        assert all(np.array_equal(u, v) for u, v in zip(x, y, strict=True)) if isinstance(
            x, tuple) else np.array_equal(x, y), name
    no_labels = small_buffer(6, labels=False)
    fill(no_labels, 5, seed=4)
    assert pickle.loads(pickle.dumps(no_labels)).labels is None


def test_a_replay_pickled_in_the_old_layout_still_loads():
    buf = small_buffer(6)
    fill(buf, 11, seed=5)
    with legacy_layout():
        old = pickle.dumps(buf)
    assert_same_buffer(buf, pickle.loads(old))
    assert len(pickle.dumps(buf)) < len(old)


def checkpoint_bytes(manifest_path: Path) -> dict[str, int]:
    manifest = json.loads(manifest_path.read_text())
    return {k: (manifest_path.parent / v["name"]).stat().st_size
            for k, v in manifest["files"].items()}


def test_a_dqfd_run_resumes_exactly_from_small_pickles(tmp_path, monkeypatch):
    """DRQN with its demonstration replay, killed in learn() and resumed: the parameters of
    the unbroken run; its pickles are a small part of what the full arrays took, and a
    checkpoint rewritten in the layout before 2026-12-24 (version 1) resumes the same."""
    whole = dqfd_run(tmp_path / "whole")
    with pytest.raises(Killed):
        dqfd_run(tmp_path / "killed", kill_after=150, monkeypatch=monkeypatch)
    monkeypatch.undo()
    killed = tmp_path / "killed"
    manifest, path = latest_checkpoint(killed / "checkpoints")
    assert manifest["version"] == RESUME_VERSION == 2
    # The old layout of the same checkpoint, beside it in a copy of the killed run.
    old_run = tmp_path / "old"
    shutil.copytree(killed, old_run)
    model = restore_checkpoint(algo_class("drqn"), manifest, path)
    assert model.demo_buffer is not None and model.demo_buffer.n_transitions == 120
    for p in (old_run / "checkpoints").iterdir():
        p.unlink()
    with legacy_layout():
        old_manifest = save_checkpoint(model, old_run / "checkpoints")
    new, old = checkpoint_bytes(path), checkpoint_bytes(old_manifest)
    assert json.loads(old_manifest.read_text())["version"] == 1
    assert not (old_manifest.parent / "resume_120_steps.pkl").read_bytes().startswith(
        resume_module._COMPRESSED)
    # This scenario's env (in the resume pickle) outweighs its 120 demonstration transitions.
    assert new["replay_buffer"] < old["replay_buffer"] / 10
    assert new["resume"] < old["resume"] / 3
    for run_dir in (killed, old_run):
        resume_run(run_dir)
        assert_same(params("drqn", whole / "model.zip"), params("drqn", run_dir / "model.zip"))


def test_a_failed_checkpoint_leaves_the_last_good_one(tmp_path, monkeypatch):
    """The disk fills while the second checkpoint's resume pickle is written: the run fails,
    nothing of that checkpoint stays, the first is intact and resumes to the unbroken run."""
    whole = run("drqn", tmp_path / "whole")
    writes = []
    original = resume_module.atomic_write_bytes

    def full_disk(path, data):
        writes.append(path)
        if len(writes) == 2:
            with atomic_write(path, "wb") as fh:  # part of it, then the error
                fh.write(data[:100])
                raise OSError(28, "No space left on device")
        return original(path, data)

    monkeypatch.setattr(resume_module, "atomic_write_bytes", full_disk)
    with pytest.raises(OSError, match="No space left"):
        run("drqn", tmp_path / "failed")
    monkeypatch.undo()
    folder = tmp_path / "failed" / "checkpoints"
    manifest, _ = latest_checkpoint(folder)
    assert manifest["num_timesteps"] == FREQ
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        p.name for p in checkpoint_files(folder, FREQ).values())
    resume_run(tmp_path / "failed")
    assert_same(params("drqn", whole / "model.zip"), params("drqn", tmp_path / "failed" /
                                                            "model.zip"))


def test_an_unreadable_resume_pickle_names_the_file_and_what_to_do(tmp_path, monkeypatch):
    with pytest.raises(Killed):
        run("drqn", tmp_path / "r", kill_after=150, monkeypatch=monkeypatch)
    monkeypatch.undo()
    manifest, path = latest_checkpoint(tmp_path / "r" / "checkpoints")
    resume = path.parent / manifest["files"]["resume"]["name"]
    for data, match in ((cloudpickle.dumps({"version": 7}), "has version 7.*train the run"),
                        (b"\x80\x05not a pickle", "cannot read .*train the run again")):
        resume.write_bytes(data)  # whole (its hash in the manifest), but not ours
        manifest["files"]["resume"]["sha256"] = file_sha256(resume)
        path.write_text(json.dumps(manifest))
        with pytest.raises(ValueError, match=match) as err:
            resume_run(tmp_path / "r")
        assert resume.name in str(err.value)

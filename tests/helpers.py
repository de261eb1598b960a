"""Small builders for hand-made scenarios."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from uavsb3 import RewardConfig, ScenarioConfig
from uavsb3.core import UAVSim


def demand_map(grid, cells: dict[tuple[int, int], int]) -> np.ndarray:
    d = np.zeros(grid, dtype=np.int64)
    for (r, c), v in cells.items():
        d[r, c] = v
    return d


def hand_sim(positions, demand=None, stations=((0, 0, 2),), grid=(7, 7), battery=1.0,
             horizon=10, **kw) -> UAVSim:
    """A one-env sim with the given UAV cells, demand dict and stations, reset with seed 0."""
    cfg = ScenarioConfig(grid=grid, n_uavs=len(positions), demand=demand_map(grid, demand or {}),
                         stations=list(stations), initial_positions=list(positions),
                         initial_battery=battery, horizon=horizon, **kw)
    sim = UAVSim(cfg, n_envs=1)
    sim.reset(seeds=[0])
    return sim


SILENT = RewardConfig(fly=0.0, off_grid=0.0, no_energy=0.0, charge=0.0, charge_fail=0.0)


def assert_same_rollout(model, loaded, venv, steps: int = 5):
    """Step ``venv`` with ``model``'s greedy actions and assert that ``loaded`` gives the same
    actions and recurrent states for the same observations; return the final state."""
    obs = venv.reset()
    state, start = None, np.ones(venv.num_envs, dtype=bool)
    for _ in range(steps):
        a1, s1 = model.predict(obs, state=state, episode_start=start, deterministic=True)
        a2, s2 = loaded.predict(obs, state=state, episode_start=start, deterministic=True)
        assert np.array_equal(a1, a2)
        assert np.array_equal(s1[0], s2[0]) and np.array_equal(s1[1], s2[1])
        obs, _, start, _ = venv.step(a1)
        state = s1
    return state


def load_script(name: str):
    """``scripts/<name>.py`` imported as a module (the scripts are not a package)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"{name}_script", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tracked_files(root: Path) -> list[str]:
    """``git ls-files`` of ``root`` (skips the test outside a git checkout, e.g. an sdist)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    proc = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=False)
    if proc.returncode != 0:
        pytest.skip("not a git checkout (e.g. an installed sdist)")
    return [p for p in proc.stdout.decode("utf-8").split("\0") if p]


def text_or_none(path: Path) -> str | None:
    """The file's text, or None for a binary (NUL byte or not UTF-8) or missing file."""
    try:
        data = path.read_bytes()
    except (FileNotFoundError, IsADirectoryError):
        return None
    if b"\0" in data[:8192]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None

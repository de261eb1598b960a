"""The PettingZoo face: official API tests, rendering, and clear errors for bad calls."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from uavsb3 import ScenarioConfig, parallel_env


def small(**kw):
    return parallel_env("paper-uniform", n_uavs=3, horizon=40, **kw)


def test_parallel_api_test():
    parallel_api_test(small(), num_cycles=100)
    parallel_api_test(parallel_env("paper-clustered", n_uavs=5, horizon=30), num_cycles=60)


def test_parallel_seed_test():
    parallel_seed_test(small)


def test_agents_and_cached_spaces():
    env = small()
    assert env.possible_agents == ["uav_0", "uav_1", "uav_2"]
    assert env.observation_space("uav_0") is env.observation_space("uav_2")
    assert env.observation_space("uav_0").shape == (4, 9, 9)
    assert env.action_space("uav_1").n == 11
    assert env.unwrapped.render_mode is None
    # The global state (docs/environment.md, "Global state"): a cached Box, an array.
    assert env.state_space is env.state_space and env.state_space.shape == (8, 10, 10)
    env.reset(seed=0)
    assert env.state_space.contains(env.state())


def test_infos_carry_battery_position_ssl_and_final_metrics():
    env = parallel_env(ScenarioConfig(n_uavs=2, horizon=2))
    env.reset(seed=3)
    _, _, _, trunc, infos = env.step({"uav_0": 1, "uav_1": 0})
    assert set(infos["uav_0"]) == {"battery_kj", "position", "ssl", "action_mask"}
    assert not any(trunc.values())
    assert infos["uav_1"]["battery_kj"] == 200.0
    _, _, term, trunc, infos = env.step({"uav_0": 1, "uav_1": 0})
    assert all(trunc.values()) and not any(term.values()) and env.agents == []
    assert 0.0 <= infos["uav_0"]["coverage_ratio"] <= 1.0
    assert infos["uav_0"]["TimeLimit.truncated"] is True
    with pytest.raises(RuntimeError, match="reset"):
        env.step({"uav_0": 0, "uav_1": 0})


def test_bad_actions_are_clear_errors():
    env = small()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing action.*uav_2"):
        env.step({"uav_0": 0, "uav_1": 0})
    with pytest.raises(ValueError, match="unknown agent.*uav_9"):
        env.step({"uav_0": 0, "uav_1": 0, "uav_2": 0, "uav_9": 0})
    with pytest.raises(ValueError, match=r"ids in \[0, 10\], got 11"):
        env.step({"uav_0": 0, "uav_1": 11, "uav_2": 0})
    with pytest.raises(ValueError, match="uav_0"):
        env.step({"uav_0": [0, 1], "uav_1": 0, "uav_2": 0})


def test_bad_render_mode_and_config():
    with pytest.raises(ValueError, match="render_mode"):
        small(render_mode="human")
    with pytest.raises(ValueError, match="n_uavs"):
        parallel_env(n_uavs=0)


def test_render_rgb_and_ansi():
    env = small(render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10  # a picture, not a blank
    env = small(render_mode="ansi")
    env.reset(seed=1)
    text = env.render()
    assert "t=0/40" in text and text.count("\n") == 11
    assert small().render() is None


def test_episode_gif_is_written_atomically(tmp_path):
    from uavsb3.core import UAVSim
    from uavsb3.envs.render import write_episode_gif

    sim = UAVSim(ScenarioConfig(n_uavs=2, horizon=10), 1)
    sim.reset(seeds=[0])
    path = tmp_path / "ep.gif"
    frames = write_episode_gif(sim, lambda obs: np.ones((1, 2), dtype=int), path, slots=4,
                               every=2)
    assert len(frames) == 3 and path.stat().st_size > 0 and int(sim.t[0]) == 4
    assert not list(tmp_path.glob("*.tmp.gif"))

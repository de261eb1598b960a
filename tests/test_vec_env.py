"""The SB3 VecEnv faces: native and SuperSuit backends give identical streams."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecMonitor

from uavsb3 import ScenarioConfig, make_vec_env


def _run(venv, actions):
    out = [venv.reset()]
    for a in actions:
        venv.step_async(a)
        out.append((*venv.step_wait(), np.stack(venv.env_method("action_masks"))))
    return out


def _same_infos(ia, ib):
    assert set(ia) == set(ib)
    for k in ia:
        if k in ("terminal_observation", "action_mask"):
            assert np.array_equal(ia[k], ib[k])
        else:
            assert ia[k] == ib[k], k


@pytest.mark.parametrize("preset", ["paper-uniform", "paper-clustered"])
def test_native_and_supersuit_are_identical(preset):
    cfg = ScenarioConfig.preset(preset, n_uavs=3, horizon=9, initial_battery="random")
    n_envs = 2
    actions = np.random.default_rng(0).integers(0, 11, size=(25, n_envs * 3))
    native = _run(make_vec_env(cfg, n_envs, "native", seed=11), actions)
    ss = _run(make_vec_env(cfg, n_envs, "supersuit", seed=11), actions)
    assert np.array_equal(native[0], ss[0])
    n_done = 0
    for a, b in zip(native[1:], ss[1:]):
        obs_a, rew_a, done_a, info_a, masks_a = a
        obs_b, rew_b, done_b, info_b, masks_b = b
        assert np.array_equal(masks_a, masks_b) and masks_a.shape == (n_envs * 3, 11)
        assert np.array_equal(obs_a, obs_b)
        assert np.array_equal(rew_a, rew_b) and rew_a.dtype == rew_b.dtype
        assert np.array_equal(done_a, done_b)
        assert len(info_a) == len(info_b) == n_envs * 3
        for ia, ib in zip(info_a, info_b):
            _same_infos(ia, ib)
        n_done += done_a.sum()
    assert n_done == 2 * n_envs * 3  # two truncations (slots 9 and 18) of every sub-env


def test_layout_seeding_and_terminal_observation():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=3)
    venv = make_vec_env(cfg, n_envs=2, seed=5)
    assert venv.num_envs == 8 and venv.observation_space.shape == (4, 9, 9)
    obs = venv.reset()
    again = make_vec_env(cfg, n_envs=2, seed=5).reset()
    assert np.array_equal(obs, again)
    other = make_vec_env(cfg, n_envs=2, seed=6).reset()
    assert not np.array_equal(obs, other)
    venv.seed(5)
    assert np.array_equal(venv.reset(), obs)  # SB3's seed() -> next reset() contract
    for _ in range(3):
        venv.step_async(np.ones(8, dtype=int))
        obs, rew, done, infos = venv.step_wait()
    assert done.all()
    info = infos[5]  # UAV 1 of env 1
    assert info["TimeLimit.truncated"] and "coverage_ratio" in info
    assert info["terminal_observation"][3, 4, 4] == pytest.approx(197 / 200)
    assert obs[5, 3, 4, 4] == 1.0  # auto-reset: the returned obs is the new episode's
    assert infos[-1] is infos[7] and len(infos[2:4]) == 2


def test_vec_monitor_reads_episodes():
    venv = VecMonitor(make_vec_env("paper-uniform", n_envs=1, seed=0, n_uavs=2, horizon=4),
                      info_keywords=("coverage_ratio",))
    venv.reset()
    for _ in range(4):
        _, _, done, infos = venv.step(np.ones(2, dtype=int))
    assert done.all()
    assert infos[0]["episode"]["l"] == 4 and "coverage_ratio" in infos[0]


def test_bad_arguments():
    with pytest.raises(ValueError, match="backend"):
        make_vec_env("paper-uniform", backend="ray")
    with pytest.raises(ValueError, match="n_envs"):
        make_vec_env("paper-uniform", n_envs=0)
    venv = make_vec_env("paper-uniform", n_envs=1, n_uavs=2)
    venv.reset()
    with pytest.raises(ValueError, match=r"actions: expected shape \(2,\)"):
        venv.step(np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="ids in"):
        venv.step(np.array([0, 12]))

"""The registered ids (uavsb3/<preset>-v0) in PettingZoo's and Gymnasium's registries."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test

import uavsb3
from uavsb3.integrations import ENV_IDS, env_id, register_envs

SMALL = {"n_uavs": 3, "horizon": 60}


def make(id_: str, **kw):
    return pettingzoo.make("parallel", id_, **{**SMALL, **kw})


def test_one_versioned_id_per_preset():
    assert set(ENV_IDS.values()) == set(uavsb3.PRESETS)
    assert ENV_IDS["uavsb3/paper-uniform-v0"] == "paper-uniform"
    assert ENV_IDS["uavsb3/paper-clustered-v0"] == "paper-clustered"
    for id_ in ENV_IDS:
        assert id_ in pettingzoo.parallel_registry and id_ in gymnasium.registry
        assert id_ in pettingzoo.aec_registry
    with pytest.raises(ValueError, match="preset: expected one of"):
        env_id("paper-nowhere")


def test_import_registers_without_torch():
    # A fresh interpreter: registration must not pull torch / SB3 in (import uavsb3 is cheap).
    code = ("import sys, uavsb3, pettingzoo, gymnasium\n"
            "assert 'uavsb3/paper-uniform-v0' in pettingzoo.parallel_registry\n"
            "assert 'uavsb3/paper-clustered-v0' in gymnasium.registry\n"
            "print(sorted(m for m in ('torch', 'stable_baselines3', 'uavsb3.envs')"
            " if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_register_envs_is_idempotent():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PettingZoo warns when an id is overridden
        assert register_envs() == []


@pytest.mark.parametrize("id_", sorted(ENV_IDS))
def test_made_env_passes_parallel_api_test(id_):
    env = make(id_)
    assert env.config == uavsb3.ScenarioConfig.preset(ENV_IDS[id_], **SMALL)
    parallel_api_test(env, num_cycles=80)
    parallel_seed_test(lambda: make(id_))


@pytest.mark.parametrize("id_", sorted(ENV_IDS))
def test_the_aec_face_by_id_passes_api_and_seed_tests(id_):
    env = pettingzoo.make("aec", id_, **SMALL)
    assert type(env).__name__ == "UAVAECEnv"
    assert env.config == uavsb3.ScenarioConfig.preset(ENV_IDS[id_], **SMALL)
    api_test(env, num_cycles=40)
    seed_test(lambda: pettingzoo.make("aec", id_, **SMALL), num_cycles=20)


def test_keyword_overrides_and_pettingzoo_names():
    env = make("uavsb3/paper-uniform-v0", n_uavs=5, charge_kj=2.0, horizon=30)
    assert (env.config.n_uavs, env.config.charge_kj, env.config.horizon) == (5, 2.0, 30)
    assert len(env.possible_agents) == 5
    # Unversioned ids resolve to the latest version; max_cycles is PettingZoo's horizon.
    env = pettingzoo.make("parallel", "uavsb3/paper-clustered", n_uavs=2, max_cycles=7)
    assert env.config.demand == "clustered" and env.config.horizon == 7
    env.reset(seed=0)
    for _ in range(7):
        _, _, _, trunc, _ = env.step({a: 0 for a in env.agents})
    assert all(trunc.values()) and env.agents == []
    assert make("uavsb3/paper-uniform-v0", render_mode="ansi").render_mode == "ansi"


def test_bad_keywords_are_clear_errors():
    with pytest.raises(ValueError, match=r"uavsb3/paper-uniform-v0: unknown keyword\(s\) "
                                         r"\['n_uav'\].*n_uavs"):
        make("uavsb3/paper-uniform-v0", n_uav=4)
    with pytest.raises(ValueError, match="config: uavsb3/paper-uniform-v0 fixes its preset"):
        make("uavsb3/paper-uniform-v0", config="paper-clustered")
    with pytest.raises(ValueError, match="max_cycles: an alias of horizon"):
        make("uavsb3/paper-uniform-v0", max_cycles=5, horizon=6)
    with pytest.raises(ValueError, match="n_uavs"):
        make("uavsb3/paper-uniform-v0", n_uavs=0)
    with pytest.raises(pettingzoo.env_registry.exceptions.VersionNotFound, match="v0"):
        pettingzoo.make("parallel", "uavsb3/paper-uniform-v9")


def _rollout(id_: str, seed: int, steps: int = 50) -> dict[str, list]:
    """``steps`` slots of one env with actions drawn from a fixed generator (not the env's)."""
    env = make(id_, n_uavs=4, horizon=steps)
    obs, infos = env.reset(seed=seed)
    act_rng = np.random.default_rng(123)
    out = {"obs": [obs], "rewards": [], "terminations": [], "truncations": [],
           "masks": [{a: i["action_mask"] for a, i in infos.items()}], "state": [env.state()]}
    for _ in range(steps):
        # Valid actions only (masks from the infos), so the trajectory exercises every rule.
        actions = {a: int(act_rng.choice(np.flatnonzero(out["masks"][-1][a])))
                   for a in env.agents}
        obs, rew, term, trunc, infos = env.step(actions)
        out["obs"].append(obs)
        out["rewards"].append(rew)
        out["terminations"].append(term)
        out["truncations"].append(trunc)
        out["masks"].append({a: i["action_mask"] for a, i in infos.items()})
        out["state"].append(env.state())
    return out


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return bool(np.array_equal(a, b))


@pytest.mark.parametrize("id_", sorted(ENV_IDS))
def test_same_seed_same_trajectory_other_seed_other(id_):
    first, again, other = _rollout(id_, 7), _rollout(id_, 7), _rollout(id_, 8)
    assert len(first["rewards"]) == 50 and all(first["truncations"][-1].values())
    for key in first:
        assert _same(first[key], again[key]), key
    assert not _same(first["obs"], other["obs"])
    assert not _same(first["state"], other["state"])
    assert any(r != 0.0 for step in first["rewards"] for r in step.values())


def test_gymnasium_make_vec_builds_the_sb3_vec_env():
    from stable_baselines3.common.vec_env import VecEnv

    venv = gymnasium.make_vec("uavsb3/paper-uniform-v0", num_envs=2, seed=5, n_uavs=3,
                              horizon=20)
    assert isinstance(venv, VecEnv) and venv.num_envs == 6
    assert venv.spec.id == "uavsb3/paper-uniform-v0"
    assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    twin = uavsb3.make_vec_env("paper-uniform", n_envs=2, seed=5, n_uavs=3, horizon=20)
    np.testing.assert_array_equal(venv.reset(), twin.reset())
    acts = np.arange(6) % 3
    for a, b in zip(venv.step(acts)[:3], twin.step(acts)[:3]):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="unknown keyword"):
        gymnasium.make_vec("uavsb3/paper-clustered-v0", num_envs=1, n_uav=3)
    with pytest.raises(gymnasium.error.Error, match="entry_point is not specified"):
        gymnasium.make("uavsb3/paper-uniform-v0")

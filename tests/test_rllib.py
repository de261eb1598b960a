"""RLlib: the observation wrapper (any venv) and one tiny shared-policy PPO iteration
(``.venv-rllib`` only: ``make test-rllib``; skipped where RLlib does not import)."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from uavsb3.core.sim import CHARGE, REST
from uavsb3.integrations.rllib import (
    SHARED_POLICY,
    main,
    ppo_config,
    register_rllib_env,
    rllib_env_name,
    rllib_parallel_env,
    train,
)

SMALL = {"n_uavs": 3, "horizon": 20}


def test_masked_observation_is_the_flat_obs_and_the_infos_mask():
    env = rllib_parallel_env("paper-uniform", mask=True, **SMALL)
    raw = rllib_parallel_env("paper-uniform", mask=False, **SMALL).env
    obs, infos = env.reset(seed=3)
    raw_obs, raw_infos = raw.reset(seed=3)
    space = env.observation_space("uav_0")
    for agent in env.possible_agents:
        assert space.contains(obs[agent])
        np.testing.assert_array_equal(obs[agent]["action_mask"], infos[agent]["action_mask"])
        np.testing.assert_array_equal(obs[agent]["observations"].reshape(raw_obs[agent].shape),
                                      raw_obs[agent])
    obs, *_, infos = env.step(dict.fromkeys(env.agents, REST))
    np.testing.assert_array_equal(obs["uav_1"]["action_mask"], infos["uav_1"]["action_mask"])


def test_masked_actions_are_played_not_refused():
    # Without the mask in the loop a policy can pick any action: the env must play it.
    env = rllib_parallel_env("paper-uniform", mask=False, **SMALL)
    obs, infos = env.reset(seed=0)
    assert env.observation_space("uav_0").contains(obs["uav_0"])
    played_masked = 0
    for _ in range(SMALL["horizon"]):
        actions = {}
        for agent in env.agents:
            invalid = np.flatnonzero(infos[agent]["action_mask"] == 0)
            actions[agent] = int(invalid[0]) if invalid.size else CHARGE
            played_masked += bool(invalid.size)
        obs, rewards, _, truncs, infos = env.step(actions)
        assert all(np.isfinite(r) for r in rewards.values())
    assert played_masked > 0 and all(truncs.values()) and env.agents == []


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="n_uavs"):
        ppo_config(n_uavs=0)
    with pytest.raises(ValueError, match="num_env_runners"):
        ppo_config(num_env_runners=-1)
    with pytest.raises(ValueError, match="minibatch_size"):
        ppo_config(n_uavs=2, train_batch_size=10, minibatch_size=11)
    with pytest.raises(ValueError, match="preset"):
        ppo_config("paper-nowhere")
    with pytest.raises(ValueError, match="mask"):
        rllib_parallel_env(mask="yes")
    with pytest.raises(ValueError, match="unknown keyword"):
        ppo_config(n_uavs=2, no_such_field=1)


def test_command_line_help_and_bad_values_need_no_ray(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--help"])
    assert done.value.code == 0 and "--num-env-runners" in capsys.readouterr().out
    with pytest.raises(ValueError, match="n_uavs"):
        main(["--n-uavs", "0"])
    with pytest.raises(ValueError, match="iterations"):
        train(None, 0)
    with pytest.raises(ValueError, match="torch_threads"):
        train(None, 1, torch_threads=0)


def test_without_ray_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray...` now raises ImportError
    monkeypatch.setitem(sys.modules, "ray.rllib", None)
    with pytest.raises(ImportError, match=r"rllib. extra.*make install-rllib"):
        register_rllib_env("paper-uniform")


# ------------------------------------------------------------------ RLlib itself


@pytest.fixture(scope="module")
def rllib():
    pytest.importorskip("ray.rllib", reason="RLlib is the `rllib` extra, in .venv-rllib "
                        "(make test-rllib)")
    import ray

    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()


def test_rllib_env_check_passes_on_the_wrapped_env(rllib):
    # ppo_config disables RLlib's env check (it has failed on PettingZoo envs); run it here.
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.rllib.utils.pre_checks.env import check_multiagent_environments

    for mask in (True, False):
        check_multiagent_environments(
            ParallelPettingZooEnv(rllib_parallel_env("paper-clustered", mask, **SMALL)))
    assert rllib_env_name("paper-uniform", mask=False) == "uavsb3_paper-uniform_nomask"


@pytest.mark.parametrize("mask", [True, False], ids=["masked", "unmasked"])
def test_one_tiny_ppo_iteration_with_one_shared_policy(rllib, mask):
    batch = 60  # env steps = 3 episodes of 20 slots, 180 agent steps
    algo = ppo_config("paper-uniform", **SMALL, mask=mask, train_batch_size=batch,
                      minibatch_size=60, num_epochs=1, hidden=(32,), seed=0).build_algo()
    try:
        result = algo.train()
        runners = result["env_runners"]
        agents = {f"uav_{u}" for u in range(SMALL["n_uavs"])}
        assert runners["num_env_steps_sampled"] >= batch
        agent_steps = {a: int(n) for a, n in runners["num_agent_steps_sampled"].items()}
        assert set(agent_steps) == agents and min(agent_steps.values()) >= batch
        # One module did all of it: every agent's steps are the shared policy's.
        assert {k: int(v) for k, v in runners["num_module_steps_sampled"].items()} == {
            SHARED_POLICY: sum(agent_steps.values())}
        assert set(result["learners"]) - {"__all_modules__"} == {SHARED_POLICY}
        assert set(algo.env_runner.module.keys()) == {SHARED_POLICY}  # the acting modules
        # Every agent acts through the shared module; the masked one picks valid actions only
        # (random actions on the same env do take masked ones).
        episodes = algo.env_runner.sample(num_episodes=1, random_actions=False)
        for episode in episodes:
            assert {episode.module_for(a) for a in episode.agent_ids} == {SHARED_POLICY}
            assert set(episode.agent_ids) == agents
            for agent_episode in episode.agent_episodes.values():
                actions = agent_episode.get_actions()
                assert len(actions) == SMALL["horizon"]
                if mask:
                    masks = agent_episode.get_observations()["action_mask"][:-1]
                    assert masks[np.arange(len(actions)), actions].all()
    finally:
        algo.stop()


def test_command_line_runs_one_iteration(rllib, capsys):
    assert main(["--n-uavs", "2", "--horizon", "10", "--iterations", "1",
                 "--train-batch-size", "20", "--minibatch-size", "20", "--num-epochs", "1"]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()
             if line.startswith("{")]
    assert [line.get("iteration") for line in lines] == [1, None]
    assert lines[-1]["env_steps"] >= 20 and lines[-1]["num_env_runners"] == 0
    assert set(lines[-1]["agent_steps"]) == {SHARED_POLICY}
    assert lines[-1]["agent_steps"][SHARED_POLICY] == 2 * lines[-1]["env_steps"]
    assert rllib.is_initialized()  # the fixture's Ray: main left it running

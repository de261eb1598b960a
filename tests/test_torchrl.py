"""TorchRL faces: PettingZooWrapper over the registered env, the native batched EnvBase, and a
tiny MAPPO / IPPO run measured through uavsb3.evaluate."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torchrl", reason="torchrl is not installed (pip install 'uavsb3[torchrl]')")

import pettingzoo  # noqa: E402
import torch  # noqa: E402
import yaml  # noqa: E402
from torchrl.envs.utils import check_env_specs, step_mdp  # noqa: E402

import uavsb3  # noqa: E402
from uavsb3.integrations.torchrl import (  # noqa: E402
    GROUP,
    TorchRLScheduler,
    UAVTorchRLEnv,
    make_actor,
    make_pettingzoo_env,
)
from uavsb3.integrations.torchrl_mappo import (  # noqa: E402
    TorchRLConfig,
    _rising,
    load_run,
    train,
    write_report,
)
from uavsb3.schedulers.base import Scheduler  # noqa: E402

SMALL = {"n_uavs": 3, "horizon": 12}


@pytest.fixture(autouse=True)
def _one_thread():
    # Torch's thread pool spinning on a busy 2-core machine slows tiny nets many-fold.
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def test_pettingzoo_wrapper_has_masks_and_state():
    env = make_pettingzoo_env("uavsb3/paper-clustered-v0", seed=3, **SMALL)
    td = env.reset()
    assert td[GROUP, "observation"].shape == (3, 4, 9, 9)
    assert td[GROUP, "action_mask"].dtype == torch.bool
    assert td["state"].shape == (8, 10, 10)
    # The same seed in the bare PettingZoo env gives the same state and masks.
    pz = pettingzoo.make("parallel", "uavsb3/paper-clustered-v0", **SMALL)
    _, infos = pz.reset(seed=3)
    np.testing.assert_array_equal(td["state"].numpy(), pz.state())
    for u in range(3):
        np.testing.assert_array_equal(td[GROUP, "action_mask"][u].numpy(),
                                      infos[f"uav_{u}"]["action_mask"].astype(bool))
    check_env_specs(env)


def test_native_env_specs_and_auto_reset():
    env = UAVTorchRLEnv("paper-uniform", n_envs=2, seed=0, **SMALL)
    check_env_specs(env)
    roll = env.rollout(30, break_when_any_done=False)  # random valid actions, masked spec
    assert roll.batch_size == (2, 30)
    assert roll["next", GROUP, "reward"].shape == (2, 30, 3, 1)
    done = roll["next", "done"][..., 0]
    assert done[:, 11].all() and done[:, 23].all() and done.sum() == 4
    assert len(env.episode_metrics) == 4  # two fields x two finished episodes
    # After a reset the slot channel of the state starts over.
    assert (roll["state"][:, 12, 6] == 0).all() and (roll["state"][:, 11, 6] > 0).all()
    masks, actions = roll[GROUP, "action_mask"], roll[GROUP, "action"]
    assert masks.gather(-1, actions.unsqueeze(-1)).all()


def test_native_env_matches_the_wrapper_step_by_step():
    # One field, the same seed and the same actions: both faces step the same simulator.
    native = UAVTorchRLEnv("paper-uniform", n_envs=1, seed=11, **SMALL)
    wrapped = make_pettingzoo_env("uavsb3/paper-uniform-v0", seed=11, **SMALL)
    a, b = native.reset(), wrapped.reset()
    rng = np.random.default_rng(0)
    for _ in range(10):
        np.testing.assert_array_equal(a[GROUP, "observation"][0], b[GROUP, "observation"])
        np.testing.assert_array_equal(a[GROUP, "action_mask"][0], b[GROUP, "action_mask"])
        np.testing.assert_array_equal(a["state"][0], b["state"])
        mask = a[GROUP, "action_mask"][0].numpy()
        acts = torch.tensor([rng.choice(np.flatnonzero(m)) for m in mask])
        a.set((GROUP, "action"), acts[None])
        b.set((GROUP, "action"), acts)
        a, b = native.step(a), wrapped.step(b)
        np.testing.assert_allclose(a["next", GROUP, "reward"][0], b["next", GROUP, "reward"])
        a, b = step_mdp(a), step_mdp(b)


def test_native_env_seeding():
    def first_obs(seed):
        return UAVTorchRLEnv("paper-clustered", n_envs=2, seed=seed, **SMALL).reset()["state"]

    assert torch.equal(first_obs(4), first_obs(4))
    assert not torch.equal(first_obs(4), first_obs(5))
    # Env e resets with seed + e, as make_vec_env does.
    assert torch.equal(first_obs(4)[1], first_obs(5)[0])
    with pytest.raises(ValueError, match="n_envs"):
        UAVTorchRLEnv(n_envs=0)


def _tiny(algo: str, **kw) -> TorchRLConfig:
    return TorchRLConfig(algo=algo, frames=240, n_envs=4, frames_per_batch=80,
                         minibatch_size=40, epochs=2, num_cells=32, depth=1,
                         horizon=20, n_uavs=3, **kw)


@pytest.mark.parametrize("algo", ["mappo", "ippo"])
def test_tiny_run_writes_a_folder_evaluate_can_measure(algo, tmp_path):
    cfg = _tiny(algo)
    run = train(cfg, tmp_path / algo, log=None)
    saved = yaml.safe_load((run / "config.yml").read_text())
    assert saved["torchrl"]["algo"] == algo
    assert saved["scenario"]["n_uavs"] == 3 and saved["scenario"]["horizon"] == 20
    assert saved["versions"]["torch"] == str(torch.__version__)
    curve = (run / "curve.csv").read_text().strip().splitlines()
    assert len(curve) == 1 + 3 and curve[-1].split(",")[1] == "240"
    # Training moved the weights away from the seeded initialisation.
    torch.manual_seed(cfg.seed)
    fresh = make_actor(cfg.scenario_config(), None, cfg.num_cells, cfg.depth)
    sched, scenario = load_run(run)
    trained = sched.actor.state_dict()
    assert any(not torch.equal(v, trained[k]) for k, v in fresh.state_dict().items())
    assert isinstance(sched, Scheduler) and scenario == cfg.scenario_config()
    result = uavsb3.evaluate(sched, scenario, [0, 1])
    assert len(result.records) == 2
    assert all(0.0 <= r.coverage_ratio <= 1.0 for r in result.records)
    # Masked argmax: no UAV ever flies off the field or acts without energy.
    assert sum(r.metrics["off_grid_count"] + r.metrics["no_energy_count"]
               for r in result.records) == 0
    with pytest.raises(ValueError, match="already holds a run"):
        train(cfg, run, log=None)


def test_bad_configs_and_calls_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="algo: expected one of"):
        _tiny("dqn")
    with pytest.raises(ValueError, match="frames_per_batch: expected a multiple of n_envs"):
        TorchRLConfig(n_envs=3, frames_per_batch=100)
    with pytest.raises(ValueError, match="minibatch_size"):
        TorchRLConfig(frames_per_batch=100, n_envs=4, minibatch_size=200)
    with pytest.raises(ValueError, match="gamma"):
        TorchRLConfig(gamma=1.5)
    with pytest.raises(ValueError, match="unknown field"):
        TorchRLConfig(scenario={"n_uav": 3})
    with pytest.raises(ValueError, match="no config.yml"):
        load_run(tmp_path)
    cfg = uavsb3.ScenarioConfig(n_uavs=3)
    sched = TorchRLScheduler(make_actor(cfg), n_uavs=3)
    with pytest.raises(ValueError, match="config.n_uavs"):
        sched.reset(1, config=uavsb3.ScenarioConfig(n_uavs=4))
    with pytest.raises(ValueError, match="obs: expected shape"):
        sched.act(np.zeros((1, 4, 4, 9, 9), dtype=np.float32), None)


def test_report_measures_the_run_beside_epg(tmp_path):
    run = train(_tiny("ippo"), tmp_path / "run", log=None)
    rows = write_report(run, tmp_path / "rep", seeds="9000-9001", command="the command")
    assert [r["method"] for r in rows] == ["ippo (argmax)", "ippo (sampled)", "EPG"]
    assert rows[-1]["coverage_mean"] > 0 and rows[-1]["ratio_to_epg"] == 1.0
    assert rows[0]["uav_steps"] == "720" and rows[0]["seeds"] == "9000-9001"
    md = (tmp_path / "rep.md").read_text()
    assert "the command" in md and "| EPG |" in md and md.count("\n| 2 | 240 |") == 1
    assert len((tmp_path / "rep.csv").read_text().strip().splitlines()) == 4


def test_rising_compares_the_same_slots_of_two_episodes():
    # 20 slots an episode, 40 frames / 4 fields = 10 slots a batch: two batches an episode.
    cfg = TorchRLConfig(horizon=20, n_envs=4, frames_per_batch=40, minibatch_size=20)

    def curve(*rewards):
        return [{"reward_per_uav_step": r, "train_coverage": ""} for r in rewards]

    assert "still rising" in _rising(cfg, curve(1, 0, 2, 0))
    assert ": not rising" in _rising(cfg, curve(2, 0, 1, 0))
    assert ": not rising" in _rising(cfg, curve(1, 2, 0, 3))  # equal is not rising
    assert "slots 0-10 of the last episode 3.0000 vs the same slots one episode earlier " \
           "1.0000: still rising" in _rising(cfg, curve(1, 2, 3))
    assert "not shown" in _rising(cfg, curve(1, 0))

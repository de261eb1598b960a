"""TorchRL faces: PettingZooWrapper over the registered env, the native batched EnvBase, and a
tiny MAPPO / IPPO run measured through uavsb3.evaluate; resumable training (exact), the
report beside the baselines and shipped cards, and the summary of several reports."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torchrl", reason="torchrl is not installed (pip install 'uavsb3[torchrl]')")

import pettingzoo  # noqa: E402
import torch  # noqa: E402
import yaml  # noqa: E402
from torchrl.envs.utils import check_env_specs, step_mdp  # noqa: E402

import uavsb3  # noqa: E402
import uavsb3.core.io as tm_io  # noqa: E402
import uavsb3.integrations.torchrl_mappo as tm  # noqa: E402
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
    read_checkpoint,
    slot_profile,
    train,
    write_report,
    write_summary,
)
from uavsb3.schedulers import make_scheduler  # noqa: E402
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
    # The same call again: the budget is spent, nothing is trained or written.
    before = (run / "checkpoint.pt").stat().st_mtime_ns
    lines = []
    assert train(cfg, run, log=lines.append) == run
    assert "nothing to do" in lines[0] and (run / "checkpoint.pt").stat().st_mtime_ns == before
    # A folder with an actor and no checkpoint (a run written before checkpoints) is refused.
    (run / "checkpoint.pt").unlink()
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


def _resumable(**kw) -> TorchRLConfig:
    # 4 batches of 80 frames (20 slots of 4 fields: one episode each), a checkpoint every 2.
    return TorchRLConfig(**{**dict(algo="mappo", frames=320, n_envs=4, frames_per_batch=80,
                                   minibatch_size=40, epochs=2, num_cells=32, depth=1,
                                   horizon=20, n_uavs=3, checkpoint_every=2), **kw})


def _same_run(a, b):
    """Two run folders hold the same weights, Adam state and curve (wall times aside)."""
    ca, cb = read_checkpoint(a), read_checkpoint(b)
    for part in ("actor", "critic"):
        assert ca[part].keys() == cb[part].keys()
        assert all(torch.equal(ca[part][k], cb[part][k]) for k in ca[part]), part
    sa, sb = ca["optim"]["state"], cb["optim"]["state"]
    assert all(torch.equal(sa[i]["exp_avg_sq"], sb[i]["exp_avg_sq"]) for i in sa)

    def strip(curve):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in curve]

    assert strip(ca["curve"]) == strip(cb["curve"])
    assert (a / "curve.csv").read_text().count("\n") == (b / "curve.csv").read_text().count("\n")
    assert ca["frames"] == cb["frames"] and ca["next_batch"] == cb["next_batch"]


def test_resumed_runs_equal_the_run_never_stopped(tmp_path):
    whole = train(_resumable(), tmp_path / "whole", log=None)
    assert read_checkpoint(whole)["next_batch"] == 4
    # Stopped at the wall-clock limit after its first batch, then the same call without it.
    wall = train(_resumable(max_wall_s=1e-6), tmp_path / "wall", log=None)
    assert read_checkpoint(wall)["next_batch"] == 1 and load_run(wall)[0] is not None
    train(_resumable(), wall, log=None)
    _same_run(whole, wall)
    # A budget of 160 frames, then extended to 320.
    grown = train(_resumable(frames=160), tmp_path / "grown", log=None)
    assert read_checkpoint(grown)["frames"] == 160
    train(_resumable(), grown, log=None)
    _same_run(whole, grown)


def test_a_crash_resumes_from_the_last_checkpoint(tmp_path):
    whole = train(_resumable(), tmp_path / "whole", log=None)

    def crash(line):
        if line.startswith("batch=2 "):  # after batch 2: the checkpoint of batches 0-1 stands
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(_resumable(), tmp_path / "crash", log=crash)
    run = tmp_path / "crash"
    assert read_checkpoint(run)["next_batch"] == 2
    assert len((run / "curve.csv").read_text().strip().splitlines()) == 1 + 3  # ran ahead
    train(_resumable(), run, log=None)
    _same_run(whole, run)


def test_a_failed_save_keeps_the_last_good_checkpoint(tmp_path, monkeypatch):
    real, calls = tm.atomic_write_bytes, []

    def failing(path, data):
        calls.append(path.name)
        if path.name == "checkpoint.pt" and calls.count("checkpoint.pt") == 2:
            with tm_io.atomic_write(path, "wb") as fh:  # half written, then the disk fills
                fh.write(data[:100])
                raise OSError("no space left on device")
        return real(path, data)

    monkeypatch.setattr(tm, "atomic_write_bytes", failing)
    run = tmp_path / "run"
    with pytest.raises(OSError, match="no space"):
        train(_resumable(), run, log=None)
    ckpt = read_checkpoint(run)  # still the first one, whole
    assert ckpt["next_batch"] == 2 and len(ckpt["curve"]) == 2
    assert sorted(p.name for p in run.iterdir()) == ["actor.pt", "checkpoint.pt", "config.yml",
                                                     "curve.csv"]
    monkeypatch.setattr(tm, "atomic_write_bytes", real)
    train(_resumable(), run, log=None)
    _same_run(train(_resumable(), tmp_path / "whole", log=None), run)


def test_resume_refuses_other_settings(tmp_path):
    run = train(_resumable(frames=80), tmp_path / "run", log=None)
    with pytest.raises(ValueError, match=r"lr = 0.0003 there, 0.001 here.*only frames"):
        train(_resumable(lr=1e-3), run, log=None)
    with pytest.raises(ValueError, match="algo = 'mappo' there, 'ippo' here"):
        train(_resumable(algo="ippo"), run, log=None)
    (run / "checkpoint.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="not a readable checkpoint"):
        train(_resumable(), run, log=None)


def test_report_measures_the_run_beside_baselines_and_cards(tmp_path):
    run = train(TorchRLConfig(
        algo="ippo", frames=160, n_envs=4, frames_per_batch=80, minibatch_size=40, epochs=1,
        num_cells=16, depth=1, horizon=20, n_uavs=4), tmp_path / "run", log=None)
    rows = write_report(run, tmp_path / "rep", seeds="9000-9002", command="the command")
    by = {r["method"]: r for r in rows}
    assert list(by) == ["ippo (argmax)", "ippo (sampled)", "A2CLSTM",
                        "dual CNN-LSTM (expert iteration)", "EPG", "greedy", "always-SERVE"]
    # The cards are the ones the manifest names for (paper-uniform, k = 1, U = 4).
    from uavsb3.schedulers.manifest import manifest_policy
    for name, family in (("A2CLSTM", "a2c_lstm"), ("dual CNN-LSTM (expert iteration)",
                                                    "dual_exit")):
        assert by[name]["source"] == str(manifest_policy(family, "paper-uniform", 1.0, 4))
    epg = uavsb3.evaluate(make_scheduler("epg"), run_scenario(run), [9000, 9001, 9002])
    greedy = uavsb3.evaluate(make_scheduler("greedy"), run_scenario(run), [9000, 9001, 9002])
    diff = greedy.values("coverage_ratio") - epg.values("coverage_ratio")
    assert by["greedy"]["diff_vs_epg"] == round(float(diff.mean()), 4)
    assert by["greedy"]["seeds_above_epg"] == f"{int((diff > 0).sum())}/3"
    assert by["EPG"]["diff_vs_epg"] == "" and by["EPG"]["ratio_to_epg"] == 1.0
    assert all(r["n"] == 3 and r["coverage_mean"] != "" for r in rows)
    assert by["ippo (argmax)"]["uav_steps"] == "640" and by["ippo (argmax)"]["budget_reached"] \
        == "yes" and by["EPG"]["uav_steps"] == ""
    md = (tmp_path / "rep.md").read_text()
    assert "the command" in md and "| EPG |" in md and md.count("\n| 1 | 160 |") == 1
    assert "| 0-19 |" in md  # the slot profile, one block of 20 slots
    assert len((tmp_path / "rep.csv").read_text().strip().splitlines()) == 1 + 7
    assert len((tmp_path / "rep_curve.csv").read_text().strip().splitlines()) == 1 + 2
    # Without cards the card rows say why and the rest is measured.
    rows = write_report(run, tmp_path / "bare", seeds="9000-9001", policies_dir=tmp_path)
    assert [r["note"] != "" for r in rows] == [False, False, True, True, False, False, False]
    assert "not measured: no a2c_lstm card" in (tmp_path / "bare.md").read_text()


def run_scenario(run):
    return load_run(run)[1]


def test_summary_merges_reports_one_row_per_method_and_preset(tmp_path):
    reports = []
    for algo in ("ippo", "mappo"):
        run = train(_tiny(algo), tmp_path / algo, log=None)
        write_report(run, tmp_path / f"rep_{algo}", seeds="9000-9001", policies_dir=tmp_path)
        reports.append(tmp_path / f"rep_{algo}.csv")
    rows = write_summary(reports, tmp_path / "all", command="the summary command")
    assert [r["method"] for r in rows] == [
        "mappo (argmax)", "mappo (sampled)", "ippo (argmax)", "ippo (sampled)", "A2CLSTM",
        "dual CNN-LSTM (expert iteration)", "EPG", "greedy", "always-SERVE"]
    assert {r["preset"] for r in rows} == {"paper-uniform"}
    md = (tmp_path / "all.md").read_text()
    assert "## paper-uniform" in md and md.count("| EPG |") == 1 and "the summary command" in md
    with pytest.raises(ValueError, match="mappo \\(argmax\\) on paper-uniform is in both"):
        write_summary([reports[1], reports[1]], tmp_path / "twice")
    # A baseline measured otherwise in two reports (here: other seeds) is an error.
    text = reports[0].read_text().replace("9000-9001", "9000-9003")
    other = tmp_path / "other.csv"
    other.write_text(text)
    with pytest.raises(ValueError, match="differs between rep_mappo and other in seeds"):
        write_summary([reports[1], other], tmp_path / "bad")
    with pytest.raises(ValueError, match="no such file"):
        write_summary([tmp_path / "missing.csv"], tmp_path / "bad")


def test_slot_profile_counts_empty_batteries_per_block():
    # 3 kJ batteries, 1 kJ a SERVE: always-SERVE is flat after 3 slots and then SERVEs in
    # vain (a SERVE without energy is played, earning the no-energy penalty).
    cfg = uavsb3.ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=8, battery_kj=3.0)
    rows = slot_profile(make_scheduler("serve"), cfg, [0, 1], block=3)
    assert [r["slots"] for r in rows] == ["0-2", "3-5", "6-7"]
    assert [r["share_empty"] for r in rows] == [0.0, 1.0, 1.0]
    assert [r["share_serve"] for r in rows] == [1.0, 1.0, 1.0]
    assert rows[1]["reward_per_uav_step"] == cfg.rewards.no_energy
    with pytest.raises(ValueError, match="block"):
        slot_profile(make_scheduler("serve"), cfg, [0], block=0)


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

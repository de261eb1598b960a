"""scripts/ship_policies.py and uavsb3.training.ship: training jobs that end in a shipped policy
(zip + card), run here one after another or as Ray tasks; scripts/ship_policy.py on the same
shared code; recipes plug in by name."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

from uavsb3 import ScenarioConfig, evaluate
from uavsb3.cli.ship_policies import MIXED_SIZE_ROWS, size_rows_wanted
from uavsb3.schedulers.card import load_policy, read_card
from uavsb3.training import ship
from uavsb3.training.ship import RECIPES, ShipJob, register_recipe, run_ship_jobs

ROOT = Path(__file__).resolve().parents[1]
#: A tiny budget: a few hundred slots of 12 UAVs, a small net, 20-slot episodes, 2 seeds.
TINY = ["--timesteps", "1200", "--n-envs", "1", "--horizon", "20", "--eval-seeds", "9000-9001",
        "--set", "learning_starts=480", "--set", "policy_kwargs.lstm_hidden_size=8",
        "--set", "policy_kwargs.branch_features_dim=8",
        "--set", "policy_kwargs.conv_channels=[4, 4]"]


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name.replace(".py", "_cli"),
                                                  ROOT / "scripts" / name)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """One local run of the CLI: A2CLSTM on paper-uniform, k = 1, tiny budget."""
    tmp = tmp_path_factory.mktemp("ship")
    rc = _script("ship_policies.py").main(
        ["--preset", "paper-uniform", "--k", "1", "--algo", "a2c_lstm", "--backend", "local",
         "--runs-root", str(tmp / "runs"), "--out", str(tmp / "policies"), *TINY])
    return rc, tmp


def test_local_backend_trains_and_ships_a_policy_and_its_card(shipped, capsys):
    rc, tmp = shipped
    assert rc == 0
    out = tmp / "policies"
    assert sorted(p.name for p in out.iterdir()) == [  # nothing half-written left over
        "a2c_lstm-paper-uniform-U12-k1.json", "a2c_lstm-paper-uniform-U12-k1.zip"]
    card = read_card(out / "a2c_lstm-paper-uniform-U12-k1.json")
    assert card["algo"] == "a2c_lstm" and card["uav_steps"] >= 1200
    assert card["scenario"]["preset"] == "paper-uniform" and card["scenario"]["charge_kj"] == 1
    assert card["scenario"]["config"]["horizon"] == 20
    assert card["scenario"]["config"]["obs_own_action"]  # the recipe's scenario fields
    assert card["coverage"]["seeds"] == "9000-9001"
    assert set(card["baselines"]) == {"epg", "greedy"}
    assert card["deterministic"] is False  # an actor-critic policy samples
    # The card names the equivalent scripts/train.py command of the recipe.
    assert card["command"].startswith("scripts/train.py --algo a2c_lstm --preset paper-uniform")
    assert "--hyperparams uavsb3/hyperparams/a2c_lstm_recipe.yml" in card["command"]
    assert "--set scenario.horizon=20" in card["command"]
    # The README's line evaluates it.
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=8, horizon=20)
    policy = load_policy(out / "a2c_lstm-paper-uniform-U12-k1.zip", cfg.replace(
        obs_own_action=True))
    coverage = evaluate(policy, cfg.replace(obs_own_action=True), [1]).values("coverage_ratio")
    assert 0 <= coverage[0] <= 1
    (run,) = (tmp / "runs").iterdir()
    assert (run / "model.zip").read_bytes() == (out / "a2c_lstm-paper-uniform-U12-k1.zip"
                                                ).read_bytes()


def test_ship_policy_cli_ships_the_same_run_the_same_way(shipped, tmp_path):
    _, tmp = shipped
    (run,) = (tmp / "runs").iterdir()
    assert _script("ship_policy.py").main(["--run", str(run), "--name", "again", "--out",
                                           str(tmp_path), "--eval-seeds", "9000-9001"]) == 0
    first = read_card(tmp / "policies" / "a2c_lstm-paper-uniform-U12-k1.json")
    again = read_card(tmp_path / "again.json")
    for key in ("algo", "command", "uav_steps", "scenario", "policy_kwargs", "deterministic",
                "baselines"):
        assert again[key] == first[key], key
    assert (tmp_path / "again.zip").read_bytes() == (run / "model.zip").read_bytes()
    assert _script("ship_policy.py").main(["--run", str(tmp_path / "nothing"), "--name", "x",
                                           "--out", str(tmp_path)]) == 2


def test_another_recipe_plugs_in_by_name(shipped, tmp_path, monkeypatch):
    """A recipe is a function (job, run folder) -> run folder in train()'s layout; this one
    copies the run the CLI trained, so only the shipping runs."""
    _, tmp = shipped
    (trained,) = (tmp / "runs").iterdir()
    seen = []

    def copy_recipe(job: ShipJob, run_dir: Path) -> Path:
        seen.append((job.recipe, job.preset, job.charge_kj, job.algo))
        shutil.copytree(trained, run_dir)
        return run_dir

    monkeypatch.setitem(RECIPES, "copy", None)  # removed again after the test
    register_recipe("copy", copy_recipe)
    job = ShipJob("paper-uniform", 1, "a2c_lstm", recipe="copy", eval_seeds=(9000, 9001),
                  runs_root=str(tmp_path / "runs"), name="copied-k0.5")
    (summary,) = run_ship_jobs([job], tmp_path / "out", backend="local")
    assert summary["error"] is None and seen == [("copy", "paper-uniform", 1.0, "a2c_lstm")]
    assert read_card(tmp_path / "out" / "copied-k0.5.json")["coverage"]["seeds"] == "9000-9001"
    load_policy(tmp_path / "out" / "copied-k0.5.zip")  # a dot in the name is not a suffix
    load_policy(tmp_path / "out" / "copied-k0.5")

    def broken(job: ShipJob, run_dir: Path) -> Path:
        raise RuntimeError("no such teacher")

    register_recipe("copy", broken)
    failed = run_ship_jobs([job, ShipJob("paper-uniform", 2, "a2c_lstm", recipe="copy")],
                           tmp_path / "out2", backend="local")
    assert [("no such teacher" in s["error"]) for s in failed] == [True, True]
    assert list((tmp_path / "out2").iterdir()) == []


def test_bad_jobs_are_refused_before_anything_runs(tmp_path, capsys):
    for bad in (dict(preset="paper"), dict(algo="ppo"), dict(recipe="imitation"),
                dict(charge_kj=-1.0)):
        kwargs = dict(preset="paper-uniform", charge_kj=1.0, algo="a2c_lstm") | bad
        with pytest.raises(ValueError, match=next(iter(bad)).split("_")[0]):
            ShipJob(**kwargs)
    job = ShipJob("paper-uniform", 1.0, "a2c_lstm")
    with pytest.raises(ValueError, match="backend"):
        run_ship_jobs([job], tmp_path, backend="dask")
    with pytest.raises(ValueError, match="same policy name"):
        run_ship_jobs([job, ShipJob("paper-uniform", 1, "a2c_lstm", seed=1)], tmp_path)
    assert job.policy_name == "a2c_lstm-paper-uniform-U12-k1"
    assert ShipJob("paper-clustered", 0.5, "drqn").policy_name == "drqn-paper-clustered-U12-k0.5"
    assert ship.recipe_hyperparams("drqn").name == "drqn_recipe.yml"
    assert ship.recipe_hyperparams("recurrent_ppo").name == "recurrent_ppo.yml"
    with pytest.raises(SystemExit):
        _script("ship_policies.py").main(["--preset", "paper-uniform", "--k", "0",
                                          "--algo", "a2c_lstm"])
    assert "--k" in capsys.readouterr().err


@pytest.mark.slow  # Ray: make test-slow installs it and runs this (tests/conftest.py)
def test_ray_backend_trains_and_ships_each_job_as_a_task(tmp_path, local_ray):
    """Two jobs as Ray tasks on a local Ray: A2CLSTM on paper-uniform and DRQN (small replay
    buffer) on paper-clustered, tiny budget; the driver writes each policy and card."""
    small = {"policy_kwargs.lstm_hidden_size": 8, "policy_kwargs.branch_features_dim": 8,
             "policy_kwargs.conv_channels": [4, 4], "learning_starts": 480}
    common = dict(timesteps=2400, n_envs=1, horizon=20, eval_seeds=(9000, 9001),
                  runs_root=str(tmp_path / "runs"))
    jobs = [ShipJob("paper-uniform", 1.0, "a2c_lstm", sets=small, **common),
            ShipJob("paper-clustered", 0.5, "drqn", sets=small | {"buffer_size": 4800},
                    **common)]
    seen = []
    results = run_ship_jobs(jobs, tmp_path / "policies", backend="ray", on_result=seen.append)
    assert [r["error"] for r in results] == [None, None], [r["error"] for r in results]
    assert sorted(r["name"] for r in seen) == sorted(j.policy_name for j in jobs)
    out = tmp_path / "policies"
    assert sorted(p.name for p in out.iterdir()) == sorted(
        f"{j.policy_name}{ext}" for j in jobs for ext in (".json", ".zip"))
    for job, result in zip(jobs, results, strict=True):
        card = read_card(result["card_path"])
        assert card["algo"] == job.algo and card["scenario"]["preset"] == job.preset
        assert card["scenario"]["charge_kj"] == job.charge_kj and card["uav_steps"] >= 2400
        assert card["coverage"]["seeds"] == "9000-9001"
        assert card["deterministic"] is (job.algo == "drqn")  # DRQN acts greedily
        assert Path(result["zip_path"]).read_bytes() == (
            Path(result["run_dir"]) / "model.zip").read_bytes()
        cfg = ScenarioConfig.preset(job.preset, n_uavs=6, charge_kj=job.charge_kj,
                                    horizon=20, obs_own_action=True)
        evaluate(load_policy(result["zip_path"], cfg), cfg, [0])
    # The CLI on the same (already running) Ray.
    rc = _script("ship_policies.py").main(
        ["--preset", "paper-uniform", "--k", "2", "--algo", "a2c_lstm", "--backend", "ray",
         "--runs-root", str(tmp_path / "runs"), "--out", str(tmp_path / "cli"), *TINY])
    assert rc == 0 and (tmp_path / "cli" / "a2c_lstm-paper-uniform-U12-k2.json").is_file()


def test_imitate_recipe_ships_a_dual_clone(tmp_path):
    """--recipe imitate: DAgger from EPG into the dual CNN-LSTM (tiny settings), shipped."""
    rc = _script("ship_policies.py").main(
        ["--preset", "paper-uniform", "--k", "1", "--algo", "a2c_lstm", "--backend", "local",
         "--recipe", "imitate", "--horizon", "20", "--eval-seeds", "9000-9001",
         "--runs-root", str(tmp_path / "runs"), "--out", str(tmp_path / "policies"),
         "--set", "rounds=1", "--set", "n_envs=1", "--set", "epochs_first=1",
         "--set", "epochs=1", "--set", "chunk=10", "--set", "burn_in=2"])
    assert rc == 0
    card = read_card(tmp_path / "policies" / "a2c_lstm-paper-uniform-U12-k1.json")
    assert card["policy_class"].endswith("DualEnergyCnnLstmPolicy")
    assert card["scenario"]["config"]["obs_last_action"] is True
    assert card["command"].startswith("scripts/imitate.py --student dual --teacher epg")
    assert card["warm_start"].startswith("dagger from epg (2 rounds")
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=12, horizon=20)
    assert len(evaluate(load_policy(tmp_path / "policies" / "a2c_lstm-paper-uniform-U12-k1.zip"),
                        cfg, seeds=[1]).records) == 1


def test_imitate_recipe_on_mixed_swarm_sizes_names_and_cards_the_range(tmp_path):
    """--recipe imitate --set n_uavs=[...]: the MLP student trained on fields of several U is
    named by its family and U range, and its card lists the sizes it trained on."""
    job = ShipJob("paper-uniform", 0.5, "maskable_ppo", recipe="imitate",
                  sets={"n_uavs": [4, 8]})
    assert job.policy_name == "mlp_dagger-paper-uniform-U4-8-k0.5"
    assert ShipJob("paper-uniform", 1, "maskable_ppo", recipe="imitate").policy_name == (
        "mlp_dagger-paper-uniform-U12-k1")
    rc = _script("ship_policies.py").main(
        ["--preset", "paper-uniform", "--k", "0.5", "--algo", "maskable_ppo", "--backend",
         "local", "--recipe", "imitate", "--horizon", "20", "--eval-seeds", "9000-9001",
         "--runs-root", str(tmp_path / "runs"), "--out", str(tmp_path / "policies"),
         "--set", "rounds=1", "--set", "n_envs=1", "--set", "epochs_first=1",
         "--set", "epochs=1", "--set", "chunk=10", "--set", "burn_in=2",
         "--set", "n_uavs=[4, 8]"])
    assert rc == 0
    card = read_card(tmp_path / "policies" / "mlp_dagger-paper-uniform-U4-8-k0.5.json")
    assert card["train_n_uavs"] == [4, 8]
    assert card["warm_start"].endswith("at U = 4, 8)")
    assert "--train-n-uavs 4 8" in card["command"]


def test_ship_policy_adds_size_rows_to_a_shipped_card(tmp_path):
    """scripts/ship_policy.py --policy X.zip --n-uavs ...: rows measured through load_policy
    beside EPG, merged into the card; the zip is untouched."""
    src = ROOT / "policies" / "mlp_dagger-paper-uniform-U12-k1"
    for ext in (".zip", ".json"):
        shutil.copy(f"{src}{ext}", tmp_path / f"p{ext}")
    before = (tmp_path / "p.zip").read_bytes()
    mod = _script("ship_policy.py")
    assert mod.main(["--policy", str(tmp_path / "p.zip"), "--n-uavs", "4",
                     "--size-seeds", "9000"]) == 0
    card = read_card(tmp_path / "p.zip")
    before_rows = read_card(f"{src}.json").get("coverage_by_n_uavs") or []
    rows = {r["n_uavs"]: r for r in card["coverage_by_n_uavs"]}
    assert sorted(rows) == sorted({4, *(r["n_uavs"] for r in before_rows)})  # merged
    for old in before_rows:  # the rows at other sizes are kept as they were
        if old["n_uavs"] != 4:
            assert rows[old["n_uavs"]] == old
    row = rows[4]
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4)
    assert row["epg"] == round(evaluate(ship.make_scheduler("epg"), cfg, [9000])
                               .values("coverage_ratio")[0], 4)
    assert 0 < row["coverage"] < 1 and (tmp_path / "p.zip").read_bytes() == before
    with pytest.raises(SystemExit):  # --policy without sizes is refused by name
        mod.main(["--policy", str(tmp_path / "p.zip")])


def test_a_failed_evaluation_leaves_the_shipped_policy_as_it_was(shipped, tmp_path,
                                                                  monkeypatch):
    """ship_run measures in a scratch folder: the zip and card already shipped under the name
    stay byte for byte until the new card has its numbers."""
    _, tmp = shipped
    (run,) = (tmp / "runs").iterdir()
    name = "a2c_lstm-paper-uniform-U12-k1"
    out = tmp_path / "policies"
    shutil.copytree(tmp / "policies", out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise RuntimeError("evaluation crashed")

    monkeypatch.setattr(ship, "evaluate", broken)
    with pytest.raises(RuntimeError, match="evaluation crashed"):
        ship.ship_run(run, name, out, eval_seeds="9000-9001")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no scratch left either
    fresh = tmp_path / "not-yet"
    with pytest.raises(RuntimeError, match="evaluation crashed"):
        ship.ship_run(run, name, fresh, eval_seeds="9000-9001")
    assert not fresh.exists()  # the policy folder appears only with a measured card


def test_a_mixed_u_recipe_cell_measures_its_size_rows_unless_told_otherwise():
    assert size_rows_wanted(None, (4, 40)) == list(MIXED_SIZE_ROWS) == [4, 12, 24, 40]
    assert size_rows_wanted(None, (10, 30)) == [12, 24]  # only sizes inside the span
    assert size_rows_wanted(None, None) == []  # a single-U cell: none
    assert size_rows_wanted([], (4, 40)) == []  # "--sizes" given empty: none
    assert size_rows_wanted([8, 16], None) == [8, 16]

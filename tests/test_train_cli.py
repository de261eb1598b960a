"""uavsb3 train (uavsb3.cli.train): a tiny run of each learner writes a complete run folder;
bad values fail clearly."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch as th
import yaml

from uavsb3.cli import train as train_script
from uavsb3.training.run import apply_sets, load_hyperparams, parse_set

ROOT = Path(__file__).resolve().parents[1]

TINY = ["--n-uavs", "3", "--charge-kj", "2", "--n-envs", "1", "--no-progress",
        "--set", "scenario.horizon=40"]


@pytest.fixture(autouse=True)
def keep_torch_threads():
    n = th.get_num_threads()
    yield
    th.set_num_threads(n)


def test_a2c_lstm_run_folder(tmp_path):
    run = tmp_path / "run"
    rc = train_script.main(["--algo", "a2c_lstm", "--timesteps", "240", "--seed", "3",
                            "--run-dir", str(run), "--checkpoint-freq", "120",
                            "--set", "learning_starts=0", "--set", "buffer_size=6",
                            "--set", "policy_kwargs.lstm_hidden_size=8", *TINY])
    assert rc == 0
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["algo"] == "a2c_lstm" and config["seed"] == 3
    assert config["scenario"]["n_uavs"] == 3 and config["scenario"]["charge_kj"] == 2.0
    assert config["scenario"]["horizon"] == 40
    hp = config["hyperparams"]
    assert hp["buffer_size"] == 6 and hp["learning_starts"] == 0
    assert hp["policy_kwargs"]["lstm_hidden_size"] == 8
    package = load_hyperparams("a2c_lstm", "paper-uniform")
    assert (hp["burn_in"], hp["segment_length"]) == (package["burn_in"],
                                                     package["segment_length"])  # the file's
    assert hp["n_timesteps"] == 240 and hp["n_envs"] == 1
    assert {"torch", "stable_baselines3", "sb3_contrib", "uavsb3"} <= set(config["versions"])
    assert config["command"][0] == "scripts/train.py"
    checkpoints = sorted((run / "checkpoints").glob("model_*_steps.zip"))
    assert [p.name for p in checkpoints] == ["model_120_steps.zip", "model_240_steps.zip"]
    assert list((run / "tb").rglob("events.out.tfevents.*"))
    from uavsb3 import A2CLSTM

    model = A2CLSTM.load(run / "model.zip")
    assert model.num_timesteps == 240
    assert not list(run.rglob("*.tmp"))
    summary = yaml.safe_load((run / "summary.yml").read_text())
    assert summary["num_timesteps"] == 240 and summary["wall_s"] > 0


def test_default_run_dir_name(tmp_path):
    rc = train_script.main(["--algo", "a2c_lstm", "--timesteps", "30", "--seed", "7",
                            "--runs-root", str(tmp_path),
                            "--set", "policy_kwargs.lstm_hidden_size=8",
                            "--set", "buffer_size=6", *TINY])
    assert rc == 0
    (run,) = tmp_path.iterdir()
    assert run.name.startswith("a2c_lstm_paper-uniform_U3_k2_s7_")
    assert (run / "model.zip").is_file()


@pytest.mark.parametrize("algo, sets", [
    ("recurrent_ppo", ["n_steps=16", "batch_size=24", "n_epochs=1"]),
    ("drqn", ["buffer_size=600", "learning_starts=60", "gradient_steps=1"]),
])
def test_other_learners_train(tmp_path, algo, sets):
    run = tmp_path / algo
    args = ["--algo", algo, "--timesteps", "150", "--run-dir", str(run),
            "--set", "policy_kwargs.lstm_hidden_size=8", *TINY]
    for s in sets:
        args += ["--set", s]
    assert train_script.main(args) == 0
    assert (run / "model.zip").is_file() and (run / "config.yml").is_file()
    assert list((run / "checkpoints").glob("*.zip"))
    if algo == "recurrent_ppo":
        from sb3_contrib import RecurrentPPO

        from uavsb3.policies import DualEnergyCnnLstmPolicy

        assert isinstance(RecurrentPPO.load(run / "model.zip").policy, DualEnergyCnnLstmPolicy)


@pytest.mark.parametrize("args, message", [
    (["--set", "no_such_arg=1"], "no_such_arg"),
    (["--set", "scenario.no_such_field=1"], "no_such_field"),
    (["--set", "burn_in=100"], "burn_in"),  # >= segment_length
    (["--set", "novalue"], "key=value"),
    (["--hyperparams", "/nonexistent.yml"], "hyperparams"),
    (["--scenario-yaml", "/nonexistent.yml"], "scenario-yaml"),
])
def test_bad_values_fail_clearly(tmp_path, capsys, args, message):
    rc = train_script.main(["--algo", "a2c_lstm", "--timesteps", "30",
                            "--run-dir", str(tmp_path / "r"), *TINY, *args])
    assert rc == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("args", [
    ["--algo", "ppo2"], ["--algo", "a2c_lstm", "--timesteps", "0"],
    ["--algo", "a2c_lstm", "--n-uavs", "-3"], ["--algo", "a2c_lstm", "--charge-kj", "zero"],
    ["--algo", "a2c_lstm", "--seed", "-1"], ["--algo", "a2c_lstm", "--preset", "moon"],
])
def test_bad_cli_values_exit_2(args, capsys):
    with pytest.raises(SystemExit) as err:
        train_script.main(args)
    assert err.value.code == 2
    assert "error" in capsys.readouterr().err


def test_existing_run_dir_is_not_overwritten(tmp_path):
    run = tmp_path / "r"
    run.mkdir()
    (run / "model.zip").write_bytes(b"keep")
    rc = train_script.main(["--algo", "a2c_lstm", "--timesteps", "30", "--run-dir", str(run),
                            *TINY])
    assert rc == 2
    assert (run / "model.zip").read_bytes() == b"keep"


def test_hyperparameter_files_and_sets():
    for algo in ("a2c_lstm", "recurrent_ppo", "drqn"):
        hp = load_hyperparams(algo, "paper-uniform")
        assert hp["policy"] == "DualEnergyCnnLstmPolicy"
        assert hp["n_timesteps"] == 1_200_000 and isinstance(hp["n_timesteps"], int)
        assert all(not isinstance(v, str) for k, v in hp.items() if k != "policy"), hp
        assert load_hyperparams(algo, "some-custom-scenario") == load_hyperparams(algo)
    hp = load_hyperparams("a2c_lstm", "paper")  # the paper's settings (default: the recipe's)
    assert (hp["learning_rate"], hp["critic_learning_rate"], hp["tau"]) == (1e-3, 2e-3, 0.005)
    assert (hp["batch_size"], hp["segment_length"], hp["burn_in"], hp["buffer_size"]) == (
        8, 20, 5, 400)
    scenario: dict = {}
    apply_sets(hp, scenario, parse_set(["gamma=0.9", "policy_kwargs.n_lstm_layers=2",
                                        "scenario.horizon=50", "learning_rate=1e-4"]))
    assert hp["gamma"] == 0.9 and hp["policy_kwargs"]["n_lstm_layers"] == 2
    assert hp["learning_rate"] == 1e-4  # a float, although YAML 1.1 reads "1e-4" as a string
    assert parse_set(["policy=MlpLstmPolicy"]) == {"policy": "MlpLstmPolicy"}
    assert scenario == {"horizon": 50}
    with pytest.raises(ValueError, match="algo"):
        load_hyperparams("ppo2")


def test_hyperparams_entry_selects_the_paper_settings_and_refuses_a_missing_one(tmp_path,
                                                                               capsys):
    run = tmp_path / "paper"
    rc = train_script.main(["--algo", "a2c_lstm", "--hyperparams-entry", "paper",
                            "--timesteps", "120", "--run-dir", str(run), "--eval-freq", "0",
                            "--set", "learning_starts=0", "--set", "buffer_size=6",
                            "--set", "policy_kwargs.lstm_hidden_size=8", *TINY])
    assert rc == 0
    hp = yaml.safe_load((run / "config.yml").read_text())["hyperparams"]
    assert hp["batch_size"] == 8 and hp["segment_length"] == 20 and hp["n_envs"] == 1
    assert train_script.main(["--algo", "a2c_lstm", "--hyperparams-entry", "nope",
                              "--run-dir", str(tmp_path / "x"), *TINY]) == 2
    assert "hyperparams_entry" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_a_warm_start_teacher_setting_names_the_teacher_on_record(tmp_path, capsys):
    """``--set warm_start.teacher=greedy`` over the recipe's ``--warm-start epg``: greedy
    demonstrates, and the run's config and its card's sentence say greedy, not epg."""
    run = tmp_path / "r"
    rc = train_script.main([
        "--algo", "drqn", "--timesteps", "3", "--run-dir", str(run), "--warm-start", "epg",
        "--hyperparams", str(ROOT / "uavsb3" / "hyperparams" / "drqn_recipe.yml"),
        "--hyperparams-entry", "dqfd", "--set", "warm_start.teacher=greedy",
        "--set", "warm_start.n_envs=1", "--set", "warm_start.pretrain_steps=2",
        "--set", "warm_start.eval_every=2", "--set", "warm_start.eval_seeds=[500]",
        "--set", "policy_kwargs.lstm_hidden_size=8", *TINY])
    assert rc == 0
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["warm_start"]["teacher"] == "greedy"
    assert "teacher" not in config["warm_start"]["settings"]
    record = yaml.safe_load((run / "warm_start.yml").read_text())
    assert record["description"].startswith("DQfD from greedy demonstrations")
    # The DQfD entry's checkpoint_freq 0: no resume pickles for its one-slot learn().
    assert config["checkpoint_freq"] == 0 and not list(run.rglob("*.pkl"))
    assert train_script.main(["--resume", str(run)]) == 2
    assert "trained with checkpoint_freq 0" in capsys.readouterr().err


@pytest.mark.parametrize("setting", ["warm_start.teacher=greedy", "warm_start.pretrain_steps=2"])
def test_a_warm_start_setting_without_a_warm_start_is_an_error(tmp_path, capsys, setting):
    """The recipe's warm_start mapping is read only with ``--warm-start``; a setting the
    user gave without one fails, naming it, before a run folder is written."""
    run = tmp_path / "r"
    rc = train_script.main(["--algo", "drqn", "--timesteps", "3", "--run-dir", str(run),
                            "--hyperparams", str(ROOT / "uavsb3/hyperparams/drqn_recipe.yml"),
                            "--hyperparams-entry", "dqfd", "--set", setting, *TINY])
    assert rc == 2
    assert f"{setting.split('=')[0]}: set, but no warm start" in capsys.readouterr().err
    assert not run.exists()

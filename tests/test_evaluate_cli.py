"""uavsb3 evaluate (uavsb3.cli.evaluate): ``--policy`` (a shipped policy beside EPG, greedy
and the bound at several swarm sizes, CSV out, refusal with the reason) and the
``--scheduler`` mode."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from uavsb3 import A2CLSTM, ScenarioConfig, evaluate, make_vec_env
from uavsb3.cli import evaluate as cli
from uavsb3.core.io import atomic_save_model
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import card_for, load_policy, write_card

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def policy(tmp_path_factory) -> Path:
    """An (untrained) A2CLSTM shipped with its card, trained scenario U = 12, k = 2."""
    folder = tmp_path_factory.mktemp("policies")
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=2.0, horizon=20)
    model = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(cfg, n_envs=1, seed=0),
                    buffer_size=12, seed=0,
                    policy_kwargs=dict(lstm_hidden_size=8, branch_features_dim=8,
                                       conv_channels=(4, 4)))
    path = atomic_save_model(model, folder / "a2c_lstm_test.zip")
    write_card(path, card_for(model, cfg, preset="paper-uniform", command="pytest"))
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_policy_beside_baselines_and_bound_at_several_sizes(policy, tmp_path, capsys):
    out = tmp_path / "eval.csv"
    assert cli.main(["--policy", str(policy), "--n-uavs", "4", "20", "--seeds", "0-1",
                     "--horizon", "15", "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "a2c_lstm_test" in text and "bound" in text and "±" in text
    rows = _rows(out)
    assert [(r["n_uavs"], r["method"]) for r in rows] == [
        (u, m) for u in ("4", "20") for m in ("a2c_lstm_test", "epg", "greedy", "bound")]
    assert {float(r["charge_kj"]) for r in rows} == {2.0}  # the card's k by default
    for u in (4, 20):
        cfg = ScenarioConfig.preset("paper-uniform", n_uavs=u, charge_kj=2.0, horizon=15)
        by = {r["method"]: r for r in rows if r["n_uavs"] == str(u)}
        want = {"a2c_lstm_test": evaluate(load_policy(policy, cfg), cfg, [0, 1]),
                "epg": evaluate(make_scheduler("epg"), cfg, [0, 1]),
                "greedy": evaluate(make_scheduler("greedy"), cfg, [0, 1])}
        for name, res in want.items():
            assert float(by[name]["coverage_ratio_mean"]) == pytest.approx(
                res.values("coverage_ratio").mean(), rel=1e-5)
            assert float(by[name]["residual_energy_ratio_mean"]) == pytest.approx(
                res.values("residual_energy_ratio").mean(), rel=1e-5)
        assert float(by["bound"]["coverage_ratio_mean"]) == pytest.approx(
            np.mean([coverage_upper_bound(cfg, seed=s).value for s in (0, 1)]), rel=1e-5)
        assert by["bound"]["residual_energy_ratio_mean"] == ""


def test_policy_that_does_not_fit_is_refused_with_the_reason(policy, tmp_path, capsys):
    bad = tmp_path / "bad.zip"
    bad.write_bytes(policy.read_bytes())
    card = json.loads(policy.with_suffix(".json").read_text())
    card["observation_space"]["shape"] = [4, 7, 7]
    bad.with_suffix(".json").write_text(json.dumps(card))
    with pytest.raises(SystemExit) as exc:
        cli.main(["--policy", str(bad), "--n-uavs", "4", "--seeds", "0", "--horizon", "5",
                  "--csv", str(tmp_path / "x.csv")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "observation space" in err and "(4, 7, 7)" in err and "(4, 9, 9)" in err
    assert not (tmp_path / "x.csv").exists()


def test_missing_policy_and_bad_values(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["--policy", str(tmp_path / "none.zip")])
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # one mode only
        cli.main(["--policy", "a.zip", "--scheduler", "epg"])


def test_scheduler_mode_at_several_sizes(tmp_path, capsys):
    out = tmp_path / "epg.csv"
    assert cli.main(["--scheduler", "epg-simultaneous", "--n-uavs", "3", "5", "--seeds", "0",
                     "--horizon", "10", "--no-bound", "--csv", str(out)]) == 0
    assert "U=3" in capsys.readouterr().out
    for u in (3, 5):
        rows = _rows(tmp_path / f"epg_U{u}.csv")
        assert rows[0]["n_uavs"] == str(u) and "simultaneous=True" in rows[0]["scheduler"]


@pytest.mark.parametrize("name, shown", [("epg-raster", "decision_order='raster'"),
                                         ("epg-async", "revise_prob=0.85"),
                                         ("epg-lookahead", "gamma=6.0"),
                                         ("epg-lookahead-raster", "gamma=6.0")])
def test_every_epg_variant_is_a_cli_scheduler(tmp_path, name, shown):
    out = tmp_path / "v.csv"
    assert cli.main(["--scheduler", name, "--n-uavs", "4", "--seeds", "0-1", "--horizon",
                     "10", "--no-bound", "--csv", str(out)]) == 0
    rows = _rows(out)
    assert len(rows) == 2 and shown in rows[0]["scheduler"]


def test_a_policy_trained_with_the_own_action_channels_evaluates_on_the_plain_preset(tmp_path):
    # The card's training scenario had obs_own_action: the CLI gives the policy those channels
    # (they change what a UAV sees, not the field or the metrics) instead of refusing it.
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0, horizon=20,
                                obs_own_action=True)
    model = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(cfg, n_envs=1, seed=0),
                    buffer_size=12, seed=0,
                    policy_kwargs=dict(lstm_hidden_size=8, branch_features_dim=8,
                                       conv_channels=(4, 4)))
    path = atomic_save_model(model, tmp_path / "own.zip")
    write_card(path, card_for(model, cfg, preset="paper-uniform", command="pytest"))
    out = tmp_path / "own.csv"
    assert cli.main(["--policy", str(path), "--n-uavs", "4", "--seeds", "0", "--horizon", "10",
                     "--no-bound", "--csv", str(out)]) == 0
    row = next(r for r in _rows(out) if r["method"] == "own")
    want = evaluate(load_policy(path, cfg.replace(n_uavs=4, horizon=10)),
                    cfg.replace(n_uavs=4, horizon=10), [0])
    assert float(row["coverage_ratio_mean"]) == pytest.approx(
        float(np.mean(want.values("coverage_ratio"))), abs=1e-6)

"""The evaluation path: same seeds -> same fields, adapter == hand stepping, summary CI."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from uavsb3 import ScenarioConfig
from uavsb3.cli import evaluate as evaluate_cli
from uavsb3.core.sim import SERVE, UAVSim
from uavsb3.evaluation import (
    METRICS,
    EvaluationResult,
    evaluate,
    mean_ci,
    paired_columns_vs_epg,
    paired_difference,
    parse_seeds,
)
from uavsb3.experiments import baseline_table
from uavsb3.schedulers import (
    AlwaysServeScheduler,
    EPGScheduler,
    GreedyScheduler,
    RandomScheduler,
    SB3Scheduler,
)


def small(**kw) -> ScenarioConfig:
    return ScenarioConfig.preset("paper-clustered", **{"n_uavs": 5, "horizon": 30, **kw})


def test_same_seeds_give_every_method_the_same_fields():
    cfg = small()
    seeds = [3, 11, 4]
    a = evaluate(RandomScheduler(), cfg, seeds)
    b = evaluate(EPGScheduler(), cfg, seeds)
    assert [r.seed for r in a.records] == seeds == [r.seed for r in b.records]
    for ra, rb in zip(a.records, b.records):
        for key in ("row_col", "battery_kj", "demand", "slots"):
            np.testing.assert_array_equal(ra.initial_state[key], rb.initial_state[key])
    # ... and it is the field UAVSim itself draws for that seed (different seeds differ).
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[11])
    np.testing.assert_array_equal(a.records[1].initial_state["demand"], sim.demand[0])
    np.testing.assert_array_equal(a.records[1].initial_state["row_col"], sim.row_col[0])
    assert not np.array_equal(a.records[0].initial_state["slots"],
                              a.records[1].initial_state["slots"])


def test_batching_does_not_change_results():
    cfg = small(n_uavs=4)
    whole = evaluate(GreedyScheduler(), cfg, [0, 1, 2], record_ssl=True)
    split = evaluate(GreedyScheduler(), cfg, [0, 1, 2], record_ssl=True, batch_size=1)
    for ra, rb in zip(whole.records, split.records):
        assert ra.metrics == rb.metrics
        np.testing.assert_array_equal(ra.ssl, rb.ssl)


def test_metrics_come_from_the_simulator():
    """Coverage recomputed from the recorded SSL equals the simulator's coverage ratio."""
    cfg = small()
    res = evaluate(AlwaysServeScheduler(), cfg, [5], record_ssl=True)
    rec = res.records[0]
    total = rec.initial_state["demand"].sum()
    assert rec.ssl.shape == (cfg.horizon,)
    assert rec.coverage_ratio == pytest.approx(rec.ssl.sum() / (cfg.horizon * total))
    assert rec.share_serve == 1.0
    assert set(METRICS) <= set(rec.metrics)


def test_n_episodes_back_to_back():
    cfg = small(n_uavs=3, horizon=10)
    res = evaluate(RandomScheduler(), cfg, [1, 2], n_episodes=2)
    assert [(r.seed, r.episode) for r in res.records] == [(1, 0), (1, 1), (2, 0), (2, 1)]
    again = evaluate(AlwaysServeScheduler(), cfg, [1, 2], n_episodes=2)
    for ra, rb in zip(res.records, again.records):  # later episodes too: same fields
        np.testing.assert_array_equal(ra.initial_state["slots"], rb.initial_state["slots"])


def test_mean_ci_known_numbers():
    mean, lo, hi = mean_ci([1.0, 2.0, 3.0, 4.0])
    half = stats.t.ppf(0.975, 3) * np.std([1, 2, 3, 4], ddof=1) / 2
    assert mean == 2.5
    assert (lo, hi) == pytest.approx((2.5 - half, 2.5 + half))
    # Hand value: t_{0.975,3} = 3.182446, s = 1.290994 -> half-width 2.054.
    assert hi - mean == pytest.approx(2.05426, abs=1e-4)
    assert mean_ci([2.0, 2.0, 2.0]) == (2.0, 2.0, 2.0)
    m, lo1, hi1 = mean_ci([0.7])
    assert m == 0.7 and np.isnan(lo1) and np.isnan(hi1)
    with pytest.raises(ValueError, match="confidence"):
        mean_ci([1, 2], confidence=1.5)


def test_summary_and_csv(tmp_path):
    cfg = small(n_uavs=3, horizon=12)
    res = evaluate(RandomScheduler(), cfg, "0-3")
    assert isinstance(res, EvaluationResult)
    summ = res.summary()
    cov = res.values("coverage_ratio")
    assert summ["coverage_ratio"]["n"] == 4
    assert summ["coverage_ratio"]["mean"] == pytest.approx(cov.mean())
    assert summ["coverage_ratio"]["ci_low"] == pytest.approx(mean_ci(cov)[1])
    path = res.to_csv(tmp_path / "out" / "r.csv")
    lines = path.read_text().splitlines()
    assert len(lines) == 5 and "coverage_ratio" in lines[0] and "scheduler" in lines[0]


def test_parse_seeds_and_bad_input():
    assert parse_seeds("0-3,7") == [0, 1, 2, 3, 7]
    assert parse_seeds(5) == [5]
    assert parse_seeds([2, 1]) == [2, 1]
    with pytest.raises(ValueError, match="seeds"):
        parse_seeds("3-1")
    with pytest.raises(ValueError, match="seeds"):
        parse_seeds("a")
    cfg = small()
    with pytest.raises(ValueError, match="n_episodes"):
        evaluate(RandomScheduler(), cfg, [0], n_episodes=0)
    with pytest.raises(ValueError, match="config"):
        evaluate(RandomScheduler(), {"n_uavs": 3}, [0])
    with pytest.raises(ValueError, match="scheduler"):
        evaluate(object(), cfg, [0])


# --------------------------------------------------------------------------- the SB3 adapter
class _CountingModel:
    """A fake recurrent model: its state counts calls; it checks the episode_start flags."""

    def __init__(self):
        self.starts: list[bool] = []

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        assert episode_start is not None and episode_start.shape == (obs.shape[0],)
        self.starts.append(bool(episode_start.all()))
        count = np.zeros(obs.shape[0], dtype=np.int64) if state is None else state + 1
        if episode_start.all():
            count[:] = 0
        # SERVE for 3 slots, then REST: only reproducible if the state is carried over.
        return np.where(count < 3, SERVE, 0), count


def test_adapter_carries_recurrent_state_and_resets_it():
    cfg = small(n_uavs=3, horizon=8)
    model = _CountingModel()
    res = evaluate(SB3Scheduler(model), cfg, [0, 1], n_episodes=2)
    assert model.starts == ([True] + [False] * 7) * 2
    for rec in res.records:
        assert rec.share_serve == pytest.approx(3 / 8)


def test_adapter_matches_stepping_the_vec_env_by_hand():
    """A real (untrained) SB3 PPO model: evaluate() == predict/step through the VecEnv."""
    from stable_baselines3 import PPO

    from uavsb3.envs.vec_env import make_vec_env

    cfg = small(n_uavs=3, horizon=25)
    venv = make_vec_env(cfg, n_envs=1, seed=7)
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=8, seed=0, device="cpu")
    res = evaluate(SB3Scheduler(model, deterministic=True), cfg, [7])

    venv.seed(7)  # env 0 of the VecEnv resets with seed 7, like env 0 of evaluate()
    obs = venv.reset()
    state, start = None, np.ones(venv.num_envs, dtype=bool)
    for _ in range(cfg.horizon):
        actions, state = model.predict(obs, state=state, episode_start=start,
                                       deterministic=True)
        obs, _, dones, infos = venv.step(actions)
        start = dones
    assert dones.all()
    assert res.records[0].coverage_ratio == pytest.approx(infos[0]["coverage_ratio"])
    assert res.records[0].residual_energy_ratio == pytest.approx(
        infos[0]["residual_energy_ratio"])


def test_adapter_load_roundtrip_and_bad_algo(tmp_path):
    from stable_baselines3 import PPO

    from uavsb3.envs.vec_env import make_vec_env

    cfg = small(n_uavs=2, horizon=10)
    model = PPO("MlpPolicy", make_vec_env(cfg, n_envs=1, seed=0), n_steps=8, batch_size=8,
                seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    loaded = SB3Scheduler.load(tmp_path / "m.zip", algo="ppo", device="cpu")
    a = evaluate(SB3Scheduler(model), cfg, [2]).records[0].metrics
    b = evaluate(loaded, cfg, [2]).records[0].metrics
    assert a == b
    with pytest.raises(ValueError, match="algo"):
        SB3Scheduler.load(tmp_path / "m.zip", algo="nope")
    with pytest.raises(ValueError, match="algo"):  # PPO's MlpPolicy: ambiguous without algo
        SB3Scheduler.load(tmp_path / "m.zip")
    with pytest.raises(ValueError, match="path"):
        SB3Scheduler.load(tmp_path / "missing.zip", algo="ppo")
    with pytest.raises(ValueError, match="model"):
        SB3Scheduler(object())


def test_adapter_evaluates_a_model_in_the_form_it_was_trained_in():
    # A2CLSTM / DRQN take action_masks= in predict whether or not they trained with masks; one
    # trained in the penalty form (use_masks=False) is evaluated unmasked (the slow test's
    # charge check, docs/a2c_lstm.md).
    class Model:
        def __init__(self, use_masks):
            self.use_masks = use_masks

        def predict(self, obs, state=None, episode_start=None, deterministic=False,
                    action_masks=None):
            return np.zeros(len(obs), dtype=np.int64), state

    assert SB3Scheduler(Model(True)).use_masks
    assert SB3Scheduler(Model(None)).use_masks
    assert not SB3Scheduler(Model(False)).use_masks
    assert not SB3Scheduler(Model(True), use_masks=False).use_masks


# --------------------------------------------------------------------------- the CLI


def test_evaluate_cli_writes_csv_and_rejects_bad_input(tmp_path, capsys):
    cli = evaluate_cli
    out = tmp_path / "rows.csv"
    assert cli.main(["--scheduler", "epg", "--preset", "paper-clustered", "--n-uavs", "3",
                     "--seeds", "0-1", "--horizon", "6", "--no-bound", "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "coverage" in text and "residual energy" in text
    assert len(out.read_text().splitlines()) == 3
    with pytest.raises(SystemExit):
        cli.main(["--scheduler", "greedy", "--seeds", "x"])
    with pytest.raises(SystemExit):
        cli.main(["--scheduler", "model"])  # --model missing


def test_baseline_table_script(tmp_path):
    script = baseline_table
    assert script.main(["--seeds", "0-1", "--horizon", "5", "--uavs", "3", "--no-bound",
                        "--out", str(tmp_path)]) == 0
    md = (tmp_path / "baselines.md").read_text()
    assert "python scripts/baseline_table.py" in md and "| paper-clustered | 3 |" in md
    rows = (tmp_path / "baselines.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 4  # header + 2 presets x 4 schedulers


def test_paired_difference_by_hand():
    # Differences 0.1, 0.2, 0.3, 0.4 (a above b on all 4): mean 0.25 with mean_ci's interval;
    # Wilcoxon exact p for 4 positive ranks is 2 / 2**4 = 0.125.
    a, b = [0.5, 0.7, 0.9, 1.1], [0.4, 0.5, 0.6, 0.7]
    got = paired_difference(a, b)
    mean, lo, hi = mean_ci([0.1, 0.2, 0.3, 0.4])
    assert got["mean"] == pytest.approx(mean) and got["ci_lo"] == pytest.approx(lo)
    assert got["ci_hi"] == pytest.approx(hi)
    assert got["wilcoxon_p"] == pytest.approx(0.125) and (got["above"], got["n"]) == (4, 4)
    assert paired_difference([1.0, 2.0], [1.0, 2.0])["wilcoxon_p"] == 1.0
    with pytest.raises(ValueError, match="equally long"):
        paired_difference([1.0, 2.0], [1.0])


def test_paired_columns_vs_epg_round_as_the_tables_print():
    cols = paired_columns_vs_epg([0.5, 0.7, 0.9, 1.1], [0.4, 0.5, 0.6, 0.7])
    mean, lo, hi = mean_ci([0.1, 0.2, 0.3, 0.4])
    assert list(cols) == ["diff_vs_epg", "diff_ci_lo", "diff_ci_hi", "wilcoxon_p",
                          "seeds_above_epg"]
    assert cols["diff_vs_epg"] == round(mean, 4) and cols["diff_ci_lo"] == round(lo, 4)
    assert cols["diff_ci_hi"] == round(hi, 4)
    assert cols["wilcoxon_p"] == 0.12 and cols["seeds_above_epg"] == "4/4"

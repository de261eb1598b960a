"""The rollout over EPG (uavsb3/schedulers/epg_rollout.py) on a tiny scenario: EPG exactly at
top_k = 1, the base rollout equal to EPG's own future, reproducible, read-only, legal."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from uavsb3 import ScenarioConfig, evaluate
from uavsb3.core import UAVSim
from uavsb3.schedulers import EPGScheduler, make_scheduler
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.warm_start import DaggerSettings, dagger, make_teacher

TINY = ScenarioConfig.preset("paper-uniform", n_uavs=3, grid=(6, 6), n_stations=2,
                             horizon=30)
SEEDS = [600, 601, 602]


def snapshot(sim: UAVSim) -> dict[str, np.ndarray]:
    return {name: getattr(sim, name).copy() for name in UAVSim.PER_ENV_ARRAYS}


def play(scheduler, config: ScenarioConfig, seeds: list[int], check=None
         ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Run one episode per seed; ``check(sim, actions)`` after each act. Returns the SSL
    sums and the actions of every slot."""
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=seeds)
    scheduler.reset(len(seeds), seeds=seeds, config=config)
    played = []
    for _ in range(config.horizon):
        actions = scheduler.act(sim.observe(), sim)
        if check is not None:
            check(sim, actions)
        played.append(actions.copy())
        sim.step(actions)
    return sim.ssl_sum.copy(), played


def test_top_k_one_is_epg_exactly():
    planner = EPGRolloutScheduler(horizon=5, top_k=1, gap=None, max_improved=0)
    ssl, acts = play(planner, TINY, SEEDS)
    ssl_epg, acts_epg = play(EPGScheduler(), TINY, SEEDS)
    assert np.array_equal(ssl, ssl_epg)
    assert all(np.array_equal(a, b) for a, b in zip(acts, acts_epg, strict=True))
    cov = evaluate(planner, TINY, SEEDS).values("coverage_ratio")
    assert np.array_equal(cov, evaluate(EPGScheduler(), TINY, SEEDS).values("coverage_ratio"))


def test_the_base_rollout_is_what_epg_collects_in_the_real_env():
    """At every slot the score of EPG's own profile is the SSL the real env then collects
    under EPG over the horizon plus c x the battery it ends with: the copies' EPG is in the
    real one's state (standing profile, safety latch)."""
    H, c = 6, 0.5
    # Clustered demand, small batteries: trips to charge, during which the latch matters.
    config = ScenarioConfig.preset("paper-clustered", n_uavs=5, grid=(6, 6), n_stations=2,
                                   horizon=60, battery_kj=10.0)
    seeds = [600, 601, 602, 603]
    planner = EPGRolloutScheduler(horizon=H, battery_value=c)
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=seeds)
    planner.reset(len(seeds), seeds=seeds, config=config)
    envs, zero = np.arange(len(seeds)), np.zeros(len(seeds), dtype=np.int64)
    ssl, battery, scores = [], [], []
    for t in range(config.horizon):
        base = planner.epg.act(None, sim)
        steps = min(H, config.horizon - t)
        scores.append(planner._score(sim, base, envs, zero, base[:, 0], steps)[1])
        ssl.append(sim.step(base).ssl)
        battery.append(sim.battery.sum(axis=1))
    for t, got in enumerate(scores):
        end = min(t + H, config.horizon)
        assert np.allclose(got, np.sum(ssl[t:end], axis=0) + c * battery[end - 1]), t


def test_same_seed_same_actions_and_an_improving_planner():
    def run(seed):
        planner = EPGRolloutScheduler(horizon=4, top_k=3, gap=None, max_improved=2, seed=seed)
        return play(planner, TINY, SEEDS), planner.stats

    (ssl_a, acts_a), stats = run(0)
    (ssl_b, acts_b), _ = run(0)
    assert np.array_equal(ssl_a, ssl_b)
    assert all(np.array_equal(a, b) for a, b in zip(acts_a, acts_b, strict=True))
    # It did plan, and its choices are not EPG's everywhere: the test can fail.
    assert stats.improved > 0 and stats.rollouts > 0 and stats.changed > 0
    _, acts_epg = play(EPGScheduler(), TINY, SEEDS)
    assert not all(np.array_equal(a, b) for a, b in zip(acts_a, acts_epg, strict=True))


@pytest.mark.parametrize("mode", ["independent", "sequential"])
def test_it_never_writes_to_the_simulator_and_plays_only_legal_actions(mode):
    planner = EPGRolloutScheduler(horizon=4, top_k=3, gap=None, max_improved=2, mode=mode)
    seen = {"slots": 0}

    def check(sim, actions):
        masks = sim.action_masks()
        assert np.take_along_axis(masks, actions[..., None], axis=-1).all()
        seen["slots"] += 1

    sim = UAVSim(TINY, len(SEEDS))
    sim.reset(seeds=SEEDS)
    planner.reset(len(SEEDS), seeds=SEEDS, config=TINY)
    for _ in range(TINY.horizon):
        before = snapshot(sim)
        actions = planner.act(sim.observe(), sim)
        after = snapshot(sim)
        assert all(np.array_equal(before[k], after[k]) for k in before)
        check(sim, actions)
        sim.step(actions)
    assert seen["slots"] == TINY.horizon and planner.stats.improved > 0


def test_gap_zero_plans_on_ties_only_and_the_cap_holds():
    planner = EPGRolloutScheduler(horizon=3, top_k=3, gap=0.0, max_improved=1)
    counts = []

    def check(sim, actions):
        counts.append(planner.last_improved.sum(axis=1).max())

    play(planner, TINY, SEEDS, check)
    assert max(counts) == 1
    assert 0 < planner.stats.improved <= planner.stats.uncertain < planner.stats.decisions


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"top_k": 0}, "top_k"), ({"horizon": 0}, "horizon"),
    ({"battery_value": -1.0}, "battery_value"), ({"gap": -0.5}, "gap"),
    ({"max_improved": -1}, "max_improved"), ({"mode": "greedy"}, "mode"),
    ({"epg": EPGScheduler(simultaneous=True, revise_prob=0.5)}, "epg"),
    ({"epg": "epg"}, "epg"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        EPGRolloutScheduler(**kwargs)


def test_make_scheduler_builds_it_and_it_wants_the_simulator():
    planner = make_scheduler("epg_rollout", horizon=3, top_k=2)
    assert isinstance(planner, EPGRolloutScheduler)
    planner.reset(1, seeds=[0], config=TINY)
    with pytest.raises(ValueError, match="full_state"):
        planner.act(None, None)


def test_the_table_command_measures_it_against_epg(monkeypatch, tmp_path):
    """``uavsb3 table rollout --base epg``: the planner it builds from its options, one row
    with EPG as the base, ``--gap all``; ``evaluate`` is replaced (no episode is played)."""
    from uavsb3.experiments import rollout_table

    seen = []

    class Result:
        def __init__(self, values):
            self._values = np.asarray(values)

        def values(self, metric):
            assert metric == "coverage_ratio"
            return self._values

    def fake_evaluate(scheduler, config, seeds):
        seen.append((scheduler, config.n_uavs))
        planned = isinstance(scheduler, EPGRolloutScheduler)
        return Result([0.5, 0.6, 0.7] if planned else [0.4, 0.5, 0.5])

    monkeypatch.setattr(rollout_table, "evaluate", fake_evaluate)
    out = tmp_path / "epg_rollout"
    assert rollout_table.main(["--base", "epg", "--presets", "paper-uniform", "--n-uavs", "24",
                               "--seeds", "1-3", "--battery-value", "2.5", "--horizon", "7",
                               "--top-k", "3", "--max-improved", "2", "--gap", "all",
                               "--mode", "sequential", "--out", str(out)]) == 0
    planner = next(s for s, _ in seen if isinstance(s, EPGRolloutScheduler))
    assert (planner.horizon, planner.top_k, planner.max_improved, planner.gap,
            planner.mode, planner.battery_value) == (7, 3, 2, None, "sequential", 2.5)
    assert {u for _, u in seen} == {24}
    with out.with_suffix(".csv").open() as f:
        (row,) = list(csv.DictReader(f))
    assert (row["base"], row["continuation"], row["epg_coverage"]) == (
        "epg", "EPG, every UAV", "0.4667")
    assert float(row["diff_vs_epg"]) == pytest.approx(0.1333, abs=1e-4)
    assert "| `epg` |" in out.with_suffix(".md").read_text()
    with pytest.raises(SystemExit):  # argparse refuses a negative --gap
        rollout_table.main(["--base", "epg", "--gap", "-1", "--out", str(out)])


def test_dagger_labels_a_student_with_the_rollout_over_epg():
    # A rule teacher by name: DAgger's labels are the planner's executed actions, and it is
    # told the student's executed ones (observe_executed) in the rounds the student drives.
    policy = build_student("mlp", student_config(TINY), seed=0).policy
    history = dagger(policy, student_config(TINY), "epg_rollout",
                     DaggerSettings(rounds=1, n_envs=2, epochs_first=1, epochs=1, seed=3,
                                    chunk=10, burn_in=0))
    assert isinstance(make_teacher("epg_rollout"), EPGRolloutScheduler)
    assert [h["round"] for h in history] == [0, 1]
    assert history[1]["chunks"] > history[0]["chunks"] > 0


@pytest.mark.parametrize("mode", ["independent", "sequential"])
def test_the_advantages_are_each_improved_uavs_scores_about_their_mean(mode):
    """Every improved UAV's candidates (EPG's action among them) carry its score minus the
    mean score of that UAV's candidates; the executed action is the best scored one when it
    changed; nothing else has an advantage."""
    epg_actions = {}

    class RecordingEPG(EPGScheduler):  # the real env's EPG profile (the copies' EPGs differ)
        def act(self, obs, full_state):
            out = super().act(obs, full_state)
            if self is planner.epg:
                epg_actions["last"] = out.copy()
            return out

    planner = EPGRolloutScheduler(horizon=4, top_k=3, gap=None, max_improved=2, mode=mode,
                                  epg=RecordingEPG())
    seen = {"changed": 0, "improved": 0}

    def check(sim, actions):
        adv = planner.last_advantages.reshape(*actions.shape, -1)
        has = ~np.isnan(adv)
        assert np.array_equal(has.any(-1), planner.last_improved)
        rows = has.any(-1)
        assert np.allclose(np.nansum(adv[rows], -1), 0.0, atol=1e-3)
        assert (has.sum(-1)[rows] >= 2).all()  # EPG's action and at least one other
        assert np.take_along_axis(sim.action_masks(), has.argmax(-1)[..., None], -1).all()
        # Where the planner changed EPG's action, it took a best-scored candidate.
        base = epg_actions["last"]
        moved = actions != base
        best = np.where(has, adv, -np.inf).max(-1)
        took = np.take_along_axis(np.where(has, adv, -np.inf), actions[..., None], -1)[..., 0]
        assert np.allclose(took[moved], best[moved], atol=1e-4)
        # EPG's action is a candidate of every improved UAV.
        assert np.take_along_axis(has, base[..., None], -1)[..., 0][rows].all()
        seen["changed"] += int(moved.sum())
        seen["improved"] += int(rows.sum())

    play(planner, TINY, SEEDS, check)
    assert seen["improved"] > 0 and seen["changed"] > 0  # the test can fail


def test_top_k_one_leaves_no_advantage():
    planner = EPGRolloutScheduler(horizon=3, top_k=1)
    play(planner, TINY, SEEDS[:1])
    assert planner.last_advantages.shape == (TINY.n_uavs, 11)
    assert np.isnan(planner.last_advantages).all()

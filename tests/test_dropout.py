"""UAV drop-out: ``ScenarioConfig.failures`` fails UAVs mid-episode; a failed
UAV stops acting, serving and charging, its mask is REST only, and the metrics stay defined."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import SILENT, hand_sim
from hypothesis import given
from hypothesis import strategies as st
from reference import reference_slot
from test_properties import scenarios

from uavsb3 import ScenarioConfig
from uavsb3.core import UAVSim
from uavsb3.core.sim import CHARGE, REST, SERVE
from uavsb3.experiments import dropout as dropout_module

ROOT = Path(__file__).resolve().parents[1]
E_ = 5  # FLY E


def step(sim: UAVSim, *actions: int):
    return sim.step(np.array([actions]))


def test_failed_uav_stops_serving_moving_and_charging():
    # UAV 0 fails at slot 2. It serves (d=1 cell) in slots 0-1, then nothing happens to it.
    sim = hand_sim([(3, 3), (0, 0)], {(3, 3): 1}, stations=[(0, 0, 1)], battery=0.5,
                   rewards=SILENT, failures={"slots": [2], "uavs": [0]})
    assert not sim.failed.any()
    res = step(sim, SERVE, CHARGE)
    assert res.served[0, 0] and res.charged[0, 1] and res.ssl[0] == 1
    step(sim, SERVE, REST)
    assert sim.failed[0].tolist() == [True, False]
    masks = sim.action_masks()[0, 0]
    assert masks.tolist() == [True] + [False] * 10
    b, pos = sim.battery[0, 0], sim.row_col[0, 0].copy()
    for action in (SERVE, E_, CHARGE, SERVE):
        res = step(sim, action, REST)
        assert not (res.served[0, 0] or res.moved[0, 0] or res.charged[0, 0])
        assert not (res.no_energy[0, 0] or res.off_grid[0, 0] or res.charge_fail[0, 0])
        assert res.rewards[0, 0] == 0.0 and res.ssl[0] == 0
        assert sim.battery[0, 0] == b and np.array_equal(sim.row_col[0, 0], pos)
    assert sim.action_masks()[0, 1, SERVE]  # the other UAV is unaffected


def test_failed_uav_does_not_take_a_charging_slot():
    # Both on a one-slot station, both CHARGE; UAV 1 is down from slot 0, so UAV 0 charges
    # whatever the turn order.
    for seed in range(6):
        cfg = dict(failures={"slots": [0], "uavs": [1]})
        sim = hand_sim([(0, 0), (0, 0)], {}, stations=[(0, 0, 1)], battery=0.5, **cfg)
        sim.reset(seeds=[seed])
        res = step(sim, CHARGE, CHARGE)
        assert res.charged[0].tolist() == [True, False]
        assert not res.charge_fail[0].any()


def test_metrics_count_working_uavs_only():
    sim = hand_sim([(3, 3), (3, 3)], {(3, 3): 1}, horizon=4, rewards=SILENT,
                   failures={"slots": [2], "uavs": [1]})
    for _ in range(4):
        step(sim, SERVE, SERVE)
    m = sim.episode_metrics(0)
    assert m["failed_uavs"] == 1 and m["failed_uav_slots"] == 2
    # 6 working UAV-slots, all SERVE: shares over them.
    assert m["share_serve"] == 1.0 and m["share_rest"] == 0.0
    # Residual energy over working UAV-slots: UAV 0 after slots 1-4, UAV 1 after slots 1-2.
    working = [199, 199, 198, 198, 197, 196]
    assert m["residual_energy_ratio"] == pytest.approx(np.mean(working) / 200)
    assert m["coverage_ratio"] == 1.0


def test_everyone_down_keeps_metrics_defined():
    sim = hand_sim([(1, 1), (2, 2)], {(1, 1): 1}, horizon=3, failures={"rate": 1.0})
    for _ in range(3):
        step(sim, SERVE, SERVE)
    m = sim.episode_metrics(0)
    assert m["failed_uavs"] == 2 and m["failed_uav_slots"] == 6
    assert m["coverage_ratio"] == 0.0 and m["residual_energy_ratio"] == 0.0
    assert all(m[k] == 0.0 for k in ("share_rest", "share_serve", "share_charge", "share_fly"))
    assert all(np.isfinite(v) for v in m.values())


@pytest.mark.parametrize("fraction, expected", [(0.1, 1), (0.25, 3), (0.5, 6), (1.0, 12)])
def test_fraction_at_slot_draw(fraction, expected):
    cfg = ScenarioConfig.preset("paper-uniform", horizon=20,
                                failures={"at_slot": 10, "fraction": fraction})
    sim = UAVSim(cfg, 3)
    sim.reset(seeds=[0, 1, 2])
    assert ((sim.fail_slot < cfg.horizon).sum(axis=1) == expected).all()
    assert set(sim.fail_slot[sim.fail_slot < cfg.horizon].tolist()) == {10}
    again = UAVSim(cfg, 3)
    again.reset(seeds=[0, 1, 2])
    assert np.array_equal(sim.fail_slot, again.fail_slot)  # seeded


def test_failures_keep_every_earlier_draw():
    """The failure schedule is drawn after everything else: the same seed gives the same
    field, cells, batteries and turn order with or without failures."""
    base = ScenarioConfig.preset("paper-clustered", n_uavs=6, horizon=30, initial_battery="random")
    for failures in ({"at_slot": 5, "fraction": 0.5}, {"rate": 0.2},
                     {"slots": [1, 3], "uavs": [4, 0]}):
        a, b = UAVSim(base, 2), UAVSim(base.replace(failures=failures), 2)
        a.reset(seeds=[7, 8])
        b.reset(seeds=[7, 8])
        for name in ("row_col", "battery", "demand", "slots", "turn_key"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        # Until the first failure the two play identically.
        first = int(b.fail_slot.min())
        rng = np.random.default_rng(0)
        for _ in range(min(first, 30)):
            acts = rng.integers(0, 11, size=(2, 6))
            ra, rb = a.step(acts), b.step(acts)
            assert np.array_equal(ra.rewards, rb.rewards)
        assert np.array_equal(a.battery, b.battery)


def test_rate_draws_geometric_failure_slots():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=200, horizon=1000,
                                failures={"rate": 0.01})
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[0])
    slots = sim.fail_slot[0]
    assert slots.min() >= 0
    # P(fail by slot 99) = 1 - 0.99**100 = 0.634; 200 UAVs: well within 0.5..0.77.
    assert 0.5 < (slots < 100).mean() < 0.77
    none = UAVSim(cfg.replace(failures={"rate": 0.0}), 1)
    none.reset(seeds=[0])
    assert (none.fail_slot >= cfg.horizon).all()


def test_config_round_trip_and_faces(tmp_path):
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=6,
                                failures={"slots": [0, 2], "uavs": [3, 1]})
    assert ScenarioConfig.from_dict(cfg.to_dict()) == cfg
    assert hash(cfg) == hash(ScenarioConfig.from_dict(cfg.to_dict()))
    path = tmp_path / "s.yml"
    cfg.to_yaml(path)
    assert ScenarioConfig.from_yaml(path) == cfg
    json.dumps(cfg.to_dict())
    from uavsb3 import make_vec_env, parallel_env

    env = parallel_env(cfg)
    _, infos = env.reset(seed=0)
    assert infos["uav_3"]["action_mask"].tolist() == [1] + [0] * 10
    for backend in ("native", "supersuit"):
        venv = make_vec_env(cfg, n_envs=1, backend=backend, seed=0)
        venv.reset()
        masks = np.stack(venv.env_method("action_masks"))
        assert masks[3].tolist() == [True] + [False] * 10 and masks[0, SERVE]


@st.composite
def failing_scenarios(draw):
    cfg, seed, actions = draw(scenarios())
    U, T = cfg.n_uavs, cfg.horizon
    kind = draw(st.sampled_from(["explicit", "fraction", "rate"]))
    if kind == "explicit":
        uavs = draw(st.lists(st.integers(0, U - 1), min_size=1, max_size=U, unique=True))
        slots = [draw(st.integers(0, T - 1)) for _ in uavs]
        failures = {"slots": slots, "uavs": uavs}
    elif kind == "fraction":
        failures = {"at_slot": draw(st.integers(0, T - 1)),
                    "fraction": draw(st.sampled_from([0.0, 0.1, 0.25, 0.5, 1.0]))}
    else:
        failures = {"rate": draw(st.sampled_from([0.0, 0.05, 0.3, 1.0]))}
    return cfg.replace(failures=failures), seed, actions


@given(failing_scenarios())
def test_failed_uavs_never_act_and_the_rest_follow_the_rules(case):
    """Failed UAVs never serve, charge or move, keep their battery and cell, earn nothing and
    see only REST; the slot is the reference's with their actions replaced by REST."""
    cfg, seed, actions = case
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    for a in actions:
        down = sim.failed[0].copy()
        masks = sim.action_masks()[0]
        assert (masks[down, 0]).all() and not masks[down, 1:].any()
        before = (sim.row_col[0].copy(), sim.battery[0].copy())
        ref = reference_slot(cfg, *before, sim.demand[0], sim.slots[0],
                             np.where(down, REST, a), sim.turn_rank()[0])
        res = sim.step(a[None])
        assert not (res.served[0, down].any() or res.charged[0, down].any()
                    or res.moved[0, down].any())
        assert np.array_equal(sim.battery[0, down], before[1][down])
        assert np.array_equal(sim.row_col[0, down], before[0][down])
        assert np.array_equal(sim.row_col[0], ref[0])
        assert np.allclose(sim.battery[0], ref[1])
        assert np.allclose(res.rewards[0], ref[2])
        assert np.array_equal(res.z[0], ref[3])
        assert np.array_equal(sim.chargers_last[0], ref[5])
    m = sim.episode_metrics(0)
    assert all(np.isfinite(v) for v in m.values())
    assert 0.0 <= m["residual_energy_ratio"] <= 1.0
    shares = sum(m[k] for k in ("share_rest", "share_serve", "share_charge", "share_fly"))
    assert abs(shares - (1.0 if m["failed_uav_slots"] < cfg.n_uavs * cfg.horizon else 0.0)
               ) < 1e-9


def test_epg_leaves_failed_uavs_out():
    from uavsb3.schedulers import make_scheduler

    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=8,
                                failures={"at_slot": 0, "fraction": 0.5})
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[0, 1])
    epg = make_scheduler("epg")
    epg.reset(2, [0, 1], cfg)
    for _ in range(8):
        a = epg.act(sim.observe(), sim)
        assert (a[sim.failed] == REST).all()
        sim.step(a)


def _script():
    return dropout_module


def test_dropout_script(tmp_path):
    import torch as th
    from sb3_contrib import RecurrentPPO

    from uavsb3 import make_vec_env
    from uavsb3.core.io import atomic_save_model
    from uavsb3.policies import DualEnergyCnnLstmPolicy
    from uavsb3.schedulers.card import card_for, write_card

    th.manual_seed(0)
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=12)
    model = RecurrentPPO(DualEnergyCnnLstmPolicy, make_vec_env(config, seed=0), n_steps=4,
                         batch_size=8, policy_kwargs=dict(lstm_hidden_size=4,
                                                          branch_features_dim=4,
                                                          conv_channels=(2, 2)))
    policies = tmp_path / "policies"
    write_card(atomic_save_model(model, policies / "tiny.zip"),
               card_for(model, config, preset="paper-uniform", command="test"))
    (policies / "broken.json").write_text("{}")
    out = tmp_path / "res" / "dropout"
    assert _script().main(["--n-uavs", "4", "--horizon", "12", "--seeds", "0-1",
                           "--policies", str(policies), "--out", str(out)]) == 0
    md = (tmp_path / "res" / "dropout.md").read_text()
    assert "python scripts/dropout.py" in md and "`broken` skipped" in md
    rows = (tmp_path / "res" / "dropout.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 * 3  # tiny, epg, greedy x 0 %, 10 %, 25 %
    assert "| tiny | 25% | 1 |" in md  # round(0.25 * 4) = 1 UAV
    assert _script().main(["--n-uavs", "4", "--horizon", "12", "--seeds", "0",
                           "--policies", str(tmp_path / "none"), "--out", str(out)]) == 0
    assert "no shipped policy" in (tmp_path / "res" / "dropout.md").read_text()

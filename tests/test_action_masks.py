"""Action masks (docs/obs.md §8) on hand-built scenarios, their agreement with the rules of
§5, the faces that expose them, and the energy potential term of RewardConfig."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import SILENT, hand_sim
from hypothesis import given
from hypothesis import strategies as st
from sb3_contrib.common.maskable.utils import get_action_masks
from test_properties import scenarios

from uavsb3 import RewardConfig, ScenarioConfig, make_vec_env, parallel_env
from uavsb3.core import UAVSim
from uavsb3.core.sim import CHARGE, REST, SERVE

N, NE, E, SE, S, SW, W, NW = range(3, 11)


def masks_of(sim: UAVSim) -> np.ndarray:
    m = sim.action_masks()
    assert m.shape == (sim.n_envs, sim.n_uavs, 11) and m.dtype == bool
    return m[0]


def test_rest_is_always_valid_and_a_full_uav_in_the_middle_may_serve_and_fly_anywhere():
    m = masks_of(hand_sim([(3, 3)], {(3, 3): 2}))[0]
    assert m[REST] and m[SERVE] and m[3:].all()
    assert not m[CHARGE]  # no station at (3, 3)


def test_fly_off_the_field_is_masked_in_a_corner_and_on_an_edge():
    corner, edge = masks_of(hand_sim([(0, 6), (6, 3)]))
    # (0, 6): row 0 forbids N, NE, NW; col 6 (last) forbids NE, E, SE.
    assert [corner[a] for a in (N, NE, E, SE, S, SW, W, NW)] == [0, 0, 0, 0, 1, 1, 1, 0]
    # (6, 3): last row forbids SE, S, SW.
    assert [edge[a] for a in (N, NE, E, SE, S, SW, W, NW)] == [1, 1, 1, 0, 0, 0, 1, 1]


def test_serve_and_fly_need_their_energy_charge_needs_a_station_and_room():
    # battery fraction 0.004 of 200 kJ = 0.8 kJ < serve_kj = fly_kj = 1.
    low = masks_of(hand_sim([(0, 0), (3, 3)], battery=0.004))
    assert not low[:, SERVE].any() and not low[:, 3:].any() and low[:, REST].all()
    assert low[0, CHARGE] and not low[1, CHARGE]  # station (0, 0, 2) only under UAV 0
    full = masks_of(hand_sim([(0, 0)], battery=1.0))
    assert not full[0, CHARGE]  # b = b_max: charging cannot add anything


def test_charge_stays_valid_at_a_station_whose_slots_are_taken_contention_still_fails_it():
    sim = hand_sim([(0, 0)] * 3, stations=((0, 0, 1),), battery=0.5)
    assert masks_of(sim)[:, CHARGE].all()
    res = sim.step(np.array([[CHARGE, CHARGE, CHARGE]]))
    assert res.charged.sum() == 1 and res.charge_fail.sum() == 2
    assert masks_of(sim)[:, CHARGE].all()  # the UAV cannot know who takes the slot next


def test_masks_follow_the_state_after_a_step():
    sim = hand_sim([(0, 1)], battery=0.5)
    assert not masks_of(sim)[0, CHARGE]
    sim.step(np.array([[W]]))  # onto the station at (0, 0)
    m = masks_of(sim)[0]
    assert m[CHARGE] and not m[W] and not m[N]


@given(scenarios(), st.integers(0, 2**31 - 1))
def test_masked_actions_are_exactly_those_that_cannot_take_effect(case, action_seed):
    """Every slot, a random valid action never earns no_energy or off_grid and a CHARGE only
    fails by contention; every invalid action fails (docs/obs.md §8 against the rules of §5)."""
    cfg, seed, _ = case
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    rng = np.random.default_rng(action_seed)
    for _ in range(cfg.horizon):
        m = sim.action_masks()[0]
        a = rng.integers(0, 11, size=cfg.n_uavs)
        valid = m[np.arange(cfg.n_uavs), a]
        slots_free_before = sim.slots[0].copy()
        res = sim.step(a[None])
        failed = res.no_energy[0] | res.off_grid[0]
        assert not (failed & valid).any()
        charge = a == CHARGE
        assert not (charge & ~valid & res.charged[0]).any()  # an invalid CHARGE never works
        # A valid CHARGE fails only where more eligible chargers than slots shared the cell.
        for u in np.flatnonzero(charge & valid & res.charge_fail[0]):
            cell = sim.cell[0, u] if not res.moved[0, u] else None
            assert cell is not None and slots_free_before[cell] > 0
            same = (sim.cell[0] == cell) & charge & valid
            assert same.sum() > slots_free_before[cell]
        invalid_move_or_serve = ~valid & ((a == SERVE) | (a >= 3))
        assert (failed[invalid_move_or_serve]).all()


@given(scenarios(), st.integers(0, 2**31 - 1))
def test_a_masked_policy_never_takes_an_invalid_action(case, action_seed):
    cfg, seed, _ = case
    sim = UAVSim(cfg, 1)
    sim.reset(seeds=[seed])
    rng = np.random.default_rng(action_seed)
    for _ in range(cfg.horizon):
        m = sim.action_masks()[0]
        a = np.array([rng.choice(np.flatnonzero(row)) for row in m])
        res = sim.step(a[None])
        assert not (res.no_energy | res.off_grid).any()


@pytest.mark.parametrize("backend", ["native", "supersuit"])
def test_vec_envs_answer_sb3_contribs_get_action_masks(backend):
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=4, initial_battery=0.5)
    venv = make_vec_env(cfg, n_envs=2, backend=backend, seed=1)
    venv.reset()
    for _ in range(6):  # crosses an auto-reset at slot 4
        masks = get_action_masks(venv)
        assert masks.shape == (6, 11)
        sims = ([venv.sim] if backend == "native"
                else [v.par_env.unwrapped.sim for v in venv.venv.vec_envs])
        assert np.array_equal(masks, np.concatenate([s.action_masks().reshape(-1, 11)
                                                     for s in sims]))
        _, _, _, infos = venv.step(np.zeros(6, dtype=np.int64))
        assert np.array_equal(np.stack([i["action_mask"] for i in infos]),
                              get_action_masks(venv))


def test_pettingzoo_infos_carry_the_masks_from_reset_on():
    env = parallel_env(ScenarioConfig(n_uavs=2, horizon=3, initial_positions=[(0, 0), (5, 5)]))
    _, infos = env.reset(seed=0)
    assert infos["uav_0"]["action_mask"].tolist()[3:] == [0, 0, 1, 1, 1, 0, 0, 0]
    _, _, _, _, infos = env.step({"uav_0": SE, "uav_1": REST})
    assert infos["uav_0"]["action_mask"].tolist()[3:] == [1] * 8
    assert infos["uav_1"]["action_mask"].dtype == np.int8


def test_energy_potential_pays_lambda_per_b_max_for_each_kilojoule_discounted_by_gamma():
    lam, gamma = 400.0, 0.9
    rewards = RewardConfig(fly=0.0, off_grid=0.0, no_energy=0.0, charge=0.0, charge_fail=0.0,
                           energy_potential=lam, shaping_gamma=gamma)
    sim = hand_sim([(0, 0), (3, 3), (5, 5)], battery=0.5, rewards=rewards)
    res = sim.step(np.array([[CHARGE, SERVE, REST]]))
    # Phi = lam * b / 200: charge 100 -> 101, serve 100 -> 99 (alone: no service pay), rest.
    expected = [lam / 200 * (gamma * 101 - 100), lam / 200 * (gamma * 99 - 100),
                lam / 200 * (gamma * 100 - 100)]
    assert np.allclose(res.rewards[0], expected)
    plain = hand_sim([(0, 0)], battery=0.5, rewards=SILENT)
    assert plain.step(np.array([[CHARGE]])).rewards[0, 0] == 0.0


def test_energy_potential_with_gamma_one_telescopes_over_an_episode():
    rewards = RewardConfig(fly=0.0, off_grid=0.0, no_energy=0.0, charge=0.0, charge_fail=0.0,
                           energy_potential=200.0)
    sim = hand_sim([(0, 0)], battery=0.5, rewards=rewards, horizon=6)
    total = sum(sim.step(np.array([[a]])).rewards[0, 0]
                for a in (CHARGE, CHARGE, E, SERVE, REST, CHARGE))
    assert total == pytest.approx(sim.battery[0, 0] - 100.0)  # lam/b_max = 1 per kJ


@pytest.mark.parametrize("bad", [{"energy_potential": -1.0}, {"shaping_gamma": 0.0},
                                 {"shaping_gamma": 1.5}])
def test_bad_shaping_fields_are_refused_by_name(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=f"rewards.{name}"):
        RewardConfig(**bad)
    assert RewardConfig.paper() == RewardConfig()


def test_native_vec_env_computes_the_masks_once_per_step_for_infos_and_env_method(monkeypatch):
    """One ``UAVSim.action_masks`` call per step serves the infos' ``action_mask``,
    ``action_masks()`` and ``env_method("action_masks")``, also across an auto-reset (where
    they are the new episode's masks)."""
    calls = []
    original = UAVSim.action_masks

    def counted(sim):
        calls.append(1)
        return original(sim)

    monkeypatch.setattr(UAVSim, "action_masks", counted)
    # 3 kJ batteries, always SERVE: SERVE is masked at slot 3, valid again after the reset
    # that follows the truncation at slot 4.
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=4, battery_kj=3.0)
    venv = make_vec_env(cfg, n_envs=2, seed=1)
    venv.reset()
    assert calls == []  # computed on first use only
    first = get_action_masks(venv)
    assert np.array_equal(venv.action_masks(), first) and len(calls) == 1
    assert np.array_equal(first, original(venv.sim).reshape(6, 11))
    serve = []
    for step in range(1, 7):
        calls.clear()
        _, _, dones, infos = venv.step(np.full(6, SERVE))
        from_infos = np.stack([info["action_mask"] for info in infos])
        from_method = np.stack(venv.env_method("action_masks"))
        direct = venv.action_masks()
        assert len(calls) == 1, f"step {step}: {len(calls)} mask computations"
        assert from_infos.dtype == np.int8 and direct.dtype == bool
        assert np.array_equal(from_infos, direct) and np.array_equal(from_method, direct)
        assert np.array_equal(venv.env_method("action_masks", indices=[4])[0], direct[4])
        # The state the next action is taken in (after an auto-reset, the new episode's).
        assert np.array_equal(direct, original(venv.sim).reshape(6, 11))
        assert dones.all() == (step == 4)
        serve.append(direct[:, SERVE].tolist())
        if step == 4:
            assert all("terminal_observation" in info for info in infos)
    assert serve == [[True] * 6, [True] * 6, [False] * 6, [True] * 6, [True] * 6, [True] * 6]
    calls.clear()
    venv.reset()
    venv.action_masks()
    venv.env_method("action_masks")
    assert len(calls) == 1  # a reset invalidates the step's masks

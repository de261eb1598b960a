"""research/probes/teacher_noise.py and clone_disagreement.py do what their docs say."""

from __future__ import annotations

import numpy as np
import pytest
from probe import ROOT, load_probe

from uavsb3 import ScenarioConfig, evaluate
from uavsb3.schedulers import EPGScheduler

CARD = str(ROOT / "policies" / "mlp_dagger-paper-uniform-U12-k1.zip")


def _module():
    return load_probe("teacher_noise")


class _Constant:
    """A teacher that always chooses ``action``."""

    def __init__(self, action: int) -> None:
        self.action = action

    def reset(self, n_envs, seeds=None, config=None):
        self.n_envs = n_envs

    def act(self, obs, full_state):
        return np.full(full_state.masks.shape[:2], self.action)


class _Sim:
    """Only what the wrapper reads: the action masks."""

    def __init__(self, masks: np.ndarray) -> None:
        self.masks = masks

    def action_masks(self) -> np.ndarray:
        return self.masks


def _masks(n_envs=2, n_uavs=3) -> np.ndarray:
    masks = np.zeros((n_envs, n_uavs, 11), dtype=bool)
    masks[..., [0, 1, 3]] = True  # REST, SERVE, one FLY
    masks[0, 0, [1, 3]] = False  # UAV 0 of env 0 can only REST
    return masks


def test_without_errors_the_teacher_is_unchanged():
    config = ScenarioConfig.preset("paper-uniform", n_uavs=4, charge_kj=1.0).replace(horizon=60)
    noisy = _module().NoisyTeacher(EPGScheduler(), 0.0, "random")
    clean = evaluate(EPGScheduler(), config, [3, 4]).values("coverage_ratio")
    assert np.array_equal(evaluate(noisy, config, [3, 4]).values("coverage_ratio"), clean)
    assert noisy.errors == 0 and noisy.decisions == 2 * 4 * 60


def test_a_random_error_is_another_allowed_action():
    mod = _module()
    noisy = mod.NoisyTeacher(_Constant(0), 1.0, "random")
    noisy.reset(2, seeds=[1, 2])
    sim = _Sim(_masks())
    actions = noisy.act(None, sim)
    assert actions[0, 0] == 0  # nothing else is allowed: no error, and none counted
    rest = np.ones_like(actions, dtype=bool)
    rest[0, 0] = False
    assert np.all(actions[rest] != 0) and np.all(sim.masks[np.arange(2)[:, None],
                                                            np.arange(3), actions])
    assert noisy.errors == 5


def test_a_stale_error_repeats_the_previous_allowed_action():
    mod = _module()
    noisy = mod.NoisyTeacher(_Constant(1), 1.0, "stale")
    noisy.reset(2, seeds=[1, 2])
    masks = _masks()
    first = noisy.act(None, _Sim(masks))  # no previous action yet: the teacher's stands
    assert np.all(first[masks[..., 1]] == 1) and noisy.errors == 0
    noisy.previous = np.full((2, 3), 3)
    masks[1, 2, 3] = False  # that UAV's previous FLY no longer allowed: the teacher's stands
    second = noisy.act(None, _Sim(masks))
    assert second[1, 2] == 1 and second[1, 0] == 3 and second[0, 1] == 3


@pytest.mark.parametrize(("eps", "noise", "field"), [(1.5, "random", "eps"),
                                                      (0.1, "other", "noise")])
def test_bad_settings_name_the_field(eps, noise, field):
    with pytest.raises(ValueError, match=field):
        _module().NoisyTeacher(_Constant(0), eps, noise)


def test_clone_disagreement_adds_up():
    module = load_probe("clone_disagreement")
    card = CARD
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0).replace(horizon=40)
    row = module.disagreement(card, "epg", config, [5, 6])
    switch = row["switch_share"]
    split = (1 - switch) * row["on_hold_labels"] + switch * row["on_switch_labels"]
    assert row["disagreement"] == pytest.approx(split, abs=1e-4)
    # kinds that differ account for every disagreement but a FLY in another direction
    assert sum(row["by_kind"].values()) <= row["disagreement"] + 1e-4
    assert 0 < row["disagreement"] < 1


def test_switch_learnability_rows_add_up():
    module = load_probe("switch_learnability")
    card = CARD
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0).replace(
        horizon=20, obs_last_action=True)
    rows = module.learning_curve(card, "epg", config, [5, 6], [7], [1, 2], width=16,
                                 epochs=1, log=lambda row: None)
    assert [(r["fields"], r["samples"], r["epoch"]) for r in rows] == [(1, 240, 1),
                                                                      (2, 480, 1)]
    for r in rows:
        for part in ("train_first_block", "held_out"):
            a = r[part]
            # where the label repeats, a wrong action is a change of action, and back
            assert a["false_switch"] == pytest.approx(1 - a["hold"], abs=2e-4)
            # at a switch, keeping the previous action is never the right answer
            assert a["switch"] + a["switch_kept_prev"] <= 1 + 1e-9
    with pytest.raises(ValueError, match="sizes"):
        module.learning_curve(card, "epg", config, [5, 6], [7], [2, 1], 16, 1)
    with pytest.raises(ValueError, match="lags"):
        module.learning_curve(card, "epg", config, [5, 6], [7], [1], 16, 1, lags=(0,))
    lagged = module.learning_curve(card, "epg", config, [5, 6], [7], [1], width=16, epochs=1,
                                   log=lambda row: None, lags=(1, 4))
    assert [(r["fields"], r["samples"]) for r in lagged] == [(1, 240)]
    ranked = module.learning_curve(card, "epg", config, [5, 6], [7], [1], width=16, epochs=1,
                                   log=lambda row: None, rank=True)
    assert [(r["fields"], r["samples"]) for r in ranked] == [(1, 240)]


def test_switch_learnability_lags_look_back_inside_each_trajectory():
    module = load_probe("switch_learnability")
    obs = np.arange(2 * 5 * 1).reshape(2, 5, 1)  # trajectory n, slot t: 5 n + t
    out = module.with_lags(obs, (1, 3))
    assert out.shape == (2, 5, 3)
    # slot 4 of trajectory 1 sees slots 4, 3 and 1 of its own trajectory
    assert out[1, 4].tolist() == [9, 8, 6]
    # before the episode is old enough, the lag shows slot 0
    assert out[0, 1].tolist() == [1, 0, 0]


def test_switch_learnability_turn_ranks_are_the_episodes_order():
    module = load_probe("switch_learnability")
    from uavsb3.core.sim import UAVSim
    config = ScenarioConfig.preset("paper-uniform", n_uavs=5, charge_kj=1.0).replace(horizon=6)
    seeds = [3, 4]
    ranks = module.turn_ranks(config, seeds)
    assert ranks.shape == (2 * 5, 6)
    # the order the env uses while its UAVs act at random, trajectory n = env × U + UAV
    sim, rng = UAVSim(config, n_envs=2), np.random.default_rng(0)
    sim.reset(seeds=seeds)
    for t in range(6):
        assert np.allclose(ranks[:, t], sim.turn_rank().ravel() / 4)
        masks = sim.action_masks()
        sim.step(np.array([[rng.choice(np.flatnonzero(m)) for m in env] for env in masks]))
    # each slot of each env is a permutation of 0 … U − 1, scaled to [0, 1]
    per_env = np.sort(ranks.reshape(2, 5, 6) * 4, axis=1)
    assert np.allclose(per_env, np.arange(5)[None, :, None])
    # and the order changes from slot to slot
    assert not np.allclose(ranks[:, 0], ranks[:, 1])

"""The optional own-last-action observation channels (ScenarioConfig.obs_own_action)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import hand_sim

from uavsb3 import ScenarioConfig, make_vec_env, parallel_env
from uavsb3.core.sim import CHARGE, REST, SERVE, obs_channel_names

E_MOVE = 5  # FLY E


def test_off_by_default_four_channels():
    sim = hand_sim([(3, 3)])
    assert sim.observe().shape == (1, 1, 4, 9, 9)
    assert obs_channel_names(sim.config) == ("remaining_demand", "free_slots", "mask", "battery")


def test_channels_hold_what_the_last_action_did():
    sim = hand_sim([(0, 0), (3, 3), (5, 5), (6, 6)], {(3, 3): 1}, battery=0.5,
                   obs_own_action=True)
    obs = sim.observe()
    assert obs.shape == (1, 4, 7, 9, 9) and not obs[0, :, 4:].any()  # nothing done yet
    sim.step(np.array([[CHARGE, SERVE, E_MOVE, REST]]))
    own = sim.observe()[0, :, 4:, 4, 4]  # served, charged, moved at the window centre
    assert own.tolist() == [[0, 1, 0], [1, 0, 0], [0, 0, 1], [0, 0, 0]]
    assert np.all(sim.observe()[0, :, 4:] == own[:, :, None, None])  # broadcast
    # A failed action did nothing: FLY off the grid is not a move, a CHARGE off a station no
    # charge, SERVE at 0 kJ no service.
    sim2 = hand_sim([(0, 6), (3, 3)], battery=0.0, obs_own_action=True)
    sim2.step(np.array([[E_MOVE, CHARGE]]))
    assert not sim2.observe()[0, :, 4:].any()


def test_reset_clears_them_and_both_backends_agree():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=3, obs_own_action=True)
    native = make_vec_env(cfg, n_envs=2, seed=4)
    ss = make_vec_env(cfg, n_envs=2, backend="supersuit", seed=4)
    assert native.observation_space.shape == ss.observation_space.shape == (7, 9, 9)
    assert parallel_env(cfg).observation_space("uav_0").shape == (7, 9, 9)
    a, b = native.reset(), ss.reset()
    for t in range(3):
        act = np.full(6, SERVE)  # full batteries: every UAV serves
        (a, _, done, _), (b, _, _, _) = native.step(act), ss.step(act)
        assert np.array_equal(a, b)
        if t < 2:
            assert (a[:, 4] == 1).all() and not a[:, 5:].any()
    assert done.all() and not a[:, 4:].any()  # slot 3 ended it: the new episode's first obs


@pytest.mark.parametrize("bad", ["yes", 1, None])
def test_bad_values_are_refused_by_name(bad):
    with pytest.raises(ValueError, match="obs_own_action"):
        ScenarioConfig(obs_own_action=bad)

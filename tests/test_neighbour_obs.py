"""The optional neighbour observation channels (ScenarioConfig.obs_neighbours), on a hand-built
field: four UAVs on a 7x7 grid, the observation disk of radius 4.5 cells (docs/obs.md §7)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import hand_sim

from uavsb3 import ScenarioConfig, make_vec_env, parallel_env
from uavsb3.core.sim import REST, SERVE, obs_channel_names

CENTRE = 4  # the window centre of W = 9
# A and B share cell (1, 1); C is two columns east of them; D is at (5, 5): offset (4, 4) from
# A and B, inside the 9x9 window but outside the disk (5.66 cells), and offset (4, 2) from C,
# inside it (4.47 cells).
A, B, C, D = (1, 1), (1, 1), (1, 3), (5, 5)


def _neighbour_channels(sim):
    names = obs_channel_names(sim.config)
    i = names.index("neighbours")
    assert names[i + 1] == "neighbour_battery"
    obs = sim.observe()[0]
    return obs[:, i], obs[:, i + 1]


def test_channel_order_keeps_last_action_last():
    cfg = ScenarioConfig(obs_neighbours=True, obs_last_action=True, obs_own_action=True)
    assert obs_channel_names(cfg)[4:] == ("served_last", "charged_last", "moved_last",
                                          "neighbours", "neighbour_battery", "last_action")
    assert "neighbours" not in obs_channel_names(ScenarioConfig())


def test_counts_and_batteries_by_hand():
    sim = hand_sim([A, B, C, D], {(1, 1): 2, (1, 3): 2}, obs_neighbours=True)
    sim.step(np.array([[SERVE, REST, SERVE, REST]]))
    assert sim.battery[0].tolist() == [199.0, 200.0, 199.0, 200.0]  # SERVE costs 1 kJ
    count, battery = _neighbour_channels(sim)
    # A: B in its own cell (the centre), C at window (4, 6); D outside the disk.
    expected_a = np.zeros((9, 9))
    expected_a[CENTRE, CENTRE] = expected_a[CENTRE, CENTRE + 2] = 0.5
    assert np.array_equal(count[0], expected_a)
    assert battery[0][CENTRE, CENTRE] == 1.0 and battery[0][CENTRE, CENTRE + 2] == 0.995
    # B: A in its own cell.
    assert count[1][CENTRE, CENTRE] == 0.5 and battery[1][CENTRE, CENTRE] == 0.995
    # C: A and B two columns west: 1 - 2**-2, mean battery (199 + 200) / 2 / 200; D at (4, 2)
    # offset: window (8, 6).
    assert count[2][CENTRE, CENTRE - 2] == 0.75
    assert battery[2][CENTRE, CENTRE - 2] == pytest.approx(0.9975)
    assert count[2][8, 6] == 0.5 and battery[2][8, 6] == 1.0
    assert np.count_nonzero(count[2]) == 2
    # D: C at offset (-4, -2), window (0, 2); A and B at (-4, -4), outside the disk.
    assert count[3][0, 2] == 0.5 and np.count_nonzero(count[3]) == 1
    assert battery[3][0, 2] == 0.995 and np.count_nonzero(battery[3]) == 1
    # No UAV is its own neighbour: a lone UAV sees an empty centre.
    assert count[2][CENTRE, CENTRE] == count[3][CENTRE, CENTRE] == 0


def test_spaces_and_backends_agree():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=5, horizon=3, obs_neighbours=True)
    native = make_vec_env(cfg, n_envs=2, seed=4)
    ss = make_vec_env(cfg, n_envs=2, backend="supersuit", seed=4)
    assert native.observation_space.shape == ss.observation_space.shape == (6, 9, 9)
    assert parallel_env(cfg).observation_space("uav_0").shape == (6, 9, 9)
    a, b = native.reset(), ss.reset()
    assert np.array_equal(a, b)
    for _ in range(3):
        act = np.full(10, SERVE)
        (a, _, _, _), (b, _, _, _) = native.step(act), ss.step(act)
        assert np.array_equal(a, b) and a.min() >= 0.0 and a.max() <= 1.0


@pytest.mark.parametrize("bad", ["yes", 1, None])
def test_bad_values_are_refused_by_name(bad):
    with pytest.raises(ValueError, match="obs_neighbours"):
        ScenarioConfig(obs_neighbours=bad)


@pytest.mark.parametrize("student", ["mlp", "cnn", "dual"])
def test_a_student_reads_the_neighbour_channels(student):
    """Each student's features change when only the neighbour channels do (the MLP's trunk
    once read the paper's four maps only, so a neighbour-observing MLP saw no neighbour)."""
    import torch as th

    from uavsb3.training.imitation import build_student, student_config

    cfg = student_config(ScenarioConfig(obs_neighbours=True))
    policy = build_student(student, cfg, seed=0).policy
    names = obs_channel_names(cfg)
    obs = th.zeros((1, *policy.observation_space.shape))
    other = obs.clone()
    other[0, names.index("neighbours"), 4, 5] = 0.5
    other[0, names.index("neighbour_battery"), 4, 5] = 0.8
    with th.no_grad():
        a = policy.extract_features(obs, policy.features_extractor)
        b = policy.extract_features(other, policy.features_extractor)
    assert not th.allclose(a, b)

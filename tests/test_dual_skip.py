"""The dual CNN-LSTM's optional skip past the LSTM (``lstm_skip``): layout, memory-off
behaviour, and the round trip through a card."""

from __future__ import annotations

import torch as th

from uavsb3 import ScenarioConfig
from uavsb3.policies.trunk import DualLSTM
from uavsb3.schedulers.card import card_for, load_policy, write_card
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.warm_start import memory_off

CFG = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=3, grid=(5, 5), horizon=10,
                                           n_stations=2))


def test_skip_output_carries_each_branch_input_beside_its_lstm_output():
    lstm = DualLSTM(3, 2, skip=True)
    x = th.rand(4, 5, 7)  # (seq, batch, 2F + 1)
    out, (h, _) = lstm(x)
    assert out.shape == (4, 5, 2 * (2 + 3) + 1) and h.shape == (1, 5, 4)
    assert th.equal(out[..., 2:5], x[..., :3]) and th.equal(out[..., 7:10], x[..., 3:6])
    assert th.equal(out[..., -1], x[..., -1])  # the gate bit last
    plain, _ = DualLSTM(3, 2)(x)
    assert plain.shape == (4, 5, 2 * 2 + 1)


def test_a_memory_off_skip_dual_round_trips_through_its_card(tmp_path):
    """(That its state reaches no output: tests/test_warm_start.py, memory_off.)"""
    model = build_student("dual", CFG, policy_kwargs={"lstm_skip": True})
    pol = model.policy
    memory_off(pol)
    obs = th.rand(6, *pol.observation_space.shape)
    n_layers, _, hidden = pol.lstm_hidden_state_shape
    zeros = th.zeros(n_layers, 6, hidden)
    with th.no_grad():
        a, _ = pol.get_distribution(obs, (zeros, zeros), th.zeros(6))
    path = tmp_path / "skip.zip"
    model.save(path)
    write_card(path, card_for(model, CFG, preset=None, command="test", deterministic=False))
    loaded = load_policy(path, CFG).policy
    assert loaded.lstm_skip is True
    with th.no_grad():
        c, _ = loaded.get_distribution(obs, (zeros, zeros), th.zeros(6))
    assert th.allclose(a.distribution.logits, c.distribution.logits, atol=1e-6)

"""DualEnergyExtractor options: branch_inputs and battery_encoding."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.policies.trunk import THERMOMETER_LEVELS, DualEnergyExtractor

SPACE4 = spaces.Box(0.0, 1.0, (4, 9, 9), np.float32)
SPACE7 = spaces.Box(0.0, 1.0, (7, 9, 9), np.float32)


def test_paper_branches_read_their_own_maps_and_all_reads_every_channel():
    th.manual_seed(0)
    paper = DualEnergyExtractor(SPACE7)
    every = DualEnergyExtractor(SPACE7, branch_inputs="all")
    assert paper._high_idx.tolist() == [0, 2, 3] and paper._low_idx.tolist() == [1, 2, 3]
    assert every._high_idx.tolist() == every._low_idx.tolist() == list(range(7))
    obs = th.rand(5, 7, 9, 9)
    changed = obs.clone()
    changed[:, 1] = 0.0  # free-slot map
    assert th.equal(paper(obs)[:, :64], paper(changed)[:, :64])  # high branch: demand only
    assert not th.equal(every(obs)[:, :64], every(changed)[:, :64])


def test_thermometer_code_reaches_the_fc_layer_and_the_default_keeps_parameter_names():
    th.manual_seed(0)
    ext = DualEnergyExtractor(SPACE4, battery_encoding="thermometer")
    assert ext.high_cnn[1].in_features == 32 * 25 + len(THERMOMETER_LEVELS)
    obs = th.zeros(2, 4, 9, 9)
    obs[0, 3], obs[1, 3] = 0.04, 0.06  # 8 kJ vs 12 kJ: the 0.05 level differs
    out = ext(obs)
    assert not th.equal(out[0, :64], out[1, :64])
    names = set(dict(DualEnergyExtractor(SPACE4).named_parameters()))
    assert {"high_cnn.0.0.weight", "high_cnn.1.weight", "low_cnn.1.bias"} <= names


def test_policy_takes_the_options_through_features_extractor_kwargs():
    pol = DualEnergyCnnLstmPolicy(SPACE7, spaces.Discrete(11), lambda _: 1e-3,
                                  features_extractor_kwargs=dict(branch_inputs="all",
                                                                 battery_encoding="thermometer"))
    obs = th.rand(3, 7, 9, 9)
    state = (th.zeros(1, 3, 128), th.zeros(1, 3, 128))
    dist, _ = pol.get_distribution(obs, state, th.zeros(3))
    assert dist.distribution.logits.shape == (3, 11)


@pytest.mark.parametrize("kw", [dict(branch_inputs="some"), dict(battery_encoding="bits")])
def test_bad_options_are_refused_by_name(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        DualEnergyExtractor(SPACE4, **kw)

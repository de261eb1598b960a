"""research/probes/sampling_noise.py: its samplers keep every number uniform, and its iid
sampler is the card's own."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from probe import ROOT, load_probe

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.sim import UAVSim

CARD = str(ROOT / "policies" / "mlp_dagger-paper-uniform-U12-k1.zip")


def _module():
    return load_probe("sampling_noise")


def test_iid_sampler_is_the_cards_own():
    module = _module()
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12).replace(horizon=30)
    seeds = [3, 4]
    ours = evaluate(module.with_sampler(CARD, config, "iid"), config, seeds)
    card = evaluate(load_policy(CARD, config, deterministic=False), config, seeds)
    assert np.array_equal(ours.values("coverage_ratio"), card.values("coverage_ratio"))
    other = evaluate(module.with_sampler(CARD, config, "ar1:0.9"), config, seeds)
    assert not np.array_equal(other.values("coverage_ratio"), card.values("coverage_ratio"))


@pytest.mark.parametrize("name", ["iid", "ar1:0.9", "cell", "swarm", "swarm-strat",
                                  "cell-strat"])
def test_every_sampler_keeps_its_numbers_uniform(name):
    module = _module()
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12)
    sim = UAVSim(config, n_envs=4)
    sim.reset(seeds=[1, 2, 3, 4])
    uniforms, rng = module.sampler(name)(), np.random.default_rng(0)
    u = np.stack([uniforms(rng, sim) for _ in range(2000)])
    assert u.shape == (2000, 4, 12) and u.min() >= 0 and u.max() < 1
    pooled = np.histogram(u, bins=10, range=(0, 1))[0] / u.size
    assert np.all(np.abs(pooled - 0.1) < 0.01)
    if not name.startswith("ar1"):  # (an AR(1) UAV's 2000 numbers are too few: correlated)
        # each UAV's number is uniform on its own: its deciles hold a tenth each
        counts = np.stack([np.histogram(u[:, e, k], bins=10, range=(0, 1))[0]
                           for e in range(4) for k in range(12)])
        assert np.all(np.abs(counts / 2000 - 0.1) < 0.035)


def test_stratified_numbers_take_one_stratum_each():
    module = _module()
    groups = np.array([[0, 0, 1, 0, 2, 1]])
    u = module.stratified(np.random.default_rng(5), groups)[0]
    for g, n in ((0, 3), (1, 2), (2, 1)):
        strata = np.sort(np.floor(u[groups[0] == g] * n))
        assert strata.tolist() == list(range(n))


def test_bad_sampler_names_are_refused():
    module = _module()
    with pytest.raises(ValueError, match="samplers"):
        module.sampler("coin")
    with pytest.raises(ValueError, match="ar1"):
        module.sampler("ar1:1.0")


def test_main_writes_each_sampler_paired_with_iid(tmp_path):
    module = _module()
    out = tmp_path / "noise.yml"
    module.main(["--policy", CARD, "--seeds", "3-4", "--samplers", "iid", "cell",
                 "--out", str(out)])
    rows = yaml.safe_load(out.read_text())["rows"]
    assert [r["sampler"] for r in rows] == ["iid", "cell"]
    assert "minus_iid" not in rows[0]
    diff = rows[1]["minus_iid"]
    assert diff["mean"] == pytest.approx(rows[1]["coverage"] - rows[0]["coverage"], abs=2e-4)

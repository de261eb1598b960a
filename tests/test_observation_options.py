"""A policy brings its observation along: observation options never change the rules, a
scheduler declares the ones it needs, and ``evaluate(load_policy(p), cfg, seeds)`` works for
every shipped policy with no observation flag from the user."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import torch as th

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core import UAVSim
from uavsb3.core.config import OBSERVATION_OPTIONS, observation_options
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import CardError, card_observation_options, read_card

POLICIES = Path(__file__).resolve().parents[1] / "policies"
SHIPPED = sorted(POLICIES.glob("*.zip"))


def _values(name: str) -> list:
    default = getattr(ScenarioConfig(), name)
    if isinstance(default, bool):
        return [False, True]
    raise AssertionError(f"{name}: give this test the values of a non-boolean observation "
                         "option")


def _trace(config: ScenarioConfig, steps: int = 40) -> list:
    """Everything but the observation, slot by slot, under fixed random actions."""
    sim = UAVSim(config, n_envs=3)
    sim.reset(seeds=[5, 6, 7])
    rng = np.random.default_rng(0)
    out = []
    for _ in range(steps):
        masks = sim.action_masks()
        actions = np.array([[rng.choice(np.flatnonzero(m)) for m in env] for env in masks])
        r = sim.step(actions)
        out.append((masks, r.rewards, r.ssl, r.z, r.charged, r.moved, sim.battery.copy(),
                    sim.row_col.copy(), sim.remaining_demand(), sim.free_slots()))
    out.append([sim.episode_metrics(e) for e in range(3)])
    return out


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


@pytest.mark.parametrize("failures", [None, {"at_slot": 10, "fraction": 0.5}])
def test_observation_options_do_not_change_the_rules(failures):
    assert "obs_own_action" in OBSERVATION_OPTIONS and "obs_radius_m" not in OBSERVATION_OPTIONS
    base = ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=40, battery_kj=12.0,
                                 failures=failures)
    reference = _trace(base)
    for combo in itertools.product(*(_values(n) for n in OBSERVATION_OPTIONS)):
        options = dict(zip(OBSERVATION_OPTIONS, combo, strict=True))
        assert _same(_trace(base.replace(**options)), reference), options


class _Declares:
    """A scheduler that ignores its observation (always SERVE) but declares options."""

    def __init__(self, options):
        self.options = options
        self.seen = None

    def observation_options(self):
        return self.options

    def reset(self, n_envs, seeds=None, config=None):
        self.seen = config

    def act(self, obs, full_state):
        self.channels = obs.shape[2]
        return np.ones(obs.shape[:2], dtype=np.int64)


def test_evaluate_builds_the_declared_observation():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=20)
    declares = _Declares({"obs_own_action": True})
    result = evaluate(declares, cfg, seeds=[0, 1])
    assert declares.seen.obs_own_action and declares.channels == 7
    assert result.config == cfg.replace(obs_own_action=True)
    plain = evaluate(make_scheduler("serve"), cfg, seeds=[0, 1])
    assert np.array_equal(result.values("coverage_ratio"), plain.values("coverage_ratio"))
    assert observed_config(make_scheduler("epg"), cfg) is cfg  # nothing declared
    with pytest.raises(ValueError, match=r"\['horizon'\] are not observation options"):
        evaluate(_Declares({"horizon": 5}), cfg, seeds=[0])


def test_card_options_default_when_the_card_predates_them():
    card = {"scenario": {"config": {"obs_own_action": True}}}
    assert card_observation_options(card) == {
        **observation_options(ScenarioConfig()), "obs_own_action": True}
    assert card_observation_options({"scenario": {}}) == observation_options(ScenarioConfig())


@pytest.mark.skipif(not SHIPPED, reason="no shipped policy in policies/")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_policy_evaluates_on_any_preset_and_u(path):
    card = read_card(path)
    for preset, n_uavs in (("paper-uniform", 12), ("paper-clustered", 5)):
        cfg = ScenarioConfig.preset(preset, n_uavs=n_uavs, horizon=12)
        policy = load_policy(path)
        th.manual_seed(0)  # a sampled policy
        result = evaluate(policy, cfg, seeds=[1, 2])
        assert observation_options(result.config) == card_observation_options(card)
        assert result.config.replace(**observation_options(cfg)) == cfg  # nothing else
        # Exactly what the explicit, flagged way gives.
        flagged = cfg.replace(**card_observation_options(card))
        flagged_policy = load_policy(path, flagged)
        th.manual_seed(0)
        again = evaluate(flagged_policy, flagged, seeds=[1, 2])
        for metric in ("coverage_ratio", "share_serve", "share_charge"):
            assert np.array_equal(result.values(metric), again.values(metric))
        load_policy(path, cfg)  # the user's config: checked as the policy observes it


@pytest.mark.skipif(not SHIPPED, reason="no shipped policy in policies/")
def test_a_real_misfit_is_still_refused_with_the_reason(tmp_path):
    path = SHIPPED[0]
    wide = ScenarioConfig.preset("paper-uniform", n_uavs=12, obs_radius_m=137.5)
    with pytest.raises(CardError, match=r"observation space.*9, 9\).*11, 11\)"):
        load_policy(path, wide)
    with pytest.raises(CardError, match="observation space"):
        evaluate(load_policy(path), wide, seeds=[0])
    card = json.loads(path.with_suffix(".json").read_text())
    other = tmp_path / "other.zip"
    other.write_bytes(path.read_bytes())
    other.with_suffix(".json").write_text(json.dumps({**card, "action_space": {"n": 5}}))
    with pytest.raises(CardError, match=r"action space.*Discrete\(5\).*Discrete\(11\)"):
        load_policy(other, ScenarioConfig.preset("paper-uniform", n_uavs=12))


@pytest.mark.skipif(not SHIPPED, reason="no shipped policy in policies/")
def test_own_simulator_without_the_options_is_told_how():
    policy = load_policy(SHIPPED[0])
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=5)
    options = card_observation_options(policy.card)
    if observation_options(cfg) == options:
        pytest.skip("this policy observes the default")
    with pytest.raises(CardError, match=r"observed_config\(scheduler, config\)"):
        policy.reset(1, [0], cfg)
    policy.reset(1, [0], observed_config(policy, cfg))


def test_a_sim_observes_as_another_observation_would():
    # One simulator, observed as every combination of the observation options: each view
    # equals the observation of a simulator built with those options under the same actions.
    base = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=30)
    combos = [dict(zip(OBSERVATION_OPTIONS, values, strict=True)) for values in
              itertools.product(*(_values(n) for n in OBSERVATION_OPTIONS))]
    views = [base.replace(**c) for c in combos]
    sims = [UAVSim(v, n_envs=2) for v in [base, *views]]
    for s in sims:
        s.reset(seeds=[3, 4])
    rng = np.random.default_rng(1)
    for _ in range(12):
        for view, own in zip(views, sims[1:], strict=True):
            assert np.array_equal(sims[0].observe(as_config=view), own.observe())
        masks = sims[0].action_masks()
        actions = np.array([[rng.choice(np.flatnonzero(m)) for m in env] for env in masks])
        for s in sims:
            s.step(actions.copy())
    assert np.array_equal(sims[0].observe(as_config=base), sims[0].observe())
    # Anything but an observation option is refused, by name.
    with pytest.raises(ValueError, match=r"as_config.*charge_kj"):
        sims[0].observe(as_config=base.replace(charge_kj=2.0))
    with pytest.raises(ValueError, match=r"as_config.*obs_radius_m"):
        sims[0].observe(as_config=base.replace(obs_radius_m=base.obs_radius_m * 2))
    with pytest.raises(ValueError, match="as_config: expected a ScenarioConfig"):
        sims[0].observe(as_config={"obs_last_action": True})

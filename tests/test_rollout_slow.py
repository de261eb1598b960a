"""Floors of the policy-improvement line (docs/rollout.md), on the card seeds' first fields.

The rollout planner over the shipped MLP student beats EPG on seeds 9000-9007 on both presets
(measured on 9000-9039: +0.027 a field on each, paired, 33 and 35 of 40 fields above EPG);
the students improved by expert iteration reach their floors on 9000-9009: the MLP cards
0.93 x EPG (their cards: 0.969 x and 1.000 x on 9000-9039; measured on 9000-9009: 0.4026
against EPG's 0.4243, 0.949 x, and 0.2329 against 0.2290), the dual CNN-LSTM cards 0.95 x EPG
on uniform demand and EPG itself on clustered demand (`EXIT_FLOORS`). Slow (``make
test-slow``): about 5 minutes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.schedulers import EPGScheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of

POLICIES = Path(__file__).resolve().parents[1] / "policies"
PRESETS = ("paper-uniform", "paper-clustered")


def _config(preset: str) -> ScenarioConfig:
    return ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0)


@pytest.mark.slow
@pytest.mark.parametrize("preset", PRESETS)
def test_the_rollout_planner_beats_epg_paired(preset):
    config = _config(preset)
    base = load_policy(POLICIES / f"mlp_dagger-{preset}-U12-k1.zip", config,
                       deterministic=False)
    c = battery_value_of(base, observed_config(base, config), [700, 701, 702, 703])
    seeds = list(range(9_000, 9_008))
    planner = evaluate(RolloutScheduler(base, battery_value=c), config, seeds)
    epg = evaluate(EPGScheduler(), config, seeds)
    diff = planner.values("coverage_ratio") - epg.values("coverage_ratio")
    print(f"{preset}: rollout - EPG {diff.mean():+.4f} ({(diff > 0).sum()}/8 above)")
    assert diff.mean() > 0


# (family, preset, floor as a multiple of EPG on 9000-9009, measured there). The MLP cards:
# 0.949 x and 1.017 x; the dual cards: 0.998 x (0.4233 against 0.4243, the uniform card
# shipped 2026-12-22, 52e8e85) and 1.105 x (0.2529 against 0.2290), their cards'
# coverage_by_n_uavs rows. On clustered demand the dual's floor is EPG.
EXIT_FLOORS = [
    ("mlp_exit", "paper-uniform", 0.93),
    ("mlp_exit", "paper-clustered", 0.93),
    ("dual_exit", "paper-uniform", 0.95),
    ("dual_exit", "paper-clustered", 1.0),
]


@pytest.mark.slow
@pytest.mark.parametrize(("family", "preset", "floor"), EXIT_FLOORS)
def test_expert_iteration_students_reach_their_floor(family, preset, floor):
    path = POLICIES / f"{family}-{preset}-U12-k1.zip"
    if not path.exists():
        pytest.skip(f"{path.name} not shipped")
    config = _config(preset)
    seeds = list(range(9_000, 9_010))
    ours = float(np.mean(evaluate(load_policy(path, config), config, seeds)
                         .values("coverage_ratio")))
    epg = float(np.mean(evaluate(EPGScheduler(), config, seeds).values("coverage_ratio")))
    print(f"{path.stem}: {ours:.4f} vs EPG {epg:.4f} ({ours / epg:.3f} x)")
    assert ours >= floor * epg

"""Every shipped policy still does what its card says: loaded through ``uavsb3.load_policy``
(weights only) on its card's scenario, it covers at least 90 % of the coverage its card
reports, on the first ten of the card's evaluation seeds (9000-9009, never trained or tuned
on). The floor has margin: the card's mean is over 40 seeds, and ten of them vary by about
±0.02 around it. Slow (``make test-slow``): about 15 s a policy.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from uavsb3 import evaluate, load_policy
from uavsb3.schedulers.card import read_card
from uavsb3.schedulers.heuristics import AlwaysServeScheduler
from uavsb3.training.ship import eval_config

POLICIES = Path(__file__).resolve().parents[1] / "policies"
CARDS = sorted(POLICIES.glob("*.json"))
SEEDS = list(range(9_000, 9_010))


@pytest.mark.slow
@pytest.mark.parametrize("card_path", CARDS, ids=[c.stem for c in CARDS])
def test_a_shipped_policy_covers_what_its_card_says(card_path):
    card = read_card(card_path)
    assert card["coverage"] is not None, f"{card_path.name} was shipped unmeasured"
    assert card["coverage"]["seeds"] == "9000-9039"
    config = eval_config(card["scenario"]["config"])
    zip_path = card_path.with_suffix(".zip")
    coverage = float(np.mean(evaluate(load_policy(zip_path, config), config, SEEDS)
                             .values("coverage_ratio")))
    floor = 0.9 * card["coverage"]["mean"]
    assert coverage >= floor, (f"{card_path.stem}: {coverage:.4f} on seeds 9000-9009, below "
                               f"0.9 x its card's {card['coverage']['mean']:.4f}")


#: DRQN cards below the 1.25 x bar on their card's seeds 9000-9039 (docs/drqn.md), with the
#: measured ratio to always-SERVE (0.1228 uniform, 0.0452 clustered). None since 2026-12-18
#: (72fc830): the uniform k = 0.5 and 1 cards (EPG's demonstrations; 1.30 x and 1.32 x) and
#: the clustered cards and uniform k = 2 (the greedy rule's: 1.69-2.38 x) meet it. A card
#: that falls below goes here.
DRQN_BELOW_BAR: dict[str, str] = {}
DRQN_CARDS = [pytest.param(c, id=c.stem, marks=pytest.mark.xfail(
    reason=f"below the issue-21 bar: {DRQN_BELOW_BAR[c.stem]}", strict=False))
    if c.stem in DRQN_BELOW_BAR else pytest.param(c, id=c.stem)
    for c in CARDS if c.stem.startswith("drqn-")]


@pytest.mark.slow
@pytest.mark.parametrize("card_path", DRQN_CARDS)
def test_shipped_drqn_beats_always_serve_and_charges(card_path):
    """The shipped DRQN (from demonstrations by DQfD: EPG's or the greedy rule's,
    as its card says; docs/drqn.md) covers at least 1.25 x always-SERVE on seeds 9000-9009
    of its card's scenario, and it charges: its residual energy is above always-SERVE's
    (which never charges)."""
    card = read_card(card_path)
    config = eval_config(card["scenario"]["config"])
    policy = evaluate(load_policy(card_path.with_suffix(".zip"), config), config, SEEDS)
    serve = evaluate(AlwaysServeScheduler(), config, SEEDS)
    cov, cov_serve = (float(np.mean(r.values("coverage_ratio"))) for r in (policy, serve))
    energy, energy_serve = (float(np.mean(r.values("residual_energy_ratio")))
                            for r in (policy, serve))
    assert cov >= 1.25 * cov_serve, (f"{card_path.stem}: {cov:.4f} on seeds 9000-9009, below "
                                     f"1.25 x always-SERVE's {cov_serve:.4f}")
    assert energy > energy_serve, (f"{card_path.stem}: residual energy {energy:.3f}, not above "
                                   f"always-SERVE's {energy_serve:.3f} (it does not charge)")

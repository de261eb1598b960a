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

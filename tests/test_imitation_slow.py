"""The imitation point that works, in the package: DAgger from EPG into the feed-forward local
student (:class:`~uavsb3.policies.MaskableLocalMlpPolicy`, sampling) reaches EPG's level on
``paper-uniform`` U = 12, k = 1, measured on evaluation seeds no round trained or monitored on.

About 12-19 minutes on one core, so it is marked ``long`` and runs in ``make test-long``, not in
``make test-slow`` (docs/a2c_lstm.md has the full table).
"""

from __future__ import annotations

import numpy as np
import pytest
from sb3_contrib import MaskablePPO

from uavsb3 import ScenarioConfig, evaluate
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.training.imitation import imitate, student_config
from uavsb3.training.warm_start import DaggerSettings

#: Never used by a DAgger round (fields ``seed * 100_000 + 1_000 k + e``) nor for monitoring.
EVAL_SEEDS = list(range(9_000, 9_010))


@pytest.mark.long
def test_mlp_student_cloned_from_epg_reaches_0_38(tmp_path):
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    run = imitate("mlp", config, tmp_path / "run", teacher="epg",
                  settings=DaggerSettings(rounds=4, n_envs=36, epochs_first=6, epochs=4, seed=1),
                  monitor_seeds=[500, 501], log=lambda line: None)
    policy = MaskablePPO.load(run / "model.zip", device="cpu").policy
    result = evaluate(PolicyScheduler(policy, deterministic=False, seed=0),
                      student_config(config), EVAL_SEEDS)
    coverage = float(np.mean(result.values("coverage_ratio")))
    assert coverage >= 0.38, f"the cloned MLP student covers {coverage:.4f} < 0.38"

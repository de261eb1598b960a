"""The shipped warm-started policies, sampled and argmax, on the seeds their runs' clone was
measured on (10000-10004; the clone's value is in
research/results/2026-12-15/run_records/*/warm_start.yml).
Run from the repository root; prints one line per policy and mode."""
import numpy as np
import torch as th
from uavsb3 import ScenarioConfig, load_policy, evaluate
for name, preset in [("a2c_lstm-paper-uniform-U12-k1", "paper-uniform"), ("a2c_lstm-paper-clustered-U12-k1", "paper-clustered")]:
    cfg = ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0, obs_own_action=True)
    for det in (False, True):
        th.manual_seed(0)  # load_policy samples with torch's global generator
        r = evaluate(load_policy(f"policies/{name}.zip", cfg, deterministic=det), cfg, list(range(10000, 10005)))
        print(name, "argmax" if det else "sampled", round(float(np.mean(r.values("coverage_ratio"))), 4), flush=True)

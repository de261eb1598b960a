"""Diagnostic: behaviour cloning of EPG (one round, no DAgger) into each student of the
imitation ladder, on the same data; label accuracy on held-out fields and the sampled clone's
coverage on monitoring seeds. Finds the ladder step that loses before DAgger compounds it.

    python research/probes/student_bc.py [EPOCHS] [STUDENTS...]
"""
import json
import os
import sys
import time

import numpy as np
import torch as th

from uavsb3 import ScenarioConfig
from uavsb3.training.imitation import build_student, clone_coverage, student_config
from uavsb3.training.warm_start import DaggerSettings, collect, refresh_states, train_bc

th.set_num_threads(1)
epochs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
names = sys.argv[2:] or ["mlp", "cnn", "lstm", "dual"]
# NAME or NAME:json-policy-kwargs, e.g. 'dual:{"low_energy_threshold": 0.0}'
cfg = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0))
# DAGGER='{"chunk": 1000, "burn_in": 0, "batch_chunks": 4}' overrides the DAgger settings
settings = DaggerSettings(n_envs=8, seed=1, **json.loads(os.environ.get("DAGGER", "{}")))
for spec in names:
    name, _, extra = spec.partition(":")
    th.manual_seed(0)
    policy = build_student(name, cfg, policy_kwargs=json.loads(extra) if extra else None).policy
    t0 = time.time()
    train = collect(policy, "epg", cfg, list(range(700_000, 700_008)), 1.0, settings.chunk)
    held = collect(policy, "epg", cfg, [700_100, 700_101], 1.0, settings.chunk)
    refresh_states(policy, train)
    stats = train_bc(policy, train, epochs, settings, np.random.default_rng(0), log=lambda s: None)
    # held-out accuracy: one no-update pass (lr 0) of the same loss code
    refresh_states(policy, held)
    frozen = DaggerSettings(**{**settings.__dict__, "learning_rate": 1e-12})
    test = train_bc(policy, held, 1, frozen, np.random.default_rng(0), log=lambda s: None)
    cov = clone_coverage(policy, cfg, [500, 501])
    print(f"{spec}: train acc {stats['accuracy']:.4f} loss {stats['loss']:.4f} | held-out acc "
          f"{test['accuracy']:.4f} switch acc {test['switch_accuracy']:.3f} | sampled coverage "
          f"{cov:.4f} | {time.time() - t0:.0f} s", flush=True)

"""Shared fixtures and the hypothesis profiles (`--hypothesis-profile=long` for more examples)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", max_examples=200, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

# Small recurrent nets on a 2-core machine: one torch thread is >10x faster than two once
# anything else runs beside the tests (docs/policies.md measures it).
try:
    import torch

    torch.set_num_threads(1)
except ImportError:  # the environment tests do not need torch
    pass

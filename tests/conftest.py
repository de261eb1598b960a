"""Shared fixtures and the hypothesis profiles (`--hypothesis-profile=long` for more examples)."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

# The default profile: 100 random scenarios per property (hypothesis's own default; the six
# scenario properties cost ~1.5 s each at 100 on this 2-core machine). `make test-long` runs
# 2,000, and a failure found once is replayed first from .hypothesis/ on the next run.
settings.register_profile("default", max_examples=100, deadline=None,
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


# Ray is an optional extra: its tests are marked slow, skipped when Ray is absent, except under
# `make test-slow`, which installs `.[ray]` and sets UAVSB3_REQUIRE_RAY=1 so that a Ray that
# does not import fails them instead of skipping them.
def import_ray():
    """The ``ray`` module; skips the test without it (fails under UAVSB3_REQUIRE_RAY=1)."""
    try:
        import ray
    except ImportError as err:
        if os.environ.get("UAVSB3_REQUIRE_RAY") == "1":
            pytest.fail(f"Ray does not import ({err}); make test-slow needs it: "
                        "pip install -e '.[ray]'")
        pytest.skip("Ray is an optional extra (pip install -e '.[ray]'; make test-slow "
                    "installs it)")
    return ray


@pytest.fixture
def local_ray():
    """A local Ray with two CPUs for the test, shut down after it."""
    ray = import_ray()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()

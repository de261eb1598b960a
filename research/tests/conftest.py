"""The research probes' tests: ``make test-research`` (not part of ``make test`` or CI).

``pytest`` run from the repository root collects ``tests/`` only (``testpaths`` in
pyproject.toml), so these run when named: ``pytest -q research/tests``. Their helper
``probe.load_probe`` imports a probe from ``research/probes``.
"""

from __future__ import annotations

# Small nets on a 2-core machine: one torch thread, as tests/conftest.py sets for the suite.
try:
    import torch

    torch.set_num_threads(1)
except ImportError:
    pass

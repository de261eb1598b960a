"""The probes of ``research/probes`` imported as modules (they are scripts, not a package)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

__all__ = ["PROBES", "ROOT", "load_probe"]

ROOT = Path(__file__).resolve().parents[2]
PROBES = ROOT / "research" / "probes"


def load_probe(name: str) -> ModuleType:
    """``research/probes/<name>.py`` imported as a module.

    :param name: the probe's file name without ``.py``, e.g. ``"soup"``.
    :raises FileNotFoundError: when no such probe exists.
    """
    path = PROBES / f"{name}.py"
    if not path.is_file():
        raise FileNotFoundError(f"name: no probe {path} (expected a file in {PROBES})")
    spec = importlib.util.spec_from_file_location(f"{name}_probe", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module

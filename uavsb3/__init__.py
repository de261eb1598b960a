"""uavsb3: decentralized UAV serving-and-charging scheduling for Stable-Baselines3.

The public names are imported lazily so that ``import uavsb3`` stays cheap (no torch) for
users who only need the environment.
"""

from __future__ import annotations

import importlib
from typing import Any

from uavsb3.core.config import PRESETS, RewardConfig, ScenarioConfig

# Registers the uavsb3/<preset>-v0 ids with PettingZoo and Gymnasium (cheap: string entry
# points, no torch; docs/marl_libraries.md).
from uavsb3.integrations.registration import register_envs as _register_envs

__version__ = "0.1.0"

_LAZY = {
    "parallel_env": "uavsb3.envs.parallel",
    "UAVParallelEnv": "uavsb3.envs.parallel",
    "make_vec_env": "uavsb3.envs.vec_env",
    "UAVVecEnv": "uavsb3.envs.vec_env",
    "A2CLSTM": "uavsb3.algorithms",
    "DRQN": "uavsb3.algorithms",
    "MaskableRecurrentPPO": "uavsb3.algorithms",
    "DualEnergyCnnLstmPolicy": "uavsb3.policies",
    "evaluate": "uavsb3.evaluation",
    "coverage_upper_bound": "uavsb3.evaluation",
    "load_policy": "uavsb3.schedulers.card",
}

__all__ = ["PRESETS", "RewardConfig", "ScenarioConfig", *_LAZY]

_register_envs()


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'uavsb3' has no attribute {name!r}")

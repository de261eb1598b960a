"""Versioned environment ids in PettingZoo's and Gymnasium's registries.

Every preset of :data:`uavsb3.core.config.PRESETS` gets the id ``uavsb3/<preset>-v0``
(``uavsb3/paper-uniform-v0``, ``uavsb3/paper-clustered-v0``), registered twice when
``import uavsb3`` runs:

- **PettingZoo** (1.28's registry): ``pettingzoo.make("parallel", "uavsb3/paper-uniform-v0",
  n_uavs=4, charge_kj=2.0)`` builds the :class:`~uavsb3.envs.parallel.UAVParallelEnv` of
  that preset; keywords are :class:`~uavsb3.core.config.ScenarioConfig` fields, plus
  ``render_mode`` and PettingZoo's ``max_cycles`` (an alias of ``horizon``);
  ``pettingzoo.make("aec", id, ...)`` builds the :class:`~uavsb3.envs.aec.UAVAECEnv`, whose
  UAVs take their turns in each slot's turn order (the face for ``obs_intents``).
- **Gymnasium**: the package has no single-agent ``gymnasium.Env`` view; the SB3-facing view it
  has is the native :class:`~uavsb3.envs.vec_env.UAVVecEnv` (one sub-env per UAV, parameter
  sharing), so the id carries a ``vector_entry_point`` only:
  ``gymnasium.make_vec("uavsb3/paper-uniform-v0", num_envs=E, seed=0, n_uavs=4)`` returns that
  SB3 ``VecEnv`` with ``E`` physical envs, i.e. ``E * U`` sub-envs and SB3's 4-tuple ``step``.
  ``gymnasium.make`` of the id raises Gymnasium's "entry_point is not specified" error.

The entry points are ``"module:function"`` strings into :mod:`uavsb3.integrations.factories`,
so registering imports neither torch nor the simulator: only Gymnasium and PettingZoo, which
the package needs anyway. The version is bumped whenever a rule change makes the same seed
and actions give other observations or rewards.
"""

from __future__ import annotations

import gymnasium
import pettingzoo

from uavsb3.core.config import PRESETS

__all__ = ["ENV_IDS", "VERSION", "env_id", "register_envs"]

#: The version suffix of every id (bumped when a rule change alters trajectories).
VERSION = 0

_PARALLEL_ENTRY = "uavsb3.integrations.factories:preset_parallel_env"
_AEC_ENTRY = "uavsb3.integrations.factories:preset_aec_env"
_VECTOR_ENTRY = "uavsb3.integrations.factories:preset_vec_env"


def env_id(preset: str) -> str:
    """The registered id of a preset: ``uavsb3/<preset>-v<VERSION>``.

    :param preset: a key of :data:`~uavsb3.core.config.PRESETS`.
    :raises ValueError: for a name that is not a preset.
    """
    if preset not in PRESETS:
        raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {preset!r}")
    return f"uavsb3/{preset}-v{VERSION}"


#: ``{id: preset}`` for every preset (what :func:`register_envs` registers).
ENV_IDS: dict[str, str] = {env_id(name): name for name in PRESETS}


def register_envs() -> list[str]:
    """Register every id of :data:`ENV_IDS` that is not registered yet (idempotent).

    :return: the ids registered by this call (empty when all were there already).
    """
    added = []
    for id_, preset in ENV_IDS.items():
        new = False
        if id_ not in pettingzoo.parallel_registry:
            pettingzoo.register("parallel", id_, entry_point=_PARALLEL_ENTRY,
                                kwargs={"preset": preset})
            new = True
        if id_ not in pettingzoo.aec_registry:
            pettingzoo.register("aec", id_, entry_point=_AEC_ENTRY, kwargs={"preset": preset})
            new = True
        if id_ not in gymnasium.registry:
            gymnasium.register(id_, vector_entry_point=_VECTOR_ENTRY, kwargs={"preset": preset})
            new = True
        if new:
            added.append(id_)
    return added

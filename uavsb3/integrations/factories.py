"""The entry points of the registered ids (:mod:`uavsb3.integrations.registration`).

Loaded by PettingZoo / Gymnasium on the first ``make`` of an id, not at ``import uavsb3``:
this module imports the envs (and through the SB3 ``VecEnv``, torch).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.aec import UAVAECEnv, aec_env
from uavsb3.envs.parallel import UAVParallelEnv, parallel_env
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.integrations.registration import env_id

__all__ = ["preset_parallel_env", "preset_vec_env", "scenario_for"]

_FIELDS = tuple(f.name for f in dataclasses.fields(ScenarioConfig))


def scenario_for(preset: str, max_cycles: int | None = None,
                 **overrides: Any) -> ScenarioConfig:
    """The scenario a registered id builds: the preset with keyword overrides.

    :param preset: a key of :data:`~uavsb3.core.config.PRESETS` (fixed by the id).
    :param max_cycles: PettingZoo's name for the episode length: an alias of ``horizon``.
    :param overrides: :class:`~uavsb3.core.config.ScenarioConfig` fields.
    :raises ValueError: for an unknown preset or keyword, a ``config`` keyword (an id fixes
        its scenario), ``max_cycles`` disagreeing with ``horizon``, or a bad field value.
    """
    where = env_id(preset)  # refuses a name that is not a preset
    if "config" in overrides:
        raise ValueError(f"config: {where} fixes its preset; pass ScenarioConfig fields as "
                         f"keywords (e.g. n_uavs=4), or call uavsb3.parallel_env(config)")
    unknown = sorted(set(overrides) - set(_FIELDS))
    if unknown:
        raise ValueError(f"{where}: unknown keyword(s) {unknown}; expected ScenarioConfig "
                         f"fields {sorted(_FIELDS)}, render_mode or max_cycles")
    if max_cycles is not None:
        if "horizon" in overrides and overrides["horizon"] != max_cycles:
            raise ValueError(f"max_cycles: an alias of horizon; got max_cycles={max_cycles!r} "
                             f"and horizon={overrides['horizon']!r}")
        overrides["horizon"] = max_cycles
    return ScenarioConfig.preset(preset, **overrides)


def preset_parallel_env(preset: str, render_mode: str | None = None,
                        max_cycles: int | None = None, **overrides: Any) -> UAVParallelEnv:
    """PettingZoo entry point: the :class:`~uavsb3.envs.parallel.UAVParallelEnv` of a preset.

    :param preset: fixed by the id (``uavsb3/<preset>-v0``).
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    :param max_cycles: alias of ``horizon`` (what ``pettingzoo.make(..., max_cycles=n)`` sets).
    :param overrides: :class:`~uavsb3.core.config.ScenarioConfig` fields.
    """
    return parallel_env(scenario_for(preset, max_cycles, **overrides), render_mode=render_mode)


def preset_aec_env(preset: str, render_mode: str | None = None,
                   max_cycles: int | None = None, **overrides: Any) -> UAVAECEnv:
    """PettingZoo entry point: the :class:`~uavsb3.envs.aec.UAVAECEnv` of a preset (the UAVs
    take their turns in each slot's turn order; the face for ``obs_intents``).

    :param preset: fixed by the id (``uavsb3/<preset>-v0``).
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    :param max_cycles: alias of ``horizon``.
    :param overrides: :class:`~uavsb3.core.config.ScenarioConfig` fields.
    """
    return aec_env(scenario_for(preset, max_cycles, **overrides), render_mode=render_mode)


def preset_vec_env(num_envs: int = 1, preset: str = "paper-uniform", seed: int | None = None,
                   backend: str = "native", render_mode: str | None = None,
                   **overrides: Any) -> VecEnv:
    """Gymnasium ``vector_entry_point``: the SB3 ``VecEnv`` of a preset.

    ``num_envs`` counts physical envs (fields); the result has ``num_envs * n_uavs`` sub-envs
    and SB3's ``VecEnv`` API (``step`` returns ``obs, rewards, dones, infos``), not
    Gymnasium's ``VectorEnv`` API. Its ``metadata["autoreset_mode"]`` says
    ``SAME_STEP``: a finished env is reset inside the step that ended it and the last
    observation is in ``infos[i]["terminal_observation"]`` (SB3's convention).

    :param num_envs: physical envs (what ``gymnasium.make_vec(id, num_envs=...)`` passes).
    :param preset: fixed by the id.
    :param seed: physical env ``e`` resets with ``seed + e`` at the first ``reset()``.
    :param backend: ``"native"`` or ``"supersuit"`` (see :func:`uavsb3.make_vec_env`).
    :param render_mode: native backend only.
    :param overrides: :class:`~uavsb3.core.config.ScenarioConfig` fields.
    """
    venv = make_vec_env(scenario_for(preset, **overrides), n_envs=num_envs, backend=backend,
                        seed=seed, render_mode=render_mode)
    # An instance copy: the class-level dict is shared by every VecEnv of the class.
    venv.metadata = {**venv.metadata, "autoreset_mode": AutoresetMode.SAME_STEP}
    return venv

"""SB3 ``VecEnv`` faces of the simulator, with parameter sharing: one sub-env per UAV.

Sub-env ``i = e * U + u`` is UAV ``u`` of physical env ``e``. Two backends build the same thing:

- ``"native"`` (:class:`UAVVecEnv`) steps the batched :class:`~uavsb3.core.sim.UAVSim` directly;
- ``"supersuit"`` builds it the PettingZoo way, ``pettingzoo_env_to_vec_env_v1`` +
  ``concat_vec_envs_v1``, over :class:`~uavsb3.envs.parallel.UAVParallelEnv` copies.

Seeding: ``seed(s)`` (or ``make_vec_env(..., seed=s)``) makes physical env ``e`` reset with seed
``s + e`` at the next ``reset()``, on both backends (SuperSuit's ``ConcatVecEnv`` convention), so
the same seed and actions give the same observations, rewards, dones and infos.

Action masks (native backend): computed once per step (after the auto-reset) and once per
``reset()``, on first use; the infos' ``action_mask`` and ``action_masks()`` /
``env_method("action_masks")`` all read that one array.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.envs.parallel import (
    check_vec_actions,
    parallel_env,
    refuse_intents,
    resolve_config,
    uav_infos,
)
from uavsb3.envs.render import render_ansi, render_rgb

__all__ = ["UAVVecEnv", "make_vec_env", "BACKENDS"]

BACKENDS = ("native", "supersuit")


class _StepInfos(Sequence):
    """The per-sub-env info dicts of one step, built on first access.

    SB3 wants a list of dicts; building ``n_envs * U`` dicts every slot would cost more than the
    physics, so each env's dicts are made only when something reads them.
    """

    def __init__(self, sim: UAVSim, ssl: np.ndarray, done: np.ndarray, terminal: np.ndarray):
        # Captured now: the caller auto-resets finished envs right after.
        self._battery = sim.battery.copy()
        self._row_col = sim.row_col.copy()
        # Set by step_wait after the auto-reset: the masks of the next observation (at an
        # episode end, the new episode's, as SuperSuit merges the reset infos in).
        self._masks: np.ndarray | None = None
        self._ssl = ssl
        self._terminal = terminal
        self._final = {int(e): sim.episode_metrics(int(e)) for e in np.flatnonzero(done)}
        self._built: dict[int, list[dict[str, Any]]] = {}
        self._U = sim.n_uavs
        self._len = sim.n_envs * sim.n_uavs

    def __len__(self) -> int:
        return self._len

    def _env_infos(self, e: int) -> list[dict[str, Any]]:
        if e not in self._built:
            infos = uav_infos(self._battery[e], self._row_col[e], float(self._ssl[e]),
                              self._final.get(e))
            for u, info in enumerate(infos):
                info["action_mask"] = self._masks[e, u]
            if e in self._final:
                for u, info in enumerate(infos):
                    info["terminal_observation"] = self._terminal[e, u]
            self._built[e] = infos
        return self._built[e]

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._len))]
        if i < 0:
            i += self._len
        if not 0 <= i < self._len:
            raise IndexError(i)
        return self._env_infos(i // self._U)[i % self._U]


class UAVVecEnv(VecEnv):
    """Native batched ``VecEnv``: ``n_envs`` physical envs × ``n_uavs`` UAV sub-envs.

    :param config: the scenario.
    :param n_envs: number of physical envs stepped together.
    :param seed: seed of physical env 0 at the first reset (env e gets ``seed + e``).
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None (renders physical env 0).
    """

    metadata = {"render_modes": ["rgb_array", "ansi"]}

    #: ``(n_envs, n_uavs, 11)`` bool masks of the current state, shared by the step's infos
    #: and :meth:`action_masks`; None until first asked for after a step or reset. (A class
    #: default, so an env pickled before the cache existed still unpickles.)
    _mask_cache: np.ndarray | None = None

    def __init__(self, config: ScenarioConfig, n_envs: int = 1, seed: int | None = None,
                 render_mode: str | None = None):
        refuse_intents(config, "the SB3 VecEnv")
        self.config = config
        self.sim = UAVSim(config, n_envs)
        self.n_physical = n_envs
        self.n_uavs = config.n_uavs
        w = self.sim.geometry.window
        obs_space = spaces.Box(0.0, 1.0, (self.sim.n_obs_channels, w, w), np.float32)
        self.render_mode = render_mode  # read back by VecEnv.__init__ through get_attr
        super().__init__(n_envs * config.n_uavs, obs_space, spaces.Discrete(N_ACTIONS))
        self._pending_seeds: list[int | None] = [None] * n_envs
        if seed is not None:
            self.seed(seed)
        self._actions: np.ndarray | None = None

    # --------------------------------------------------------------- VecEnv API
    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        if seed is None:
            seed = int(np.random.randint(0, 2**31 - 1))
        self._pending_seeds = [seed + e for e in range(self.n_physical)]
        return [seed + e for e in range(self.n_physical) for _ in range(self.n_uavs)]

    def reset(self) -> np.ndarray:
        self.sim.reset(seeds=self._pending_seeds)
        self._mask_cache = None
        self._pending_seeds = [None] * self.n_physical
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._flat_obs(self.sim.observe())

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions)
        if actions.shape not in ((self.num_envs,), (self.num_envs, 1)):
            raise ValueError(f"actions: expected shape ({self.num_envs},), got {actions.shape}")
        self._actions = actions.reshape(self.n_physical, self.n_uavs)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        result = self.sim.step(self._actions)
        self._mask_cache = None
        self._actions = None
        obs = self.sim.observe()
        done = result.truncated
        infos = _StepInfos(self.sim, result.ssl, done, terminal=obs)
        if done.any():
            envs = np.flatnonzero(done)
            self.sim.reset(envs)  # auto-reset, continuing each env's generator
            obs = obs.copy()
            obs[envs] = self.sim.observe()[envs]
        # The one mask computation of this step; int8 view of the same memory (PettingZoo's
        # info convention), the bool array itself for action_masks().
        infos._masks = self._masks().view(np.int8)
        rewards = result.rewards.astype(np.float32).ravel()
        dones = np.repeat(done, self.n_uavs)
        return self._flat_obs(obs), rewards, dones, infos

    def _flat_obs(self, obs: np.ndarray) -> np.ndarray:
        return obs.reshape(self.num_envs, *obs.shape[2:])

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): UAVVecEnv sub-envs share one "
                             "simulator; attributes cannot be set per sub-env")

    def _masks(self) -> np.ndarray:
        """The cached ``(n_envs, n_uavs, 11)`` masks of the current state (computed if stale)."""
        if self._mask_cache is None:
            self._mask_cache = self.sim.action_masks()
        return self._mask_cache

    def action_masks(self) -> np.ndarray:
        """``(num_envs, 11)`` bool valid-action masks of every UAV sub-env (docs/obs.md §8),
        for the state the latest observation was taken in (after an auto-reset, the new
        episode's). Computed once per step or reset and shared with the step's infos: read,
        do not modify (the next step makes a new array)."""
        return self._masks().reshape(self.num_envs, N_ACTIONS)

    def has_attr(self, attr_name: str) -> bool:
        return hasattr(self, attr_name)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        if method_name == "action_masks":
            # sb3-contrib's get_action_masks(venv) convention: one (11,) mask per sub-env.
            masks = self.action_masks()
            return [masks[i] for i in self._get_indices(indices)]
        raise AttributeError(f"env_method({method_name!r}): UAVVecEnv has no per-sub-env "
                             "gymnasium envs (only 'action_masks' is answered)")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def get_images(self) -> Sequence[np.ndarray | None]:

        return [render_rgb(self.sim, e) for e in range(self.n_physical)]

    def render(self, mode: str | None = None):

        mode = mode or self.render_mode
        if mode == "ansi":
            return render_ansi(self.sim, 0)
        if mode == "rgb_array":
            return render_rgb(self.sim, 0)
        return None


def _supersuit_vec_env(config: ScenarioConfig, n_envs: int, seed: int | None) -> VecEnv:
    import supersuit as ss
    from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper

    class SuperSuitVecEnv(SB3VecEnvWrapper):
        """SuperSuit's SB3 wrapper, with SB3's ``seed()`` → next ``reset()`` contract.

        SuperSuit's wrapper forwards ``seed`` to gymnasium's vector env, which has no ``seed``
        method in gymnasium 1.x; here the seed is kept and given to ``ConcatVecEnv.reset``.
        """

        def __init__(self, venv, seed: int | None):
            super().__init__(venv)
            self._pending_seed = seed

        def seed(self, seed: int | None = None):
            self._pending_seed = seed
            return [None if seed is None else seed + e for e in range(n_envs)
                    for _ in range(config.n_uavs)]

        def reset(self):
            obs, self.reset_infos = self.venv.reset(seed=self._pending_seed)
            self._pending_seed = None
            return obs

        def step_async(self, actions):
            # Checked here: SuperSuit would fail deep inside numpy on a bad shape or dtype.
            super().step_async(check_vec_actions(actions, self.num_envs))

        def action_masks(self) -> np.ndarray:
            """``(num_envs, 11)`` masks read from each PettingZoo env's simulator
            (docs/obs.md §8); the same as the native backend's."""
            return np.concatenate([vec.par_env.unwrapped.sim.action_masks()[0]
                                   for vec in self.venv.vec_envs])

        def has_attr(self, attr_name: str) -> bool:
            return attr_name == "action_masks" or super().has_attr(attr_name)

        def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
            if method_name == "action_masks":
                masks = self.action_masks()
                return [masks[i] for i in self._get_indices(indices)]
            return super().env_method(method_name, *method_args, indices=indices,
                                      **method_kwargs)

    markov = ss.pettingzoo_env_to_vec_env_v1(parallel_env(config))
    concat = ss.concat_vec_envs_v1(markov, n_envs, num_cpus=0, base_class="gymnasium")
    return SuperSuitVecEnv(concat, seed)


def make_vec_env(config: ScenarioConfig | str | None = None, n_envs: int = 1,
                 backend: str = "native", seed: int | None = None,
                 render_mode: str | None = None, **overrides: Any) -> VecEnv:
    """An SB3 ``VecEnv`` with ``n_envs * n_uavs`` sub-envs, one per UAV (parameter sharing).

    :param config: a :class:`ScenarioConfig`, a preset name, or None for ``paper-uniform``.
    :param n_envs: number of independent physical envs (fields).
    :param backend: ``"native"`` (batched core) or ``"supersuit"`` (PettingZoo + SuperSuit).
    :param seed: physical env ``e`` resets with ``seed + e`` at the first ``reset()``.
    :param render_mode: native backend only: ``"rgb_array"``, ``"ansi"`` or None.
    :param overrides: ``ScenarioConfig`` fields to change.
    """
    config = resolve_config(config, **overrides)
    if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
        raise ValueError(f"n_envs: expected an integer >= 1, got {n_envs!r}")
    if backend == "native":
        return UAVVecEnv(config, int(n_envs), seed=seed, render_mode=render_mode)
    if backend == "supersuit":
        return _supersuit_vec_env(config, int(n_envs), seed)
    raise ValueError(f"backend: expected one of {BACKENDS}, got {backend!r}")


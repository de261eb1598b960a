"""The one interface every method is evaluated through (docs/model.md §13).

A :class:`Scheduler` picks the actions of *all* UAVs of a batch of envs at once:

``reset(n_envs, seeds=None, config=None)``
    called after the simulator has been reset, with the number of envs, the seed each env
    was reset with (None where unseeded) and the scenario. A scheduler with memory (LSTM
    state, a charging latch, a random generator) clears it here.
``act(obs, full_state) -> actions``
    ``obs`` is ``UAVSim.observe()``, shape ``(E, U, 4, 9, 9)`` float32 (docs/obs.md §7); the
    return value is an ``(E, U)`` integer array of action ids in ``[0, 10]`` (docs/model.md §3).

``full_state`` format
    the :class:`~uavsb3.core.sim.UAVSim` itself, **read-only by convention**. It is the
    complete information of docs/obs.md §11 (``row_col``, ``battery``, ``demand``, ``slots``,
    ``servers_last``, ``chargers_last``, ``t``, ``turn_rank()``, ``remaining_demand()``,
    ``free_slots()``, ``geometry``, ``config``), batched ``(E, ...)``, with no copy per slot.
    Decentralised methods (learned policies, the greedy and random heuristics) must ignore
    it and use ``obs`` only; the complete-information EPG baseline reads it. A scheduler
    must never call ``step``/``reset`` on it or write to its arrays.

:class:`SB3Scheduler` adapts any Stable-Baselines3 / sb3-contrib model (recurrent or not),
with parameter sharing: sample ``e * U + u`` of one ``predict`` call is UAV ``u`` of env
``e``, the same layout as :func:`uavsb3.envs.vec_env.make_vec_env`.
"""

from __future__ import annotations

import inspect
import json
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from uavsb3.algorithms.registry import ALGOS, algo_class
from uavsb3.core.config import OBSERVATION_OPTIONS, ScenarioConfig

if TYPE_CHECKING:
    from uavsb3.core.sim import UAVSim

__all__ = ["Scheduler", "SB3Scheduler", "check_obs", "observed_config"]


@runtime_checkable
class Scheduler(Protocol):
    """Chooses the actions of every UAV of a batch of envs (see the module docstring).

    What a scheduler observes is its own property: one may also have an
    ``observation_options()`` method returning the observation fields of
    :class:`~uavsb3.core.config.ScenarioConfig` it needs (:data:`~uavsb3.core.config.
    OBSERVATION_OPTIONS`, e.g. ``{"obs_own_action": True}``); :func:`uavsb3.evaluate` then
    builds its simulator with them (:func:`observed_config`). Those options change what is
    observed, never the rules, so the coverage stays comparable across methods. A scheduler
    without it observes the scenario as given.
    """

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        """Start new episodes in all ``n_envs`` envs (env e was reset with ``seeds[e]``)."""

    def act(self, obs: np.ndarray, full_state: UAVSim) -> np.ndarray:
        """``(E, U)`` action ids for ``obs`` of shape ``(E, U, C, W, W)``."""


def accepts_action_masks(predict: Any) -> bool:
    """Whether ``predict`` takes an ``action_masks`` keyword (sb3-contrib's masked models)."""
    try:
        return "action_masks" in inspect.signature(predict).parameters
    except (TypeError, ValueError):
        return False


def check_obs(obs: Any) -> np.ndarray:
    """Validate a batched observation ``(E, U, C, W, W)`` and return it as an array."""
    obs = np.asarray(obs)
    if obs.ndim != 5:
        raise ValueError(f"obs: expected shape (n_envs, n_uavs, C, W, W), got {obs.shape}")
    return obs


# Policy-class modules whose algorithm is unambiguous, for ``load(path)`` without ``algo``.
_POLICY_MODULE_TO_ALGO = {
    "sb3_contrib.common.recurrent.policies": "recurrent_ppo",
    "stable_baselines3.dqn.policies": "dqn",
    "sb3_contrib.qrdqn.policies": "qrdqn",
}


def _infer_algo(path: Path) -> str:
    """Guess the algorithm of an SB3 ``.zip`` from the policy class it records."""
    try:
        with zipfile.ZipFile(path) as zf:
            data = json.loads(zf.read("data"))
    except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as err:
        raise ValueError(f"path: {path} is not a Stable-Baselines3 .zip ({err})") from err
    module = str(data.get("policy_class", {}).get("__module__", ""))
    if module in _POLICY_MODULE_TO_ALGO:
        return _POLICY_MODULE_TO_ALGO[module]
    raise ValueError(f"algo: cannot tell the algorithm of {path} from its policy class "
                     f"(module {module!r}); pass algo= one of {sorted(ALGOS)}")


def observed_config(scheduler: Any, config: ScenarioConfig) -> ScenarioConfig:
    """``config`` with the observation options ``scheduler`` declares (its
    ``observation_options()``; none declared: ``config`` itself).

    :raises ValueError: when it declares a field that is not an observation option (a
        scheduler chooses what it observes, never the rules or the field).
    """
    declare = getattr(scheduler, "observation_options", None)
    if declare is None:
        return config
    options = dict(declare() if callable(declare) else declare)
    unknown = sorted(set(options) - set(OBSERVATION_OPTIONS))
    if unknown:
        raise ValueError(f"observation_options of {type(scheduler).__name__}: {unknown} "
                         f"are not observation options (allowed: {list(OBSERVATION_OPTIONS)}); "
                         "a scheduler chooses what it observes, not the rules")
    changed = {k: v for k, v in options.items() if getattr(config, k) != v}
    return config.replace(**changed) if changed else config


class SB3Scheduler:
    """Run a trained SB3 / sb3-contrib model as a :class:`Scheduler` (parameter sharing).

    Recurrent models are handled generically: every call passes ``state`` and
    ``episode_start`` to ``model.predict`` and keeps the state it returns (feed-forward SB3
    models ignore both and return None), so RecurrentPPO, A2CLSTM and DRQN need no special
    case. ``episode_start`` is True for every UAV on the first call after :meth:`reset`.

    Action masks (docs/obs.md §8): when ``model.predict`` takes an ``action_masks`` keyword
    (``MaskableRecurrentPPO``, sb3-contrib's ``MaskablePPO``, ...) and ``act`` gets the
    simulator, each call passes ``full_state.action_masks().reshape(-1, 11)`` (a UAV's own
    knowledge, so the method stays decentralised). Models without it (PPO, DQN, ...) are
    called as before, and so is a model that says it was trained without masks
    (``model.use_masks is False``: an ``A2CLSTM`` / ``DRQN`` of the paper's penalty form, whose
    ``predict`` takes masks all the same): it is evaluated in the form it was trained in.

    :param model: anything with SB3's ``predict(obs, state, episode_start, deterministic)``.
    :param deterministic: greedy actions (True, the usual evaluation) or sampled ones.
    :param use_masks: pass the action masks to a model that takes them (default True); False
        runs a masked model unmasked.
    """

    def __init__(self, model: Any, deterministic: bool = True, use_masks: bool = True):
        if not callable(getattr(model, "predict", None)):
            raise ValueError(f"model: expected an object with a predict() method, got "
                             f"{type(model).__name__}")
        self.model = model
        self.deterministic = bool(deterministic)
        self.use_masks = (bool(use_masks) and accepts_action_masks(model.predict)
                          and getattr(model, "use_masks", None) is not False)
        self._state: Any = None
        self._episode_start: np.ndarray | None = None

    @classmethod
    def load(cls, path: str | Path, algo: str | None = None, deterministic: bool = True,
             device: str = "auto", use_masks: bool = True, **kwargs: Any) -> SB3Scheduler:
        """Load a saved ``.zip``; ``algo`` names the class (see :data:`ALGOS`).

        ``use_masks`` as in the class; ``kwargs`` go to the algorithm's ``load``.

        Without ``algo`` the class is inferred from the recorded policy class where that is
        unambiguous (RecurrentPPO's policy, DQN's); otherwise a :class:`ValueError` asks for it.
        """
        path = Path(path)
        if not path.exists() and path.with_suffix(".zip").exists():
            path = path.with_suffix(".zip")
        if not path.is_file():
            raise ValueError(f"path: expected an existing model .zip, got {str(path)!r}")
        algo_cls = algo_class(algo if algo is not None else _infer_algo(path))
        return cls(algo_cls.load(path, device=device, **kwargs), deterministic=deterministic,
                   use_masks=use_masks)

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        self._state = None
        self._episode_start = None
        self._n_envs = int(n_envs)

    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        E, U = obs.shape[:2]
        flat = obs.reshape(E * U, *obs.shape[2:])
        if self._episode_start is None or self._episode_start.shape[0] != E * U:
            self._episode_start = np.ones(E * U, dtype=bool)
            self._state = None
        extra = {}
        if self.use_masks and full_state is not None:
            extra["action_masks"] = np.asarray(full_state.action_masks()).reshape(E * U, -1)
        actions, state = self.model.predict(flat, state=self._state,
                                            episode_start=self._episode_start,
                                            deterministic=self.deterministic, **extra)
        self._state = state
        self._episode_start = np.zeros(E * U, dtype=bool)
        return np.asarray(actions).reshape(E, U).astype(np.int64)

    def __repr__(self) -> str:
        return f"SB3Scheduler({type(self.model).__name__}, deterministic={self.deterministic})"

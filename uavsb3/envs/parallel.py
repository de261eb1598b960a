"""UAV serving-and-charging swarm as a PettingZoo ``ParallelEnv``.

| | |
|---|---|
| Import | ``from uavsb3 import parallel_env`` |
| Actions | Discrete(11): 0 REST, 1 SERVE, 2 CHARGE, 3..10 FLY N, NE, E, SE, S, SW, W, NW |
| Parallel API | Yes |
| Agents | ``agents = ["uav_0", ..., "uav_{U-1}"]`` (U = ``config.n_uavs``, 12 by default) |
| Action shape | ``()`` |
| Observation shape | ``(4, 9, 9)`` with the default radii |
| Observation values | [0, 1] |

A swarm of UAVs acts as aerial base stations over a grid of subareas with uneven demand
(paper §III). Every slot each UAV chooses to rest, serve the subareas around it, charge at a
station, or fly to a neighbouring cell; the UAVs act in a fresh random turn order each slot,
which decides who counts among the first d_a servers of a subarea and who gets a free charging
slot (docs/model.md §4–§5). A subarea is satisfied (z_a = d_a) when at least d_a UAVs serve it.

Observation (docs/obs.md §7), centred on the UAV: channel 0 remaining demand d'_a / max d,
channel 1 free charging slots / max slots, channel 2 mask of existing cells within
``obs_radius_m``, channel 3 own battery b / b_max broadcast. Nothing outside the observation
disk leaks in.

Rewards (paper §V-A): a server earns the sum of d_a over satisfied subareas it serves where it is
among the first d_a servers; FLY earns ``rewards.fly`` (``rewards.off_grid`` off the field);
SERVE/FLY without energy earn ``rewards.no_energy``; a successful CHARGE earns
``rewards.charge * (1 - b/b_max)``, a failed one ``rewards.charge_fail``.

Episodes never terminate early; every agent is truncated together at ``horizon``.
Infos carry per agent ``battery_kj``, ``position`` and the slot SSL ``ssl``; at truncation also
``coverage_ratio``, ``residual_energy_ratio``, action shares and failure counts, and
``TimeLimit.truncated = True`` so SB3 bootstraps truncated episodes on every backend.

Arguments: ``parallel_env(config=None, render_mode=None, **overrides)`` where ``config`` is a
:class:`~uavsb3.ScenarioConfig`, a preset name or None (``paper-uniform``), and ``overrides``
are ``ScenarioConfig`` fields. ``render_mode`` is ``"rgb_array"``, ``"ansi"`` or None.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.envs.render import render_frame

__all__ = ["STATE_CHANNELS", "UAVParallelEnv", "check_vec_actions", "global_state",
           "parallel_env", "refuse_intents", "resolve_config", "uav_infos"]

RENDER_MODES = ("rgb_array", "ansi")

#: The channels of :meth:`UAVParallelEnv.state` / :func:`global_state`, in order, each a
#: ``(rows, cols)`` map scaled into [0, 1] (docs/environment.md, "Global state").
STATE_CHANNELS = (
    "demand",            # d_a / demand scale
    "remaining_demand",  # d'_a / demand scale (after the slot just played)
    "uav_count",         # UAVs over the cell / U
    "uav_battery",       # sum of b / b_max of the UAVs over the cell / U
    "station_slots",     # charging slots of the station on the cell / slot scale
    "station_occupied",  # slots taken in the slot just played / slot scale
    "slot",              # t / horizon, the same on every cell
    "uav_failed",        # failed UAVs over the cell / U (config.failures; else 0)
)


def global_state(sim: UAVSim) -> np.ndarray:
    """``(E, 8, rows, cols)`` float32: the global state of every env of ``sim``.

    The demand and slot scales are the observation's (``sim.demand_scale``,
    ``sim.slot_scale``: config constants), so a state and an observation agree on a cell.
    Channel order: :data:`STATE_CHANNELS`.
    """
    cfg = sim.config
    E, U, n = sim.n_envs, sim.n_uavs, cfg.n_cells
    out = np.empty((E, len(STATE_CHANNELS), n), dtype=np.float32)
    out[:, 0] = sim.demand / sim.demand_scale
    out[:, 1] = sim.remaining_demand() / sim.demand_scale
    at = (np.arange(E)[:, None] * n + sim.cell).ravel()

    def per_cell(weights: np.ndarray | None) -> np.ndarray:
        return np.bincount(at, weights=weights, minlength=E * n).reshape(E, n) / U

    out[:, 2] = per_cell(None)
    out[:, 3] = per_cell((sim.battery / cfg.battery_kj).ravel())
    out[:, 4] = sim.slots / sim.slot_scale
    out[:, 5] = sim.chargers_last / sim.slot_scale
    out[:, 6] = (sim.t / cfg.horizon)[:, None]
    out[:, 7] = per_cell(sim.failed.ravel().astype(np.float64))
    return out.reshape(E, len(STATE_CHANNELS), *cfg.grid)


def refuse_intents(config: ScenarioConfig, face: str) -> None:
    """Refuse ``obs_intents`` on a face where every UAV acts at once (docs/model.md §14.1).

    :raises ValueError: naming the option when ``config`` has it.
    """
    if config.obs_intents:
        raise ValueError(f"obs_intents: {face} takes every UAV's action at once, so no UAV can "
                         "see the choices made before its turn; local intent sharing is not "
                         "supported there (use the AEC env, uavsb3.envs.aec_env, or act in "
                         "turn order with UAVSim.observe_with_intents as PolicyScheduler does)")


def resolve_config(config: ScenarioConfig | str | None = None,
                   **overrides: Any) -> ScenarioConfig:
    """A config object from a config, a preset name or None (``paper-uniform``) + overrides."""
    if config is None:
        config = "paper-uniform"
    if isinstance(config, str):
        return ScenarioConfig.preset(config, **overrides)
    if not isinstance(config, ScenarioConfig):
        raise ValueError(f"config: expected a ScenarioConfig, a preset name or None, got "
                         f"{type(config).__name__}")
    return config.replace(**overrides) if overrides else config


def uav_infos(battery: np.ndarray, row_col: np.ndarray, ssl: float,
              final: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """Per-UAV info dicts of one env after a step (the one builder every face uses).

    :param battery: ``(U,)`` batteries after the step; ``row_col``: ``(U, 2)`` cells.
    :param ssl: the slot's SSL; ``final``: episode metrics when the episode just ended.
    """
    infos = [{"battery_kj": b, "position": (r, c), "ssl": ssl}
             for b, (r, c) in zip(battery.tolist(), row_col.tolist())]
    if final is not None:
        for info in infos:
            info.update(final)
            info["TimeLimit.truncated"] = True
    return infos


def setup_face(env: Any, config: ScenarioConfig | None, render_mode: str | None) -> None:
    """What every PettingZoo face of one env sets up alike (the parallel and the AEC env):
    the checked render mode, the config, a one-env simulator, the agents and their cached
    spaces."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode: expected one of {RENDER_MODES} or None, "
                         f"got {render_mode!r}")
    env.config = config if config is not None else ScenarioConfig()
    env.render_mode = render_mode
    env.sim = UAVSim(env.config, n_envs=1)
    env.possible_agents = [f"uav_{u}" for u in range(env.config.n_uavs)]
    env.agents = []
    env._index = {agent: u for u, agent in enumerate(env.possible_agents)}
    w = env.sim.geometry.window
    env._obs_space = spaces.Box(0.0, 1.0, (env.sim.n_obs_channels, w, w), np.float32)
    env._act_space = spaces.Discrete(N_ACTIONS)


class UAVParallelEnv(ParallelEnv):
    """PettingZoo face of :class:`~uavsb3.core.sim.UAVSim` (one env, U agents)."""

    metadata = {"render_modes": list(RENDER_MODES), "name": "uavsb3_v0",
                "is_parallelizable": True, "render_fps": 5}

    def __init__(self, config: ScenarioConfig | None = None, render_mode: str | None = None):
        refuse_intents(config if config is not None else ScenarioConfig(),
                       "the PettingZoo parallel env")
        setup_face(self, config, render_mode)
        #: The space of :meth:`state` (PettingZoo's attribute; TorchRL's wrapper reads it).
        self.state_space = spaces.Box(0.0, 1.0, (len(STATE_CHANNELS), *self.config.grid),
                                      np.float32)
        self._last_slot = None

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_space

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.sim.reset(seeds=[seed])
        self.agents = self.possible_agents[:]
        self._last_slot = None
        masks = self.sim.action_masks()[0]
        return self._observations(), {agent: {"action_mask": masks[u].astype(np.int8)}
                                      for agent, u in self._index.items()}

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("step() called after the episode was truncated; call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions: unknown agent(s) {sorted(unknown)}; "
                             f"expected keys {self.agents}")
        missing = [agent for agent in self.agents if agent not in actions]
        if missing:
            raise ValueError(f"actions: missing action for agent(s) {missing}")
        acts = np.array([[_action_id(a, actions[a]) for a in self.possible_agents]])
        result = self.sim.step(acts)
        self._last_slot = result
        obs = self._observations()
        rewards = {a: float(result.rewards[0, u]) for a, u in self._index.items()}
        truncated = bool(result.truncated[0])
        terminations = dict.fromkeys(self.possible_agents, False)
        truncations = dict.fromkeys(self.possible_agents, truncated)
        final = self.sim.episode_metrics(0) if truncated else None
        infos = dict(zip(self.possible_agents, uav_infos(
            self.sim.battery[0], self.sim.row_col[0], float(result.ssl[0]), final)))
        masks = self.sim.action_masks()[0]  # docs/obs.md §8: the valid actions of the next slot
        for agent, u in self._index.items():
            infos[agent]["action_mask"] = masks[u].astype(np.int8)
        if truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def _observations(self) -> dict[str, np.ndarray]:
        obs = self.sim.observe()[0]
        return {agent: obs[u] for agent, u in self._index.items()}

    def state(self) -> np.ndarray:
        """The global state of the current slot, ``(8, rows, cols)`` float32 in [0, 1].

        The whole field on the grid, one channel per :data:`STATE_CHANNELS` entry (layout in
        docs/environment.md, "Global state"): what a centralised critic (MAPPO, QMIX) reads;
        it is *not* a UAV's observation. Its space is :attr:`state_space`.
        """
        return global_state(self.sim)[0]

    def full_state(self) -> dict[str, Any]:
        """Complete information (positions, batteries, demand, slots) of the current slot as
        named arrays: :meth:`UAVSim.full_state` of the one env (what ``state()`` returned
        before 2026-12-24)."""
        return self.sim.full_state(0)

    def render(self):
        return render_frame(self.sim, self.render_mode)

    def close(self) -> None:
        pass


def _bad_action(agent: str, value: Any) -> int:
    raise ValueError(f"actions[{agent!r}]: expected one integer action id in [0, "
                     f"{N_ACTIONS - 1}], got {value!r}")


def _action_id(agent: str, value: Any) -> int:
    """One agent's action as an int: an integer (or integral float) scalar in [0, 10];
    anything else (bools, NaN, 1.5, strings, arrays, None) is refused naming the agent."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return _bad_action(agent, value)
    if arr.ndim != 0 or arr.dtype == bool:
        return _bad_action(agent, value)
    if np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr) or arr != np.round(arr):
            return _bad_action(agent, value)
    elif not np.issubdtype(arr.dtype, np.integer):
        return _bad_action(agent, value)
    if not 0 <= arr < N_ACTIONS:
        raise ValueError(f"actions[{agent!r}]: expected ids in [0, {N_ACTIONS - 1}], got "
                         f"{value!r}")
    return int(arr)


def parallel_env(config: ScenarioConfig | str | None = None, render_mode: str | None = None,
                 **overrides: Any) -> UAVParallelEnv:
    """Build the PettingZoo env.

    :param config: a :class:`ScenarioConfig`, a preset name, or None for ``paper-uniform``.
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    :param overrides: ``ScenarioConfig`` fields to change (e.g. ``n_uavs=4``).
    """
    return UAVParallelEnv(resolve_config(config, **overrides), render_mode=render_mode)


def check_vec_actions(actions: Any, num_envs: int) -> np.ndarray:
    """Validate a VecEnv's actions (one id per sub-env) before any backend touches them.

    :param actions: ``(num_envs,)`` or ``(num_envs, 1)`` integer ids (integral floats allowed)
        in ``[0, 10]``.
    :param num_envs: the VecEnv's number of sub-envs.
    :return: the actions as a ``(num_envs,)`` int64 array.
    :raises ValueError: naming the shape, dtype or value that is wrong.
    """
    try:
        arr = np.asarray(actions)
    except (TypeError, ValueError) as err:
        raise ValueError(f"actions: expected an array of {num_envs} action ids, got "
                         f"{type(actions).__name__} ({err})") from None
    if arr.shape not in ((num_envs,), (num_envs, 1)):
        raise ValueError(f"actions: expected shape ({num_envs},), got {arr.shape}")
    arr = arr.reshape(num_envs)
    if np.issubdtype(arr.dtype, np.floating):
        bad = ~np.isfinite(arr) | (arr != np.round(arr))
        if bad.any():
            raise ValueError(f"actions: expected integer action ids, got "
                             f"{arr[bad][0]!r} at sub-env {int(np.flatnonzero(bad)[0])}")
    elif not np.issubdtype(arr.dtype, np.integer) or arr.dtype == bool:
        raise ValueError(f"actions: expected integer action ids, got dtype {arr.dtype}")
    out_of_range = (arr < 0) | (arr >= N_ACTIONS)
    if out_of_range.any():
        i = int(np.flatnonzero(out_of_range)[0])
        raise ValueError(f"actions: expected ids in [0, {N_ACTIONS - 1}], got {arr[i]!r} at "
                         f"sub-env {i}")
    return arr.astype(np.int64)

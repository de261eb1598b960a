"""The simulator as a PettingZoo ``AECEnv``: the UAVs take their turns in each slot's turn order.

The natural face for local intent sharing (``obs_intents``, docs/model.md §14.1): the agent
whose turn it is observes what the UAVs before it in this slot's order, inside its disk,
have just chosen (:meth:`~uavsb3.core.sim.UAVSim.observe_with_intents`). Without the option
it is the same slot in turn order, each UAV observing the paper's channels (and whichever
other options the scenario has).

One slot is U agent steps: ``agent_selection`` walks ``UAVSim.turn_order()``; the last
UAV's step resolves the slot (docs/model.md §4) with every choice at once, so the rules,
rewards and metrics are those of :class:`~uavsb3.envs.parallel.UAVParallelEnv` under the same
actions. Each agent's cumulative reward is that of the slot it last acted in. At the horizon
every agent is truncated, and each is then stepped once with ``None`` (PettingZoo's dead
step). Infos as in the parallel env (docs/obs.md §11), set when a slot resolves.

Arguments: ``aec_env(config=None, render_mode=None, **overrides)``, as
:func:`~uavsb3.envs.parallel.parallel_env`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv

from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.parallel import RENDER_MODES, _action_id, resolve_config, setup_face, uav_infos
from uavsb3.envs.render import render_frame

__all__ = ["UAVAECEnv", "aec_env"]


class UAVAECEnv(AECEnv):
    """PettingZoo AEC face of :class:`~uavsb3.core.sim.UAVSim` (one env, U agents, one turn
    each per slot in the slot's turn order).

    :param config: the scenario (default: ``ScenarioConfig()``).
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    """

    metadata = {"render_modes": list(RENDER_MODES), "name": "uavsb3_aec_v0",
                "is_parallelizable": False, "render_fps": 5}

    def __init__(self, config: ScenarioConfig | None = None, render_mode: str | None = None):
        super().__init__()
        setup_face(self, config, render_mode)
        self._order = np.arange(self.config.n_uavs)
        self._position = 0
        self._chosen = np.full((1, self.config.n_uavs), -1, dtype=np.int64)

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_space

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        self.sim.reset(seeds=[seed])
        self.agents = self.possible_agents[:]
        self.rewards = dict.fromkeys(self.agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(self.agents, 0.0)
        self.terminations = dict.fromkeys(self.agents, False)
        self.truncations = dict.fromkeys(self.agents, False)
        masks = self.sim.action_masks()[0]
        self.infos = {agent: {"action_mask": masks[u].astype(np.int8)}
                      for agent, u in self._index.items()}
        self._begin_slot()

    def _begin_slot(self) -> None:
        """The next slot's turns: its order, nobody has chosen yet."""
        self._order = self.sim.turn_order()[0]
        self._position = 0
        self._chosen[:] = -1
        self.agent_selection = self.possible_agents[self._order[0]]

    def observe(self, agent: str) -> np.ndarray:
        """``agent``'s observation now: with ``obs_intents``, showing the choices made so far
        this slot by the UAVs before it in the turn order (docs/obs.md §7)."""
        rows = (np.zeros(1, dtype=np.int64), np.array([self._index[agent]]))
        if self.config.obs_intents:
            return self.sim.observe_with_intents(self._chosen, upto=self._position,
                                                 rows=rows)[0]
        return self.sim.observe(rows=rows)[0]

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        self._chosen[0, self._index[agent]] = _action_id(agent, action)
        self._cumulative_rewards[agent] = 0.0
        self._position += 1
        if self._position < self.config.n_uavs:
            self._clear_rewards()
            self.agent_selection = self.possible_agents[self._order[self._position]]
        else:
            self._resolve_slot()
        self._accumulate_rewards()

    def _resolve_slot(self) -> None:
        """Step the simulator with every choice of the slot; rewards, infos, truncation."""
        result = self.sim.step(self._chosen)
        self.rewards = {a: float(result.rewards[0, u]) for a, u in self._index.items()}
        truncated = bool(result.truncated[0])
        final = self.sim.episode_metrics(0) if truncated else None
        self.infos = dict(zip(self.possible_agents, uav_infos(
            self.sim.battery[0], self.sim.row_col[0], float(result.ssl[0]), final),
            strict=True))
        masks = self.sim.action_masks()[0]  # docs/obs.md §8: the valid actions of the next slot
        for agent, u in self._index.items():
            self.infos[agent]["action_mask"] = masks[u].astype(np.int8)
        if truncated:
            self.truncations = dict.fromkeys(self.agents, True)
        self._begin_slot()

    def render(self):
        return render_frame(self.sim, self.render_mode)

    def close(self) -> None:
        pass


def aec_env(config: ScenarioConfig | str | None = None, render_mode: str | None = None,
            **overrides: Any) -> UAVAECEnv:
    """Build the AEC env.

    :param config: a :class:`ScenarioConfig`, a preset name, or None for ``paper-uniform``.
    :param render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    :param overrides: ``ScenarioConfig`` fields to change (e.g. ``obs_intents=True``).
    """
    return UAVAECEnv(resolve_config(config, **overrides), render_mode=render_mode)

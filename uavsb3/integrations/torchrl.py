"""TorchRL faces of the swarm (needs ``pip install 'uavsb3[torchrl]'``; docs/marl_libraries.md).

Two envs give the same tensordict layout, one group ``"uav"`` of U agents:

``(GROUP, "observation")`` ``(U, C, W, W)`` float32, ``(GROUP, "action_mask")`` ``(U, 11)`` bool
(TorchRL's ``action_mask`` convention: ``MaskedCategorical`` reads it, and the action spec is
masked with it), ``(GROUP, "action")`` ``(U,)`` int64, ``(GROUP, "reward")`` ``(U, 1)``,
``(GROUP, "done" | "terminated" | "truncated")`` ``(U, 1)``, and the global ``"state"``
``(8, rows, cols)`` of :meth:`UAVParallelEnv.state` (docs/environment.md, "Global state").

- :func:`make_pettingzoo_env`: TorchRL's own ``PettingZooWrapper`` over the registered
  :class:`~uavsb3.envs.parallel.UAVParallelEnv` (``return_state=True``); one field per env,
  batch size ``()``.
- :class:`UAVTorchRLEnv`: a native batched ``EnvBase`` on :class:`~uavsb3.core.sim.UAVSim`,
  ``n_envs`` fields stepped together, batch size ``(n_envs,)``; what the trainer
  (:mod:`uavsb3.integrations.torchrl_mappo`) collects from, since the wrapper steps one field
  with per-agent dicts (``scripts/bench_torchrl.py`` measures both side by side).

:class:`TorchRLScheduler` puts a trained TorchRL actor behind the
:class:`~uavsb3.schedulers.base.Scheduler` interface, so :func:`uavsb3.evaluate` measures it
beside EPG on the same seeds.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pettingzoo
import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase
from torchrl.envs.libs.pettingzoo import PettingZooWrapper
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MaskedCategorical, MultiAgentMLP, ProbabilisticActor

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.envs.parallel import STATE_CHANNELS, global_state, resolve_config

__all__ = ["GROUP", "TorchRLScheduler", "UAVTorchRLEnv", "make_actor", "make_critic",
           "make_pettingzoo_env"]

#: The one agent group (TorchRL's default group of agents ``uav_0 ... uav_{U-1}``).
GROUP = "uav"


def make_pettingzoo_env(env_id: str = "uavsb3/paper-uniform-v0", seed: int | None = None,
                        device: str | torch.device = "cpu",
                        **overrides: Any) -> PettingZooWrapper:
    """TorchRL's ``PettingZooWrapper`` over a registered id, with the state and the masks.

    :param env_id: a registered id (``uavsb3/<preset>-v0``, docs/marl_libraries.md).
    :param seed: the first ``reset()`` gives the field of the ParallelEnv's
        ``reset(seed=seed)``; later resets continue its generator (``None``: unseeded).
    :param device: where the tensordicts live.
    :param overrides: :class:`~uavsb3.core.config.ScenarioConfig` fields (e.g. ``n_uavs=4``).
    """
    env = pettingzoo.make("parallel", env_id, **overrides)
    wrapped = PettingZooWrapper(env, return_state=True, categorical_actions=True, device=device)
    if seed is not None:
        # The wrapper resets its env once while building its specs and never passes a seed
        # again: re-seed the generator so that the first reset() draws reset(seed=seed)'s field.
        env.sim.seed(0, int(seed))
    return wrapped


class UAVTorchRLEnv(EnvBase):
    """``n_envs`` fields of one scenario as a batched TorchRL ``EnvBase`` (see module doc).

    Seeding follows :func:`uavsb3.make_vec_env`: ``set_seed(s)`` (or ``seed=s``) makes env
    ``e`` reset with ``s + e`` at the next reset; later resets continue each env's generator.
    Every env is truncated at ``horizon`` (never terminated), all of them in the same step
    when they were reset together. ``episode_metrics`` holds
    :meth:`UAVSim.episode_metrics` of every episode finished since it was last cleared.

    :param config: a :class:`ScenarioConfig`, a preset name or None (``paper-uniform``).
    :param n_envs: fields stepped together (the batch size).
    :param seed: see above.
    :param device: where the tensordicts live (the simulator itself runs on numpy).
    :param overrides: :class:`ScenarioConfig` fields.
    """

    batch_locked = True

    def __init__(self, config: ScenarioConfig | str | None = None, n_envs: int = 1,
                 seed: int | None = None, device: str | torch.device = "cpu",
                 **overrides: Any):
        cfg = resolve_config(config, **overrides)
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs: expected an integer >= 1, got {n_envs!r}")
        super().__init__(device=device, batch_size=torch.Size([int(n_envs)]))
        self.config = cfg
        self.sim = UAVSim(cfg, int(n_envs))
        self.episode_metrics: list[dict[str, float | int]] = []
        self._make_specs()
        if seed is not None:
            self.set_seed(seed)

    def _make_specs(self) -> None:
        E, U = self.sim.n_envs, self.sim.n_uavs
        w, C = self.sim.geometry.window, self.sim.n_obs_channels
        dev = self.device

        def flags(*shape: int) -> Categorical:
            return Categorical(2, shape=shape, dtype=torch.bool, device=dev)

        self.observation_spec = Composite({
            GROUP: Composite({
                "observation": Bounded(0.0, 1.0, (E, U, C, w, w), dtype=torch.float32,
                                       device=dev),
                "action_mask": flags(E, U, N_ACTIONS),
            }, shape=(E, U), device=dev),
            "state": Bounded(0.0, 1.0, (E, len(STATE_CHANNELS), *self.config.grid),
                             dtype=torch.float32, device=dev),
        }, shape=(E,), device=dev)
        self.action_spec = Composite({
            GROUP: Composite({"action": Categorical(N_ACTIONS, shape=(E, U), dtype=torch.int64,
                                                    device=dev)}, shape=(E, U), device=dev),
        }, shape=(E,), device=dev)
        self.reward_spec = Composite({
            GROUP: Composite({"reward": Unbounded((E, U, 1), device=dev)}, shape=(E, U),
                             device=dev),
        }, shape=(E,), device=dev)
        self.done_spec = Composite({
            "done": flags(E, 1), "terminated": flags(E, 1), "truncated": flags(E, 1),
            GROUP: Composite({"done": flags(E, U, 1), "terminated": flags(E, U, 1),
                              "truncated": flags(E, U, 1)}, shape=(E, U), device=dev),
        }, shape=(E,), device=dev)

    # ------------------------------------------------------------------ EnvBase
    def _set_seed(self, seed: int | None) -> None:
        for e in range(self.sim.n_envs):
            self.sim.seed(e, None if seed is None else int(seed) + e)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDict:
        envs = np.arange(self.sim.n_envs)
        # A partial reset (the collector's, after some envs finished) names them in "_reset".
        flags = None if tensordict is None else tensordict.get("_reset", None)
        if flags is not None:
            envs = np.flatnonzero(flags.reshape(-1).cpu().numpy())
        self.sim.reset(envs=envs)
        done = np.zeros(self.sim.n_envs, dtype=bool)
        return self._output(done, rewards=None)

    def _step(self, tensordict: TensorDictBase) -> TensorDict:
        actions = tensordict.get((GROUP, "action")).cpu().numpy()
        result = self.sim.step(actions)
        done = result.truncated.copy()
        for e in np.flatnonzero(done):
            self.episode_metrics.append(self.sim.episode_metrics(int(e)))
        return self._output(done, rewards=result.rewards)

    def _output(self, done: np.ndarray, rewards: np.ndarray | None) -> TensorDict:
        E, U = self.sim.n_envs, self.sim.n_uavs
        dev = self.device
        root_done = torch.as_tensor(done, device=dev).reshape(E, 1)
        agent_done = root_done[:, None, :].expand(E, U, 1).clone()
        masks = torch.as_tensor(self.sim.action_masks(), device=dev)
        # TorchRL's convention (as its PettingZooWrapper does): the action spec carries the
        # masks too, so rand_action() and random rollouts draw valid actions only.
        self.input_spec["full_action_spec", GROUP, "action"].update_mask(masks.clone())
        group = {
            "observation": torch.as_tensor(self.sim.observe(), device=dev),
            "action_mask": masks,
            "done": agent_done, "truncated": agent_done.clone(),
            "terminated": torch.zeros_like(agent_done),
        }
        if rewards is not None:
            group["reward"] = torch.as_tensor(rewards, dtype=torch.float32,
                                              device=dev).reshape(E, U, 1)
        return TensorDict({
            GROUP: TensorDict(group, batch_size=(E, U), device=dev),
            "state": torch.as_tensor(global_state(self.sim), device=dev),
            "done": root_done, "truncated": root_done.clone(),
            "terminated": torch.zeros_like(root_done),
        }, batch_size=(E,), device=dev)


class _Flatten(nn.Module):
    """``(..., U, C, W, W)`` observations to ``(..., U, C * W * W)`` features."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs.flatten(-3)


class _AgentState(nn.Module):
    """Agent-specific global state (MAPPO): the flattened global state beside each agent's own
    flattened observation, ``(..., U, 8 * rows * cols + C * W * W)``."""

    def forward(self, state: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        n_agents = obs.shape[-4]
        flat = state.flatten(-3).unsqueeze(-2)
        flat = flat.expand(*flat.shape[:-2], n_agents, flat.shape[-1])
        return torch.cat([flat, obs.flatten(-3)], dim=-1)


def _obs_features(config: ScenarioConfig) -> int:
    sim = UAVSim(config, 1)
    return sim.n_obs_channels * sim.geometry.window ** 2


def make_actor(config: ScenarioConfig, action_spec: Composite | None = None,
               num_cells: int = 128, depth: int = 2) -> ProbabilisticActor:
    """The shared-parameter policy of every UAV: a ``MultiAgentMLP`` over its own observation
    (decentralised) giving masked logits, sampled with ``MaskedCategorical``.

    :param config: the scenario (sets U and the observation size).
    :param action_spec: the env's full action spec (for ``spec=``; optional).
    :param num_cells: hidden width; ``depth``: hidden layers.
    """
    net = nn.Sequential(_Flatten(), MultiAgentMLP(
        n_agent_inputs=_obs_features(config), n_agent_outputs=N_ACTIONS,
        n_agents=config.n_uavs, centralised=False, share_params=True, depth=depth,
        num_cells=num_cells, activation_class=nn.Tanh))
    module = TensorDictModule(net, in_keys=[(GROUP, "observation")], out_keys=[(GROUP, "logits")])
    return ProbabilisticActor(
        module, spec=None if action_spec is None else action_spec[GROUP, "action"],
        in_keys={"logits": (GROUP, "logits"), "mask": (GROUP, "action_mask")},
        out_keys=[(GROUP, "action")], distribution_class=MaskedCategorical,
        return_log_prob=True, log_prob_key=(GROUP, "action_log_prob"))


def make_critic(config: ScenarioConfig, centralised: bool, num_cells: int = 128,
                depth: int = 2) -> TensorDictModule:
    """The value of each UAV, ``(GROUP, "state_value")``.

    :param centralised: MAPPO: on the global ``state`` beside the UAV's own observation
        (agent-specific global state); False, IPPO: on its own observation only.
    """
    n_state = len(STATE_CHANNELS) * config.grid[0] * config.grid[1]
    n_in = _obs_features(config) + (n_state if centralised else 0)
    mlp = MultiAgentMLP(n_agent_inputs=n_in, n_agent_outputs=1, n_agents=config.n_uavs,
                        centralised=False, share_params=True, depth=depth,
                        num_cells=num_cells, activation_class=nn.Tanh)
    if centralised:
        return TensorDictModule(_CentralCritic(mlp), in_keys=["state", (GROUP, "observation")],
                                out_keys=[(GROUP, "state_value")])
    return TensorDictModule(nn.Sequential(_Flatten(), mlp), in_keys=[(GROUP, "observation")],
                            out_keys=[(GROUP, "state_value")])


class _CentralCritic(nn.Module):
    def __init__(self, mlp: nn.Module):
        super().__init__()
        self.features = _AgentState()
        self.mlp = mlp

    def forward(self, state: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        return self.mlp(self.features(state, obs))


class TorchRLScheduler:
    """A TorchRL actor (:func:`make_actor`) as a :class:`~uavsb3.schedulers.base.Scheduler`.

    Decentralised: each UAV's action comes from its own observation; the masks are the ones a
    UAV knows (``UAVSim.action_masks()``, docs/obs.md §8), as in training.

    :param actor: the policy, reading ``(GROUP, "observation")`` and ``(GROUP, "action_mask")``.
    :param n_uavs: the swarm size it was built for (checked against ``obs``).
    :param deterministic: the most likely valid action (True) or a sample (False).
    :param seed: generator of the samples (``deterministic=False``), reset per ``reset()``.
    """

    def __init__(self, actor: nn.Module, n_uavs: int, deterministic: bool = True,
                 seed: int = 0):
        self.actor = actor.eval()
        self.n_uavs = int(n_uavs)
        self.deterministic = bool(deterministic)
        self.seed = int(seed)

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if config is not None and config.n_uavs != self.n_uavs:
            raise ValueError(f"config.n_uavs: this policy was built for U = {self.n_uavs}, "
                             f"got {config.n_uavs}")
        torch.manual_seed(self.seed)

    def act(self, obs: np.ndarray, full_state: UAVSim) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 5 or obs.shape[1] != self.n_uavs:
            raise ValueError(f"obs: expected shape (n_envs, {self.n_uavs}, C, W, W), got "
                             f"{obs.shape}")
        if full_state is None:
            raise ValueError("full_state: TorchRLScheduler needs the simulator for the UAVs' "
                             "action masks")
        E, U = obs.shape[:2]
        td = TensorDict({GROUP: TensorDict({
            "observation": torch.from_numpy(obs),
            "action_mask": torch.as_tensor(full_state.action_masks()),
        }, batch_size=(E, U))}, batch_size=(E,))
        mode = ExplorationType.DETERMINISTIC if self.deterministic else ExplorationType.RANDOM
        with torch.no_grad(), set_exploration_type(mode):
            out = self.actor(td)
        return out.get((GROUP, "action")).cpu().numpy().astype(np.int64)

"""Recurrent Q-policy for :class:`~uavsb3.algorithms.drqn.DRQN` on the dual high/low-energy trunk.

The Q-network is the same §V-A trunk as the actor-critic policy
(:mod:`uavsb3.policies.trunk`): :class:`DualEnergyExtractor` → :class:`DualLSTM` →
per-branch FC → :class:`GatedHead` with ``n_actions`` outputs, so the Q-values of a sample come
from the branch its battery selects. The policy holds the online network ``q_net`` and the
target network ``q_net_target`` (like SB3's ``DQNPolicy``); the recurrent state has the same
layout as everywhere else: ``(h, c)``, each ``(n_lstm_layers, batch, 2H)``, high half first.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import Schedule
from torch import nn

from uavsb3.policies.trunk import (
    DEFAULT_LOW_ENERGY_THRESHOLD,
    DualBranchMlpExtractor,
    DualEnergyExtractor,
    DualLSTM,
    GatedHead,
    check_threshold,
)

__all__ = ["DualEnergyQNetwork", "DualEnergyQPolicy"]

LSTMState = tuple[th.Tensor, th.Tensor]


class DualEnergyQNetwork(nn.Module):
    """Dual-energy recurrent Q-network: ``Q(o_t, ·)`` from the gated branch.

    :param observation_space: ``Box(0, 1, (C >= 4, W, W))``.
    :param n_actions: number of discrete actions.
    :param low_energy_threshold: gate, fraction of b_max.
    :param branch_features_dim: F.
    :param conv_channels: channels of the two conv layers.
    :param lstm_hidden_size: H per branch.
    :param n_lstm_layers: LSTM layers per branch.
    :param net_arch: per-branch hidden FC layers between the LSTM and the Q head.
    :param activation_fn: activation of those layers.
    """

    def __init__(self, observation_space: spaces.Box, n_actions: int,
                 low_energy_threshold: float, branch_features_dim: int,
                 conv_channels: tuple[int, int], lstm_hidden_size: int, n_lstm_layers: int,
                 net_arch: list[int], activation_fn: type[nn.Module],
                 features_extractor_kwargs: dict[str, Any] | None = None):
        super().__init__()
        self.features_extractor = DualEnergyExtractor(
            observation_space, branch_features_dim=branch_features_dim,
            low_energy_threshold=low_energy_threshold, conv_channels=conv_channels,
            **(features_extractor_kwargs or {}))
        self.lstm = DualLSTM(branch_features_dim, lstm_hidden_size, num_layers=n_lstm_layers)
        self.mlp = DualBranchMlpExtractor(lstm_hidden_size, list(net_arch), activation_fn)
        self.q_head = GatedHead(self.mlp.latent_dim_pi, n_actions)

    def forward(self, obs_seq: th.Tensor, state: LSTMState,
                episode_starts: th.Tensor | None = None) -> tuple[th.Tensor, LSTMState]:
        """Unroll over a time-major sequence.

        :param obs_seq: ``(T, B, C, W, W)`` observations.
        :param state: ``(h, c)`` before ``obs_seq[0]``, each ``(L, B, 2H)``.
        :param episode_starts: optional ``(T, B)``; where 1 the state is zeroed before that step
            (a new episode starts there), as in sb3-contrib.
        :return: ``(T, B, n_actions)`` Q-values and the state after the last step.
        """
        n_t, n_b = obs_seq.shape[:2]
        feats = self.features_extractor(obs_seq.reshape(n_t * n_b, *obs_seq.shape[2:]))
        feats = feats.reshape(n_t, n_b, -1)
        if episode_starts is None or not bool(episode_starts.any()):
            out, state = self.lstm(feats, state)
        else:
            outs = []
            for t in range(n_t):
                keep = (1.0 - episode_starts[t].float()).view(1, n_b, 1)
                y, state = self.lstm(feats[t:t + 1], (keep * state[0], keep * state[1]))
                outs.append(y)
            out = th.cat(outs)
        q = self.q_head(self.mlp.forward_actor(out.reshape(n_t * n_b, -1)))
        return q.reshape(n_t, n_b, -1), state


class DualEnergyQPolicy(BasePolicy):
    """Online and target dual-energy recurrent Q-networks, and the optimizer of the online one.

    :param observation_space: ``Box(0, 1, (C >= 4, W, W))`` of docs/obs.md §7.
    :param action_space: ``Discrete``.
    :param lr_schedule: learning-rate schedule.
    :param low_energy_threshold: gate, fraction of b_max (default 0.3, see
        :data:`uavsb3.policies.trunk.DEFAULT_LOW_ENERGY_THRESHOLD`).
    :param branch_features_dim: F, FC features per branch.
    :param conv_channels: channels of the two conv layers.
    :param lstm_hidden_size: H per branch (state width 2H).
    :param n_lstm_layers: LSTM layers per branch.
    :param net_arch: per-branch hidden FC layers before the Q head; default ``[]`` (LSTM → FC).
    :param activation_fn: activation of those layers.
    :param optimizer_class: optimizer of the online network.
    :param optimizer_kwargs: its extra arguments.
    :param normalize_images: kept for SB3 compatibility (our observations are float in [0, 1]).
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        low_energy_threshold: float = DEFAULT_LOW_ENERGY_THRESHOLD,
        branch_features_dim: int = 64,
        conv_channels: tuple[int, int] = (16, 32),
        lstm_hidden_size: int = 64,
        n_lstm_layers: int = 1,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = False,
        features_extractor_kwargs: dict[str, Any] | None = None,
    ):
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"action_space must be Discrete (docs/model.md §3), "
                             f"got {action_space!r}")
        for name, val in (("branch_features_dim", branch_features_dim),
                          ("lstm_hidden_size", lstm_hidden_size), ("n_lstm_layers", n_lstm_layers)):
            if isinstance(val, bool) or not isinstance(val, int) or val < 1:
                raise ValueError(f"{name} must be a positive int, got {val!r}")
        if net_arch is not None and (not isinstance(net_arch, list | tuple) or not all(
                isinstance(n, int) and n > 0 for n in net_arch)):
            raise ValueError(f"net_arch must be a list of positive ints, got {net_arch!r}")
        super().__init__(observation_space, action_space, optimizer_class=optimizer_class,
                         optimizer_kwargs=optimizer_kwargs, normalize_images=normalize_images)
        self.low_energy_threshold = check_threshold(low_energy_threshold)
        self.branch_features_dim = branch_features_dim
        self.conv_channels = tuple(conv_channels)
        self.lstm_hidden_size = lstm_hidden_size
        self.n_lstm_layers = n_lstm_layers
        self.net_arch = list(net_arch or [])
        self.activation_fn = activation_fn
        fe = dict(features_extractor_kwargs or {})
        allowed = ("branch_inputs", "battery_encoding", "last_action_channel", "battery_kj")
        unknown = set(fe) - set(allowed)
        if unknown:
            raise ValueError(f"features_extractor_kwargs: unknown key(s) {sorted(unknown)}; "
                             f"allowed: {', '.join(allowed)} (the other trunk settings are "
                             "policy arguments)")
        self.features_extractor_kwargs = fe
        #: ``(L, 1, 2H)``: the state of one sample, as in sb3-contrib.
        self.lstm_hidden_state_shape = (n_lstm_layers, 1, 2 * lstm_hidden_size)
        self.q_net = self.make_q_net()
        self.q_net_target = self.make_q_net()
        self.q_net_target.load_state_dict(self.q_net.state_dict())
        # The target only ever changes by DRQN.update_target (Polyak), never by the optimizer.
        self.q_net_target.requires_grad_(False)
        self.optimizer = self.optimizer_class(self.q_net.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)

    def make_q_net(self) -> DualEnergyQNetwork:
        return DualEnergyQNetwork(
            self.observation_space, int(self.action_space.n), self.low_energy_threshold,
            self.branch_features_dim, self.conv_channels, self.lstm_hidden_size,
            self.n_lstm_layers, self.net_arch, self.activation_fn,
            self.features_extractor_kwargs).to(self.device)

    def initial_state(self, n: int) -> LSTMState:
        """Zero ``(h, c)`` for ``n`` samples."""
        z = th.zeros(self.n_lstm_layers, n, 2 * self.lstm_hidden_size, device=self.device)
        return z, z.clone()

    def step(self, obs: th.Tensor, state: LSTMState, episode_starts: th.Tensor
             ) -> tuple[th.Tensor, LSTMState]:
        """One acting step of the online network: ``(B, n_actions)`` Q-values, new state.

        :param obs: ``(B, C, W, W)``.
        :param state: ``(h, c)`` before this step.
        :param episode_starts: ``(B,)``, 1 where the state must be reset first.
        """
        q, state = self.q_net(obs[None], state, episode_starts.float()[None])
        return q[0], state

    def forward(self, obs: th.Tensor, state: LSTMState, episode_starts: th.Tensor,
                deterministic: bool = True) -> tuple[th.Tensor, LSTMState]:
        q, state = self.step(obs, state, episode_starts)
        return q.argmax(dim=1), state

    def _predict(self, observation: th.Tensor, deterministic: bool = True) -> th.Tensor:
        # BasePolicy's abstract hook, for a stateless call (zero state); DRQN.predict carries
        # the state itself.
        state = self.initial_state(observation.shape[0])
        return self(observation, state, th.zeros(observation.shape[0], device=self.device))[0]

    def predict_with_state(self, observation: np.ndarray, state: tuple[np.ndarray, np.ndarray]
                           | None = None, episode_start: np.ndarray | None = None,
                           action_masks: np.ndarray | None = None
                           ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray], np.ndarray]:
        """Greedy actions, the next state and the Q-values, all numpy (no exploration).

        :param observation: ``(B, C, W, W)`` or one ``(C, W, W)`` observation.
        :param state: ``(h, c)`` numpy, each ``(L, B, 2H)``; zeros when ``None``.
        :param episode_start: ``(B,)`` bool, True where the state must be reset first.
        :param action_masks: ``(B, n_actions)`` bool (``(n_actions,)`` for one observation),
            True = valid; the Q-values of masked actions are returned as -inf, so the greedy
            action is a valid one. ``None``: no mask.
        """
        self.set_training_mode(False)
        obs_t, vectorized = self.obs_to_tensor(observation)
        n = obs_t.shape[0]
        if state is None:
            st = self.initial_state(n)
        else:
            if len(state) != 2 or np.shape(state[0]) != (self.n_lstm_layers, n,
                                                          2 * self.lstm_hidden_size):
                raise ValueError(f"state must be (h, c), each of shape "
                                 f"{(self.n_lstm_layers, n, 2 * self.lstm_hidden_size)}, got "
                                 f"{[np.shape(s) for s in state]}")
            st = tuple(th.as_tensor(np.asarray(s), dtype=th.float32, device=self.device)
                       for s in state)
        starts = np.zeros(n, dtype=bool) if episode_start is None else np.asarray(episode_start)
        with th.no_grad():
            q, st = self.step(obs_t, st, th.as_tensor(starts, dtype=th.float32,
                                                      device=self.device))
        q_np = q.cpu().numpy()
        if action_masks is not None:
            masks = np.asarray(action_masks, dtype=bool)
            if masks.size != q_np.size:
                raise ValueError(f"action_masks must have shape {q_np.shape} (one row of "
                                 f"{q_np.shape[1]} per observation), got {masks.shape}")
            masks = masks.reshape(q_np.shape)
            if not masks.any(axis=1).all():
                raise ValueError("action_masks: every row needs a valid action")
            q_np = np.where(masks, q_np, -np.inf)
        actions = q_np.argmax(axis=1)
        if not vectorized:
            actions = actions[0]
        return actions, (st[0].cpu().numpy(), st[1].cpu().numpy()), q_np

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            low_energy_threshold=self.low_energy_threshold,
            branch_features_dim=self.branch_features_dim,
            conv_channels=self.conv_channels,
            lstm_hidden_size=self.lstm_hidden_size,
            n_lstm_layers=self.n_lstm_layers,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            lr_schedule=self._dummy_schedule,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            features_extractor_kwargs=self.features_extractor_kwargs,
        )
        return data

"""Shared policies on a UAV's local window plus what it knows of itself: the imitation students.

Every UAV runs the same network on its own observation (docs/obs.md §7). Besides the window's
maps, two inputs matter for imitating a scheduler that plans ahead, and both are the UAV's own
knowledge, so the policy stays decentralised:

- the action it chose last slot (the ``last_action`` channel, ``ScenarioConfig(
  obs_last_action=True)``), one-hot: a UAV flying to a station keeps its heading, one that
  charges keeps charging until it is full;
- its battery, as a thermometer code (``b >= level`` for :data:`THERMOMETER_LEVELS`) and two
  log-scaled values (``log(1 + kJ)``, ``log(1 + b_max - kJ)``): the decision to leave for a
  station is taken at a few kJ, where the broadcast ``b / b_max`` channel is a weak input.

:class:`LocalFeaturesExtractor` builds these features over either trunk: ``"flat"`` (the window
flattened, the multilayer perceptron of the imitation probe) or ``"cnn"`` (two 3x3
convolutions as in the paper's CNN-LSTM, docs/policies.md). :class:`MaskableLocalMlpPolicy` is
sb3-contrib's ``MaskableActorCriticPolicy`` (feed-forward, action masks honoured, trains under
``MaskablePPO``) over it; :class:`MaskableLocalLstmPolicy` is the recurrent one
(``RecurrentActorCriticPolicy`` with masks, trains under ``MaskableRecurrentPPO`` and
``A2CLSTM``).
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from sb3_contrib.common.maskable.policies import MaskableActorCriticPolicy
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import obs_channel_names
from uavsb3.policies.masking import MaskableRecurrentMixin
from uavsb3.policies.trunk import (
    N_ACTIONS,
    THERMOMETER_LEVELS,
    n_self_features,
    self_features,
)

__all__ = ["LocalFeaturesExtractor", "MaskableLocalMlpPolicy", "MaskableLocalLstmPolicy",
           "TRUNKS", "N_ACTIONS", "local_policy_kwargs"]

TRUNKS = ("flat", "cnn")
#: The map channels of the paper's observation (demand, free slots, mask, battery: docs/model.md
#: §7), the trunk's default.
DEFAULT_MAP_CHANNELS = (0, 1, 2, 3)


class LocalFeaturesExtractor(BaseFeaturesExtractor):
    """``[trunk(maps) | one-hot(last action) | thermometer(b) | log b, log(b_max - b)]``.

    :param observation_space: ``Box`` of shape ``(C, W, W)``.
    :param trunk: ``"flat"`` (the map channels flattened) or ``"cnn"`` (two 3x3 valid
        convolutions with ``conv_channels`` outputs, ReLU, flattened).
    :param map_channels: the channels the trunk reads (default: the four of docs/obs.md §7).
    :param last_action_channel: the ``last_action`` channel (``a / 10`` broadcast), one-hot
        encoded from its centre; None: the observation has none.
    :param battery_kj: b_max of the scenario, for the log-scaled battery values.
    :param conv_channels: the two convolutions' output channels (``trunk="cnn"``).
    """

    def __init__(self, observation_space: spaces.Space, trunk: str = "flat",
                 map_channels: tuple[int, ...] = DEFAULT_MAP_CHANNELS,
                 last_action_channel: int | None = -1, battery_kj: float = 200.0,
                 conv_channels: tuple[int, int] = (16, 32)):
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 3:
            raise ValueError(f"observation_space: expected a Box of shape (C, W, W), "
                             f"got {observation_space!r}")
        n_ch, rows, cols = observation_space.shape
        if trunk not in TRUNKS:
            raise ValueError(f"trunk: expected one of {TRUNKS}, got {trunk!r}")
        map_channels = tuple(int(c) for c in map_channels)
        if not map_channels or not all(-n_ch <= c < n_ch for c in map_channels):
            raise ValueError(f"map_channels: expected channel indices of a {n_ch}-channel "
                             f"observation, got {map_channels!r}")
        if last_action_channel is not None and not -n_ch <= int(last_action_channel) < n_ch:
            raise ValueError(f"last_action_channel: expected a channel index of a "
                             f"{n_ch}-channel observation or None, got {last_action_channel!r}")
        if not battery_kj > 0:
            raise ValueError(f"battery_kj: expected a number > 0, got {battery_kj!r}")
        conv_channels = tuple(int(c) for c in conv_channels)
        if trunk == "cnn":
            c1, c2 = conv_channels
            body = nn.Sequential(nn.Conv2d(len(map_channels), c1, 3), nn.ReLU(),
                                 nn.Conv2d(c1, c2, 3), nn.ReLU(), nn.Flatten())
            trunk_dim = c2 * (rows - 4) * (cols - 4)
        else:
            body = nn.Flatten()
            trunk_dim = len(map_channels) * rows * cols
        n_extra = n_self_features(last_action_channel)
        super().__init__(observation_space, features_dim=trunk_dim + n_extra)
        self.trunk = trunk
        self.body = body
        self.last_action_channel = None if last_action_channel is None else int(
            last_action_channel)
        self.battery_kj = float(battery_kj)
        self.register_buffer("_maps", th.tensor(map_channels), persistent=False)
        self.register_buffer("_levels", th.tensor(THERMOMETER_LEVELS) - 1e-6, persistent=False)

    def self_features(self, observations: th.Tensor) -> th.Tensor:
        """``(B, n_extra)``: what the UAV knows of itself (last action, battery codes)."""
        return self_features(observations, self._levels, self.last_action_channel,
                             self.battery_kj)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        maps = observations.index_select(1, self._maps)
        return th.cat([self.body(maps), self.self_features(observations)], dim=1)


def _local_defaults(kwargs: dict[str, Any], net_arch: Any) -> dict[str, Any]:
    kwargs.setdefault("features_extractor_class", LocalFeaturesExtractor)
    kwargs.setdefault("activation_fn", nn.ReLU)
    kwargs.setdefault("net_arch", net_arch)
    return kwargs


class MaskableLocalMlpPolicy(MaskableActorCriticPolicy):
    """Feed-forward shared policy: :class:`LocalFeaturesExtractor` then two 256-unit ReLU
    layers for the actor and two for the critic (sb3-contrib's ``MaskableActorCriticPolicy``:
    ``action_masks`` in ``forward``, ``get_distribution``, ``evaluate_actions``, ``predict``).
    Any keyword of the parent overrides these defaults."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space,
                 lr_schedule: Any, **kwargs: Any):
        super().__init__(observation_space, action_space, lr_schedule,
                         **_local_defaults(kwargs, dict(pi=[256, 256], vf=[256, 256])))


class MaskableLocalLstmPolicy(MaskableRecurrentMixin, RecurrentActorCriticPolicy):
    """Recurrent shared policy: :class:`LocalFeaturesExtractor`, an LSTM of 256 units, then
    one 256-unit ReLU layer per head (sb3-contrib's ``RecurrentActorCriticPolicy`` with the
    action masks of :class:`~uavsb3.policies.masking.MaskableRecurrentMixin`)."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space,
                 lr_schedule: Any, **kwargs: Any):
        kwargs.setdefault("lstm_hidden_size", 256)
        super().__init__(observation_space, action_space, lr_schedule,
                         **_local_defaults(kwargs, dict(pi=[256], vf=[256])))


def local_policy_kwargs(config: ScenarioConfig, trunk: str = "flat") -> dict[str, Any]:
    """``policy_kwargs`` that point the extractor at ``config``'s channels and battery size.

    The trunk reads every channel but ``last_action`` (which enters as its one-hot): with an
    observation option (``obs_neighbours``, ``obs_own_action``) its channels too. The paper's
    observation gives the default four, so ``map_channels`` is only named when it differs.
    """
    names = obs_channel_names(config)
    last = names.index("last_action") if "last_action" in names else None
    maps = tuple(i for i, name in enumerate(names) if name != "last_action")
    kwargs = {"trunk": trunk, "last_action_channel": last,
              "battery_kj": float(config.battery_kj)}
    if maps != DEFAULT_MAP_CHANNELS:
        kwargs["map_channels"] = maps
    return {"features_extractor_kwargs": kwargs}

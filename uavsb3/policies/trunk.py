"""The dual high/low-energy CNN-LSTM trunk of the paper's §V-A, as reusable torch modules.

The paper (§V-A) uses two networks, one for high and one for low energy levels: the high-energy
one reads the remaining demands ``{d'_a}``, the low-energy one the free charging slots
``{l'_m}``; each is "two convolutional layers → an LSTM layer → a fully connected layer". A UAV
acts with the network of its current energy level. Both the actor-critic policy
(:class:`~uavsb3.policies.dual_energy.DualEnergyCnnLstmPolicy`) and the DRQN Q-network are
built from the three pieces here, chained as::

    obs (B, C, W, W) ──DualEnergyExtractor──▶ [f_high (F) | f_low (F) | gate (1)]
                     ──DualLSTM (per step)──▶ [y_high (H) | y_low (H) | gate (1)]
                     ──per-branch FC──GatedHead──▶ output of the gated branch

The gate bit ``battery < low_energy_threshold`` (battery = ``obs[:, 3, W//2, W//2]``, i.e.
b/b_max, docs/obs.md §7) is computed once from the observation and carried through the recurrent
layer as the last feature column, so that the heads after the LSTM can pick the branch per
sample. This lets the trunk fit sb3-contrib's ``RecurrentActorCriticPolicy`` unchanged, whose
LSTM sits between the features extractor and the MLP/heads and sees nothing but the features.

State layout: :class:`DualLSTM` looks like one ``nn.LSTM`` of ``hidden_size = 2H`` to
sb3-contrib (``RNNStates``, the rollout buffer, ``predict``): ``h[..., :H]`` / ``c[..., :H]``
belong to the high-energy LSTM and ``h[..., H:]`` / ``c[..., H:]`` to the low-energy one.
Both LSTMs step on every slot, whichever branch is gated in, so each keeps its own history and
is ready when the battery crosses the threshold.
"""

from __future__ import annotations

import math
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, MlpExtractor
from torch import nn

__all__ = [
    "DEMAND_CHANNEL",
    "SLOT_CHANNEL",
    "MASK_CHANNEL",
    "BATTERY_CHANNEL",
    "DEFAULT_LOW_ENERGY_THRESHOLD",
    "DualEnergyExtractor",
    "DualLSTM",
    "DualBranchMlpExtractor",
    "GatedHead",
    "battery_of",
    "check_threshold",
]

#: Observation channels (docs/obs.md §7).
DEMAND_CHANNEL, SLOT_CHANNEL, MASK_CHANNEL, BATTERY_CHANNEL = 0, 1, 2, 3

#: Default gate, as a fraction of b_max. The paper gives no value. With the paper's scenario
#: (b_max = 200 kJ, 1 kJ per move, 10x10 grid) reaching any cell costs at most 9 kJ, but the
#: low-energy branch sees only charging slots and the observation disk (radius 4.5 cells) often
#: holds no station, so it may have to *search* for one and then wait for a free slot. 0.3·b_max
#: = 60 kJ leaves room for a search sweep of the field plus queueing, while keeping the
#: high-energy (serving) branch in charge for 70 % of the battery range. Tunable per run.
DEFAULT_LOW_ENERGY_THRESHOLD = 0.3

#: What each branch of :class:`DualEnergyExtractor` reads (see its ``branch_inputs``).
BRANCH_INPUTS = ("paper", "all")


def check_threshold(low_energy_threshold: float) -> float:
    """Validate a gate threshold (fraction of b_max) and return it as a float."""
    if isinstance(low_energy_threshold, bool) or not isinstance(low_energy_threshold,
                                                                (int, float)):
        raise ValueError(f"low_energy_threshold must be a number in [0, 1] (a fraction of b_max), "
                         f"got {low_energy_threshold!r}")
    if not 0.0 <= float(low_energy_threshold) <= 1.0:
        raise ValueError(f"low_energy_threshold must be in [0, 1] (a fraction of b_max), "
                         f"got {low_energy_threshold!r}")
    return float(low_energy_threshold)


def battery_of(obs: th.Tensor) -> th.Tensor:
    """``(B,)`` own battery b/b_max of each sample: the centre of channel 3 (docs/obs.md §7)."""
    half_r, half_c = obs.shape[-2] // 2, obs.shape[-1] // 2
    return obs[:, BATTERY_CHANNEL, half_r, half_c]


#: Battery levels (fractions of b_max) of the optional thermometer code of the own battery:
#: fine near empty (where a UAV must decide to head for a station) and near full.
THERMOMETER_LEVELS = (0.01, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.375, 0.5, 0.75, 0.95,
                      0.975, 0.995, 1.0)
BATTERY_ENCODINGS = ("channel", "thermometer")
#: Discrete actions (docs/model.md §3): entries of the last-action one-hot.
N_ACTIONS = 11


def self_features(observations: th.Tensor, levels: th.Tensor, last_action_channel: int | None,
                  battery_kj: float) -> th.Tensor:
    """``(B, n)``: what a UAV knows of itself, read at the window's centre: the one-hot of the
    ``last_action`` channel (when given), ``b >= level`` for ``levels`` and the log-scaled
    ``log(1 + kJ)``, ``log(1 + b_max - kJ)`` (both / ``log(1 + b_max)``)."""
    centre = observations[:, :, observations.shape[-2] // 2, observations.shape[-1] // 2]
    battery = centre[:, BATTERY_CHANNEL]
    parts = []
    if last_action_channel is not None:
        last = th.round(centre[:, last_action_channel] * (N_ACTIONS - 1)).long()
        parts.append(nn.functional.one_hot(last.clamp(0, N_ACTIONS - 1), N_ACTIONS).float())
    parts.append((battery[:, None] >= levels[None, :]).float())
    kj = battery * battery_kj
    parts.append(th.stack([th.log1p(kj), th.log1p((battery_kj - kj).clamp(min=0))], dim=1)
                 / math.log1p(battery_kj))
    return th.cat(parts, dim=1)


def n_self_features(last_action_channel: int | None) -> int:
    """Width of :func:`self_features`."""
    return (N_ACTIONS if last_action_channel is not None else 0) + len(THERMOMETER_LEVELS) + 2


class _Branch(nn.Sequential):
    """Two 3x3 valid convolutions (paper §V-A: "two convolutional layers"): 9x9 → 7x7 → 5x5, so
    every output unit sees a 5x5 patch and the flatten keeps where things are in the window;
    then FC (ReLU), optionally also fed a thermometer code of the battery. (A Sequential of
    conv block, Linear, ReLU: the same parameter names as before the option existed.)"""

    def __init__(self, in_channels: int, conv_channels: tuple[int, int], window: int,
                 features_dim: int, n_extra: int = 0):
        c1, c2 = conv_channels
        conv = nn.Sequential(nn.Conv2d(in_channels, c1, kernel_size=3), nn.ReLU(),
                             nn.Conv2d(c1, c2, kernel_size=3), nn.ReLU(), nn.Flatten())
        super().__init__(conv, nn.Linear(c2 * (window - 4) ** 2 + n_extra, features_dim),
                         nn.ReLU())

    def forward(self, x: th.Tensor, extra: th.Tensor | None = None) -> th.Tensor:
        flat = self[0](x)
        return self[2](self[1](flat if extra is None else th.cat([flat, extra], dim=1)))


class DualEnergyExtractor(BaseFeaturesExtractor):
    """Features of both branches plus the gate bit, from a ``(C >= 4, W, W)`` observation.

    - high-energy branch input: demand (ch 0) + mask (ch 2) + battery (ch 3),
    - low-energy branch input: free slots (ch 1) + mask (ch 2) + battery (ch 3),

    each through 2 conv layers → FC (ReLU). Output ``(B, 2F + 1)``:
    ``[f_high | f_low | gate]`` with ``gate = 1.0`` where ``battery < low_energy_threshold``
    (the low-energy branch is in charge) and ``0.0`` otherwise.

    :param observation_space: ``Box`` of shape ``(C, W, W)``, ``C >= 4``, ``W >= 5`` odd.
    :param branch_features_dim: F, FC features per branch.
    :param low_energy_threshold: gate, as a fraction of b_max in ``[0, 1]``.
    :param conv_channels: output channels of the two conv layers.
    :param battery_encoding: ``"channel"`` (default): the battery reaches the branches only as
        channel 3; ``"thermometer"``: each branch's FC layer also gets ``b >= level`` for the
        :data:`THERMOMETER_LEVELS` (a broadcast value of 0.05 at 10 kJ is a weak input to a
        convolution; the decision to leave for a station is taken at such levels).
    :param branch_inputs: ``"paper"`` (default): each branch reads its own map as above (paper
        §V-A); ``"all"``: both branches read every channel (demand, free slots, mask, battery)
        and differ only in their weights and in when the gate hands them control. A departure
        from the paper, off by default: with ``"paper"`` a high-battery UAV cannot see that it
        stands on a station (so cannot learn to finish a charge) and a low-battery one cannot
        see demand (so cannot serve on its way down); see docs/a2c_lstm.md for its measured
        effect.
    :param last_action_channel: the ``last_action`` channel (``obs_last_action``): each
        branch's FC layer then also gets :func:`self_features` (the last action one-hot, the
        battery thermometer and log codes) instead of the thermometer alone; None: off.
    :param battery_kj: b_max, for the log codes of ``last_action_channel``.
    """

    def __init__(self, observation_space: spaces.Space, branch_features_dim: int = 64,
                 low_energy_threshold: float = DEFAULT_LOW_ENERGY_THRESHOLD,
                 conv_channels: tuple[int, int] = (16, 32), branch_inputs: str = "paper",
                 battery_encoding: str = "channel", last_action_channel: int | None = None,
                 battery_kj: float = 200.0):
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 3:
            raise ValueError(f"observation_space must be a Box of shape (C, W, W), "
                             f"got {observation_space!r}")
        n_ch, rows, cols = observation_space.shape
        if n_ch < 4 or rows != cols or rows < 5 or rows % 2 == 0:
            raise ValueError(f"observation_space shape must be (C >= 4, W, W) with W odd and >= 5 "
                             f"(docs/obs.md §7 channels), got {observation_space.shape}")
        if not isinstance(branch_features_dim, int) or branch_features_dim < 1:
            raise ValueError(f"branch_features_dim must be a positive int, "
                             f"got {branch_features_dim!r}")
        conv_channels = tuple(conv_channels)
        if len(conv_channels) != 2 or not all(isinstance(c, int) and c > 0
                                              for c in conv_channels):
            raise ValueError(f"conv_channels must be two positive ints, got {conv_channels!r}")
        super().__init__(observation_space, features_dim=2 * branch_features_dim + 1)
        self.branch_features_dim = branch_features_dim
        self.low_energy_threshold = check_threshold(low_energy_threshold)
        if branch_inputs not in BRANCH_INPUTS:
            raise ValueError(f"branch_inputs must be one of {BRANCH_INPUTS}, "
                             f"got {branch_inputs!r}")
        self.branch_inputs = branch_inputs
        if branch_inputs == "paper":
            high_idx = [DEMAND_CHANNEL, MASK_CHANNEL, BATTERY_CHANNEL]
            low_idx = [SLOT_CHANNEL, MASK_CHANNEL, BATTERY_CHANNEL]
        else:
            high_idx = low_idx = list(range(n_ch))
        if battery_encoding not in BATTERY_ENCODINGS:
            raise ValueError(f"battery_encoding must be one of {BATTERY_ENCODINGS}, "
                             f"got {battery_encoding!r}")
        self.battery_encoding = battery_encoding
        if last_action_channel is not None and not -n_ch <= int(last_action_channel) < n_ch:
            raise ValueError(f"last_action_channel: expected a channel index of a "
                             f"{n_ch}-channel observation or None, got {last_action_channel!r}")
        self.last_action_channel = (None if last_action_channel is None
                                    else int(last_action_channel))
        self.battery_kj = float(battery_kj)
        if self.last_action_channel is not None:
            n_extra = n_self_features(self.last_action_channel)
        else:
            n_extra = len(THERMOMETER_LEVELS) if battery_encoding == "thermometer" else 0
        self.register_buffer("_levels", th.tensor(THERMOMETER_LEVELS) - 1e-6, persistent=False)
        self.high_cnn = _Branch(len(high_idx), conv_channels, rows, branch_features_dim, n_extra)
        self.low_cnn = _Branch(len(low_idx), conv_channels, rows, branch_features_dim, n_extra)
        self.register_buffer("_high_idx", th.tensor(high_idx), persistent=False)
        self.register_buffer("_low_idx", th.tensor(low_idx), persistent=False)

    def gate(self, observations: th.Tensor) -> th.Tensor:
        """``(B,)`` float, 1.0 where the low-energy branch is in charge."""
        return (battery_of(observations) < self.low_energy_threshold).float()

    def forward(self, observations: th.Tensor) -> th.Tensor:
        extra = None
        if self.last_action_channel is not None:
            extra = self_features(observations, self._levels, self.last_action_channel,
                                  self.battery_kj)
        elif self.battery_encoding == "thermometer":
            extra = (battery_of(observations)[:, None] >= self._levels[None, :]).float()
        high = self.high_cnn(observations.index_select(1, self._high_idx), extra)
        low = self.low_cnn(observations.index_select(1, self._low_idx), extra)
        return th.cat([high, low, self.gate(observations)[:, None]], dim=1)


class DualLSTM(nn.Module):
    """Two LSTMs (high, low energy) that look like one ``nn.LSTM`` to sb3-contrib.

    Input ``(seq, batch, 2F + 1)`` = ``[f_high | f_low | gate]``; output ``(seq, batch, 2H + 1)``
    = ``[y_high | y_low | gate]``; state ``(h, c)`` each ``(num_layers, batch, 2H)`` with the
    high-energy LSTM's state in ``[..., :H]`` and the low-energy one's in ``[..., H:]``. Both
    LSTMs step on every input step, whatever the gate says, so each keeps its history.

    :param branch_input_size: F, features per branch.
    :param branch_hidden_size: H, hidden units per branch LSTM.
    :param num_layers: LSTM layers per branch.
    :param skip: each branch's output also carries its input features,
        ``[y_high | f_high | y_low | f_low | gate]`` (``2(H + F) + 1``): a feed-forward path
        past the LSTM, so the heads read the branch's features directly as well as through
        the gated recurrent cell (see :class:`~uavsb3.policies.DualEnergyCnnLstmPolicy`'s
        ``lstm_skip``). The state is unchanged.
    :param lstm_kwargs: extra ``nn.LSTM`` arguments (``batch_first``, ``bidirectional`` and
        ``proj_size`` are refused: they would change the state layout sb3-contrib expects).
    """

    def __init__(self, branch_input_size: int, branch_hidden_size: int, num_layers: int = 1,
                 skip: bool = False, **lstm_kwargs: Any):
        super().__init__()
        for key in ("batch_first", "bidirectional", "proj_size"):
            if lstm_kwargs.get(key):
                raise ValueError(f"lstm_kwargs[{key!r}] is not supported by DualLSTM "
                                 f"(sb3-contrib expects (seq, batch, ·) and a plain state)")
        for name, val in (("branch_input_size", branch_input_size),
                          ("branch_hidden_size", branch_hidden_size), ("num_layers", num_layers)):
            if not isinstance(val, int) or val < 1:
                raise ValueError(f"{name} must be a positive int, got {val!r}")
        self.branch_input_size = branch_input_size
        self.branch_hidden_size = branch_hidden_size
        self.num_layers = num_layers
        # The attributes sb3-contrib reads off an nn.LSTM:
        self.input_size = 2 * branch_input_size + 1
        self.hidden_size = 2 * branch_hidden_size
        self.skip = bool(skip)
        #: per-branch output width: H, or H + F with the skip
        self.branch_output_size = branch_hidden_size + (branch_input_size if skip else 0)
        self.output_size = 2 * self.branch_output_size + 1
        self.high = nn.LSTM(branch_input_size, branch_hidden_size, num_layers=num_layers,
                            **lstm_kwargs)
        self.low = nn.LSTM(branch_input_size, branch_hidden_size, num_layers=num_layers,
                           **lstm_kwargs)

    def forward(self, x: th.Tensor, state: tuple[th.Tensor, th.Tensor] | None = None
                ) -> tuple[th.Tensor, tuple[th.Tensor, th.Tensor]]:
        """:param x: ``(seq, batch, 2F + 1)``. :param state: ``(h, c)``, ``(L, batch, 2H)``
        each, zeros when ``None``. :return: ``(seq, batch, 2H + 1)`` output (``2(H + F) + 1``
        with the skip) and the new state.
        """
        if x.shape[-1] != self.input_size:
            raise ValueError(f"DualLSTM input must have {self.input_size} features "
                             f"(2F + 1), got shape {tuple(x.shape)}")
        f, hh = self.branch_input_size, self.branch_hidden_size
        if state is None:
            zeros = x.new_zeros(self.num_layers, x.shape[1], self.hidden_size)
            state = (zeros, zeros)
        h, c = state
        y_high, (h_high, c_high) = self.high(
            x[..., :f], (h[..., :hh].contiguous(), c[..., :hh].contiguous()))
        y_low, (h_low, c_low) = self.low(
            x[..., f:2 * f], (h[..., hh:].contiguous(), c[..., hh:].contiguous()))
        if self.skip:
            out = th.cat([y_high, x[..., :f], y_low, x[..., f:2 * f], x[..., 2 * f:]], dim=-1)
        else:
            out = th.cat([y_high, y_low, x[..., 2 * f:]], dim=-1)
        return out, (th.cat([h_high, h_low], dim=-1), th.cat([c_high, c_low], dim=-1))


class DualBranchMlpExtractor(nn.Module):
    """Per-branch hidden FC layers after the LSTM (SB3 ``MlpExtractor`` interface).

    Takes ``[y_high (H) | y_low (H) | gate]``, runs the high- and low-energy halves through
    their own ``MlpExtractor`` and returns ``[z_high | z_low | gate]``; ``latent_dim_pi`` /
    ``latent_dim_vf`` are the per-branch widths (what a :class:`GatedHead` is built with). With
    ``net_arch=[]`` (our default) it is the identity and each branch's FC layer is the head.

    :param branch_hidden_size: H.
    :param net_arch: as for SB3's ``MlpExtractor`` (a list or ``dict(pi=[...], vf=[...])``).
    :param activation_fn: activation of the hidden layers.
    :param device: torch device.
    """

    def __init__(self, branch_hidden_size: int, net_arch: list[int] | dict[str, list[int]],
                 activation_fn: type[nn.Module], device: th.device | str = "auto"):
        super().__init__()
        self.branch_hidden_size = branch_hidden_size
        self.high = MlpExtractor(branch_hidden_size, net_arch, activation_fn, device)
        self.low = MlpExtractor(branch_hidden_size, net_arch, activation_fn, device)
        self.latent_dim_pi = self.high.latent_dim_pi
        self.latent_dim_vf = self.high.latent_dim_vf

    def _split(self, x: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        hh = self.branch_hidden_size
        return x[:, :hh], x[:, hh:2 * hh], x[:, 2 * hh:]

    def forward_actor(self, latent: th.Tensor) -> th.Tensor:
        high, low, gate = self._split(latent)
        return th.cat([self.high.forward_actor(high), self.low.forward_actor(low), gate], dim=1)

    def forward_critic(self, latent: th.Tensor) -> th.Tensor:
        high, low, gate = self._split(latent)
        return th.cat([self.high.forward_critic(high), self.low.forward_critic(low), gate], dim=1)

    def forward(self, latent: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(latent), self.forward_critic(latent)


class GatedHead(nn.Module):
    """The final FC layer of each branch; returns, per sample, the gated branch's output.

    Input ``[z_high (D) | z_low (D) | gate]``; output ``(B, out_dim)`` = ``low(z_low)`` where
    ``gate == 1`` and ``high(z_high)`` elsewhere. The choice is a hard ``where`` (not a mixture):
    the unused branch gets no gradient from this sample's output, only through its own future
    (gated-in) steps via its LSTM state.

    :param in_dim: D, per-branch input width.
    :param out_dim: output width (number of actions for logits or Q-values, 1 for a value).
    """

    def __init__(self, in_dim: int, out_dim: int):
        super().__init__()
        self.in_dim, self.out_dim = in_dim, out_dim
        self.high = nn.Linear(in_dim, out_dim)
        self.low = nn.Linear(in_dim, out_dim)

    def forward(self, latent: th.Tensor) -> th.Tensor:
        d = self.in_dim
        if latent.shape[-1] != 2 * d + 1:
            raise ValueError(f"GatedHead input must have {2 * d + 1} features (2D + 1), "
                             f"got shape {tuple(latent.shape)}")
        low_active = latent[..., 2 * d:] > 0.5
        return th.where(low_active, self.low(latent[..., d:2 * d]), self.high(latent[..., :d]))

"""``DualEnergyCnnLstmPolicy``: the paper's §V-A dual high/low-energy CNN-LSTM actor-critic.

A subclass of sb3-contrib's ``RecurrentActorCriticPolicy`` that keeps its whole interface
(``lstm_actor``, ``lstm_critic``, ``_process_sequence``, ``forward``, ``get_distribution``,
``predict_values``, ``evaluate_actions``, ``predict``, ``RNNStates``), so ``RecurrentPPO`` (and
our ``A2CLSTM``) train it unchanged, save/load included, plus action masks
(:class:`~uavsb3.policies.masking.MaskableRecurrentMixin`: ``action_masks=None`` in
``forward``, ``get_distribution``, ``evaluate_actions`` and ``predict``; ``None`` changes
nothing). Only the modules differ:

- ``features_extractor``: :class:`~uavsb3.policies.trunk.DualEnergyExtractor` →
  ``[f_high | f_low | gate]``;
- ``lstm_actor`` / ``lstm_critic``: :class:`~uavsb3.policies.trunk.DualLSTM` (two LSTMs per
  network, state ``(L, batch, 2H)`` = high half then low half);
- ``mlp_extractor``: :class:`~uavsb3.policies.trunk.DualBranchMlpExtractor` (per-branch FC);
- ``action_net`` / ``value_net``: :class:`~uavsb3.policies.trunk.GatedHead`, so the logits and
  the value of each sample come from the branch its battery selects.

``RecurrentPPO``'s own ``policy_aliases`` do not know our name, so pass the class::

    RecurrentPPO(DualEnergyCnnLstmPolicy, venv, policy_kwargs=dict(low_energy_threshold=0.3))

(our algorithms accept the string ``"DualEnergyCnnLstmPolicy"``).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.type_aliases import Schedule
from torch import nn

from uavsb3.policies.masking import MaskableRecurrentMixin
from uavsb3.policies.trunk import (
    DEFAULT_LOW_ENERGY_THRESHOLD,
    DualBranchMlpExtractor,
    DualEnergyExtractor,
    DualLSTM,
    GatedHead,
    check_threshold,
)

__all__ = ["DualEnergyCnnLstmPolicy"]


class DualEnergyCnnLstmPolicy(MaskableRecurrentMixin, RecurrentActorCriticPolicy):
    """Dual high/low-energy CNN-LSTM actor-critic (paper §V-A, docs/model.md §13).

    :param observation_space: ``Box(0, 1, (C >= 4, W, W))`` of docs/obs.md §7.
    :param action_space: ``Discrete`` (the UAV actions, docs/model.md §3).
    :param lr_schedule: learning-rate schedule.
    :param low_energy_threshold: gate, fraction of b_max: samples with
        ``battery < low_energy_threshold`` act with the low-energy (charging-slot) branch.
        Default 0.3 (see :data:`uavsb3.policies.trunk.DEFAULT_LOW_ENERGY_THRESHOLD`).
    :param branch_features_dim: F, FC features per branch after the two conv layers.
    :param conv_channels: channels of the two conv layers (per branch).
    :param lstm_hidden_size: H, hidden units of *each* branch LSTM; the recurrent state that
        sb3-contrib sees has ``2H`` units (high half, then low half).
    :param n_lstm_layers: LSTM layers per branch.
    :param net_arch: per-branch hidden FC layers between the LSTM and the final FC layer
        (SB3 format); default ``[]``: the paper's "LSTM → FC" with the head as the FC layer.
    :param activation_fn: activation of those hidden FC layers.
    :param ortho_init: orthogonal init of convs/FCs (SB3 gains: sqrt(2), 0.01 for the logits,
        1 for the value); the LSTMs keep PyTorch's init, as in sb3-contrib.
    :param shared_lstm: share the actor's DualLSTM with the critic (critic gradient not used).
    :param enable_critic_lstm: separate DualLSTM for the critic (default). One of the two must
        hold: a critic without an LSTM would lose the gate bit.
    :param lstm_skip: the per-branch heads also read the branch features that enter the LSTM
        (:class:`~uavsb3.policies.trunk.DualLSTM`'s ``skip``), a departure from the paper's
        "LSTM → FC" (docs/model.md §14): a cloned dual otherwise fits its teacher's
        distribution four times worse than a CNN student of the same steps, memory off or on
        (docs/a2c_lstm.md). Default False.
    :param lstm_kwargs: extra ``nn.LSTM`` arguments.
    :param features_extractor_kwargs: extra :class:`DualEnergyExtractor` arguments (its
        ``low_energy_threshold`` etc. are set from the arguments above).
    :param kwargs: the remaining ``RecurrentActorCriticPolicy`` arguments
        (``share_features_extractor``, ``optimizer_class``, ``optimizer_kwargs``, ...).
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
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        ortho_init: bool = True,
        shared_lstm: bool = False,
        enable_critic_lstm: bool = True,
        lstm_skip: bool = False,
        lstm_kwargs: dict[str, Any] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
        **kwargs: Any,
    ):
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"action_space must be Discrete (docs/model.md §3), "
                             f"got {action_space!r}")
        if not (shared_lstm or enable_critic_lstm):
            raise ValueError("one of shared_lstm / enable_critic_lstm must be True: the critic "
                             "needs a DualLSTM to carry the gate bit to its head")
        if "features_extractor_class" in kwargs:
            raise ValueError("features_extractor_class is fixed (DualEnergyExtractor) by "
                             "DualEnergyCnnLstmPolicy; tune it through the policy arguments")
        if kwargs.get("use_sde"):
            raise ValueError("use_sde must be False: the action space is Discrete")
        for name, val in (("branch_features_dim", branch_features_dim),
                          ("lstm_hidden_size", lstm_hidden_size), ("n_lstm_layers", n_lstm_layers)):
            if isinstance(val, bool) or not isinstance(val, int) or val < 1:
                raise ValueError(f"{name} must be a positive int, got {val!r}")
        if not isinstance(lstm_skip, bool):
            raise ValueError(f"lstm_skip must be True or False, got {lstm_skip!r}")
        self.lstm_skip = lstm_skip
        self.low_energy_threshold = check_threshold(low_energy_threshold)
        self.branch_features_dim = branch_features_dim
        self.conv_channels = tuple(conv_channels)
        self.branch_hidden_size = lstm_hidden_size
        fe_kwargs = dict(features_extractor_kwargs or {})
        for key, val in (("low_energy_threshold", self.low_energy_threshold),
                         ("branch_features_dim", branch_features_dim),
                         ("conv_channels", self.conv_channels)):
            given = fe_kwargs.get(key, val)
            if (tuple(given) if isinstance(given, list | tuple) else given) != val:
                raise ValueError(f"features_extractor_kwargs[{key!r}]={given!r} "
                                 f"conflicts with the policy argument {key}={val!r}; "
                                 f"pass it as a policy argument only")
            fe_kwargs[key] = val
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch=[] if net_arch is None else net_arch,
            activation_fn=activation_fn,
            ortho_init=ortho_init,
            features_extractor_class=DualEnergyExtractor,
            features_extractor_kwargs=fe_kwargs,
            # sb3-contrib sizes every state buffer by lstm_actor.hidden_size (= 2H here).
            lstm_hidden_size=2 * lstm_hidden_size,
            n_lstm_layers=n_lstm_layers,
            shared_lstm=shared_lstm,
            enable_critic_lstm=enable_critic_lstm,
            lstm_kwargs=lstm_kwargs,
            **kwargs,
        )
        # Replace the plain nn.LSTMs the parent built by the dual ones, then rebuild the
        # optimizer over the final parameter set (the parent's one holds the discarded LSTMs).
        self.lstm_actor = self._make_dual_lstm()
        self.lstm_critic = self._make_dual_lstm() if self.enable_critic_lstm else None
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)

    def _make_dual_lstm(self) -> DualLSTM:
        return DualLSTM(self.branch_features_dim, self.branch_hidden_size,
                        num_layers=self.lstm_hidden_state_shape[0], skip=self.lstm_skip,
                        **self.lstm_kwargs)

    def _build_mlp_extractor(self) -> None:
        width = self.branch_hidden_size + (self.branch_features_dim if self.lstm_skip else 0)
        self.mlp_extractor = DualBranchMlpExtractor(width, self.net_arch, self.activation_fn,
                                                    self.device)

    def _build(self, lr_schedule: Schedule) -> None:
        # ActorCriticPolicy._build with the two output layers replaced by gated per-branch FCs
        # (a Discrete action space only needs a logits layer: no log_std, no gSDE), and
        # sb3-contrib's MaskableCategoricalDistribution for the action masks (docs/obs.md §8).
        self._use_maskable_distribution()
        self._build_mlp_extractor()
        self.action_net = GatedHead(self.mlp_extractor.latent_dim_pi, int(self.action_space.n))
        self.value_net = GatedHead(self.mlp_extractor.latent_dim_vf, 1)
        if self.ortho_init:
            module_gains = {self.mlp_extractor: np.sqrt(2), self.action_net: 0.01,
                            self.value_net: 1.0}
            if self.share_features_extractor:
                module_gains[self.features_extractor] = np.sqrt(2)
            else:
                module_gains[self.pi_features_extractor] = np.sqrt(2)
                module_gains[self.vf_features_extractor] = np.sqrt(2)
            for module, gain in module_gains.items():
                module.apply(partial(self.init_weights, gain=gain))
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            low_energy_threshold=self.low_energy_threshold,
            branch_features_dim=self.branch_features_dim,
            conv_channels=self.conv_channels,
            lstm_hidden_size=self.branch_hidden_size,
            n_lstm_layers=self.lstm_hidden_state_shape[0],
            shared_lstm=self.shared_lstm,
            enable_critic_lstm=self.enable_critic_lstm,
            lstm_skip=self.lstm_skip,
            lstm_kwargs=self.lstm_kwargs,
            share_features_extractor=self.share_features_extractor,
            normalize_images=self.normalize_images,
        )
        # Fixed by this class, so not a constructor argument.
        data.pop("features_extractor_class", None)
        return data

    def gate(self, obs: th.Tensor) -> th.Tensor:
        """``(B,)`` float, 1.0 where a sample acts with the low-energy branch."""
        obs = obs.to(self.device).float()
        return self.features_extractor.gate(obs)

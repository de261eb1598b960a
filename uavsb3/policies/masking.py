"""Action masks inside the recurrent actor-critic policies (docs/obs.md §8).

:class:`MaskableRecurrentMixin` adds a keyword ``action_masks=None`` to every entry point of
sb3-contrib's ``RecurrentActorCriticPolicy``::

    forward(obs, lstm_states, episode_starts, deterministic=False, action_masks=None)
    get_distribution(obs, lstm_states, episode_starts, action_masks=None)
    evaluate_actions(obs, actions, lstm_states, episode_starts, action_masks=None)
    predict(observation, state=None, episode_start=None, deterministic=False, action_masks=None)

A mask is bool, ``True`` = valid, of shape ``(batch, n_actions)`` (or anything of that size,
e.g. ``(n_actions,)`` for one observation), as a numpy array or a torch tensor. Masked logits
are replaced by ``-1e8`` through sb3-contrib's ``MaskableCategoricalDistribution`` (the
convention of ``MaskablePPO``), so masked actions are never sampled nor chosen by argmax, and
``log_prob`` / ``entropy`` are those of the distribution renormalised over the valid actions.
``action_masks=None`` changes nothing: the policy is then exactly the unmasked one.

Ready-made masked policies: :class:`MaskableMlpLstmPolicy`, :class:`MaskableCnnLstmPolicy`
(sb3-contrib's ``MlpLstmPolicy`` / ``CnnLstmPolicy`` with masks) and
:class:`~uavsb3.policies.dual_energy.DualEnergyCnnLstmPolicy` (masks built in).
:func:`mask_logits` applies the same rule to any ``(batch, n)`` scores (e.g. DRQN Q-values).
"""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.maskable.distributions import MaskableCategoricalDistribution
from sb3_contrib.common.recurrent.policies import (
    RecurrentActorCriticCnnPolicy,
    RecurrentActorCriticPolicy,
)
from sb3_contrib.common.recurrent.type_aliases import RNNStates
from stable_baselines3.common.type_aliases import Schedule

__all__ = [
    "MASKED_LOGIT",
    "MaskableRecurrentMixin",
    "MaskableMlpLstmPolicy",
    "MaskableCnnLstmPolicy",
    "as_mask_tensor",
    "mask_logits",
]

#: The value a masked logit is set to (sb3-contrib's ``MaskableCategorical`` convention).
MASKED_LOGIT = -1e8

MaybeMasks = np.ndarray | th.Tensor | None


def as_mask_tensor(action_masks: np.ndarray | th.Tensor, n_actions: int,
                   device: th.device | str = "cpu", batch: int | None = None) -> th.Tensor:
    """Validate masks and return them as a ``(batch, n_actions)`` bool tensor.

    :param action_masks: bool (or 0/1) masks, ``True`` = valid, numpy or torch, any shape whose
        size is a multiple of ``n_actions`` (``(batch, n_actions)``, ``(n_actions,)``, ...).
    :param n_actions: number of discrete actions.
    :param device: torch device of the result.
    :param batch: expected batch size, checked when given.
    :raises ValueError: on a size that does not fit, or a row without any valid action.
    """
    masks = th.as_tensor(action_masks, device=device)
    shape = tuple(masks.shape)
    if masks.dtype != th.bool:
        masks = masks != 0
    if masks.numel() == 0 or masks.numel() % n_actions != 0:
        raise ValueError(f"action_masks must have shape (batch, {n_actions}), "
                         f"got shape {shape}")
    masks = masks.reshape(-1, n_actions)
    if batch is not None and masks.shape[0] != batch:
        raise ValueError(f"action_masks must have shape ({batch}, {n_actions}) to match the "
                         f"observations, got shape {shape}")
    empty = ~masks.any(dim=1)
    if bool(empty.any()):
        rows = th.nonzero(empty).flatten()[:5].tolist()
        raise ValueError(f"action_masks rows {rows} have no valid action "
                         f"(REST is always valid, docs/obs.md §8)")
    return masks


def mask_logits(logits: th.Tensor, action_masks: MaybeMasks,
                fill: float = MASKED_LOGIT) -> th.Tensor:
    """``logits`` with the masked entries replaced by ``fill`` (unchanged for ``None`` masks).

    Gradients flow to the unmasked entries only.

    :param logits: ``(batch, n)`` scores (logits or Q-values).
    :param action_masks: bool masks (``True`` = valid) of the same size, or ``None``.
    :param fill: value of a masked entry (default ``-1e8``).
    """
    if action_masks is None:
        return logits
    masks = as_mask_tensor(action_masks, logits.shape[-1], logits.device, batch=logits.shape[0])
    return th.where(masks, logits, th.as_tensor(fill, dtype=logits.dtype, device=logits.device))


class MaskableRecurrentMixin:
    """Action masks for a ``RecurrentActorCriticPolicy`` subclass (put it first in the bases).

    Replaces the action distribution by sb3-contrib's ``MaskableCategoricalDistribution`` (same
    logits layer, so weights and saved models are unchanged) and adds ``action_masks=None`` to
    ``forward``, ``get_distribution``, ``evaluate_actions``, ``_predict`` and ``predict``.
    Only ``Discrete`` action spaces are supported.
    """

    def _use_maskable_distribution(self) -> None:
        if not isinstance(self.action_space, spaces.Discrete):
            raise ValueError(f"{type(self).__name__} supports only a Discrete action_space "
                             f"(masks are per discrete action), got {self.action_space!r}")
        self.action_dist = MaskableCategoricalDistribution(int(self.action_space.n))

    def _build(self, lr_schedule: Schedule) -> None:
        # SB3's _build only knows its own distributions; both build the same logits layer.
        super()._build(lr_schedule)
        self._use_maskable_distribution()

    def _get_action_dist_from_latent(self, latent_pi: th.Tensor
                                     ) -> MaskableCategoricalDistribution:
        if not isinstance(self.action_dist, MaskableCategoricalDistribution):
            raise TypeError(f"{type(self).__name__}.action_dist must be a "
                            f"MaskableCategoricalDistribution, got {type(self.action_dist)}")
        return self.action_dist.proba_distribution(action_logits=self.action_net(latent_pi))

    def _masked_dist(self, latent_pi: th.Tensor, action_masks: MaybeMasks
                     ) -> MaskableCategoricalDistribution:
        distribution = self._get_action_dist_from_latent(latent_pi)
        if action_masks is not None:
            distribution.apply_masking(as_mask_tensor(action_masks, int(self.action_space.n),
                                                      latent_pi.device, latent_pi.shape[0]))
        return distribution

    def _latents(self, obs: th.Tensor, lstm_states: RNNStates, episode_starts: th.Tensor
                 ) -> tuple[th.Tensor, th.Tensor, RNNStates]:
        # The first half of RecurrentActorCriticPolicy.forward: features -> LSTMs -> MLP.
        features = self.extract_features(obs)
        if self.share_features_extractor:
            pi_features = vf_features = features
        else:
            pi_features, vf_features = features
        latent_pi, states_pi = self._process_sequence(pi_features, lstm_states.pi,
                                                      episode_starts, self.lstm_actor)
        if self.lstm_critic is not None:
            latent_vf, states_vf = self._process_sequence(vf_features, lstm_states.vf,
                                                          episode_starts, self.lstm_critic)
        elif self.shared_lstm:
            latent_vf = latent_pi.detach()
            states_vf = (states_pi[0].detach(), states_pi[1].detach())
        else:
            latent_vf = self.critic(vf_features)
            states_vf = states_pi
        return (self.mlp_extractor.forward_actor(latent_pi),
                self.mlp_extractor.forward_critic(latent_vf), RNNStates(states_pi, states_vf))

    def forward(self, obs: th.Tensor, lstm_states: RNNStates, episode_starts: th.Tensor,
                deterministic: bool = False, action_masks: MaybeMasks = None
                ) -> tuple[th.Tensor, th.Tensor, th.Tensor, RNNStates]:
        """Actions, values, log-probs and new LSTM states (sb3-contrib's ``forward``).

        :param obs: observations ``(batch, ...)``.
        :param lstm_states: ``RNNStates`` of the actor and critic LSTMs.
        :param episode_starts: ``(batch,)``, 1.0 where the LSTM state is reset.
        :param deterministic: argmax instead of sampling.
        :param action_masks: ``(batch, n_actions)`` bool, ``True`` = valid; ``None``: no mask.
        """
        latent_pi, latent_vf, states = self._latents(obs, lstm_states, episode_starts)
        values = self.value_net(latent_vf)
        distribution = self._masked_dist(latent_pi, action_masks)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        return actions.reshape((-1, *self.action_space.shape)), values, log_prob, states

    def get_distribution(self, obs: th.Tensor, lstm_states: tuple[th.Tensor, th.Tensor],
                         episode_starts: th.Tensor, action_masks: MaybeMasks = None
                         ) -> tuple[MaskableCategoricalDistribution, tuple[th.Tensor, ...]]:
        """The (masked) action distribution and the actor's new LSTM state.

        :param action_masks: ``(batch, n_actions)`` bool, ``True`` = valid; ``None``: no mask.
        """
        distribution, states = super().get_distribution(obs, lstm_states, episode_starts)
        if action_masks is not None:
            distribution.apply_masking(as_mask_tensor(
                action_masks, int(self.action_space.n), self.device,
                distribution.distribution.logits.shape[0]))
        return distribution, states

    def evaluate_actions(self, obs: th.Tensor, actions: th.Tensor, lstm_states: RNNStates,
                         episode_starts: th.Tensor, action_masks: MaybeMasks = None
                         ) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """Values, log-probs of ``actions`` and entropy under the (masked) policy.

        :param action_masks: ``(batch, n_actions)`` bool, ``True`` = valid; ``None``: no mask.
        """
        latent_pi, latent_vf, _ = self._latents(obs, lstm_states, episode_starts)
        distribution = self._masked_dist(latent_pi, action_masks)
        return self.value_net(latent_vf), distribution.log_prob(actions), distribution.entropy()

    def _predict(self, observation: th.Tensor, lstm_states: tuple[th.Tensor, th.Tensor],
                 episode_starts: th.Tensor, deterministic: bool = False,
                 action_masks: MaybeMasks = None) -> tuple[th.Tensor, tuple[th.Tensor, ...]]:
        distribution, lstm_states = self.get_distribution(observation, lstm_states,
                                                          episode_starts, action_masks)
        return distribution.get_actions(deterministic=deterministic), lstm_states

    def predict(self, observation: np.ndarray, state: tuple[np.ndarray, ...] | None = None,
                episode_start: np.ndarray | None = None, deterministic: bool = False,
                action_masks: np.ndarray | None = None
                ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """sb3-contrib's ``predict`` with masks.

        :param observation: one observation or a ``(n_envs, ...)`` batch.
        :param state: ``(h, c)``, each ``(n_layers, n_envs, hidden)``; zeros when ``None``.
        :param episode_start: ``(n_envs,)`` bool, reset the state there.
        :param deterministic: argmax instead of sampling.
        :param action_masks: ``(n_envs, n_actions)`` bool (``(n_actions,)`` for one
            observation), ``True`` = valid; ``None``: no mask.
        :return: actions and the next state.
        """
        self.set_training_mode(False)
        obs, vectorized_env = self.obs_to_tensor(observation)
        n_envs = obs.shape[0]
        if state is None:
            zeros = np.concatenate([np.zeros(self.lstm_hidden_state_shape)
                                    for _ in range(n_envs)], axis=1)
            state = (zeros, zeros)
        if episode_start is None:
            episode_start = np.zeros(n_envs, dtype=bool)
        with th.no_grad():
            states = (th.tensor(state[0], dtype=th.float32, device=self.device),
                      th.tensor(state[1], dtype=th.float32, device=self.device))
            starts = th.tensor(episode_start, dtype=th.float32, device=self.device)
            actions, states = self._predict(obs, lstm_states=states, episode_starts=starts,
                                            deterministic=deterministic,
                                            action_masks=action_masks)
            states = (states[0].cpu().numpy(), states[1].cpu().numpy())
        actions = actions.cpu().numpy().reshape((-1, *self.action_space.shape))
        if not vectorized_env:
            actions = actions.squeeze(axis=0)
        return actions, states


class MaskableMlpLstmPolicy(MaskableRecurrentMixin, RecurrentActorCriticPolicy):
    """sb3-contrib's ``MlpLstmPolicy`` with action masks (:class:`MaskableRecurrentMixin`)."""


class MaskableCnnLstmPolicy(MaskableRecurrentMixin, RecurrentActorCriticCnnPolicy):
    """sb3-contrib's ``CnnLstmPolicy`` with action masks (:class:`MaskableRecurrentMixin`)."""

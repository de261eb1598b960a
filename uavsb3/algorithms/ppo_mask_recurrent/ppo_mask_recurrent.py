"""``MaskableRecurrentPPO``: sb3-contrib's ``RecurrentPPO`` with invalid-action masks.

The two sb3-contrib algorithms it joins: ``RecurrentPPO`` (LSTM policy, sequence rollout
buffer) and ``MaskablePPO`` (masks read with ``get_action_masks(env)`` at every collection
step, stored in the rollout buffer and applied again in ``train``). Everything else — the
clipped PPO loss, GAE, the timeout bootstrap, logging, save/load — is ``RecurrentPPO``'s.
Only the masked pieces are overridden: the buffer (:class:`MaskableRecurrentRolloutBuffer`),
``collect_rollouts``, ``train`` (the same loss with ``action_masks`` in ``evaluate_actions``),
``learn(use_masking=True)`` and ``predict(action_masks=None)``.

The policy must take masks (:class:`~uavsb3.policies.masking.MaskableRecurrentMixin`):
``"MlpLstmPolicy"`` / ``"CnnLstmPolicy"`` name the masked variants here, and
``"DualEnergyCnnLstmPolicy"`` the paper's dual policy.
"""

from __future__ import annotations

from copy import deepcopy
from typing import ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib import RecurrentPPO
from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import MaybeCallback
from stable_baselines3.common.utils import explained_variance, obs_as_tensor
from stable_baselines3.common.vec_env import VecEnv

from uavsb3.algorithms.ppo_mask_recurrent.buffers import MaskableRecurrentRolloutBuffer
from uavsb3.policies import (
    DualEnergyCnnLstmPolicy,
    MaskableCnnLstmPolicy,
    MaskableMlpLstmPolicy,
    MaskableRecurrentMixin,
)

__all__ = ["MaskableRecurrentPPO"]

SelfMaskableRecurrentPPO = TypeVar("SelfMaskableRecurrentPPO", bound="MaskableRecurrentPPO")


class MaskableRecurrentPPO(RecurrentPPO):
    """Recurrent PPO (sb3-contrib's ``RecurrentPPO``) that honours action masks (docs/obs.md §8).

    Takes exactly ``RecurrentPPO``'s arguments. With ``learn(use_masking=True)`` (default) the
    env must answer ``env_method("action_masks")`` (sb3-contrib's ``get_action_masks``; both
    uavsb3 VecEnv backends do): at each collection step the masks of the current observation
    are read, passed to the policy (masked actions are never sampled) and stored, and
    ``train`` evaluates the stored actions under the same masks. ``use_masking=False`` trains
    the plain recurrent PPO (the penalty form of the paper).

    ``predict(observation, state=None, episode_start=None, deterministic=False,
    action_masks=None)`` applies the masks when given (``SB3Scheduler`` passes them).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpLstmPolicy": MaskableMlpLstmPolicy,
        "CnnLstmPolicy": MaskableCnnLstmPolicy,
        "MaskableMlpLstmPolicy": MaskableMlpLstmPolicy,
        "MaskableCnnLstmPolicy": MaskableCnnLstmPolicy,
        "DualEnergyCnnLstmPolicy": DualEnergyCnnLstmPolicy,
    }
    rollout_buffer: MaskableRecurrentRolloutBuffer
    _use_masking: bool = True

    def _setup_model(self) -> None:
        super()._setup_model()
        if not isinstance(self.policy, MaskableRecurrentMixin):
            raise ValueError(f"policy: MaskableRecurrentPPO needs a policy that takes "
                             f"action_masks (a MaskableRecurrentMixin subclass, e.g. "
                             f"{sorted(self.policy_aliases)}), got {type(self.policy).__name__}")
        if not isinstance(self.action_space, spaces.Discrete):
            raise ValueError(f"action_space must be Discrete, got {self.action_space!r}")
        # RecurrentPPO builds its own buffer class; swap it for the one that stores masks.
        old = self.rollout_buffer
        self.rollout_buffer = MaskableRecurrentRolloutBuffer(
            self.n_steps, self.observation_space, self.action_space, old.hidden_state_shape,
            self.device, gamma=self.gamma, gae_lambda=self.gae_lambda, n_envs=self.n_envs)

    def collect_rollouts(self, env: VecEnv, callback: BaseCallback,
                         rollout_buffer: RolloutBuffer, n_rollout_steps: int,
                         use_masking: bool | None = None) -> bool:
        """``RecurrentPPO.collect_rollouts`` with the masks of each step (MaskablePPO's way).

        :param use_masking: read and apply the env's action masks; ``None``: the value given
            to :meth:`learn` (default True).
        """
        use_masking = self._use_masking if use_masking is None else bool(use_masking)
        if not isinstance(rollout_buffer, MaskableRecurrentRolloutBuffer):
            raise TypeError(f"rollout_buffer must be a MaskableRecurrentRolloutBuffer, "
                            f"got {type(rollout_buffer).__name__}")
        if use_masking and not is_masking_supported(env):
            raise ValueError("env does not support action masking (no action_masks method); "
                             "wrap it with sb3-contrib's ActionMasker or call "
                             "learn(use_masking=False)")
        assert self._last_obs is not None, "No previous observation was provided"
        self.policy.set_training_mode(False)

        n_steps = 0
        action_masks = None
        rollout_buffer.reset()
        callback.on_rollout_start()
        lstm_states = deepcopy(self._last_lstm_states)

        while n_steps < n_rollout_steps:
            with th.no_grad():
                obs_tensor = obs_as_tensor(self._last_obs, self.device)
                episode_starts = th.tensor(self._last_episode_starts, dtype=th.float32,
                                           device=self.device)
                if use_masking:  # the masks of the state self._last_obs was taken in
                    action_masks = get_action_masks(env)
                actions, values, log_probs, lstm_states = self.policy(
                    obs_tensor, lstm_states, episode_starts, action_masks=action_masks)

            actions = actions.cpu().numpy()
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs

            callback.update_locals(locals())
            if not callback.on_step():
                return False

            self._update_info_buffer(infos, dones)
            n_steps += 1
            actions = actions.reshape(-1, 1)

            # Timeout bootstrap with the value function, as RecurrentPPO does
            # (https://github.com/DLR-RM/stable-baselines3/issues/633).
            for idx, done_ in enumerate(dones):
                if (done_ and infos[idx].get("terminal_observation") is not None
                        and infos[idx].get("TimeLimit.truncated", False)):
                    terminal_obs = self.policy.obs_to_tensor(infos[idx]["terminal_observation"])[0]
                    with th.no_grad():
                        terminal_lstm_state = (
                            lstm_states.vf[0][:, idx: idx + 1, :].contiguous(),
                            lstm_states.vf[1][:, idx: idx + 1, :].contiguous(),
                        )
                        starts = th.tensor([False], dtype=th.float32, device=self.device)
                        terminal_value = self.policy.predict_values(
                            terminal_obs, terminal_lstm_state, starts)[0]
                    rewards[idx] += self.gamma * terminal_value

            rollout_buffer.add(self._last_obs, actions, rewards, self._last_episode_starts,
                               values, log_probs, lstm_states=self._last_lstm_states,
                               action_masks=action_masks)

            self._last_obs = new_obs
            self._last_episode_starts = dones
            self._last_lstm_states = lstm_states

        with th.no_grad():
            episode_starts = th.tensor(dones, dtype=th.float32, device=self.device)
            values = self.policy.predict_values(obs_as_tensor(new_obs, self.device),
                                                lstm_states.vf, episode_starts)
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=dones)
        callback.on_rollout_end()
        return True

    def train(self) -> None:
        """``RecurrentPPO.train`` (clipped surrogate, value and entropy losses over the padded
        sequences), the stored masks passed to ``evaluate_actions``."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)
        if self.clip_range_vf is not None:
            clip_range_vf = self.clip_range_vf(self._current_progress_remaining)

        entropy_losses, pg_losses, value_losses, clip_fractions = [], [], [], []
        continue_training = True
        for epoch in range(self.n_epochs):
            approx_kl_divs = []
            for rollout_data in self.rollout_buffer.get(self.batch_size):
                actions = rollout_data.actions.long().flatten()
                mask = rollout_data.mask > 1e-8  # padded steps of the sequences
                values, log_prob, entropy = self.policy.evaluate_actions(
                    rollout_data.observations, actions, rollout_data.lstm_states,
                    rollout_data.episode_starts, action_masks=rollout_data.action_masks)
                values = values.flatten()
                advantages = rollout_data.advantages
                if self.normalize_advantage:
                    advantages = ((advantages - advantages[mask].mean())
                                  / (advantages[mask].std() + 1e-8))

                ratio = th.exp(log_prob - rollout_data.old_log_prob)
                policy_loss_1 = advantages * ratio
                policy_loss_2 = advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)
                policy_loss = -th.mean(th.min(policy_loss_1, policy_loss_2)[mask])
                pg_losses.append(policy_loss.item())
                clip_fractions.append(
                    th.mean((th.abs(ratio - 1) > clip_range).float()[mask]).item())

                if self.clip_range_vf is None:
                    values_pred = values
                else:
                    values_pred = rollout_data.old_values + th.clamp(
                        values - rollout_data.old_values, -clip_range_vf, clip_range_vf)
                value_loss = th.mean(((rollout_data.returns - values_pred) ** 2)[mask])
                value_losses.append(value_loss.item())

                entropy_loss = -th.mean(entropy[mask])
                entropy_losses.append(entropy_loss.item())
                loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss

                with th.no_grad():
                    log_ratio = log_prob - rollout_data.old_log_prob
                    approx_kl_div = th.mean(((th.exp(log_ratio) - 1) - log_ratio)[mask]
                                            ).cpu().numpy()
                    approx_kl_divs.append(approx_kl_div)
                if self.target_kl is not None and approx_kl_div > 1.5 * self.target_kl:
                    continue_training = False
                    if self.verbose >= 1:
                        print(f"Early stopping at step {epoch} due to reaching max kl: "
                              f"{approx_kl_div:.2f}")
                    break

                self.policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()

            self._n_updates += 1
            if not continue_training:
                break

        explained_var = explained_variance(self.rollout_buffer.values.flatten(),
                                           self.rollout_buffer.returns.flatten())
        self.logger.record("train/entropy_loss", np.mean(entropy_losses))
        self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
        self.logger.record("train/value_loss", np.mean(value_losses))
        self.logger.record("train/approx_kl", np.mean(approx_kl_divs))
        self.logger.record("train/clip_fraction", np.mean(clip_fractions))
        self.logger.record("train/loss", loss.item())
        self.logger.record("train/explained_variance", explained_var)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/clip_range", clip_range)
        if self.clip_range_vf is not None:
            self.logger.record("train/clip_range_vf", clip_range_vf)

    def learn(self: SelfMaskableRecurrentPPO, total_timesteps: int,
              callback: MaybeCallback = None, log_interval: int = 1,
              tb_log_name: str = "MaskableRecurrentPPO", reset_num_timesteps: bool = True,
              use_masking: bool = True, progress_bar: bool = False
              ) -> SelfMaskableRecurrentPPO:
        """``RecurrentPPO.learn``; ``use_masking`` as in MaskablePPO (read the env's masks)."""
        self._use_masking = bool(use_masking)
        return super().learn(total_timesteps=total_timesteps, callback=callback,
                             log_interval=log_interval, tb_log_name=tb_log_name,
                             reset_num_timesteps=reset_num_timesteps, progress_bar=progress_bar)

    def predict(self, observation: np.ndarray, state: tuple[np.ndarray, ...] | None = None,
                episode_start: np.ndarray | None = None, deterministic: bool = False,
                action_masks: np.ndarray | None = None
                ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The policy's action (and next LSTM state), masked when ``action_masks`` is given.

        :param action_masks: ``(n_envs, n_actions)`` bool, ``True`` = valid; ``None``: no mask.
        """
        return self.policy.predict(observation, state, episode_start, deterministic,
                                   action_masks=action_masks)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_use_masking"]

"""A2C-LSTM: the paper's algorithm (§V), an off-policy advantage actor-critic with a recurrent
policy, a shared trajectory replay with stored LSTM states, burn-in and a soft-updated target
critic. See ``docs/a2c_lstm.md`` for the mapping to the paper's equations and every choice the
paper leaves open.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from sb3_contrib.common.recurrent.type_aliases import RNNStates
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import (
    FloatSchedule,
    obs_as_tensor,
    polyak_update,
    safe_mean,
    update_learning_rate,
)
from stable_baselines3.common.vec_env import VecEnv
from torch.nn import functional as F

from uavsb3.a2c_lstm.buffer import SegmentBatch, TrajectoryReplayBuffer
from uavsb3.a2c_lstm.policies import CnnLstmPolicy, DualEnergyCnnLstmPolicy, MlpLstmPolicy

__all__ = ["A2CLSTM"]

SelfA2CLSTM = TypeVar("SelfA2CLSTM", bound="A2CLSTM")

#: Episode-end info keys logged as ``rollout/ep_<name>_mean`` (DESIGN §5 metrics).
EPISODE_INFO_KEYS = {
    "coverage_ratio": "rollout/ep_coverage_mean",
    "residual_energy_ratio": "rollout/ep_residual_energy_mean",
    "share_serve": "rollout/ep_share_serve_mean",
    "share_charge": "rollout/ep_share_charge_mean",
    "share_fly": "rollout/ep_share_fly_mean",
    "share_rest": "rollout/ep_share_rest_mean",
}


def _positive_int(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def _fraction(name: str, value: Any, lo_open: bool = False) -> float:
    ok = isinstance(value, (int, float, np.floating)) and not isinstance(value, bool)
    if not ok or not (0.0 < value <= 1.0 if lo_open else 0.0 <= value <= 1.0):
        raise ValueError(f"{name}: expected a number in {'(0' if lo_open else '[0'}, 1], "
                         f"got {value!r}")
    return float(value)


class A2CLSTM(BaseAlgorithm):
    """Advantage actor-critic with an LSTM policy trained from a shared trajectory replay
    (paper §V; DESIGN §6).

    Every sub-env of the VecEnv is one UAV sharing the policy. Collection steps all sub-envs with
    the stochastic policy (the paper's exploration noise N is the sampling from pi(.|o)) and
    stores every transition with the LSTM ``(h, c)`` of the step. Every ``train_freq`` VecEnv
    steps, once ``learning_starts`` timesteps are collected, ``gradient_steps`` updates are
    made; each draws ``batch_size`` random segments of ``segment_length`` transitions, unrolls
    the first ``burn_in`` from the stored state without loss or gradient (§V-C) and trains on
    the rest:

    - critic (eq. 17 with the target of §V-C): MSE of ``V(o_k|w)`` to
      ``r_k + gamma V(o_{k+1}|w')``, ``w'`` a target critic soft-updated after every gradient
      step, ``w' <- tau w + (1 - tau) w'``;
    - actor (eqs. 15-16): policy gradient ``-log pi(a_k|o_k) A_k`` with the one-step advantage
      of eq. (14), ``A_k = r_k + gamma V(o_{k+1}|w') - V(o_k|w)`` (no gradient through A), minus
      ``ent_coef`` times the policy entropy.

    :param policy: the policy (``"DualEnergyCnnLstmPolicy"``, ``"MlpLstmPolicy"``,
        ``"CnnLstmPolicy"`` or a ``RecurrentActorCriticPolicy`` subclass).
    :param env: the environment (a VecEnv whose sub-envs are the UAVs, or a gym env / id).
    :param learning_rate: actor learning rate alpha_theta of eq. (15) (paper: 1e-3); a float or
        a schedule of the remaining progress.
    :param critic_learning_rate: critic learning rate alpha_omega of eq. (18) (paper: 2e-3).
    :param buffer_size: replay capacity C, in trajectories of one sub-env (paper: 400).
    :param trajectory_length: transitions per stored trajectory; ``None`` takes the env's
        ``config.horizon`` (the UAV envs), else 1000. Longer episodes continue in a new slot.
    :param batch_size: segments per gradient step B (paper: 8).
    :param segment_length: transitions per segment P (paper: 20).
    :param burn_in: leading transitions of a segment only unrolled to refresh the state, P'
        (paper: 5); ``0 <= burn_in < segment_length``.
    :param learning_starts: timesteps (UAV-steps) to collect before the first update.
    :param train_freq: VecEnv steps (slots) between two rounds of updates.
    :param gradient_steps: gradient steps per round; ``-1``: as many as keep the replay ratio
        at one, i.e. ``ceil(train_freq * n_envs / (batch_size * (segment_length - burn_in)))``,
        so each collected transition is trained on once on average.
    :param gamma: discount factor gamma of eq. (10).
    :param n_step: return horizon of the TD target and advantage. 1 (default) is the paper's
        eq. (14), ``r_k + gamma V(o_{k+1}|w')``; n > 1 uses
        ``sum_{i<m} gamma^i r_{k+i} + gamma^m V(o_{k+m}|w')`` with ``m = min(n, P - k)``
        (never past the segment end), which propagates value information n times faster.
    :param tau: soft update coefficient of the target critic (paper: 0.005).
    :param ent_coef: entropy bonus coefficient of the actor loss.
    :param vf_coef: weight of the critic loss in the summed loss (it only matters for
        parameters both losses reach, e.g. a shared features extractor: each optimizer group
        otherwise sees only its own loss).
    :param normalize_advantage: normalize the advantages of a batch to zero mean, unit std
        (keeps ``ent_coef`` meaningful whatever the reward scale).
    :param reward_scale: rewards are multiplied by this before they are stored (the critic
        then learns scaled values); 1 keeps the env's units.
    :param exploration_noise: probability that a collected action is replaced by a uniformly
        random one — the paper's "random noise N to promote exploration (i.e., not sticking
        to deterministic actions)" (§V-A). 0 (default) samples the policy only. The replaced
        action is what the replay stores and the actor loss scores.
    :param max_grad_norm: clip the gradient norm of the actor group and of the critic group
        (separately) to this value; ``None`` disables clipping.
    :param stats_window_size: episodes averaged in the ``rollout/`` logs.
    :param tensorboard_log: TensorBoard log folder (None: no TensorBoard).
    :param policy_kwargs: keyword arguments of the policy.
    :param verbose: 0 silent, 1 info (logs to stdout), 2 debug.
    :param seed: seed of the pseudo-random generators.
    :param device: torch device.
    :param _init_setup_model: build the networks on creation.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpLstmPolicy": MlpLstmPolicy,
        "CnnLstmPolicy": CnnLstmPolicy,
        "DualEnergyCnnLstmPolicy": DualEnergyCnnLstmPolicy,
    }
    policy: RecurrentActorCriticPolicy
    replay_buffer: TrajectoryReplayBuffer

    def __init__(
        self,
        policy: str | type[RecurrentActorCriticPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 1e-3,
        critic_learning_rate: float | Schedule = 2e-3,
        buffer_size: int = 400,
        trajectory_length: int | None = None,
        batch_size: int = 8,
        segment_length: int = 20,
        burn_in: int = 5,
        learning_starts: int = 5_000,
        train_freq: int = 10,
        gradient_steps: int = -1,
        gamma: float = 0.99,
        n_step: int = 1,
        tau: float = 0.005,
        ent_coef: float = 0.01,
        vf_coef: float = 1.0,
        normalize_advantage: bool = True,
        reward_scale: float = 1.0,
        exploration_noise: float = 0.0,
        max_grad_norm: float | None = 0.5,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            support_multi_env=True,
            supported_action_spaces=(spaces.Discrete, spaces.Box, spaces.MultiDiscrete,
                                     spaces.MultiBinary),
        )
        self.critic_learning_rate = critic_learning_rate
        self.buffer_size = _positive_int("buffer_size", buffer_size)
        self.trajectory_length = (None if trajectory_length is None
                                  else _positive_int("trajectory_length", trajectory_length))
        self.batch_size = _positive_int("batch_size", batch_size)
        self.segment_length = _positive_int("segment_length", segment_length)
        self.burn_in = _positive_int("burn_in", burn_in, minimum=0)
        if self.burn_in >= self.segment_length:
            raise ValueError(f"burn_in: expected 0 <= burn_in < segment_length "
                             f"({self.segment_length}), got {burn_in!r}")
        self.learning_starts = _positive_int("learning_starts", learning_starts, minimum=0)
        self.train_freq = _positive_int("train_freq", train_freq)
        if gradient_steps != -1:
            _positive_int("gradient_steps", gradient_steps)
        self.gradient_steps = int(gradient_steps)
        self.gamma = _fraction("gamma", gamma)
        self.n_step = _positive_int("n_step", n_step)
        self.tau = _fraction("tau", tau, lo_open=True)
        for name, value in (("ent_coef", ent_coef), ("vf_coef", vf_coef)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
                raise ValueError(f"{name}: expected a number >= 0, got {value!r}")
        self.ent_coef = float(ent_coef)
        self.vf_coef = float(vf_coef)
        self.normalize_advantage = bool(normalize_advantage)
        if (isinstance(reward_scale, bool) or not isinstance(reward_scale, (int, float))
                or not reward_scale > 0):
            raise ValueError(f"reward_scale: expected a number > 0, got {reward_scale!r}")
        self.reward_scale = float(reward_scale)
        self.exploration_noise = _fraction("exploration_noise", exploration_noise)
        if max_grad_norm is not None and (isinstance(max_grad_norm, bool)
                                          or not isinstance(max_grad_norm, (int, float))
                                          or max_grad_norm <= 0):
            raise ValueError(f"max_grad_norm: expected a number > 0 or None, got "
                             f"{max_grad_norm!r}")
        self.max_grad_norm = max_grad_norm
        self._last_lstm_states: RNNStates | None = None
        self._n_updates = 0
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ setup
    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.critic_lr_schedule = FloatSchedule(self.critic_learning_rate)
        self.set_random_seed(self.seed)
        self._segment_rng = np.random.default_rng(self.seed)
        # Its own stream, so that turning the noise on does not change the segment draws.
        self._noise_rng = np.random.default_rng(None if self.seed is None else self.seed + 1)
        self.policy = self.policy_class(self.observation_space, self.action_space,
                                        self.lr_schedule, **self.policy_kwargs)
        if not isinstance(self.policy, RecurrentActorCriticPolicy):
            raise ValueError("policy: expected a subclass of sb3-contrib's "
                             f"RecurrentActorCriticPolicy, got {type(self.policy).__name__}")
        self.policy = self.policy.to(self.device)
        if self.trajectory_length is None:
            self.trajectory_length = self._env_horizon()

        # Two optimizer groups (eqs. 15 and 18): the critic group holds the parameters only the
        # value reaches; everything the action distribution reaches -- including a trunk shared
        # with the critic -- is the actor group (see actor_critic_parameters).
        actor_params, critic_params = self.actor_critic_parameters()
        self._actor_params, self._critic_params = actor_params, critic_params
        self.policy.optimizer = self.policy.optimizer_class(
            [{"params": actor_params, "lr": self.lr_schedule(1)},
             {"params": critic_params, "lr": self.critic_lr_schedule(1)}],
            **self.policy.optimizer_kwargs,
        )
        # Target critic w': a frozen copy of the whole policy of which only the value path
        # (predict_values) is ever evaluated; soft-updated in _soft_update.
        # (Built afresh, not deep-copied: SB3 distributions keep non-leaf tensors around.)
        self.policy_target = self.policy_class(self.observation_space, self.action_space,
                                               self.lr_schedule, **self.policy_kwargs)
        self.policy_target = self.policy_target.to(self.device)
        self.policy_target.load_state_dict(self.policy.state_dict())
        self.policy_target.set_training_mode(False)
        for p in self.policy_target.parameters():
            p.requires_grad_(False)

        pi_shape, vf_shape = self._state_shapes()
        self.replay_buffer = TrajectoryReplayBuffer(
            self.buffer_size, self.trajectory_length, self.observation_space, self.action_space,
            pi_shape, vf_shape, self.n_envs)
        self._last_lstm_states = self._zero_states(self.n_envs)
        self._ep_returns = np.zeros(self.n_envs, dtype=np.float64)
        self._ep_lengths = np.zeros(self.n_envs, dtype=np.int64)
        self._ep_return_buffer: deque[float] = deque(maxlen=self._stats_window_size)
        self._ep_len_buffer: deque[int] = deque(maxlen=self._stats_window_size)
        self._ep_info_buffers: dict[str, deque[float]] = {
            k: deque(maxlen=self._stats_window_size) for k in EPISODE_INFO_KEYS}

    def _env_horizon(self) -> int:
        if self.env is not None:
            try:
                config = self.env.get_attr("config", indices=[0])[0]
                return _positive_int("horizon", config.horizon)
            except (AttributeError, IndexError, ValueError, TypeError):
                pass
        return 1000

    def _state_shapes(self) -> tuple[tuple[int, int], tuple[int, int]]:
        # Like RecurrentPPO: the state shape is read off lstm_actor (and lstm_critic if any).
        lstm = self.policy.lstm_actor
        pi = (lstm.num_layers, lstm.hidden_size)
        critic = self.policy.lstm_critic
        vf = (critic.num_layers, critic.hidden_size) if critic is not None else pi
        return pi, vf

    def _zero_states(self, n: int) -> RNNStates:
        (pl, ph), (vl, vh) = self._state_shapes()
        z = lambda layers, hidden: th.zeros((layers, n, hidden), device=self.device)  # noqa: E731
        return RNNStates((z(pl, ph), z(pl, ph)), (z(vl, vh), z(vl, vh)))

    def actor_critic_parameters(self) -> tuple[list[th.nn.Parameter], list[th.nn.Parameter]]:
        """Split the policy's parameters into the actor's and the critic's optimizer groups.

        Found by graph reachability on one probe forward pass (so it holds for any
        ``RecurrentActorCriticPolicy``, e.g. the dual-branch one): a parameter that only the
        value ``V(o|w)`` depends on is the critic's (eq. 18); every other one -- the actor's own
        layers and any trunk shared with the critic (a shared features extractor) -- is the
        actor's (eq. 15). Shared parameters thus get the gradient of both losses, at the actor's
        learning rate.
        """
        policy = self.policy
        params = [p for p in policy.parameters() if p.requires_grad]
        obs = np.stack([self.observation_space.sample() for _ in range(2)])
        obs_t = obs_as_tensor(obs, self.device)
        actions = th.as_tensor(np.stack([self.action_space.sample() for _ in range(2)]),
                               device=self.device)
        states = self._zero_states(2)
        starts = th.zeros(2, device=self.device)
        values, log_prob, _ = policy.evaluate_actions(obs_t, actions, states, starts)
        pi_grads = th.autograd.grad(log_prob.sum(), params, allow_unused=True, retain_graph=True)
        vf_grads = th.autograd.grad(values.sum(), params, allow_unused=True)
        actor, critic = [], []
        for p, g_pi, g_vf in zip(params, pi_grads, vf_grads, strict=True):
            (critic if g_pi is None and g_vf is not None else actor).append(p)
        if not critic:
            raise ValueError("policy: no parameter is reached by the value only; A2CLSTM needs "
                             "a critic head of its own (value_net)")
        return actor, critic

    # ------------------------------------------------------------------ collection
    def collect_rollouts(self, env: VecEnv, callback: BaseCallback, n_steps: int) -> bool:
        """Step every sub-env ``n_steps`` times with the stochastic policy into the replay.

        :return: False when a callback asked to stop.
        """
        assert self._last_obs is not None and self._last_lstm_states is not None
        self.policy.set_training_mode(False)
        callback.on_rollout_start()
        for _ in range(n_steps):
            states = self._last_lstm_states
            with th.no_grad():
                obs_tensor = obs_as_tensor(self._last_obs, self.device)
                starts = th.as_tensor(self._last_episode_starts, dtype=th.float32,
                                      device=self.device)
                actions, _, _, new_states = self.policy(obs_tensor, states, starts)
            actions = actions.cpu().numpy()
            if self.exploration_noise > 0 and isinstance(self.action_space, spaces.Discrete):
                noisy = self._noise_rng.random(actions.shape[0]) < self.exploration_noise
                actions = np.where(noisy, self._noise_rng.integers(
                    0, self.action_space.n, size=actions.shape), actions)
            env_actions = actions
            if isinstance(self.action_space, spaces.Box):
                env_actions = np.clip(actions, self.action_space.low, self.action_space.high)
            new_obs, rewards, dones, infos = env.step(env_actions)
            self.num_timesteps += env.num_envs
            self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)

            callback.update_locals(locals())
            if not callback.on_step():
                return False

            next_obs, terminated = new_obs, np.zeros(env.num_envs, dtype=bool)
            done_idx = np.flatnonzero(dones)
            if done_idx.size:
                next_obs = new_obs.copy()
                for i in done_idx:
                    info = infos[i]
                    terminal = info.get("terminal_observation")
                    truncated = bool(info.get("TimeLimit.truncated", False))
                    if terminal is not None:
                        next_obs[i] = terminal
                    # A time-limit end is bootstrapped from V(terminal obs); a true end is not.
                    terminated[i] = not (truncated and terminal is not None)
                self._on_episodes_end(done_idx, infos, rewards)
            self._ep_returns += rewards
            self._ep_lengths += 1
            self._ep_returns[done_idx] = 0.0
            self._ep_lengths[done_idx] = 0

            self.replay_buffer.add(
                self._last_obs, next_obs, actions, rewards * self.reward_scale, terminated,
                dones,
                (states.pi[0].cpu().numpy(), states.pi[1].cpu().numpy()),
                (states.vf[0].cpu().numpy(), states.vf[1].cpu().numpy()))

            if done_idx.size:
                # The stored state of an episode's first step is zero (a fresh LSTM).
                keep = th.as_tensor(1.0 - dones.astype(np.float32), device=self.device)
                keep = keep.view(1, -1, 1)
                new_states = RNNStates(
                    (new_states.pi[0] * keep, new_states.pi[1] * keep),
                    (new_states.vf[0] * keep, new_states.vf[1] * keep))
            self._last_obs = new_obs
            self._last_episode_starts = dones
            self._last_lstm_states = new_states
        callback.on_rollout_end()
        return True

    def _on_episodes_end(self, done_idx: np.ndarray, infos: Any, rewards: np.ndarray) -> None:
        for i in done_idx:
            self._ep_return_buffer.append(float(self._ep_returns[i] + rewards[i]))
            self._ep_len_buffer.append(int(self._ep_lengths[i] + 1))
            info = infos[i]
            for key in EPISODE_INFO_KEYS:
                if key in info:
                    self._ep_info_buffers[key].append(float(info[key]))
        self._episode_num += int(done_idx.size)

    # ------------------------------------------------------------------ training
    def _n_gradient_steps(self) -> int:
        if self.gradient_steps > 0:
            return self.gradient_steps
        trained = self.batch_size * (self.segment_length - self.burn_in)
        return max(1, -(-self.train_freq * self.n_envs // trained))

    def _update_learning_rate(self, optimizers: Any = None) -> None:
        actor_lr = self.lr_schedule(self._current_progress_remaining)
        critic_lr = self.critic_lr_schedule(self._current_progress_remaining)
        groups = self.policy.optimizer.param_groups
        update_learning_rate(self.policy.optimizer, actor_lr)  # sets both groups ...
        groups[1]["lr"] = critic_lr  # ... then the critic's its own
        self.logger.record("train/actor_learning_rate", actor_lr)
        self.logger.record("train/critic_learning_rate", critic_lr)

    def batch_to_tensors(self, batch: SegmentBatch) -> dict[str, Any]:
        """Move a sampled batch to torch (the form :meth:`segment_losses` takes)."""
        dev = self.device
        as_t = lambda x: th.as_tensor(x, device=dev)  # noqa: E731
        return {
            "observations": as_t(batch.observations),
            "actions": as_t(batch.actions),
            "rewards": as_t(batch.rewards),
            "terminated": as_t(batch.terminated),
            "states": RNNStates((as_t(batch.pi_states[0]), as_t(batch.pi_states[1])),
                                (as_t(batch.vf_states[0]), as_t(batch.vf_states[1]))),
        }

    def segment_losses(self, observations: th.Tensor, actions: th.Tensor, rewards: th.Tensor,
                       terminated: th.Tensor, states: RNNStates) -> dict[str, th.Tensor]:
        """Losses of one batch of segments (paper §V-C).

        :param observations: ``(B, P + 1, *obs_shape)``.
        :param actions: ``(B, P, *action_shape)``; ``rewards``, ``terminated``: ``(B, P)``.
        :param states: stored ``RNNStates`` at each segment's first step,
            each ``(n_layers, B, hidden)``.
        :return: ``loss`` (to minimize), ``actor_loss``, ``critic_loss``, ``entropy``,
            ``advantage``, ``values``.
        """
        B, P = rewards.shape
        Pb = self.burn_in
        L = P - Pb

        def flat(x: th.Tensor) -> th.Tensor:
            # (B, n, ...) -> (B * n, ...), segment-major: the layout _process_sequence expects.
            return x.reshape(B * x.shape[1], *x.shape[2:])

        def zeros(n: int) -> th.Tensor:
            # A segment lies inside one episode: no state reset in the middle.
            return th.zeros(B * n, device=self.device)

        with th.no_grad():
            # Burn-in (§V-C): unroll the first P' steps from the stored state, no loss/gradient.
            if Pb > 0:
                _, _, _, start = self.policy(flat(observations[:, :Pb]), states, zeros(Pb))
                start = RNNStates((start.pi[0].detach(), start.pi[1].detach()),
                                  (start.vf[0].detach(), start.vf[1].detach()))
            else:
                start = states
            # Target critic V(o_{k+1}|w') over the whole segment from the stored state; entry
            # j is V(o_j) so the next-obs values of the trained steps are entries Pb+1 .. P.
            target_v = self.policy_target.predict_values(flat(observations), states.vf,
                                                         zeros(P + 1)).reshape(B, P + 1)
            td_target = self._n_step_target(rewards, terminated, target_v)

        act = flat(actions[:, Pb:])
        if isinstance(self.action_space, spaces.Discrete):
            act = act.long().flatten()
        values, log_prob, entropy = self.policy.evaluate_actions(
            flat(observations[:, Pb:P]), act, start, zeros(L))
        values = values.reshape(B, L)
        log_prob = log_prob.reshape(B, L)
        # Eq. (14): A = r + gamma V(o') - V(o); a constant for the actor (eq. 16).
        advantage = (td_target - values).detach()
        if self.normalize_advantage and advantage.numel() > 1:
            advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8)
        actor_loss = -(log_prob * advantage).mean()
        critic_loss = F.mse_loss(values, td_target)  # eq. (17) with the target critic
        entropy_mean = -log_prob.mean() if entropy is None else entropy.mean()
        loss = actor_loss - self.ent_coef * entropy_mean + self.vf_coef * critic_loss
        return {"loss": loss, "actor_loss": actor_loss, "critic_loss": critic_loss,
                "entropy": entropy_mean, "advantage": advantage, "values": values}

    def _n_step_target(self, rewards: th.Tensor, terminated: th.Tensor,
                       target_v: th.Tensor) -> th.Tensor:
        """``(B, P - P')`` TD targets of the trained steps k = P'..P-1 (eq. 14 for n = 1):
        ``sum_{i<m} gamma^i r_{k+i} + gamma^m V'(o_{k+m})``, ``m = min(n, P - k)``, cut (and
        not bootstrapped) at a true termination."""
        P = rewards.shape[1]
        k = th.arange(self.burn_in, P, device=rewards.device)
        ret = th.zeros(rewards.shape[0], k.numel(), device=rewards.device)
        alive = th.ones_like(ret)
        for i in range(min(self.n_step, P - self.burn_in)):
            j = k + i
            valid = (j < P).float()
            jc = j.clamp(max=P - 1)
            ret = ret + valid * alive * self.gamma ** i * rewards[:, jc]
            alive = alive * (1.0 - valid * terminated[:, jc])
        m = (k + self.n_step).clamp(max=P)  # index of the bootstrap observation o_{k+m}
        discount = self.gamma ** (m - k).float()
        return ret + alive * discount * target_v[:, m]

    def _soft_update(self) -> None:
        """w' <- tau w + (1 - tau) w' over the whole target copy (its value path is what the
        target critic evaluates; a shared trunk is part of it)."""
        polyak_update(self.policy.parameters(), self.policy_target.parameters(), self.tau)

    def train(self, gradient_steps: int) -> None:
        """Make ``gradient_steps`` updates on random segments of the replay."""
        self.policy.set_training_mode(True)
        self._update_learning_rate()
        opt = self.policy.optimizer
        for _ in range(gradient_steps):
            batch = self.replay_buffer.sample(self.batch_size, self.segment_length,
                                              self._segment_rng)
            out = self.segment_losses(**self.batch_to_tensors(batch))
            opt.zero_grad()
            out["loss"].backward()
            if self.max_grad_norm is not None:
                for group in opt.param_groups:
                    th.nn.utils.clip_grad_norm_(group["params"], self.max_grad_norm)
            opt.step()
            self._soft_update()
            self._n_updates += 1
            self.logger.record_mean("train/actor_loss", out["actor_loss"].item())
            self.logger.record_mean("train/critic_loss", out["critic_loss"].item())
            self.logger.record_mean("train/entropy", out["entropy"].item())
            self.logger.record_mean("train/advantage_mean", out["advantage"].mean().item())
            self.logger.record_mean("train/value_mean", out["values"].mean().item())
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")

    # ------------------------------------------------------------------ learn
    def _dump_logs(self) -> None:
        elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / elapsed)
        self.logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        if self._ep_return_buffer:
            self.logger.record("rollout/ep_rew_mean", safe_mean(self._ep_return_buffer))
            self.logger.record("rollout/ep_len_mean", safe_mean(self._ep_len_buffer))
        for key, tag in EPISODE_INFO_KEYS.items():
            if self._ep_info_buffers[key]:
                self.logger.record(tag, safe_mean(self._ep_info_buffers[key]))
        self.logger.record("rollout/buffer_transitions", self.replay_buffer.n_transitions)
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)

    def learn(
        self: SelfA2CLSTM,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "A2CLSTM",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfA2CLSTM:
        """Collect and train for ``total_timesteps`` timesteps (each VecEnv step adds
        ``n_envs``, i.e. one per UAV).

        :param total_timesteps: timesteps to run (UAV-steps).
        :param callback: SB3 callback(s), called every VecEnv step.
        :param log_interval: dump the logs every ``log_interval`` rounds of episodes (one round =
            ``n_envs`` finished trajectories, i.e. one horizon of the UAV envs); the logs are
            also dumped when ``learn`` ends.
        :param tb_log_name: name of the TensorBoard run.
        :param reset_num_timesteps: restart the timestep counter (and the env).
        :param progress_bar: show a tqdm/rich progress bar.
        """
        _positive_int("total_timesteps", total_timesteps, minimum=0)
        _positive_int("log_interval", log_interval)
        last_obs = self._last_obs
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if self._last_obs is not last_obs:
            # The env was reset: fresh LSTM states, fresh trajectory slots.
            self._last_lstm_states = self._zero_states(self.n_envs)
            self.replay_buffer.start_new_trajectories()
            self._ep_returns[:] = 0.0
            self._ep_lengths[:] = 0
        callback.on_training_start(locals(), globals())
        assert self.env is not None
        n_grad = self._n_gradient_steps()
        last_round = self._episode_num // self.n_envs
        dumped_at = -1
        while self.num_timesteps < total_timesteps:
            if not self.collect_rollouts(self.env, callback, self.train_freq):
                break
            if (self.num_timesteps >= self.learning_starts
                    and self.replay_buffer.n_segments(self.segment_length) > 0):
                self.train(n_grad)
            rounds = self._episode_num // self.n_envs
            if rounds - last_round >= log_interval:
                last_round = rounds
                self._dump_logs()
                dumped_at = self.num_timesteps
        if dumped_at != self.num_timesteps:
            self._dump_logs()
        callback.on_training_end()
        return self

    # ------------------------------------------------------------------ save / load
    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "policy_target", "_last_lstm_states",
                "_actor_params", "_critic_params"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer", "policy_target"], []

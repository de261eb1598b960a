"""DRQN baseline (paper ref. [3]) augmented with stored recurrent state and burn-in.

The paper compares its A2C-LSTM against "DRQN [3] ... augmented with state storing and
burn-in" (§VI). This is an SB3-style off-policy recurrent DQN on the same dual-energy trunk:

- **Sequence replay** (:class:`SequenceReplayBuffer`): the trajectory of every sub-env (one UAV
  of one physical env, parameter sharing) is kept in time order with, at each step, the LSTM
  ``(h, c)`` the acting network had *before* that step (the paper's transition
  ``(o, a, r, o', h, c)``, §V-A).
- **Segments with burn-in** (paper §V-C, R2D2-style): a batch of ``batch_size`` random segments
  of ``segment_length = P`` consecutive transitions of one sub-env, never crossing an episode
  boundary. Each starts from its stored state; the first ``burn_in = P'`` steps only unroll the
  network (no gradient, no loss) to refresh the state, and the TD loss is taken on steps
  ``P' .. P-1``.
- **TD target**: ``y_k = r_k + γ · (1 - terminated_k) · Q'(o_{k+1}, argmax)`` where ``Q'`` is
  the target network unrolled over the whole segment (plus its next observation) from the same
  stored state; with ``double_q`` the argmax comes from the online network (Double DQN), else
  from ``Q'`` itself. A time-limit truncation (our only episode end, DESIGN §3) bootstraps from
  the ``terminal_observation`` of the info dict; only a true termination stops it.
- **Target network**: every ``target_update_interval`` *gradient steps*,
  ``θ' ← τ θ + (1 - τ) θ'`` (Polyak). ``tau=1`` gives the classic hard copy every
  ``target_update_interval`` gradient steps; the default ``tau=0.005, interval=1`` is the soft
  update with the paper's τ (§VI-A).
- **ε-greedy**: ε falls linearly from ``exploration_initial_eps`` to ``exploration_final_eps``
  over the first ``exploration_fraction`` of ``total_timesteps``, per sub-env, drawn each step.
  The LSTM state advances on random actions too (the network runs every step).

TensorBoard tags (fixed): ``rollout/ep_rew_mean``, ``rollout/ep_len_mean``,
``rollout/ep_coverage_mean`` and ``rollout/ep_residual_energy_mean`` (from the infos'
``coverage_ratio`` / ``residual_energy_ratio`` at episode end), ``rollout/exploration_rate``,
``train/loss``, ``train/q_mean``, ``train/learning_rate``, ``train/n_updates``, ``time/fps``.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import LinearSchedule, polyak_update, safe_mean
from torch.nn import functional as F

from uavsb3.drqn.policies import DualEnergyQPolicy

__all__ = ["DRQN", "SequenceReplayBuffer", "SegmentBatch"]

SelfDRQN = TypeVar("SelfDRQN", bound="DRQN")


@dataclass
class SegmentBatch:
    """A batch of ``B`` replay segments of ``P`` transitions, time-major.

    :ivar observations: ``(P + 1, B, C, W, W)``: ``o_s .. o_{s+P}`` (the last is the next
        observation of the final transition: the terminal observation at an episode end).
    :ivar actions: ``(P, B)`` int64.
    :ivar rewards: ``(P, B)`` float32.
    :ivar bootstrap: ``(P, B)`` float32, 0 after a true termination, else 1.
    :ivar h0, c0: ``(L, B, 2H)`` the stored LSTM state before ``o_s``.
    :ivar starts: ``(B, 2)`` chronological row and sub-env index of each segment.
    """

    observations: th.Tensor
    actions: th.Tensor
    rewards: th.Tensor
    bootstrap: th.Tensor
    h0: th.Tensor
    c0: th.Tensor
    starts: np.ndarray


class SequenceReplayBuffer:
    """Time-major ring buffer of per-sub-env trajectories with the stored LSTM state.

    Row ``k`` (chronological; stored at ``k % capacity``) holds one transition for *every*
    sub-env. Each (row, sub-env) also carries an episode id, so a segment is valid iff its first
    and last rows have the same id (ids only change after an episode end) and its next
    observation exists (the following row, or the stored terminal observation).

    :param buffer_size: capacity in transitions (all sub-envs together).
    :param n_envs: number of sub-envs.
    :param obs_shape: shape of one observation.
    :param state_shape: ``(L, 2H)`` shape of one stored ``h`` (and ``c``).
    :param device: torch device of the sampled batches.
    """

    def __init__(self, buffer_size: int, n_envs: int, obs_shape: tuple[int, ...],
                 state_shape: tuple[int, int], device: th.device | str = "cpu"):
        self.n_envs = n_envs
        self.capacity = buffer_size // n_envs
        if self.capacity < 2:
            raise ValueError(f"buffer_size must hold at least 2 steps of all {n_envs} sub-envs "
                             f"(>= {2 * n_envs}), got {buffer_size}")
        self.device = th.device(device)
        cap = self.capacity
        self.observations = np.zeros((cap, n_envs, *obs_shape), dtype=np.float32)
        self.actions = np.zeros((cap, n_envs), dtype=np.int64)
        self.rewards = np.zeros((cap, n_envs), dtype=np.float32)
        self.dones = np.zeros((cap, n_envs), dtype=bool)
        self.terminated = np.zeros((cap, n_envs), dtype=bool)
        self.episode_ids = np.zeros((cap, n_envs), dtype=np.int64)
        self.h = np.zeros((cap, n_envs, *state_shape), dtype=np.float32)
        self.c = np.zeros((cap, n_envs, *state_shape), dtype=np.float32)
        #: Next observation of the final transition of an episode, keyed by (ring row, sub-env).
        self.terminal_obs: dict[tuple[int, int], np.ndarray] = {}
        #: Rows written so far (chronological count).
        self.n_rows = 0

    def __len__(self) -> int:
        """Transitions held."""
        return min(self.n_rows, self.capacity) * self.n_envs

    def add(self, obs: np.ndarray, actions: np.ndarray, rewards: np.ndarray, dones: np.ndarray,
            terminated: np.ndarray, terminal_obs: dict[int, np.ndarray], h: np.ndarray,
            c: np.ndarray, episode_ids: np.ndarray) -> None:
        """Append one row (one step of every sub-env).

        :param obs: ``(n_envs, *obs_shape)`` observations the actions were chosen on.
        :param actions, rewards: ``(n_envs,)``.
        :param dones: ``(n_envs,)`` the episode ended after this transition.
        :param terminated: ``(n_envs,)`` it ended by a true termination (no bootstrap).
        :param terminal_obs: sub-env → next observation, for every sub-env with ``dones``.
        :param h, c: ``(n_envs, L, 2H)`` LSTM state before this step.
        :param episode_ids: ``(n_envs,)`` episode id of this transition.
        """
        row = self.n_rows % self.capacity
        for env in np.flatnonzero(self.dones[row]) if self.n_rows >= self.capacity else ():
            self.terminal_obs.pop((row, int(env)), None)
        self.observations[row] = obs
        self.actions[row] = actions
        self.rewards[row] = rewards
        self.dones[row] = dones
        self.terminated[row] = terminated
        self.episode_ids[row] = episode_ids
        self.h[row] = h
        self.c[row] = c
        for env in np.flatnonzero(dones):
            if int(env) not in terminal_obs:
                raise ValueError(f"terminal_obs lacks sub-env {int(env)}, whose episode ended")
            self.terminal_obs[(row, int(env))] = np.asarray(terminal_obs[int(env)],
                                                            dtype=np.float32)
        self.n_rows += 1

    def _chrono(self) -> tuple[int, np.ndarray]:
        lo = max(0, self.n_rows - self.capacity)
        return lo, np.arange(lo, self.n_rows) % self.capacity

    def valid_starts(self, segment_length: int) -> np.ndarray:
        """``(N, 2)`` chronological start rows and sub-envs of every valid segment."""
        lo, ring = self._chrono()
        n_avail, p = len(ring), segment_length
        if n_avail < p:
            return np.zeros((0, 2), dtype=np.int64)
        ids = self.episode_ids[ring]
        dones = self.dones[ring]
        n_start = n_avail - p + 1
        same_episode = ids[:n_start] == ids[p - 1:]
        last_done = dones[p - 1:]
        # The next observation is, at an episode end, the stored terminal one, else the
        # following row's -- if that row exists (not for the newest row) and continues the same
        # episode (not when a new learn() call reset the env without an episode end).
        has_next = last_done.copy()
        has_next[:-1] |= ids[p:] == ids[p - 1:-1]
        rel, env = np.nonzero(same_episode & has_next)
        return np.stack([rel + lo, env], axis=1)

    def sample(self, batch_size: int, segment_length: int, rng: np.random.Generator
               ) -> SegmentBatch | None:
        """Uniform random valid segments (with replacement); ``None`` while there are none."""
        starts = self.valid_starts(segment_length)
        if len(starts) == 0:
            return None
        pick = starts[rng.integers(len(starts), size=batch_size)]
        return self.get_segments(pick, segment_length)

    def get_segments(self, starts: np.ndarray, segment_length: int) -> SegmentBatch:
        """The segments beginning at ``starts`` (``(B, 2)`` chronological row, sub-env)."""
        p = segment_length
        rows = starts[:, 0][None, :] + np.arange(p)[:, None]  # (P, B) chronological
        env = starts[:, 1]
        ring = rows % self.capacity
        obs = np.empty((p + 1, len(starts), *self.observations.shape[2:]), dtype=np.float32)
        obs[:p] = self.observations[ring, env[None, :]]
        last = ring[-1]
        for b, (r, e) in enumerate(zip(last, env, strict=True)):
            key = (int(r), int(e))
            obs[p, b] = (self.terminal_obs[key] if self.dones[r, e]
                         else self.observations[(r + 1) % self.capacity, e])
        first = ring[0]
        to = lambda a, dtype=th.float32: th.as_tensor(a, dtype=dtype, device=self.device)  # noqa: E731
        return SegmentBatch(
            observations=to(obs),
            actions=to(self.actions[ring, env[None, :]], th.int64),
            rewards=to(self.rewards[ring, env[None, :]]),
            bootstrap=to(1.0 - self.terminated[ring, env[None, :]]),
            h0=to(self.h[first, env].swapaxes(0, 1)),
            c0=to(self.c[first, env].swapaxes(0, 1)),
            starts=starts,
        )


class DRQN(BaseAlgorithm):
    """Deep Recurrent Q-Network with stored state and burn-in (paper ref. [3], §VI).

    :param policy: ``"DualEnergyCnnLstmPolicy"`` (the Q-policy on the dual-energy trunk) or a
        :class:`~uavsb3.drqn.policies.DualEnergyQPolicy` subclass.
    :param env: an SB3 ``VecEnv`` (e.g. :func:`uavsb3.envs.vec_env.make_vec_env`), one
        sub-env per UAV, ``Discrete`` actions.
    :param learning_rate: Adam learning rate (constant or schedule); default 1e-3, the paper's
        actor rate.
    :param buffer_size: replay capacity in transitions (all sub-envs together); each costs
        about 2.4 kB with the default obs and H = 64.
    :param learning_starts: transitions to collect before the first gradient step.
    :param batch_size: segments per gradient step (paper: 8).
    :param segment_length: P, transitions per segment (paper: 20).
    :param burn_in: P', leading transitions of a segment used only to refresh the state
        (paper: 5); ``0 <= burn_in < segment_length``.
    :param gamma: discount factor.
    :param tau: Polyak coefficient of the target update (1.0 = hard copy).
    :param target_update_interval: gradient steps between target updates.
    :param train_freq: env steps (of the whole VecEnv) between training rounds.
    :param gradient_steps: gradient steps per training round.
    :param double_q: Double DQN target (online argmax, target evaluation).
    :param exploration_fraction: fraction of ``total_timesteps`` over which ε decays.
    :param exploration_initial_eps: ε at the start.
    :param exploration_final_eps: ε after the decay.
    :param max_grad_norm: gradient clipping norm.
    :param stats_window_size: episodes averaged in the ``rollout/`` logs.
    :param tensorboard_log: TensorBoard log folder (None: off).
    :param policy_kwargs: extra policy arguments (``low_energy_threshold``, ``lstm_hidden_size``,
        ...).
    :param verbose: 0 silent, 1 training info.
    :param seed: seed of torch, numpy and the segment sampler.
    :param device: torch device.
    :param _init_setup_model: build the networks at construction (False when loading).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "DualEnergyCnnLstmPolicy": DualEnergyQPolicy,
    }
    policy: DualEnergyQPolicy

    def __init__(
        self,
        policy: str | type[DualEnergyQPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 1e-3,
        buffer_size: int = 100_000,
        learning_starts: int = 2_000,
        batch_size: int = 8,
        segment_length: int = 20,
        burn_in: int = 5,
        gamma: float = 0.99,
        tau: float = 0.005,
        target_update_interval: int = 1,
        train_freq: int = 1,
        gradient_steps: int = 1,
        double_q: bool = False,
        exploration_fraction: float = 0.3,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        max_grad_norm: float = 10.0,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if isinstance(policy, type) and not issubclass(policy, DualEnergyQPolicy):
            raise ValueError(f"policy must be 'DualEnergyCnnLstmPolicy' (the string alias of the "
                             f"Q-policy) or a DualEnergyQPolicy subclass, got {policy!r}")
        _check_int("buffer_size", buffer_size, 2)
        _check_int("learning_starts", learning_starts, 0)
        _check_int("batch_size", batch_size, 1)
        _check_int("segment_length", segment_length, 1)
        _check_int("burn_in", burn_in, 0)
        if burn_in >= segment_length:
            raise ValueError(f"burn_in must be < segment_length={segment_length} (at least one "
                             f"trained step per segment), got {burn_in}")
        _check_int("target_update_interval", target_update_interval, 1)
        _check_int("train_freq", train_freq, 1)
        _check_int("gradient_steps", gradient_steps, 0)
        for name, val in (("gamma", gamma), ("tau", tau), ("exploration_fraction",
                          exploration_fraction), ("exploration_initial_eps",
                          exploration_initial_eps), ("exploration_final_eps",
                          exploration_final_eps)):
            if isinstance(val, bool) or not isinstance(val, int | float) or not 0 <= val <= 1:
                raise ValueError(f"{name} must be a number in [0, 1], got {val!r}")
        if tau == 0:
            raise ValueError("tau must be in (0, 1] (0 would never update the target), got 0")
        if exploration_fraction == 0:
            raise ValueError("exploration_fraction must be in (0, 1], got 0")
        if not isinstance(max_grad_norm, int | float) or max_grad_norm <= 0:
            raise ValueError(f"max_grad_norm must be > 0, got {max_grad_norm!r}")
        super().__init__(
            policy,
            env,
            learning_rate,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            support_multi_env=True,
            monitor_wrapper=True,
            seed=seed,
            supported_action_spaces=(spaces.Discrete,),
        )
        self.buffer_size = buffer_size
        self.learning_starts = learning_starts
        self.batch_size = batch_size
        self.segment_length = segment_length
        self.burn_in = burn_in
        self.gamma = float(gamma)
        self.tau = float(tau)
        self.target_update_interval = target_update_interval
        self.train_freq = train_freq
        self.gradient_steps = gradient_steps
        self.double_q = bool(double_q)
        self.exploration_fraction = float(exploration_fraction)
        self.exploration_initial_eps = float(exploration_initial_eps)
        self.exploration_final_eps = float(exploration_final_eps)
        self.max_grad_norm = float(max_grad_norm)
        self.exploration_rate = self.exploration_initial_eps
        self._n_updates = 0
        self._n_grad_steps_since_target = 0
        self._episode_num = 0
        self._n_logged_episode_ends = 0
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ setup
    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.set_random_seed(self.seed)
        self._rng = np.random.default_rng(self.seed)
        self.exploration_schedule = LinearSchedule(self.exploration_initial_eps,
                                                   self.exploration_final_eps,
                                                   self.exploration_fraction)
        self.policy = self.policy_class(self.observation_space, self.action_space,
                                        self.lr_schedule, **self.policy_kwargs)
        self.policy = self.policy.to(self.device)
        state_shape = (self.policy.n_lstm_layers, 2 * self.policy.lstm_hidden_size)
        self.replay_buffer = SequenceReplayBuffer(self.buffer_size, self.n_envs,
                                                  self.observation_space.shape, state_shape,
                                                  self.device)
        self._last_lstm_states: tuple[th.Tensor, th.Tensor] | None = None
        self._live_episode_ids: np.ndarray | None = None
        self._next_episode_id = 0
        self._ep_returns = np.zeros(self.n_envs)
        self._ep_lengths = np.zeros(self.n_envs, dtype=np.int64)
        self._ep_coverage: deque[float] = deque(maxlen=self._stats_window_size)
        self._ep_residual: deque[float] = deque(maxlen=self._stats_window_size)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_last_lstm_states", "_rng",
                "_live_episode_ids", "_ep_returns", "_ep_lengths", "_ep_coverage",
                "_ep_residual", "_next_episode_id"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer"], []

    # ------------------------------------------------------------------ acting
    def _epsilon_greedy(self, q: np.ndarray, eps: float) -> np.ndarray:
        actions = q.argmax(axis=1)
        explore = self._rng.random(len(actions)) < eps
        if explore.any():
            actions[explore] = self._rng.integers(self.action_space.n, size=int(explore.sum()))
        return actions

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions and the next LSTM state, like sb3-contrib's recurrent models.

        :param observation: ``(n, C, W, W)`` (or one ``(C, W, W)``).
        :param state: ``(h, c)``, each ``(L, n, 2H)``; ``None`` = zeros (episode start).
        :param episode_start: ``(n,)`` bool, True where a new episode starts (state reset).
        :param deterministic: greedy when True; else ε-greedy with the current ε.
        :return: ``(actions, (h, c))``.
        """
        actions, new_state, q = self.policy.predict_with_state(observation, state, episode_start)
        if not deterministic:
            vectorized = np.ndim(actions) > 0
            actions = self._epsilon_greedy(np.atleast_2d(q), self.exploration_rate)
            if not vectorized:
                actions = actions[0]
        return actions, new_state

    def _reset_rollout_state(self) -> None:
        self._last_lstm_states = self.policy.initial_state(self.n_envs)
        self._live_episode_ids = np.arange(self._next_episode_id,
                                           self._next_episode_id + self.n_envs)
        self._next_episode_id += self.n_envs
        self._ep_returns[:] = 0.0
        self._ep_lengths[:] = 0

    def collect_rollouts(self, callback: BaseCallback, n_steps: int) -> bool:
        """Step the VecEnv ``n_steps`` times, storing every transition; False to stop."""
        self.policy.set_training_mode(False)
        callback.on_rollout_start()
        h, c = self._last_lstm_states
        for _ in range(n_steps):
            starts = th.as_tensor(self._last_episode_starts, dtype=th.float32,
                                  device=self.device).view(1, -1, 1)
            # The state stored with a transition is the one the network consumed: zeroed at an
            # episode start, so a segment starting there starts from zeros.
            h, c = (1.0 - starts) * h, (1.0 - starts) * c
            obs = self._last_obs
            with th.no_grad():
                q, (h_new, c_new) = self.policy.q_net(
                    th.as_tensor(obs, device=self.device)[None], (h, c))
            actions = self._epsilon_greedy(q[0].cpu().numpy(), self.exploration_rate)
            new_obs, rewards, dones, infos = self.env.step(actions)
            self.num_timesteps += self.n_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            terminal_obs, terminated = {}, np.zeros(self.n_envs, dtype=bool)
            for i in np.flatnonzero(dones):
                info = infos[i]
                terminal_obs[int(i)] = info["terminal_observation"]
                terminated[i] = not info.get("TimeLimit.truncated", False)
            self.replay_buffer.add(obs, actions, rewards, dones, terminated, terminal_obs,
                                   h.swapaxes(0, 1).cpu().numpy(), c.swapaxes(0, 1).cpu().numpy(),
                                   self._live_episode_ids)
            self._track_episodes(rewards, dones, infos)
            self._last_obs = new_obs
            self._last_episode_starts = dones
            h, c = h_new, c_new
            self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)
            self.exploration_rate = self.exploration_schedule(self._current_progress_remaining)
        self._last_lstm_states = (h, c)
        callback.on_rollout_end()
        return True

    def _track_episodes(self, rewards: np.ndarray, dones: np.ndarray, infos: Any) -> None:
        self._ep_returns += rewards
        self._ep_lengths += 1
        done_idx = np.flatnonzero(dones)
        for i in done_idx:
            info = infos[i]
            self.ep_info_buffer.append({"r": float(self._ep_returns[i]),
                                        "l": int(self._ep_lengths[i])})
            if "coverage_ratio" in info:
                self._ep_coverage.append(float(info["coverage_ratio"]))
            if "residual_energy_ratio" in info:
                self._ep_residual.append(float(info["residual_energy_ratio"]))
        if len(done_idx):
            self._ep_returns[done_idx] = 0.0
            self._ep_lengths[done_idx] = 0
            self._live_episode_ids[done_idx] = self._next_episode_id + np.arange(len(done_idx))
            self._next_episode_id += len(done_idx)
            self._episode_num += len(done_idx)

    # ------------------------------------------------------------------ training
    def segment_loss(self, batch: SegmentBatch) -> tuple[th.Tensor, th.Tensor]:
        """TD loss of a batch of segments (trained steps ``burn_in .. P-1`` only).

        :return: the Huber loss and the online Q-values of the taken actions, ``(P - P', B)``.
        """
        p, pb = self.segment_length, self.burn_in
        q_net, q_target = self.policy.q_net, self.policy.q_net_target
        state0 = (batch.h0, batch.c0)
        with th.no_grad():
            # Burn-in: unroll the online net from the stored state; no loss, no gradient.
            state = q_net(batch.observations[:pb], state0)[1] if pb > 0 else state0
            # The target net sees the whole segment from the same stored state.
            q_next_target = q_target(batch.observations, state0)[0][pb + 1:]  # (P - P', B, A)
        q_online = q_net(batch.observations[pb:], state)[0]  # (P - P' + 1, B, A)
        q_sa = q_online[:-1].gather(2, batch.actions[pb:, :, None])[..., 0]
        with th.no_grad():
            if self.double_q:
                best = q_online[1:].argmax(dim=2, keepdim=True)
                q_next = q_next_target.gather(2, best)[..., 0]
            else:
                q_next = q_next_target.max(dim=2).values
            target = batch.rewards[pb:p] + self.gamma * batch.bootstrap[pb:p] * q_next
        return F.smooth_l1_loss(q_sa, target), q_sa

    def train(self, gradient_steps: int, batch_size: int) -> None:
        """Run ``gradient_steps`` updates on random segments, then the target updates."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        losses, q_means = [], []
        for _ in range(gradient_steps):
            batch = self.replay_buffer.sample(batch_size, self.segment_length, self._rng)
            if batch is None:
                break
            loss, q_sa = self.segment_loss(batch)
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.q_net.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
            self._n_updates += 1
            losses.append(loss.item())
            q_means.append(q_sa.mean().item())
            self._n_grad_steps_since_target += 1
            if self._n_grad_steps_since_target >= self.target_update_interval:
                self.update_target()
        if losses:
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            self.logger.record("train/loss", float(np.mean(losses)))
            self.logger.record("train/q_mean", float(np.mean(q_means)))

    def update_target(self) -> None:
        """``θ' ← τ θ + (1 - τ) θ'`` over the parameters (a hard copy when τ = 1)."""
        with th.no_grad():
            polyak_update(self.policy.q_net.parameters(), self.policy.q_net_target.parameters(),
                          self.tau)
        self._n_grad_steps_since_target = 0

    # ------------------------------------------------------------------ learn
    def learn(
        self: SelfDRQN,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "DRQN",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfDRQN:
        """Collect and train for ``total_timesteps`` transitions (all sub-envs together).

        :param total_timesteps: transitions to collect (a VecEnv step counts ``n_envs``).
        :param callback: SB3 callback(s), called every VecEnv step.
        :param log_interval: dump the logs every ``log_interval`` VecEnv steps at which some
            episode ended (and once at the end).
        :param tb_log_name: TensorBoard run name.
        :param reset_num_timesteps: restart the step counter (and the env).
        :param progress_bar: show a tqdm/rich progress bar.
        """
        if not isinstance(log_interval, int) or log_interval < 1:
            raise ValueError(f"log_interval must be a positive int, got {log_interval!r}")
        reset_env = reset_num_timesteps or self._last_obs is None
        total_timesteps, callback = self._setup_learn(total_timesteps, callback,
                                                      reset_num_timesteps, tb_log_name,
                                                      progress_bar)
        if reset_env or self._last_lstm_states is None:
            self._reset_rollout_state()
        callback.on_training_start(locals(), globals())
        end_events, dumped_at = 0, self.num_timesteps
        while self.num_timesteps < total_timesteps:
            before = self._episode_num
            if not self.collect_rollouts(callback, self.train_freq):
                break
            if self.num_timesteps >= self.learning_starts and self.gradient_steps > 0:
                self.train(self.gradient_steps, self.batch_size)
            if self._episode_num > before:
                end_events += 1
                if end_events % log_interval == 0:
                    self._dump_logs()
                    dumped_at = self.num_timesteps
        if self.num_timesteps > dumped_at:
            self._dump_logs()
        callback.on_training_end()
        return self

    def _dump_logs(self) -> None:
        elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / elapsed)
        self.logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        if len(self.ep_info_buffer) > 0:
            self.logger.record("rollout/ep_rew_mean",
                               safe_mean([ep["r"] for ep in self.ep_info_buffer]))
            self.logger.record("rollout/ep_len_mean",
                               safe_mean([ep["l"] for ep in self.ep_info_buffer]))
        if self._ep_coverage:
            self.logger.record("rollout/ep_coverage_mean", float(np.mean(self._ep_coverage)))
        if self._ep_residual:
            self.logger.record("rollout/ep_residual_energy_mean",
                               float(np.mean(self._ep_residual)))
        self.logger.record("rollout/exploration_rate", self.exploration_rate)
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)


def _check_int(name: str, value: Any, lo: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < lo:
        raise ValueError(f"{name} must be an int >= {lo}, got {value!r}")

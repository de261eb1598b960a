"""``RecurrentOffPolicyAlgorithm``: what A2C-LSTM and DRQN share.

Both are off-policy learners of a recurrent network, parameter-shared over the sub-envs of a
VecEnv (one UAV each), trained from a replay of whole per-sub-env trajectories with the
recurrent state stored at every step, on random fixed-length segments whose first ``burn_in``
steps only refresh the state (paper §V-A/§V-C, R2D2). This base class holds all of it:

- the replay (:class:`~uavsb3.algorithms.recurrent.buffers.TrajectoryReplayBuffer`) and its
  saving / loading (:meth:`save_replay_buffer`, :meth:`load_replay_buffer`, the SB3
  ``OffPolicyAlgorithm`` convention);
- collection (:meth:`collect_rollouts`): one forward per VecEnv step through the subclass's
  :meth:`_collect_actions`, the recurrent state kept as tensors, zeroed at episode starts, the
  action masks of every step read from the env (``env.action_masks()`` or
  ``env_method("action_masks")``, as sb3-contrib's ``get_action_masks``) when ``use_masks``;
- segment sampling (:meth:`sample_segments`), the replay ratio (``gradient_steps=-1``);
- episode/info tracking and logging under fixed tag names (:data:`EPISODE_INFO_KEYS`);
- ``learn`` (with SB3's ``progress_bar=True``) and ``predict(..., action_masks=None)``.

A subclass provides its networks (:meth:`_build_networks`), the shapes of its stored states
(:meth:`_state_shapes`), acting (:meth:`_collect_actions`) and its losses (:meth:`train`).
"""

from __future__ import annotations

import inspect
import pickle
import sys
import time
import warnings
from collections import deque
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.save_util import load_from_pkl
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import safe_mean
from stable_baselines3.common.vec_env import VecEnv

from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
from uavsb3.core.io import atomic_write

__all__ = ["RecurrentOffPolicyAlgorithm", "EPISODE_INFO_KEYS", "env_action_masks",
           "env_offers_masks", "takes_action_masks"]

SelfRecurrentOffPolicy = TypeVar("SelfRecurrentOffPolicy", bound="RecurrentOffPolicyAlgorithm")

#: Episode-end info keys logged as ``rollout/ep_<name>_mean`` (docs/obs.md §10 metrics).
EPISODE_INFO_KEYS = {
    "coverage_ratio": "rollout/ep_coverage_mean",
    "residual_energy_ratio": "rollout/ep_residual_energy_mean",
    "share_serve": "rollout/ep_share_serve_mean",
    "share_charge": "rollout/ep_share_charge_mean",
    "share_fly": "rollout/ep_share_fly_mean",
    "share_rest": "rollout/ep_share_rest_mean",
}

States = tuple[th.Tensor, ...]


def positive_int(name: str, value: Any, minimum: int = 1) -> int:
    """``value`` as an int, or a ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def fraction(name: str, value: Any, lo_open: bool = False) -> float:
    """``value`` in ``[0, 1]`` (``(0, 1]`` with ``lo_open``), or a ``ValueError``."""
    ok = isinstance(value, (int, float, np.floating)) and not isinstance(value, bool)
    if not ok or not (0.0 < value <= 1.0 if lo_open else 0.0 <= value <= 1.0):
        raise ValueError(f"{name}: expected a number in {'(0' if lo_open else '[0'}, 1], "
                         f"got {value!r}")
    return float(value)


def takes_action_masks(method: Any) -> bool:
    """Whether a callable (a policy's ``forward``, ``predict``, ...) has an ``action_masks``
    keyword."""
    try:
        return "action_masks" in inspect.signature(method).parameters
    except (TypeError, ValueError):
        return False


def env_offers_masks(env: VecEnv | None) -> bool:
    """Whether ``env`` answers ``action_masks`` (sb3-contrib's ``is_masking_supported``)."""
    if env is None:
        return False
    try:
        return bool(env.has_attr("action_masks"))
    except (AttributeError, NotImplementedError):
        return False


def env_action_masks(env: VecEnv, n_actions: int) -> np.ndarray:
    """``(num_envs, n_actions)`` bool masks of the state each latest observation was taken in.

    Reads ``env.action_masks()`` in one call where the VecEnv has it (the UAV backends), else
    stacks ``env.env_method("action_masks")`` (sb3-contrib's ``get_action_masks``).
    """
    direct = getattr(env, "action_masks", None)
    masks = np.asarray(direct() if callable(direct) else np.stack(env.env_method("action_masks")),
                       dtype=bool)
    if masks.shape != (env.num_envs, n_actions):
        raise ValueError(f"action_masks: expected shape ({env.num_envs}, {n_actions}) from the "
                         f"env, got {masks.shape}")
    return masks


class RecurrentOffPolicyAlgorithm(BaseAlgorithm):
    """Base of the recurrent off-policy algorithms (replay of trajectories with stored states,
    burn-in segments, masked collection, logging, ``learn``).

    :param policy: the policy class or alias.
    :param env: the environment (a VecEnv whose sub-envs are the UAVs, or a gym env / id).
    :param learning_rate: learning rate (constant or schedule of the remaining progress).
    :param buffer_size: replay capacity; in trajectories unless the subclass's
        :meth:`_replay_slots` says otherwise.
    :param trajectory_length: transitions per stored trajectory; ``None`` takes the env's
        ``config.horizon`` (the UAV envs), else 1000. Longer episodes continue in a new slot.
    :param batch_size: segments per gradient step B.
    :param segment_length: transitions per segment P.
    :param burn_in: leading transitions of a segment only unrolled to refresh the state, P';
        ``0 <= burn_in < segment_length``.
    :param learning_starts: timesteps (UAV-steps) to collect before the first update.
    :param train_freq: VecEnv steps (slots) between two rounds of updates.
    :param gradient_steps: gradient steps per round; ``-1``: replay ratio one, i.e.
        ``ceil(train_freq * n_envs / (batch_size * (segment_length - burn_in)))``.
    :param gamma: discount factor.
    :param tau: soft update coefficient of the target network.
    :param reward_scale: rewards are multiplied by this before they are stored.
    :param use_masks: collect, store and apply the env's action masks. ``None`` (default):
        whenever the env offers them (``env.has_attr("action_masks")``) and the policy takes
        them; ``False`` runs the unmasked (penalty) form.
    :param stats_window_size: episodes averaged in the ``rollout/`` logs.
    :param tensorboard_log: TensorBoard log folder (None: no TensorBoard).
    :param policy_kwargs: keyword arguments of the policy.
    :param verbose: 0 silent, 1 info (logs to stdout), 2 debug.
    :param seed: seed of the pseudo-random generators.
    :param device: torch device.
    :param supported_action_spaces: action spaces the subclass supports.
    """

    replay_buffer: TrajectoryReplayBuffer
    #: ``learn``'s default ``log_interval`` (rounds of episodes between two log dumps)
    default_log_interval: ClassVar[int] = 1

    def __init__(
        self,
        policy: str | type,
        env: GymEnv | str | None,
        learning_rate: float | Schedule,
        *,
        buffer_size: int,
        trajectory_length: int | None,
        batch_size: int,
        segment_length: int,
        burn_in: int,
        learning_starts: int,
        train_freq: int,
        gradient_steps: int,
        gamma: float,
        tau: float,
        reward_scale: float = 1.0,
        use_masks: bool | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        supported_action_spaces: tuple[type[spaces.Space], ...] = (spaces.Discrete,),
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
            supported_action_spaces=supported_action_spaces,
        )
        self.buffer_size = positive_int("buffer_size", buffer_size)
        self.trajectory_length = (None if trajectory_length is None
                                  else positive_int("trajectory_length", trajectory_length))
        self.batch_size = positive_int("batch_size", batch_size)
        self.segment_length = positive_int("segment_length", segment_length)
        self.burn_in = positive_int("burn_in", burn_in, minimum=0)
        if self.burn_in >= self.segment_length:
            raise ValueError(f"burn_in: expected 0 <= burn_in < segment_length "
                             f"({self.segment_length}), got {burn_in!r}")
        self.learning_starts = positive_int("learning_starts", learning_starts, minimum=0)
        self.train_freq = positive_int("train_freq", train_freq)
        if gradient_steps != -1:
            positive_int("gradient_steps", gradient_steps, minimum=0)
        self.gradient_steps = int(gradient_steps)
        self.gamma = fraction("gamma", gamma)
        self.tau = fraction("tau", tau, lo_open=True)
        if (isinstance(reward_scale, bool) or not isinstance(reward_scale, (int, float))
                or not reward_scale > 0):
            raise ValueError(f"reward_scale: expected a number > 0, got {reward_scale!r}")
        self.reward_scale = float(reward_scale)
        if use_masks is not None and not isinstance(use_masks, (bool, np.bool_)):
            raise ValueError(f"use_masks: expected True, False or None, got {use_masks!r}")
        self.use_masks = use_masks
        self._last_lstm_states: States | None = None
        self._last_masks: np.ndarray | None = None
        self._n_updates = 0

    # ------------------------------------------------------------------ subclass hooks
    def _build_networks(self) -> None:
        """Build ``self.policy`` (and targets, optimizers)."""
        raise NotImplementedError

    def _state_shapes(self) -> list[tuple[int, int]]:
        """``(n_layers, hidden)`` of each recurrent state array stored in the replay."""
        raise NotImplementedError

    def _flatten_states(self, states: Any) -> States:
        """The subclass's recurrent state (e.g. ``RNNStates``) as the flat tuple of tensors
        stored in the replay, in ``_state_shapes`` order."""
        return tuple(states)

    def _unflatten_states(self, flat: States) -> Any:
        """Inverse of :meth:`_flatten_states`."""
        return tuple(flat)

    def _policy_takes_masks(self) -> bool:
        """Whether the policy applies action masks."""
        return True

    def _collect_actions(self, obs: th.Tensor, states: States, action_masks: th.Tensor | None
                         ) -> tuple[np.ndarray, States]:
        """Actions of one VecEnv step (one forward of the network) and the next states.

        :param obs: ``(n_envs, *obs_shape)``.
        :param states: the input states (zero at an episode start), each
            ``(n_layers, n_envs, hidden)``.
        :param action_masks: ``(n_envs, n_actions)`` bool, or ``None`` without masks.
        """
        raise NotImplementedError

    def train(self, gradient_steps: int, batch_size: int | None = None) -> None:
        """Make ``gradient_steps`` updates on segments of the replay (the subclass's losses)."""
        raise NotImplementedError

    def _on_collect_step(self) -> None:
        """Called after every VecEnv step of collection (e.g. an exploration schedule)."""

    def _record_extra_logs(self) -> None:
        """Record the subclass's own ``rollout/`` values before a dump."""

    def _replay_slots(self) -> int:
        """Trajectory slots of the replay (``buffer_size`` counts trajectories here)."""
        return self.buffer_size

    # ------------------------------------------------------------------ setup
    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.set_random_seed(self.seed)
        self._segment_rng = np.random.default_rng(self.seed)
        self._build_networks()
        if self.trajectory_length is None:
            self.trajectory_length = self._env_horizon()
        self.use_masks = self._resolve_use_masks(self.use_masks)
        self.replay_buffer = self._make_replay_buffer()
        self._last_lstm_states = self._zero_states(self.n_envs)
        self._ep_returns = np.zeros(self.n_envs, dtype=np.float64)
        self._ep_lengths = np.zeros(self.n_envs, dtype=np.int64)
        self._ep_return_buffer: deque[float] = deque(maxlen=self._stats_window_size)
        self._ep_len_buffer: deque[int] = deque(maxlen=self._stats_window_size)
        self._ep_info_buffers: dict[str, deque[float]] = {
            k: deque(maxlen=self._stats_window_size) for k in EPISODE_INFO_KEYS}

    def _make_replay_buffer(self) -> TrajectoryReplayBuffer:
        n_masks = int(self.action_space.n) if self.use_masks else None
        return TrajectoryReplayBuffer(self._replay_slots(), self.trajectory_length,
                                      self.observation_space, self.action_space,
                                      self._state_shapes(), self.n_envs, n_action_masks=n_masks)

    def _resolve_use_masks(self, use_masks: bool | None) -> bool:
        if self.env is None:
            return bool(use_masks)  # loading without an env: the saved choice
        offered = env_offers_masks(self.env)
        takes = self._policy_takes_masks()
        if use_masks is None:
            if offered and not takes:
                warnings.warn(f"use_masks: the env offers action masks but "
                              f"{type(self.policy).__name__} takes none, so they are not used "
                              f"(pass a Maskable* policy, or use_masks=False to silence this)",
                              stacklevel=3)
            return bool(offered and takes)
        if use_masks:
            if not isinstance(self.action_space, spaces.Discrete):
                raise ValueError(f"use_masks: masks need a Discrete action space, got "
                                 f"{self.action_space!r}")
            if not offered:
                raise ValueError("use_masks=True: the env offers no action masks "
                                 "(env.has_attr('action_masks') is False)")
            if not takes:
                raise ValueError(f"use_masks=True: {type(self.policy).__name__} takes no "
                                 f"action_masks (use a Maskable* policy, "
                                 f"uavsb3.policies.masking)")
        return bool(use_masks)

    def _env_horizon(self) -> int:
        if self.env is not None:
            try:
                config = self.env.get_attr("config", indices=[0])[0]
                return positive_int("horizon", config.horizon)
            except (AttributeError, IndexError, ValueError, TypeError):
                pass
        return 1000

    def _zero_states(self, n: int) -> Any:
        """Zero recurrent states for ``n`` sub-envs (in the subclass's form)."""
        return self._unflatten_states(tuple(
            th.zeros((layers, n, hidden), device=self.device)
            for layers, hidden in self._state_shapes()))

    # ------------------------------------------------------------------ collection
    def _env_masks(self, env: VecEnv) -> np.ndarray | None:
        return env_action_masks(env, int(self.action_space.n)) if self.use_masks else None

    def collect_rollouts(self, env: VecEnv, callback: BaseCallback, n_steps: int) -> bool:
        """Step every sub-env ``n_steps`` times into the replay (one forward per step).

        :return: False when a callback asked to stop.
        """
        assert self._last_obs is not None and self._last_lstm_states is not None
        self.policy.set_training_mode(False)
        callback.on_rollout_start()
        n = env.num_envs
        for _ in range(n_steps):
            states = self._last_lstm_states
            masks = self._last_masks
            with th.no_grad():
                obs_t = th.as_tensor(self._last_obs, device=self.device)
                masks_t = None if masks is None else th.as_tensor(masks, device=self.device)
                actions, new_states = self._collect_actions(obs_t, states, masks_t)
            env_actions = actions
            if isinstance(self.action_space, spaces.Box):
                env_actions = np.clip(actions, self.action_space.low, self.action_space.high)
            new_obs, rewards, dones, infos = env.step(env_actions)
            self.num_timesteps += n
            self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)

            callback.update_locals(locals())
            if not callback.on_step():
                return False

            new_masks = self._env_masks(env)
            next_obs, next_masks = new_obs, new_masks
            terminated = np.zeros(n, dtype=bool)
            done_idx = np.flatnonzero(dones)
            if done_idx.size:
                next_obs = new_obs.copy()
                if new_masks is not None:
                    # The masks of a terminal observation are unknown (the env has reset).
                    next_masks = new_masks.copy()
                    next_masks[done_idx] = True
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
                dones, [s.cpu() for s in self._flatten_states(states)], masks, next_masks)

            if done_idx.size:
                # The stored state of an episode's first step is zero (a fresh LSTM).
                keep = th.as_tensor(~dones, dtype=th.float32, device=self.device).view(1, -1, 1)
                new_states = self._unflatten_states(
                    tuple(s * keep for s in self._flatten_states(new_states)))
            self._last_obs = new_obs
            self._last_masks = new_masks
            self._last_episode_starts = dones
            self._last_lstm_states = new_states
            self._on_collect_step()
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

    # ------------------------------------------------------------------ training helpers
    def _n_gradient_steps(self) -> int:
        if self.gradient_steps >= 0:
            return self.gradient_steps
        trained = self.batch_size * (self.segment_length - self.burn_in)
        return max(1, -(-self.train_freq * self.n_envs // trained))

    def sample_segments(self, batch_size: int | None = None):
        """``batch_size`` (default ``self.batch_size``) random segments of the replay."""
        return self.replay_buffer.sample(batch_size or self.batch_size, self.segment_length,
                                         self._segment_rng)

    # ------------------------------------------------------------------ acting
    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        action_masks: np.ndarray | None = None,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions and the next recurrent state (sb3-contrib's recurrent ``predict``).

        :param observation: ``(n, *obs_shape)`` (or one observation).
        :param state: the recurrent state; ``None``: zeros (episode start).
        :param episode_start: ``(n,)`` bool, reset the state there.
        :param deterministic: argmax instead of sampling.
        :param action_masks: ``(n, n_actions)`` bool, ``True`` = valid; ``None``: no mask.
        """
        if action_masks is None:
            return self.policy.predict(observation, state, episode_start, deterministic)
        if not takes_action_masks(self.policy.predict):
            raise ValueError(f"action_masks: {type(self.policy).__name__}.predict takes no "
                             f"masks (use a Maskable* policy, uavsb3.policies.masking)")
        return self.policy.predict(observation, state, episode_start, deterministic,
                                   action_masks=action_masks)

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
        self._record_extra_logs()
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)

    def learn(
        self: SelfRecurrentOffPolicy,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int | None = None,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRecurrentOffPolicy:
        """Collect and train for ``total_timesteps`` timesteps (each VecEnv step adds
        ``n_envs``, i.e. one per UAV).

        :param total_timesteps: timesteps to run (UAV-steps).
        :param callback: SB3 callback(s), called every VecEnv step.
        :param log_interval: dump the logs every ``log_interval`` rounds of episodes (one round =
            ``n_envs`` finished trajectories, i.e. one horizon of the UAV envs); the logs are
            also dumped when ``learn`` ends. ``None``: the class's ``default_log_interval``
            (A2CLSTM 1, DRQN 4).
        :param tb_log_name: name of the TensorBoard run (``None``: the class name).
        :param reset_num_timesteps: restart the timestep counter (and the env).
        :param progress_bar: show a tqdm/rich progress bar (SB3's ``ProgressBarCallback``).
        """
        log_interval = self.default_log_interval if log_interval is None else log_interval
        tb_log_name = type(self).__name__ if tb_log_name is None else tb_log_name
        positive_int("total_timesteps", total_timesteps, minimum=0)
        positive_int("log_interval", log_interval)
        last_obs = self._last_obs
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        assert self.env is not None
        if self._last_obs is not last_obs or self._last_lstm_states is None:
            # The env was reset: fresh recurrent states, fresh trajectory slots.
            self._last_lstm_states = self._zero_states(self.n_envs)
            self.replay_buffer.start_new_trajectories()
            self._ep_returns[:] = 0.0
            self._ep_lengths[:] = 0
        self._last_masks = self._env_masks(self.env)
        callback.on_training_start(locals(), globals())
        n_grad = self._n_gradient_steps()
        last_round = self._episode_num // self.n_envs
        dumped_at = -1
        while self.num_timesteps < total_timesteps:
            if not self.collect_rollouts(self.env, callback, self.train_freq):
                break
            if (n_grad > 0 and self.num_timesteps >= self.learning_starts
                    and self.replay_buffer.n_segments(self.segment_length) > 0):
                self.train(n_grad, self.batch_size)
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
        return [*super()._excluded_save_params(), "_last_lstm_states", "_last_masks",
                "_ep_returns", "_ep_lengths", "_ep_return_buffer", "_ep_len_buffer",
                "_ep_info_buffers"]

    def save_replay_buffer(self, path: str | Path) -> Path:
        """Pickle the replay to ``path`` (SB3 ``OffPolicyAlgorithm`` convention: ``.pkl`` is
        appended when the path has no suffix), atomically (:func:`uavsb3.core.io.atomic_write`: a
        kill mid-save leaves the previous file intact). Returns the path written."""
        path = Path(path)
        if not path.suffix:
            path = path.with_suffix(".pkl")
        with atomic_write(path, "wb") as fh:
            pickle.dump(self.replay_buffer, fh, protocol=pickle.HIGHEST_PROTOCOL)
        return path

    def load_replay_buffer(self, path: str | Path) -> None:
        """Load a replay saved by :meth:`save_replay_buffer` into this model.

        The sub-envs' unfinished trajectories of the saved run are closed at the next
        ``learn`` that resets the env (a resumed run starts fresh trajectories).

        :raises ValueError: when the replay does not fit this model (sub-envs, observation
            shape, stored states, masks).
        """
        buffer = load_from_pkl(path, self.verbose)
        if not isinstance(buffer, TrajectoryReplayBuffer):
            raise ValueError(f"path: {str(path)!r} holds a {type(buffer).__name__}, not a "
                             f"TrajectoryReplayBuffer")
        mine = self.replay_buffer
        for name in ("n_envs", "obs_shape", "state_shapes", "n_action_masks"):
            if getattr(buffer, name) != getattr(mine, name):
                raise ValueError(f"path: the saved replay has {name}={getattr(buffer, name)!r}, "
                                 f"this model needs {getattr(mine, name)!r}")
        self.replay_buffer = buffer

"""DRQN baseline (paper ref. [3]) augmented with stored recurrent state and burn-in.

The paper compares its A2C-LSTM against "DRQN [3] ... augmented with state storing and
burn-in" (§VI). This is an SB3-style off-policy recurrent DQN on the same dual-energy trunk;
replay, collection (with action masks), logging and ``learn`` are those of
:class:`~uavsb3.algorithms.recurrent.RecurrentOffPolicyAlgorithm` (shared with A2C-LSTM), and this
module holds the Q-learning parts:

- **Replay** (:class:`~uavsb3.algorithms.recurrent.TrajectoryReplayBuffer`): the trajectory of
  every sub-env (one UAV of one physical env, parameter sharing) with, at each step, the LSTM
  ``(h, c)`` the acting network had *before* that step (the paper's transition
  ``(o, a, r, o', h, c)``, §V-A), and the action masks of every observation.
- **Segments with burn-in** (paper §V-C, R2D2-style): a batch of ``batch_size`` random segments
  of ``segment_length = P`` consecutive transitions of one sub-env, never crossing an episode
  boundary. Each starts from its stored state; the first ``burn_in = P'`` steps only unroll the
  network (no gradient, no loss) to refresh the state, and the TD loss is taken on steps
  ``P' .. P-1``.
- **TD target**: ``y_k = r_k + γ · (1 - terminated_k) · Q'(o_{k+1}, argmax)`` where ``Q'`` is
  the target network unrolled over the whole segment (plus its next observation) from the same
  stored state; with ``n_step = n > 1`` (R2D2's n-step return) ``y_k = Σ_{i<m} γ^i r_{k+i} +
  γ^m Q'(o_{k+m}, argmax)``, ``m = min(n, P - k)`` (never past the segment end, cut at a true
  termination), which carries reward back n slots per update instead of one; with
  ``double_q`` the argmax comes from the online network (Double DQN), else from ``Q'``
  itself; with masks the argmax / max runs over the valid actions of the bootstrap observation
  only (:meth:`DRQN.target_q`). A time-limit truncation (our only episode end, docs/obs.md §9)
  bootstraps from the ``terminal_observation`` of the info dict (whose masks are unknown: all
  actions count there); only a true termination stops it.
- **Target network**: every ``target_update_interval`` *gradient steps*,
  ``θ' ← τ θ + (1 - τ) θ'`` (Polyak). ``tau=1`` gives the classic hard copy every
  ``target_update_interval`` gradient steps; the default ``tau=0.005, interval=1`` is the soft
  update with the paper's τ (§VI-A).
- **ε-greedy**: ε falls linearly from ``exploration_initial_eps`` to ``exploration_final_eps``
  over the first ``exploration_fraction`` of ``total_timesteps``, per sub-env, drawn each step;
  with masks the greedy action is the best valid one and the random one is uniform over the
  valid ones. The LSTM state advances on random actions too (the network runs every step).

- **Demonstrations (DQfD, Hester et al. 2018, "Deep Q-learning from Demonstrations")**: with
  a demonstration replay (:meth:`DRQN.set_demonstrations`, a second
  :class:`~uavsb3.algorithms.recurrent.TrajectoryReplayBuffer` of a teacher's trajectories with
  their rewards), :meth:`DRQN.pretrain` minimises on demonstration segments only
  ``J(Q) = J_TD(Q) + λ_E J_E(Q) + λ_2 ||θ||²`` (DQfD eq. 5, our n-step TD in place of its
  1-step + n-step pair), where ``J_E = max_{a valid} [Q(o, a) + l(a_E, a)] − Q(o, a_E)`` is the
  large-margin supervised loss (DQfD eq. 2; ``l(a_E, a) = demo_margin`` for ``a ≠ a_E``, 0
  for ``a_E``; actions masked at ``o`` never count in the max: :func:`large_margin_loss`).
  :meth:`learn` afterwards keeps training on batches of which ``demo_fraction`` of the
  segments are demonstration segments (TD and ``J_E`` on those) and the rest self-generated
  (TD only), DQfD's mixed replay with a fixed demonstration share instead of prioritisation.
  A demonstration replay may store *labels* apart from the executed actions (DAgger-style,
  Ross et al. 2011: the learner executed, the teacher labelled its states;
  :func:`uavsb3.training.dqfd.collect_demonstrations` with ``beta < 1``): TD then uses the
  executed actions and their rewards, ``J_E`` the labels as ``a_E``.

TensorBoard tags (fixed): those of the base (``rollout/ep_rew_mean``, ``rollout/ep_len_mean``,
``rollout/ep_coverage_mean``, ``rollout/ep_residual_energy_mean``, ``rollout/ep_share_*_mean``,
``rollout/buffer_transitions``, ``time/fps``) plus ``rollout/exploration_rate``,
``train/loss``, ``train/q_mean``, ``train/learning_rate``, ``train/n_updates`` and, with
demonstrations, ``train/td_loss``, ``train/margin_loss``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.common.utils import LinearSchedule, polyak_update
from torch.nn import functional as F

from uavsb3.algorithms.drqn.policies import DualEnergyQPolicy
from uavsb3.algorithms.recurrent.base import RecurrentOffPolicyAlgorithm
from uavsb3.algorithms.recurrent.buffers import SegmentBatch as ReplayBatch
from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer

__all__ = ["DRQN", "SegmentBatch", "concat_batches", "large_margin_loss"]


@dataclass
class SegmentBatch:
    """A batch of ``B`` replay segments of ``P`` transitions, time-major torch tensors.

    :ivar observations: ``(P + 1, B, C, W, W)``: ``o_s .. o_{s+P}`` (the last is the next
        observation of the final transition: the terminal observation at an episode end).
    :ivar actions: ``(P, B)`` int64.
    :ivar rewards: ``(P, B)`` float32.
    :ivar bootstrap: ``(P, B)`` float32, 0 after a true termination, else 1.
    :ivar h0, c0: ``(L, B, 2H)`` the stored LSTM state before ``o_s``.
    :ivar starts: ``(B, 2)`` trajectory slot and start step of each segment.
    :ivar action_masks: ``(P + 1, B, n_actions)`` bool masks of the observations, or ``None``.
    :ivar labels: ``(P, B)`` int64 stored labels (a teacher's action at each observation, the
        ``a_E`` of the large-margin loss; DAgger-style demonstrations where the executed
        ``actions`` are the learner's own), or ``None``: the labels are the actions.
    """

    observations: th.Tensor
    actions: th.Tensor
    rewards: th.Tensor
    bootstrap: th.Tensor
    h0: th.Tensor
    c0: th.Tensor
    starts: np.ndarray
    action_masks: th.Tensor | None = None
    labels: th.Tensor | None = None


def _check_int(name: str, value: Any, lo: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < lo:
        raise ValueError(f"{name} must be an int >= {lo}, got {value!r}")


def epsilon_greedy(q: np.ndarray, eps: float, rng: np.random.Generator,
                   action_masks: np.ndarray | None = None) -> np.ndarray:
    """Greedy actions of ``q`` ``(n, A)``, each replaced with probability ``eps`` by a uniformly
    random one; with ``action_masks`` (``(n, A)`` bool, True = valid) both the greedy and the
    random action are valid ones."""
    if action_masks is not None:
        q = np.where(action_masks, q, -np.inf)
    actions = q.argmax(axis=1)
    explore = rng.random(len(actions)) < eps
    if explore.any():
        keys = rng.random((int(explore.sum()), q.shape[1]))
        if action_masks is not None:
            keys = np.where(action_masks[explore], keys, -1.0)
        actions[explore] = keys.argmax(axis=1)
    return actions


def large_margin_loss(q: th.Tensor, expert_actions: th.Tensor, margin: float,
                      action_masks: th.Tensor | None = None) -> th.Tensor:
    """The large-margin supervised loss of DQfD (Hester et al. 2018, eq. 2), per sample:
    ``J_E = max_a [Q(o, a) + l(a_E, a)] − Q(o, a_E)`` with ``l(a_E, a) = margin`` for
    ``a ≠ a_E`` and 0 for ``a = a_E``; the max runs over the valid actions of ``o`` only (a
    masked action never counts), and always includes ``a_E`` itself, so ``J_E >= 0`` and it is
    0 exactly when ``Q(o, a_E)`` beats every other valid action by at least ``margin``.

    :param q: ``(..., A)`` Q-values.
    :param expert_actions: ``(...)`` int64 demonstrated actions ``a_E``.
    :param margin: ``l`` for the non-demonstrated actions (DQfD: 0.8), >= 0.
    :param action_masks: ``(..., A)`` bool, True = valid; ``None``: every action counts.
    :return: ``(...)`` the loss of each sample.
    """
    if not margin >= 0:
        raise ValueError(f"margin: expected a number >= 0, got {margin!r}")
    expert = th.nn.functional.one_hot(expert_actions, q.shape[-1]).to(th.bool)
    scores = q + margin * (~expert).to(q.dtype)
    if action_masks is not None:
        scores = th.where(action_masks | expert, scores,
                          th.tensor(-th.inf, dtype=q.dtype, device=q.device))
    q_expert = q.gather(-1, expert_actions[..., None])[..., 0]
    return scores.max(dim=-1).values - q_expert


def concat_batches(a: ReplayBatch, b: ReplayBatch) -> ReplayBatch:
    """Two replay batches of segments of the same length as one (``a``'s segments first).
    When either holds labels the result does, a batch without them contributing its executed
    actions as labels."""
    labels = (None if a.labels is None and b.labels is None else np.concatenate(
        [x.actions if x.labels is None else x.labels for x in (a, b)]))
    masks = (None if a.action_masks is None or b.action_masks is None
             else np.concatenate([a.action_masks, b.action_masks]))
    if (a.action_masks is None) != (b.action_masks is None):
        raise ValueError("batches: one holds action masks and the other none")
    return ReplayBatch(
        observations=np.concatenate([a.observations, b.observations]),
        actions=np.concatenate([a.actions, b.actions]),
        rewards=np.concatenate([a.rewards, b.rewards]),
        terminated=np.concatenate([a.terminated, b.terminated]),
        states=tuple(np.concatenate([x, y], axis=1) for x, y in zip(a.states, b.states,
                                                                     strict=True)),
        action_masks=masks,
        slots=np.concatenate([a.slots, b.slots]),
        starts=np.concatenate([a.starts, b.starts]),
        labels=labels,
    )


class DRQN(RecurrentOffPolicyAlgorithm):
    """Deep Recurrent Q-Network with stored state and burn-in (paper ref. [3], §VI).

    :param policy: ``"DualEnergyCnnLstmPolicy"`` (the Q-policy on the dual-energy trunk) or a
        :class:`~uavsb3.algorithms.drqn.policies.DualEnergyQPolicy` subclass.
    :param env: an SB3 ``VecEnv`` (e.g. :func:`uavsb3.envs.vec_env.make_vec_env`), one
        sub-env per UAV, ``Discrete`` actions.
    :param learning_rate: Adam learning rate (constant or schedule); default 1e-3, the paper's
        actor rate.
    :param buffer_size: replay capacity in transitions (all sub-envs together), held as
        ``buffer_size // trajectory_length`` whole trajectories (at least one per sub-env);
        each transition costs about 2.4 kB with the default obs and H = 64.
    :param learning_starts: transitions to collect before the first gradient step.
    :param batch_size: segments per gradient step (paper: 8).
    :param segment_length: P, transitions per segment (paper: 20).
    :param burn_in: P', leading transitions of a segment used only to refresh the state
        (paper: 5); ``0 <= burn_in < segment_length``.
    :param gamma: discount factor.
    :param n_step: return horizon of the TD target: 1 (default) is the one-step DQN target;
        n > 1 the n-step return ``sum_{i<m} gamma^i r_{k+i} + gamma^m Q'(o_{k+m}, a*)``,
        ``m = min(n, P - k)`` inside the segment (R2D2; no off-policy correction).
    :param reward_scale: rewards are multiplied by this before they are stored (the Q-values
        are then in those units); 1 keeps the env's.
    :param tau: Polyak coefficient of the target update (1.0 = hard copy).
    :param target_update_interval: gradient steps between target updates.
    :param train_freq: env steps (of the whole VecEnv) between training rounds.
    :param gradient_steps: gradient steps per training round (0: none; -1: replay ratio one).
    :param double_q: Double DQN target (online argmax, target evaluation).
    :param exploration_fraction: fraction of ``total_timesteps`` over which ε decays.
    :param exploration_initial_eps: ε at the start.
    :param exploration_final_eps: ε after the decay.
    :param max_grad_norm: gradient clipping norm.
    :param trajectory_length: transitions per stored trajectory (``None``: the env's horizon).
    :param use_masks: collect, store and apply the env's action masks: the greedy action and
        the ε-random one are drawn among the valid actions only, and the TD target's max runs
        over the valid next actions. ``None`` (default): whenever the env offers masks;
        ``False`` runs the unmasked (penalty) form.
    :param demo_margin: ``l(a_E, a)`` of the large-margin loss on demonstration samples
        (:func:`large_margin_loss`; DQfD: 0.8), in the units of the (scaled) Q-values.
    :param demo_weight: ``λ_E``, weight of the large-margin loss (DQfD: 1).
    :param demo_l2: ``λ_2``, weight of the L2 penalty ``||θ||²`` of the online network while
        demonstrations are used (DQfD: 1e-5); 0: none.
    :param demo_class_power: each demonstration sample's large-margin loss is weighted by
        ``freq(a_E) ** -demo_class_power`` (the demonstrated action's frequency in the
        demonstration replay; weights normalised to mean 1 over it); 0 (default) is DQfD's
        unweighted loss. EPG flies toward a station in ~1.4 % of its slots and those few
        switches decide whether a UAV ever recharges, so an unweighted loss that is 98.6 %
        right can still leave every UAV serving until it is empty.
    :param demo_fraction: share of each :meth:`learn` batch's segments drawn from the
        demonstration replay once one is set (:meth:`set_demonstrations`); 0: self-generated
        data only (the demonstrations are then used by :meth:`pretrain` alone).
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
    default_log_interval: ClassVar[int] = 4
    #: Arguments read only with a demonstration replay (:meth:`set_demonstrations`).
    demo_params: ClassVar[tuple[str, ...]] = ("demo_margin", "demo_weight", "demo_l2",
                                              "demo_fraction", "demo_class_power")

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
        n_step: int = 1,
        reward_scale: float = 1.0,
        tau: float = 0.005,
        target_update_interval: int = 1,
        train_freq: int = 1,
        gradient_steps: int = 1,
        double_q: bool = False,
        exploration_fraction: float = 0.3,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        max_grad_norm: float = 10.0,
        trajectory_length: int | None = None,
        use_masks: bool | None = None,
        demo_margin: float = 0.8,
        demo_weight: float = 1.0,
        demo_l2: float = 0.0,
        demo_fraction: float = 0.25,
        demo_class_power: float = 0.0,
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
        _check_int("n_step", n_step, 1)
        _check_int("train_freq", train_freq, 1)
        if gradient_steps != -1:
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
        for name, val in (("demo_margin", demo_margin), ("demo_weight", demo_weight),
                          ("demo_l2", demo_l2), ("demo_class_power", demo_class_power)):
            if isinstance(val, bool) or not isinstance(val, int | float) or not val >= 0:
                raise ValueError(f"{name} must be a number >= 0, got {val!r}")
        if (isinstance(demo_fraction, bool) or not isinstance(demo_fraction, int | float)
                or not 0 <= demo_fraction <= 1):
            raise ValueError(f"demo_fraction must be a number in [0, 1], got {demo_fraction!r}")
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size=buffer_size,
            trajectory_length=trajectory_length,
            batch_size=batch_size,
            segment_length=segment_length,
            burn_in=burn_in,
            learning_starts=learning_starts,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            gamma=gamma,
            tau=tau,
            reward_scale=reward_scale,
            use_masks=use_masks,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            supported_action_spaces=(spaces.Discrete,),
        )
        self.target_update_interval = target_update_interval
        self.n_step = int(n_step)
        self.double_q = bool(double_q)
        self.exploration_fraction = float(exploration_fraction)
        self.exploration_initial_eps = float(exploration_initial_eps)
        self.exploration_final_eps = float(exploration_final_eps)
        self.max_grad_norm = float(max_grad_norm)
        self.exploration_rate = self.exploration_initial_eps
        self._n_grad_steps_since_target = 0
        self.demo_margin = float(demo_margin)
        self.demo_weight = float(demo_weight)
        self.demo_l2 = float(demo_l2)
        self.demo_fraction = float(demo_fraction)
        self.demo_class_power = float(demo_class_power)
        #: ``(n_actions,)`` weight of the large-margin loss by demonstrated action
        self._demo_action_weights: th.Tensor | None = None
        #: the demonstration replay (:meth:`set_demonstrations`); not saved with the model
        self.demo_buffer: TrajectoryReplayBuffer | None = None
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ setup
    def _build_networks(self) -> None:
        # Its own stream for exploration (the segment draws have theirs).
        self._rng = np.random.default_rng(None if self.seed is None else self.seed + 1)
        self.exploration_schedule = LinearSchedule(self.exploration_initial_eps,
                                                   self.exploration_final_eps,
                                                   self.exploration_fraction)
        self.policy = self.policy_class(self.observation_space, self.action_space,
                                        self.lr_schedule, **self.policy_kwargs)
        self.policy = self.policy.to(self.device)

    def _state_shapes(self) -> list[tuple[int, int]]:
        shape = (self.policy.n_lstm_layers, 2 * self.policy.lstm_hidden_size)
        return [shape, shape]  # h, c

    def _replay_slots(self) -> int:
        slots = self.buffer_size // self.trajectory_length
        if slots < self.n_envs and self.env is None:
            # Loaded without an env (to predict) from a model that did not store its
            # trajectory length: a minimal replay; learning needs the env anyway.
            return self.n_envs
        if slots < self.n_envs:
            raise ValueError(f"buffer_size: expected at least one trajectory of "
                             f"{self.trajectory_length} transitions per sub-env "
                             f"(>= {self.n_envs * self.trajectory_length}), got {self.buffer_size}")
        return slots

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_rng", "demo_buffer",
                "_demo_action_weights"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer"], []

    # ------------------------------------------------------------------ acting
    def _epsilon_greedy(self, q: np.ndarray, eps: float,
                        action_masks: np.ndarray | None = None) -> np.ndarray:
        return epsilon_greedy(q, eps, self._rng, action_masks)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        action_masks: np.ndarray | None = None,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions and the next LSTM state, like sb3-contrib's recurrent models.

        :param observation: ``(n, C, W, W)`` (or one ``(C, W, W)``).
        :param state: ``(h, c)``, each ``(L, n, 2H)``; ``None`` = zeros (episode start).
        :param episode_start: ``(n,)`` bool, True where a new episode starts (state reset).
        :param deterministic: greedy when True; else ε-greedy with the current ε.
        :param action_masks: ``(n, n_actions)`` bool (``(n_actions,)`` for one observation),
            True = valid: the action is chosen among the valid ones; ``None``: no mask.
        :return: ``(actions, (h, c))``.
        """
        actions, new_state, q = self.policy.predict_with_state(observation, state, episode_start,
                                                               action_masks=action_masks)
        if not deterministic:
            vectorized = np.ndim(actions) > 0
            q = np.atleast_2d(q)
            masks = (None if action_masks is None
                     else np.asarray(action_masks, dtype=bool).reshape(q.shape))
            actions = self._epsilon_greedy(q, self.exploration_rate, masks)
            if not vectorized:
                actions = actions[0]
        return actions, new_state

    def _collect_actions(self, obs: th.Tensor, states: tuple[th.Tensor, ...],
                         action_masks: th.Tensor | None
                         ) -> tuple[np.ndarray, tuple[th.Tensor, ...]]:
        q, new_states = self.policy.q_net(obs[None], (states[0], states[1]))
        masks = None if action_masks is None else action_masks.cpu().numpy()
        actions = self._epsilon_greedy(q[0].cpu().numpy(), self.exploration_rate, masks)
        return actions, tuple(new_states)

    def _on_collect_step(self) -> None:
        self.exploration_rate = self.exploration_schedule(self._current_progress_remaining)

    def _record_extra_logs(self) -> None:
        self.logger.record("rollout/exploration_rate", self.exploration_rate)

    # ------------------------------------------------------------------ training
    def batch_to_tensors(self, batch: ReplayBatch) -> SegmentBatch:
        """A sampled replay batch as the time-major tensors :meth:`segment_loss` takes."""
        dev = self.device

        def tm(x: np.ndarray, dtype: th.dtype = th.float32) -> th.Tensor:
            return th.as_tensor(np.swapaxes(x, 0, 1), dtype=dtype, device=dev)

        return SegmentBatch(
            observations=tm(batch.observations),
            actions=tm(batch.actions, th.int64),
            rewards=tm(batch.rewards),
            bootstrap=tm(1.0 - batch.terminated),
            h0=th.as_tensor(batch.states[0], device=dev),
            c0=th.as_tensor(batch.states[1], device=dev),
            starts=np.stack([batch.slots, batch.starts], axis=1),
            action_masks=None if batch.action_masks is None else tm(batch.action_masks,
                                                                    th.bool),
            labels=None if batch.labels is None else tm(batch.labels, th.int64),
        )

    def target_q(self, q_next_target: th.Tensor, q_next_online: th.Tensor | None = None,
                 next_masks: th.Tensor | None = None) -> th.Tensor:
        """The bootstrap value ``Q'(o', a*)`` of each next observation.

        :param q_next_target: ``(..., A)`` target-network Q-values of the next observations.
        :param q_next_online: the online network's, for the Double-DQN argmax (``double_q``).
        :param next_masks: ``(..., A)`` bool valid actions of the next observations; a masked
            action is never the argmax nor the max (its Q-value counts as -inf).
        :return: ``(...)`` values: ``max_a Q'`` over the valid actions, or ``Q'(o', argmax_a
            Q)`` with Double DQN.
        """
        neg_inf = th.tensor(-th.inf, dtype=q_next_target.dtype, device=q_next_target.device)
        if self.double_q:
            if q_next_online is None:
                raise ValueError("q_next_online: needed for the Double-DQN target (double_q)")
            scores = q_next_online if next_masks is None else th.where(next_masks,
                                                                       q_next_online, neg_inf)
            return q_next_target.gather(-1, scores.argmax(dim=-1, keepdim=True))[..., 0]
        masked = q_next_target if next_masks is None else th.where(next_masks, q_next_target,
                                                                   neg_inf)
        return masked.max(dim=-1).values

    def segment_q(self, batch: SegmentBatch) -> tuple[th.Tensor, th.Tensor]:
        """Online Q-values and TD targets of the trained steps ``burn_in .. P-1``.

        :return: ``(P - P', B, A)`` online Q-values (with gradient) and the ``(P - P', B)``
            n-step targets (without).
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
        with th.no_grad():
            next_masks = None if batch.action_masks is None else batch.action_masks[pb + 1:]
            q_next = self.target_q(q_next_target, q_online[1:] if self.double_q else None,
                                   next_masks)
            target = self.n_step_target(batch.rewards[pb:p], batch.bootstrap[pb:p], q_next)
        return q_online[:-1], target

    def segment_loss(self, batch: SegmentBatch) -> tuple[th.Tensor, th.Tensor]:
        """TD loss of a batch of segments (trained steps ``burn_in .. P-1`` only).

        :return: the Huber loss and the online Q-values of the taken actions, ``(P - P', B)``.
        """
        q, target = self.segment_q(batch)
        q_sa = q.gather(2, batch.actions[self.burn_in:, :, None])[..., 0]
        return F.smooth_l1_loss(q_sa, target), q_sa

    def dqfd_loss(self, batch: SegmentBatch, demo: th.Tensor
                  ) -> tuple[th.Tensor, dict[str, th.Tensor], th.Tensor]:
        """DQfD's loss ``J_TD + λ_E J_E + λ_2 ||θ||²`` (Hester et al. 2018, eq. 5) of a batch
        of segments, of which those flagged in ``demo`` are demonstrations.

        The n-step TD (Huber) loss runs over every segment's trained steps; the large-margin
        loss :func:`large_margin_loss` (margin ``demo_margin``, over the valid actions of each
        observation) over the trained steps of the demonstration segments only, with the
        teacher's ``a_E`` = the batch's stored ``labels`` where it has them (DAgger-style
        demonstrations: the learner executed ``actions`` and took their rewards, the teacher
        labelled the states), else its ``actions``; the L2 penalty over the online network's
        weights. The TD loss always uses the executed ``actions``.

        :param batch: the segments.
        :param demo: ``(B,)`` bool, True for a demonstration segment.
        :return: the total loss, its parts (``td``, ``margin``, ``l2``, detached), and the
            online Q-values of the taken actions ``(P - P', B)``.
        """
        pb = self.burn_in
        q, target = self.segment_q(batch)
        actions = batch.actions[pb:]
        q_sa = q.gather(2, actions[..., None])[..., 0]
        td = F.smooth_l1_loss(q_sa, target)
        zero = th.zeros((), device=q.device)
        margin = zero
        if bool(demo.any()):
            masks = (None if batch.action_masks is None
                     else batch.action_masks[pb:self.segment_length][:, demo])
            a_e = (actions if batch.labels is None else batch.labels[pb:])[:, demo]
            per_sample = large_margin_loss(q[:, demo], a_e, self.demo_margin, masks)
            weights = self._demo_action_weights
            margin = (per_sample if weights is None else weights[a_e] * per_sample).mean()
        l2 = zero
        if self.demo_l2 > 0:
            l2 = sum(w.pow(2).sum() for w in self.policy.q_net.parameters())
        total = td + self.demo_weight * margin + self.demo_l2 * l2
        parts = {"td": td.detach(), "margin": margin.detach(), "l2": l2.detach()}
        return total, parts, q_sa

    def n_step_target(self, rewards: th.Tensor, bootstrap: th.Tensor, q_next: th.Tensor
                      ) -> th.Tensor:
        """TD targets of the trained steps (time-major ``(L, B)``, ``L = P - P'``).

        :param rewards: ``r_k`` of the trained steps.
        :param bootstrap: 0 where step k ended the episode by a true termination, else 1.
        :param q_next: ``Q'(o_{k+1}, a*)`` of each trained step's next observation.
        :return: ``sum_{i<m} gamma^i r_{k+i} + gamma^m Q'(o_{k+m}, a*)``, ``m = min(n, L - k)``,
            the sum and the bootstrap cut after a termination (n = 1: ``r_k + gamma b_k
            Q'(o_{k+1})``).
        """
        L = rewards.shape[0]
        if self.n_step == 1:
            return rewards + self.gamma * bootstrap * q_next
        k = th.arange(L, device=rewards.device)
        ret = th.zeros_like(rewards)
        alive = th.ones_like(rewards)
        for i in range(min(self.n_step, L)):
            j = k + i
            valid = (j < L).to(rewards.dtype)[:, None]
            jc = j.clamp(max=L - 1)
            ret = ret + valid * alive * self.gamma ** i * rewards[jc]
            alive = alive * (1.0 - valid * (1.0 - bootstrap[jc]))
        m = (k + self.n_step).clamp(max=L)  # o_{k+m}: its value is q_next[k + m - 1]
        discount = (self.gamma ** (m - k).to(rewards.dtype))[:, None]
        return ret + alive * discount * q_next[m - 1]

    # ------------------------------------------------------------------ demonstrations
    def set_demonstrations(self, buffer: TrajectoryReplayBuffer | None) -> None:
        """Use ``buffer`` (a teacher's trajectories: its actions, the env's rewards times
        ``reward_scale``, the masks and the LSTM states of this model's network) as the
        demonstration replay of :meth:`pretrain` and of :meth:`learn` (``demo_fraction``);
        ``None`` drops it. Not saved with the model.

        :raises ValueError: a buffer whose observations, stored states or masks do not fit.
        """
        if buffer is None:
            self.demo_buffer = None
            self._demo_action_weights = None
            return
        if not isinstance(buffer, TrajectoryReplayBuffer):
            raise ValueError(f"buffer: expected a TrajectoryReplayBuffer, got "
                             f"{type(buffer).__name__}")
        if buffer.obs_shape != tuple(self.observation_space.shape):
            raise ValueError(f"buffer: observations of shape {buffer.obs_shape}, the model's "
                             f"are {tuple(self.observation_space.shape)}")
        if [tuple(s) for s in buffer.state_shapes] != [tuple(s) for s in self._state_shapes()]:
            raise ValueError(f"buffer: stored states {buffer.state_shapes}, the model's are "
                             f"{self._state_shapes()}")
        if (buffer.action_masks is not None) != bool(self.use_masks):
            raise ValueError(f"buffer: {'with' if buffer.action_masks is not None else 'without'}"
                             f" action masks, the model has use_masks={self.use_masks}")
        if buffer.n_segments(self.segment_length) == 0:
            raise ValueError(f"buffer: no trajectory of segment_length={self.segment_length} "
                             f"transitions")
        self.demo_buffer = buffer
        self._demo_action_weights = self.demo_action_weights(buffer)

    def demo_action_weights(self, buffer: TrajectoryReplayBuffer) -> th.Tensor | None:
        """``(n_actions,)`` weights ``freq(a) ** -demo_class_power`` of the demonstrated
        actions in ``buffer`` (its ``labels`` where it stores them, else its actions),
        normalised so that the mean weight over its transitions is 1 (0 for an action it
        never shows); None when ``demo_class_power`` is 0."""
        if self.demo_class_power == 0:
            return None
        n = int(self.action_space.n)
        demonstrated = buffer.actions if buffer.labels is None else buffer.labels
        taken = np.concatenate([demonstrated[s, :length].ravel()
                                for s, length in enumerate(buffer.lengths) if length > 0])
        freq = np.bincount(taken, minlength=n) / len(taken)
        w = np.where(freq > 0, np.power(np.maximum(freq, 1e-12), -self.demo_class_power), 0.0)
        w = w / float((freq * w).sum())
        return th.as_tensor(w, dtype=th.float32, device=self.device)

    def _require_demonstrations(self) -> TrajectoryReplayBuffer:
        if self.demo_buffer is None:
            raise ValueError("demonstrations: none set (call set_demonstrations first)")
        return self.demo_buffer

    def refresh_demonstration_states(self, batch: int = 256) -> None:
        """Recompute the LSTM state stored at every step of the demonstration replay with
        the current online network, unrolled along each stored trajectory from the state
        stored at its first step (zero at an episode start). Stored states go stale as the
        network trains, and a segment starts from its stored state."""
        buf = self._require_demonstrations()
        slots = np.flatnonzero(buf.lengths > 0)
        q_net = self.policy.q_net
        self.policy.set_training_mode(False)
        with th.no_grad():
            for lo in range(0, len(slots), batch):
                idx = slots[lo:lo + batch]
                h = th.as_tensor(np.swapaxes(buf.states[0][idx, 0], 0, 1), device=self.device)
                c = th.as_tensor(np.swapaxes(buf.states[1][idx, 0], 0, 1), device=self.device)
                for t in range(int(buf.lengths[idx].max())):
                    buf.states[0][idx, t] = np.swapaxes(h.cpu().numpy(), 0, 1)
                    buf.states[1][idx, t] = np.swapaxes(c.cpu().numpy(), 0, 1)
                    obs = th.as_tensor(buf.observations[idx, t][None], dtype=th.float32,
                                       device=self.device)
                    _, (h, c) = q_net(obs, (h, c))

    def _gradient_step(self, batch: SegmentBatch, demo: th.Tensor | None
                       ) -> tuple[th.Tensor, th.Tensor, dict[str, th.Tensor] | None]:
        if demo is None:
            loss, q_sa = self.segment_loss(batch)
            parts = None
        else:
            loss, parts, q_sa = self.dqfd_loss(batch, demo)
        self.policy.optimizer.zero_grad()
        loss.backward()
        th.nn.utils.clip_grad_norm_(self.policy.q_net.parameters(), self.max_grad_norm)
        self.policy.optimizer.step()
        self._n_updates += 1
        self._n_grad_steps_since_target += 1
        if self._n_grad_steps_since_target >= self.target_update_interval:
            self.update_target()
        return loss.detach(), q_sa.detach().mean(), parts

    def pretrain(self, gradient_steps: int, batch_size: int | None = None) -> dict[str, float]:
        """DQfD's pre-training phase (Hester et al. 2018, §3): ``gradient_steps`` updates of
        :meth:`dqfd_loss` on segments of the demonstration replay only (every segment a
        demonstration: TD, large margin and L2), with the usual target updates; no env step.

        :param gradient_steps: updates to make (>= 1).
        :param batch_size: segments per update (default ``batch_size``).
        :return: the mean ``loss``, ``td``, ``margin`` and ``q_mean`` over the updates.
        """
        _check_int("gradient_steps", gradient_steps, 1)
        buf = self._require_demonstrations()
        n = batch_size or self.batch_size
        demo = th.ones(n, dtype=th.bool, device=self.device)
        self.policy.set_training_mode(True)
        sums = {"loss": 0.0, "td": 0.0, "margin": 0.0, "q_mean": 0.0}
        for _ in range(gradient_steps):
            batch = self.batch_to_tensors(buf.sample(n, self.segment_length, self._segment_rng))
            loss, q_mean, parts = self._gradient_step(batch, demo)
            sums["loss"] += float(loss)
            sums["q_mean"] += float(q_mean)
            sums["td"] += float(parts["td"])
            sums["margin"] += float(parts["margin"])
        self.policy.set_training_mode(False)
        return {k: v / gradient_steps for k, v in sums.items()}

    def _n_demo_segments(self, batch_size: int) -> int:
        if self.demo_buffer is None or self.demo_fraction == 0:
            return 0
        return min(batch_size, max(1, round(self.demo_fraction * batch_size)))

    def train(self, gradient_steps: int, batch_size: int | None = None) -> None:
        """Run ``gradient_steps`` updates on random segments, then the target updates. With a
        demonstration replay (and ``demo_fraction > 0``) each batch mixes demonstration
        segments (TD + large margin) with self-generated ones (TD), :meth:`dqfd_loss`."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        n = batch_size or self.batch_size
        n_demo = self._n_demo_segments(n)
        demo = None
        if n_demo:
            demo = th.zeros(n, dtype=th.bool, device=self.device)
            demo[n - n_demo:] = True
        losses, q_means, tds, margins = [], [], [], []
        for _ in range(gradient_steps):
            if n_demo:
                demo_part = self.demo_buffer.sample(n_demo, self.segment_length,
                                                    self._segment_rng)
                raw = (demo_part if n_demo == n else
                       concat_batches(self.sample_segments(n - n_demo), demo_part))
            else:
                raw = self.sample_segments(n)
            loss, q_mean, parts = self._gradient_step(self.batch_to_tensors(raw), demo)
            losses.append(loss)
            q_means.append(q_mean)
            if parts is not None:
                tds.append(parts["td"])
                margins.append(parts["margin"])
        if losses:
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            self.logger.record("train/loss", float(th.stack(losses).mean()))
            self.logger.record("train/q_mean", float(th.stack(q_means).mean()))
        if tds:
            self.logger.record("train/td_loss", float(th.stack(tds).mean()))
            self.logger.record("train/margin_loss", float(th.stack(margins).mean()))

    def update_target(self) -> None:
        """``θ' ← τ θ + (1 - τ) θ'`` over the parameters (a hard copy when τ = 1)."""
        with th.no_grad():
            polyak_update(self.policy.q_net.parameters(), self.policy.q_net_target.parameters(),
                          self.tau)
        self._n_grad_steps_since_target = 0


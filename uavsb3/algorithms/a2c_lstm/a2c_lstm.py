"""A2C-LSTM: the paper's algorithm (§V), an off-policy advantage actor-critic with a recurrent
policy, a shared trajectory replay with stored LSTM states, burn-in and a soft-updated target
critic. See ``docs/a2c_lstm.md`` for the mapping to the paper's equations and every choice the
paper leaves open. Replay, collection (with action masks), logging and ``learn`` are those of
:class:`~uavsb3.algorithms.recurrent.RecurrentOffPolicyAlgorithm`; this module holds the losses.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from sb3_contrib.common.recurrent.type_aliases import RNNStates
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.common.utils import (
    FloatSchedule,
    obs_as_tensor,
    polyak_update,
    update_learning_rate,
)
from torch.nn import functional as F

from uavsb3.algorithms.a2c_lstm.buffer import SegmentBatch
from uavsb3.algorithms.a2c_lstm.policies import (
    CnnLstmPolicy,
    DualEnergyCnnLstmPolicy,
    MaskableCnnLstmPolicy,
    MaskableMlpLstmPolicy,
    MlpLstmPolicy,
)
from uavsb3.algorithms.recurrent.base import (  # EPISODE_INFO_KEYS: re-exported (old import path)
    EPISODE_INFO_KEYS,  # noqa: F401
    RecurrentOffPolicyAlgorithm,
    fraction,
    positive_int,
    takes_action_masks,
)

__all__ = ["A2CLSTM"]


def _to_rnn(states: tuple[th.Tensor, ...]) -> RNNStates:
    return RNNStates((states[0], states[1]), (states[2], states[3]))


def _from_rnn(states: RNNStates) -> tuple[th.Tensor, ...]:
    return (states.pi[0], states.pi[1], states.vf[0], states.vf[1])


class A2CLSTM(RecurrentOffPolicyAlgorithm):
    """Advantage actor-critic with an LSTM policy trained from a shared trajectory replay
    (paper §V; docs/model.md §13).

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
    :param use_masks: collect, store and apply the env's action masks (the policy's
        ``action_masks=`` in ``forward`` and ``evaluate_actions``; masked actions are never
        taken, also not by ``exploration_noise``). ``None`` (default): whenever the env offers
        them and the policy takes them; ``False`` runs the paper's penalty form.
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
        "MaskableMlpLstmPolicy": MaskableMlpLstmPolicy,
        "MaskableCnnLstmPolicy": MaskableCnnLstmPolicy,
    }
    policy: RecurrentActorCriticPolicy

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
        use_masks: bool | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if gradient_steps == 0:
            raise ValueError("gradient_steps: expected -1 or an integer >= 1, got 0")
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
            supported_action_spaces=(spaces.Discrete, spaces.Box, spaces.MultiDiscrete,
                                     spaces.MultiBinary),
        )
        self.critic_learning_rate = critic_learning_rate
        self.n_step = positive_int("n_step", n_step)
        for name, value in (("ent_coef", ent_coef), ("vf_coef", vf_coef)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
                raise ValueError(f"{name}: expected a number >= 0, got {value!r}")
        self.ent_coef = float(ent_coef)
        self.vf_coef = float(vf_coef)
        self.normalize_advantage = bool(normalize_advantage)
        self.exploration_noise = fraction("exploration_noise", exploration_noise)
        if max_grad_norm is not None and (isinstance(max_grad_norm, bool)
                                          or not isinstance(max_grad_norm, (int, float))
                                          or max_grad_norm <= 0):
            raise ValueError(f"max_grad_norm: expected a number > 0 or None, got "
                             f"{max_grad_norm!r}")
        self.max_grad_norm = max_grad_norm
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ setup
    def _build_networks(self) -> None:
        self.critic_lr_schedule = FloatSchedule(self.critic_learning_rate)
        # Its own stream, so that turning the noise on does not change the segment draws.
        self._noise_rng = np.random.default_rng(None if self.seed is None else self.seed + 1)
        self.policy = self.policy_class(self.observation_space, self.action_space,
                                        self.lr_schedule, **self.policy_kwargs)
        if not isinstance(self.policy, RecurrentActorCriticPolicy):
            raise ValueError("policy: expected a subclass of sb3-contrib's "
                             f"RecurrentActorCriticPolicy, got {type(self.policy).__name__}")
        self.policy = self.policy.to(self.device)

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
        self._online_params = list(self.policy.parameters())
        self._target_params = list(self.policy_target.parameters())

    def _policy_takes_masks(self) -> bool:
        return (takes_action_masks(self.policy.forward)
                and takes_action_masks(self.policy.evaluate_actions))

    def _lstm_shapes(self) -> tuple[tuple[int, int], tuple[int, int]]:
        # Like RecurrentPPO: the state shape is read off lstm_actor (and lstm_critic if any).
        lstm = self.policy.lstm_actor
        pi = (lstm.num_layers, lstm.hidden_size)
        critic = self.policy.lstm_critic
        vf = (critic.num_layers, critic.hidden_size) if critic is not None else pi
        return pi, vf

    def _state_shapes(self) -> list[tuple[int, int]]:
        pi, vf = self._lstm_shapes()
        return [pi, pi, vf, vf]  # actor h, c; critic h, c

    def _flatten_states(self, states: RNNStates) -> tuple[th.Tensor, ...]:
        return _from_rnn(states)

    def _unflatten_states(self, flat: tuple[th.Tensor, ...]) -> RNNStates:
        return _to_rnn(flat)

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
    def _collect_actions(self, obs: th.Tensor, states: RNNStates,  # type: ignore[override]
                         action_masks: th.Tensor | None) -> tuple[np.ndarray, RNNStates]:
        """Sample every sub-env's action from pi(.|o, h) (the paper's noise N), optionally
        replaced with probability ``exploration_noise`` by a uniformly random valid one."""
        starts = self._zero_starts(obs.shape[0])
        if action_masks is None:
            actions, _, _, new_states = self.policy(obs, states, starts)
        else:
            actions, _, _, new_states = self.policy(obs, states, starts,
                                                    action_masks=action_masks)
        actions = actions.cpu().numpy()
        if self.exploration_noise > 0 and isinstance(self.action_space, spaces.Discrete):
            n = actions.shape[0]
            noisy = self._noise_rng.random(n) < self.exploration_noise
            keys = self._noise_rng.random((n, int(self.action_space.n)))
            if action_masks is not None:
                keys = np.where(action_masks.cpu().numpy(), keys, -1.0)
            actions = np.where(noisy, keys.argmax(axis=1), actions)
        return actions, new_states

    def _zero_starts(self, n: int) -> th.Tensor:
        # The stored (and fed) state is already zero at an episode start (the base zeroes it),
        # so the policy never has to reset it: constant zero flags.
        cached = getattr(self, "_zero_starts_cache", None)
        if cached is None or cached.shape[0] != n:
            cached = th.zeros(n, device=self.device)
            self._zero_starts_cache = cached
        return cached

    def _unroll(self, obs: th.Tensor, states: RNNStates, starts: th.Tensor) -> RNNStates:
        """The actor's and critic's recurrent states after ``obs`` (no heads evaluated), as
        ``forward`` computes them."""
        policy = self.policy
        features = policy.extract_features(obs)
        if policy.share_features_extractor:
            pi_features = vf_features = features
        else:
            pi_features, vf_features = features
        _, pi_states = policy._process_sequence(pi_features, states.pi, starts, policy.lstm_actor)
        if policy.lstm_critic is not None:
            _, vf_states = policy._process_sequence(vf_features, states.vf, starts,
                                                    policy.lstm_critic)
        else:
            vf_states = pi_states
        return RNNStates(pi_states, vf_states)

    # ------------------------------------------------------------------ training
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
            "states": _to_rnn(tuple(as_t(s) for s in batch.states)),
            "action_masks": None if batch.action_masks is None else as_t(batch.action_masks),
        }

    def segment_losses(self, observations: th.Tensor, actions: th.Tensor, rewards: th.Tensor,
                       terminated: th.Tensor, states: RNNStates,
                       action_masks: th.Tensor | None = None) -> dict[str, th.Tensor]:
        """Losses of one batch of segments (paper §V-C).

        :param observations: ``(B, P + 1, *obs_shape)``.
        :param actions: ``(B, P, *action_shape)``; ``rewards``, ``terminated``: ``(B, P)``.
        :param states: stored ``RNNStates`` at each segment's first step,
            each ``(n_layers, B, hidden)``.
        :param action_masks: ``(B, P + 1, n_actions)`` bool masks of the observations (the
            trained steps' ones go to ``evaluate_actions``), or ``None``.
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
            start = self._unroll(flat(observations[:, :Pb]), states, zeros(Pb)) if Pb else states
            # Target critic V(o_{k+1}|w') over the whole segment from the stored state; entry
            # j is V(o_j) so the next-obs values of the trained steps are entries Pb+1 .. P.
            target_v = self.policy_target.predict_values(flat(observations), states.vf,
                                                         zeros(P + 1)).reshape(B, P + 1)
            td_target = self._n_step_target(rewards, terminated, target_v)

        act = flat(actions[:, Pb:])
        if isinstance(self.action_space, spaces.Discrete):
            act = act.long().flatten()
        obs_trained = flat(observations[:, Pb:P])
        if action_masks is None:
            values, log_prob, entropy = self.policy.evaluate_actions(obs_trained, act, start,
                                                                     zeros(L))
        else:
            values, log_prob, entropy = self.policy.evaluate_actions(
                obs_trained, act, start, zeros(L), action_masks=flat(action_masks[:, Pb:P]))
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
        polyak_update(self._online_params, self._target_params, self.tau)

    def train(self, gradient_steps: int, batch_size: int | None = None) -> None:
        """Make ``gradient_steps`` updates on random segments of the replay.

        :param gradient_steps: updates to make.
        :param batch_size: segments per update (default ``self.batch_size``).
        """
        self.policy.set_training_mode(True)
        self._update_learning_rate()
        opt = self.policy.optimizer
        stats = []
        for _ in range(gradient_steps):
            out = self.segment_losses(**self.batch_to_tensors(self.sample_segments(batch_size)))
            opt.zero_grad()
            out["loss"].backward()
            if self.max_grad_norm is not None:
                for group in opt.param_groups:
                    th.nn.utils.clip_grad_norm_(group["params"], self.max_grad_norm)
            opt.step()
            self._soft_update()
            self._n_updates += 1
            stats.append(th.stack([out["actor_loss"].detach(), out["critic_loss"].detach(),
                                   out["entropy"].detach(), out["advantage"].mean(),
                                   out["values"].detach().mean()]))
        if stats:
            # One host transfer per round instead of five per update.
            for row in th.stack(stats).tolist():
                for tag, value in zip(("actor_loss", "critic_loss", "entropy",
                                       "advantage_mean", "value_mean"), row, strict=True):
                    self.logger.record_mean(f"train/{tag}", value)
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")

    # ------------------------------------------------------------------ save / load
    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "policy_target", "_actor_params",
                "_critic_params", "_online_params", "_target_params", "_zero_starts_cache",
                "_with_target"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        names = ["policy", "policy.optimizer"]
        if getattr(self, "_with_target", True):
            names.append("policy_target")
        return names, []

    def _target_is_policy(self) -> bool:
        """Whether the critic's target network holds exactly the policy's weights (an
        imitation student's always does; a run's does at its start)."""
        target = getattr(self, "policy_target", None)
        if target is None:
            return False
        mine, theirs = self.policy.state_dict(), target.state_dict()
        return mine.keys() == theirs.keys() and all(th.equal(mine[k], theirs[k]) for k in mine)

    def save(self, path: Any, exclude: Any = None, include: Any = None) -> None:
        """SB3's ``save``, leaving the target network out of the zip where it equals the
        policy (it is the policy's copy again on load): half the size of a student's zip,
        and a resumed run's target, where it differs, still comes back exactly."""
        self._with_target = not self._target_is_policy()
        try:
            super().save(path, exclude=exclude, include=include)
        finally:
            self._with_target = True

    def set_parameters(self, load_path_or_dict: Any, exact_match: bool = True,
                       device: th.device | str = "auto") -> None:
        """SB3's ``set_parameters``, for zips with the target network and without it (then
        the target is the loaded policy's copy, as when it was saved)."""
        params = load_path_or_dict
        if not isinstance(params, dict):
            params = load_from_zip_file(params, device=device, load_data=False)[1]
        self._with_target = "policy_target" in params
        try:
            super().set_parameters(params, exact_match=exact_match, device=device)
        finally:
            self._with_target = True
        if "policy_target" not in params:
            self.policy_target.load_state_dict(self.policy.state_dict())

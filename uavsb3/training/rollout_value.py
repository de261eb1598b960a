"""A learned terminal value for the rollout planner: a critic fitted to the base's returns.

The planner scores a candidate by the SSL of its ``H`` lookahead slots plus a value of the
state reached (:class:`~uavsb3.schedulers.rollout.RolloutScheduler`). The hand-set value is
``c`` × the swarm's battery; this module fits one instead: ``V(s) = sum_u v(o_u)``, with
``v`` an MLP over each UAV's own observation, regressed on the team's discounted future SSL
shared equally, ``y_u,t = sum_{tau >= t} gamma^(tau - t) ssl_tau / U``, from episodes of the
base policy. The sum over UAVs makes it a team value; each term reads only what its UAV sees
(its battery, its window), which is also what differs between two candidates after the
lookahead.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np
import torch as th
from torch import nn

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.sim import UAVSim
from uavsb3.schedulers.policy import PolicyScheduler

__all__ = ["TeamValue", "fit_team_value", "discounted_returns"]


def discounted_returns(ssl: np.ndarray, gamma: float) -> np.ndarray:
    """``(E, T)`` returns ``sum_{tau >= t} gamma^(tau - t) ssl[:, tau]`` of ``(E, T)`` SSL."""
    out = np.empty_like(ssl, dtype=np.float64)
    acc = np.zeros(ssl.shape[0])
    for t in range(ssl.shape[1] - 1, -1, -1):
        acc = ssl[:, t] + gamma * acc
        out[:, t] = acc
    return out


class TeamValue(nn.Module):
    """``V(sim) = sum_u v(o_u)`` for every env of a batch (a planner's ``value_fn``).

    :param obs_shape: one UAV's observation shape ``(C, W, W)``.
    :param hidden: widths of ``v``'s hidden layers.
    :param scale: targets are divided by this for training (the returns are O(100)).
    """

    def __init__(self, obs_shape: Sequence[int], hidden: Sequence[int] = (128, 128),
                 scale: float = 1.0):
        super().__init__()
        layers: list[nn.Module] = [nn.Flatten()]
        width = int(np.prod(obs_shape))
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, 1))
        self.net = nn.Sequential(*layers)
        self.scale = float(scale)

    def per_uav(self, obs: th.Tensor) -> th.Tensor:
        """``(N,)`` values of single UAV observations ``(N, C, W, W)``, in SSL units."""
        return self.net(obs)[:, 0] * self.scale

    def __call__(self, sim: UAVSim) -> np.ndarray:  # type: ignore[override]
        obs = sim.observe()
        E, U = obs.shape[:2]
        with th.no_grad():
            v = self.per_uav(th.as_tensor(obs.reshape(E * U, *obs.shape[2:])))
        return v.numpy().reshape(E, U).sum(axis=1).astype(np.float64)


def _base_episodes(base: PolicyScheduler, config: ScenarioConfig, seeds: Sequence[int],
                   gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Observations ``(N, C, W, W)`` and per-UAV targets ``(N,)`` of the base's episodes."""
    E, U, T = len(seeds), config.n_uavs, config.horizon
    sim = UAVSim(config, E)
    sim.reset(seeds=list(seeds))
    base.reset(E, seeds=list(seeds), config=config)
    obs_buf = np.empty((T, E, U, *sim.observe().shape[2:]), dtype=np.float16)
    ssl = np.empty((E, T))
    for t in range(T):
        obs = sim.observe()
        obs_buf[t] = obs
        ssl[:, t] = sim.step(base.act(obs, sim)).ssl
    target = discounted_returns(ssl, gamma) / U  # (E, T): each UAV's equal share
    y = np.broadcast_to(target.T[:, :, None], (T, E, U))
    return obs_buf.reshape(T * E * U, *obs_buf.shape[3:]), y.reshape(-1).astype(np.float32)


def fit_team_value(base: PolicyScheduler, config: ScenarioConfig, seeds: Sequence[int],
                   gamma: float = 0.99, epochs: int = 4, batch: int = 1024,
                   learning_rate: float = 1e-3, seed: int = 0,
                   log: Callable[[str], None] = print) -> TeamValue:
    """Fit :class:`TeamValue` on the base's episodes on ``seeds`` (keep them apart from the
    seeds the planner is measured on); logs each epoch's RMSE of the per-UAV value."""
    th.manual_seed(seed)
    t0 = time.perf_counter()
    obs, y = _base_episodes(base, config, seeds, gamma)
    value = TeamValue(obs.shape[1:], scale=float(np.abs(y).mean()) or 1.0)
    opt = th.optim.Adam(value.parameters(), lr=learning_rate)
    rng = np.random.default_rng(seed)
    for epoch in range(epochs):
        perm, total = rng.permutation(len(y)), 0.0
        for lo in range(0, len(y), batch):
            idx = np.sort(perm[lo:lo + batch])
            pred = value.per_uav(th.as_tensor(obs[idx].astype(np.float32)))
            loss = ((pred - th.as_tensor(y[idx])) / value.scale).pow(2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        rmse = float(np.sqrt(total / len(y))) * value.scale
        log(f"  value epoch {epoch}: rmse {rmse:.2f} per UAV (targets mean {y.mean():.1f}, "
            f"sd {y.std():.1f}; {time.perf_counter() - t0:.0f} s)")
    value.eval()
    return value

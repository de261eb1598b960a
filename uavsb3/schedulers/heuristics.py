"""Simple reference schedulers: random, always-serve and a decentralised greedy rule.

All three are decentralised: they read only the local observation of docs/obs.md §7 (and their
own memory), never ``full_state``. Their random draws come from one generator per env,
seeded from that env's seed, so a result does not depend on how envs are batched.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.geometry import MOVES, geometry_for
from uavsb3.core.sim import CHARGE, CLUSTER_PEAK, N_ACTIONS, REST, SERVE
from uavsb3.schedulers.base import check_obs

if TYPE_CHECKING:
    from uavsb3.core.sim import UAVSim

__all__ = ["RandomScheduler", "AlwaysServeScheduler", "GreedyScheduler", "max_demand",
           "step_toward"]

# Salt mixed into the seed so a scheduler's stream differs from the simulator's own stream
# for the same seed (both would otherwise be default_rng(seed)).
_SALT = 0x5C4ED


def env_rngs(n_envs: int, seeds: Sequence[int | None] | None) -> list[np.random.Generator]:
    if seeds is not None and len(seeds) != n_envs:
        raise ValueError(f"seeds: expected {n_envs} seeds (one per env), got {len(seeds)}")
    seeds = [None] * n_envs if seeds is None else list(seeds)
    return [np.random.default_rng(None if s is None else [int(s), _SALT]) for s in seeds]


def max_demand(config: ScenarioConfig) -> int:
    """Largest d_a of any field of ``config`` (the normaliser of observation channel 0)."""
    fixed = config.demand_array()
    if fixed is None:  # clustered: the peak sits at each cluster centre
        return CLUSTER_PEAK
    return max(1, int(fixed.max()))


def step_toward(dr: np.ndarray, dc: np.ndarray) -> np.ndarray:
    """FLY action id (3..10) of the king move that reduces the offset ``(dr, dc)``;
    REST where the offset is zero."""
    sr, sc = np.sign(dr).astype(np.int64), np.sign(dc).astype(np.int64)
    lut = np.full((3, 3), REST, dtype=np.int64)
    for k, (mr, mc) in enumerate(MOVES):
        lut[mr + 1, mc + 1] = 3 + k
    return lut[sr + 1, sc + 1]


class RandomScheduler:
    """Uniformly random actions over all 11 ids (the floor of every table).

    :param seed: used only for envs reset without a seed (``seeds[e] is None``).
    """

    def __init__(self, seed: int | None = None):
        self.seed = seed
        self._rngs: list[np.random.Generator] = []

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if seeds is None and self.seed is not None:
            seeds = [self.seed + e for e in range(n_envs)]
        self._rngs = env_rngs(n_envs, seeds)

    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        E, U = obs.shape[:2]
        if len(self._rngs) != E:
            raise RuntimeError("RandomScheduler: call reset(n_envs) before act()")
        return np.stack([rng.integers(0, N_ACTIONS, size=U) for rng in self._rngs])

    def __repr__(self) -> str:
        return "RandomScheduler()"


class AlwaysServeScheduler:
    """Every UAV serves every slot and never charges (shows the cost of ignoring energy)."""

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        pass

    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        return np.full(obs.shape[:2], SERVE, dtype=np.int64)

    def __repr__(self) -> str:
        return "AlwaysServeScheduler()"


class GreedyScheduler:
    """A decentralised greedy rule on the local observation only.

    Per UAV and slot, with ``r_q`` the remaining demand (UAVs still needed) of each observed
    cell, read from channel 0 and with the UAV's own service of last slot added back (it
    lowered ``d'`` itself, and leaving because of its own service would be absurd):

    1. **Charging latch.** Below ``low_battery`` (fraction of b_max) the UAV enters charging
       mode and keeps it until its battery reaches ``charge_target``. In charging mode it
       CHARGEs when its cell shows a free slot (or when it charged successfully last slot: it
       may hold the last free slot, which then reads 0), else flies toward the nearest
       observed station with free slots (Chebyshev distance; ties: more free slots), else
       wanders (below). With less than ``fly_kj`` left and no slot here it RESTs.
    2. **Serve or move.** The value of serving from cell p is
       ``V(p) = sum_{q in S(p)} w(r_q)`` with ``w(0) = 0``, ``w(r) = 1/r``: a cell that
       needs r more UAVs credits 1/r, its share if r UAVs join, so a cell one server short
       counts fully and UAVs are drawn toward partners (d_a >= 2 needs co-located servers).
       It SERVEs when ``V(here) > 0`` and ``V(here) >= serve_ratio * max V`` over the 3x3
       block; otherwise it flies to the best neighbour with probability ``move_prob``
       (else serves anyway) — the coin breaks the symmetry of two UAVs that would swap
       places forever. When no cell of the block has demand it wanders.
    3. **Wander.** Fly in a persistent random direction, redrawn when that move would leave
       the grid (seen in the mask channel).

    :param low_battery: battery fraction below which charging mode starts.
    :param charge_target: battery fraction at which charging mode ends.
    :param serve_ratio: serve when the local value is at least this fraction of the best.
    :param move_prob: probability of moving toward a better neighbour cell.
    """

    def __init__(self, low_battery: float = 0.25, charge_target: float = 0.95,
                 serve_ratio: float = 0.9, move_prob: float = 0.5):
        for name, v in (("low_battery", low_battery), ("charge_target", charge_target),
                        ("serve_ratio", serve_ratio), ("move_prob", move_prob)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v <= 1:
                raise ValueError(f"{name}: expected a number in [0, 1], got {v!r}")
        if charge_target <= low_battery:
            raise ValueError(f"charge_target: expected > low_battery={low_battery}, "
                             f"got {charge_target!r}")
        self.low_battery = float(low_battery)
        self.charge_target = float(charge_target)
        self.serve_ratio = float(serve_ratio)
        self.move_prob = float(move_prob)
        self._config: ScenarioConfig | None = None

    # ------------------------------------------------------------------ setup
    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if config is None:
            raise ValueError("config: GreedyScheduler.reset needs the ScenarioConfig "
                             "(service radius, energy costs, demand scale)")
        if config is not self._config:
            self._setup(config)
        U = config.n_uavs
        self._rngs = env_rngs(n_envs, seeds)
        self._charging = np.zeros((n_envs, U), dtype=bool)
        self._last_action = np.full((n_envs, U), REST, dtype=np.int64)
        self._last_battery = np.full((n_envs, U), np.nan)
        self._direction = np.stack([rng.integers(0, 8, size=U) for rng in self._rngs])

    def _setup(self, config: ScenarioConfig) -> None:
        self._config = config
        g = geometry_for(config)
        self._half, self._window = g.half, g.window
        self._max_d = max_demand(config)
        self._fly = config.fly_kj / config.battery_kj
        # Candidate cells: here (offset 0) then the 8 FLY targets, in action order.
        cand = np.vstack([np.zeros((1, 2), dtype=np.int64), MOVES])
        # idx[c, s]: window index of serve offset s around candidate c; valid where inside.
        pos = cand[:, None, :] + g.serve_offsets[None, :, :] + g.half
        self._cand_valid = ((pos >= 0) & (pos < g.window)).all(axis=2)
        pos = np.clip(pos, 0, g.window - 1)
        self._cand_idx = pos[..., 0] * g.window + pos[..., 1]
        self._own_idx = self._cand_idx[0][self._cand_valid[0]]
        self._cand_cell = (cand[:, 0] + g.half) * g.window + (cand[:, 1] + g.half)
        wr, wc = np.divmod(np.arange(g.window * g.window), g.window)
        self._off_r, self._off_c = wr - g.half, wc - g.half
        self._cheb = np.maximum(np.abs(self._off_r), np.abs(self._off_c))

    # ------------------------------------------------------------------ policy
    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        if self._config is None:
            raise RuntimeError("GreedyScheduler: call reset(n_envs, config=...) first")
        E, U = obs.shape[:2]
        flat = obs.reshape(E, U, obs.shape[2], -1)
        battery = flat[:, :, 3, self._cand_cell[0]].astype(np.float64)
        demand = np.rint(flat[:, :, 0] * self._max_d)
        free = flat[:, :, 1]
        exists = flat[:, :, 2] > 0
        served_last = self._last_action == SERVE
        demand[..., self._own_idx] += served_last[..., None]

        # 1. Charging latch (with hysteresis).
        self._charging |= battery < self.low_battery
        self._charging &= battery < self.charge_target
        charged_ok = (self._last_action == CHARGE) & (battery > self._last_battery)
        at_free = (free[..., self._cand_cell[0]] > 0) | charged_ok
        station = np.where(free > 0, self._cheb - free / (free.max() + 1.0), np.inf)
        nearest = station.argmin(axis=2)
        seen_station = np.isfinite(station.min(axis=2))
        to_station = step_toward(self._off_r[nearest], self._off_c[nearest])

        # 2. Serve or move, by V(p) over the 3x3 block.
        w = np.where(demand > 0, 1.0 / np.maximum(demand, 1.0), 0.0)
        value = (w[..., self._cand_idx] * self._cand_valid).sum(axis=3)  # (E, U, 9)
        cand_exists = exists[..., self._cand_cell]
        value = np.where(cand_exists, value, -np.inf)
        best = value.argmax(axis=2)
        best_v = value.max(axis=2)
        here_v = value[..., 0]
        serve_ok = (here_v > 0) & (here_v >= self.serve_ratio * best_v)
        coin = np.stack([rng.random(U) for rng in self._rngs]) < self.move_prob
        move_best = np.where(best > 0, 2 + best, SERVE)  # candidate c >= 1 is FLY 3 + c - 1

        # 3. Wander: redraw the direction where it would leave the grid.
        dir_exists = np.take_along_axis(cand_exists[..., 1:], self._direction[..., None],
                                        axis=2)[..., 0]
        if (~dir_exists).any():
            for e, u in zip(*np.nonzero(~dir_exists)):
                legal = np.flatnonzero(cand_exists[e, u, 1:])
                self._direction[e, u] = self._rngs[e].choice(legal)
        wander = 3 + self._direction

        act = np.where(serve_ok, SERVE,
                       np.where(best_v > 0, np.where(coin, move_best,
                                                     np.where(here_v > 0, SERVE, move_best)),
                                wander))
        low = np.where(at_free, CHARGE, np.where(seen_station, to_station, wander))
        low = np.where(~at_free & (battery < self._fly), REST, low)
        act = np.where(self._charging, low, act)
        self._last_action = act
        self._last_battery = battery
        return act.astype(np.int64)

    def __repr__(self) -> str:
        return (f"GreedyScheduler(low_battery={self.low_battery}, "
                f"charge_target={self.charge_target})")

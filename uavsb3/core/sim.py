"""The batched simulator: the one place where the slot rules live (docs/model.md §4–§6).

All state is held batch-first, ``(n_envs, n_uavs, ...)`` like VMAS, and one :meth:`UAVSim.step`
advances every env by one slot with array operations only (no Python loop over UAVs or envs).
The PettingZoo env and both VecEnv backends are thin faces on this class.

Turn order
    Every slot each env draws a fresh uniformly random order of its UAVs. To keep that draw
    vectorised *and* identical whether an env runs alone or inside a batch, the order is the
    argsort of a counter-based hash (splitmix64) of ``(episode key, slot, uav)``; the episode
    key itself is drawn at reset from the env's own seeded ``numpy.random.Generator``.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from uavsb3.core.config import OBSERVATION_OPTIONS, ScenarioConfig, observation_options
from uavsb3.core.failures import NEVER
from uavsb3.core.geometry import MOVES, Geometry, geometry_for

__all__ = ["UAVSim", "SlotResult", "REST", "SERVE", "CHARGE", "N_ACTIONS", "ACTION_NAMES",
           "N_OBS_CHANNELS", "OBS_CHANNEL_NAMES", "CLUSTER_PEAK", "clustered_demand",
           "obs_channel_names"]

REST, SERVE, CHARGE = 0, 1, 2
N_ACTIONS = 11
ACTION_NAMES = ("rest", "serve", "charge", "fly_n", "fly_ne", "fly_e", "fly_se", "fly_s",
                "fly_sw", "fly_w", "fly_nw")
#: Observation channels (docs/obs.md §7): remaining demand, free slots, mask, own battery.
N_OBS_CHANNELS = 4
#: Their names, then those of the optional own-last-action channels (``obs_own_action``).
OBS_CHANNEL_NAMES = ("remaining_demand", "free_slots", "mask", "battery")
OWN_ACTION_CHANNEL_NAMES = ("served_last", "charged_last", "moved_last")
#: The optional last-chosen-action channel (``obs_last_action``).
LAST_ACTION_CHANNEL_NAMES = ("last_action",)
#: The optional channels of the other UAVs in the disk (``obs_neighbours``).
NEIGHBOUR_CHANNEL_NAMES = ("neighbours", "neighbour_battery")
#: The optional channels of what the earlier UAVs in the disk chose this slot
#: (``obs_intents``, :meth:`UAVSim.observe_with_intents`).
INTENT_CHANNEL_NAMES = ("intent_serve", "intent_charge", "intent_fly")


def obs_channel_names(config: ScenarioConfig) -> tuple[str, ...]:
    """The observation channels of a scenario, in order."""
    # The last-action channel stays last, where the students' extractors look by default.
    return (OBS_CHANNEL_NAMES + (OWN_ACTION_CHANNEL_NAMES if config.obs_own_action else ())
            + (NEIGHBOUR_CHANNEL_NAMES if config.obs_neighbours else ())
            + (INTENT_CHANNEL_NAMES if config.obs_intents else ())
            + (LAST_ACTION_CHANNEL_NAMES if config.obs_last_action else ()))
#: Peak demand at a cluster centre for ``demand="clustered"`` (paper §VI-A: "zero to seven").
CLUSTER_PEAK = 7
_N_CLUSTERS = 2

_U64 = np.uint64
_GOLDEN = _U64(0x9E3779B97F4A7C15)
_MIX1 = _U64(0xBF58476D1CE4E5B9)
_MIX2 = _U64(0x94D049BB133111EB)


def _splitmix64(x: np.ndarray) -> np.ndarray:
    z = x + _GOLDEN
    z = (z ^ (z >> _U64(30))) * _MIX1
    z = (z ^ (z >> _U64(27))) * _MIX2
    return z ^ (z >> _U64(31))


def clustered_demand(rows: int, cols: int, centres: np.ndarray) -> np.ndarray:
    """Two-cluster demand: ``d_a = max_k max(0, 7 - ceil(dist(a, c_k)))``, dist in cells.

    Peak 7 at each centre, 6 at the four neighbours, falling by about one per cell.
    """
    r, c = np.divmod(np.arange(rows * cols), cols)
    cr, cc = np.divmod(np.asarray(centres), cols)
    dist = np.hypot(r[:, None] - cr[None, :], c[:, None] - cc[None, :])
    d = np.maximum(0, CLUSTER_PEAK - np.ceil(dist - 1e-9)).max(axis=1)
    return d.astype(np.int64)


@dataclass
class SlotResult:
    """What one slot produced, for every env of the batch.

    :ivar rewards: ``(E, U)`` float64 per-UAV rewards (None from ``step(rewards=False)``).
    :ivar ssl: ``(E,)`` slot service satisfaction level, sum_a z_a^t.
    :ivar z: ``(E, n_cells)`` z_a^t (either 0 or d_a).
    :ivar truncated: ``(E,)`` True where the episode reached ``horizon``.
    :ivar served: ``(E, U)`` effective SERVE; ``charged``: effective CHARGE; ``moved``: legal FLY.
    :ivar no_energy, off_grid, charge_fail: ``(E, U)`` failure flags.
    """

    rewards: np.ndarray | None
    ssl: np.ndarray
    z: np.ndarray
    truncated: np.ndarray
    served: np.ndarray
    charged: np.ndarray
    moved: np.ndarray
    no_energy: np.ndarray
    off_grid: np.ndarray
    charge_fail: np.ndarray


class UAVSim:
    """``n_envs`` independent copies of one scenario, stepped together.

    :param config: the scenario.
    :param n_envs: number of independent envs in the batch.
    """

    #: The per-env state arrays (leading axis ``n_envs``): everything :meth:`select` copies.
    PER_ENV_ARRAYS = ("row_col", "battery", "demand", "slots", "servers_last", "chargers_last",
                      "own_last", "last_action", "t", "turn_key", "needs_reset", "station_dist",
                      "ssl_sum", "battery_ratio_sum", "action_counts", "fail_counts",
                      "fail_slot", "failed_slots", "working_battery_sum", "working_count")

    def __init__(self, config: ScenarioConfig, n_envs: int = 1):
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs: expected an integer >= 1, got {n_envs!r}")
        self.config = config
        self.n_envs = E = int(n_envs)
        self.n_uavs = U = config.n_uavs
        self.geometry: Geometry = geometry_for(config)
        n = config.n_cells
        self.rngs = [np.random.default_rng() for _ in range(E)]
        self.row_col = np.zeros((E, U, 2), dtype=np.int64)
        self.battery = np.zeros((E, U), dtype=np.float64)
        self.demand = np.zeros((E, n), dtype=np.int64)
        self.slots = np.zeros((E, n), dtype=np.int64)
        self.servers_last = np.zeros((E, n), dtype=np.int64)
        self.chargers_last = np.zeros((E, n), dtype=np.int64)
        # What each UAV's last action did (served, charged, moved), for obs_own_action.
        self.own_last = np.zeros((E, U, 3), dtype=np.float32)
        # The action id each UAV chose last slot, for obs_last_action.
        self.last_action = np.zeros((E, U), dtype=np.int64)
        self.n_obs_channels = len(obs_channel_names(config))
        # The last ``observe(as_config=...)`` view that passed its check (called every slot).
        self._checked_view: ScenarioConfig | None = None
        self.t = np.zeros(E, dtype=np.int64)
        self.turn_key = np.zeros(E, dtype=np.uint64)
        self.needs_reset = np.ones(E, dtype=bool)
        # Chebyshev distance of every cell to the nearest station (for rewards.station_shaping).
        self.station_dist = np.zeros((E, n), dtype=np.float64)
        # Episode accumulators for the metrics of docs/obs.md §10.
        self.ssl_sum = np.zeros(E, dtype=np.float64)
        self.battery_ratio_sum = np.zeros(E, dtype=np.float64)
        self.action_counts = np.zeros((E, 4), dtype=np.int64)  # rest, serve, charge, fly
        self.fail_counts = np.zeros((E, 3), dtype=np.int64)  # no_energy, off_grid, charge_fail
        # UAV drop-out (config.failures): slot each UAV fails at, and the working-UAV metrics.
        self.fail_slot = np.full((E, U), NEVER, dtype=np.int64)
        self.failed_slots = np.zeros(E, dtype=np.int64)
        self.working_battery_sum = np.zeros(E, dtype=np.float64)
        self.working_count = np.zeros(E, dtype=np.int64)
        self._uav_counter = np.arange(U, dtype=np.uint64)
        self._count_dtype = np.int8 if U < 127 else np.int32  # per-cell server counts
        self._demand_fixed = config.demand_array()
        if self._demand_fixed is not None:
            self._demand_fixed = self._demand_fixed.ravel()
        # Observation scales are config constants, not maxima of the drawn field: a per-field
        # maximum would leak what lies outside the observation disk (docs/obs.md §7).
        self.demand_scale = max(1, CLUSTER_PEAK if self._demand_fixed is None
                                else int(self._demand_fixed.max()))
        self.slot_scale = (config.slots[1] if config.stations is None
                           else max([s for _, _, s in config.stations], default=1))

    # ------------------------------------------------------------------ reset
    def seed(self, env: int, seed: int | None) -> None:
        self.rngs[env] = np.random.default_rng(seed)

    def reset(self, envs: np.ndarray | list[int] | None = None,
              seeds: list[int | None] | None = None) -> None:
        """Reset the given envs (all by default); a non-None seed re-seeds that env first."""
        envs = range(self.n_envs) if envs is None else [int(e) for e in envs]
        for i, e in enumerate(envs):
            if seeds is not None and seeds[i] is not None:
                self.seed(e, seeds[i])
            self._reset_one(e)

    def _reset_one(self, e: int) -> None:
        cfg, rng, n = self.config, self.rngs[e], self.config.n_cells
        if rng is None:
            raise ValueError(f"seeds: env {e} is a copy made by select(copy_rngs=False) and "
                             "has no generator; reset it with a seed")
        rows, cols = cfg.grid
        # Draw order is part of the reproducibility contract: stations, demand, cells, batteries,
        # turn-order key.
        self.slots[e] = 0
        if cfg.stations is None:
            cells = rng.choice(n, size=cfg.n_stations, replace=False)
            self.slots[e, cells] = rng.integers(cfg.slots[0], cfg.slots[1] + 1,
                                                size=cfg.n_stations)
        else:
            for r, c, s in cfg.stations:
                self.slots[e, r * cols + c] = s
        if self._demand_fixed is not None:
            self.demand[e] = self._demand_fixed
        else:
            centres = rng.choice(n, size=_N_CLUSTERS, replace=False)
            self.demand[e] = clustered_demand(rows, cols, centres)
        if cfg.initial_positions == "random":
            flat = rng.integers(0, n, size=self.n_uavs)
            self.row_col[e] = np.stack(np.divmod(flat, cols), axis=1)
        else:
            self.row_col[e] = np.asarray(cfg.initial_positions, dtype=np.int64)
        if cfg.initial_battery == "full":
            self.battery[e] = cfg.battery_kj
        elif cfg.initial_battery == "random" or isinstance(cfg.initial_battery, tuple):
            lo, hi = cfg.battery_range()
            self.battery[e] = rng.uniform(lo, hi, size=self.n_uavs) * cfg.battery_kj
        else:
            self.battery[e] = float(cfg.initial_battery) * cfg.battery_kj
        self.turn_key[e] = np.uint64(rng.integers(0, 2**63, dtype=np.int64))
        # Last draw, so a seed's field, cells, batteries and turn order do not depend on it.
        self.fail_slot[e] = (NEVER if cfg.failures is None
                             else cfg.failures.draw(rng, self.n_uavs, cfg.horizon))
        self.failed_slots[e] = 0
        self.working_battery_sum[e] = 0.0
        self.working_count[e] = 0
        self.station_dist[e] = self._station_distance(self.slots[e])
        self.servers_last[e] = 0
        self.chargers_last[e] = 0
        self.own_last[e] = 0.0
        self.last_action[e] = REST
        self.t[e] = 0
        self.needs_reset[e] = False
        self.ssl_sum[e] = 0.0
        self.battery_ratio_sum[e] = 0.0
        self.action_counts[e] = 0
        self.fail_counts[e] = 0

    def _station_distance(self, slots: np.ndarray) -> np.ndarray:
        rows, cols = self.config.grid
        stations = np.flatnonzero(slots)
        if stations.size == 0:
            return np.zeros(rows * cols)
        r, c = np.divmod(np.arange(rows * cols), cols)
        sr, sc = np.divmod(stations, cols)
        cheb = np.maximum(np.abs(r[:, None] - sr[None, :]), np.abs(c[:, None] - sc[None, :]))
        return cheb.min(axis=1).astype(np.float64)

    def _shaping_potential(self, battery: np.ndarray, cell: np.ndarray) -> np.ndarray:
        """Phi_u = -w (1 - b_u/b_max) dist_u (see RewardConfig.station_shaping)."""
        dist = np.take_along_axis(self.station_dist, cell, axis=1)
        return (-self.config.rewards.station_shaping
                * (1.0 - battery / self.config.battery_kj) * dist)

    def select(self, envs: np.ndarray | Sequence[int], copy_rngs: bool = True) -> UAVSim:
        """A new batch whose env ``i`` is an independent copy of env ``envs[i]`` of this one
        (an index may repeat): same state, same turn order to come, its own arrays.

        What a lookahead planner steps (:class:`~uavsb3.schedulers.rollout.RolloutScheduler`);
        this batch is left as it is. The copies share the (read-only) geometry and config.

        :param copy_rngs: also copy each env's generator (what a later unseeded ``reset``
            draws from). Stepping never draws from it, so a planner that only steps the copies
            passes False (copying a generator costs more than copying the state) and a copy
            must then be reset with a seed.
        """
        idx = np.asarray(envs, dtype=np.int64).ravel()
        if idx.size == 0 or idx.min() < 0 or idx.max() >= self.n_envs:
            raise ValueError(f"envs: expected indices in [0, {self.n_envs - 1}], got "
                             f"{idx.tolist()[:8]}")
        out = copy.copy(self)
        for name in self.PER_ENV_ARRAYS:
            setattr(out, name, getattr(self, name)[idx].copy())
        out.rngs = ([copy.deepcopy(self.rngs[i]) for i in idx] if copy_rngs
                    else [None] * int(idx.size))
        out.n_envs = int(idx.size)
        return out

    # ------------------------------------------------------------------ derived state
    @property
    def cell(self) -> np.ndarray:
        """``(E, U)`` flat cell index of every UAV."""
        return self.row_col[..., 0] * self.config.grid[1] + self.row_col[..., 1]

    @property
    def failed(self) -> np.ndarray:
        """``(E, U)`` True for the UAVs that are down in the current slot (config.failures)."""
        return self.t[:, None] >= self.fail_slot

    def turn_rank(self) -> np.ndarray:
        """``(E, U)`` position of each UAV in this slot's turn order (0 acts first)."""
        return self._turn_order()[1]

    def turn_order(self) -> np.ndarray:
        """``(E, U)`` this slot's turn order: entry ``[e, k]`` is the UAV of env ``e`` at
        position ``k`` (0 acts first). Known before anyone chooses (it depends on the
        episode's key and the slot only), and the one :meth:`step` then uses for charging
        and serving credit; :meth:`observe_with_intents` reads it too."""
        return self._turn_order()[0]

    def _turn_order(self) -> tuple[np.ndarray, np.ndarray]:
        """``(E, U)`` this slot's turn order (the UAVs, first to act first) and its inverse,
        :meth:`turn_rank`."""
        counter = self.t.astype(np.uint64)[:, None] * _U64(self.n_uavs) + self._uav_counter
        keys = _splitmix64(_splitmix64(self.turn_key[:, None] ^ _GOLDEN) + counter)
        order = np.argsort(keys, axis=1, kind="stable")
        rank = np.empty_like(order)
        np.put_along_axis(rank, order, np.arange(self.n_uavs)[None, :], axis=1)
        return order, rank

    # ------------------------------------------------------------------ step
    def check_actions(self, actions: np.ndarray) -> np.ndarray:
        actions = np.asarray(actions)
        want = (self.n_envs, self.n_uavs)
        if actions.shape != want:
            raise ValueError(f"actions: expected shape {want}, got {actions.shape}")
        floating = np.issubdtype(actions.dtype, np.floating)
        integral = np.issubdtype(actions.dtype, np.integer) or (
            floating and np.array_equal(actions, np.round(actions)))
        if not integral:
            raise ValueError(f"actions: expected integer action ids, got {actions.dtype}")
        if actions.size and (actions.min() < 0 or actions.max() >= N_ACTIONS):
            bad = actions[(actions < 0) | (actions >= N_ACTIONS)].ravel()[0]
            raise ValueError(f"actions: expected ids in [0, {N_ACTIONS - 1}], got {bad}")
        if self.needs_reset.any():
            envs = np.flatnonzero(self.needs_reset).tolist()
            raise RuntimeError(f"step() called on env(s) {envs} that need reset() "
                               "(episode truncated at horizon, or never reset)")
        return actions.astype(np.int64)

    def step(self, actions: np.ndarray, rewards: bool = True) -> SlotResult:
        """Advance every env by one slot (docs/model.md §4–§5).

        :param actions: ``(E, U)`` action ids in [0, 10].
        :param rewards: compute the per-UAV rewards; False leaves the result's ``rewards``
            None and everything else as it is (the state, the SSL, the metrics), for a
            planner that steps copies for their SSL alone.
        """
        a = self.check_actions(actions)
        cfg, rw = self.config, self.config.rewards
        # A failed UAV's action is a REST without effect (config.failures).
        down = self.failed if cfg.failures is not None else None
        if down is not None:
            a = np.where(down, REST, a)
        b = self.battery
        cell = self.cell
        # The turn order decides who charges and who is paid; without the rewards it is
        # drawn only where two UAVs may want one station's slots (_charge).
        order, rank = self._turn_order() if rewards else (None, None)

        serve = a == SERVE
        fly = a >= 3
        charge = a == CHARGE
        serve_ok = serve & (b >= cfg.serve_kj)
        fly_energy = fly & (b >= cfg.fly_kj)
        no_energy = (serve & ~serve_ok) | (fly & ~fly_energy)

        # FLY (eq. 8): a move off the grid leaves the UAV where it is and spends nothing.
        delta = MOVES[np.clip(a - 3, 0, 7)] * fly_energy[..., None]
        target = self.row_col + delta
        rows, cols = cfg.grid
        inside = ((target[..., 0] >= 0) & (target[..., 0] < rows)
                  & (target[..., 1] >= 0) & (target[..., 1] < cols))
        moved = fly_energy & inside
        off_grid = fly_energy & ~inside

        charged, charge_fail = self._charge(charge, cell, rank, b)
        serve_reward, z, n_servers = self._serve(serve_ok, cell, rank, order, rewards)

        # Energy, eq. (9), with 0 <= b <= b_max: SERVE/FLY only happen when b covers them.
        b_new = (b + charged * cfg.charge_kj - serve_ok * cfg.serve_kj - moved * cfg.fly_kj)
        np.minimum(b_new, cfg.battery_kj, out=b_new)
        self.battery = b_new
        self.row_col = np.where(moved[..., None], target, self.row_col)
        reward = None
        if rewards:
            reward = (rw.serve_scale * serve_reward
                      + rw.fly * moved + rw.off_grid * off_grid + rw.no_energy * no_energy
                      + np.where(charged, rw.charge * (1.0 - b / cfg.battery_kj), 0.0)
                      + rw.charge_fail * charge_fail)
            if rw.station_shaping:
                reward = (reward + self._shaping_potential(b_new, self.cell)
                          - self._shaping_potential(b, cell))
            if rw.energy_potential:
                # Potential-based energy term Phi = lambda b / b_max
                # (RewardConfig.energy_potential).
                reward = reward + (rw.energy_potential / cfg.battery_kj
                                   * (rw.shaping_gamma * b_new - b))
        self.servers_last = n_servers
        self.chargers_last = self._count_per_cell(cell, charged)
        # Kept whatever the options: observe(as_config=...) may show it to another observer.
        self.own_last = np.stack([serve_ok, charged, moved], axis=-1).astype(np.float32)
        self.last_action = a
        self.t += 1

        ssl = z.sum(axis=1).astype(np.float64)
        if rewards and rw.team_coverage:
            reward = reward + rw.team_coverage * (ssl / self.n_uavs)[:, None]
        self.ssl_sum += ssl
        self.battery_ratio_sum += b_new.mean(axis=1) / cfg.battery_kj
        kinds = np.stack([a == REST, serve, charge, fly], axis=-1)
        if down is not None:  # failed UAVs: out of the shares and of the residual energy
            working = ~down
            kinds &= working[..., None]
            self.failed_slots += down.sum(axis=1)
            self.working_battery_sum += (b_new * working).sum(axis=1) / cfg.battery_kj
            self.working_count += working.sum(axis=1)
        self.action_counts += kinds.sum(axis=1)
        self.fail_counts += np.stack([no_energy, off_grid, charge_fail], axis=-1).sum(axis=1)
        truncated = self.t >= cfg.horizon
        self.needs_reset |= truncated
        return SlotResult(reward, ssl, z, truncated, serve_ok, charged, moved, no_energy,
                          off_grid, charge_fail)

    def _charge(self, charge: np.ndarray, cell: np.ndarray, rank: np.ndarray | None,
                b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Constraint (3)/(7): free slots go to eligible chargers in turn order (``rank``,
        :meth:`turn_rank`'s, computed when None and needed)."""
        slots_here = np.take_along_axis(self.slots, cell, axis=1)
        eligible = charge & (slots_here > 0) & (b < self.config.battery_kj)
        charged = np.zeros_like(eligible)
        # Only the envs where someone may charge (the pairwise count is U² per env).
        e = np.flatnonzero(eligible.any(axis=1))
        if e.size:
            rank_e = (self.turn_rank() if rank is None else rank)[e]
            cell_e, eligible_e = cell[e], eligible[e]
            # earlier[e, u] = eligible chargers in u's cell whose turn comes before u's.
            same_cell = cell_e[:, :, None] == cell_e[:, None, :]
            before = rank_e[:, None, :] < rank_e[:, :, None]
            earlier = (same_cell & before & eligible_e[:, None, :]).sum(axis=2)
            charged[e] = eligible_e & (earlier < slots_here[e])
        return charged, charge & ~charged

    def _serve(self, serve_ok: np.ndarray, cell: np.ndarray, rank: np.ndarray,
               order: np.ndarray | None = None, rewards: bool = True,
               ) -> tuple[np.ndarray | None, np.ndarray, np.ndarray]:
        """z_a (eq. 1) and each server's reward: d_a of every satisfied subarea it serves
        where it is among the first d_a servers in turn order (paper §V-A).

        :param order: the turn order whose inverse is ``rank`` (computed when not given).
        :param rewards: False: the servers' rewards are not computed (None), nor the turn
            order they need.
        """
        U = serve_ok.shape[1]
        d = self.demand
        if not rewards:  # the servers of each subarea, in any order
            covers = self.geometry.serve_table[cell.T]
            covers &= serve_ok.T[..., None]
            count = covers[0].astype(self._count_dtype)
            for k in range(1, U):
                count += covers[k]
            n_servers = count.astype(np.int64)
            return None, np.where((n_servers >= d) & (d > 0), d, 0), n_servers
        if order is None:
            order = np.argsort(rank, axis=1)
        env = np.arange(serve_ok.shape[0])[:, None]
        cell_ord, serve_ord = cell[env, order], serve_ok[env, order]
        # Turn position first, (U, E, n): the running count over turns is a sum of
        # contiguous rows, added row by row (numpy's cumsum over the first axis walks each
        # column alone, many times slower).
        covers = self.geometry.serve_table[cell_ord.T]
        covers &= serve_ord.T[..., None]
        upto = np.empty(covers.shape, dtype=self._count_dtype)
        upto[0] = covers[0]
        for k in range(1, U):
            np.add(upto[k - 1], covers[k], out=upto[k])
        n_servers = upto[-1].astype(np.int64)
        satisfied = (n_servers >= d) & (d > 0)
        # A server is among the first d_a servers of a when fewer than d_a came before it
        # (d_a above U can never be met, so clipping it keeps the small count dtype exact).
        d_small = np.minimum(d, U + 1).astype(self._count_dtype)
        first = covers & ((upto - covers) < d_small)
        paid = np.where(satisfied, d, 0).astype(np.float32)  # exact: integers far below 2**24
        reward_ord = np.matmul(first.transpose(1, 0, 2).astype(np.float32), paid[..., None])
        reward = reward_ord[env, rank, 0].astype(np.float64)
        z = np.where(satisfied, d, 0)
        return reward, z, n_servers

    def _count_per_cell(self, cell: np.ndarray, flags: np.ndarray) -> np.ndarray:
        n = self.config.n_cells
        idx = (np.arange(self.n_envs)[:, None] * n + cell)[flags]
        return np.bincount(idx, minlength=self.n_envs * n).reshape(self.n_envs, n)

    # ------------------------------------------------------------------ observation
    def remaining_demand(self, e: int | None = None) -> np.ndarray:
        """``(E, n_cells)`` d'_a = max(0, d_a - servers of a in the last slot); ``(n_cells,)``
        of env ``e`` alone when ``e`` is given."""
        rows = slice(None) if e is None else e
        return np.maximum(0, self.demand[rows] - self.servers_last[rows])

    def free_slots(self, e: int | None = None) -> np.ndarray:
        """``(E, n_cells)`` l'_m = slots - UAVs that charged there in the last slot; ``(n_cells,)``
        of env ``e`` alone when ``e`` is given."""
        rows = slice(None) if e is None else e
        return self.slots[rows] - self.chargers_last[rows]

    def observe(self, as_config: ScenarioConfig | None = None,
                rows: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """``(E, U, C, W, W)`` float32 observations (docs/obs.md §7).

        :param as_config: observe as an agent of this scenario would: it may differ from the
            simulator's config in the observation options only
            (:data:`~uavsb3.core.config.OBSERVATION_OPTIONS`), e.g. a teacher that reads other
            channels than the learner the simulator was built for (default: the sim's own).
        :param rows: ``(envs, uavs)``, two ``(K,)`` index arrays: only those UAVs' rows,
            ``(K, C, W, W)``, equal to ``observe()[envs, uavs]`` but built alone (what a
            planner that evaluates a few rows of many copies asks for).
        :raises ValueError: when ``as_config`` differs in anything else (the rules, the field,
            the observation radius).
        """
        cfg = self.config if as_config is None else self._observation_config(as_config)
        if rows is None:
            return self._observe(cfg)
        envs, uavs = (np.asarray(i, dtype=np.int64).ravel() for i in rows)
        if envs.shape != uavs.shape:
            raise ValueError(f"rows: expected two index arrays of one shape, got "
                             f"{envs.shape} and {uavs.shape}")
        if cfg.obs_neighbours:  # the neighbour maps are built over whole envs
            return self._observe(cfg)[envs, uavs]
        return self._observe(cfg, envs, uavs)

    def observe_with_intents(self, chosen: np.ndarray, upto: int | np.ndarray | None = None,
                             as_config: ScenarioConfig | None = None,
                             rows: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """:meth:`observe` with the intent channels (``obs_intents``, docs/obs.md §7) filled
        from the actions already chosen this slot: UAV u's shows what the UAVs inside its
        observation disk that come before it in this slot's turn order (:meth:`turn_order`)
        chose, and nothing of itself or of the later ones.

        :param chosen: ``(E, U)`` action ids of this slot; only those of the UAVs whose turn
            position is below ``upto`` are read (the others may hold anything, e.g. -1).
        :param upto: turn position (an int, or one per env, ``(E,)``): the UAVs at positions
            ``0 .. upto - 1`` have chosen. Default U: all of them. The row of the UAV at
            position k is final once ``upto >= k``; a decentralised policy acting in turn
            order reads row ``turn_order()[:, k]`` with ``upto=k``.
        :param as_config: as in :meth:`observe` (it must have ``obs_intents``).
        :param rows: as in :meth:`observe`: only those UAVs' rows, ``(K, C, W, W)``.
        :raises ValueError: naming ``obs_intents`` when the observed scenario does not have
            it, or the argument that is malformed.
        """
        cfg = self.config if as_config is None else self._observation_config(as_config)
        if not cfg.obs_intents:
            raise ValueError("obs_intents: observe_with_intents needs a scenario with "
                             "obs_intents=True (the observed config has it False)")
        intents = self._check_intents(chosen, upto)
        if rows is None:
            return self._observe(cfg, intents=intents)
        envs, uavs = (np.asarray(i, dtype=np.int64).ravel() for i in rows)
        if envs.shape != uavs.shape:
            raise ValueError(f"rows: expected two index arrays of one shape, got "
                             f"{envs.shape} and {uavs.shape}")
        if cfg.obs_neighbours:  # the neighbour maps are built over whole envs
            return self._observe(cfg, intents=intents)[envs, uavs]
        return self._observe(cfg, envs, uavs, intents)

    def _check_intents(self, chosen: np.ndarray, upto: int | np.ndarray | None
                       ) -> tuple[np.ndarray, np.ndarray]:
        """``(chosen, known)``: the checked actions and ``(E, U)`` True for the UAVs that have
        chosen (turn position below ``upto``)."""
        E, U = self.n_envs, self.n_uavs
        chosen = np.asarray(chosen)
        if chosen.shape != (E, U) or not np.issubdtype(chosen.dtype, np.integer):
            raise ValueError(f"chosen: expected an integer array of shape {(E, U)}, got "
                             f"{chosen.dtype} of shape {chosen.shape}")
        upto_arr = np.full(E, U) if upto is None else np.asarray(upto)
        if upto_arr.ndim == 0:
            upto_arr = np.full(E, upto_arr)
        if (upto_arr.shape != (E,) or not np.issubdtype(upto_arr.dtype, np.integer)
                or upto_arr.min() < 0 or upto_arr.max() > U):
            raise ValueError(f"upto: expected a turn position in [0, {U}] (an int or one per "
                             f"env), got {upto!r}")
        known = self.turn_rank() < upto_arr[:, None]
        bad = known & ((chosen < 0) | (chosen >= N_ACTIONS))
        if bad.any():
            raise ValueError(f"chosen: expected ids in [0, {N_ACTIONS - 1}] for the UAVs that "
                             f"have chosen, got {chosen[bad][0]}")
        chosen = chosen.astype(np.int64)
        if self.config.failures is not None:  # a failed UAV's choice is a REST (step's rule)
            chosen = np.where(self.failed, REST, chosen)
        return chosen, known

    def _intent_maps(self, intents: tuple[np.ndarray, np.ndarray], envs: np.ndarray,
                     uavs: np.ndarray) -> np.ndarray:
        """``(K, 3, W*W)``: the intent channels of the observers ``envs[k], uavs[k]``.

        A source UAV v counts for observer u when it comes earlier in the turn order, has
        chosen, and hovers inside u's observation disk. Its SERVE marks the cells it covers,
        its CHARGE its own cell, its FLY the target cell; each as a count n over the window
        cell, shown as ``min(n, D) / D``, ``min(n, L) / L`` and ``1 - 2**-n`` (docs/obs.md §7).
        """
        chosen, known = intents
        g = self.geometry
        half, W = g.half, g.window
        K, W2 = envs.size, W * W
        rank = self.turn_rank()[envs]                                   # (K, U)
        earlier = rank < rank[np.arange(K), uavs][:, None]
        offset = self.row_col[envs] - self.row_col[envs, uavs][:, None]  # (K, U, 2)
        in_window = (np.abs(offset) <= half).all(axis=2)
        pos = np.where(in_window, (offset[..., 0] + half) * W + offset[..., 1] + half, 0)
        seen = in_window & g.disk.ravel()[pos] & earlier & known[envs]
        act = chosen[envs]
        stamps = self._serve_stamps()
        serving = (seen & (act == SERVE)).astype(np.float32)
        n_serve = np.matmul(serving[:, None, :], stamps[pos])[:, 0]     # (K, W2)
        n_serve *= g.window_mask[self.cell[envs, uavs]]
        rows_k = np.arange(K)[:, None] * W2
        charging = seen & (act == CHARGE)
        n_charge = np.bincount((rows_k + pos)[charging], minlength=K * W2).reshape(K, W2)
        n_fly = self._fly_targets(seen & (act >= 3), act, offset, envs, uavs)
        out = np.empty((K, 3, W2), dtype=np.float32)
        out[:, 0] = np.minimum(n_serve, self.demand_scale) / self.demand_scale
        out[:, 1] = np.minimum(n_charge, self.slot_scale) / self.slot_scale
        out[:, 2] = 1.0 - 0.5 ** n_fly
        return out

    def _fly_targets(self, flying: np.ndarray, act: np.ndarray, offset: np.ndarray,
                     envs: np.ndarray, uavs: np.ndarray) -> np.ndarray:
        """``(K, W*W)`` counts of the FLY targets of the ``flying`` sources that land on a
        cell of the observer's disk (a FLY off the field, or out of the disk, shows nothing)."""
        g = self.geometry
        half, W = g.half, g.window
        K, W2 = envs.size, W * W
        rel = offset + MOVES[np.clip(act - 3, 0, 7)]                    # target - observer
        in_window = (np.abs(rel) <= half).all(axis=2)
        tpos = np.where(in_window, (rel[..., 0] + half) * W + rel[..., 1] + half, 0)
        # window_mask is 1 only on real cells of the disk, so it also drops off-grid targets.
        real = g.window_mask[self.cell[envs, uavs]][np.arange(K)[:, None], tpos] > 0
        hit = flying & in_window & real
        idx = (np.arange(K)[:, None] * W2 + tpos)[hit]
        return np.bincount(idx, minlength=K * W2).reshape(K, W2)

    def _serve_stamps(self) -> np.ndarray:
        """``(W*W, W*W)`` float32, ``[p, q]`` 1 where a server at window position p covers
        window position q (both relative to one observer; the service disk of docs/model.md
        §2); built on first use."""
        stamps = getattr(self, "_stamps", None)
        if stamps is None:
            W = self.geometry.window
            i, j = np.divmod(np.arange(W * W), W)
            dist = np.hypot(i[None, :] - i[:, None], j[None, :] - j[:, None])
            # The tolerance of geometry.disk_offsets: offsets exactly on the circle count.
            covers = dist * self.config.cell_m <= self.config.service_radius_m + 1e-9
            stamps = self._stamps = covers.astype(np.float32)
        return stamps

    def _observe(self, cfg: ScenarioConfig, envs: np.ndarray | None = None,
                 uavs: np.ndarray | None = None,
                 intents: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """:meth:`observe` as ``cfg`` observes, of every UAV or of the rows ``envs, uavs``
        (no neighbour channels then); ``intents`` (:meth:`_check_intents`) fills the intent
        channels, which read 0 without it."""
        n_channels = len(obs_channel_names(cfg))
        g = self.geometry
        E, U, W, n = self.n_envs, self.n_uavs, g.window, self.config.n_cells
        # Maps with one trailing zero column: the sentinel cell of ``window_cells``.
        maps = np.zeros((2, E, n + 1), dtype=np.float32)
        maps[0, :, :n] = self.remaining_demand() / self.demand_scale
        maps[1, :, :n] = self.free_slots() / self.slot_scale
        if envs is None:
            lead, cell, battery = (E, U), self.cell, self.battery
            offset = (np.arange(E) * (n + 1))[:, None, None]
            last_action, own_last = self.last_action, self.own_last
        else:
            lead = (envs.size,)
            cell = self.cell[envs, uavs]
            battery, offset = self.battery[envs, uavs], (envs * (n + 1))[:, None]
            last_action, own_last = self.last_action[envs, uavs], self.own_last[envs, uavs]
        flat = (g.window_cells[cell] + offset).ravel()
        obs = np.empty((*lead, n_channels, W * W), dtype=np.float32)
        obs[..., 0, :] = maps[0].ravel()[flat].reshape(*lead, W * W)
        obs[..., 1, :] = maps[1].ravel()[flat].reshape(*lead, W * W)
        obs[..., 2, :] = g.window_mask[cell]
        obs[..., 3, :] = (battery / self.config.battery_kj)[..., None]
        extra = N_OBS_CHANNELS
        if cfg.obs_own_action:
            obs[..., extra:extra + 3, :] = own_last[..., None]
            extra += 3
        if cfg.obs_neighbours:
            obs[..., extra:extra + 2, :] = self._neighbour_maps(flat, cell)
            extra += 2
        if cfg.obs_intents:
            obs[..., extra:extra + 3, :] = (0.0 if intents is None
                                            else self._intents_of(intents, lead, envs, uavs))
            extra += 3
        if cfg.obs_last_action:
            obs[..., extra, :] = (last_action / (N_ACTIONS - 1))[..., None]
        return obs.reshape(*lead, n_channels, W, W)

    def _intents_of(self, intents: tuple[np.ndarray, np.ndarray], lead: tuple[int, ...],
                    envs: np.ndarray | None, uavs: np.ndarray | None) -> np.ndarray:
        """The intent channels shaped as :meth:`_observe`'s rows (``lead``)."""
        if envs is None:
            envs, uavs = np.divmod(np.arange(self.n_envs * self.n_uavs), self.n_uavs)
        return self._intent_maps(intents, envs, uavs).reshape(*lead, 3, -1)

    def _observation_config(self, as_config: ScenarioConfig) -> ScenarioConfig:
        """``as_config`` after checking that only observation options set it apart."""
        if as_config is self.config or as_config is self._checked_view:
            return as_config
        if not isinstance(as_config, ScenarioConfig):
            raise ValueError(f"as_config: expected a ScenarioConfig, got "
                             f"{type(as_config).__name__}")
        own = observation_options(as_config)
        if self.config.replace(**own) != as_config:
            theirs, mine = as_config.to_dict(), self.config.to_dict()
            differ = sorted(k for k in mine if k not in own and mine[k] != theirs.get(k))
            raise ValueError(f"as_config: may differ from the simulator's scenario in the "
                             f"observation options only ({list(OBSERVATION_OPTIONS)}); it "
                             f"also differs in {differ}")
        self._checked_view = as_config
        return as_config

    def _neighbour_maps(self, flat: np.ndarray, cell: np.ndarray) -> np.ndarray:
        """``(E, U, 2, W*W)``: the other UAVs over each window cell, ``1 - 2**-count``, and
        their mean ``b / b_max`` there (0 where none); 0 outside the disk (docs/obs.md §7).

        ``flat`` indexes the ``(E, n_cells + 1)`` maps of :meth:`observe` (the last column is
        the sentinel of positions off the grid or outside the disk, kept empty here)."""
        E, U, n = self.n_envs, self.n_uavs, self.config.n_cells
        b = self.battery / self.config.battery_kj
        at = (cell + (np.arange(E) * (n + 1))[:, None]).ravel()
        count = np.bincount(at, minlength=E * (n + 1)).astype(np.float64)
        charge = np.bincount(at, weights=b.ravel(), minlength=E * (n + 1))
        # Seen from UAV u, its own cell (the window's centre) holds the others only.
        own = self.geometry.window_cells[cell] == cell[..., None]
        others = count[flat].reshape(E, U, -1) - own
        charge_others = charge[flat].reshape(E, U, -1) - own * b[..., None]
        mean_b = np.divide(charge_others, others, out=np.zeros_like(others), where=others > 0)
        # A difference of float sums can land a rounding error below 0 or above 1.
        return np.stack([1.0 - 0.5 ** others, np.clip(mean_b, 0.0, 1.0)], axis=2)

    # ------------------------------------------------------------------ action masks
    def action_masks(self, rows: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """``(E, U, 11)`` bool: the actions each UAV knows can take effect (docs/obs.md §8).

        From the UAV's own knowledge only: REST always; SERVE when ``b >= serve_kj``; FLY in a
        direction when ``b >= fly_kj`` and the target cell exists; CHARGE when its cell holds a
        station and ``b < b_max`` (contention for the last slot can still fail it). Computed
        from the current state, i.e. the one the latest observation was taken in.

        :param rows: ``(envs, uavs)``: only those UAVs' masks, ``(K, 11)``, equal to
            ``action_masks()[envs, uavs]`` (see :meth:`observe`).
        """
        cfg = self.config
        if rows is None:
            b, row_col = self.battery, self.row_col
            slots_here = np.take_along_axis(self.slots, self.cell, axis=1)
        else:
            envs, uavs = (np.asarray(i, dtype=np.int64).ravel() for i in rows)
            b, row_col = self.battery[envs, uavs], self.row_col[envs, uavs]
            slots_here = self.slots[envs, self.cell[envs, uavs]]
        masks = np.empty((*b.shape, N_ACTIONS), dtype=bool)
        masks[..., REST] = True
        masks[..., SERVE] = b >= cfg.serve_kj
        masks[..., CHARGE] = (slots_here > 0) & (b < cfg.battery_kj)
        target = row_col[..., None, :] + MOVES  # (..., 8, 2)
        n_rows, n_cols = cfg.grid
        inside = ((target[..., 0] >= 0) & (target[..., 0] < n_rows)
                  & (target[..., 1] >= 0) & (target[..., 1] < n_cols))
        masks[..., 3:] = inside & (b >= cfg.fly_kj)[..., None]
        if cfg.failures is not None:  # a failed UAV can only REST
            failed = self.failed if rows is None else self.failed[envs, uavs]
            masks &= ~failed[..., None]
            masks[..., REST] = True
        return masks

    # ------------------------------------------------------------------ metrics
    def episode_metrics(self, e: int) -> dict[str, float | int]:
        """The metrics (docs/obs.md §10) of env ``e``'s episode so far (final at truncation)."""
        t = max(1, int(self.t[e]))
        total_demand = float(self.demand[e].sum())
        counts = self.action_counts[e]
        n_acts = max(1, int(counts.sum()))
        return {
            "coverage_ratio": float(self.ssl_sum[e] / (t * total_demand)) if total_demand else 0.0,
            "residual_energy_ratio": (
                float(self.battery_ratio_sum[e] / t) if self.config.failures is None
                else float(self.working_battery_sum[e] / max(1, int(self.working_count[e])))),
            "share_rest": float(counts[0] / n_acts),
            "share_serve": float(counts[1] / n_acts),
            "share_charge": float(counts[2] / n_acts),
            "share_fly": float(counts[3] / n_acts),
            "no_energy_count": int(self.fail_counts[e, 0]),
            "off_grid_count": int(self.fail_counts[e, 1]),
            "charge_fail_count": int(self.fail_counts[e, 2]),
            "episode_slots": int(self.t[e]),
            "failed_uavs": int((self.fail_slot[e] < self.t[e]).sum()),
            "failed_uav_slots": int(self.failed_slots[e]),
        }

    def full_state(self, e: int) -> dict[str, np.ndarray | int]:
        """Complete information of env ``e`` (for the complete-information baselines)."""
        return {
            "row_col": self.row_col[e].copy(),
            "battery_kj": self.battery[e].copy(),
            "demand": self.demand[e].copy(),
            "remaining_demand": self.remaining_demand(e),
            "slots": self.slots[e].copy(),
            "free_slots": self.free_slots(e),
            "t": int(self.t[e]),
            "failed": self.failed[e].copy(),
        }

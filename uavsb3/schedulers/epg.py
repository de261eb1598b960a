"""EPG baseline (paper ref. [4], complete information) — our reconstruction (docs/epg.md,
docs/model.md §13).

Neither the seed paper nor [4]'s abstract gives formulas or code, so this is a documented
reconstruction; ``docs/epg.md`` explains every choice. In short, each slot is a one-shot
game among the UAVs over the complete state (all positions, batteries, demands, slot
occupancy — read from the ``UAVSim`` passed as ``full_state``), with the potential

.. math::

    P(a) = s\\,[\\Phi_{now}(a) + \\gamma\\,\\Phi_{next}(a)] + \\sum_u ch_u(a)

* :math:`\\Phi_{now} = \\sum_q z_q` (eq. 1) of the SERVE actions this slot,
* :math:`\\Phi_{next}` the same sum with every SERVE-ing UAV kept in place and every FLY-ing
  UAV placed at its target — the one-step lookahead that values moves by what the UAV
  could contribute from the target cell,
* :math:`ch_u = r_c (1 - b_u/b_{max})` (the charging term of docs/model.md §6) for each UAV that
  charges *and* gets a slot under the env's turn-order allocation (constraint 3),
* ``s = rewards.serve_scale``, ``r_c = rewards.charge``.

Each UAV's utility is its marginal contribution ``U_u(a) = P(a) - P(REST_u, a_-u)``
(Wolpert–Tumer "wonderful life" utility), so every unilateral change of u's action changes
its utility exactly as much as the potential: an exact potential game (Monderer–Shapley).
The UAVs best-respond one at a time in the order the env will use (``UAVSim.turn_rank()``),
each to the current profile: earlier UAVs' committed choices and later UAVs' standing
choices (their previous slot's SERVE/CHARGE, otherwise REST). Ties between best responses
(common: a lone UAV's serving is worth 0 when d_a >= 2) are broken by a documented
secondary rule that only picks *among* best responses, so the game is unchanged.
An energy-safety rule restricts the action set of a UAV whose battery cannot cover the trip
to the nearest station with free slots plus a margin: it flies there and charges until
``charge_target``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.geometry import MOVES, geometry_for
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE
from uavsb3.schedulers.heuristics import env_rngs, step_toward

if TYPE_CHECKING:
    from uavsb3.core.sim import UAVSim

__all__ = ["EPGScheduler"]

_TOL = 1e-9
#: ``commit(uavs, choice)`` -> the ``(E,)`` actions executed by ``uavs[e]`` (see
#: :meth:`EPGScheduler.label_in_turns`).
Commit = Callable[[np.ndarray, np.ndarray], np.ndarray]
DECISION_ORDERS = ("turn", "raster")


@dataclass(frozen=True, eq=False)
class _Tables:
    """Static per-config lookups."""

    serve: np.ndarray  # (n, n) float, [p, q] = 1 if a UAV in p serves q
    target: np.ndarray  # (n, 8) flat target cell of each FLY, -1 off the grid
    cheb: np.ndarray  # (n, n) Chebyshev distance in cells
    rows: np.ndarray  # (n,) row of each cell
    cols: np.ndarray  # (n,) col of each cell


class EPGScheduler:
    """Complete-information exact-potential-game baseline (see the module docstring).

    :param gamma: weight of the one-step lookahead term Phi_next in the potential, >= 0.
        Below 1 (the baseline's 0.5) it discounts the next slot; above 1 it values the
        projected formation as one that will persist for several slots, so a UAV gives up
        a slot of service to move onto a partner's cell (``make_scheduler("epg-lookahead")``,
        docs/epg.md §7). The tie-break has its own discount, ``tie_discount``.
    :param margin_kj: energy-safety margin on top of the trip cost ``fly_kj * distance``;
        None means 5 % of b_max (10 kJ with the paper's 200 kJ battery).
    :param charge_target: a UAV sent to charge by the safety rule charges until
        ``b >= charge_target * b_max`` (1.0: full).
    :param tie_discount: per-cell discount of a goal's distance in the tie-break, in (0, 1].
    :param simultaneous: every UAV best-responds to the slot's *standing* profile at once
        (no UAV sees another's choice of this slot) instead of in turn order to the profile
        updated by the UAVs before it. The turn-order default uses information no
        decentralised policy has; this variant is the simultaneous-move control
        (``make_scheduler("epg-simultaneous")``). Its choices may collide: two UAVs may take
        the last charging slot (a charging failure) or both complete the same cell.
    :param decision_order: the order in which the UAVs best-respond. ``"turn"``: the env's
        turn order of the slot (``UAVSim.turn_rank()``), a random draw no UAV can see.
        ``"raster"``: by cell in row-major order (ties: fuller battery first, then UAV
        index), a convention a UAV that sees its neighbours' positions can follow on its
        own: those above it, or left of it in its row, decide first
        (``make_scheduler("epg-raster")``). Either way the charging allocation and credit
        in the utilities follow the env's turn order, as the env applies them.
    :param revise_prob: with ``simultaneous``, the probability that a UAV revises its action
        this slot (its own coin, drawn from a generator seeded by the env's seed). A UAV
        that does not revise *holds*: it repeats its last action where that can still take
        effect (SERVE with energy, CHARGE at a station below full, FLY onto the grid with
        energy; otherwise REST), and the revising UAVs best-respond to that hold profile.
        A UAV sent to charge by the energy-safety rule always revises. 1.0 (the default)
        is the plain simultaneous variant, whose UAVs revise in lockstep; below 1 the coins
        break the lockstep (``make_scheduler("epg-async")``, docs/epg.md).
    :param respond_to_executed: as a teacher of a student with local intent sharing
        (``obs_intents``), label each UAV with the best response to what the UAVs before it
        in the turn order *executed* (:meth:`label_in_turns`, the teacher ``epg-respond`` of
        :func:`uavsb3.training.warm_start.collect`), not with EPG's own round, whose earlier
        choices the student's observation does not show when students executed instead. It
        changes labels only: acting, it is EPG.
    """

    #: It reads the simulator, never the observations: it plays as on any scenario,
    #: local intent sharing (``obs_intents``) included (uavsb3.evaluate).
    reads_observations = False

    def __init__(self, gamma: float = 0.5, margin_kj: float | None = None,
                 charge_target: float = 1.0, tie_discount: float = 0.9,
                 simultaneous: bool = False, decision_order: str = "turn",
                 revise_prob: float = 1.0, respond_to_executed: bool = False):
        if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) \
                or not 0 <= gamma < float("inf"):
            raise ValueError(f"gamma: expected a finite number >= 0, got {gamma!r}")
        if margin_kj is not None and (isinstance(margin_kj, bool)
                                      or not isinstance(margin_kj, (int, float))
                                      or margin_kj < 0):
            raise ValueError(f"margin_kj: expected None or a number >= 0, got {margin_kj!r}")
        if isinstance(charge_target, bool) or not isinstance(charge_target, (int, float)) \
                or not 0 < charge_target <= 1:
            raise ValueError(f"charge_target: expected a number in (0, 1], got "
                             f"{charge_target!r}")
        if isinstance(tie_discount, bool) or not isinstance(tie_discount, (int, float)) \
                or not 0 < tie_discount <= 1:
            raise ValueError(f"tie_discount: expected a number in (0, 1], got "
                             f"{tie_discount!r}")
        if not isinstance(simultaneous, bool):
            raise ValueError(f"simultaneous: expected a bool, got {simultaneous!r}")
        if decision_order not in DECISION_ORDERS:
            raise ValueError(f"decision_order: expected one of {DECISION_ORDERS}, got "
                             f"{decision_order!r}")
        if isinstance(revise_prob, bool) or not isinstance(revise_prob, (int, float)) \
                or not 0 < revise_prob <= 1:
            raise ValueError(f"revise_prob: expected a number in (0, 1], got {revise_prob!r}")
        if revise_prob < 1 and not simultaneous:
            raise ValueError("revise_prob: below 1 only with simultaneous=True (in turn order "
                             "every UAV sees the revisions before it)")
        if not isinstance(respond_to_executed, bool):
            raise ValueError(f"respond_to_executed: expected a bool, got "
                             f"{respond_to_executed!r}")
        if respond_to_executed and (simultaneous or decision_order != "turn"):
            raise ValueError("respond_to_executed: needs the turn-order EPG "
                             "(simultaneous=False, decision_order='turn')")
        self.respond_to_executed = respond_to_executed
        self.revise_prob = float(revise_prob)
        self._rngs: list[np.random.Generator] = []
        self.simultaneous = simultaneous
        self.decision_order = decision_order
        self.gamma = float(gamma)
        self.tie_discount = float(tie_discount)
        self.margin_kj = margin_kj
        self.charge_target = float(charge_target)
        self._config: ScenarioConfig | None = None
        self._tables: _Tables | None = None
        self._standing: np.ndarray | None = None
        self._returning: np.ndarray | None = None

    # ------------------------------------------------------------------ setup
    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if config is None:
            raise ValueError("config: EPGScheduler.reset needs the ScenarioConfig")
        self._setup(config)
        self._standing = np.full((n_envs, config.n_uavs), REST, dtype=np.int64)
        self._returning = np.zeros((n_envs, config.n_uavs), dtype=bool)
        self._rngs = env_rngs(n_envs, seeds)

    def _setup(self, config: ScenarioConfig) -> None:
        if config is self._config:
            return
        self._config = config
        g = geometry_for(config)
        rows, cols = config.grid
        n = rows * cols
        r, c = np.divmod(np.arange(n), cols)
        tr, tc = r[:, None] + MOVES[None, :, 0], c[:, None] + MOVES[None, :, 1]
        inside = (tr >= 0) & (tr < rows) & (tc >= 0) & (tc < cols)
        cheb = np.maximum(np.abs(r[:, None] - r[None, :]), np.abs(c[:, None] - c[None, :]))
        self._tables = _Tables(g.serve_table.astype(np.float64),
                               np.where(inside, tr * cols + tc, -1), cheb, r, c)

    @property
    def margin(self) -> float:
        assert self._config is not None
        return (0.05 * self._config.battery_kj if self.margin_kj is None
                else float(self.margin_kj))

    def _need_setup(self, sim: UAVSim) -> _Tables:
        if self._config is not sim.config:
            self._setup(sim.config)
        assert self._tables is not None
        return self._tables

    # ------------------------------------------------------------------ the stage game
    def _fly_targets(self, cell: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Target cell of each FLY (-1 off the grid or not a FLY)."""
        tab = self._tables
        t = tab.target[cell, np.clip(actions - 3, 0, 7)]
        return np.where(actions >= 3, t, -1)

    def _effective(self, sim: UAVSim, actions: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """SERVE with energy, FLY with energy onto the grid, and the FLY targets."""
        cfg = sim.config
        b = sim.battery
        serve_ok = (actions == SERVE) & (b >= cfg.serve_kj)
        target = self._fly_targets(sim.cell, actions)
        fly_ok = (actions >= 3) & (b >= cfg.fly_kj) & (target >= 0)
        return serve_ok, fly_ok, np.maximum(target, 0)

    def _counts(self, sim: UAVSim, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """n_q (servers now) and m_q (projected servers next slot), both ``(E, n)``."""
        tab = self._tables
        serve_ok, fly_ok, target = self._effective(sim, actions)
        now = np.einsum("eu,eun->en", serve_ok.astype(np.float64), tab.serve[sim.cell])
        nxt = now + np.einsum("eu,eun->en", fly_ok.astype(np.float64), tab.serve[target])
        return np.rint(now), np.rint(nxt)

    def _charge_values(self, sim: UAVSim) -> np.ndarray:
        cfg = sim.config
        return cfg.rewards.charge * (1.0 - sim.battery / cfg.battery_kj)

    def _allocation(self, sim: UAVSim, charging: np.ndarray, rank: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The env's charging allocation (constraint 3, docs/model.md §5.3) for a set of chargers:
        eligible, eligible-chargers-ahead count, and who gets a slot."""
        cell = sim.cell
        slots_here = np.take_along_axis(sim.slots, cell, axis=1)
        eligible = charging & (slots_here > 0) & (sim.battery < sim.config.battery_kj)
        same = cell[:, :, None] == cell[:, None, :]
        before = rank[:, None, :] < rank[:, :, None]  # [e, v, w]: w acts before v
        ahead = (same & before & eligible[:, None, :]).sum(axis=2)
        return eligible, ahead, eligible & (ahead < slots_here)

    def _phi(self, demand: np.ndarray, count: np.ndarray) -> np.ndarray:
        """sum_q z_q (eq. 1) for per-cell server counts."""
        return (demand * ((count >= demand) & (demand > 0))).sum(axis=1).astype(np.float64)

    def potential(self, sim: UAVSim, actions: np.ndarray,
                  rank: np.ndarray | None = None) -> np.ndarray:
        """The potential P of a joint action profile ``(E, U)``, one value per env."""
        self._need_setup(sim)
        actions = np.asarray(actions, dtype=np.int64)
        rank = sim.turn_rank() if rank is None else rank
        cfg = sim.config
        n_now, m_next = self._counts(sim, actions)
        _, _, charged = self._allocation(sim, actions == CHARGE, rank)
        ch = (charged * self._charge_values(sim)).sum(axis=1)
        return (cfg.rewards.serve_scale
                * (self._phi(sim.demand, n_now) + self.gamma * self._phi(sim.demand, m_next))
                + ch)

    def utilities(self, sim: UAVSim, actions: np.ndarray, uav: np.ndarray | int,
                  rank: np.ndarray | None = None) -> np.ndarray:
        """``(E, 11)`` utilities ``P(x, a_-u) - P(REST, a_-u)`` of every action x of UAV
        ``uav[e]`` against the profile ``actions`` (its own entry is ignored)."""
        self._need_setup(sim)
        actions = np.asarray(actions, dtype=np.int64)
        rank = sim.turn_rank() if rank is None else rank
        uav = np.broadcast_to(np.asarray(uav, dtype=np.int64), (sim.n_envs,))
        n_now, m_next = self._counts(sim, actions)
        return self._utilities(sim, actions, uav, rank, n_now, m_next)[0]

    def _utilities(self, sim: UAVSim, actions: np.ndarray, uav: np.ndarray,
                   rank: np.ndarray, n_now: np.ndarray, m_next: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Utilities ``(E, 11)``, whether CHARGE gets a slot ``(E,)``, u's counts-free
        ``m_next`` and candidate cells (for the tie-break), and the chargers ``(E, U)`` that
        u's CHARGE would push out of the last slot they get."""
        tab, cfg = self._tables, sim.config
        E = sim.n_envs
        ar = np.arange(E)
        cell = sim.cell
        cu, bu = cell[ar, uav], sim.battery[ar, uav]
        d = sim.demand
        # Remove u's own contribution: utilities are against a_-u.
        serve_ok, fly_ok, target = self._effective(sim, actions)
        own_now = serve_ok[ar, uav, None] * tab.serve[cu]
        own_next = own_now + fly_ok[ar, uav, None] * tab.serve[target[ar, uav]]
        n_minus, m_minus = n_now - own_now, m_next - own_next
        live = d > 0
        crit_now = d * (live & (n_minus == d - 1))
        crit_next = d * (live & (m_minus == d - 1))
        cand = np.concatenate([cu[:, None], tab.target[cu]], axis=1)  # (E, 9): here, 8 FLYs
        cand_ok = cand >= 0
        cand = np.maximum(cand, 0)
        g_next = np.einsum("ecn,en->ec", tab.serve[cand], crit_next)
        g_now = np.einsum("en,en->e", tab.serve[cu], crit_now)
        scale = cfg.rewards.serve_scale
        util = np.zeros((E, N_ACTIONS))
        util[:, SERVE] = scale * (g_now + self.gamma * g_next[:, 0]) * (bu >= cfg.serve_kj)
        util[:, 3:] = (scale * self.gamma * g_next[:, 1:]
                       * ((bu >= cfg.fly_kj)[:, None] & cand_ok[:, 1:]))

        # CHARGE: u's own term minus that of the later charger it would push out of a slot.
        others = (actions == CHARGE)
        others[ar, uav] = False
        eligible, ahead_all, charged = self._allocation(sim, others, rank)
        slots_u = sim.slots[ar, cu]
        same_u = cell == cu[:, None]
        ru = rank[ar, uav]
        ahead_u = (eligible & same_u & (rank < ru[:, None])).sum(axis=1)
        gets = (slots_u > 0) & (bu < cfg.battery_kj) & (ahead_u < slots_u)
        bumped = (charged & same_u & (rank > ru[:, None])
                  & (ahead_all == (slots_u - 1)[:, None]))
        values = self._charge_values(sim)
        util[:, CHARGE] = gets * (values[ar, uav] - (bumped * values).sum(axis=1))
        return util, gets, m_minus, cand, bumped

    # ------------------------------------------------------------------ energy safety
    def _station_targets(self, sim: UAVSim) -> tuple[np.ndarray, np.ndarray]:
        """Nearest station with free slots per UAV (ties: more free slots) and its
        Chebyshev distance; where no station has a free slot, the nearest station."""
        tab = self._tables
        E, U = sim.n_envs, sim.n_uavs
        cell = sim.cell
        free = np.broadcast_to(sim.free_slots()[:, None, :], (E, U, sim.config.n_cells)).copy()
        # A UAV that charged here last slot holds a slot that l'_m no longer shows as free.
        if self._standing is not None and self._standing.shape == (E, U):
            e_idx, u_idx = np.nonzero(self._standing == CHARGE)
            free[e_idx, u_idx, cell[e_idx, u_idx]] += 1
        station = (sim.slots > 0)[:, None, :]
        has_free = station & (free > 0)
        use = np.where(has_free.any(axis=2, keepdims=True), has_free, station)
        dist = tab.cheb[cell]  # (E, U, n)
        score = np.where(use, dist - free / (free.max() + 2.0), np.inf)
        target = score.argmin(axis=2)
        return target, np.take_along_axis(dist, target[..., None], axis=2)[..., 0]

    # ------------------------------------------------------------------ play
    def act(self, obs: np.ndarray | None, full_state: UAVSim) -> np.ndarray:
        sim = full_state
        if self._standing is None or self._standing.shape != (sim.n_envs, sim.n_uavs):
            raise RuntimeError("EPGScheduler: call reset(n_envs, config=...) first")
        self._need_setup(sim)
        if self.revise_prob < 1:
            actions = self._play_async(sim)
        else:
            actions, _ = self.play_round(sim)
        self._standing = actions.copy()
        return actions

    def _play_async(self, sim: UAVSim) -> np.ndarray:
        """Each UAV revises with probability ``revise_prob`` (a best response to the hold
        profile), the others hold."""
        if len(self._rngs) != sim.n_envs:
            raise RuntimeError("EPGScheduler: call reset(n_envs, config=...) first")
        hold = self.hold_profile(sim)
        best, _ = self.play_round(sim, profile=hold)
        coins = np.stack([rng.random(sim.n_uavs) for rng in self._rngs])
        revise = (coins < self.revise_prob) | self._returning
        if sim.config.failures is not None:
            revise |= sim.failed  # a UAV that is down RESTs (play_round says so)
        return np.where(revise, best, hold)

    def hold_profile(self, sim: UAVSim) -> np.ndarray:
        """What each UAV does if it does not revise: its last action where that can still
        take effect (a FLY keeps its direction), otherwise REST."""
        cfg = sim.config
        last = self._standing
        target = self._fly_targets(sim.cell, last)
        keep_fly = (last >= 3) & (target >= 0) & (sim.battery >= cfg.fly_kj)
        return np.where(keep_fly, last, self.standing_profile(sim)).astype(np.int64)

    def observe_executed(self, actions: np.ndarray) -> None:
        """Record what was executed this slot when another executor acted (EPG only labelled,
        e.g. DAgger's labels on a student's states): the next slot's standing profile and
        charging-slot holders are these actions, not EPG's own choice."""
        actions = np.asarray(actions, dtype=np.int64)
        if self._standing is None or actions.shape != self._standing.shape:
            raise ValueError(f"actions: expected shape "
                             f"{None if self._standing is None else self._standing.shape} "
                             f"(call reset first), got {actions.shape}")
        self._standing = actions.copy()

    def standing_profile(self, sim: UAVSim) -> np.ndarray:
        """What each UAV does if it does not revise: repeat last slot's SERVE or CHARGE
        where that is still possible, otherwise REST."""
        cfg = sim.config
        a = self._standing if self._standing is not None else np.zeros(
            (sim.n_envs, sim.n_uavs), dtype=np.int64)
        at_station = np.take_along_axis(sim.slots, sim.cell, axis=1) > 0
        keep_serve = (a == SERVE) & (sim.battery >= cfg.serve_kj)
        keep_charge = (a == CHARGE) & at_station & (sim.battery < cfg.battery_kj)
        return np.where(keep_serve, SERVE, np.where(keep_charge, CHARGE, REST)).astype(np.int64)

    def label_in_turns(self, sim: UAVSim, commit: Commit) -> np.ndarray:
        """EPG's choice for every UAV of the slot in turn order, each the best response to
        the profile in which the UAVs before it hold what they *executed* (``commit``), not
        what EPG chose for them: labels for a student that sees those choices
        (``obs_intents``, docs/model.md §14.1) and may have executed its own.

        :param commit: ``commit(uavs, choice)`` -> ``(E,)`` the actions the UAVs ``uavs[e]``
            (one per env, the turn position being labelled) execute, given EPG's ``choice``.
        :return: the labels ``(E, U)``.
        """
        if self.simultaneous or self.decision_order != "turn":
            raise ValueError("label_in_turns: needs the turn-order EPG (simultaneous=False, "
                             "decision_order='turn'), whose UAVs decide in the order they act")
        if self._standing is None or self._standing.shape != (sim.n_envs, sim.n_uavs):
            raise RuntimeError("EPGScheduler: call reset(n_envs, config=...) first")
        labels, _ = self.play_round(sim, commit=commit)
        return labels

    def play_round(self, sim: UAVSim, profile: np.ndarray | None = None,
                   safety: bool = True, trace: bool = False, commit: Commit | None = None
                   ) -> tuple[np.ndarray, np.ndarray | None]:
        """One best-response round in turn order on the current (frozen) slot.

        With ``simultaneous`` every UAV's best response is to the starting profile, and the
        responses are applied together at the end (the trace then shows the potential of
        the partly revised final profile).

        :param profile: the starting profile (default: :meth:`standing_profile`).
        :param safety: apply the energy-safety rule (and update its latch).
        :param trace: also return the potential after each revision.
        :param commit: see :meth:`label_in_turns`; the profile takes the executed actions
            and the return the choices (not with ``simultaneous``).
        :return: the final actions ``(E, U)`` and, with ``trace``, the potentials
            ``(U + 1, E)`` (row 0: the starting profile), else None.
        """
        if commit is not None and self.simultaneous:
            raise ValueError("commit: a simultaneous round has no turn to commit in")
        tab, cfg = self._need_setup(sim), sim.config
        E, U = sim.n_envs, sim.n_uavs
        ar = np.arange(E)
        rank = sim.turn_rank()
        order = self._decision_order(sim, rank)
        actions = (self.standing_profile(sim) if profile is None
                   else np.array(profile, dtype=np.int64, copy=True))
        n_now, m_next = self._counts(sim, actions)
        cell, b = sim.cell, sim.battery
        final = actions.copy() if self.simultaneous else actions

        returning = np.zeros((E, U), dtype=bool)
        station = np.zeros((E, U), dtype=np.int64)
        dist = np.zeros((E, U), dtype=np.int64)
        if safety:
            station, dist = self._station_targets(sim)
            if self._returning is None or self._returning.shape != (E, U):
                self._returning = np.zeros((E, U), dtype=bool)
            # Latch on when the trip plus the margin is no longer covered; off once charged.
            self._returning |= (b < cfg.fly_kj * dist + self.margin) & (sim.slots.sum(1) > 0
                                                                       )[:, None]
            self._returning &= b < self.charge_target * cfg.battery_kj - _TOL
            returning = self._returning

        # Complete information includes which UAVs are down (config.failures): they REST.
        down = sim.failed if cfg.failures is not None else None
        potentials = np.empty((U + 1, E)) if trace else None
        if potentials is not None:
            potentials[0] = self.potential(sim, actions, rank)
        decided = np.zeros((E, U), dtype=bool)
        labels = np.empty((E, U), dtype=np.int64) if commit is not None else final
        for k in range(U):
            u = order[:, k]
            util, gets, m_minus, cand, bumped = self._utilities(sim, actions, u, rank, n_now,
                                                                m_next)
            cu, bu = cell[ar, u], b[ar, u]
            fly_ok = (bu >= cfg.fly_kj)[:, None] & (tab.target[cu] >= 0)
            allowed = np.zeros((E, N_ACTIONS), dtype=bool)
            allowed[:, REST] = True
            allowed[:, SERVE] = bu >= cfg.serve_kj
            allowed[:, CHARGE] = gets  # never a charging failure
            if self.decision_order != "turn":
                # A UAV deciding after a charger it precedes in the env's turn order would
                # take that charger's committed slot: forbidden, so no charging failure.
                allowed[:, CHARGE] &= ~(bumped & decided).any(axis=1)
            allowed[:, 3:] = fly_ok  # never off the grid, never without energy

            # Energy safety: the action set shrinks to the way to the station and charging.
            ret = returning[ar, u]
            if ret.any():
                st, du = station[ar, u], dist[ar, u]
                there = du == 0
                closer = fly_ok & (tab.cheb[np.maximum(tab.target[cu], 0), st[:, None]]
                                   < du[:, None])
                safe = np.zeros_like(allowed)
                safe[:, CHARGE] = there & allowed[:, CHARGE]
                safe[:, 3:] = ~there[:, None] & closer
                safe[:, REST] = ~safe.any(axis=1)  # wait for a slot / stranded
                allowed = np.where(ret[:, None], safe, allowed)

            if down is not None:
                d = down[ar, u]
                allowed[d] = False
                allowed[d, REST] = True
            choice = self._choose(sim, util, allowed, cu, bu, m_minus, cand)
            old = actions[ar, u]
            taken = choice
            if commit is not None:
                labels[ar, u] = choice
                taken = np.asarray(commit(u, choice), dtype=np.int64)
            if self.simultaneous:
                final[ar, u] = choice
            elif np.any(old != taken):
                actions[ar, u] = taken
                n_now, m_next = self._recount(sim, n_now, m_next, u, old, taken)
            decided[ar, u] = True
            if potentials is not None:
                potentials[k + 1] = self.potential(sim, final, rank)
        return labels, potentials

    def _decision_order(self, sim: UAVSim, rank: np.ndarray) -> np.ndarray:
        """``(E, U)`` UAV indices in the order they best-respond (see ``decision_order``)."""
        if self.decision_order == "turn":
            return np.argsort(rank, axis=1)
        # lexsort sorts by the last key first: cell, then fuller battery, then index.
        index = np.broadcast_to(np.arange(sim.n_uavs), sim.cell.shape)
        return np.lexsort((index, -sim.battery, sim.cell), axis=-1)

    def _recount(self, sim: UAVSim, n_now: np.ndarray, m_next: np.ndarray, u: np.ndarray,
                 old: np.ndarray, new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """n_q and m_q after UAV ``u[e]`` switched from ``old[e]`` to ``new[e]``."""
        tab, cfg = self._tables, sim.config
        ar = np.arange(sim.n_envs)
        cu, bu = sim.cell[ar, u], sim.battery[ar, u]

        def effect(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            s = ((a == SERVE) & (bu >= cfg.serve_kj))[:, None] * tab.serve[cu]
            t = np.where(a >= 3, tab.target[cu, np.clip(a - 3, 0, 7)], -1)
            f = ((a >= 3) & (bu >= cfg.fly_kj) & (t >= 0))[:, None] * tab.serve[np.maximum(t, 0)]
            return s, s + f

        s_old, m_old = effect(old)
        s_new, m_new = effect(new)
        return n_now - s_old + s_new, m_next - m_old + m_new

    def _choose(self, sim: UAVSim, util: np.ndarray, allowed: np.ndarray, cu: np.ndarray,
                bu: np.ndarray, m_minus: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """Best response; ties are broken among the best responses only (docs/epg.md §4).

        With ``m`` the projected server counts of a_-u and ``lam = tie_discount``:

        1. *completion prospect* ``C(p) = sum_{q in S(p), m_q = d_q - 1} d_q`` — what u
           would add to Phi by serving from p. If some ``C(p) > 0``: head for the p that
           maximises ``C(p) * lam**dist(u, p)``;
        2. else *progress prospect* ``G(p) = sum_{q in S(p), m_q < d_q} (m_q + 1)`` (cells
           nearer completion weigh more): SERVE here when here is the best p (a lone
           server "seeds" a spot others can complete), else head for the best p;
        3. else (no unmet demand anywhere): a step toward the nearest station with a free
           slot when the battery is not full (at a station CHARGE already has a positive
           utility);
        4. else REST, then the lowest tied action id.

        "Head for p" is the tied action whose resulting cell (here for SERVE/REST/CHARGE,
        the target for a FLY) is Chebyshev-closest to p, SERVE first among equals.
        """
        tab, cfg = self._tables, sim.config
        E = sim.n_envs
        ar = np.arange(E)
        d = sim.demand
        masked = np.where(allowed, util, -np.inf)
        best = masked.max(axis=1, keepdims=True)
        tied = allowed & (masked >= best - _TOL)
        choice = masked.argmax(axis=1)
        multi = tied.sum(axis=1) > 1
        if not multi.any():
            return choice

        live = d > 0
        completion = (d * (live & (m_minus == d - 1))) @ tab.serve  # (E, n), symmetric
        progress = ((live & (m_minus < d)) * (m_minus + 1)) @ tab.serve
        reach = self.tie_discount ** tab.cheb[cu]  # (E, n)
        use_c = completion.max(axis=1) > 0
        score = np.where(use_c[:, None], completion, progress) * reach
        goal = score.argmax(axis=1)
        has_goal = score.max(axis=1) > 0

        # Cell each action leads to (off-grid FLYs are never allowed, so never tied).
        result = np.repeat(cu[:, None], N_ACTIONS, axis=1)
        result[:, 3:] = np.maximum(cand[:, 1:], 0)
        gap = tab.cheb[result, goal[:, None]].astype(np.float64)
        gap[:, SERVE] -= 0.5  # SERVE first among equally close actions
        gap = np.where(tied, gap, np.inf)
        toward = gap.argmin(axis=1)

        # 3. Nothing to serve anywhere: go and charge (the paper's "charging reward").
        has_free = (sim.slots > 0) & (sim.free_slots() > 0)
        st = np.where(has_free, tab.cheb[cu], np.iinfo(np.int64).max).argmin(axis=1)
        seek = step_toward(tab.rows[st] - tab.rows[cu], tab.cols[st] - tab.cols[cu])
        seek = np.where(has_free.any(axis=1) & (bu < cfg.battery_kj), seek, REST)
        fallback = np.where(tied[ar, seek], seek,
                            np.where(tied[:, REST], REST, tied.argmax(axis=1)))
        return np.where(multi, np.where(has_goal, toward, fallback), choice)

    def __repr__(self) -> str:
        extra = ", simultaneous=True" if self.simultaneous else ""
        if self.decision_order != "turn":
            extra += f", decision_order={self.decision_order!r}"
        if self.revise_prob < 1:
            extra += f", revise_prob={self.revise_prob}"
        if self.respond_to_executed:
            extra += ", respond_to_executed=True"
        return (f"EPGScheduler(gamma={self.gamma}, margin_kj={self.margin_kj}, "
                f"charge_target={self.charge_target}{extra})")

"""Scenario configuration: one frozen, validated object for every part of the project.

The scenario's fields and what they mean: docs/model.md §1. A preset name, a YAML file and
keyword overrides all build the same :class:`ScenarioConfig`; unknown keys and out-of-range
values raise :class:`ValueError` naming the field and what was expected.
"""

from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uavsb3.core.failures import FailureConfig
from uavsb3.core.io import atomic_write_text

__all__ = ["RewardConfig", "ScenarioConfig", "PRESETS", "OBSERVATION_OPTIONS",
           "observation_options"]


def _fail(field_name: str, expected: str, got: Any) -> None:
    raise ValueError(f"{field_name}: expected {expected}, got {got!r}")


def _check_number(name: str, value: Any, lo: float | None = None, hi: float | None = None,
                  *, lo_open: bool = False, integer: bool = False) -> None:
    kinds = (int, np.integer) if integer else (int, float, np.integer, np.floating)
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, kinds) or not np.isfinite(value):
        _fail(name, kind, value)
    if lo is not None and (value <= lo if lo_open else value < lo):
        _fail(name, f"{kind} {'>' if lo_open else '>='} {lo}" + (f" and <= {hi}" if hi else ""),
              value)
    if hi is not None and value > hi:
        _fail(name, f"{kind} <= {hi}", value)


@dataclass(frozen=True)
class RewardConfig:
    """Shaping constants of the per-UAV reward (paper §V-A, docs/model.md §6).

    The service reward itself is not shaped: a server earns the sum of d_a over the satisfied
    subareas where it is among the first d_a servers (paper §V-A), times ``serve_scale``.

    :param serve_scale: multiplier on the service reward (1 keeps the paper's units, where
        one satisfied d=2 cell pays 2 to each of its two servers).
    :param fly: reward of a legal FLY. The paper asks for "a small reward"; 0.05 is well below
        one unit of service so flying never pays more than serving, yet nudges exploration.
    :param off_grid: penalty for a FLY that would leave the field (the paper's "high
        penalty"): -1, the size of half a satisfied d=2 cell.
    :param no_energy: penalty for SERVE/FLY without the energy it needs (paper: "a penalty").
    :param charge: scale of the charging reward ``charge * (1 - b / b_max)`` (b before
        charging): an empty UAV earns 1, a nearly full one almost nothing, which is the
        paper's "reward according to b".
    :param charge_fail: penalty for CHARGE with a full battery, off a station or at a full one.
    :param station_shaping: weight w of an optional potential-based shaping term (not in the
        paper; 0 = off, the default). With ``Phi_u = -w (1 - b_u/b_max) dist_u``, ``dist_u``
        the Chebyshev distance in cells from UAV u to the nearest station, each slot adds
        ``Phi_u(after) - Phi_u(before)``: a low UAV is paid for closing in on a station and
        for charging, and serving far from every station costs a little. It telescopes over
        an episode, so it changes what is learnt first, not which schedules are best
        (Ng et al., 1999); it never enters coverage or any metric.
    :param energy_potential: lambda of a potential-based energy term (not in the paper; 0 =
        off, the default): with ``Phi_u = lambda b_u / b_max`` each slot adds
        ``shaping_gamma Phi_u(after) - Phi_u(before)``, so a charged kilojoule is paid
        ``lambda / b_max`` the slot it is charged and a spent one costs as much the slot it is
        spent, instead of its worth arriving hundreds of slots later through the return.
        With ``shaping_gamma`` equal to the learner's discount it is exactly policy-invariant
        (Ng et al., 1999). How lambda is chosen: ``docs/a2c_lstm.md``.
    :param shaping_gamma: the gamma of ``energy_potential``'s ``gamma Phi' - Phi`` (set it to
        the learner's discount factor); 1 gives the undiscounted difference.
    :param team_coverage: weight of a shared team term (not in the paper; 0 = off, the
        default): every UAV also earns ``team_coverage * sum_a z_a / U`` each slot, the slot's
        satisfied demand shared by the swarm -- the quantity the coverage ratio sums. With the
        other terms at 0 it is a purely cooperative reward.
    """

    serve_scale: float = 1.0
    fly: float = 0.05
    off_grid: float = -1.0
    no_energy: float = -1.0
    charge: float = 1.0
    charge_fail: float = -0.5
    station_shaping: float = 0.0
    energy_potential: float = 0.0
    shaping_gamma: float = 1.0
    team_coverage: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check_number(f"rewards.{f.name}", getattr(self, f.name))
        for name in ("serve_scale", "station_shaping", "energy_potential", "team_coverage"):
            if getattr(self, name) < 0:
                _fail(f"rewards.{name}", "a number >= 0", getattr(self, name))
        if not 0.0 < self.shaping_gamma <= 1.0:
            _fail("rewards.shaping_gamma", "a number in (0, 1]", self.shaping_gamma)

    @classmethod
    def paper(cls) -> RewardConfig:
        """The paper's reward (§V-A): service, small fly reward, penalties, charging reward;
        no shaping term. These are the defaults."""
        return cls()


_DEMAND_KINDS = ("uniform", "clustered")


@dataclass(frozen=True)
class ScenarioConfig:
    """A UAV serving-and-charging scenario (docs/model.md §1; paper §III and §VI-A).

    Random parts (station cells and slots when ``stations`` is None, cluster centres when
    ``demand="clustered"``, initial cells and random batteries) are drawn at every
    ``reset(seed=...)`` from the environment's own seeded generator.

    :param grid: rows x cols of square subareas.
    :param cell_m: side of a subarea in metres.
    :param n_uavs: swarm size U.
    :param demand: ``"uniform"``, ``"clustered"`` or an int array of shape ``grid``.
    :param uniform_demand: d_a of every cell when ``demand="uniform"``.
    :param stations: list of ``(row, col, slots)``; None places ``n_stations`` by the seed.
    :param n_stations: number of stations placed by the seed.
    :param slots: inclusive ``(lo, hi)`` range of slots drawn per placed station.
    :param battery_kj: battery capacity b_max.
    :param initial_positions: ``"random"`` or one ``(row, col)`` per UAV.
    :param initial_battery: ``"full"``, ``"random"`` (uniform in [0.5, 1] b_max), a fraction,
        or a pair ``(lo, hi)`` of fractions (uniform in [lo, hi] b_max; e.g. ``(0, 1)`` to
        train on every battery level from the first slot on).
    :param serve_kj: energy of one SERVE slot.
    :param fly_kj: energy of one FLY slot.
    :param charge_kj: charging rate k_u per slot.
    :param service_radius_m: a UAV serves the cells whose centres are this close.
    :param obs_radius_m: a UAV observes the cells whose centres are this close.
    :param obs_own_action: add three observation channels (docs/obs.md §7) holding what
        the UAV's own last action did: served, charged, moved (1.0 broadcast over the window,
        else 0). A UAV knows its own past, so this stays decentralised; off by default (the
        paper's four channels).
    :param obs_last_action: add one observation channel (docs/obs.md §7) holding the id of
        the action the UAV chose last slot, ``a / 10`` broadcast over the window (REST, 0, at
        an episode's start) -- whether or not it took effect. Decentralised for the same
        reason; off by default.
    :param obs_neighbours: add two observation channels (docs/obs.md §7) showing the other
        UAVs inside the observation disk: how many hover over each cell (``1 - 2**-count``)
        and their mean battery there (``b / b_max``, 0 where none). A departure from the
        paper's observation (it sees no other UAV), off by default; still local: a UAV sees
        only what is inside its own disk, as it sees the demand there.
    :param obs_intents: local intent sharing (docs/model.md §14.1, docs/obs.md §7): add three
        observation channels showing what the UAVs inside the observation disk that come
        *earlier in this slot's turn order* chose this slot (the cells their SERVE covers, the
        station cell of a CHARGE, the target cell of a FLY), nothing of the later ones. Built
        by :meth:`UAVSim.observe_with_intents` from the actions already chosen; a plain
        ``observe()`` shows them empty (the view before anyone has chosen). The rules never
        read it. A departure from the paper, off by default.
    :param horizon: slots per episode T.
    :param rewards: the shaping constants.
    :param failures: UAV drop-out (:mod:`uavsb3.core.failures`): None (no UAV fails, the default),
        ``{"at_slot": s, "fraction": f}`` (round(f U) UAVs drawn per episode fail at slot s),
        ``{"slots": [...], "uavs": [...]}`` (UAV ``uavs[i]`` fails at ``slots[i]``) or
        ``{"rate": p}`` (each working UAV fails before each slot with probability p). A
        failed UAV stops acting, serving and charging; drawn after every other draw.
    """

    grid: tuple[int, int] = (10, 10)
    cell_m: float = 25.0
    n_uavs: int = 12
    demand: Any = "uniform"
    uniform_demand: int = 2
    stations: tuple[tuple[int, int, int], ...] | None = None
    n_stations: int = 5
    slots: tuple[int, int] = (3, 9)
    battery_kj: float = 200.0
    initial_positions: Any = "random"
    initial_battery: Any = "full"
    serve_kj: float = 1.0
    fly_kj: float = 1.0
    charge_kj: float = 1.0
    service_radius_m: float = 62.5
    obs_radius_m: float = 112.5
    obs_own_action: bool = False
    obs_last_action: bool = False
    obs_neighbours: bool = False
    obs_intents: bool = False
    horizon: int = 1000
    rewards: RewardConfig = field(default_factory=RewardConfig)
    failures: Any = None

    # ------------------------------------------------------------------ validation
    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        grid = self.grid
        if (not isinstance(grid, (tuple, list)) or len(grid) != 2):
            _fail("grid", "a pair (rows, cols) of integers in [1, 100]", grid)
        for i, n in enumerate(grid):
            _check_number(f"grid[{i}]", n, 1, 100, integer=True)
        set_("grid", (int(grid[0]), int(grid[1])))
        rows, cols = self.grid
        _check_number("cell_m", self.cell_m, 0, lo_open=True)
        if not isinstance(self.obs_own_action, (bool, np.bool_)):
            _fail("obs_own_action", "true or false", self.obs_own_action)
        set_("obs_own_action", bool(self.obs_own_action))
        if not isinstance(self.obs_last_action, (bool, np.bool_)):
            _fail("obs_last_action", "true or false", self.obs_last_action)
        set_("obs_last_action", bool(self.obs_last_action))
        if not isinstance(self.obs_neighbours, (bool, np.bool_)):
            _fail("obs_neighbours", "true or false", self.obs_neighbours)
        set_("obs_neighbours", bool(self.obs_neighbours))
        if not isinstance(self.obs_intents, (bool, np.bool_)):
            _fail("obs_intents", "true or false", self.obs_intents)
        set_("obs_intents", bool(self.obs_intents))
        _check_number("n_uavs", self.n_uavs, 1, 1000, integer=True)
        _check_number("uniform_demand", self.uniform_demand, 0, 1000, integer=True)
        set_("demand", self._validated_demand())
        set_("stations", self._validated_stations())
        _check_number("n_stations", self.n_stations, 0, rows * cols, integer=True)
        if (not isinstance(self.slots, (tuple, list)) or len(self.slots) != 2):
            _fail("slots", "an inclusive pair (lo, hi) of integers >= 1", self.slots)
        for i, n in enumerate(self.slots):
            _check_number(f"slots[{i}]", n, 1, 1000, integer=True)
        if self.slots[0] > self.slots[1]:
            _fail("slots", "lo <= hi", self.slots)
        set_("slots", (int(self.slots[0]), int(self.slots[1])))
        _check_number("battery_kj", self.battery_kj, 0, lo_open=True)
        set_("initial_positions", self._validated_positions())
        self._validate_initial_battery()
        for name in ("serve_kj", "fly_kj", "charge_kj"):
            _check_number(name, getattr(self, name), 0, self.battery_kj, lo_open=True)
        _check_number("service_radius_m", self.service_radius_m, 0)
        _check_number("obs_radius_m", self.obs_radius_m, self.service_radius_m)
        _check_number("horizon", self.horizon, 1, 10_000_000, integer=True)

        set_("failures", FailureConfig.from_value(self.failures, self.n_uavs, self.horizon))
        if isinstance(self.rewards, dict):
            set_("rewards", RewardConfig(**_known_keys(RewardConfig, self.rewards, "rewards")))
        elif not isinstance(self.rewards, RewardConfig):
            _fail("rewards", "a RewardConfig or a mapping of its fields", self.rewards)

    def _validated_demand(self) -> Any:
        demand = self.demand
        if isinstance(demand, str):
            if demand not in _DEMAND_KINDS:
                _fail("demand", f"one of {_DEMAND_KINDS} or an int array of shape {self.grid}",
                      demand)
            return demand
        try:
            arr = np.asarray(demand)
        except (ValueError, TypeError):  # ragged rows
            _fail("demand", f"'uniform', 'clustered' or an int array of shape {self.grid}",
                  "rows of different lengths")
        if arr.shape != self.grid or not np.issubdtype(arr.dtype, np.integer):
            _fail("demand", f"'uniform', 'clustered' or an int array of shape {self.grid}",
                  f"array of shape {arr.shape} and dtype {arr.dtype}")
        if arr.min() < 0:
            _fail("demand", "non-negative demands", int(arr.min()))
        # Stored as nested tuples so the config stays hashable, comparable and YAML-friendly.
        return tuple(tuple(int(v) for v in row) for row in arr)

    def _validated_stations(self) -> tuple[tuple[int, int, int], ...] | None:
        if self.stations is None:
            return None
        rows, cols = self.grid
        out = []
        for i, st in enumerate(self.stations):
            if not isinstance(st, (tuple, list)) or len(st) != 3:
                _fail(f"stations[{i}]", "a triple (row, col, slots)", st)
            _check_number(f"stations[{i}].row", st[0], 0, rows - 1, integer=True)
            _check_number(f"stations[{i}].col", st[1], 0, cols - 1, integer=True)
            _check_number(f"stations[{i}].slots", st[2], 1, 1000, integer=True)
            out.append((int(st[0]), int(st[1]), int(st[2])))
        cells = [(r, c) for r, c, _ in out]
        if len(set(cells)) != len(cells):
            _fail("stations", "at most one station per cell", self.stations)
        return tuple(out)

    def _validated_positions(self) -> Any:
        pos = self.initial_positions
        if isinstance(pos, str):
            if pos != "random":
                _fail("initial_positions", "'random' or a list of (row, col), one per UAV", pos)
            return pos
        rows, cols = self.grid
        if not isinstance(pos, (tuple, list)) or len(pos) != self.n_uavs:
            _fail("initial_positions", f"'random' or {self.n_uavs} (row, col) pairs", pos)
        out = []
        for i, p in enumerate(pos):
            if not isinstance(p, (tuple, list)) or len(p) != 2:
                _fail(f"initial_positions[{i}]", "a pair (row, col)", p)
            _check_number(f"initial_positions[{i}].row", p[0], 0, rows - 1, integer=True)
            _check_number(f"initial_positions[{i}].col", p[1], 0, cols - 1, integer=True)
            out.append((int(p[0]), int(p[1])))
        return tuple(out)

    def _validate_initial_battery(self) -> None:
        value = self.initial_battery
        if isinstance(value, str):
            if value not in ("full", "random"):
                _fail("initial_battery", "'full', 'random', a fraction in [0, 1] or a pair "
                      "(lo, hi) of fractions", value)
            return
        if isinstance(value, (tuple, list)):
            if len(value) != 2:
                _fail("initial_battery", "a pair (lo, hi) of fractions in [0, 1]", value)
            for i, v in enumerate(value):
                _check_number(f"initial_battery[{i}]", v, 0, 1)
            if value[0] > value[1]:
                _fail("initial_battery", "lo <= hi", value)
            object.__setattr__(self, "initial_battery", (float(value[0]), float(value[1])))
            return
        _check_number("initial_battery", value, 0, 1)

    def battery_range(self) -> tuple[float, float]:
        """``(lo, hi)`` fractions of b_max that initial batteries are drawn from."""
        value = self.initial_battery
        if value == "full":
            return 1.0, 1.0
        if value == "random":
            return 0.5, 1.0
        if isinstance(value, tuple):
            return value
        return float(value), float(value)

    # ------------------------------------------------------------------ derived values
    @property
    def n_cells(self) -> int:
        return self.grid[0] * self.grid[1]

    def demand_array(self) -> np.ndarray | None:
        """The fixed demand map, or None when it is drawn per episode (``clustered``)."""
        if self.demand == "uniform":
            return np.full(self.grid, self.uniform_demand, dtype=np.int64)
        if self.demand == "clustered":
            return None
        return np.asarray(self.demand, dtype=np.int64)

    # ------------------------------------------------------------------ construction
    @classmethod
    def preset(cls, name: str, **overrides: Any) -> ScenarioConfig:
        """Build a named preset (``paper-uniform``, ``paper-clustered``) with overrides."""
        if name not in PRESETS:
            raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {name!r}")
        return cls.from_dict({**PRESETS[name], **overrides})

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ScenarioConfig:
        """Build from a plain mapping (YAML, CLI); unknown keys are an error."""
        data = dict(_known_keys(cls, data, "ScenarioConfig"))
        if "preset" in data:
            raise ValueError("preset: use ScenarioConfig.preset(name, **overrides)")
        for key in ("grid", "slots", "initial_battery"):
            if isinstance(data.get(key), list):
                data[key] = tuple(data[key])
        if isinstance(data.get("stations"), list):
            data["stations"] = tuple(tuple(s) if isinstance(s, list) else s
                                     for s in data["stations"])
        if isinstance(data.get("initial_positions"), list):
            data["initial_positions"] = tuple(tuple(p) if isinstance(p, list) else p
                                              for p in data["initial_positions"])
        if isinstance(data.get("demand"), list):
            # Ragged rows stay a list, for the demand check to name.
            with contextlib.suppress(ValueError):
                data["demand"] = np.asarray(data["demand"])
        return cls(**data)

    @classmethod
    def from_yaml(cls, path: str | Path) -> ScenarioConfig:
        """Read a YAML file: either plain fields or ``preset: NAME`` plus overrides."""
        if not Path(path).is_file():
            raise ValueError(f"scenario YAML: no such file {str(path)!r}")
        try:
            data = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
        except (yaml.YAMLError, UnicodeDecodeError) as err:
            first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise ValueError(f"{path}: not valid YAML ({first})") from None
        if not isinstance(data, dict):
            raise ValueError(f"{path}: expected a mapping of ScenarioConfig fields")
        if "preset" in data:
            name = data.pop("preset")
            return cls.preset(name, **data)
        return cls.from_dict(data)

    def to_dict(self) -> dict[str, Any]:
        """Plain Python types only, so the result round-trips through YAML and JSON."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, RewardConfig):
                value = dataclasses.asdict(value)
            elif f.name == "failures" and value is not None:
                value = value.to_dict()
            out[f.name] = _plain(value)
        return out

    def to_yaml(self, path: str | Path | None = None) -> str:
        text = yaml.safe_dump(self.to_dict(), sort_keys=False)
        if path is not None:

            atomic_write_text(path, text)
        return text

    def replace(self, **changes: Any) -> ScenarioConfig:
        return self.from_dict({**self.to_dict(), **changes})


def _plain(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _known_keys(cls: type, data: dict[str, Any], owner: str) -> dict[str, Any]:
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names - ({"preset"} if cls is ScenarioConfig else set()))
    if unknown:
        raise ValueError(f"{owner}: unknown field(s) {unknown}; allowed: {sorted(names)}")
    return data


#: Named presets (docs/model.md §1.2): the paper's defaults; callers set ``n_uavs`` and
#: ``charge_kj``.
PRESETS: dict[str, dict[str, Any]] = {
    "paper-uniform": {"demand": "uniform", "uniform_demand": 2},
    "paper-clustered": {"demand": "clustered"},
}

#: The fields that choose only what a UAV observes: every ``obs_*`` field of
#: :class:`ScenarioConfig` but ``obs_radius_m`` (the radius sets the window, i.e. a policy's
#: input size; a policy trained with another window does not fit, see docs/obs.md §7).
#: They add observation channels and never change the rules: the simulator's step, action
#: masks, rewards and metrics read none of them, so the same seeds and actions give the same
#: fields, trajectories and coverage whatever they are (tests/test_observation_options.py).
#: A scheduler declares the ones it needs (``observation_options()``, docs/model.md §13) and
#: :func:`uavsb3.evaluate` builds its simulator with them.
OBSERVATION_OPTIONS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(ScenarioConfig)
    if f.name.startswith("obs_") and f.name != "obs_radius_m")


def observation_options(config: ScenarioConfig) -> dict[str, Any]:
    """``{field: value}`` of ``config``'s :data:`OBSERVATION_OPTIONS`."""
    return {name: getattr(config, name) for name in OBSERVATION_OPTIONS}

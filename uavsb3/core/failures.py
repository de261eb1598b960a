"""UAV drop-out, the ``ScenarioConfig.failures`` option: UAVs that break down mid-episode
(docs/obs.md §12).

A failed UAV is down for the rest of the episode: from the slot it fails in, its action is
replaced by a REST without any effect (it does not serve, charge, take a charging slot or
move, spends and earns nothing), and its action mask is REST only (docs/obs.md §8). Three forms,
drawn at every reset from the env's seeded generator *after* every other draw, so a seed
gives the same field, cells, batteries and turn order with or without failures:

``{"at_slot": s, "fraction": f}``
    ``round(f · U)`` UAVs (half up; 10 % of 12 is 1, 25 % is 3), drawn uniformly per
    episode, fail at slot ``s`` (0-based: they do not act in slot ``s`` and after).
``{"slots": [s_1, ...], "uavs": [u_1, ...]}``
    UAV ``u_i`` fails at slot ``s_i`` (no draw).
``{"rate": p}``
    every working UAV fails before each slot with probability ``p`` (a geometric failure
    slot per UAV; ``p = 1``: all down from slot 0).

Metrics (docs/obs.md §10) with failures: coverage is unchanged (demand-based); the
residual energy ratio averages ``b / b_max`` over the *working* UAV-slots (a failed UAV's
battery is out of reach; 0 when no UAV worked); the action shares are shares of the working
UAV-slots (they sum to 1 unless every UAV was down all episode, then all are 0);
``failed_uavs`` (UAVs down by the episode's end) and ``failed_uav_slots`` are reported too.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["FailureConfig", "NEVER"]

#: Failure slot of a UAV that never fails.
NEVER = np.iinfo(np.int64).max

_FORMS = (("at_slot", "fraction"), ("slots", "uavs"), ("rate",))
_EXPECTED = ("None or a mapping {at_slot, fraction}, {slots, uavs} or {rate}")


def _fail(name: str, expected: str, got: Any) -> None:
    raise ValueError(f"{name}: expected {expected}, got {got!r}")


def _int(name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or not lo <= value <= hi:
        _fail(name, f"an integer in [{lo}, {hi}]", value)
    return int(value)


def _fraction(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not 0 <= value <= 1:
        _fail(name, "a number in [0, 1]", value)
    return float(value)


@dataclass(frozen=True)
class FailureConfig:
    """Which UAVs fail when (see the module docstring); build it with :meth:`from_value`.

    :param at_slot: with ``fraction``: the slot the drawn UAVs fail at.
    :param fraction: with ``at_slot``: the share of the UAVs that fail.
    :param slots: with ``uavs``: the failure slot of each listed UAV.
    :param uavs: with ``slots``: the UAVs that fail.
    :param rate: alone: per-slot failure probability of every working UAV.
    """

    at_slot: int | None = None
    fraction: float | None = None
    slots: tuple[int, ...] | None = None
    uavs: tuple[int, ...] | None = None
    rate: float | None = None

    @classmethod
    def from_value(cls, value: Any, n_uavs: int, horizon: int) -> FailureConfig | None:
        """Validate ``value`` (None, a mapping or a :class:`FailureConfig`) for a scenario
        with ``n_uavs`` UAVs and ``horizon`` slots. :raises ValueError: naming the key."""
        if value is None:
            return None
        if isinstance(value, FailureConfig):
            value = value.to_dict()
        if not isinstance(value, dict):
            _fail("failures", _EXPECTED, value)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(map(str, value)) - names)
        if unknown:
            raise ValueError(f"failures: unknown key(s) {unknown}; allowed: {sorted(names)}")
        keys = tuple(k for f in _FORMS for k in f if k in value)
        form = next((f for f in _FORMS if set(f) == set(keys)), None)
        if form is None:
            _fail("failures", _EXPECTED, value)
        last = horizon - 1
        if form == ("at_slot", "fraction"):
            return cls(at_slot=_int("failures.at_slot", value["at_slot"], 0, last),
                       fraction=_fraction("failures.fraction", value["fraction"]))
        if form == ("rate",):
            return cls(rate=_fraction("failures.rate", value["rate"]))
        slots, uavs = value["slots"], value["uavs"]
        for name, seq in (("slots", slots), ("uavs", uavs)):
            if not isinstance(seq, (list, tuple)):
                _fail(f"failures.{name}", "a list of integers", seq)
        if len(slots) != len(uavs):
            raise ValueError(f"failures: slots and uavs must have the same length, got "
                             f"{len(slots)} slots and {len(uavs)} uavs")
        uavs = tuple(_int(f"failures.uavs[{i}]", u, 0, n_uavs - 1) for i, u in enumerate(uavs))
        if len(set(uavs)) != len(uavs):
            _fail("failures.uavs", "each UAV at most once", list(uavs))
        slots = tuple(_int(f"failures.slots[{i}]", s, 0, last) for i, s in enumerate(slots))
        return cls(slots=slots, uavs=uavs)

    def to_dict(self) -> dict[str, Any]:
        """Plain types (round-trips through YAML/JSON and :meth:`from_value`)."""
        return {f.name: list(v) if isinstance(v, tuple) else v
                for f in dataclasses.fields(self) if (v := getattr(self, f.name)) is not None}

    def n_failing(self, n_uavs: int) -> int:
        """UAVs the ``fraction`` form fails: ``round(fraction · U)``, half up."""
        return min(n_uavs, math.floor(self.fraction * n_uavs + 0.5))

    def draw(self, rng: np.random.Generator, n_uavs: int, horizon: int) -> np.ndarray:
        """``(n_uavs,)`` int64 failure slot of each UAV (:data:`NEVER` for none)."""
        out = np.full(n_uavs, NEVER, dtype=np.int64)
        if self.slots is not None:
            out[list(self.uavs)] = self.slots
        elif self.fraction is not None:
            chosen = rng.choice(n_uavs, size=self.n_failing(n_uavs), replace=False)
            out[chosen] = self.at_slot
        elif self.rate > 0:
            first = rng.geometric(self.rate, size=n_uavs) - 1  # slots survived before failing
            out = np.where(first < horizon, first, NEVER).astype(np.int64)
        return out

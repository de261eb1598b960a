"""Schedulers: one interface (:class:`Scheduler`) for learned policies and baselines."""

from uavsb3.schedulers.base import SB3Scheduler, Scheduler
from uavsb3.schedulers.epg import EPGScheduler
from uavsb3.schedulers.epg_rollout import EPGRolloutScheduler
from uavsb3.schedulers.heuristics import AlwaysServeScheduler, GreedyScheduler, RandomScheduler

__all__ = ["Scheduler", "SB3Scheduler", "EPGScheduler", "GreedyScheduler", "RandomScheduler",
           "ASYNC_REVISE_PROB", "LOOKAHEAD_GAMMA", "VARIANTS",
           "AlwaysServeScheduler", "make_scheduler"]


# The revision probability of ``epg-async``, measured on tuning seeds 520-535 at U = 12,
# k = 1 on both presets (docs/epg.md §7).
ASYNC_REVISE_PROB = 0.85
# The lookahead weight of ``epg-lookahead``, measured on tuning seeds 520-535 at U = 12, k = 1
# on both presets (docs/epg.md §7).
LOOKAHEAD_GAMMA = 6.0
# Each EPG variant's settings; keyword arguments of make_scheduler override them.
_VARIANT_SETTINGS: dict[str, dict] = {
    "epg-simultaneous": {"simultaneous": True},
    "epg-raster": {"decision_order": "raster"},
    "epg-async": {"simultaneous": True, "revise_prob": ASYNC_REVISE_PROB},
    "epg-lookahead": {"gamma": LOOKAHEAD_GAMMA},
    "epg-lookahead-raster": {"gamma": LOOKAHEAD_GAMMA, "decision_order": "raster"},
}
#: EPG variants by CLI name (complete information all).
VARIANTS = tuple(_VARIANT_SETTINGS)


def make_scheduler(name: str, **kwargs) -> Scheduler:
    """Build a baseline by its CLI name: ``epg``, ``epg-simultaneous`` (EPG whose UAVs
    best-respond at once, not in turn order), ``epg-raster`` (EPG whose UAVs best-respond in
    row-major order of their cells, a convention a UAV can see), ``epg-async`` (simultaneous
    EPG whose UAVs each revise with probability :data:`ASYNC_REVISE_PROB` and otherwise
    hold), ``epg-lookahead`` (EPG weighing the next slot's projected coverage by
    :data:`LOOKAHEAD_GAMMA`), ``epg-lookahead-raster`` (both), ``greedy``, ``random``,
    ``serve``."""
    table = {"epg": EPGScheduler, "greedy": GreedyScheduler, "random": RandomScheduler,
             "serve": AlwaysServeScheduler, "epg_rollout": EPGRolloutScheduler}
    if name in _VARIANT_SETTINGS:
        return EPGScheduler(**{**_VARIANT_SETTINGS[name], **kwargs})
    if name not in table:
        raise ValueError(f"scheduler: expected one of {sorted([*table, *VARIANTS])}, "
                         f"got {name!r}")
    return table[name](**kwargs)

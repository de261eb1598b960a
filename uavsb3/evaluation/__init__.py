"""Measuring schedules: the one evaluation path every coverage number comes from
(:mod:`.runner`) and the certified upper bound on coverage (:mod:`.bound`)."""

from uavsb3.evaluation.bound import Bound, coverage_upper_bound, max_satisfied_demand
from uavsb3.evaluation.runner import (
    METRICS,
    EpisodeRecord,
    EvaluationResult,
    evaluate,
    mean_ci,
    paired_columns_vs_epg,
    paired_difference,
    parse_seeds,
)

__all__ = ["evaluate", "EvaluationResult", "EpisodeRecord", "mean_ci", "paired_difference",
           "paired_columns_vs_epg", "METRICS", "parse_seeds", "Bound", "coverage_upper_bound",
           "max_satisfied_demand"]

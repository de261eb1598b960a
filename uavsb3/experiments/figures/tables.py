"""Summary rows of the sweep's records (one per cell) and the CSV writer."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3.core.io import atomic_write_text
from uavsb3.evaluation import mean_ci
from uavsb3.experiments.figures.cells import METHODS

__all__ = ["SUMMARY_METRICS", "summarise", "write_csv", "episode_rows", "read_episodes",
           "read_summary"]

SUMMARY_METRICS = ("coverage_ratio", "residual_energy_ratio", "share_serve", "share_fly",
                   "share_charge", "share_rest", "charge_fail_count", "off_grid_count",
                   "no_energy_count")


def _bounds_by_seed(records: Sequence[dict[str, Any]]
                    ) -> dict[tuple[int, float, int], dict[int, float]]:
    """(figure, k, U) -> {seed: certified bound of that seed's field} from the bound cells."""
    out: dict[tuple[int, float, int], dict[int, float]] = {}
    for rec in records:
        if rec["method"] == "bound" and rec["status"] == "ok":
            key = (int(rec["figure"]), float(rec["charge_kj"]), int(rec["n_uavs"]))
            out[key] = {int(e["seed"]): float(e["coverage_ratio"]) for e in rec["episodes"]}
    return out


def _of_bound(rec: dict[str, Any], bounds: dict[tuple[int, float, int], dict[int, float]]
              ) -> tuple[float, float, float]:
    """Mean and 95 % interval over the seeds of coverage / the bound of the same field (NaN
    without a bound cell for every seed, and for the bound itself)."""
    nan = (float("nan"),) * 3
    per_seed = bounds.get((int(rec["figure"]), float(rec["charge_kj"]), int(rec["n_uavs"])))
    eps = rec.get("episodes") or []
    if rec["method"] == "bound" or not per_seed or not eps:
        return nan
    if any(per_seed.get(int(e["seed"]), 0.0) <= 0 for e in eps):
        return nan
    return mean_ci(e["coverage_ratio"] / per_seed[int(e["seed"])] for e in eps)


def summarise(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per record: mean and 95 % t-interval of coverage and residual energy over the
    seeds, of coverage / the certified bound of the same seed's field (``coverage_of_bound``,
    when the records hold the bound's cell), means of the shares and failure counts, the
    status and the source."""
    records = list(records)
    bounds = _bounds_by_seed(records)
    rows = []
    for rec in records:
        row: dict[str, Any] = {k: rec[k] for k in ("figure", "preset", "method", "charge_kj",
                                                     "n_uavs", "horizon")}
        row["label"] = METHODS[rec["method"]]
        row["n_seeds"] = len(rec["seeds"])
        row["seeds"] = " ".join(map(str, rec["seeds"]))
        row["status"] = rec["status"]
        eps = rec.get("episodes") or []
        for m in SUMMARY_METRICS:
            vals = [e[m] for e in eps if m in e]
            if m in ("coverage_ratio", "residual_energy_ratio"):
                if vals:
                    mean, lo, hi = mean_ci(vals)
                else:
                    mean = lo = hi = float("nan")
                row[f"{m}_mean"], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = mean, lo, hi
            else:
                row[m] = float(np.mean(vals)) if vals else float("nan")
        (row["coverage_of_bound_mean"], row["coverage_of_bound_ci_low"],
         row["coverage_of_bound_ci_high"]) = _of_bound(rec, bounds)
        row["seconds"] = float(rec.get("seconds", float("nan")))
        row["source"] = rec.get("source", "")
        row["note"] = rec.get("note", "")
        rows.append(row)
    return rows


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return v


def write_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Write summary (or episode) rows as CSV, atomically; NaN becomes an empty field."""
    path = Path(path)
    buf = io.StringIO()
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    writer = csv.DictWriter(buf, fieldnames=fields)
    writer.writeheader()
    writer.writerows({k: _fmt(r.get(k, "")) for k in fields} for r in rows)
    atomic_write_text(path, buf.getvalue())
    return path


def episode_rows(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (record, seed) with every per-episode metric."""
    out = []
    for rec in records:
        for ep in rec.get("episodes") or []:
            out.append({"figure": rec["figure"], "preset": rec["preset"],
                        "method": rec["method"], "charge_kj": rec["charge_kj"],
                        "n_uavs": rec["n_uavs"], "horizon": rec["horizon"], **ep})
    return out


def read_episodes(path: str | Path) -> list[dict[str, Any]]:
    """The rows of an episodes CSV (:func:`episode_rows` as ``scripts/reproduce.py`` writes
    it), the columns the verdicts need typed (the others as read).

    :raises ValueError: a column missing (naming it and the file).
    """
    path = Path(path)
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        need = {"figure", "method", "charge_kj", "n_uavs", "seed", "coverage_ratio"}
        missing = sorted(need - set(reader.fieldnames or ()))
        if missing:
            raise ValueError(f"{path}: expected the columns {sorted(need)}; missing {missing}")
        rows = []
        for r in reader:
            rows.append({**r, "figure": int(r["figure"]), "charge_kj": float(r["charge_kj"]),
                         "n_uavs": int(r["n_uavs"]), "seed": int(r["seed"]),
                         "coverage_ratio": float(r["coverage_ratio"])})
    return rows


def read_summary(path: str | Path) -> list[dict[str, Any]]:
    """A summary CSV (:func:`summarise` rows as :func:`write_csv` writes them) read back with
    numbers as numbers (an empty field is NaN)."""
    floats = ("charge_kj", "seconds", *(m for m in SUMMARY_METRICS
                                        if m not in ("coverage_ratio", "residual_energy_ratio")))
    out = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            typed: dict[str, Any] = {}
            for k, v in row.items():
                if k in ("figure", "n_uavs", "horizon", "n_seeds"):
                    typed[k] = int(v)
                elif k.endswith(("_mean", "_ci_low", "_ci_high")) or k in floats:
                    typed[k] = float(v) if v != "" else float("nan")
                else:
                    typed[k] = v
            out.append(typed)
    return out

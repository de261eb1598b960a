"""How many paired fields claim (b) needs: the spread of dual − EPG in the committed sweep.

From the per-seed episodes of the Fig. 2 / Fig. 3 sweep (``results/fig2_episodes.csv``,
``results/fig3_episodes.csv``: one row per (method, k, U, seed), every method on the same
field for a seed), per claim-(b) cell (U = 12, 16, …, 40 × k = 1, 2 of each preset): the
paired differences ``coverage(dual) − coverage(EPG)`` over the seeds both have, their mean and
standard deviation ``sd``, and the fields ``n`` a paired 95 % t-interval of half-width at most
0.01 needs at that sd (:func:`~.claims.n_for_half_width`). With 5 seeds a cell the sd is itself
uncertain, so the table also gives the upper end of its 95 % chi-square interval and the n
at that sd. Writes ``<out>/claims_power.csv`` and ``.md``; reads nothing but the CSVs::

    python scripts/claims_power.py                      # dual_exit, results/
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from scipy import stats

from uavsb3.core.io import atomic_write_text
from uavsb3.experiments.figures.cells import FAMILIES, FIGURES
from uavsb3.experiments.figures.claims import CLAIM_B, n_for_half_width, paired
from uavsb3.experiments.figures.claims_table import CLAIM_B_RATES, CLAIM_B_UAVS, HALF_WIDTH
from uavsb3.experiments.figures.tables import read_episodes, write_csv

__all__ = ["power_rows", "power_markdown", "main"]


def _sd_upper(sd: float, n: int, confidence: float = 0.95) -> float:
    """Upper end of the chi-square interval of a standard deviation from n values."""
    return sd * math.sqrt((n - 1) / float(stats.chi2.ppf((1 - confidence) / 2, n - 1)))


def power_rows(episodes: Iterable[dict[str, Any]], family: str = "dual_exit",
               rates: Sequence[float] = CLAIM_B_RATES, uavs: Sequence[int] = CLAIM_B_UAVS,
               half_width: float = HALF_WIDTH) -> list[dict[str, Any]]:
    """One row per claim-(b) cell (figure-major, then k, then U) from episode rows."""
    if family not in FAMILIES:
        raise ValueError(f"family: expected one of {list(FAMILIES)}, got {family!r}")
    cov: dict[tuple[int, str, float, int], dict[int, float]] = {}
    for e in episodes:
        key = (int(e["figure"]), str(e["method"]), float(e["charge_kj"]), int(e["n_uavs"]))
        cov.setdefault(key, {})[int(e["seed"])] = float(e["coverage_ratio"])
    rows = []
    for fig in sorted(FIGURES):
        for k in rates:
            for u in uavs:
                a, b = cov.get((fig, family, float(k), int(u))), cov.get((fig, "epg", float(k),
                                                                           int(u)))
                row: dict[str, Any] = {"preset": FIGURES[fig], "k": float(k), "U": int(u),
                                       "method": family}
                d = paired(a, b)
                if d is None:
                    row["note"] = "fewer than 2 seeds with both methods"
                    rows.append(row)
                    continue
                seeds = sorted(set(a) & set(b))
                diffs = [a[s] - b[s] for s in seeds]
                sd = math.sqrt(sum((x - d.mean) ** 2 for x in diffs) / (d.n - 1))
                hi = _sd_upper(sd, d.n)
                row.update(n=d.n, seeds=" ".join(map(str, seeds)), difference=d.mean,
                           ci_low=d.low, ci_high=d.high, sd_difference=sd,
                           n_for_half_width=n_for_half_width(sd, half_width),
                           sd_upper=hi, n_at_sd_upper=n_for_half_width(hi, half_width), note="")
                rows.append(row)
    return rows


def power_markdown(rows: Sequence[dict[str, Any]], command: str, family: str,
                   sources: Sequence[str], half_width: float = HALF_WIDTH) -> str:
    """``results/claims_power.md`` from :func:`power_rows`."""
    fam = FAMILIES[family]
    ok = [r for r in rows if "sd_difference" in r]
    md = [f"# Claim (b): fields needed for a paired ±{half_width:g} interval ({fam.label} "
          "− EPG)", "",
          f"Written by `{command}` (uavsb3.experiments.figures.claims_power) from "
          + ", ".join(f"`{s}`" for s in sources) + f", the committed sweep. Claim (b): "
          f"\"{CLAIM_B}\". Per cell, the paired per-seed differences coverage({fam.label}) "
          "− coverage(EPG) on the same fields: n, their mean with its 95 % t-interval, their "
          f"standard deviation `sd`, and `n ±{half_width:g}`, the fewest fields whose paired "
          f"95 % t-interval has half-width ≤ {half_width:g} at that sd "
          "(t_{0.975, n−1} · sd / √n). With n this small the sd is uncertain: `sd hi` is the "
          "upper end of its 95 % chi-square interval and `n at sd hi` the fields at that sd.",
          "", "| preset | k | U | n | difference [95 % CI] | sd | n ±0.01 | sd hi | "
          "n at sd hi |", "|---" * 9 + "|"]
    for r in rows:
        if "sd_difference" not in r:
            md.append(f"| {r['preset']} | {r['k']:g} | {r['U']} | – | {r['note']} | – | – | – "
                      "| – |")
            continue
        md.append(f"| {r['preset']} | {r['k']:g} | {r['U']} | {r['n']} | "
                  f"{r['difference']:+.4f} [{r['ci_low']:+.4f}, {r['ci_high']:+.4f}] | "
                  f"{r['sd_difference']:.4f} | {r['n_for_half_width']} | {r['sd_upper']:.4f} | "
                  f"{r['n_at_sd_upper']} |")
    if ok:
        md += ["", "## Summary", ""]
        for preset in FIGURES.values():
            mine = sorted((r for r in ok if r["preset"] == preset),
                          key=lambda r: r["n_for_half_width"])
            if not mine:
                continue
            med = mine[len(mine) // 2]["n_for_half_width"]
            md.append(f"- {preset}: n ±{half_width:g} from {mine[0]['n_for_half_width']} "
                      f"(k = {mine[0]['k']:g}, U = {mine[0]['U']}) to "
                      f"{mine[-1]['n_for_half_width']} (k = {mine[-1]['k']:g}, U = "
                      f"{mine[-1]['U']}), median {med}, over {len(mine)} cells.")
    return "\n".join(md) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Read the episodes CSVs, write the power table."""
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--family", choices=list(FAMILIES), default="dual_exit")
    p.add_argument("--results", type=Path, default=Path("results"),
                   help="where fig2_episodes.csv / fig3_episodes.csv are and the table goes")
    args = p.parse_args(argv)
    sources = [args.results / f"fig{f}_episodes.csv" for f in sorted(FIGURES)]
    missing = [str(s) for s in sources if not s.is_file()]
    if missing:
        p.error(f"--results: no {', '.join(missing)} (scripts/reproduce.py writes them)")
    episodes = [e for s in sources for e in read_episodes(s)]
    rows = power_rows(episodes, args.family)
    command = "python scripts/claims_power.py " + shlex.join(argv)
    write_csv(rows, args.results / "claims_power.csv")
    md = args.results / "claims_power.md"
    atomic_write_text(md, power_markdown(rows, command.strip(), args.family,
                                         [str(s) for s in sources]))
    print(f"{sum('sd_difference' in r for r in rows)} of {len(rows)} cells -> {md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The figure's panels: coverage against U per k, residual energy at one k."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3.core.io import atomic_savefig
from uavsb3.experiments.figures.cells import FIGURES, METHODS

__all__ = ["plot_figure"]

_STYLE = {
    "mlp_dagger": dict(color="tab:orange", marker="P"),
    "mlp_exit": dict(color="darkgoldenrod", marker="X", linestyle="--"),
    "dual_dagger": dict(color="tab:pink", marker="h"),
    "dual_exit": dict(color="darkmagenta", marker="p", linestyle="--"),
    "a2c_lstm": dict(color="tab:red", marker="o"),
    "drqn": dict(color="tab:blue", marker="s"),
    "epg": dict(color="tab:green", marker="^"),
    "epg-simultaneous": dict(color="tab:olive", marker="v", linestyle="--"),
    "rollout": dict(color="tab:brown", marker="*", linestyle="-."),
    "greedy": dict(color="tab:purple", marker="D", linestyle=":"),
    "serve": dict(color="tab:gray", marker="x", linestyle=":"),
    "bound": dict(color="black", marker="", linestyle="--"),
}


def plot_figure(rows: Sequence[dict[str, Any]], path: str | Path, figure: int,
                energy_k: float = 1.0, title_note: str = "") -> Path:
    """Panels (a)-(c): coverage vs U per k; (d): residual energy vs U at ``energy_k``.

    Lines are means over seeds, bands the 95 % t-intervals; skipped cells are absent (the
    legend says so).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r["status"] == "ok" and r["figure"] == figure]
    rates = sorted({r["charge_kj"] for r in rows if r["figure"] == figure})
    methods = [m for m in METHODS if any(r["method"] == m for r in rows)]
    missing: dict[str, set[float]] = {}
    for r in rows:
        if r["status"] != "ok" and r["figure"] == figure:
            missing.setdefault(METHODS[r["method"]], set()).add(float(r["charge_kj"]))
    skipped = [f"{name} (k = {', '.join(f'{k:g}' for k in sorted(ks))})"
               for name, ks in sorted(missing.items())]
    n_cov = max(1, len(rates[:3]))
    fig, axes = plt.subplots(1, n_cov + 1, figsize=(4.8 * (n_cov + 1), 4.4),
                             constrained_layout=True)
    letters = "abc"
    for j, k in enumerate(rates[:3]):
        ax = axes[j]
        _draw(ax, ok, methods, k, "coverage_ratio")
        ax.set_title(f"({letters[j]}) coverage, k = {k:g} kJ/slot")
        ax.set_xlabel("number of UAVs U")
        ax.set_ylabel("coverage ratio")
        ax.set_ylim(0, 1.02)
    ek = energy_k if energy_k in rates else (rates[len(rates) // 2] if rates else energy_k)
    ax = axes[n_cov]
    _draw(ax, ok, [m for m in methods if m != "bound"], ek, "residual_energy_ratio")
    ax.set_title(f"(d) residual energy, k = {ek:g} kJ/slot")
    ax.set_xlabel("number of UAVs U")
    ax.set_ylabel("residual energy ratio")
    ax.set_ylim(0, 1.02)
    uavs = sorted({int(r["n_uavs"]) for r in rows if r["figure"] == figure})
    for a in axes:
        a.set_xticks(uavs)
    # Legend entries from every panel (a learned method may have a policy only at some k).
    entries: dict[str, Any] = {}
    for a in axes:
        for handle, label in zip(*a.get_legend_handles_labels()):
            entries.setdefault(label, handle)
    labels, handles = list(entries), list(entries.values())
    if skipped:
        labels = [*labels, "no shipped policy: " + ", ".join(skipped)]
        handles = [*handles, plt.Line2D([], [], linestyle="none")]
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), 8 if n_cov >= 3 else 4),
               frameon=False)
    fig.suptitle(f"Fig. {figure} reproduction: {FIGURES[figure]}{title_note}")

    try:
        return atomic_savefig(fig, path, dpi=110)
    finally:
        plt.close(fig)


def _draw(ax: Any, rows: Sequence[dict[str, Any]], methods: Sequence[str], k: float,
          metric: str) -> None:
    for m in methods:
        pts = sorted((r["n_uavs"], r[f"{metric}_mean"], r[f"{metric}_ci_low"],
                      r[f"{metric}_ci_high"]) for r in rows
                     if r["method"] == m and math.isclose(r["charge_kj"], k))
        pts = [p for p in pts if not math.isnan(p[1])]
        if not pts:
            continue
        x, y, lo, hi = (np.array(v, dtype=float) for v in zip(*pts, strict=True))
        style = _STYLE.get(m, {})
        ax.plot(x, y, label=METHODS[m], markersize=4, **style)
        band = ~np.isnan(lo)
        if band.any():
            ax.fill_between(x[band], lo[band], hi[band], color=style.get("color"), alpha=0.15,
                            linewidth=0)
    ax.grid(alpha=0.3)


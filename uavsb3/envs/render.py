"""Pictures of one env of a :class:`~uavsb3.core.sim.UAVSim`: RGB frames and ANSI text."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from uavsb3.core.io import atomic_path
from uavsb3.core.sim import UAVSim

__all__ = ["render_ansi", "render_rgb", "write_episode_gif", "render_frame"]


def render_ansi(sim: UAVSim, e: int = 0) -> str:
    """Text grid: remaining demand digits, ``S<free>`` on stations, ``[n]`` UAVs in a cell."""
    rows, cols = sim.config.grid
    rem = sim.remaining_demand(e).reshape(rows, cols)
    free = sim.free_slots(e).reshape(rows, cols)
    slots = sim.slots[e].reshape(rows, cols)
    count = np.bincount(sim.cell[e], minlength=rows * cols).reshape(rows, cols)
    lines = [f"t={int(sim.t[e])}/{sim.config.horizon}  "
             f"battery min/mean={sim.battery[e].min():.1f}/{sim.battery[e].mean():.1f} kJ"]
    for r in range(rows):
        cells = []
        for c in range(cols):
            tag = f"S{free[r, c]}" if slots[r, c] else f"{rem[r, c]:>2d}"
            tag += f"[{count[r, c]}]" if count[r, c] else "   "
            cells.append(f"{tag:>6s}")
        lines.append(" ".join(cells))
    return "\n".join(lines) + "\n"


def render_rgb(sim: UAVSim, e: int = 0, dpi: int = 80) -> np.ndarray:
    """``(H, W, 3)`` uint8 frame: demand heat map (remaining demand, satisfied cells pale),
    stations labelled with free/total slots, service disks, UAVs coloured by battery."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.patches import Circle, Rectangle

    cfg = sim.config
    rows, cols = cfg.grid
    demand = sim.demand[e].reshape(rows, cols)
    rem = sim.remaining_demand(e).reshape(rows, cols)
    fig = plt.Figure(figsize=(6.8, 6.0), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.02, 0.02, 0.8, 0.9))
    vmax = max(1, int(sim.demand.max()))
    # vmax above the peak keeps the map light enough for the UAV markers to stand out.
    ax.imshow(rem, cmap="Oranges", vmin=0, vmax=1.6 * vmax, extent=(0, cols, rows, 0))
    # Cells whose demand is fully met this slot are hatched so "served" reads at a glance.
    for r, c in zip(*np.nonzero((demand > 0) & (rem == 0))):
        ax.add_patch(Rectangle((c, r), 1, 1, fill=False, hatch="//", ec="tab:green", lw=0))
    slots, free = sim.slots[e].reshape(rows, cols), sim.free_slots(e).reshape(rows, cols)
    for r, c in zip(*np.nonzero(slots)):
        ax.add_patch(Rectangle((c + 0.1, r + 0.1), 0.8, 0.8, fill=False, ec="tab:blue", lw=2))
        ax.text(c + 0.5, r + 0.55, f"{free[r, c]}/{slots[r, c]}", ha="center", va="center",
                fontsize=7, color="tab:blue", weight="bold")
    radius = cfg.service_radius_m / cfg.cell_m
    cmap = plt.get_cmap("RdYlGn")
    rc = sim.row_col[e]
    frac = sim.battery[e] / cfg.battery_kj
    jitter = np.random.default_rng(0).uniform(-0.25, 0.25, size=rc.shape)
    for (r, c), f, (jr, jc) in zip(rc, frac, jitter):
        ax.add_patch(Circle((c + 0.5, r + 0.5), radius, fill=False, ec="0.4", lw=0.5, ls=":"))
        ax.scatter([c + 0.5 + jc], [r + 0.5 + jr], s=45, color=cmap(f), edgecolors="k",
                   linewidths=0.6, zorder=3)
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    ax.set_xticks(range(cols + 1))
    ax.set_yticks(range(rows + 1))
    ax.tick_params(labelbottom=False, labelleft=False, length=0)
    ax.grid(True, color="0.85", lw=0.5)
    ssl = int(np.where((sim.servers_last[e] >= sim.demand[e]) & (sim.demand[e] > 0),
                       sim.demand[e], 0).sum())
    ax.set_title(f"t = {int(sim.t[e])}/{cfg.horizon}   SSL = {ssl}/{int(sim.demand[e].sum())}"
                 f"   mean battery = {frac.mean():.0%}", fontsize=9)
    cax = fig.add_axes((0.85, 0.1, 0.03, 0.75))
    sm = matplotlib.cm.ScalarMappable(cmap=cmap, norm=matplotlib.colors.Normalize(0, 1))
    fig.colorbar(sm, cax=cax).set_label("UAV battery / b_max", fontsize=8)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def write_episode_gif(sim: UAVSim, act: Callable[[np.ndarray], np.ndarray], path: Path,
                      slots: int, every: int = 1, fps: float = 5.0) -> list[np.ndarray]:
    """Play ``slots`` slots of env 0 of a freshly reset ``sim`` with ``act(obs) -> actions``,
    write every ``every``-th frame to a GIF at ``path`` (atomically) and return the frames."""
    import imageio.v2 as imageio

    frames = [render_rgb(sim)]
    for t in range(min(slots, sim.config.horizon)):
        sim.step(act(sim.observe()))
        if (t + 1) % every == 0:
            frames.append(render_rgb(sim))
    with atomic_path(path) as tmp:  # a failed write never destroys an earlier GIF
        imageio.mimsave(tmp, frames, format="GIF", duration=1000.0 / fps, loop=0)
    return frames



def render_frame(sim: UAVSim, render_mode: str | None, e: int = 0) -> str | np.ndarray | None:
    """What a PettingZoo face's ``render()`` returns for its ``render_mode``: None without one,
    the text grid for ``"ansi"``, else the RGB frame."""
    if render_mode is None:
        return None
    if render_mode == "ansi":
        return render_ansi(sim, e)
    return render_rgb(sim, e)

"""Learning curves from run folders: ``eval/coverage_ratio`` (the BaselineEvalCallback of
``scripts/train.py``) against UAV-steps, with EPG and greedy on the same seeds as flat lines.

Reads the TensorBoard event files of each run (``RUN/tb``), writes one PNG and a CSV of the
points. Example::

    uavsb3 curve learning --run runs/A LABEL_A --run runs/B LABEL_B \\
        --out docs/img/learning_curve.png

``python scripts/learning_curve.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uavsb3.core.io import atomic_savefig, atomic_write_csv

__all__ = ["main"]

TAGS = ("eval/coverage_ratio", "eval/epg_coverage_ratio", "eval/greedy_coverage_ratio")


def read_scalars(run: Path) -> dict[str, list[tuple[int, float]]]:
    """``{tag: [(step, value), ...]}`` of :data:`TAGS` over every event file under ``run``."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    out: dict[str, list[tuple[int, float]]] = {tag: [] for tag in TAGS}
    for events in sorted(run.rglob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in TAGS:
            if tag in acc.Tags()["scalars"]:
                out[tag] += [(e.step, e.value) for e in acc.Scalars(tag)]
    return {tag: sorted(points) for tag, points in out.items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", nargs=2, action="append", metavar=("RUN_DIR", "LABEL"),
                   required=True)
    p.add_argument("--out", type=Path, required=True, help="PNG path (a .csv goes beside it)")
    p.add_argument("--title", default="coverage on the evaluation seeds")
    args = p.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    rows = []
    refs: dict[str, float] = {}
    for run_dir, label in args.run:
        scalars = read_scalars(Path(run_dir))
        points = scalars["eval/coverage_ratio"]
        if not points:
            print(f"learning_curve.py: error: --run {run_dir}: no eval/coverage_ratio "
                  "(train with --eval-freq)", file=sys.stderr)
            return 2
        ax.plot([s for s, _ in points], [v for _, v in points], marker="o", label=label)
        rows += [{"run": label, "uav_steps": s, "coverage_ratio": round(v, 4)} for s, v in points]
        for tag, name in (("eval/epg_coverage_ratio", "EPG"),
                          ("eval/greedy_coverage_ratio", "greedy")):
            if scalars[tag]:
                refs.setdefault(name, scalars[tag][-1][1])
    for (name, value), style in zip(refs.items(), ("--", ":"), strict=False):
        ax.axhline(value, linestyle=style, color="gray", label=f"{name} ({value:.3f})")
    ax.set_xlabel("UAV-steps")
    ax.set_ylabel("coverage ratio")
    ax.set_title(args.title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_savefig(fig, args.out, dpi=120)
    atomic_write_csv(args.out.with_suffix(".csv"), rows)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""A run's learning curve from its kept checkpoints, evaluated after the fact.

``scripts/train.py`` keeps ``checkpoints/model_<n>_steps.zip`` at every checkpoint; a run
whose ``eval/*`` are missing (resumed before ``--resume`` re-created the evaluation callback)
or too sparse gets its curve here: this script measures each kept model on fixed seeds
through ``uavsb3.evaluate`` (greedy actions, the run's own scenario from ``config.yml``)
beside EPG, greedy and always-SERVE on the same seeds, and writes ``<out>.csv``,
``<out>.png`` and ``<out>.md``. The checkpoints are the run's own files: they are loaded the
SB3 way (trusted pickles of this machine's run).

    uavsb3 curve checkpoint --run runs/a2c_long-uniform \\
        --label "A2C-LSTM from reward" --seeds 10000-10007 --out results/a2c_long_curve

``python scripts/checkpoint_curve.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
from pathlib import Path

import torch as th
import yaml

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_savefig, atomic_write_csv, atomic_write_text
from uavsb3.evaluation import evaluate, parse_seeds
from uavsb3.schedulers import SB3Scheduler, make_scheduler

__all__ = ["main"]

BASELINES = ("epg", "greedy", "serve")


def checkpoints(run: Path) -> list[tuple[int, Path]]:
    """``(UAV-steps, model zip)`` of every kept checkpoint, oldest first."""
    found = []
    for path in (run / "checkpoints").glob("model_*_steps.zip"):
        m = re.fullmatch(r"model_(\d+)_steps\.zip", path.name)
        if m:
            found.append((int(m.group(1)), path))
    return sorted(found)


def measure(scheduler, config: ScenarioConfig, seeds: list[int]) -> tuple[float, float]:
    result = evaluate(scheduler, config, seeds)
    return (float(result.values("coverage_ratio").mean()),
            float(result.values("residual_energy_ratio").mean()))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", type=Path, required=True, help="run folder of scripts/train.py")
    p.add_argument("--label", default=None)
    p.add_argument("--seeds", default="10000-10007")
    p.add_argument("--out", type=Path, required=True, help="output prefix (.csv .png .md)")
    args = p.parse_args(argv)
    th.set_num_threads(1)
    record_path = args.run / "config.yml"
    if not record_path.is_file():
        p.error(f"--run: no config.yml in {str(args.run)!r}")
    found = checkpoints(args.run)
    if not found:
        p.error(f"--run: no checkpoints/model_<n>_steps.zip in {str(args.run)!r}")
    record = yaml.safe_load(record_path.read_text())
    config = ScenarioConfig.from_dict(record["scenario"])
    seeds = parse_seeds(args.seeds)
    label = args.label or args.run.name
    rows = []
    for steps, path in found:
        cov, energy = measure(SB3Scheduler.load(path, algo=record["algo"], deterministic=True),
                              config, seeds)
        rows.append({"run": label, "uav_steps": steps, "coverage_ratio": round(cov, 4),
                     "residual_energy_ratio": round(energy, 4)})
        print(f"{steps}: coverage {cov:.4f}, residual energy {energy:.3f}")
    refs = {name: measure(make_scheduler(name), config, seeds) for name in BASELINES}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_csv(args.out.with_suffix(".csv"), rows)
    plot(args.out.with_suffix(".png"), rows, refs, label)
    command = "python scripts/checkpoint_curve.py " + shlex.join(
        sys.argv[1:] if argv is None else argv)
    lines = [f"# Learning curve of `{args.run.name}` from its checkpoints", "",
             f"Written by `{command}`. Greedy actions on seeds {args.seeds}, the run's "
             f"scenario; baselines on the same seeds: "
             + ", ".join(f"{n} {c:.4f}" for n, (c, _) in refs.items()) + ".", "",
             "| UAV-steps | coverage | residual energy |", "|---:|---:|---:|"]
    lines += [f"| {r['uav_steps']:,} | {r['coverage_ratio']} | {r['residual_energy_ratio']} |"
              for r in rows]
    atomic_write_text(args.out.with_suffix(".md"), "\n".join(lines) + "\n")
    return 0


def plot(path: Path, rows: list[dict], refs: dict[str, tuple[float, float]], label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([r["uav_steps"] for r in rows], [r["coverage_ratio"] for r in rows], "o-",
            label=label)
    for (name, (cov, _)), style in zip(refs.items(), ("--", ":", "-."), strict=False):
        ax.axhline(cov, linestyle=style, color="gray", label=f"{name} ({cov:.3f})")
    ax.set_xlabel("UAV-steps")
    ax.set_ylabel("coverage ratio")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=120)


if __name__ == "__main__":
    raise SystemExit(main())

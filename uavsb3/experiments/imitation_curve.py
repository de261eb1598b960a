"""Learning curves of behaviour cloning: closed-loop coverage and switch accuracy of each
student against gradient steps, all on the same teacher data, until coverage stops rising.

Label accuracy saturates within one epoch while the clone's coverage keeps rising (the 1-2 %
of labels where a UAV switches action carry the rest), so this script measures the clone
itself: at every checkpoint step the sampling clone acts alone on the monitoring seeds
(``uavsb3.evaluate``), and the held-out fields give the label and switch accuracy of the
same loss code (one pass at learning rate 0). One cosine-annealed run per student spans
the largest checkpoint, so a checkpoint is the run at that step, not a separate run.

A student is ``LABEL=STUDENT[:JSON]``: one of ``uavsb3.training.imitation.STUDENTS`` and
DaggerSettings fields over the defaults, e.g. ``dual-nomem=dual:{"memory": false}`` (the
dual with its memory switched off, trained on shuffled single samples) or
``lstm-c10=lstm:{"chunk": 10, "burn_in": 2, "batch_chunks": 240}``; the key ``policy``
holds policy kwargs over the student's, e.g. ``dual:{"policy": {"ortho_init": true}}``.

Example (results/imitation_curve.*)::

    uavsb3 curve imitation --students cnn lstm dual \\
        'dual-nomem=dual:{"memory": false}' --steps 100 200 400 800 1600 \\
        --monitor-seeds 500-507 --out results/imitation_curve

``python scripts/imitation_curve.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch as th  # noqa: E402

from uavsb3.core.config import ScenarioConfig  # noqa: E402
from uavsb3.core.io import atomic_savefig, atomic_write_text  # noqa: E402
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds  # noqa: E402
from uavsb3.schedulers.card import load_policy  # noqa: E402
from uavsb3.schedulers.policy import PolicyScheduler, is_recurrent  # noqa: E402
from uavsb3.training.imitation import STUDENTS, build_student, student_config  # noqa: E402
from uavsb3.training.warm_start import (  # noqa: E402
    DaggerSettings,
    TeacherData,
    collect,
    memory_off,
    refresh_states,
    train_bc,
)

__all__ = ["main"]

TRAIN_FIELDS = 700_000  # the fields of research/probes/student_bc.py
HELD_FIELDS = 700_100
COLUMNS = ["student", "step", "samples", "coverage", "coverage_ci_low", "coverage_ci_high",
           "held_accuracy", "held_switch_accuracy", "train_loss", "wall_s"]


def parse_student(spec: str) -> tuple[str, str, dict]:
    """``LABEL=STUDENT[:JSON]`` (or just ``STUDENT``) -> (label, student, settings)."""
    label, _, rest = spec.rpartition("=") if "=" in spec.split(":")[0] else ("", "", spec)
    name, _, extra = rest.partition(":")
    if name not in STUDENTS:
        raise ValueError(f"--students: {spec!r}: expected one of {sorted(STUDENTS)}")
    try:
        overrides = json.loads(extra) if extra else {}
    except json.JSONDecodeError as err:
        raise ValueError(f"--students: {spec!r}: the settings are not JSON ({err})") from err
    return label or name, name, overrides


def held_accuracy(policy, held: TeacherData, settings: DaggerSettings) -> dict[str, float]:
    """Label and switch accuracy on held-out fields: one pass of the training loss code at
    learning rate 0 (nothing moves)."""
    if settings.memory:
        refresh_states(policy, held)
    frozen = DaggerSettings(**{**asdict(settings), "learning_rate": 0.0})
    return train_bc(policy, held, 1, frozen, np.random.default_rng(0), log=lambda s: None)


def run_student(label: str, name: str, overrides: dict, cfg: ScenarioConfig, steps: list[int],
                monitor: list[int], n_fields: int, log, teacher: str = "epg") -> list[dict]:
    overrides = dict(overrides)
    policy_kwargs = overrides.pop("policy", None)
    settings = DaggerSettings(n_envs=n_fields, seed=1, **overrides)
    th.manual_seed(0)
    policy = build_student(name, cfg, policy_kwargs=policy_kwargs).policy
    recurrent_memory = is_recurrent(policy) and settings.memory
    if is_recurrent(policy) and not settings.memory:
        memory_off(policy)
    tutor = load_policy(teacher, cfg) if teacher.endswith(".zip") else teacher
    train = collect(policy, tutor, cfg, [TRAIN_FIELDS + i for i in range(n_fields)], 1.0,
                    settings.chunk)
    held = collect(policy, tutor, cfg, [HELD_FIELDS, HELD_FIELDS + 1], 1.0, settings.chunk)
    if recurrent_memory:
        refresh_states(policy, train)
    if recurrent_memory:
        per_step = settings.batch_chunks * (settings.chunk - settings.burn_in)
        per_epoch = max(1, len(train) // settings.batch_chunks)
    else:
        per_step = settings.batch_samples
        per_epoch = max(1, math.ceil(train.labels.size / settings.batch_samples))
    epochs = math.ceil(max(steps) / per_epoch)
    rows: list[dict] = []
    t0 = time.perf_counter()
    last_loss: dict[str, float] = {}

    def checkpoint(step: int) -> bool:
        if step not in steps:
            return True
        acc = held_accuracy(policy, held, settings)
        result = evaluate(PolicyScheduler(policy, deterministic=False), cfg, monitor)
        mean, lo, hi = mean_ci(result.values("coverage_ratio"))
        rows.append({"student": label, "step": step, "samples": step * per_step,
                     "coverage": round(mean, 4), "coverage_ci_low": round(lo, 4),
                     "coverage_ci_high": round(hi, 4),
                     "held_accuracy": round(acc["accuracy"], 4),
                     "held_switch_accuracy": round(acc["switch_accuracy"], 4),
                     "train_loss": round(last_loss.get("loss", float("nan")), 4),
                     "wall_s": round(time.perf_counter() - t0, 1)})
        log(f"{label} step {step}: coverage {mean:.4f} [{lo:.4f}, {hi:.4f}] held acc "
            f"{acc['accuracy']:.4f} switch acc {acc['switch_accuracy']:.3f} "
            f"({rows[-1]['wall_s']:.0f} s)")
        return step < max(steps)

    def epoch_log(line: str) -> None:
        parts = line.split()
        if "loss" in parts:
            last_loss["loss"] = float(parts[parts.index("loss") + 1])

    train_bc(policy, train, epochs, settings, np.random.default_rng(0), log=epoch_log,
             on_step=checkpoint)
    return rows


def saturation(rows: list[dict]) -> str:
    """Where coverage stops rising: the first checkpoint whose coverage is within the 95 %
    interval of the best one's."""
    best = max(rows, key=lambda r: r["coverage"])
    first = next(r for r in rows if r["coverage"] >= best["coverage_ci_low"])
    rising = rows[-1] is best and rows[-1]["coverage"] > rows[-2]["coverage_ci_high"] \
        if len(rows) > 1 else True
    note = "still rising at the last checkpoint" if rising else "flat"
    return (f"best {best['coverage']:.4f} at step {best['step']}; within its interval from "
            f"step {first['step']} ({note})")


def read_rows(paths: list[Path]) -> tuple[list[dict], list[str]]:
    """The rows of earlier runs' CSVs and the commands their Markdown files name."""
    rows, commands = [], []
    for path in paths:
        lines = path.read_text().splitlines()
        header = lines[0].split(",")
        for line in lines[1:]:
            row = dict(zip(header, line.split(","), strict=True))
            for key in header[1:]:
                row[key] = float(row[key]) if "." in row[key] or "nan" in row[key] \
                    else int(row[key])
            rows.append(row)
        md = path.with_suffix(".md")
        if md.is_file():
            commands += [ln[len("Command: `"):-1] for ln in md.read_text().splitlines()
                         if ln.startswith("Command: `")]
    return rows, commands


def write_outputs(rows: list[dict], out: Path, command: str, monitor: list[int],
                  teacher: str = "epg") -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    lines = [",".join(COLUMNS)] + [",".join(str(r[c]) for c in COLUMNS) for r in rows]
    atomic_write_text(out.with_suffix(".csv"), "\n".join(lines) + "\n")
    students = list(dict.fromkeys(r["student"] for r in rows))
    md = ["# Imitation learning curves (written by `scripts/imitation_curve.py`)", "",
          f"Command: `{command}`", "",
          f"Behaviour cloning of `{teacher}` on its own trajectories, the same fields for "
          "every student "
          f"({TRAIN_FIELDS}-…, held-out {HELD_FIELDS}-{HELD_FIELDS + 1}); coverage of the "
          f"sampling clone acting alone on monitor seeds {monitor[0]}-{monitor[-1]} "
          f"({len(monitor)} seeds, 95 % interval), label and switch accuracy on the held-out "
          "fields. `samples` = labelled UAV-slots the gradient steps have seen.", "",
          "| student | step | samples | coverage [95 % CI] | held acc | switch acc | wall (s) |",
          "|---|---:|---:|---|---:|---:|---:|"]
    for r in rows:
        md.append(f"| {r['student']} | {r['step']} | {r['samples']:,} | {r['coverage']:.4f} "
                  f"[{r['coverage_ci_low']:.4f}, {r['coverage_ci_high']:.4f}] | "
                  f"{r['held_accuracy']:.4f} | {r['held_switch_accuracy']:.3f} | "
                  f"{r['wall_s']:.0f} |")
    md += ["", "Where each curve flattens:", ""]
    md += [f"- `{s}`: {saturation([r for r in rows if r['student'] == s])}" for s in students]
    atomic_write_text(out.with_suffix(".md"), "\n".join(md) + "\n")
    fig, (ax_c, ax_s) = plt.subplots(1, 2, figsize=(11, 4))
    for s in students:
        mine = [r for r in rows if r["student"] == s]
        x = [r["step"] for r in mine]
        ax_c.plot(x, [r["coverage"] for r in mine], marker="o", label=s)
        ax_c.fill_between(x, [r["coverage_ci_low"] for r in mine],
                          [r["coverage_ci_high"] for r in mine], alpha=0.15)
        ax_s.plot(x, [r["held_switch_accuracy"] for r in mine], marker="o", label=s)
    for ax, title in ((ax_c, "closed-loop coverage (sampled)"),
                      (ax_s, "held-out switch accuracy")):
        ax.set_xscale("log")
        ax.set_xlabel("gradient steps")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    ax_c.legend()
    fig.tight_layout()
    atomic_savefig(fig, out.with_suffix(".png"))
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--students", nargs="+", default=["cnn", "lstm", "dual"])
    p.add_argument("--steps", type=int, nargs="+", default=[100, 200, 400, 800, 1600])
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--teacher", default="epg",
                   help="epg, greedy, or a shipped policy's .zip (distillation: its action "
                        "distribution is the target)")
    p.add_argument("--fields", type=int, default=8, help="teacher fields to clone")
    p.add_argument("--monitor-seeds", default="500-507")
    p.add_argument("--out", type=Path, default=Path("results/imitation_curve"))
    p.add_argument("--from-csv", type=Path, nargs="+", default=[], metavar="CSV",
                   help="train nothing: write --out from these earlier runs' CSVs (one "
                        "table and plot of all their curves; same teacher and monitor seeds)")
    args = p.parse_args(argv)
    command = " ".join(["scripts/imitation_curve.py", *(argv if argv is not None
                                                        else sys.argv[1:])])
    if args.from_csv:
        rows, commands = read_rows(args.from_csv)
        write_outputs(rows, args.out, "; ".join([command, *commands]),
                      parse_seeds(args.monitor_seeds), args.teacher)
        print(f"wrote {args.out.with_suffix('.md')}")
        return 0
    try:
        specs = [parse_student(s) for s in args.students]
        monitor = parse_seeds(args.monitor_seeds)
        if min(args.steps) < 1:
            raise ValueError("--steps: expected integers >= 1")
    except ValueError as err:
        p.error(str(err))
    th.set_num_threads(1)
    cfg = student_config(ScenarioConfig.preset(args.preset, n_uavs=12, charge_kj=1.0))
    rows: list[dict] = []
    for label, name, overrides in specs:
        rows += run_student(label, name, overrides, cfg, sorted(set(args.steps)), monitor,
                            args.fields, lambda line: print(line, flush=True), args.teacher)
        # written after every student: a crash keeps the finished curves
        write_outputs(rows, args.out, command, monitor, args.teacher)
    print(f"wrote {args.out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Expert iteration from the rollout planner into a shipped student; or the iteration table.

Run mode writes a run folder that ``scripts/ship_policy.py`` ships: ``config.yml``,
``warm_start.yml`` (every iteration's row), ``summary.yml``, ``iterations.csv``, ``model.zip``
(the best monitored student) and ``latest.zip`` (after each iteration)::

    uavsb3 exit --base policies/mlp_dagger-paper-uniform-U12-k1.zip \\
        --preset paper-uniform --out runs/exit/mlp-uniform --set iterations=4

Table mode renders the iterations of run folders into ``<table>.{csv,md,png}``::

    uavsb3 exit --table results/expert_iteration runs/exit/mlp-uniform ...

``--keep-rows`` keeps the table's rows of runs whose folders are gone (``runs/`` is not
committed) and adds or replaces those of the folders given.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import torch as th
import yaml

from uavsb3.core.io import atomic_savefig, atomic_write_csv, atomic_write_text
from uavsb3.evaluation import parse_seeds
from uavsb3.training.exit_run import run_expert_iteration, seed_text
from uavsb3.training.expert_iteration import ExpertIterationSettings
from uavsb3.training.imitation import monitor_sizes
from uavsb3.training.run import parse_set

COLUMNS = ["run", "preset", "monitored_at", "student", "update", "iteration", "start",
           "student_coverage", "expert_coverage", "epg_coverage", "student_vs_epg",
           "expert_vs_epg", "kept", "battery_value", "samples", "labels_per_s",
           "rollout_share", "label_s", "iteration_s", "accuracy"]


def run(args: argparse.Namespace, argv: list[str]) -> Path:
    """The run folder of ``--base`` improved by expert iteration
    (:func:`uavsb3.training.exit_run.run_expert_iteration`)."""
    return run_expert_iteration(
        args.base, args.out, preset=args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj,
        settings=ExpertIterationSettings(**parse_set(args.set)),
        monitor_seeds=parse_seeds(args.monitor_seeds), expert_base=args.expert_base, argv=argv)


def _earlier_rows(prefix: Path) -> list[dict]:
    """The rows of an existing ``TABLE.csv`` (strings; ``iteration`` an int), for
    ``--keep-rows``: run folders live in the ignored ``runs/`` and do not outlive a checkout,
    while the table's rows, written by this script from them, do."""
    path = prefix.with_suffix(".csv")
    if not path.is_file():
        return []
    with path.open() as f:
        rows = list(csv.DictReader(f))
    missing = sorted(set(COLUMNS) - set(rows[0])) if rows else []
    if missing:
        raise ValueError(f"--keep-rows: {path} lacks the columns {missing}; it was not "
                         "written by this script's table mode")
    return [{**r, "iteration": int(r["iteration"])} for r in rows]


def _merge_rows(earlier: list[dict], fresh: list[dict]) -> list[dict]:
    """``earlier``'s runs in their order, each replaced by its ``fresh`` rows where the run
    was rendered again; then the fresh runs that are new."""
    by_run: dict[str, list[dict]] = {}
    for r in fresh:
        by_run.setdefault(r["run"], []).append(r)
    merged, done = [], set()
    for name in dict.fromkeys(r["run"] for r in earlier):
        merged += by_run.get(name) or [r for r in earlier if r["run"] == name]
        done.add(name)
    return merged + [r for r in fresh if r["run"] not in done]


def table(prefix: Path, runs: list[Path], keep_rows: bool = False) -> None:
    out_rows = []
    skipped = [f for f in runs if not (f / "iterations.csv").is_file()]
    if skipped:  # e.g. a distillation run or a log file beside the runs of a glob
        print("expert_iteration.py --table: no iterations.csv, left out: "
              + " ".join(map(str, skipped)), file=sys.stderr)
    for folder in (f for f in runs if f not in skipped):
        record = yaml.safe_load((folder / "config.yml").read_text())
        with (folder / "iterations.csv").open() as f:
            rows = list(csv.DictReader(f))
        settings = record.get("expert_iteration") or {}
        ratchet = settings.get("ratchet", True)
        update = settings.get("update", "imitation")
        if update == "advantage" and settings.get("kl_coef"):
            update = f"advantage, KL {settings['kl_coef']:g}"
        if settings.get("greedy_rollouts"):
            update += "; expert's rollouts argmax"
        elif int(settings.get("n_rollouts") or 1) > 1:
            update += f"; expert's score a mean of {settings['n_rollouts']} rollouts"
        if settings.get("mode") == "sequential":
            update += "; expert sequential"
        if settings.get("hint"):
            update += f"; hint {settings['hint']}"
        for r in rows:
            if r.get("start") in (None, "") and int(r["iteration"]) > 0:
                # Runs before the column: what the ratchet did (the best student so far).
                earlier = [q for q in rows if int(q["iteration"]) < int(r["iteration"])]
                r["start"] = (max(earlier, key=lambda q: float(q["student"]))["iteration"]
                              if ratchet else int(r["iteration"]) - 1)
        for r in rows:
            def num(key: str, digits: int = 4, r: dict = r) -> float | str:
                return round(float(r[key]), digits) if r.get(key) not in (None, "") else ""
            epg = float(r["epg"])
            out_rows.append({
                "run": folder.name, "preset": record["preset"],
                "monitored_at": _monitored_at(record, settings),
                "student": record["student"], "update": update,
                "iteration": int(r["iteration"]),
                "start": r.get("start", ""),
                "student_coverage": num("student"), "expert_coverage": num("expert"),
                "epg_coverage": round(epg, 4),
                "student_vs_epg": round(float(r["student"]) / epg, 3),
                "expert_vs_epg": (round(float(r["expert"]) / epg, 3)
                                  if r.get("expert") not in (None, "") else ""),
                "kept": r.get("kept", ""), "battery_value": num("battery_value", 2),
                "samples": r.get("samples", ""), "labels_per_s": num("labels_per_s", 0),
                "rollout_share": num("rollout_share"), "label_s": num("label_s", 0),
                "iteration_s": num("iteration_s", 0), "accuracy": num("accuracy")})
    if keep_rows:
        out_rows = _merge_rows(_earlier_rows(prefix), out_rows)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_csv(prefix.with_suffix(".csv"), out_rows, COLUMNS)
    md = ["# Expert iteration: the rollout planner over the current student, into the student",
          "", "Written by `scripts/expert_iteration.py --table` from the run folders' "
          "`iterations.csv`. Closed-loop coverage on the monitor seeds (500-507 unless "
          "`monitored at` names others; never the card seeds 9000-9039): the student "
          "(decentralised, sampled), its expert (the rollout planner over it: complete "
          "information) and EPG (complete information). "
          "Iteration 0 is the starting student; `from`: the student an iteration started from "
          "(the best one so far: the ratchet); `kept`: the student the run ends with; `by "
          "rollout`: share of the labels a rollout decided (the UAV was uncertain); `update`: "
          "imitation (cross-entropy to the expert's targets) or advantage (A2C's actor update "
          "on the rollout advantages, with its KL trust region's weight), and how the expert "
          "scored its candidates where not by one sampled rollout each.", "",
          "`monitored at`: the swarm sizes and k of the monitor fields (a mixed-U run: the "
          "mean over its smallest, middle and largest training size), and their seeds where "
          "they are not 500-507.", "",
          "| run | monitored at | update | iteration | from | student | expert | EPG | "
          "student / EPG | expert / EPG | kept | samples | labels / s | by rollout | label s | "
          "iteration s |",
          "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|"]
    for r in out_rows:
        md.append(f"| {r['run']} | {r['monitored_at']} | {r['update']} | {r['iteration']} | "
                  f"{r['start']} | "
                  f"{r['student_coverage']} | {r['expert_coverage']} | {r['epg_coverage']} | "
                  f"{r['student_vs_epg']} | "
                  f"{r['expert_vs_epg']} | {r['kept']} | {r['samples']} | {r['labels_per_s']} | "
                  f"{r['rollout_share']} | {r['label_s']} | {r['iteration_s']} |")
    atomic_write_text(prefix.with_suffix(".md"), "\n".join(md) + "\n")
    plot(prefix.with_suffix(".png"), out_rows)


#: The monitor seeds of the table's runs unless a row names others.
DEFAULT_MONITOR = list(range(500, 508))


def _monitored_at(record: dict, settings: dict) -> str:
    """``U = 12, k = 1`` or, for a mixed-U run, ``U = 4 / 24 / 40, k = 1``; then ``; seeds
    500-515`` where the run was monitored on other seeds than :data:`DEFAULT_MONITOR`."""
    scenario = record.get("scenario") or {}
    sizes = settings.get("n_uavs") or []
    at = (" / ".join(map(str, monitor_sizes(tuple(sizes)))) if sizes
          else str(scenario.get("n_uavs", "?")))
    k = scenario.get("charge_kj")
    text = f"U = {at}, k = {k:g}" if isinstance(k, (int, float)) else f"U = {at}"
    seeds = [int(x) for x in record.get("monitor_seeds") or DEFAULT_MONITOR]
    return text if seeds == DEFAULT_MONITOR else f"{text}; seeds {seed_text(seeds)}"


def plot(path: Path, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["run"] for r in rows))
    ncols = min(3, len(names))
    nrows = -(-len(names) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5 * ncols, 3.6 * nrows), squeeze=False)
    for ax in axes.flat[len(names):]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, names):
        mine = [r for r in rows if r["run"] == name]
        it = [r["iteration"] for r in mine]
        ax.plot(it, [float(r["student_coverage"]) for r in mine], "o-",
                label="student (decentralised)")
        ax.plot(it, [float(r["expert_coverage"]) if r["expert_coverage"] != "" else float("nan")
                     for r in mine], "s--", label="its rollout expert")
        ax.axhline(float(mine[0]["epg_coverage"]), color="k", lw=1, label="EPG")
        ax.set_title(f"{name} ({mine[0]['update']}; {mine[0]['monitored_at']})", fontsize=9)
        ax.set_xlabel("iteration")
        ax.set_ylabel("coverage ratio, monitor seeds")
        ax.set_xticks(it)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--base", type=Path, help="the shipped student's .zip to start from")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--monitor-seeds", default=seed_text(DEFAULT_MONITOR))
    p.add_argument("--expert-base", type=Path, default=None,
                   help="a shipped policy's .zip the expert plans over, fixed (default: the "
                        "current student, i.e. expert iteration proper)")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="ExpertIterationSettings fields, e.g. iterations=4 teacher_fields=6")
    p.add_argument("--out", type=Path, help="the run folder")
    p.add_argument("--table", type=Path, default=None,
                   help="render the iteration table of the RUNS into TABLE.{csv,md,png}")
    p.add_argument("--keep-rows", action="store_true",
                   help="with --table: keep TABLE.csv's rows of the runs not given (their "
                        "folders may be gone), replacing those of the runs given")
    p.add_argument("runs", nargs="*", type=Path)
    args = p.parse_args(argv)
    th.set_num_threads(1)
    try:
        if args.table is not None:
            table(args.table, args.runs, keep_rows=args.keep_rows)
            return 0
        if args.base is None or args.out is None:
            p.error("--base and --out are required (or --table)")
        folder = run(args, sys.argv if argv is None else ["scripts/expert_iteration.py", *argv])
    except (ValueError, TypeError, OSError) as err:
        print(f"expert_iteration.py: error: {err}", file=sys.stderr)
        return 2
    print(f"run folder: {folder}")
    return 0

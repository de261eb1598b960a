"""A run folder's student, measured as a card would be, paired with EPG and with a shipped
policy on the same fields.

``scripts/expert_iteration.py`` writes ``latest.zip`` after every iteration but a card only
when the run ends. This measures a student of a run that was stopped (or is still going)
the way ``ship_policy.py`` would: a card is built for it in a temporary folder from the run's
``config.yml`` and it is loaded through ``load_policy`` (decentralised, sampled, masked),
then evaluated beside EPG (complete information) and ``--other`` on ``--seeds``.

Run: ``python research/probes/paired_run.py --run runs/exit/dual-uniform-adv-hint-kl1
--other policies/dual_exit-paper-uniform-U12-k1.zip --seeds 9000-9039 --out
research/results/2026-12-18/paired_hint_kl1_it3_uniform.yml``; ``--n-uavs 40`` measures a
mixed-U run's student at U = 40.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from uavsb3 import evaluate, load_policy
from uavsb3.algorithms.registry import algo_class
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation.runner import mean_ci, paired_difference, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import card_for, write_card
from uavsb3.training.ship import eval_config


def run_student(run: Path, model_file: str, folder: Path, n_uavs: int | None = None):
    """``run/model_file`` with a card in ``folder``, and the scenario it is measured in (at
    ``n_uavs`` UAVs if given: a mixed-U student is measured at each size it trained at)."""
    record = yaml.safe_load((run / "config.yml").read_text())
    config = eval_config(record["scenario"])
    if n_uavs is not None:
        config = config.replace(n_uavs=n_uavs)
    model = algo_class(record["algo"]).load(run / model_file, device="cpu")
    (folder / "student.zip").write_bytes((run / model_file).read_bytes())
    write_card(folder / "student.json", card_for(
        model, config, preset=record.get("preset"), command=" ".join(map(str, record["command"])),
        deterministic=False, wall_time_s=0.0, warm_start=f"{run}/{model_file}",
        algo=record["algo"]))
    return load_policy(folder / "student.zip", config), config


def summary(values: np.ndarray) -> dict:
    mean, lo, hi = mean_ci(values)
    return {"mean": round(float(mean), 4), "ci95": [round(float(lo), 4), round(float(hi), 4)]}


def paired(a: np.ndarray, b: np.ndarray) -> dict:
    d = paired_difference(a, b)
    return {"mean": round(float(d["mean"]), 4),
            "ci95": [round(float(d["ci_lo"]), 4), round(float(d["ci_hi"]), 4)],
            "wilcoxon_p": round(float(d["wilcoxon_p"]), 4), "fields_above": int(d["above"])}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", type=Path, required=True)
    p.add_argument("--model-file", default="latest.zip")
    p.add_argument("--other", required=True, help="a shipped policy's .zip")
    p.add_argument("--seeds", default="9000-9039")
    p.add_argument("--n-uavs", type=int, default=None,
                   help="the swarm size to measure at (default: the run's scenario's)")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    seeds = parse_seeds(args.seeds)
    start = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        student, config = run_student(args.run, args.model_file, Path(tmp), args.n_uavs)
        def cov(scheduler) -> np.ndarray:
            return np.asarray(evaluate(scheduler, config, seeds).values("coverage_ratio"))
        a = cov(student)
        b = cov(load_policy(args.other, config))
    e = cov(make_scheduler("epg"))
    atomic_write_yaml(args.out, {
        "run": str(args.run), "model_file": args.model_file, "other": args.other,
        "seeds": args.seeds, "n_uavs": config.n_uavs, "student": summary(a),
        "other_coverage": summary(b),
        "epg": summary(e), "student_vs_epg": round(float(a.mean() / e.mean()), 3),
        "other_vs_epg": round(float(b.mean() / e.mean()), 3),
        "student_minus_epg": paired(a, e), "student_minus_other": paired(a, b),
        "other_minus_epg": paired(b, e), "wall_s": round(time.time() - start, 1)})


if __name__ == "__main__":
    main()

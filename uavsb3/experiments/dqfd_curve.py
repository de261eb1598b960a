"""Learning curves of DRQN from demonstrations (DQfD) from run folders' ``warm_start.yml``.

``scripts/train.py --algo drqn --warm-start epg`` (:mod:`uavsb3.training.dqfd`) measures the
greedy Q policy on its monitor seeds during pre-training (every ``eval_every`` gradient steps)
and, with ``finetune_eval_freq``, during the RL that follows; this script plots coverage and
residual energy against gradient steps (pre-training then RL; the UAV-steps of RL are in the
CSV), with always-SERVE, EPG and greedy on the same seeds as flat lines, and writes
``OUT.png``, ``OUT.csv`` and ``OUT.md``. A run with DAgger rounds (``dagger_rounds``, recipe
``dqfd_dagger``) marks where each round's pre-training starts (a thin dashed line) and lists
each round's fields and the DRQN's agreement with EPG's labels on its own states. Example::

    uavsb3 curve dqfd --run runs/dqfd-paper-uniform-U12-k1 "uniform k=1" \\
        --out results/drqn_dqfd_curve.png

``python scripts/dqfd_curve.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from uavsb3.core.io import atomic_savefig, atomic_write_csv, atomic_write_text

__all__ = ["main"]


def read_run(run: Path) -> dict:
    """The DQfD record of a run folder (its ``warm_start.yml``)."""
    path = run / "warm_start.yml"
    if not path.is_file():
        raise ValueError(f"--run {run}: no warm_start.yml (train with --warm-start epg)")
    record = yaml.safe_load(path.read_text())
    if not isinstance(record, dict) or record.get("method") != "dqfd" or not record.get("curve"):
        raise ValueError(f"--run {run}: warm_start.yml holds no DQfD curve")
    return record


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", nargs=2, action="append", metavar=("RUN_DIR", "LABEL"),
                   required=True)
    p.add_argument("--out", type=Path, required=True, help="PNG path (.csv, .md beside it)")
    args = p.parse_args(argv)
    try:
        records = [(label, Path(run), read_run(Path(run))) for run, label in args.run]
    except ValueError as err:
        print(f"dqfd_curve.py: error: {err}", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_e) = plt.subplots(1, 2, figsize=(11, 4))
    rows = []
    lines = ["# DRQN from demonstrations (DQfD; each run's command names its teacher): "
             "learning curves (written by `scripts/dqfd_curve.py`)", "",
             "```", "python scripts/dqfd_curve.py " + " ".join(
                 f'--run {run} "{label}"' for run, label in args.run) + f" --out {args.out}",
             "```", "",
             "Greedy Q policy (argmax over the valid actions) measured on the monitor seeds "
             "during pre-training on the demonstrations alone (phase `pretrain`, 0 UAV-steps "
             "of its own) and during the RL that follows (phase `learn`). Gradient steps "
             "count both phases.", ""]
    for label, run, rec in records:
        curve = rec["curve"]
        xs = [pt["gradient_steps"] for pt in curve]
        line, = ax.plot(xs, [pt["coverage_ratio"] for pt in curve], marker="o", ms=3,
                        label=label)
        ax_e.plot(xs, [pt["residual_energy_ratio"] for pt in curve], marker="o", ms=3,
                  color=line.get_color(), label=label)
        pre = [pt["gradient_steps"] for pt in curve if pt.get("phase", "pretrain") == "pretrain"]
        if pre:
            ax.axvline(max(pre), color=line.get_color(), alpha=0.3, linewidth=0.8)
        dagger = rec.get("dagger") or {}
        for rnd in dagger.get("rounds") or []:
            ax.axvline(rnd["gradient_steps"][0], color=line.get_color(), alpha=0.3,
                       linewidth=0.6, linestyle="--")
        base = rec["baselines"]
        for (name, style) in (("serve", ":"), ("epg", "--"), ("greedy", "-.")):
            ax.axhline(base[name]["coverage_ratio"], linestyle=style, color=line.get_color(),
                       alpha=0.5, linewidth=0.8)
        ax.axhline(1.25 * base["serve"]["coverage_ratio"], color="red", alpha=0.4,
                   linewidth=0.8, linestyle=":")
        for pt in curve:
            rows.append({"run": label, "phase": pt.get("phase", "pretrain"),
                         "round": pt.get("round", 0), "gradient_steps": pt["gradient_steps"],
                         "uav_steps": pt["uav_steps"],
                         "coverage_ratio": pt["coverage_ratio"],
                         "residual_energy_ratio": pt["residual_energy_ratio"]})
        command = " ".join(str(c) for c in yaml.safe_load(
            (run / "config.yml").read_text())["command"])
        best = max(curve, key=lambda pt: pt["coverage_ratio"])
        dagger_n = sum(a["all"]["labels"] for rnd in (dagger.get("rounds") or [])
                       for a in rnd["agreement"].values())
        transitions = (f"{rec['demo_transitions']} transitions" if not dagger_n else
                       f"{rec['demo_transitions'] - dagger_n} transitions; "
                       f"{rec['demo_transitions']} with the DAgger rounds'")
        lines += [f"## {label}", "", f"`{command}`", "",
                  f"Demonstrations: {rec['teacher']} on fields {rec['demo_fields']} "
                  f"({transitions}; the teacher's coverage there "
                  f"{rec['teacher_on_demo_fields']['coverage_ratio']}). Monitor seeds "
                  f"{rec['monitor_seeds']}: always-SERVE {base['serve']['coverage_ratio']} "
                  f"(residual energy {base['serve']['residual_energy_ratio']}), EPG "
                  f"{base['epg']['coverage_ratio']}, greedy {base['greedy']['coverage_ratio']}. "
                  f"Pre-training kept the weights of gradient step {rec['kept_gradient_steps']}"
                  f"; best point: {best['coverage_ratio']} at {best['gradient_steps']} "
                  f"gradient steps ({best.get('phase', 'pretrain')}) = "
                  f"{best['coverage_ratio'] / base['serve']['coverage_ratio']:.2f} x "
                  f"always-SERVE.", ""]
        if dagger:
            lines += [f"DAgger: {dagger.get('description', '')}.", "",
                      "| round | fields | from step | DRQN's coverage there (before training "
                      "on them) | EPG's labels on the DRQN's states, share the DRQN's greedy "
                      "action matches: all / SERVE / CHARGE / FLY / FLY to a station |",
                      "|---:|---|---:|---:|---|"]
            def agree(a: dict) -> str:
                return " / ".join(
                    f"{a[k]['agree'] if a.get(k, {}).get('agree') is not None else '-'} of "
                    f"{a.get(k, {}).get('labels', 0)}"
                    for k in ("all", "serve", "charge", "fly", "fly_to_station"))
            for rnd in dagger.get("rounds") or []:
                lines.append(f"| {rnd['round']} | {rnd['fields']} | "
                             f"{rnd['start_gradient_steps']} | "
                             f"{rnd['executed_on_fields']['coverage_ratio']:.4f} | "
                             f"{agree(rnd['agreement'].get('learner_executed', {}))} |")
            final = dagger.get("kept_on_new_fields") or {}
            if final:
                lines.append(f"| kept | {final['fields']} (not trained on) | "
                             f"{rec['kept_gradient_steps']} | "
                             f"{final['executed_on_fields']['coverage_ratio']:.4f} | "
                             f"{agree(final['agreement'])} |")
            lines.append("")
        lines += ["| phase | round | gradient steps | UAV-steps | coverage | residual energy |",
                  "|---|---:|---:|---:|---:|---:|"]
        lines += [f"| {pt.get('phase', 'pretrain')} | {pt.get('round', 0)} | "
                  f"{pt['gradient_steps']} | {pt['uav_steps']:,} | {pt['coverage_ratio']:.4f} | "
                  f"{pt['residual_energy_ratio']:.3f} |" for pt in curve]
        lines.append("")
    ax.set_xlabel("gradient steps (pre-training, then RL)")
    ax.set_ylabel("coverage ratio (monitor seeds)")
    ax.set_title("greedy Q policy; dotted: always-SERVE (red: 1.25 x, the bar), dashed: EPG, "
                 "dash-dot: greedy",
                 fontsize=8)
    ax_e.set_xlabel("gradient steps")
    ax_e.set_ylabel("residual energy ratio")
    for a in (ax, ax_e):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_savefig(fig, args.out, dpi=120)
    atomic_write_csv(args.out.with_suffix(".csv"), rows)
    atomic_write_text(args.out.with_suffix(".md"), "\n".join(lines))
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

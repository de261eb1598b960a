"""EPG's play rule against its coverage, and what its clones keep of it.

Complete-information rows: EPG in the env's turn order (the baseline of every figure), in
raster order (``epg-raster``), all at once (``epg-simultaneous``), all at once with a
revision coin (``epg-async``, ``--revise-probs``) and with a heavier lookahead weight
(``epg-lookahead``). Each is paired per seed with turn-order EPG.
Decentralised rows (``--clones TEACHER=CARD ...``): a shipped clone of that teacher, with its
coverage as a share of its teacher's on the same seeds. Written to ``<out>.csv`` and
``<out>.md``.

Tuning (seeds 520-535, no clones): ``--revise-probs 0.7 0.8 0.85 0.9 0.95 0.99 --gammas 0.9
1.5 3 10 20 50``. Run (about 6 minutes on one core)::

    python research/probes/epg_variants.py --seeds 9000-9039 \\
        --clones epg=policies/mlp_dagger-paper-uniform-U12-k1.zip ... \\
        --out research/results/2026-12-18/epg_variants
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

from uavsb3 import evaluate, load_policy
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text
from uavsb3.evaluation import mean_ci, paired_difference, parse_seeds
from uavsb3.schedulers import ASYNC_REVISE_PROB, make_scheduler
from uavsb3.schedulers.card import card_preset_config, read_card

PRESETS = ("paper-uniform", "paper-clustered")
FIELDS = ("preset", "method", "decentralised", "coverage", "ci_lo", "ci_hi", "x_epg",
          "diff_vs_epg", "diff_lo", "diff_hi", "p", "above", "teacher", "x_teacher")


def _teacher(name: str):
    """A variant by name; ``NAME@X`` sets its parameter (revise_prob or gamma) to X."""
    base, _, value = name.partition("@")
    if not value:
        return make_scheduler(base)
    key = "revise_prob" if base == "epg-async" else "gamma"
    return make_scheduler(base, **{key: float(value)})


def _row(preset, method, values, epg, decentralised, teacher="", teacher_values=None):
    mean, lo, hi = mean_ci(values)
    d = paired_difference(values, epg)
    row = {"preset": preset, "method": method, "decentralised": decentralised,
           "coverage": mean, "ci_lo": lo, "ci_hi": hi, "x_epg": mean / epg.mean(),
           "diff_vs_epg": d["mean"], "diff_lo": d["ci_lo"], "diff_hi": d["ci_hi"],
           "p": d["wilcoxon_p"], "above": f"{d['above']}/{d['n']}", "teacher": teacher,
           "x_teacher": "" if teacher_values is None else mean / teacher_values.mean()}
    # p keeps two significant digits (a tiny p rounded to 4 places would read 0).
    return {k: (float(f"{v:.2g}") if k == "p" else round(v, 4) if isinstance(v, float) else v)
            for k, v in row.items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="9000-9039")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--revise-probs", type=float, nargs="*", default=[0.85],
                   help="epg-async rows at these revision probabilities")
    p.add_argument("--gammas", type=float, nargs="*", default=[],
                   help="also epg-lookahead rows at these lookahead weights (tuning)")
    p.add_argument("--clones", nargs="*", default=[], metavar="TEACHER=CARD",
                   help="a shipped clone and the teacher it was cloned from (epg, "
                        "epg-raster, epg-async, epg-async@P)")
    p.add_argument("--out", type=Path, required=True, help="file stem of the .csv and .md")
    args = p.parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else list(argv)
    seeds = parse_seeds(args.seeds)
    # The bare name is the shipped default probability: evaluated once, as the async row.
    clones = [(f"epg-async@{ASYNC_REVISE_PROB:g}" if t == "epg-async" else t, c)
              for t, c in (x.split("=", 1) for x in args.clones)]
    rows = []
    for preset in PRESETS:
        cfg = ScenarioConfig.preset(preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
        names = ["epg", "epg-raster", "epg-simultaneous",
                 *(f"epg-async@{q:g}" for q in args.revise_probs), "epg-lookahead",
                 *(f"epg-lookahead@{g:g}" for g in args.gammas)]
        names += sorted({t for t, _ in clones} - set(names))
        cov = {n: evaluate(_teacher(n), cfg, seeds).values("coverage_ratio") for n in names}
        rows += [_row(preset, n, cov[n], cov["epg"], False) for n in names]
        for teacher, card_path in clones:
            card = read_card(Path(card_path))
            if card["scenario"]["preset"] != preset:
                continue
            ccfg = card_preset_config(card)
            v = evaluate(load_policy(card_path, ccfg), ccfg, seeds).values("coverage_ratio")
            rows.append(_row(preset, Path(card_path).stem, v, cov["epg"], True, teacher,
                             cov[teacher]))
        print(*(f"{r['preset']} {r['method']}: {r['coverage']}" for r in rows), sep="\n")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=FIELDS)
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(args.out.with_suffix(".csv"), buf.getvalue())
    atomic_write_text(args.out.with_suffix(".md"), _markdown(rows, args))
    return 0


def _markdown(rows, args) -> str:
    head = ("| preset | method | decentralised | coverage [95 % CI] | × EPG | − EPG [95 % CI] "
            "| p | seeds above EPG | teacher | × teacher |\n|---|---|---|---|---:|---|---:|"
            "---:|---|---:|\n")
    body = "".join(
        f"| {r['preset']} | `{r['method']}` | {'yes' if r['decentralised'] else 'no'} | "
        f"{r['coverage']} [{r['ci_lo']}, {r['ci_hi']}] | {r['x_epg']} | "
        f"{r['diff_vs_epg']:+} [{r['diff_lo']}, {r['diff_hi']}] | {r['p']:.2g} | "
        f"{r['above']} | {r['teacher']} | {r['x_teacher']} |\n" for r in rows)
    command = " ".join(["python research/probes/epg_variants.py", *args.argv])
    return (f"# EPG's play rule and its clones\n\nWritten by `{command}` (U = {args.n_uavs}, "
            f"k = {args.charge_kj:g}). Coverage ratio; `NAME@X` sets the variant's parameter "
            "to X. `− EPG` is paired per seed with "
            "turn-order EPG (95 % t-interval, Wilcoxon p). Complete-information rows read "
            "the simulator; decentralised rows are shipped clones acting on their own "
            "observation, with their coverage as a share of their teacher's.\n\n"
            + head + body)


if __name__ == "__main__":
    raise SystemExit(main())

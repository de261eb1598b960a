"""The rollout teacher's labels per second, the reference engine and the fast one side by side.

The teacher of expert iteration at the settings of the uniform U = 12, k = 1 card: the
:class:`~uavsb3.schedulers.rollout.RolloutScheduler` over the MLP clone
``policies/mlp_dagger-paper-uniform-U12-k1.zip`` (loaded as ``expert_iteration``'s
``expert_base``, sampled), H 20, top 4 below 0.97, EPG's action as a hint, its terminal value
per kJ measured on the clone (``battery_value_of`` on seeds 700-701, as ``make_expert`` does).

*Labels* (one label = one UAV-slot the teacher decides, what ``labels_per_s`` counts in
expert iteration): the fields are stepped by the sampled clone to each of ``--starts``, and from
there every planner labels ``--slots`` slots, executing its own choice (expert iteration's
teacher fields). The planners take turns slot by slot on copies of the same fields, so a load
that comes and goes falls on all of them alike; wall and CPU seconds are summed over their
``act`` calls, and their labels are compared slot by slot (the same labels keep the copies on
the same trajectory). The planners:

- ``today``: ``engine="reference"`` with the process's torch threads (the planner before
  2026-12-24);
- ``reference 1 thread``: the same computation on one torch thread (today's planner as expert
  iteration runs it: the comparison of the engines);
- ``fast, process threads``: the fast engine with the process's torch threads;
- ``fast`` (the new default): the fast engine on one torch thread.

*Coverage*: episodes (``--coverage-horizon`` slots, the scenario's 1000 by default) of
``today``'s computation (on one thread, which gives its labels: tested) and of the fast engine
on ``--coverage-fields``, executing their own choices and taking turns slot by slot as above,
the paired difference of their coverage with its 95 % t-interval. *Profile*: cProfile (CPU
time) of ``reference 1 thread`` and ``fast`` over ``--profile-slots`` slots from
``--profile-start``. Both engines step the same simulator (:mod:`uavsb3.core.sim`), so a
change that speeds the simulator up speeds both up.
Writes ``--out``.md and .csv (with the command, the machine and its load).

    python scripts/bench_rollout.py --out results/bench_rollout
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import platform
import pstats
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_csv, atomic_write_text
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.runner import paired_difference, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import read_card, with_card_observation
from uavsb3.schedulers.policy import PolicyScheduler, copy_policy
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of
from uavsb3.training.expert_iteration import ExpertIterationSettings
from uavsb3.training.imitation import student_config

__all__ = ["PLANNERS", "main", "planner_settings"]

#: The planners measured: name -> (engine, torch_threads; None: the process's threads).
PLANNERS: dict[str, tuple[str, int | None]] = {
    "today": ("reference", None),
    "reference 1 thread": ("reference", 1),
    "fast, process threads": ("fast", None),
    "fast": ("fast", 1),
}
BASE = "policies/mlp_dagger-paper-uniform-U12-k1.zip"


def planner_settings() -> dict[str, Any]:
    """The teacher's settings of the uniform U = 12, k = 1 card (``ExpertIterationSettings``'
    defaults with ``hint=epg``), as :class:`RolloutScheduler` keywords."""
    s = ExpertIterationSettings(hint="epg")
    return {"horizon": s.horizon, "top_k": s.top_k, "p_sure": s.p_sure, "p_min": s.p_min,
            "mode": s.mode, "sharpen": s.sharpen, "n_rollouts": s.n_rollouts,
            "greedy_rollouts": s.greedy_rollouts, "max_improved": s.max_improved}


def load_teacher_base(path: str | Path, n_uavs: int = 12, charge_kj: float = 1.0,
                      ) -> tuple[Any, ScenarioConfig]:
    """The base policy at ``path`` (as ``expert_iteration`` loads ``expert_base``) and the
    paper-uniform scenario observed as its card says."""
    card = read_card(path)
    config = with_card_observation(card, student_config(ScenarioConfig.preset(
        "paper-uniform", n_uavs=n_uavs, charge_kj=charge_kj)))
    return algo_class(card["algo"]).load(str(path), device="cpu").policy, config


def make_planner(policy: Any, battery_value: float, engine: str,
                 torch_threads: int | None) -> RolloutScheduler:
    """The teacher over a frozen copy of ``policy`` (as ``make_expert`` builds it)."""

    base = PolicyScheduler(copy_policy(policy), deterministic=False)
    return RolloutScheduler(base, battery_value=battery_value, hint=make_scheduler("epg"),
                            engine=engine, torch_threads=torch_threads, **planner_settings())


def _advance(policy: Any, config: ScenarioConfig, fields: list[int], start: int) -> UAVSim:
    """The fields after ``start`` slots of the sampled base policy."""
    sim = UAVSim(config, len(fields))
    sim.reset(seeds=fields)
    base = PolicyScheduler(policy, deterministic=False, seed=start)
    base.reset(len(fields), seeds=fields, config=config)
    for _ in range(start):
        sim.step(base.act(sim.observe(), sim))
    return sim


@contextmanager
def one_thread() -> Iterator[None]:
    """Torch on one thread for the untimed work (reaching the starts, the terminal value):
    with several, a loaded machine makes it many times slower (the ``today`` row)."""
    before = th.get_num_threads()
    th.set_num_threads(1)
    try:
        yield
    finally:
        th.set_num_threads(before)


def _same(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> bool:
    return all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a, b))


def time_labels(planners: dict[str, RolloutScheduler], policy: Any, config: ScenarioConfig,
                fields: list[int], starts: list[int], slots: int) -> dict[str, dict[str, Any]]:
    """Every planner's labelling from each start, slot by slot in turn (module docstring)."""
    out = {name: {"wall_s": 0.0, "cpu_s": 0.0, "labels": 0, "slots": 0, "same_slots": 0,
                  "copy_slots": 0, "policy_rows": 0, "sim_slots": 0} for name in planners}
    names = list(planners)
    for start in starts:
        with one_thread():
            sim0 = _advance(policy, config, fields, start)
        sims = {name: sim0.select(range(len(fields))) for name in names}
        for name in names:
            planners[name].reset(len(fields), seeds=fields, config=config)
        for slot in range(slots):
            labels = {}
            turn = slot % len(names)  # who goes first rotates
            for name in names[turn:] + names[:turn]:
                ro, sim = planners[name], sims[name]
                obs = sim.observe()
                w, c = time.perf_counter(), time.process_time()
                actions = ro.act(obs, sim)
                out[name]["wall_s"] += time.perf_counter() - w
                out[name]["cpu_s"] += time.process_time() - c
                labels[name] = (actions, ro.last_logits, ro.last_advantages)
                sim.step(actions)
            for name in names:
                out[name]["slots"] += 1
                out[name]["labels"] += actions.size
                out[name]["same_slots"] += _same(labels[name], labels[names[0]])
        for name in names:
            st = planners[name].stats
            for key in ("copy_slots", "policy_rows", "sim_slots"):
                out[name][key] += getattr(st, key)
            # The coverage so far of each field (an episode's, after a whole one from 0).
            out[name]["coverage"] = [sims[name].episode_metrics(e)["coverage_ratio"]
                                     for e in range(len(fields))]
    for row in out.values():
        row["labels_per_s"] = row["labels"] / max(row["wall_s"], 1e-9)
        row["labels_per_cpu_s"] = row["labels"] / max(row["cpu_s"], 1e-9)
    return out


def profile(planner: RolloutScheduler, sim: UAVSim, fields: list[int], config: ScenarioConfig,
            slots: int, top: int) -> list[dict[str, Any]]:
    """The ``top`` functions by own CPU time (the process's: a load that comes and goes adds
    wall time, not CPU time) over ``slots`` slots of ``planner`` on ``sim``."""
    planner.reset(len(fields), seeds=fields, config=config)
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    for _ in range(slots):
        sim.step(planner.act(sim.observe(), sim))
    prof.disable()
    stats = pstats.Stats(prof, stream=io.StringIO())
    total = max(sum(v[2] for v in stats.stats.values()), 1e-9)
    rows = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])
    # torch's own operations (its built-in methods, where the forward passes spend).
    in_torch = sum(v[2] for (_, line, fn), v in rows if not line and "torch" in fn) / total
    return [{"function": f"{Path(file).name}:{line}({fn})" if line else fn,
             "calls": v[1], "own_s": v[2], "share": v[2] / total, "cumulative_s": v[3],
             "torch_share": in_torch, "total_s": total}
            for (file, line, fn), v in rows[:top]]


def _fmt_profile(rows: list[dict[str, Any]]) -> list[str]:
    lines = ["| function | calls | own s | share of the profile | cumulative s |",
             "|---|---:|---:|---:|---:|"]
    lines += [f"| `{r['function']}` | {r['calls']} | {r['own_s']:.3f} | {r['share']:.1%} | "
              f"{r['cumulative_s']:.3f} |" for r in rows]
    return lines


def markdown(args: argparse.Namespace, argv: list[str], battery_value: float,
             labels: dict[str, dict[str, Any]], cov: dict[str, Any] | None,
             prof: dict[str, list[dict[str, Any]]], load: dict[str, tuple[float, ...]],
             seconds: float) -> str:
    today = labels["today"]
    lines = [
        "# The rollout teacher's labels per second: the reference engine and the fast one",
        "",
        "Written by `uavsb3/experiments/bench_rollout.py` (its docstring says what each row "
        "is):", "",
        "    python scripts/bench_rollout.py " + " ".join(argv), "",
        f"- machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"torch {th.__version__} with {th.get_num_threads()} intra-op threads (the process's "
        "setting); Python " + platform.python_version(),
        "- load average (1, 5, 15 min): " + "; ".join(
            f"{k} {v[0]:.2f}, {v[1]:.2f}, {v[2]:.2f}" for k, v in load.items())
        + " (other jobs share these cores: every timing below is of this run only)",
        f"- teacher: the rollout planner over `{args.base}` (sampled), "
        f"H {planner_settings()['horizon']}, "
        f"top 4 below 0.97, EPG's hint, terminal value {battery_value:.3f} SSL per kJ "
        + ("(`battery_value_of` on seeds 700-701)" if args.battery_value is None
           else "(`--battery-value`)"),
        f"- labels: fields {args.fields}, {args.slots} slots from each of the slots "
        f"{', '.join(map(str, args.starts))} (reached by the sampled clone), the planners "
        f"taking turns slot by slot; the whole run took {seconds:.0f} s", "",
        "| planner | engine | torch threads | labels | wall s | labels / s | labels / CPU s "
        "| × today (wall) | × reference 1 thread (wall) | slots with today's labels "
        "| copy slots | policy rows |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    ref1 = labels["reference 1 thread"]
    for name, row in labels.items():
        engine, threads = PLANNERS[name]
        lines.append(
            f"| {name} | {engine} | {threads or th.get_num_threads()} | {row['labels']} | "
            f"{row['wall_s']:.1f} | {row['labels_per_s']:.0f} | {row['labels_per_cpu_s']:.0f} "
            f"| {row['labels_per_s'] / today['labels_per_s']:.2f} | "
            f"{row['labels_per_s'] / ref1['labels_per_s']:.2f} | "
            f"{row['same_slots']} / {row['slots']} | {row['copy_slots']} | "
            f"{row['policy_rows']} |")
    fast = labels["fast"]
    fast_p = labels["fast, process threads"]
    lines += [
        "",
        f"On one torch thread each (the planner as expert iteration runs it) the fast engine "
        f"labels {fast['labels_per_s'] / ref1['labels_per_s']:.2f} × as fast as the reference "
        f"({fast['labels_per_cpu_s'] / ref1['labels_per_cpu_s']:.2f} × per CPU second). "
        f"Against the first row, {fast['labels_per_s'] / today['labels_per_s']:.2f} ×: "
        f"{ref1['labels_per_s'] / today['labels_per_s']:.2f} × of it from one torch thread "
        f"(same computation), which does not count as the engine's "
        f"({fast_p['labels_per_s'] / today['labels_per_s']:.2f} × at the process's threads); "
        f"with {fast['copy_slots'] / max(ref1['copy_slots'], 1):.0%} of the reference's "
        f"simulator copy slots and {fast['policy_rows'] / max(ref1['policy_rows'], 1):.0%} "
        "of its policy rows. Copy slots: env-slots of simulator copies stepped; policy rows: "
        "UAV observations the base policy evaluated.",
    ]
    if cov is not None:
        d = cov["diff"]
        lines += [
            "", f"## Coverage: episodes of {cov['horizon']} slots on fields "
            f"{args.coverage_fields}", "",
            "| planner | coverage (mean) | labels | wall s | labels / s | labels / CPU s | "
            "slots with the reference's labels | copy slots | policy rows |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for name, title in (("reference", "reference (today's computation, 1 thread)"),
                            ("fast", "fast")):
            r = cov["runs"][name]
            lines.append(
                f"| {title} | {cov[name].mean():.4f} | {r['labels']} | {r['wall_s']:.0f} | "
                f"{r['labels_per_s']:.0f} | {r['labels_per_cpu_s']:.0f} | {r['same_slots']} / "
                f"{r['slots']} | {r['copy_slots']} | {r['policy_rows']} |")
        ratio = cov["runs"]["fast"]["labels_per_s"] / cov["runs"]["reference"]["labels_per_s"]
        cpu = (cov["runs"]["fast"]["labels_per_cpu_s"]
               / cov["runs"]["reference"]["labels_per_cpu_s"])
        lines += [
            "",
            f"fast − reference, paired over {d['n']} fields: {d['mean']:+.4f} "
            f"[{d['ci_lo']:+.4f}, {d['ci_hi']:+.4f}] (95 % t-interval; "
            f"{int(np.sum(cov['fast'] == cov['reference']))} of {d['n']} fields identical). "
            f"Both planners executed their own choices over whole episodes, taking turns slot "
            f"by slot as above; on one thread each, the fast engine labels {ratio:.2f} × as "
            f"fast ({cpu:.2f} × per CPU second). The reference runs on one thread here "
            "because on the process's threads its episodes would not fit in the run "
            "(the threads change no label: `tests/test_rollout.py`).",
        ]
    for name, rows in prof.items():
        lines += ["", f"## Top costs: cProfile of `{name}`, {args.profile_slots} slots from "
                  f"slot {args.profile_start} (CPU seconds)", "",
                  f"{rows[0]['total_s']:.2f} CPU s in all, {rows[0]['torch_share']:.0%} of it "
                  f"in torch's own operations (the base policy's forward passes).", "",
                  *_fmt_profile(rows)]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--base", default=BASE, help="the base policy's zip (its card beside it)")
    p.add_argument("--fields", default="9000-9007", help="seeds of the labelled fields")
    p.add_argument("--starts", type=int, nargs="+", default=[0, 250, 500, 750],
                   help="slots the labelling starts from")
    p.add_argument("--slots", type=int, default=5, help="slots labelled from each start")
    p.add_argument("--coverage-fields", default="9000-9003",
                   help="seeds of the full episodes (empty: no coverage)")
    p.add_argument("--coverage-horizon", type=int, default=0,
                   help="slots of those episodes (0: the scenario's, 1000)")
    p.add_argument("--profile-slots", type=int, default=3,
                   help="slots profiled per planner (0: no profile)")
    p.add_argument("--battery-value", type=float, default=None,
                   help="the terminal value per kJ (default: measured on the base, seeds "
                        "700-701)")
    p.add_argument("--profile-start", type=int, default=300,
                   help="the slot the profiles start from")
    p.add_argument("--top", type=int, default=12, help="functions listed per profile")
    p.add_argument("--out", type=Path, default=Path("results/bench_rollout"),
                   help="writes OUT.md and OUT.csv")
    args = p.parse_args(argv)
    fields = parse_seeds(args.fields)
    for name in ("slots", "top"):
        if getattr(args, name) < 1:
            p.error(f"--{name}: expected an integer >= 1, got {getattr(args, name)}")
    if args.profile_slots < 0:
        p.error(f"--profile-slots: expected an integer >= 0, got {args.profile_slots}")
    if not 0 <= args.profile_start <= 1000 - args.profile_slots:
        p.error(f"--profile-start: expected a slot in [0, {1000 - args.profile_slots}], got "
                f"{args.profile_start}")
    if any(s < 0 for s in args.starts):
        p.error(f"--starts: expected slots >= 0, got {args.starts}")
    horizon = ScenarioConfig.preset("paper-uniform").horizon
    if max(args.starts) + args.slots > horizon:
        p.error(f"--starts, --slots: the labelling must end by slot {horizon}")
    cov_fields = parse_seeds(args.coverage_fields) if args.coverage_fields else []
    if len(cov_fields) == 1:
        p.error("--coverage-fields: a paired interval needs at least 2 fields")
    if args.coverage_horizon < 0:
        p.error(f"--coverage-horizon: expected an integer >= 0, got {args.coverage_horizon}")
    if args.battery_value is not None and not args.battery_value >= 0:
        p.error(f"--battery-value: expected a number >= 0, got {args.battery_value}")
    t0 = time.perf_counter()
    load = {"start": os.getloadavg()}
    policy, config = load_teacher_base(args.base)
    base = PolicyScheduler(copy_policy(policy), deterministic=False)
    with one_thread():
        c = (battery_value_of(base, config, (700, 701)) if args.battery_value is None
             else args.battery_value)
        warm = _advance(policy, config, fields, 0)
    planners = {name: make_planner(policy, c, *spec) for name, spec in PLANNERS.items()}
    for ro in planners.values():  # first calls (allocations, torch's first passes) untimed
        ro.reset(len(fields), seeds=fields, config=config)
        ro.act(warm.observe(), warm.select(range(len(fields))))
    labels = time_labels(planners, policy, config, fields, args.starts, args.slots)
    load["after the labels"] = os.getloadavg()
    prof = {}
    if args.profile_slots:
        for name in ("reference 1 thread", "fast"):
            with one_thread():
                sim = _advance(policy, config, fields, args.profile_start)
            prof[name] = profile(planners[name], sim, fields, config, args.profile_slots,
                                 args.top)
    cov = None
    cov_config = (config.replace(horizon=args.coverage_horizon) if args.coverage_horizon
                  else config)
    if cov_fields:
        episodes = time_labels({"reference": make_planner(policy, c, "reference", 1),
                                "fast": make_planner(policy, c, "fast", 1)},
                               policy, cov_config, cov_fields, [0], cov_config.horizon)
        ref, fast = (np.asarray(episodes[k]["coverage"]) for k in ("reference", "fast"))
        cov = {"reference": ref, "fast": fast, "runs": episodes,
               "horizon": cov_config.horizon, "diff": paired_difference(fast, ref)}
        load["after the coverage"] = os.getloadavg()
    seconds = time.perf_counter() - t0
    text = markdown(args, argv, c, labels, cov, prof, load, seconds)
    rows = [{"kind": "labels", "planner": name, "engine": PLANNERS[name][0],
             "torch_threads": PLANNERS[name][1] or th.get_num_threads(), "field": "",
             **{k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()},
             "coverage": ""} for name, row in labels.items()]
    if cov is not None:
        for name, row in cov["runs"].items():
            rows.append({"kind": "episodes", "planner": name, "engine": name,
                         "torch_threads": 1, "field": "",
                         **{k: (round(v, 3) if isinstance(v, float) else v)
                            for k, v in row.items() if k != "coverage"}})
        for i, seed in enumerate(cov_fields):
            for name in ("reference", "fast"):
                rows.append({"kind": "coverage", "planner": name, "field": seed,
                             "coverage": round(float(cov[name][i]), 6)})
    keys = list(dict.fromkeys(k for r in rows for k in r))
    atomic_write_csv(args.out.with_suffix(".csv"), rows, keys)
    atomic_write_text(args.out.with_suffix(".md"), text)
    print(text)
    return 0

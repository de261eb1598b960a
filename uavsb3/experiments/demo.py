"""What the project achieves, in a minute or two: a short A2C-LSTM training run, then that
run, the shipped policies, EPG, the rollout scheduler, greedy, always-SERVE and the certified
upper bound on the same fields of ``paper-uniform`` and ``paper-clustered``.

    uavsb3 demo --out results/demo [--timesteps 48000] [--seeds 1000-1002]

Every method is scored by ``uavsb3.evaluate`` on the same seeds (the same fields); each
shipped policy (``policies/<name>.zip`` with its card) is evaluated on the preset it was
trained on, loaded by ``uavsb3.load_policy`` (it brings its observation options along); the
bound is ``uavsb3.coverage_upper_bound`` of each field. The rollout row, beside EPG, is
a complete-information planner like EPG (it reads and copies the simulator: a teacher, not a
decentralised policy): ``uavsb3.schedulers.rollout.RolloutScheduler`` over the best shipped
MLP student of the preset (by its card's coverage), with the settings of the figures' rollout
row (``uavsb3.experiments.figures.ROLLOUT``); it is the slowest row (about 20 s per 1000-slot
episode on one core at U = 12 with a few seeds, so a minute per preset at the default 3
seeds, run beside the training), its cost is in the summary, and ``--no-rollout`` leaves it
out. Writes ``<out>/summary.md`` and
``summary.csv`` (one row per preset and method), ``<out>/model.zip`` (this run's policy,
loadable with ``uavsb3.A2CLSTM.load``), ``<out>/episode.gif`` (one episode of the best shipped
policy, by its card's coverage, on the first seed) with its last frame as
``episode_last.png``, and ends with one sentence on what a longer run gives, taken from that
policy's card. The run folder (config.yml, TensorBoard logs, checkpoints) is under ``runs/``.
The evaluations run in ``--workers`` processes beside the training.

``python scripts/demo.py`` runs the same command from a checkout.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import re
import shlex
import sys
import time
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import numpy as np
import torch

from uavsb3.core import UAVSim
from uavsb3.core.config import PRESETS, ScenarioConfig, observation_options
from uavsb3.core.io import atomic_path, atomic_write_bytes, atomic_write_csv, atomic_write_text
from uavsb3.envs.render import write_episode_gif
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.experiments.figures import FAMILIES, ROLLOUT, make_rollout
from uavsb3.schedulers import SB3Scheduler, make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import load_policy, policy_misfit, read_card, with_card_observation
from uavsb3.schedulers.manifest import MANIFEST_FILE, manifest_entry, read_manifest
from uavsb3.training.run import train

__all__ = ["main"]

#: The baselines shown beside the learners: label -> make_scheduler name.
BASELINES = {"EPG (complete information)": "epg", "greedy (decentralised heuristic)": "greedy",
             "always-SERVE": "serve"}
#: The presets the demo shows: the training one first, then the paper's other.
PAPER_PRESETS = ("paper-uniform", "paper-clustered")
#: The rollout row (a complete-information planner), shown right after EPG's.
ROLLOUT_LABEL = "rollout over the MLP student (complete information)"


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), train, evaluate, write ``--out``; the exit
    code (0)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("results/demo"))
    p.add_argument("--preset", choices=sorted(PRESETS), default="paper-uniform",
                   help="preset of the short training run (shown first)")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--horizon", type=int, default=None,
                   help="T of the evaluation episodes (default: the preset's, as on the cards)")
    p.add_argument("--timesteps", type=int, default=48_000,
                   help="training UAV-steps (48,000 = one episode of 4 envs x 12 UAVs)")
    p.add_argument("--n-envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--seeds", default="1000-1002", help="evaluation seeds, e.g. 0-9 or 1,5,7")
    p.add_argument("--policies", type=Path, default=Path("policies"))
    p.add_argument("--bound-time-limit", type=float, default=0.5,
                   help="seconds per ILP solve of the bound (valid, at most loose; 0: prove)")
    p.add_argument("--gif-every", type=int, default=50,
                   help="GIF: one frame every this many slots of the whole episode")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="processes evaluating beside the training (0: all in this one)")
    p.add_argument("--no-rollout", action="store_true",
                   help="leave out the rollout rows (a complete-information planner over the "
                        "best shipped MLP student of each preset, beside EPG; the slowest "
                        "rows: about 20 s per 1000-slot episode on one core at U = 12)")
    args = p.parse_args(argv)
    if args.timesteps < 1 or args.gif_every < 1 or args.workers < 0:
        p.error("--timesteps and --gif-every must be >= 1, --workers >= 0")
    try:
        seeds = parse_seeds(args.seeds)
        presets = [args.preset, *(x for x in PAPER_PRESETS if x != args.preset)]
        configs = {name: _config(name, args) for name in presets}
    except ValueError as err:
        p.error(str(err))
    argv_used = sys.argv[1:] if argv is None else list(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)  # small batches: one thread is fastest, and leaves cores free
    start = time.perf_counter()

    shipped = {name: _shipped(args.policies, name, cfg) for name, cfg in configs.items()}
    best = max(shipped[args.preset][0], key=lambda s: s["card"]["coverage"]["mean"],
               default=None)
    students = {name: None if args.no_rollout else _best_student(shipped[name][0])
                for name in configs}
    jobs: list[tuple[str, str, tuple]] = []  # (preset, label, job arguments)
    for name, cfg in configs.items():  # the longest first: the rollout, then the policies
        if students[name] is not None:
            jobs.append((name, ROLLOUT_LABEL, ("rollout", cfg, seeds, students[name]["path"])))
    for name, cfg in configs.items():
        jobs += [(name, s["name"], ("policy", cfg, seeds, s["path"])) for s in shipped[name][0]]
    for name, cfg in configs.items():
        jobs.append((name, "bound", ("bound", cfg, seeds, args.bound_time_limit)))
        jobs += [(name, label, ("baseline", cfg, seeds, key)) for label, key in BASELINES.items()]
    gif_job = (("gif", configs[args.preset], seeds[0], best["path"], args.out / "episode.gif",
                args.gif_every) if best is not None else None)

    pool = (ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn"),
                                initializer=torch.set_num_threads, initargs=(1,))
            if args.workers else None)
    futures: list[tuple[str, str, Future | dict]] = []
    gif: Future | dict | None = None
    if pool is not None:  # the evaluations run while this process trains
        futures = [(name, label, pool.submit(_job, *job)) for name, label, job in jobs]
        gif = pool.submit(_job, *gif_job) if gif_job else None

    train_cfg = configs[args.preset].replace(horizon=_preset_horizon(args.preset, args))
    # A replay just large enough for every trajectory this run collects (the default entry's
    # is sized for long runs: allocating it would take longer than the training).
    per_round = args.n_envs * train_cfg.n_uavs
    buffer = per_round * max(1, math.ceil(args.timesteps / (per_round * train_cfg.horizon)))
    t0 = time.perf_counter()
    run = train("a2c_lstm", train_cfg, args.timesteps, args.seed, n_envs=args.n_envs,
                preset=args.preset, progress_bar=False, eval_freq=0,
                sets={"buffer_size": buffer}, argv=["scripts/demo.py", *argv_used])
    train_s = time.perf_counter() - t0
    model_zip = args.out / "model.zip"
    atomic_write_bytes(model_zip, (run / "model.zip").read_bytes())
    print(f"trained A2C-LSTM for {args.timesteps:,} UAV-steps in {train_s:.0f} s ({run})",
          flush=True)
    this_run = _job("model", configs[args.preset], seeds, model_zip,
                    observation_options(train_cfg))

    if pool is None:
        futures = [(name, label, _job(*job)) for name, label, job in jobs]
        gif = _job(*gif_job) if gif_job else None
    results = {(name, label): (f.result() if isinstance(f, Future) else f)
               for name, label, f in futures}
    if isinstance(gif, Future):
        gif.result()
    if pool is not None:
        pool.shutdown()
    total_s = time.perf_counter() - start

    rows = []
    for name in configs:
        if name == args.preset:
            rows.append(_row(name, "A2C-LSTM, this run", "trained here from scratch",
                             f"{args.timesteps:,} UAV-steps, {train_s:.0f} s", this_run))
        for s in shipped[name][0]:
            card = s["card"]
            rows.append(_row(name, s["name"], f"shipped {card['algo']}, " + _origin(card),
                             _budget(card), results[(name, s["name"])]))
        for label in BASELINES:
            rows.append(_row(name, label, "baseline", "-", results[(name, label)]))
            if BASELINES[label] == "epg" and (name, ROLLOUT_LABEL) in results:
                res = results[(name, ROLLOUT_LABEL)]
                rows.append(_row(name, ROLLOUT_LABEL, _rollout_kind(students[name]["name"]),
                                 f"none beyond its base; c = {res['battery_value']:.2f} / kJ",
                                 res))
        bound = results[(name, "bound")]
        rows.append(_row(name, "certified upper bound", "no schedule can beat it ("
                         + ("proven)" if bound["proven"] else
                            f"HiGHS solves stopped after {args.bound_time_limit:g} s: valid, "
                            "may be loose)"), "-", bound))
    sentence = _longer_run(best, rows, args.preset)
    _write(args, argv_used, configs, seeds, rows, shipped, best, sentence, total_s, students)
    print(f"wrote {args.out}/summary.md, summary.csv, model.zip"
          + (", episode.gif" if best is not None else "") + f" ({total_s:.0f} s)")
    print(sentence)
    return 0


def _preset_horizon(preset: str, args: argparse.Namespace) -> int:
    """The training horizon: the preset's own T (the short run trains on full episodes)."""
    return ScenarioConfig.preset(preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj).horizon


def _config(preset: str, args: argparse.Namespace) -> ScenarioConfig:
    overrides: dict[str, Any] = {"n_uavs": args.n_uavs, "charge_kj": args.charge_kj}
    if args.horizon is not None:
        overrides["horizon"] = args.horizon
    return ScenarioConfig.preset(preset, **overrides)


def _candidate_cards(folder: Path, preset: str, config: ScenarioConfig) -> list[Path]:
    """The cards to consider: with a manifest (``policies/manifest.yml``), the one it names
    for each family in this cell, as the figures use them; without one, every card at the top
    of ``folder``."""
    if not folder.is_dir():
        return []
    if not (folder / MANIFEST_FILE).is_file():
        return sorted(folder.glob("*.json"))
    families = dict.fromkeys(e.family for e in read_manifest(folder))
    chosen = [manifest_entry(f, preset, config.charge_kj, config.n_uavs, folder)
              for f in families]
    return sorted({folder / f"{e.card}.json" for e in chosen if e is not None})


def _shipped(folder: Path, preset: str, config: ScenarioConfig
             ) -> tuple[list[dict[str, Any]], list[str]]:
    """The shipped policies trained on ``preset`` (same k) that fit ``config``, and why others
    are left out."""
    found, notes = [], []
    for card_path in _candidate_cards(folder, preset, config):
        try:
            card = read_card(card_path)
        except ValueError as err:
            notes.append(f"`{card_path.stem}`: unreadable card ({err})")
            continue
        scen = card["scenario"]
        if scen.get("preset") != preset:
            continue
        if not math.isclose(float(scen["charge_kj"]), config.charge_kj):
            notes.append(f"`{card_path.stem}`: trained at k = {scen['charge_kj']:g}")
            continue
        misfit = policy_misfit(card, with_card_observation(card, config))
        if misfit is not None or card.get("coverage") is None:
            notes.append(f"`{card_path.stem}`: {misfit or 'its card has no coverage'}")
            continue
        found.append({"name": card_path.stem, "path": card_path.with_suffix(".zip"),
                      "card": card})
    return found, notes


def _best_student(found: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The best shipped MLP student (``mlp_dagger`` family) among ``found``, by its card's
    coverage: the rollout row's base policy (None: there is none)."""
    family = FAMILIES[ROLLOUT["base"]]
    return max((s for s in found if family.owns(s["name"], s["card"])),
               key=lambda s: s["card"]["coverage"]["mean"], default=None)


def _rollout_kind(base: str) -> str:
    return (f"complete-information planner (reads the simulator, like EPG): one-step "
            f"lookahead over the shipped `{base}` (sampled), H = {ROLLOUT['horizon']}, top "
            f"{ROLLOUT['top_k']}")


def _job(kind: str, config: ScenarioConfig, *rest: Any) -> dict[str, Any]:
    """One evaluation (or the bound, or the GIF); runs in a worker or in this process."""
    t0 = time.perf_counter()
    torch.manual_seed(0)  # sampled policies: the same actions on every run of the demo
    if kind == "gif":
        seed, path, out, every = rest
        scheduler = load_policy(path)
        cfg = observed_config(scheduler, config)
        sim = UAVSim(cfg, 1)
        sim.reset(seeds=[seed])
        scheduler.reset(1, [seed], cfg)
        frames = write_episode_gif(sim, lambda obs: scheduler.act(obs, sim), out,
                                   cfg.horizon, every=every)
        with atomic_path(out.with_name("episode_last.png")) as tmp:  # a still for the docs
            imageio.imwrite(tmp, frames[-1], format="PNG")
        print(f"  GIF of {Path(path).stem}: {len(frames)} frames "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
        return {"seconds": time.perf_counter() - t0}
    seeds = rest[0]
    if kind == "bound":
        limit = rest[1] or None
        bounds = [coverage_upper_bound(config, seed=s, time_limit=limit) for s in seeds]
        values = np.array([b.value for b in bounds])
        print(f"  {config.demand:9s} {'bound':40s} coverage {values.mean():.3f} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
        return {"coverage": values, "residual": None, "proven": all(b.optimal for b in bounds),
                "seconds": time.perf_counter() - t0}
    settings: dict[str, Any] = {}
    if kind == "policy":
        scheduler = load_policy(rest[1])
    elif kind == "rollout":  # complete information: plans on copies of the simulator
        scheduler, settings = make_rollout(rest[1], config)
    elif kind == "model":  # this run's model, observing as it was trained
        scheduler = SB3Scheduler.load(rest[1], algo="a2c_lstm", deterministic=False)
        options = rest[2]
        scheduler.observation_options = lambda: options
    else:
        scheduler = make_scheduler(rest[1])
    result = evaluate(scheduler, config, seeds)
    out = {"coverage": result.values("coverage_ratio"),
           "residual": result.values("residual_energy_ratio"),
           "seconds": time.perf_counter() - t0}
    if kind == "rollout":
        out["battery_value"] = settings["battery_value"]
    label = (Path(rest[1]).stem if kind in ("policy", "model") else
             f"rollout[{Path(rest[1]).stem}]" if kind == "rollout" else rest[1])
    print(f"  {config.demand:9s} {label:40s} coverage {out['coverage'].mean():.3f} "
          f"({out['seconds']:.0f} s)", flush=True)
    return out


#: A teacher as the demo names it (a card's ``warm_start`` says ``dagger from epg (...)``).
TEACHERS = {"epg": "EPG"}
#: How an expert-iteration card's ``warm_start`` starts (``scripts/expert_iteration.py``:
#: ``expert iteration from <base>: <what it did>``); it is no DAgger warm start.
EXPERT_ITERATION = "expert iteration from "


def _origin(card: dict[str, Any]) -> str:
    """What a shipped policy started from, for the table's "what" column: ``warm start:
    <warm_start>``, the expert iteration's base (``expert iteration from <base>``), or
    ``from scratch``."""
    warm = card.get("warm_start")
    if not warm:
        return "from scratch"
    if warm.startswith(EXPERT_ITERATION):
        return warm.split(": ", 1)[0]
    return f"warm start: {warm}"


def _budget(card: dict[str, Any]) -> str:
    """What a shipped policy trained on, from its card, and its wall time: the UAV-steps of
    RL, or for a policy without RL (``uav_steps`` 0) the DAgger or expert-iteration run that
    made it."""
    wall = card.get("wall_time_s")
    steps, warm = card.get("uav_steps") or 0, card.get("warm_start")
    text = f"{steps:,} UAV-steps" if steps or not warm else _imitation(warm)
    return text + (f", {wall:,.0f} s" if wall else "")


def _imitation(warm_start: str) -> str:
    """``dagger from epg (5 rounds, 43200 trajectory chunks)`` as ``trained by DAgger from
    EPG: 5 rounds, 43,200 trajectory chunks``; ``expert iteration from <base>: <detail>`` as
    ``trained by expert iteration from <base>: <detail>``."""
    if warm_start.startswith(EXPERT_ITERATION):
        return f"trained by {warm_start}"
    match = re.fullmatch(r"dagger from (\S+) \((.*)\)", warm_start)
    if match is None:
        return f"trained by imitation ({warm_start})"
    detail = re.sub(r"\d{4,}", lambda m: f"{int(m[0]):,}", match[2])
    return f"trained by DAgger from {TEACHERS.get(match[1], match[1])}: {detail}"


def _row(preset: str, method: str, kind: str, training: str, res: dict[str, Any]
         ) -> dict[str, Any]:
    cov = np.asarray(res["coverage"], dtype=np.float64)
    mean, lo, hi = mean_ci(cov)
    return {"preset": preset, "method": method, "kind": kind, "training": training,
            "coverage": mean, "coverage_ci_low": lo, "coverage_ci_high": hi,
            "residual_energy": (float(np.mean(res["residual"])) if res["residual"] is not None
                                else float("nan")),
            "proven": res.get("proven", ""), "seconds": round(res["seconds"], 1),
            "seeds": len(cov)}


def _command(card: dict[str, Any]) -> str:
    """The card's training command, quoted for a shell (a card may hold it as one string
    joined by spaces: a bracketed list value such as ``[16, 32]`` is one argument again)."""
    cmd = card["command"]
    if isinstance(cmd, str):
        words: list[str] = []
        for word in cmd.split():
            if words and words[-1].count("[") > words[-1].count("]"):
                words[-1] += " " + word
            else:
                words.append(word)
        cmd = words
    text = shlex.join(cmd)
    return f".venv/bin/python {text}" if text.startswith("scripts/") else text


def _longer_run(best: dict[str, Any] | None, rows: list[dict[str, Any]], preset: str) -> str:
    """One sentence: what the best shipped policy's longer run gave, from its card."""
    if best is None:
        return (f"No shipped policy for {preset} in policies/: `.venv/bin/python "
                "scripts/train.py --help` trains a longer run.")
    card = best["card"]
    here = {r["method"]: r["coverage"] for r in rows if r["preset"] == preset}
    ours, theirs = here["A2C-LSTM, this run"], here[best["name"]]
    cov, epg = card["coverage"], (card.get("baselines") or {}).get("epg") or {}
    on_card = f"its card: {cov['mean']:.3f} on seeds {cov.get('seeds', '?')}" + (
        f", EPG {epg['mean']:.3f}" if "mean" in epg else "")
    return (f"A longer run {'gives more' if theirs > ours else 'is no better here'}: "
            f"`{_command(card)}` ({_budget(card)} on the machine that trained it) made the "
            f"shipped `{best['name']}`, which covers {theirs:.3f} of the demand on these "
            f"fields where this run's short training covers {ours:.3f} ({on_card}).")


def _ci(r: dict[str, Any]) -> str:
    if not np.isfinite(r["coverage_ci_high"]):
        return ""
    return f"{r['coverage_ci_high'] - r['coverage']:.3f}"


def _write(args, argv_used, configs, seeds, rows, shipped, best, sentence, total_s,
           students) -> None:
    atomic_write_csv(args.out / "summary.csv", rows)
    cmd = shlex.join(["python", "scripts/demo.py", *argv_used])
    first = configs[args.preset]
    default_t = _preset_horizon(args.preset, args)
    lines = [
        f"# Demo: U = {first.n_uavs}, k = {first.charge_kj:g} kJ/slot, "
        + " and ".join(f"`{n}`" for n in configs),
        "",
        f"Produced by `{cmd}` in {total_s:.0f} s ({os.cpu_count()} cores). Every method is "
        f"evaluated on the same fields (seeds {args.seeds}, T = {first.horizon} slots) "
        "through `uavsb3.evaluate`; the shipped policies (`policies/`, trained at U = 12 and "
        "loaded from their cards by `uavsb3.load_policy`) on the preset they were trained on.",
    ]
    if first.horizon != default_t:
        lines += ["", f"**T = {first.horizon} is shorter than the preset's T = {default_t}**: "
                  "coverage here is not comparable with the cards' numbers."]
    lines += ["", "The bound is `uavsb3.coverage_upper_bound` of each field. Coverage ratio: "
              "mean over the seeds, ± the 95 % t-interval's half-width.", ""]
    for name in configs:
        lines += [f"## {name}", "",
                  "| method | what | training | coverage ratio | ± 95% CI | residual energy |",
                  "|---|---|---|---:|---:|---:|"]
        for r in (r for r in rows if r["preset"] == name):
            res = "" if not np.isfinite(r["residual_energy"]) else f"{r['residual_energy']:.3f}"
            lines.append(f"| {r['method']} | {r['kind']} | {r['training']} | "
                         f"{r['coverage']:.3f} | {_ci(r)} | {res} |")
        lines += [*(f"- {n}" for n in shipped[name][1]),
                  _rollout_note(name, rows, students[name], args.no_rollout,
                                configs[name].horizon), ""]
    if best is not None:
        lines += [f"`episode.gif`: `{best['name']}` (the best shipped {args.preset} policy by "
                  f"its card's coverage) on seed {seeds[0]}, one frame every {args.gif_every} "
                  f"slots of the episode; `episode_last.png` is its last frame.", ""]
    lines += [sentence, ""]
    atomic_write_text(args.out / "summary.md", "\n".join(lines))


def _rollout_note(preset: str, rows: list[dict[str, Any]], student: dict[str, Any] | None,
                  left_out: bool, horizon: int = 1000) -> str:
    """The rollout row's line under a preset's table: what it is and what it cost."""
    if left_out:
        return "- No rollout row (`--no-rollout`)."
    if student is None:
        return (f"- No rollout row: no shipped MLP student (`{FAMILIES[ROLLOUT['base']].prefix}"
                f"-{preset}-…`) at this k to plan over.")
    r = next(r for r in rows if r["preset"] == preset and r["method"] == ROLLOUT_LABEL)
    return (f"- {ROLLOUT_LABEL}: a complete-information method like EPG (it reads and copies "
            "the simulator: a planner and teacher, not a decentralised policy), over "
            f"`{student['name']}`, the best shipped MLP student by its card. It cost "
            f"{r['seconds']:.1f} s for {r['seeds']} episodes of T = {horizon} slots "
            f"({r['seconds'] / r['seeds']:.1f} s per episode on one core, the measurement of "
            "its terminal value per kJ included; every row's cost is the `seconds` column of "
            "`summary.csv`); `--no-rollout` leaves it out.")


if __name__ == "__main__":
    sys.exit(main())

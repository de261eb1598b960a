"""An expert-iteration run folder: a shipped student improved by the rollout planner.

:func:`run_expert_iteration` is what ``uavsb3 exit`` (``scripts/expert_iteration.py``) and the
recipes' ``exit`` stages run: it loads the base student through its card, runs
:func:`uavsb3.training.expert_iteration.expert_iteration` and writes a run folder that
:func:`uavsb3.training.ship.ship_run` ships: ``config.yml``, ``warm_start.yml`` (every
iteration's row and a one-line description that becomes the card's ``warm_start``),
``summary.yml``, ``iterations.csv``, ``model.zip`` (the best monitored student) and
``latest.zip`` (after each iteration).
"""

from __future__ import annotations

import datetime as _dt
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import torch as th
import yaml

from uavsb3.algorithms.registry import algo_class
from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_save_model, atomic_write_csv, atomic_write_yaml
from uavsb3.schedulers.card import card_observation_options, read_card, with_card_observation
from uavsb3.training.expert_iteration import ExpertIterationSettings, expert_iteration
from uavsb3.training.imitation import monitor_sizes, student_config, sync_target

__all__ = ["run_expert_iteration", "describe", "seed_text", "update_text", "write_rows"]


def seed_text(seeds: Sequence[int]) -> str:
    """``500-515`` for a run of consecutive seeds, else the seeds comma-separated."""
    seeds = [int(s) for s in seeds]
    if len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))


def write_rows(path: Path, rows: list[dict[str, Any]]) -> None:
    """The iterations' rows as CSV (columns in first-seen order), atomically."""
    atomic_write_csv(path, rows, list(dict.fromkeys(k for r in rows for k in r)))


def update_text(settings: ExpertIterationSettings) -> str:
    """How the student learnt from the expert, for the card's warm start."""
    if settings.update == "advantage":
        return ("the actor update on the rollout advantages"
                + (f", KL {settings.kl_coef:g}" if settings.kl_coef else ""))
    return "imitation of the expert's targets"


def describe(base: str, expert_base: str | None, settings: ExpertIterationSettings,
             kept: int, monitor_seeds: Sequence[int]) -> str:
    """The run in one line, as the card's ``warm_start`` says it."""
    if settings.expert == "epg_rollout":
        text = (f"expert iteration from {base}: {settings.iterations} iterations of the rollout "
                f"over EPG (complete information; H {settings.horizon}, top {settings.top_k} "
                f"where EPG's utility ties, {settings.mode}")
    else:
        text = (f"expert iteration from {base}: {settings.iterations} iterations of the "
                f"rollout planner over "
                f"{expert_base if expert_base is not None else 'the current student'}"
                f" (H {settings.horizon}, top {settings.top_k} below {settings.p_sure}")
    if settings.n_rollouts > 1:
        text += f", {settings.n_rollouts} rollouts a candidate"
    if settings.hint:
        text += f", {settings.hint}'s action as a hint"
    if settings.max_improved:
        text += f", at most {settings.max_improved} UAVs of a field improved a slot"
    if settings.n_uavs:
        text += f"; fields at U = {', '.join(map(str, settings.n_uavs))}"
    text += f"; {update_text(settings)}), iteration {kept} kept on seeds "
    text += seed_text(monitor_seeds)
    if settings.n_uavs:
        text += f" at U = {', '.join(map(str, monitor_sizes(settings.n_uavs)))}"
    return text


def run_expert_iteration(base: str | Path, out: str | Path, *, preset: str, n_uavs: int = 12,
                         charge_kj: float = 1.0,
                         settings: ExpertIterationSettings | None = None,
                         monitor_seeds: Sequence[int] = tuple(range(500, 508)),
                         expert_base: str | Path | None = None,
                         argv: Sequence[str] | None = None, shown_base: str | None = None,
                         shown_expert_base: str | None = None,
                         scenario_set: dict[str, Any] | None = None,
                         torch_threads: int | None = 1,
                         log: Callable[[str], None] = print) -> Path:
    """Expert iteration from the shipped student ``base`` into the run folder ``out``.

    :param base: the student's ``.zip`` (with its card); it is observed as it was trained
        (its card's observation options), and the planner with it.
    :param out: the run folder (must not exist or be empty).
    :param preset: the scenario preset; ``n_uavs`` and ``charge_kj`` override its U and k.
    :param settings: the expert-iteration knobs (default :class:`ExpertIterationSettings`).
    :param monitor_seeds: the student and its expert are measured here every iteration.
    :param expert_base: a fixed policy's ``.zip`` the planner rolls out (default: the current
        student, expert iteration proper); it must observe as the base does.
    :param argv: the command recorded in ``config.yml`` (and so on the card).
    :param shown_base, shown_expert_base: how the description names the two policies (default:
        their paths), e.g. a recipe's stage names.
    :param scenario_set: ScenarioConfig fields over the preset's (e.g. a short ``horizon``).
    :param torch_threads: ``torch.set_num_threads`` for the run (one: seeded runs repeat).
    :raises ValueError: a non-empty ``out``, or an expert base that observes otherwise.
    """
    settings = settings or ExpertIterationSettings()
    if torch_threads is not None:
        th.set_num_threads(int(torch_threads))
    card = read_card(base)
    config = with_card_observation(card, student_config(ScenarioConfig.preset(
        preset, n_uavs=n_uavs, charge_kj=charge_kj, **dict(scenario_set or {}))))
    if expert_base is not None:
        observes = card_observation_options(card)
        expert_observes = card_observation_options(read_card(expert_base))
        if expert_observes != observes:
            raise ValueError(f"expert_base: {expert_base} observes {expert_observes}, the base "
                             f"{observes}: the planner and the student share one simulator, so "
                             "they must observe alike")
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise ValueError(f"out: {str(out)!r} exists and is not empty")
    out.mkdir(parents=True, exist_ok=True)
    model = algo_class(card["algo"]).load(base, device="cpu")
    monitor = [int(s) for s in monitor_seeds]
    fixed = None
    if expert_base is not None:  # a fixed policy the expert plans over
        fixed = algo_class(read_card(expert_base)["algo"]).load(expert_base,
                                                               device="cpu").policy
    base_name = shown_base or str(base)
    expert_name = None if expert_base is None else (shown_expert_base or str(expert_base))
    atomic_write_yaml(out / "config.yml", {
        "algo": card["algo"], "student": Path(base).stem, "preset": preset,
        "teacher": (f"rollout over {expert_name}" if expert_name is not None else
                    "rollout over EPG (complete information)"
                    if settings.expert == "epg_rollout" else
                    f"rollout over the current student (expert iteration from {base_name})"),
        "command": list(argv) if argv is not None else [],
        "started": _dt.datetime.now().isoformat(timespec="seconds"),
        "scenario": config.to_dict(), "expert_iteration": settings.as_dict(),
        "monitor_seeds": monitor})
    lines: list[str] = []
    rows_so_far: list[dict[str, Any]] = []

    def logged(line: str) -> None:
        lines.append(line)
        log(line)

    def save_latest(row: dict[str, Any], policy: Any) -> None:
        rows_so_far.append(row)
        atomic_save_model(model, out / "latest.zip")
        write_rows(out / "iterations.csv", rows_so_far)

    t0 = time.perf_counter()
    rows = expert_iteration(model.policy, config, settings, monitor, log=logged,
                            on_iteration=save_latest, expert_base=fixed)
    wall = time.perf_counter() - t0
    sync_target(model)
    atomic_save_model(model, out / "model.zip")
    write_rows(out / "iterations.csv", rows)
    kept = next(r["iteration"] for r in rows if r["kept"])
    atomic_write_yaml(out / "warm_start.yml", {
        "teacher": "rollout", "settings": settings.as_dict(), "eval_seeds": monitor,
        "description": describe(base_name, expert_name, settings, kept, monitor),
        "rounds": [{k: (float(v) if isinstance(v, float) else v) for k, v in r.items()}
                   for r in rows], "log": lines})
    atomic_write_yaml(out / "summary.yml", {
        "wall_s": round(wall, 1), "num_timesteps": int(model.num_timesteps),
        "finished": _dt.datetime.now().isoformat(timespec="seconds")})
    return out


def read_rows(out: str | Path) -> list[dict[str, Any]]:
    """The ``warm_start.yml`` rows of a finished run folder."""
    return list((yaml.safe_load((Path(out) / "warm_start.yml").read_text()) or {})
                .get("rounds") or [])

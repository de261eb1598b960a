"""Recipes as data: every shipped learned policy rebuilt from EPG by one command.

A recipe file (``uavsb3/hyperparams/recipes/<family>.yml``, one per learned family) lists,
per *cell* (preset, k, and one swarm size ``n_uavs`` or a mixed-U range ``train_n_uavs``), the
stages that build the family's policy, in order. A stage is ``{name, kind, args[, ships]}``:

* ``imitate``: DAgger into a student (:func:`uavsb3.training.imitation.imitate`) from ``epg``,
  ``greedy`` or ``"@stage"`` (the policy an earlier stage of the cell built);
* ``exit``: expert iteration (:func:`uavsb3.training.exit_run.run_expert_iteration`) from
  ``base: "@stage"``, the planner over ``expert_base`` (a stage too) or the current student;
* ``train``: :func:`uavsb3.training.run.train` (RL, DQfD, ... with its hyperparameters).

``ships: <family>`` marks a stage whose policy is also that family's card (DAgger's MLP
student is the ``mlp_dagger`` card and the first stage of ``dual_exit``). A cell may instead say
``{from: <family>, until: <stage>}``: the stages of that recipe's matching cell up to and
including ``until`` (so ``mlp_dagger`` is a prefix of ``dual_exit``, and both build it once).

:func:`run_recipe` runs the stages of a cell that the cards it ships are built from (a prefix
recipe may take in stages of another chain of the cell; those are not run) in
``runs_root/<cell>/<stage>-<key>/`` (one folder a cell, whichever family's command runs: a
prefix recipe finds the stages another built). A
stage's key is the sha256 of its kind, arguments, cell and the sha256 of every policy it reads,
so a stage is reused only when it would compute the same thing. A stage that finished wrote
``stage.json`` (its key, its policy's sha256, its wall time); one killed part-way is removed and
run again from its seed, so a command killed at any point and started again ends with the
same weights as one never killed (the runs are seeded; one torch thread). Its policy
(``policy.zip`` + an unmeasured card) is what later stages load. The last stage, and every
stage that ``ships``, is then shipped into ``out`` (:func:`uavsb3.training.ship.ship_run`:
measured on the evaluation seeds beside EPG and greedy) with a ``provenance`` that names the
recipe and stage, the recipe file's sha256, the command, the commit, every stage of its chain
with its sha256 and wall time, and its *parents*: the nearest shipped cards it was built from,
by sha256 (:mod:`uavsb3.schedulers.manifest` checks those against the manifest).
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import json
import math
import os
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from filelock import FileLock

from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.core.io import (
    atomic_write_bytes,
    atomic_write_csv,
    atomic_write_json,
    atomic_write_text,
    file_sha256,
)
from uavsb3.evaluation import evaluate, paired_difference, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import (
    git_commit,
    load_policy,
    read_card,
    read_weights,
    weights_sha256,
    write_card,
)
from uavsb3.schedulers.manifest import (
    LINEAGE_DIR,
    LineageEntry,
    ManifestEntry,
    card_parents,
    manifest_lock,
    parse_sizes,
    read_lineage,
    read_manifest,
    unused_lineage,
    write_manifest,
)
from uavsb3.training.exit_run import run_expert_iteration
from uavsb3.training.expert_iteration import ExpertIterationSettings
from uavsb3.training.imitation import STUDENTS, imitate
from uavsb3.training.run import train
from uavsb3.training.ship import (
    EVAL_SEEDS,
    SIZE_SEEDS,
    eval_config,
    measured_per_seed,
    ship_run,
    size_rows_wanted,
    stage_card,
)
from uavsb3.training.warm_start import DaggerSettings

__all__ = ["FAMILIES", "RecipeCell", "Stage", "recipe_path", "load_recipe", "cell_stages",
           "stage_keys", "stale_stages", "run_recipe", "run_recipe_cells", "recipe_command",
           "STAGE_KINDS", "adopt", "NOT_WORSE"]

#: The learned families that have a recipe file.
FAMILIES: tuple[str, ...] = ("mlp_dagger", "mlp_exit", "dual_dagger", "dual_exit", "drqn",
                             "a2c_lstm", "dual_exit_intents")
STAGE_KINDS = ("imitate", "exit", "train")
_STAGE_KEYS = {"name", "kind", "args", "ships"}
_IMITATE_ARGS = {"student", "teacher", "rounds", "n_envs", "epochs_first", "epochs",
                 "epoch_samples", "seed", "monitor_seeds", "set", "policy_set", "train_n_uavs",
                 "scenario_set"}
_EXIT_ARGS = {"base", "expert_base", "monitor_seeds", "set"}
_TRAIN_ARGS = {"algo", "hyperparams", "hyperparams_entry", "timesteps", "seed", "warm_start",
               "critic_warmup", "eval_freq", "eval_seeds", "set", "n_envs"}
_ARGS = {"imitate": _IMITATE_ARGS, "exit": _EXIT_ARGS, "train": _TRAIN_ARGS}
#: Bump when what a stage computes for the same arguments changes: old stages then rerun.
STAGE_VERSION = 1


@dataclass(frozen=True)
class RecipeCell:
    """The cell a recipe command builds: a preset, a charging rate k, and either one swarm
    size (``n_uavs``, a specialist) or the mixed-U range ``train_n_uavs`` (lo, hi)."""

    preset: str
    charge_kj: float
    n_uavs: int | None = 12
    train_n_uavs: tuple[int, int] | None = None
    #: ScenarioConfig fields over the preset's for every stage (e.g. a short horizon in tests)
    scenario: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {self.preset!r}")
        if not (isinstance(self.charge_kj, int | float) and self.charge_kj > 0):
            raise ValueError(f"k: expected a positive charging rate, got {self.charge_kj!r}")
        if (self.n_uavs is None) == (self.train_n_uavs is None):
            raise ValueError("n_uavs / train_n_uavs: give exactly one (a specialist's U, or "
                             "the mixed-U range such as 4-40)")
        object.__setattr__(self, "charge_kj", float(self.charge_kj))
        object.__setattr__(self, "scenario", dict(self.scenario))
        ScenarioConfig.preset(self.preset, n_uavs=self.base_n_uavs, charge_kj=self.charge_kj,
                              **self.scenario)  # a bad field fails here, before any stage

    @property
    def label(self) -> str:
        """``paper-uniform-U12-k1`` or ``paper-uniform-U4-40-k1``: the policy names' tail."""
        span = (f"U{self.n_uavs}" if self.train_n_uavs is None
                else f"U{self.train_n_uavs[0]}-{self.train_n_uavs[-1]}")
        return f"{self.preset}-{span}-k{self.charge_kj:g}"

    @property
    def base_n_uavs(self) -> int:
        """The U of the stages' base scenario (a mixed-U cell's fields say their own U)."""
        return self.n_uavs if self.n_uavs is not None else 12

    def matches(self, match: Mapping[str, Any]) -> bool:
        """Whether a recipe cell's ``match`` (preset, k, n_uavs, train_n_uavs; missing keys
        match anything, but a mixed-U match never serves a specialist and vice versa)."""
        if "preset" in match and match["preset"] != self.preset:
            return False
        if "k" in match and not math.isclose(float(match["k"]), self.charge_kj):
            return False
        if "n_uavs" in match and match["n_uavs"] != self.n_uavs:
            return False
        if "train_n_uavs" in match:
            want = parse_sizes(match["train_n_uavs"], "match.train_n_uavs")
            return self.train_n_uavs is not None and tuple(self.train_n_uavs) == (
                want[0], want[-1])
        return "n_uavs" in match or self.train_n_uavs is None

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RecipeCell:
        """The cell of :meth:`as_dict` (a card's ``provenance.cell``)."""
        span = data.get("train_n_uavs")
        sizes = None if span is None else parse_sizes(span, "cell.train_n_uavs")
        return cls(data["preset"], data["k"], n_uavs=data.get("n_uavs"),
                   train_n_uavs=None if sizes is None else (sizes[0], sizes[-1]),
                   scenario=data.get("scenario") or {})

    def as_dict(self) -> dict[str, Any]:
        out = {"preset": self.preset, "k": self.charge_kj, "n_uavs": self.n_uavs,
               "train_n_uavs": None if self.train_n_uavs is None
               else f"{self.train_n_uavs[0]}-{self.train_n_uavs[-1]}"}
        if self.scenario:
            out["scenario"] = dict(self.scenario)
        return out


@dataclass(frozen=True)
class Stage:
    """One stage of a cell (see the module docstring)."""

    name: str
    kind: str
    args: Mapping[str, Any] = field(default_factory=dict)
    ships: str | None = None

    def refs(self) -> dict[str, str]:
        """Role -> the earlier stage this one reads (``teacher``, ``base``, ``expert_base``)."""
        return {role: str(value)[1:] for role, value in self.args.items()
                if isinstance(value, str) and value.startswith("@")}


# ------------------------------------------------------------------------------ recipe files
def recipe_path(family: str, recipes_dir: str | Path | None = None) -> Path:
    """The recipe file of ``family``: the package's, or ``recipes_dir``'s (tests)."""
    if recipes_dir is None and family not in FAMILIES:
        raise ValueError(f"recipe: expected one of {list(FAMILIES)}, got {family!r}")
    path = (Path(recipes_dir) / f"{family}.yml" if recipes_dir is not None else
            resources.files("uavsb3").joinpath("hyperparams", "recipes", f"{family}.yml"))
    if not path.is_file():
        raise ValueError(f"recipe: no recipe file for {family!r} ({path})")
    return Path(str(path))


def load_recipe(family: str, recipes_dir: str | Path | None = None) -> dict[str, Any]:
    """The recipe of ``family`` as YAML data (``family``, ``description``, ``cells``)."""
    path = recipe_path(family, recipes_dir)
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict) or data.get("family") != family:
        raise ValueError(f"recipe {path}: expected a mapping with family: {family}")
    if not isinstance(data.get("cells"), list) or not data["cells"]:
        raise ValueError(f"recipe {path}: expected a non-empty list 'cells'")
    return data


def _stage(raw: Any, where: str) -> Stage:
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: a stage must be a mapping, got {raw!r:.60}")
    unknown = sorted(set(raw) - _STAGE_KEYS)
    if unknown or "name" not in raw or "kind" not in raw:
        raise ValueError(f"{where}: a stage has name, kind, args and optionally ships; got "
                         f"keys {sorted(raw)}")
    if raw["kind"] not in STAGE_KINDS:
        raise ValueError(f"{where}: kind must be one of {STAGE_KINDS}, got {raw['kind']!r}")
    args = dict(raw.get("args") or {})
    bad = sorted(set(args) - _ARGS[raw["kind"]])
    if bad:
        raise ValueError(f"{where} ({raw['name']}): unknown {raw['kind']} argument(s) {bad}; "
                         f"expected some of {sorted(_ARGS[raw['kind']])}")
    return Stage(str(raw["name"]), str(raw["kind"]), args, raw.get("ships"))


def cell_stages(family: str, cell: RecipeCell, recipes_dir: str | Path | None = None,
                _depth: int = 0) -> list[Stage]:
    """The stages of the first cell of ``family``'s recipe whose ``match`` fits ``cell``.

    :raises ValueError: no cell matches (naming the cells the recipe has), a malformed stage,
        a reference to a stage that does not come earlier, or a ``from`` loop.
    """
    if _depth > len(FAMILIES):
        raise ValueError(f"recipe {family}: 'from' references loop")
    recipe = load_recipe(family, recipes_dir)
    for i, raw in enumerate(recipe["cells"]):
        where = f"recipe {family}, cell {i}"
        if not isinstance(raw, dict) or not isinstance(raw.get("match"), dict):
            raise ValueError(f"{where}: expected a mapping with a 'match' mapping")
        if not cell.matches(raw["match"]):
            continue
        if "from" in raw:
            stages = cell_stages(str(raw["from"]), cell, recipes_dir, _depth + 1)
            names = [s.name for s in stages]
            until = raw.get("until")
            if until not in names:
                raise ValueError(f"{where}: until {until!r} is not a stage of {raw['from']} "
                                 f"for {cell.label} ({names})")
            stages = stages[:names.index(until) + 1]
            stages += [_stage(s, where) for s in raw.get("then") or []]
        else:
            stages = [_stage(s, where) for s in raw.get("stages") or []]
        _check_refs(stages, where)
        return stages
    cells = [c.get("match") for c in recipe["cells"] if isinstance(c, dict)]
    raise ValueError(f"recipe {family}: no cell matches {cell.as_dict()}; its cells: {cells}")


def _check_refs(stages: Sequence[Stage], where: str) -> None:
    if not stages:
        raise ValueError(f"{where}: no stages")
    seen: set[str] = set()
    for stage in stages:
        if stage.name in seen:
            raise ValueError(f"{where}: two stages named {stage.name!r}")
        for role, ref in stage.refs().items():
            if ref not in seen:
                raise ValueError(f"{where}: stage {stage.name!r} reads {role} '@{ref}', which "
                                 "is not an earlier stage")
        seen.add(stage.name)


# ------------------------------------------------------------------------------------ keys
def _digest(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()


def stage_keys(stages: Sequence[Stage], cell: RecipeCell) -> dict[str, str]:
    """Stage name -> its key: the sha256 of what it computes (kind, arguments, cell, the keys
    of the stages it reads, :data:`STAGE_VERSION`), known before anything runs."""
    keys: dict[str, str] = {}
    for stage in stages:
        keys[stage.name] = _digest({"version": STAGE_VERSION, "kind": stage.kind,
                                    "args": dict(stage.args), "cell": cell.as_dict(),
                                    "reads": {r: keys[s] for r, s in stage.refs().items()}})
    return keys


def stale_stages(provenance: Mapping[str, Any],
                 recipes_dir: str | Path | None = None) -> list[str]:
    """The stages of a card's chain (its ``provenance``) that today's recipe would not compute
    again: a stage whose key differs, or that the recipe's cell no longer has. ``[]``: the
    command the card names rebuilds the same stages (by key), so the same weights."""
    cell = RecipeCell.from_dict(provenance["cell"])
    try:
        stages = cell_stages(str(provenance["recipe"]), cell, recipes_dir)
    except ValueError:
        return [str(s["stage"]) for s in provenance.get("stages") or []]
    keys = stage_keys(stages, cell)
    by_name = {s.name: s for s in stages}
    made = {str(s["stage"]): s["key"] for s in provenance.get("stages") or []}
    chain = (_chain(by_name[provenance["stage"]], by_name)
             if provenance.get("stage") in by_name else [n for n in made if n in keys])
    today = {n: keys[n] for n in chain}
    return sorted(n for n in {*made, *today} if made.get(n) != today.get(n))


# ------------------------------------------------------------------------------ stage runs
def _config(cell: RecipeCell, scenario_set: Mapping[str, Any] | None = None) -> ScenarioConfig:
    return ScenarioConfig.preset(cell.preset, n_uavs=cell.base_n_uavs, charge_kj=cell.charge_kj,
                                 **{**cell.scenario, **dict(scenario_set or {})})


def _tuples(values: Mapping[str, Any]) -> dict[str, Any]:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}


def _run_imitate(stage: Stage, cell: RecipeCell, run_dir: Path, inputs: dict[str, Path],
                 argv: list[str], log: Callable[[str], None]) -> Path:
    a = dict(stage.args)
    student = str(a["student"])
    if student not in STUDENTS:
        raise ValueError(f"stage {stage.name}: student must be one of {sorted(STUDENTS)}")
    teacher: str | Path = inputs.get("teacher") or str(a.get("teacher", "epg"))
    seed = int(a.get("seed", 1))
    settings = DaggerSettings(
        rounds=int(a["rounds"]), n_envs=int(a["n_envs"]), epochs_first=int(a["epochs_first"]),
        epochs=int(a["epochs"]), epoch_samples=int(a["epoch_samples"]), seed=seed,
        n_uavs=tuple(a.get("train_n_uavs") or ()), **_tuples(a.get("set") or {}))
    return imitate(student, _config(cell, a.get("scenario_set")), run_dir, teacher=teacher,
                   settings=settings,
                   monitor_seeds=parse_seeds(str(a.get("monitor_seeds", "500-503"))),
                   preset=cell.preset, seed=seed, policy_kwargs=dict(a.get("policy_set") or {}),
                   argv=argv, log=log)


def _run_exit(stage: Stage, cell: RecipeCell, run_dir: Path, inputs: dict[str, Path],
              argv: list[str], log: Callable[[str], None]) -> Path:
    a = dict(stage.args)
    if "base" not in inputs:
        raise ValueError(f"stage {stage.name}: an exit stage needs base: '@<stage>'")
    refs = stage.refs()
    return run_expert_iteration(
        inputs["base"], run_dir, preset=cell.preset, n_uavs=cell.base_n_uavs,
        charge_kj=cell.charge_kj, settings=ExpertIterationSettings(**_tuples(a.get("set") or {})),
        monitor_seeds=parse_seeds(str(a.get("monitor_seeds", "500-507"))),
        expert_base=inputs.get("expert_base"), argv=argv, shown_base=f"stage {refs['base']}",
        shown_expert_base=(f"stage {refs['expert_base']}" if "expert_base" in refs else None),
        scenario_set=dict(cell.scenario), log=log)


def _run_train(stage: Stage, cell: RecipeCell, run_dir: Path, inputs: dict[str, Path],
               argv: list[str], log: Callable[[str], None]) -> Path:
    a = dict(stage.args)
    hyperparams = resources.files("uavsb3").joinpath("hyperparams", str(a["hyperparams"]))
    return train(str(a["algo"]), _config(cell), a.get("timesteps"), int(a.get("seed", 0)),
                 n_envs=a.get("n_envs"), hyperparams=Path(str(hyperparams)),
                 preset=cell.preset, run_dir=run_dir, sets=dict(a.get("set") or {}) or None,
                 argv=argv, eval_freq=a.get("eval_freq"),
                 eval_seeds=parse_seeds(str(a["eval_seeds"])) if a.get("eval_seeds") else [],
                 warm_start=a.get("warm_start"), critic_warmup=int(a.get("critic_warmup", 0)),
                 hyperparams_entry=a.get("hyperparams_entry"))


_RUNNERS = {"imitate": _run_imitate, "exit": _run_exit, "train": _run_train}


def _finished(stage_dir: Path, key: str) -> dict[str, Any] | None:
    """The stage's record when it finished with this key and its policy is intact."""
    record_path = stage_dir / "stage.json"
    if not record_path.is_file():
        return None
    try:
        record = json.loads(record_path.read_text())
    except json.JSONDecodeError:
        return None
    policy = stage_dir / "policy.zip"
    if record.get("key") != key or not policy.is_file():
        return None
    return record if file_sha256(policy) == record.get("sha256") else None


#: What a stage cache keeps of a stage folder: its policy, card and record, and the run
#: folder's small files (ship_run reads them; its model.zip is the policy again).
_CACHED = ("policy.zip", "policy.json", "stage.json")
_CACHED_RUN = ("config.yml", "summary.yml", "warm_start.yml", "iterations.csv")


def _to_cache(stage_dir: Path, cached: Path) -> None:
    """Copy a finished stage into the cache (its record last, as in the stage folder)."""
    cached.mkdir(parents=True, exist_ok=True)
    for name in _CACHED_RUN:
        if (stage_dir / "run" / name).is_file():
            atomic_write_bytes(cached / "run" / name, (stage_dir / "run" / name).read_bytes())
    for name in _CACHED:
        atomic_write_bytes(cached / name, (stage_dir / name).read_bytes())


def _from_cache(cached: Path, stage_dir: Path, key: str) -> dict[str, Any] | None:
    """A finished stage from the cache, copied into ``stage_dir`` (its run folder's
    ``model.zip`` restored from the policy); None when the cache has no such stage."""
    if _finished(cached, key) is None:
        return None
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    for name in _CACHED_RUN:
        if (cached / "run" / name).is_file():
            atomic_write_bytes(stage_dir / "run" / name, (cached / "run" / name).read_bytes())
    atomic_write_bytes(stage_dir / "run" / "model.zip", (cached / "policy.zip").read_bytes())
    for name in _CACHED:
        atomic_write_bytes(stage_dir / name, (cached / name).read_bytes())
    return _finished(stage_dir, key)


def _run_stage(stage: Stage, cell: RecipeCell, stage_dir: Path, key: str,
               inputs: dict[str, Path], command: str, provenance: dict[str, Any],
               log: Callable[[str], None]) -> dict[str, Any]:
    """Run one stage from scratch into ``stage_dir`` (removed first: a killed stage's
    leftovers never mix with a new run), write its policy and ``stage.json``."""
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    stage_dir.mkdir(parents=True)
    argv = [*command.split(), "# stage", stage.name]
    t0 = time.perf_counter()
    run = _RUNNERS[stage.kind](stage, cell, stage_dir / "run", inputs, argv,
                               lambda line: log(f"[{stage.name}] {line}"))
    wall = round(time.perf_counter() - t0, 1)
    blob = (run / "model.zip").read_bytes()
    atomic_write_bytes(stage_dir / "policy.zip", blob)
    write_card(stage_dir / "policy.json", stage_card(run, provenance=provenance,
                                                     command=command))
    record = {"key": key, "stage": stage.name, "kind": stage.kind,
              "sha256": hashlib.sha256(blob).hexdigest(), "wall_s": wall,
              "finished": _dt.datetime.now().isoformat(timespec="seconds"),
              # the machine's 1/5/15-minute load when the stage ended: its time is this
              # machine's under that load (2 cores here), not a benchmark
              "load": [round(x, 2) for x in os.getloadavg()]}
    atomic_write_json(stage_dir / "stage.json", record)  # last: the stage is done
    return record


def _parents(stage: Stage, by_name: dict[str, Stage], done: dict[str, dict[str, Any]],
             names: dict[str, str]) -> list[dict[str, Any]]:
    """The nearest shipped cards ``stage`` was built from: each stage it reads if that stage
    ships, else (recursively) that stage's own parents; EPG and greedy are not cards."""
    out: list[dict[str, Any]] = []
    for role, ref in stage.refs().items():
        parent = by_name[ref]
        if parent.ships is not None:
            out.append({"role": role, "stage": ref, "name": names[ref],
                        "sha256": done[ref]["sha256"]})
        else:
            out += [{**p, "role": f"{role} via {ref}"}
                    for p in _parents(parent, by_name, done, names)]
    unique: dict[str, dict[str, Any]] = {}
    for p in out:
        unique.setdefault(p["sha256"], p)
    return list(unique.values())


def _chain(stage: Stage, by_name: dict[str, Stage]) -> list[str]:
    """The stages ``stage`` depends on, itself last, in recipe order."""
    need = {stage.name}
    for s in reversed(list(by_name.values())):
        if s.name in need:
            need |= set(s.refs().values())
    return [s for s in by_name if s in need]


def _needed(stages: Sequence[Stage], by_name: dict[str, Stage], last_only: bool
            ) -> list[Stage]:
    """The stages a command runs: those the cards it ships are built from (the last stage's
    chain, and each shipping stage's unless ``last_only``). A prefix recipe (``from``/``until``)
    may take in stages of another chain of the cell; they are not run for it."""
    roots = [s for s in stages if s is stages[-1] or (s.ships and not last_only)]
    need = {name for root in roots for name in _chain(root, by_name)}
    return [s for s in stages if s.name in need]


def run_recipe(family: str, cell: RecipeCell, *, runs_root: str | Path = "runs/recipes",
               out: str | Path | None = None, eval_seeds: Sequence[int] = EVAL_SEEDS,
               size_n_uavs: Sequence[int] = (), size_seeds: Sequence[int] = SIZE_SEEDS,
               command: str | None = None, ship: bool = True, last_only: bool = False,
               recipes_dir: str | Path | None = None, stage_cache: str | Path | None = None,
               log: Callable[[str], None] = print) -> dict[str, Any]:
    """Build ``family``'s policy for ``cell`` from EPG by its recipe; ship what it makes.

    :param runs_root: the stage folders go to ``runs_root/<cell>/`` (e.g.
        ``paper-uniform-U12-k1``), shared by the families' commands.
    :param out: where the shipped cards go (default ``runs_root/<cell>/shipped``).
    :param command: the recipe command as the cards name it (default: the
        ``uavsb3 ship --recipe`` line for this family and cell).
    :param ship: measure and ship (False: only build the stages).
    :param last_only: ship only the family's own card (the last stage), not the earlier
        stages that are other families' cards (their own commands ship those).
    :param recipes_dir: read the recipe from this folder instead of the package's (tests).
    :param stage_cache: a folder (e.g. committed, so a later checkout goes on where this one
        stopped) that each finished stage is copied to and a missing stage is taken from when
        its key and its policy's sha256 match: the same stage of the same command.
    :returns: ``{"stages": [stage records], "shipped": {name: card}, "out": path}``.
    """
    stages = cell_stages(family, cell, recipes_dir)
    keys = stage_keys(stages, cell)
    by_name = {s.name: s for s in stages}
    stages = _needed(stages, by_name, last_only)
    root = Path(runs_root) / cell.label
    out = Path(out) if out is not None else root / "shipped"
    command = command or recipe_command(family, cell)
    recipe_sha = file_sha256(recipe_path(family, recipes_dir))
    commit = git_commit()
    # Who ships what: the stages marked ships (their family's name), the last as the family.
    names = {s.name: f"{s.ships}-{cell.label}" for s in stages if s.ships}
    names[stages[-1].name] = f"{family}-{cell.label}"
    done: dict[str, dict[str, Any]] = {}

    def provenance(stage: Stage) -> dict[str, Any]:
        chain = _chain(stage, by_name)
        return {"recipe": family, "recipe_sha256": recipe_sha, "stage": stage.name,
                "cell": cell.as_dict(), "command": command, "commit": commit,
                "stages": [{"stage": n, "kind": by_name[n].kind, "key": keys[n],
                            "sha256": done[n]["sha256"], "wall_s": done[n]["wall_s"]}
                           for n in chain if n in done],
                "parents": _parents(stage, by_name, done, names)}

    for stage in stages:
        stage_dir = root / f"{stage.name}-{keys[stage.name][:12]}"
        record = _finished(stage_dir, keys[stage.name])
        cached = None if stage_cache is None else Path(stage_cache) / root.name / stage_dir.name
        if record is None and cached is not None:
            record = _from_cache(cached, stage_dir, keys[stage.name])
        elif record is not None and cached is not None and _finished(cached, keys[stage.name]) \
                is None:
            _to_cache(stage_dir, cached)  # built before the cache was asked for
        if record is not None:
            log(f"{stage.name}: done before ({record['wall_s']} s), reused from {stage_dir}")
            done[stage.name] = record
            continue
        inputs = {role: root / f"{ref}-{keys[ref][:12]}" / "policy.zip"
                  for role, ref in stage.refs().items()}
        log(f"{stage.name}: {stage.kind} into {stage_dir}")
        # The provenance before the stage runs lacks its own row; the shipped card has it.
        done[stage.name] = _run_stage(stage, cell, stage_dir, keys[stage.name], inputs,
                                      command, provenance(stage), log)
        log(f"{stage.name}: {done[stage.name]['wall_s']} s")
        if cached is not None:
            _to_cache(stage_dir, cached)
    shipped: dict[str, Any] = {}
    ship_s: dict[str, float] = {}
    if ship:
        for stage in stages:
            if stage.name not in names or (last_only and stage is not stages[-1]):
                continue
            t0 = time.perf_counter()
            shipped[names[stage.name]] = _ship(stage, root / f"{stage.name}-"
                                               f"{keys[stage.name][:12]}", names[stage.name],
                                               out, provenance(stage), command, eval_seeds,
                                               size_n_uavs, size_seeds, log)
            ship_s[names[stage.name]] = round(time.perf_counter() - t0, 1)
    _write_cost(root, family, cell, command, [done[s.name] for s in stages], ship_s)
    return {"stages": [done[s.name] for s in stages], "shipped": shipped, "out": str(out)}


def _write_cost(root: Path, family: str, cell: RecipeCell, command: str,
                stages: list[dict[str, Any]], ship_s: dict[str, float]) -> None:
    """``root/cost-<family>.json``: each stage's wall time as it was when built (a reused
    stage keeps the time of the run that built it) and each card's shipping time of this
    command, for the pipeline's cost table (``uavsb3.experiments.rebuild_cost``)."""
    atomic_write_json(root / f"cost-{family}.json", {
        "family": family, "cell": cell.as_dict(), "command": command,
        "stages": [{k: s.get(k) for k in ("stage", "kind", "wall_s", "finished", "load")}
                   for s in stages],
        "ship_s": ship_s, "written": _dt.datetime.now().isoformat(timespec="seconds")})


def _ship(stage: Stage, stage_dir: Path, name: str, out: Path, provenance: dict[str, Any],
          command: str, eval_seeds: Sequence[int], size_n_uavs: Sequence[int],
          size_seeds: Sequence[int], log: Callable[[str], None]) -> dict[str, Any]:
    """Ship a stage's policy as ``out/<name>``; a card already there for the same weights,
    built by the same stages and measured on the same seeds and sizes is kept as it is, so a
    resumed command measures nothing twice (:func:`_shipped_before`)."""
    card_path = out / f"{name}.json"
    zip_path = out / f"{name}.zip"
    if card_path.is_file() and zip_path.is_file():
        old = json.loads(card_path.read_text())
        if (file_sha256(zip_path) == file_sha256(stage_dir / "policy.zip")
                and _shipped_before(old, provenance, eval_seeds, size_n_uavs)):
            log(f"{name}: shipped before, kept ({zip_path})")
            return old
    log(f"{name}: measuring on seeds {eval_seeds[0]}-{eval_seeds[-1]} beside EPG and greedy")
    card = ship_run(stage_dir / "run", name, out, eval_seeds=eval_seeds, n_uavs=size_n_uavs,
                    size_seeds=size_seeds, provenance=provenance, command=command)
    log(f"{name}: coverage {card['coverage']['mean']} | EPG "
        f"{card['baselines']['epg']['mean']} -> {zip_path}")
    return card


#: Provenance keys that name the checkout a card was built from, not how its weights were
#: made: a command resumed after a commit (or an edit to another cell of the recipe file)
#: reuses a card whose stages are the same.
_CHECKOUT_KEYS = ("commit", "recipe_sha256")


def _shipped_before(old: Mapping[str, Any], provenance: Mapping[str, Any],
                    eval_seeds: Sequence[int], size_n_uavs: Sequence[int]) -> bool:
    """Whether the card ``old`` (of the same weights) needs no new measurement: the same
    stages by key and sha256 made it (its provenance but for :data:`_CHECKOUT_KEYS`), and it
    holds each seed's coverage on ``eval_seeds`` and a row at each of ``size_n_uavs``."""
    def build(p: Mapping[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in json.loads(json.dumps(p)).items() if k not in _CHECKOUT_KEYS}

    sizes = [r.get("n_uavs") for r in old.get("coverage_by_n_uavs") or []]
    return (build(old.get("provenance") or {}) == build(provenance)
            and measured_per_seed(old.get("coverage"), eval_seeds) is not None
            and sizes == [int(u) for u in size_n_uavs])


def recipe_command(family: str, cell: RecipeCell) -> str:
    """The one command line that builds ``cell`` by ``family``'s recipe, as its cards name
    it (a cell's horizon override is the command's ``--horizon``)."""
    sizes = (f"--n-uavs {cell.n_uavs}" if cell.train_n_uavs is None
             else f"--train-n-uavs {cell.train_n_uavs[0]}-{cell.train_n_uavs[-1]}")
    horizon = (f" --horizon {cell.scenario['horizon']}" if "horizon" in cell.scenario
               else "")
    return (f"uavsb3 ship --recipe {family} --preset {cell.preset} --k {cell.charge_kj:g} "
            f"{sizes}{horizon}")


# ------------------------------------------------------------------------------- adopting
#: A rebuilt card replaces the one it rebuilds when its paired difference on the evaluation
#: seeds is at least this, or its 95 % interval holds 0.
NOT_WORSE = -0.005
PAIR_COLUMNS = ["card", "preset", "k", "cell", "n", "rebuilt", "old", "diff", "ci_lo", "ci_hi",
                "wilcoxon_p", "epg", "diff_vs_epg", "epg_ci_lo", "epg_ci_hi", "other_sizes",
                "decision", "rebuilt_sha256", "old_sha256", "date"]


def _not_worse(d: Mapping[str, float]) -> bool:
    return d["mean"] >= NOT_WORSE or d["ci_lo"] <= 0 <= d["ci_hi"]


def _other_sizes(card: Mapping[str, Any], config: ScenarioConfig) -> list[int]:
    """The sizes besides the card's own U at which a mixed-U card is paired too (it serves
    them all in the figures): :data:`~uavsb3.training.ship.MIXED_SIZE_ROWS` within its
    training span; none for a specialist."""
    span = card.get("train_n_uavs")
    return [u for u in size_rows_wanted(None, span or None) if u != config.n_uavs]


def _pair_sizes(zip_path: Path, old_zip: Path, config: ScenarioConfig, seeds: Sequence[int],
                sizes: Sequence[int], log: Callable[[str], None],
                ) -> tuple[str, int | None]:
    """Pair the rebuilt and the old card at each of ``sizes`` on ``seeds``, stopping at the
    first size where the rebuilt one is worse; the pairs as text and that size (None: none)."""
    parts = []
    for u in sizes:
        at = config.replace(n_uavs=int(u))
        d = paired_difference(_coverages(zip_path, at, seeds), _coverages(old_zip, at, seeds))
        diff = f"{d['mean']:+.4f} [{d['ci_lo']:+.4f}, {d['ci_hi']:+.4f}]"
        parts.append(f"U{u} {diff}")
        log(f"{zip_path.stem}: at U = {u} rebuilt - old {diff}")
        if not _not_worse(d):
            return "; ".join(parts), int(u)
    return "; ".join(parts), None


def _coverages(zip_path: Path, config: ScenarioConfig, seeds: Sequence[int],
               stats: Mapping[str, Any] | None = None) -> list[float]:
    """Each seed's coverage of the policy at ``zip_path``: from ``stats`` (a card's
    measurement of the same weights in the same scenario on the same seeds) when it holds
    them, else by running the episodes. Episodes are seeded, so both give the same values."""
    held = measured_per_seed(stats, seeds)
    if held is not None:
        return held
    result = evaluate(load_policy(zip_path, config), config, list(seeds))
    return [float(r.metrics["coverage_ratio"]) for r in result.records]


def _epg_coverages(card: Mapping[str, Any], config: ScenarioConfig,
                   seeds: Sequence[int]) -> list[float]:
    held = measured_per_seed((card.get("baselines") or {}).get("epg"), seeds)
    if held is not None:
        return held
    return [float(r.metrics["coverage_ratio"])
            for r in evaluate(make_scheduler("epg"), config, list(seeds)).records]


def _same_measurement(old: Mapping[str, Any], new: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The old card's coverage block when it was measured in the rebuilt card's scenario
    (so its per-seed values pair with the rebuilt card's), else None."""
    if old.get("scenario", {}).get("config") != new["scenario"]["config"]:
        return None
    if old.get("deterministic") != new.get("deterministic"):
        return None
    return old.get("coverage")


def _old_measurement(old_zip: Path, new: Mapping[str, Any]) -> Mapping[str, Any] | None:
    old = read_card(old_zip)
    if old.get("weights_sha256") != weights_sha256(read_weights(old_zip)):
        return None  # a card that does not describe its zip's weights measured other ones
    return _same_measurement(old, new)


def adopt(shipped: Sequence[str | Path], policies_dir: str | Path = "policies",
          seeds: Sequence[int] = EVAL_SEEDS, table: str | Path | None = "results/rebuild_pairs",
          log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Pair each rebuilt card with the card of the same name that the manifest uses, on
    ``seeds`` (every method the same fields), and replace it where the rebuilt one is not
    worse (:data:`NOT_WORSE`), for a mixed-U card at its own U and at each other size it
    serves (:func:`_other_sizes`, the first worse one ends it): its zip and card are copied
    into ``policies_dir`` (each atomically) and the manifest's sha256 updated. Cards go in the
    order given (a recipe's: parents first). A card whose parent is not a manifest card enters
    with that parent as *lineage* (``policies_dir/lineage/``, serving no cell) when this call
    was given the parent too (a specialist parent worse than the mixed-U card, say), and is
    held otherwise, since the manifest would then lack its parent. A specialist (one U, with
    a mixed-U card serving that U after it) enters only where better than that card, and is
    paired again on each adoption (:func:`_enter_specialist`). The rows (with EPG on the
    same fields) go to ``table``.csv/.md, replacing earlier rows of the same card. Per-seed
    coverages a card already holds for these seeds in the same scenario (the rebuilt card's
    and EPG's from shipping, the old card's when it was shipped so) are reused, not run
    again.

    :param shipped: the rebuilt cards' zips (``run_recipe``'s ``out``).
    :returns: one row per card (:data:`PAIR_COLUMNS`).
    """
    folder = Path(policies_dir)
    rows: list[dict[str, Any]] = []
    built: dict[str, tuple[Path, dict[str, Any]]] = {}  # sha256 -> the cards given before
    for zip_path in map(Path, shipped):
        entries = read_manifest(folder)  # with the cards adopted so far (parents first)
        name = zip_path.stem
        card = read_card(zip_path)
        config = eval_config(card["scenario"]["config"])
        mine = [e for e in entries if e.card == name]
        old_zip = folder / f"{name}.zip"
        present = bool(mine) and mine[0].sha256 == file_sha256(zip_path)
        # A specialist is paired with the card that would serve its U without it, again when
        # it is in the manifest already: one better there once may not be under today's rule.
        covering = _covering_entry([e for e in entries if e.card != name], name, card)
        if present and covering is None:
            # a prefix stage another recipe command built and adopted already
            log(f"{name}: the manifest's card already holds these weights; nothing to pair")
            continue
        row: dict[str, Any] = {"card": name, "preset": card["scenario"]["preset"],
                               "k": card["scenario"]["charge_kj"],
                               "cell": (card.get("provenance") or {}).get("cell"),
                               "n": len(seeds), "rebuilt_sha256": file_sha256(zip_path)[:12],
                               "date": _dt.date.today().isoformat()}
        new_cov = _coverages(zip_path, config, seeds, card.get("coverage"))
        epg = _epg_coverages(card, config, seeds)
        vs_epg = paired_difference(new_cov, epg)
        row.update(rebuilt=round(float(np.mean(new_cov)), 4), epg=round(float(np.mean(epg)), 4),
                   diff_vs_epg=round(vs_epg["mean"], 4), epg_ci_lo=round(vs_epg["ci_lo"], 4),
                   epg_ci_hi=round(vs_epg["ci_hi"], 4))
        known = {e.sha256 for e in [*entries, *read_lineage(folder)]}
        missing = [p for p in card_parents(card) if p["sha256"] not in known]
        kept = _lineage_for([p["sha256"] for p in missing], built, known)
        held = (f"held: parent(s) {[p['name'] for p in missing]} not in the manifest"
                if kept is None else None)
        built[file_sha256(zip_path)] = (zip_path, card)
        if covering is not None and (present or not mine):
            row.update(_enter_specialist(zip_path, card, covering, folder, config, seeds,
                                         held, kept or [], present, log))
        elif not mine or not old_zip.is_file():
            row["decision"] = "no manifest card of this name: not adopted"
        else:
            old_cov = _coverages(old_zip, config, seeds, _old_measurement(old_zip, card))
            d = paired_difference(new_cov, old_cov)
            row.update(_pair_fields(d, old_cov, mine[0].sha256))
            worse_at = None if _not_worse(d) else config.n_uavs
            if worse_at is None and _other_sizes(card, config):
                row["other_sizes"], worse_at = _pair_sizes(
                    zip_path, old_zip, config, seeds, _other_sizes(card, config), log)
            if worse_at is not None:
                row["decision"] = (f"worse at U = {worse_at}: kept the old card"
                                   if worse_at != config.n_uavs
                                   else "worse: kept the old card")
            elif held is not None:
                row["decision"] = held
            else:
                _install(zip_path, card, folder, lambda current, sha, n=name: [
                    replace(e, sha256=sha) if e.card == n else e for e in current], kept)
                row["decision"] = "adopted" + _as_lineage(kept)
        log(f"{name}: {row['decision']} (rebuilt {row['rebuilt']}, old {row.get('old')}, "
            f"diff {row.get('diff')} [{row.get('ci_lo')}, {row.get('ci_hi')}]; EPG {row['epg']})")
        rows.append(row)
    if table is not None:
        write_pair_table(rows, table)
    return rows


def _pair_fields(d: Mapping[str, float], old_cov: Sequence[float], old_sha: str
                 ) -> dict[str, Any]:
    """A pair row's fields for the card it is paired with: its mean, the paired difference
    ``d`` with its interval and p, and its sha256's head."""
    return {"old": round(float(np.mean(old_cov)), 4), "diff": round(d["mean"], 4),
            "ci_lo": round(d["ci_lo"], 4), "ci_hi": round(d["ci_hi"], 4),
            "wilcoxon_p": float(f"{d['wilcoxon_p']:.2g}"), "old_sha256": old_sha[:12]}


def _lineage_for(missing: Sequence[str], built: Mapping[str, tuple[Path, dict[str, Any]]],
                 known: set[str]) -> list[tuple[Path, dict[str, Any]]] | None:
    """The cards among ``built`` (sha256 -> zip and card) that close a card's lineage: each
    ``missing`` parent (by sha256) and, in turn, its parents that are not in ``known`` (the
    manifest's cards and lineage); None when one of them is not among ``built``."""
    found: dict[str, tuple[Path, dict[str, Any]]] = {}
    todo = list(missing)
    while todo:
        sha = todo.pop()
        if sha in known or sha in found:
            continue
        if sha not in built:
            return None
        found[sha] = built[sha]
        todo += [str(p["sha256"]) for p in card_parents(built[sha][1])]
    return list(found.values())


def _as_lineage(kept: Sequence[tuple[Path, dict[str, Any]]] | None) -> str:
    return f"; parent(s) {[z.stem for z, _ in kept]} kept as lineage" if kept else ""


def _install(zip_path: Path, card: Mapping[str, Any], folder: Path,
             edit: Callable[[list[ManifestEntry], str], list[ManifestEntry]],
             lineage: Sequence[tuple[Path, dict[str, Any]]] | None = None) -> None:
    """Copy a card's zip and card into ``folder`` (each atomically) and write the manifest
    ``edit`` makes of the current one and the zip's sha256, under the manifest's lock (read
    again there: another command may adopt too). ``lineage`` (zip, card) go to
    ``folder/lineage/`` as ``<name>-<sha256 head>`` (a name never holds two policies, and the
    parent may share its name with the manifest card it did not replace); lineage that no
    manifest card descends from any more leaves the manifest and the folder."""
    target = folder / zip_path.name
    with manifest_lock(folder):
        current = _add_lineage(folder, lineage or [])
        atomic_write_bytes(target, zip_path.read_bytes())
        write_card(target.with_suffix(".json"), dict(card))
        _write_pruned(folder, edit(read_manifest(folder), file_sha256(target)), current)


def _add_lineage(folder: Path, cards: Sequence[tuple[Path, dict[str, Any]]]
                 ) -> list[LineageEntry]:
    """Copy each (zip, card) into ``folder/lineage/`` as ``<name>-<sha256 head>`` (one
    already listed by sha256 is not copied again); the manifest's lineage with them, for
    :func:`_write_pruned` to write (files first: a crash between leaves only a stray copy).
    The caller holds the manifest's lock."""
    current = read_lineage(folder)
    for parent_zip, parent_card in cards:
        sha = file_sha256(parent_zip)
        if any(e.sha256 == sha for e in current):
            continue
        entry = LineageEntry(f"{parent_zip.stem}-{sha[:12]}", sha)
        entry.zip_path(folder).parent.mkdir(exist_ok=True)
        atomic_write_bytes(entry.zip_path(folder), parent_zip.read_bytes())
        write_card(entry.zip_path(folder).with_suffix(".json"), dict(parent_card))
        current.append(entry)
    return current


def _write_pruned(folder: Path, entries: Sequence[ManifestEntry],
                  lineage: Sequence[LineageEntry]) -> list[LineageEntry]:
    """Write the manifest once: ``entries`` and the ``lineage`` entries some entry descends
    from (returned); then delete the files of the others (git keeps them). The caller holds
    the lock."""
    unused = {e.card for e in unused_lineage(folder, entries, lineage)}
    kept = [e for e in lineage if e.card not in unused]
    write_manifest(entries, folder, kept)
    for name in unused:
        for suffix in (".zip", ".json"):
            (folder / LINEAGE_DIR / f"{name}{suffix}").unlink(missing_ok=True)
    return kept


def _covering_entry(entries: Sequence[ManifestEntry], name: str,
                    card: Mapping[str, Any]) -> ManifestEntry | None:
    """For a specialist's card (its provenance cell has one ``n_uavs``) that the manifest does
    not name: the entry serving its family's cell at that U now (a mixed-U card), else None."""
    cell = (card.get("provenance") or {}).get("cell") or {}
    if cell.get("n_uavs") is None or cell.get("preset") is None or cell.get("k") is None:
        return None
    spec = RecipeCell.from_dict(cell)
    if not name.endswith(f"-{spec.label}"):
        return None
    family = name[: -len(spec.label) - 1]
    return next((e for e in entries
                 if e.serves(family, spec.preset, spec.charge_kj, int(spec.n_uavs))), None)


def _enter_specialist(zip_path: Path, card: Mapping[str, Any], covering: ManifestEntry,
                      folder: Path, config: ScenarioConfig, seeds: Sequence[int],
                      held: str | None, kept: Sequence[tuple[Path, dict[str, Any]]],
                      present: bool, log: Callable[[str], None]) -> dict[str, Any]:
    """Pair a specialist with the card that serves its cell without it (``covering``, at the
    specialist's U on ``seeds``). Where it is *better* (a paired mean above 0: a cell ships
    whichever card is better, and a tie keeps the one card that serves every U) and not
    ``held`` (a parent neither a manifest card nor given to this adoption), it enters the
    manifest just before ``covering``, so it serves its U and ``covering`` the others, with
    ``kept`` as its lineage. One already ``present`` with these weights that is not better
    leaves the cells (:func:`_withdraw`). The row's fields."""
    u = config.n_uavs
    old_zip = folder / f"{covering.card}.zip"
    old_cov = _coverages(old_zip, config, seeds)  # measured at its own U: run here
    d = paired_difference(_coverages(zip_path, config, seeds, card.get("coverage")), old_cov)
    row = _pair_fields(d, old_cov, covering.sha256)
    if d["mean"] <= 0:
        row["decision"] = (f"specialist not better than {covering.card} at U = {u}: "
                           + (_withdraw(folder, zip_path.stem, kept) if present
                              else "not entered"))
    elif present:
        row["decision"] = f"specialist: stays before {covering.card} at U = {u}"
    elif held is not None:
        row["decision"] = held
    else:
        entry = ManifestEntry(covering.family, covering.preset, covering.k, (u,), False,
                              zip_path.stem, "")

        def before_covering(current: list[ManifestEntry], sha: str) -> list[ManifestEntry]:
            kept = [e for e in current if e.card != entry.card]
            at = next(i for i, e in enumerate(kept) if e.card == covering.card)
            return [*kept[:at], replace(entry, sha256=sha), *kept[at:]]

        _install(zip_path, card, folder, before_covering, kept)
        row["decision"] = (f"specialist: entered before {covering.card} at U = {u}"
                           + _as_lineage(kept))
    log(f"{zip_path.stem}: against {covering.card} at U = {u}: {row['decision']}")
    return row


def _withdraw(folder: Path, name: str,
              kept: Sequence[tuple[Path, dict[str, Any]]] = ()) -> str:
    """Take the card ``name`` out of the manifest's cells: its zip and card leave ``folder``
    (git keeps them) for ``lineage/`` while a manifest card descends from it, else for good;
    ``kept`` (its parents that are not manifest cards) go to the lineage with it. What was
    done, as text."""
    own = folder / f"{name}.zip"
    with manifest_lock(folder):
        sha = file_sha256(own)
        lineage = _add_lineage(folder, [*kept, (own, read_card(own))])
        lineage = _write_pruned(folder, [e for e in read_manifest(folder) if e.card != name],
                                lineage)
        for suffix in (".zip", ".json"):  # after the manifest stops naming them
            (folder / f"{name}{suffix}").unlink()
        still = any(e.sha256 == sha for e in lineage)
    return "withdrawn, kept as lineage" if still else "withdrawn"


def write_pair_table(rows: Sequence[dict[str, Any]], table: str | Path) -> None:
    """Merge ``rows`` into ``table``.csv (a card's newest row replaces its older one) and
    render ``table``.md from it (under ``table``.lock, as the manifest: two adopting commands
    at once keep each other's rows)."""
    prefix = Path(table)
    with FileLock(str(prefix.with_suffix(".lock"))):
        merged = _merged_pairs(prefix, rows)
        _write_pair_markdown(prefix, merged)


def _merged_pairs(prefix: Path, rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    old: list[dict[str, Any]] = []
    if prefix.with_suffix(".csv").is_file():
        with prefix.with_suffix(".csv").open() as f:
            old = list(csv.DictReader(f))
    fresh = {r["card"] for r in rows}
    merged = [r for r in old if r["card"] not in fresh] + [dict(r) for r in rows]
    atomic_write_csv(prefix.with_suffix(".csv"), merged, PAIR_COLUMNS)
    return merged


def _write_pair_markdown(prefix: Path, merged: Sequence[dict[str, Any]]) -> None:
    md = ["# Rebuilt cards paired with the cards they rebuild", "",
          "Written by `uavsb3 ship --recipe FAMILY ... --adopt` (uavsb3.training.recipes.adopt):"
          " each card rebuilt from EPG by its recipe and the card the manifest used for its "
          "cell, evaluated on the same fields (seeds 9000-9039 unless n says otherwise), with "
          f"EPG. A rebuilt card replaces the old one when the paired difference is >= "
          f"{NOT_WORSE} or its 95 % interval holds 0: a mixed-U card at its own U (12) and, "
          "since 2026-12-24, at each other size it serves (`other sizes`: U = 4, 24, 40 on the "
          "same seeds, rebuilt - old [95 %], in order until one is worse).", "",
          "| card | n | rebuilt | old | rebuilt - old [95 %] | p | EPG | rebuilt - EPG [95 %] "
          "| other sizes | decision | date |", "|---|---:|---:|---:|---|---:|---:|---|---|---|---|"]
    for r in merged:
        md.append(f"| {r['card']} | {r['n']} | {r['rebuilt']} | {r.get('old') or ''} | "
                  f"{r.get('diff') or ''} [{r.get('ci_lo') or ''}, {r.get('ci_hi') or ''}] | "
                  f"{r.get('wilcoxon_p') or ''} | {r['epg']} | {r['diff_vs_epg']} "
                  f"[{r['epg_ci_lo']}, {r['epg_ci_hi']}] | {r.get('other_sizes') or ''} | "
                  f"{r['decision']} | {r['date']} |")
    atomic_write_text(prefix.with_suffix(".md"), "\n".join(md) + "\n")


def run_recipe_cells(family: str, cells: Sequence[RecipeCell], backend: str = "local",
                     ray_address: str | None = None, cpus_per_cell: float = 1.0,
                     **kwargs: Any) -> list[dict[str, Any] | BaseException]:
    """:func:`run_recipe` for each cell: here one after another (``backend="local"``), or as
    one Ray task a cell (``"ray"``: independent cells train at once; a local Ray unless
    ``ray_address`` names a cluster). A cell that fails gives its exception in its place; the
    others still run.

    :param kwargs: :func:`run_recipe`'s keyword arguments (``runs_root``, ``out`` ...); on Ray
        ``runs_root`` is made absolute so the workers write beside the caller.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"backend: expected 'local' or 'ray', got {backend!r}")
    if backend == "local":
        results: list[dict[str, Any] | BaseException] = []
        for cell in cells:
            try:
                results.append(run_recipe(family, cell, **kwargs))
            except (ValueError, OSError) as err:
                results.append(err)
        return results
    try:
        import ray  # an optional extra: imported only for this backend
    except ImportError:
        raise ValueError("backend: 'ray' needs Ray (pip install 'uavsb3[ray]')") from None
    kwargs = {**kwargs, "runs_root": str(Path(kwargs.get("runs_root", "runs/recipes"))
                                         .absolute())}
    if kwargs.get("out") is not None:
        kwargs["out"] = str(Path(kwargs["out"]).absolute())
    kwargs.pop("log", None)  # a worker's lines go to its own log (ray's), not the driver's
    if not ray.is_initialized():
        ray.init(address=ray_address, ignore_reinit_error=True, log_to_driver=True)
    remote = ray.remote(num_cpus=cpus_per_cell, max_retries=0)(run_recipe)
    refs = [remote.remote(family, cell, **kwargs) for cell in cells]
    out: list[dict[str, Any] | BaseException] = []
    for ref in refs:
        try:
            out.append(ray.get(ref))
        except Exception as err:  # a failed cell is reported; the others still ran
            out.append(err)
    return out

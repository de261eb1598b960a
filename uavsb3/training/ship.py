"""Shipping trained policies, and training jobs that end in a shipped policy.

:func:`ship_run` turns a run folder (``scripts/train.py``'s layout) into ``<name>.zip`` plus its
card ``<name>.json``: the card (:mod:`uavsb3.schedulers.card`) holds what ``load_policy`` needs,
the training command, UAV-steps and wall time, and the coverage measured *through*
``load_policy`` on evaluation seeds (9000-9039 by default, never trained or tuned on) beside EPG
and greedy on the same seeds; optionally also at other swarm sizes beside EPG.

A :class:`ShipJob` is one (preset, k, algorithm) policy to train and ship. Its ``recipe`` names
how it is trained: a function in :data:`RECIPES` that makes a run folder in ``train()``'s layout
(``config.yml``, ``summary.yml``, ``model.zip``, optionally ``warm_start.yml``). ``"rl"`` is
:func:`uavsb3.training.run.train` with the algorithm's recipe hyperparameters
(``uavsb3/hyperparams/<algo>_recipe.yml`` where there is one, else ``<algo>.yml``). Another
recipe is a function ``(job, run_dir) -> run_dir`` in a module of this layer, added to
:data:`RECIPES` below (then ``scripts/ship_policies.py --recipe NAME`` offers it) or registered
at run time with :func:`register_recipe`; the function itself travels to the Ray workers (by
reference, as ``module.name``), so they need not have registered it. :func:`run_ship_job` trains
and ships one job into a temporary folder and returns the policy's bytes and card, so the
caller writes them wherever it runs; :func:`run_ship_jobs` runs jobs one after another here or
as Ray tasks (one per job, on a local Ray or a cluster) and writes each zip and card
atomically into one folder.
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
import tempfile
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from uavsb3.algorithms.registry import TRAINABLE, algo_class
from uavsb3.core.config import PRESETS, ScenarioConfig
from uavsb3.core.io import atomic_write_bytes
from uavsb3.evaluation import evaluate, mean_ci, parse_seeds
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.card import TRAIN_UAVS, card_for, load_policy, read_card, write_card
from uavsb3.training.imitation import imitate, recipe_dagger
from uavsb3.training.run import train
from uavsb3.training.warm_start import DaggerSettings

__all__ = ["EVAL_SEEDS", "SIZE_SEEDS", "coverage_stats", "measured_per_seed", "eval_config",
           "ship_run", "ShipJob", "stage_card",
           "RECIPES", "add_size_rows", "register_recipe", "recipe_hyperparams", "run_ship_job",
           "run_ship_jobs", "BACKENDS"]

#: Evaluation seeds of a shipped policy's card (never used for training or tuning).
EVAL_SEEDS: tuple[int, ...] = tuple(range(9000, 9040))
#: Seeds of the card's per-swarm-size rows.
SIZE_SEEDS: tuple[int, ...] = tuple(range(9000, 9010))
#: The swarm sizes a mixed-U card is measured at beside its own U: its card's size rows
#: (``coverage_by_n_uavs``, those of the cards made by hand before the recipes), and the sizes
#: ``adopt`` pairs a rebuilt mixed-U card with the card it rebuilds.
MIXED_SIZE_ROWS: tuple[int, ...] = (4, 12, 24, 40)


def size_rows_wanted(sizes: Sequence[int] | None, span: Sequence[int] | None) -> list[int]:
    """The sizes given, or with none given a mixed-U cell's (``span``, its training sizes)
    :data:`MIXED_SIZE_ROWS` within it; a single-U cell's (``span`` None): none."""
    if sizes is not None:
        return [int(u) for u in sizes]
    if not span:
        return []
    return [u for u in MIXED_SIZE_ROWS if span[0] <= u <= span[-1]]
BACKENDS = ("local", "ray")


# ------------------------------------------------------------------------------ shipping
def coverage_stats(result: Any, seeds: Sequence[int]) -> dict[str, Any]:
    """``{mean, ci95, residual_energy_ratio, seeds, per_seed}`` of an evaluation, as the cards
    hold it. ``per_seed`` (each seed's coverage, in ``seeds`` order) lets a later pairing on
    the same fields reuse the episodes instead of running them again."""
    seeds = list(seeds)
    values = [float(r.metrics["coverage_ratio"]) for r in result.records]
    mean, lo, hi = mean_ci(values)
    energy = [r.metrics["residual_energy_ratio"] for r in result.records]
    return {"mean": round(mean, 4), "ci95": [round(lo, 4), round(hi, 4)],
            "residual_energy_ratio": round(sum(energy) / len(energy), 4),
            "seeds": f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1))
            else seeds,
            "per_seed": values}


def measured_per_seed(stats: Mapping[str, Any] | None,
                      seeds: Sequence[int]) -> list[float] | None:
    """The per-seed coverages a card's ``coverage_stats`` block holds for exactly ``seeds``
    (same fields, same order), or None when it holds none or was measured elsewhere."""
    if not stats or not isinstance(stats.get("per_seed"), list):
        return None
    held = stats.get("seeds")
    held = parse_seeds(held) if isinstance(held, str) else list(held or [])
    values = stats["per_seed"]
    if list(held) != list(seeds) or len(values) != len(held):
        return None
    return [float(v) for v in values]


def eval_config(scenario: Mapping[str, Any]) -> ScenarioConfig:
    """The training scenario with the paper's reward: coverage never reads rewards, but the
    card's scenario is then the one a user evaluates in."""
    config = ScenarioConfig.from_dict(dict(scenario))
    return config.replace(rewards=type(config.rewards).paper())


def _read_run(run: Path) -> tuple[dict[str, Any], dict[str, Any], str | None]:
    try:
        record = yaml.safe_load((run / "config.yml").read_text())
        summary = yaml.safe_load((run / "summary.yml").read_text())
        ws_file = run / "warm_start.yml"
        ws = yaml.safe_load(ws_file.read_text()) if ws_file.exists() else None
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"run folder {str(run)!r}: {err}") from err
    warm = None
    if ws and ws.get("description"):  # e.g. expert iteration says what it did in its words
        warm = str(ws["description"])
    elif ws:
        rounds = ws.get("rounds") or []
        sizes = (ws.get("settings") or {}).get("n_uavs") or []
        at = f" at U = {', '.join(map(str, sizes))}" if sizes else ""
        warm = (f"dagger from {ws['teacher']} ({len(rounds)} rounds, "
                f"{sum(r.get('chunks', 0) for r in rounds[-1:])} trajectory chunks{at})")
    return record, summary, warm


def size_rows(zip_path: Path, config: ScenarioConfig, n_uavs: Sequence[int],
              size_seeds: str | Sequence[int] = SIZE_SEEDS,
              log: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """The card's per-swarm-size rows: the shipped policy (through ``load_policy``) and EPG
    on ``size_seeds`` of ``config`` at each U of ``n_uavs``."""
    rows = []
    seeds = parse_seeds(size_seeds)
    for n in n_uavs:
        cfg_n = config.replace(n_uavs=int(n))
        rows.append({"n_uavs": int(n),
                     "coverage": coverage_stats(evaluate(load_policy(zip_path, cfg_n), cfg_n,
                                                         seeds), seeds)["mean"],
                     "epg": coverage_stats(evaluate(make_scheduler("epg"), cfg_n, seeds),
                                           seeds)["mean"]})
        if log is not None:
            log(f"U={n}: {rows[-1]}")
    return rows


def add_size_rows(zip_path: str | Path, n_uavs: Sequence[int],
                  size_seeds: str | Sequence[int] = SIZE_SEEDS,
                  log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Measure a shipped policy at the swarm sizes ``n_uavs`` (its card's scenario otherwise)
    and rewrite its card with those rows (merged over the rows it has at other sizes,
    atomically); returns the card."""
    zip_path = Path(zip_path)
    card = read_card(zip_path)
    config = eval_config(card["scenario"]["config"])
    new = {row["n_uavs"]: row for row in size_rows(zip_path, config, n_uavs, size_seeds, log)}
    old = {row["n_uavs"]: row for row in card.get("coverage_by_n_uavs") or []}
    card["coverage_by_n_uavs"] = [{**old, **new}[n] for n in sorted({**old, **new})]
    write_card(zip_path.with_suffix(".json"), card)
    return card


def _train_sizes(record: dict[str, Any]) -> list[int] | None:
    """The mixed-U training sizes of a run (DAgger's or expert iteration's ``n_uavs``)."""
    for key in ("dagger", "expert_iteration"):
        sizes = (record.get(key) or {}).get("n_uavs")
        if sizes:
            return list(sizes)
    return None


def ship_run(run: str | Path, name: str, out: str | Path, *, model_file: str = "model.zip",
             eval_seeds: str | Sequence[int] = EVAL_SEEDS, n_uavs: Sequence[int] = (),
             size_seeds: str | Sequence[int] = SIZE_SEEDS, deterministic: bool | None = None,
             log: Callable[[str], None] | None = None,
             provenance: Mapping[str, Any] | None = None,
             command: str | None = None) -> dict[str, Any]:
    """Ship ``run/model_file`` as ``out/<name>.zip`` + ``out/<name>.json``; return the card.

    The policy and a card without measurements go to a temporary folder (so it is loadable
    without touching ``out``; a killed run leaves nothing in ``out``), it is evaluated from
    there through :func:`~uavsb3.schedulers.card.load_policy` beside EPG and greedy on
    ``eval_seeds`` (and at the swarm sizes ``n_uavs`` beside EPG on ``size_seeds``), and only
    then are the zip and the measured card written to ``out``, each atomically: an evaluation
    that fails leaves a policy already shipped under ``name`` as it was.

    :param run: a run folder (``config.yml``, ``summary.yml``, the model; ``warm_start.yml``
        when the run was warm-started; its ``wall_s`` already spans the warm start).
    :param deterministic: whether the card says argmax; None: argmax for DRQN (a Q-learner
        acts greedily), sampled actions for the actor-critic learners.
    :param log: called with one line per swarm-size row.
    :param provenance: the card's ``provenance`` (a recipe's: recipe, stage, parents by
        sha256, stages with their wall times; :mod:`uavsb3.training.recipes`).
    :param command: the card's ``command`` (default: the run's own, from ``config.yml``).
    :raises ValueError: a run folder without a readable ``config.yml`` / ``summary.yml``.
    """
    run, out = Path(run), Path(out)
    card = stage_card(run, model_file=model_file, deterministic=deterministic,
                      provenance=provenance, command=command)
    config = eval_config(card["scenario"]["config"])
    seeds = parse_seeds(eval_seeds)
    blob = (run / model_file).read_bytes()

    with tempfile.TemporaryDirectory(prefix=f"uavsb3-ship-{name}-") as scratch:
        staged = Path(scratch) / f"{name}.zip"
        atomic_write_bytes(staged, blob)
        write_card(staged.with_suffix(".json"), card)  # loadable, not yet measured
        policy = load_policy(staged, config)
        coverage = coverage_stats(evaluate(policy, config, seeds), seeds)
        # The baselines on the same fields and rules; local intent sharing only changes what
        # a UAV observes, and they act for every UAV at once.
        plain = config.replace(obs_intents=False)
        baselines = {method: coverage_stats(evaluate(make_scheduler(method), plain, seeds),
                                            seeds) for method in ("epg", "greedy")}
        rows = size_rows(staged, config, n_uavs, size_seeds, log)
    final = {**card, "coverage": coverage, "baselines": baselines}
    if rows:
        final["coverage_by_n_uavs"] = rows
    out.mkdir(parents=True, exist_ok=True)  # only now: a failed evaluation creates nothing
    atomic_write_bytes(out / f"{name}.zip", blob)
    write_card(out / f"{name}.json", final)
    return final


def stage_card(run: str | Path, *, model_file: str = "model.zip",
               deterministic: bool | None = None, provenance: Mapping[str, Any] | None = None,
               command: str | None = None) -> dict[str, Any]:
    """The card of ``run/model_file`` without measurements (``coverage`` and ``baselines``
    null): what :func:`ship_run` measures, and what a recipe's intermediate stage writes
    beside its policy so the next stage can load it through the card.

    :param deterministic: as in :func:`ship_run`.
    :param provenance: the card's ``provenance``, when a recipe built it.
    :param command: the card's ``command`` (default: the run's own).
    """
    run = Path(run)
    record, summary, warm = _read_run(run)
    wall = float(summary["wall_s"])
    config = eval_config(record["scenario"])
    if deterministic is None:
        deterministic = record["algo"] == "drqn"
    model = algo_class(record["algo"]).load(run / model_file, device="cpu")
    shown = command if command is not None else " ".join(str(p) for p in record["command"])
    card = card_for(model, config, preset=record.get("preset"), command=shown,
                    deterministic=deterministic, wall_time_s=round(wall, 1),
                    warm_start=warm, algo=record["algo"], train_n_uavs=_train_sizes(record))
    if provenance is not None:
        card["provenance"] = json.loads(json.dumps(dict(provenance)))  # plain JSON values
    return card


# ---------------------------------------------------------------------------------- jobs
#: The student each algorithm's policy is for the imitation recipe.
IMITATION_STUDENTS: dict[str, str] = {"a2c_lstm": "dual", "maskable_ppo": "mlp",
                                      "maskable_recurrent_ppo": "lstm"}
#: The file-name family of an imitation job's policy where it is not the algorithm's name
#: (the dual clone is the paper's policy, ``a2c_lstm-…``; the MLP student is its own family).
IMITATION_NAMES: dict[str, str] = {"maskable_ppo": "mlp_dagger"}
#: Algorithms a job may name: the RL recipe's and the imitation recipe's.
SHIPPABLE: tuple[str, ...] = tuple(dict.fromkeys([*TRAINABLE, *IMITATION_STUDENTS]))


@dataclass(frozen=True)
class ShipJob:
    """One policy to train and ship: ``algo`` on ``preset`` with ``k = charge_kj`` at U =
    ``n_uavs``, trained by ``recipe``, measured on ``eval_seeds`` (see :func:`ship_run`).

    :param timesteps: UAV-steps; None: the recipe's hyperparameters' ``n_timesteps``.
    :param horizon: slots per episode of the training and evaluation scenario (None: the
        preset's 1000).
    :param n_envs: physical training envs (None: the hyperparameters').
    :param sets: ``--set`` overrides (:func:`uavsb3.training.run.apply_sets`): hyperparameters,
        or ``scenario.<field>``.
    :param options: further keyword arguments of the recipe (for ``"rl"``: of ``train()``,
        e.g. ``warm_start="greedy"``).
    :param deterministic: whether the card says argmax (None: see :func:`ship_run`).
    :param runs_root: parent of the job's run folder (made absolute where the job is made, so
        a local Ray's workers write beside the caller).
    :param name: the policy's file stem; None: ``<algo>-<preset>-U<n>-k<k>``.
    """

    preset: str
    charge_kj: float
    algo: str
    recipe: str = "rl"
    timesteps: int | None = None
    seed: int = 500_000
    n_uavs: int = TRAIN_UAVS
    horizon: int | None = None
    n_envs: int | None = None
    sets: Mapping[str, Any] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    eval_seeds: tuple[int, ...] = EVAL_SEEDS
    size_n_uavs: tuple[int, ...] = ()
    size_seeds: tuple[int, ...] = SIZE_SEEDS
    deterministic: bool | None = None
    runs_root: str = "runs/ship"
    name: str | None = None

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            raise ValueError(f"preset: expected one of {sorted(PRESETS)}, got {self.preset!r}")
        if self.algo not in SHIPPABLE:
            raise ValueError(f"algo: expected one of {list(SHIPPABLE)}, got {self.algo!r}")
        if self.recipe not in RECIPES:
            raise ValueError(f"recipe: expected one of {sorted(RECIPES)}, got {self.recipe!r}")
        object.__setattr__(self, "charge_kj", float(self.charge_kj))
        object.__setattr__(self, "eval_seeds", tuple(parse_seeds(self.eval_seeds)))
        object.__setattr__(self, "size_seeds", tuple(parse_seeds(self.size_seeds)))
        object.__setattr__(self, "size_n_uavs", tuple(int(n) for n in self.size_n_uavs))
        object.__setattr__(self, "sets", dict(self.sets))
        object.__setattr__(self, "options", dict(self.options))
        object.__setattr__(self, "runs_root", str(Path(self.runs_root).absolute()))
        self.config()  # a bad k, U or horizon fails here, before any job runs

    @property
    def policy_name(self) -> str:
        """``<algo>-<preset>-U<n>-k<k>``; an imitation job is named by its student
        where :data:`IMITATION_NAMES` says (``mlp_dagger-…``) and, trained on fields of
        several U (``sets["n_uavs"]``), by their range (``U4-40``)."""
        if self.name:
            return self.name
        family = self.algo
        if self.recipe == "imitate":
            family = IMITATION_NAMES.get(self.algo, self.algo)
        sizes = [int(u) for u in self.sets.get("n_uavs") or []]
        span = f"U{min(sizes)}-{max(sizes)}" if sizes else f"U{self.n_uavs}"
        return f"{family}-{self.preset}-{span}-k{self.charge_kj:g}"

    def config(self) -> ScenarioConfig:
        """The training scenario (before the recipe's own scenario fields)."""
        changes: dict[str, Any] = {"n_uavs": self.n_uavs, "charge_kj": self.charge_kj}
        if self.horizon is not None:
            changes["horizon"] = self.horizon
        return ScenarioConfig.preset(self.preset, **changes)


#: A recipe trains ``job`` into the (new) run folder it is given and returns that folder.
Recipe = Callable[[ShipJob, Path], Path]


def recipe_hyperparams(algo: str) -> Path:
    """The package's recipe hyperparameter file of ``algo`` (``<algo>_recipe.yml``, else the
    algorithm's own ``<algo>.yml``)."""
    folder = resources.files("uavsb3").joinpath("hyperparams")
    for stem in (f"{algo}_recipe", algo):
        path = folder.joinpath(f"{stem}.yml")
        if path.is_file():
            return Path(str(path))
    raise ValueError(f"algo: no hyperparameter file for {algo!r}")


def _rl_recipe(job: ShipJob, run_dir: Path) -> Path:
    """RL from scratch: :func:`uavsb3.training.run.train` with the recipe hyperparameters."""
    hyperparams = recipe_hyperparams(job.algo)
    # The equivalent scripts/train.py command, recorded in config.yml and on the card.
    argv = ["scripts/train.py", "--algo", job.algo, "--preset", job.preset,
            "--n-uavs", str(job.n_uavs), "--charge-kj", f"{job.charge_kj:g}",
            "--hyperparams", f"uavsb3/hyperparams/{hyperparams.name}", "--seed", str(job.seed)]
    if job.timesteps is not None:
        argv += ["--timesteps", str(job.timesteps)]
    if job.n_envs is not None:
        argv += ["--n-envs", str(job.n_envs)]
    sets = dict(job.sets)
    if job.horizon is not None:
        argv += ["--set", f"scenario.horizon={job.horizon}"]
    for key, value in sets.items():
        argv += ["--set", f"{key}={json.dumps(value)}"]  # JSON values are YAML values
    for key, value in job.options.items():
        argv += [f"--{key.replace('_', '-')}", str(value)]
    return train(job.algo, job.config(), job.timesteps, job.seed, n_envs=job.n_envs,
                 hyperparams=hyperparams, preset=job.preset, run_dir=run_dir, sets=sets or None,
                 argv=argv + ["--no-progress"], **dict(job.options))


def _shown_path(path: Path) -> str:
    """``path`` as a card's command shows it: relative to the working directory when it lies
    below it (a shipped card names no machine's absolute paths), else as it is."""
    try:
        return str(Path(path).absolute().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def _imitate_recipe(job: ShipJob, run_dir: Path) -> Path:
    """DAgger from EPG (or ``options["teacher"]``) into the algorithm's student
    (:func:`uavsb3.training.imitation.imitate`, settings :data:`RECIPE_DAGGER` overridden by
    ``job.sets``); ``job.timesteps`` is not used (a clone is trained on labels)."""
    if job.algo not in IMITATION_STUDENTS:
        raise ValueError(f"algo: the imitation recipe trains {sorted(IMITATION_STUDENTS)}, "
                         f"got {job.algo!r}")
    student = IMITATION_STUDENTS[job.algo]
    teacher = str(job.options.get("teacher", "epg"))
    settings = {**recipe_dagger(student), **dict(job.sets)}
    argv = ["scripts/imitate.py", "--student", student, "--teacher", teacher, "--preset",
            job.preset, "--n-uavs", str(job.n_uavs), "--charge-kj", f"{job.charge_kj:g}",
            "--rounds", str(settings["rounds"]), "--n-envs", str(settings["n_envs"]),
            "--epochs-first", str(settings["epochs_first"]), "--epochs", str(settings["epochs"]),
            "--epoch-samples", str(settings["epoch_samples"]), "--seed", str(settings["seed"])]
    if settings.get("n_uavs"):
        argv += ["--train-n-uavs", *map(str, settings["n_uavs"])]
    config = job.config()
    return imitate(student, config, run_dir, teacher=teacher,
                   settings=DaggerSettings(**settings), preset=job.preset, seed=int(job.seed),
                   argv=argv + ["--out", _shown_path(run_dir)],
                   log=lambda line: print(f"[{job.policy_name}] {line}", flush=True))


def _dqfd_recipe(job: ShipJob, run_dir: Path) -> Path:
    """DRQN from EPG demonstrations (DQfD, Hester et al. 2018; :mod:`uavsb3.training.dqfd`):
    the ``"rl"`` recipe with ``--warm-start epg --hyperparams-entry dqfd`` of
    ``uavsb3/hyperparams/drqn_recipe.yml``; ``job.options`` may override either."""
    if job.algo != "drqn":
        raise ValueError(f"algo: the dqfd recipe trains drqn, got {job.algo!r}")
    options = {"warm_start": "epg", "hyperparams_entry": "dqfd", **dict(job.options)}
    return _rl_recipe(replace(job, options=options), run_dir)


def _dqfd_dagger_recipe(job: ShipJob, run_dir: Path) -> Path:
    """DRQN from EPG demonstrations (DQfD), then DAgger rounds on the DRQN's own states
    labelled by EPG (:mod:`uavsb3.training.dqfd`, ``dagger_*`` settings): the ``"rl"``
    recipe with ``--warm-start epg --hyperparams-entry dqfd_dagger`` of
    ``uavsb3/hyperparams/drqn_recipe.yml``; ``job.options`` may override either. The run's
    ``warm_start.yml`` description (the card's ``warm_start``) names the DAgger rounds
    (:func:`uavsb3.training.run.dqfd_description`)."""
    if job.algo != "drqn":
        raise ValueError(f"algo: the dqfd_dagger recipe trains drqn, got {job.algo!r}")
    options = {"warm_start": "epg", "hyperparams_entry": "dqfd_dagger", **dict(job.options)}
    return _rl_recipe(replace(job, options=options), run_dir)


#: Recipes by name: ``"rl"`` = :func:`uavsb3.training.run.train` with the recipe hyperparameters,
#: ``"imitate"`` = DAgger from EPG into the algorithm's student (a2c_lstm: the dual CNN-LSTM),
#: ``"dqfd"`` = DRQN pre-trained on EPG's demonstrations by DQfD, then RL with them,
#: ``"dqfd_dagger"`` = ``"dqfd"`` plus DAgger rounds (EPG labels on the DRQN's own states).
#: A new recipe goes here (imported from its module) to be a ``--recipe`` choice of the CLI.
RECIPES: dict[str, Recipe] = {"rl": _rl_recipe, "imitate": _imitate_recipe,
                              "dqfd": _dqfd_recipe, "dqfd_dagger": _dqfd_dagger_recipe}


def register_recipe(name: str, recipe: Recipe) -> Recipe:
    """Make ``recipe`` available as ``ShipJob(recipe=name)`` in this process (the Ray backend
    sends the function along with each job)."""
    if not name or not isinstance(name, str):
        raise ValueError(f"recipe name: expected a non-empty string, got {name!r}")
    RECIPES[name] = recipe
    return recipe


def run_ship_job(job: ShipJob, recipe: Recipe | None = None) -> dict[str, Any]:
    """Train ``job`` by its recipe and ship it into a temporary folder; return
    ``{"name", "zip": bytes, "card": dict, "run_dir", "host", "train_s", "ship_s"}`` (the
    caller writes the files: on Ray, the worker may be another machine).

    :param recipe: the recipe function; None: ``RECIPES[job.recipe]`` of this process.
    """
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_dir = Path(job.runs_root) / f"{job.policy_name}_{job.recipe}_s{job.seed}_{stamp}"
    t0 = time.perf_counter()
    run = (recipe or RECIPES[job.recipe])(job, run_dir)
    t1 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="uavsb3-ship-") as tmp:
        card = ship_run(run, job.policy_name, tmp, eval_seeds=job.eval_seeds,
                        n_uavs=job.size_n_uavs, size_seeds=job.size_seeds,
                        deterministic=job.deterministic)
        data = (Path(tmp) / f"{job.policy_name}.zip").read_bytes()
    return {"name": job.policy_name, "zip": data, "card": card, "run_dir": str(run),
            "host": platform.node(), "train_s": round(t1 - t0, 1),
            "ship_s": round(time.perf_counter() - t1, 1)}


def _write_shipped(result: dict[str, Any], out: Path) -> dict[str, Any]:
    """Write a job's zip then its card (each atomically); the result without the bytes."""
    zip_path = atomic_write_bytes(out / f"{result['name']}.zip", result["zip"])
    card_path = write_card(out / f"{result['name']}.json", result["card"])
    return {**{k: v for k, v in result.items() if k not in ("zip", "card")},
            "zip_path": str(zip_path), "card_path": str(card_path),
            "coverage": result["card"]["coverage"], "baselines": result["card"]["baselines"],
            "error": None}


def run_ship_jobs(jobs: Sequence[ShipJob], out: str | Path, backend: str = "local",
                  ray_address: str | None = None, cpus_per_job: float = 1,
                  on_result: Callable[[dict[str, Any]], None] | None = None
                  ) -> list[dict[str, Any]]:
    """Run ``jobs`` and write each policy as ``out/<name>.zip`` + ``out/<name>.json``.

    :param backend: ``"local"`` (here, one job after another) or ``"ray"`` (one Ray task per
        job; ``ray.init(address=ray_address)`` when Ray is not initialised yet: None is a local
        Ray, or the cluster ``RAY_ADDRESS`` names).
    :param cpus_per_job: Ray's ``num_cpus`` of each task (training uses one torch thread).
    :param on_result: called with each job's summary as it finishes.
    :returns: one summary per job, in order: ``name``, ``zip_path``, ``card_path``,
        ``coverage``, ``baselines``, ``run_dir``, ``host``, ``train_s``, ``ship_s``, and
        ``error`` (None, or the traceback of a job that failed; the others still run).
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {BACKENDS}, got {backend!r}")
    names = [job.policy_name for job in jobs]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ValueError(f"jobs: several jobs would ship the same policy name {dupes}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[int, dict[str, Any]] = {}

    def finish(i: int, result: dict[str, Any] | None, error: str | None) -> None:
        summary = (_write_shipped(result, out) if error is None
                   else {"name": names[i], "error": error})
        results[i] = summary
        if on_result is not None:
            on_result(summary)

    if backend == "local":
        for i, job in enumerate(jobs):
            try:
                result = run_ship_job(job, RECIPES[job.recipe])
            except Exception:  # reported in the summary; the others still run
                finish(i, None, traceback.format_exc())
            else:
                finish(i, result, None)
        return [results[i] for i in range(len(jobs))]

    try:
        import ray  # an optional extra: imported only for this backend
    except ImportError:
        raise ValueError("backend: 'ray' needs Ray (pip install 'uavsb3[ray]' or "
                         "pip install ray)") from None
    if not ray.is_initialized():
        ray.init(address=ray_address, ignore_reinit_error=True, log_to_driver=False)
    remote = ray.remote(num_cpus=cpus_per_job, max_retries=0)(run_ship_job)
    # Each job goes with its recipe function, resolved here, where it was registered.
    pending = {remote.remote(job, RECIPES[job.recipe]): i for i, job in enumerate(jobs)}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            i = pending.pop(ref)
            try:
                result = ray.get(ref)
            except Exception:  # a failed task: reported; the others still run
                finish(i, None, traceback.format_exc())
            else:
                finish(i, result, None)
    return [results[i] for i in range(len(jobs))]

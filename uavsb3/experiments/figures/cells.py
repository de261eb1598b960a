"""The paper's Fig. 2 / Fig. 3 sweep as independent cells, and the policies it evaluates.

A :class:`Cell` is one method on one scenario (figure -> preset, charging rate k, swarm size
U, horizon, seeds). :func:`run_cell` evaluates it through :func:`uavsb3.evaluate` (the
certified bound through :func:`uavsb3.coverage_upper_bound`, the code path of
``scripts/bound_table.py``) and returns a plain-JSON record; :func:`run_cells` runs a list of
cells locally or as Ray tasks, with a progress bar, keeping every finished cell in its own
cache file so that a crashed sweep resumes where it stopped. :func:`summarise`,
:func:`plot_figure` and :func:`figures_markdown` turn the records into ``results/fig2.csv``,
``results/fig2.png`` and ``results/figures.md`` (``scripts/reproduce.py``).

Learned methods are *families* (:data:`FAMILIES`): ``mlp_dagger`` (the MLP student cloned
from EPG by DAgger, cards with ``"algo": "maskable_ppo"``), ``mlp_exit`` (that student improved
by expert iteration, the rollout planner over the student as its teacher; same algo and policy
class, its card's ``warm_start`` says ``expert iteration from …``), ``dual_dagger`` (the
paper's dual CNN-LSTM distilled from that student, no RL; its cards say ``"algo":
"a2c_lstm"``, the model that holds it), ``dual_exit`` (the dual CNN-LSTM trained by DAgger
rounds from the rollout planner over the ``mlp_exit`` student; ``"algo": "a2c_lstm"`` too),
``a2c_lstm`` and ``drqn``. All are decentralised (each UAV acts on its own observation), so
all count for the paper's claims about learned policies; claim (b), about the paper's policy,
is counted for every family of the dual CNN-LSTM (:data:`PAPER_POLICY`). A family
is a card ``algo`` plus a file-name prefix; its policy for a cell is a *shipped* one, found by
:func:`~uavsb3.schedulers.card.find_policy` under this rule:

1. only the cards at the top of ``policies/`` count (``policies/compared/``, where a policy
   goes once compared away, is never globbed);
2. the card's ``algo`` is the family's, its file name is ``<prefix>-<preset>…``
   (``a2c_lstm-scratch-paper-uniform-…`` is therefore not the ``a2c_lstm`` row's policy),
   its ``scenario.preset`` and ``scenario.charge_kj`` are the figure's preset and the cell's
   k, and the policy fits the scenario;
3. of several such cards, one trained at the cell's U only comes first (the specialist:
   at U = 12 the U = 12 card), then a mixed-U card (``"train_n_uavs": [4, 8, …, 40]``) whose
   range (smallest to largest) covers the cell's U, then one trained at U = 12 only, then any
   other; ties by file name.

The policy is shared by all UAVs and its observation does not depend on U, so one policy
serves every U. Every cell's record names the file it used (``source``); without a fitting
policy the cell is recorded as skipped, with the reason; no number is made up.

The ``rollout`` row is a *complete-information* method, like EPG: the rollout scheduler
(:class:`~uavsb3.schedulers.rollout.RolloutScheduler`, one-step lookahead with base-policy
rollouts in copies of the simulator; :data:`ROLLOUT` its settings) over the ``mlp_dagger``
card that the MLP student's row uses in the same cell (loaded sampled; without one the cell
is skipped, "no shipped policy", as the learned rows are), its terminal value per kJ measured
on :data:`ROLLOUT` ``calib_seeds`` with :func:`~uavsb3.schedulers.rollout.battery_value_of`.
It reads the simulator, so it is a planner / teacher, never one of the learned decentralised
families: figures.md lists it among the complete-information methods
(:data:`COMPLETE_INFO`), outside claims (a), (b) and (c). It costs tens of times a learned
cell, so :func:`make_cells` makes its cells only at the U of ``rollout_uavs`` (default
U ≤ :data:`ROLLOUT_MAX_U`) and the k of ``rollout_rates`` (default all).
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_savefig, atomic_write_text, file_sha256
from uavsb3.evaluation import evaluate, mean_ci
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import find_policy, load_policy, load_shipped, policy_name_fits
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of

__all__ = ["Cell", "Family", "FAMILIES", "PAPER_POLICY", "METHODS", "FIGURES", "RATES", "UAVS",
           "make_cells", "run_cell", "run_cells", "COMPLETE_INFO", "ROLLOUT", "ROLLOUT_MAX_U",
           "make_rollout", "summarise", "write_csv", "plot_figure", "figures_markdown"]

#: Figure number -> scenario preset.
FIGURES: dict[int, str] = {2: "paper-uniform", 3: "paper-clustered"}
#: Charging rates k (kJ/slot) of panels (a)-(c).
RATES: tuple[float, ...] = (0.5, 1.0, 2.0)
#: Swarm sizes U of the x axis.
UAVS: tuple[int, ...] = tuple(range(4, 41, 4))


@dataclass(frozen=True)
class Family:
    """A learned method of the figures and which shipped cards are its policies.

    :ivar method: the method name (a key of :data:`METHODS`).
    :ivar label: its name in tables and plots.
    :ivar algo: the ``algo`` of its cards.
    :ivar prefix: the start of its policies' file names (``<prefix>-<preset>-U…-k<k>``).
    """

    method: str
    label: str
    algo: str
    prefix: str

    def find(self, config: ScenarioConfig, policies_dir: str | Path, preset: str
             ) -> Path | None:
        """The family's shipped policy for one cell (the module docstring's rule)."""
        return find_policy(self.algo, config, policies_dir, preset=preset, prefix=self.prefix)

    def owns(self, name: str, card: dict[str, Any]) -> bool:
        """Whether the policy ``name`` (file stem) with this card is one of the family's."""
        scenario = card.get("scenario") if isinstance(card.get("scenario"), dict) else {}
        return (str(card.get("algo")) == self.algo
                and policy_name_fits(name, self.prefix, scenario.get("preset")))


#: Learned method -> its family (the order of the table columns).
FAMILIES: dict[str, Family] = {f.method: f for f in (
    Family("mlp_dagger", "MLP student (DAgger)", "maskable_ppo", "mlp_dagger"),
    # the MLP student improved by expert iteration (the rollout planner over it as teacher)
    Family("mlp_exit", "MLP student (expert iteration)", "maskable_ppo", "mlp_exit"),
    # the paper's dual CNN-LSTM distilled from the MLP student, no RL (algo: its A2CLSTM model)
    Family("dual_dagger", "dual CNN-LSTM (DAgger)", "a2c_lstm", "dual_dagger"),
    # the dual CNN-LSTM by DAgger from the rollout planner over the mlp_exit student, no RL
    Family("dual_exit", "dual CNN-LSTM (expert iteration)", "a2c_lstm", "dual_exit"),
    Family("a2c_lstm", "A2CLSTM", "a2c_lstm", "a2c_lstm"),
    Family("drqn", "DRQN", "drqn", "drqn"),
)}
LEARNED = tuple(FAMILIES)
#: The learned families whose policy is the paper's dual CNN-LSTM (``DualEnergyCnnLstmPolicy``),
#: trained as in the paper (``a2c_lstm``, first: claim (b)'s headline line) or by imitation;
#: claim (b), about the paper's policy, is counted for each of them.
PAPER_POLICY: tuple[str, ...] = ("a2c_lstm", "dual_dagger", "dual_exit")
#: Method name -> label in tables and plots.
METHODS: dict[str, str] = {
    **{m: f.label for m, f in FAMILIES.items()}, "epg": "EPG",
    "epg-simultaneous": "EPG (simult.)",
    "rollout": "rollout over MLP student (complete info)",
    "greedy": "greedy", "serve": "always-SERVE",
    "bound": "upper bound",
}
#: The methods that read the simulator's state (planners / teachers, not decentralised
#: policies): listed apart in figures.md, never among the learned families' claims.
COMPLETE_INFO = ("epg", "epg-simultaneous", "rollout")
#: The rollout row's scheduler: the family whose card is its base policy (the cell's), the
#: :class:`~uavsb3.schedulers.rollout.RolloutScheduler` settings, and the seeds on which its
#: terminal value per kJ is measured (:func:`~uavsb3.schedulers.rollout.battery_value_of`).
ROLLOUT: dict[str, Any] = {"base": "mlp_dagger", "horizon": 20, "top_k": 4, "p_sure": 0.97,
                           "mode": "independent", "calib_seeds": [700, 701, 702, 703]}
#: :func:`make_cells` makes rollout cells at U ≤ this unless told which U.
ROLLOUT_MAX_U = 12
#: Bump when a cell's record format or evaluation changes: old cache files are then rerun.
CACHE_VERSION = 1


def _sha256(path: Path) -> str:

    return file_sha256(path)


# ---------------------------------------------------------------------------------- cells
@dataclass(frozen=True)
class Cell:
    """One method on one scenario of the sweep.

    :ivar figure: 2 (``paper-uniform``) or 3 (``paper-clustered``).
    :ivar method: a key of :data:`METHODS`.
    :ivar charge_kj: k.
    :ivar n_uavs: U.
    :ivar horizon: T.
    :ivar seeds: evaluation seeds (one env each; every method gets the same fields).
    :ivar policies_dir: where learned methods look for their shipped policy.
    """

    figure: int
    method: str
    charge_kj: float
    n_uavs: int
    horizon: int
    seeds: tuple[int, ...]
    policies_dir: str = "policies"

    def __post_init__(self) -> None:
        if self.figure not in FIGURES:
            raise ValueError(f"figure: expected one of {sorted(FIGURES)}, got {self.figure!r}")
        if self.method not in METHODS:
            raise ValueError(f"method: expected one of {list(METHODS)}, got {self.method!r}")
        if not self.seeds:
            raise ValueError("seeds: expected at least one seed")

    @property
    def preset(self) -> str:
        return FIGURES[self.figure]

    def config(self) -> ScenarioConfig:
        return ScenarioConfig.preset(self.preset, n_uavs=self.n_uavs,
                                     charge_kj=self.charge_kj, horizon=self.horizon)

    def key(self) -> str:
        """File-name-safe identity of the cell (method, k, U, T, seeds)."""
        seeds = ",".join(map(str, self.seeds))
        digest = hashlib.sha1(seeds.encode()).hexdigest()[:8]
        return (f"{self.method}_k{self.charge_kj:g}_U{self.n_uavs}_T{self.horizon}"
                f"_n{len(self.seeds)}-{digest}")

    def family(self) -> Family | None:
        """The family whose shipped card the cell uses: a learned method's own, the rollout
        row's base (:data:`ROLLOUT`); None for the other methods."""
        if self.method == "rollout":
            return FAMILIES[ROLLOUT["base"]]
        return FAMILIES.get(self.method)

    def policy(self) -> Path | None:
        """The shipped policy of a learned method, or the rollout row's base policy (the
        card its base family's row uses in this cell); None: none, or another method."""
        family = self.family()
        if family is None:
            return None
        return family.find(self.config(), self.policies_dir, self.preset)

    def fingerprint(self) -> dict[str, Any]:
        """What a cached record must match to be reused (the cell, plus the policy file;
        for the rollout row its settings too)."""
        fp: dict[str, Any] = {"version": CACHE_VERSION, **asdict(self)}
        fp["seeds"] = list(self.seeds)
        fp.pop("policies_dir")
        if self.method == "rollout":
            fp["rollout"] = json.loads(json.dumps(ROLLOUT))
        path = self.policy()
        fp["policy_sha256"] = None if path is None else _sha256(path)
        if path is not None:  # the card too: it says how the policy acts (argmax, sampled)
            card = path.with_suffix(".json")
            fp["card_sha256"] = _sha256(card) if card.exists() else None
        return fp


def rollout_runs(charge_kj: float, n_uavs: int, rollout_uavs: Sequence[int] | None = None,
                 rollout_rates: Sequence[float] | None = None) -> bool:
    """Whether :func:`make_cells` makes the rollout row's cell at (k, U): U among
    ``rollout_uavs`` (None: U ≤ :data:`ROLLOUT_MAX_U`) and k among ``rollout_rates`` (None:
    every k)."""
    u_ok = (n_uavs <= ROLLOUT_MAX_U if rollout_uavs is None
            else int(n_uavs) in {int(u) for u in rollout_uavs})
    k_ok = rollout_rates is None or any(math.isclose(float(charge_kj), float(k))
                                        for k in rollout_rates)
    return u_ok and k_ok


def make_cells(figure: int, *, rates: Sequence[float] = RATES, uavs: Sequence[int] = UAVS,
               methods: Sequence[str] = tuple(METHODS), seeds: Sequence[int] = range(5),
               horizon: int = 1000, policies_dir: str | Path = "policies",
               rollout_uavs: Sequence[int] | None = None,
               rollout_rates: Sequence[float] | None = None) -> list[Cell]:
    """Every (k, U, method) cell of one figure, k-major then U then method; the rollout
    row's only where :func:`rollout_runs` (default: U ≤ :data:`ROLLOUT_MAX_U`, every k)."""
    seeds = tuple(int(s) for s in seeds)
    return [Cell(int(figure), m, float(k), int(u), int(horizon), seeds, str(policies_dir))
            for k in rates for u in uavs for m in methods
            if m != "rollout" or rollout_runs(k, u, rollout_uavs, rollout_rates)]


def make_rollout(path: str | Path, config: ScenarioConfig
                 ) -> tuple[RolloutScheduler, dict[str, Any]]:
    """The rollout row's scheduler over the shipped policy ``path`` (loaded sampled) for
    ``config``, with :data:`ROLLOUT`'s settings and its terminal value per kJ measured on
    ``calib_seeds`` in ``config``; and those settings as a plain-JSON dict (``battery_value``
    included). A complete-information planner: it reads and copies the simulator."""
    base = load_policy(path, config, deterministic=False)
    seeds = [int(s) for s in ROLLOUT["calib_seeds"]]
    c = battery_value_of(base, observed_config(base, config), seeds)
    planner = RolloutScheduler(base, horizon=ROLLOUT["horizon"], top_k=ROLLOUT["top_k"],
                               p_sure=ROLLOUT["p_sure"], battery_value=c,
                               mode=ROLLOUT["mode"], name=f"rollout[{Path(path).stem}]")
    return planner, {**ROLLOUT, "base_policy": str(path), "battery_value": float(c)}


def _rollout_note(settings: dict[str, Any]) -> str:
    return (f"complete information (reads the simulator): rollout over "
            f"{Path(settings['base_policy']).stem} (sampled), H = {settings['horizon']}, "
            f"top {settings['top_k']}, p_sure {settings['p_sure']:g}, {settings['mode']}, "
            f"c = {settings['battery_value']:.3f} per kJ (seeds "
            f"{', '.join(map(str, settings['calib_seeds']))})")


def run_cell(cell: Cell) -> dict[str, Any]:
    """Evaluate one cell; a plain-JSON record with one entry per seed in ``episodes``.

    Learned methods without a fitting shipped policy give ``status = "skipped"`` and a
    ``note``; the bound gives per seed ``coverage_ratio`` = the certified bound of that
    seed's field (no residual energy).
    """
    import torch

    torch.set_num_threads(1)

    cfg = cell.config()
    start = time.perf_counter()
    rec: dict[str, Any] = {"cell": cell.key(), "fingerprint": cell.fingerprint(),
                           "figure": cell.figure, "preset": cell.preset,
                           "method": cell.method, "charge_kj": cell.charge_kj,
                           "n_uavs": cell.n_uavs, "horizon": cell.horizon,
                           "seeds": list(cell.seeds), "status": "ok", "note": "",
                           "source": "", "episodes": []}
    if cell.method == "bound":

        for s in cell.seeds:
            b = coverage_upper_bound(cfg, seed=int(s))
            rec["episodes"].append({"seed": int(s), "coverage_ratio": float(b.value),
                                    "optimal": bool(b.optimal)})
        rec["source"] = "uavsb3.coverage_upper_bound (proven, no time limit)"
    else:
        fam = cell.family()
        if fam is not None:
            path = cell.policy()
            if path is None:
                base = " (the rollout's base policy)" if cell.method == "rollout" else ""
                rec.update(status="skipped", note=(
                    f"no shipped policy: no {fam.label} card{base} (algo {fam.algo}, "
                    f"{fam.prefix}-{cell.preset}-…) in {cell.policies_dir}/ for "
                    f"{cell.preset}, k = {cell.charge_kj:g} that fits the scenario"))
                rec["seconds"] = time.perf_counter() - start
                return rec
            if cell.method == "rollout":
                scheduler, rec["rollout"] = make_rollout(path, cfg)
                rec["note"] = _rollout_note(rec["rollout"])
            else:
                scheduler = load_shipped(path, cfg)  # declares its card's observation options
            rec["source"] = str(path)
        else:

            scheduler = make_scheduler(cell.method)
            rec["source"] = repr(scheduler)
        result = evaluate(scheduler, cfg, list(cell.seeds))
        if cell.method == "rollout":
            stats, n = scheduler.stats, len(cell.seeds)
            rec["rollout"].update(rollouts_per_episode=stats.rollouts / n,
                                  share_changed=stats.changed / max(stats.decisions, 1))
        rec["episodes"] = [{"seed": r.seed, **{k: (float(v) if isinstance(v, float) else int(v))
                                               for k, v in r.metrics.items()}}
                           for r in result.records]
    rec["seconds"] = time.perf_counter() - start
    return rec


def _run_many(cells: Sequence[Cell]) -> list[dict[str, Any]]:
    """:func:`run_cell` on each cell, in one process (for the bound's shared cache)."""
    return [run_cell(c) for c in cells]


def _atomic_write_text(path: Path, text: str) -> None:

    atomic_write_text(path, text)


def _cached(cell: Cell, cache_dir: Path) -> dict[str, Any] | None:
    path = cache_dir / f"{cell.key()}.json"
    if not path.is_file():
        return None
    try:
        rec = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    # A skipped cell is cheap and may have a policy by now: always rerun it.
    if rec.get("status") != "ok" or rec.get("fingerprint") != cell.fingerprint():
        return None
    return rec


def run_cells(cells: Sequence[Cell], cache_dir: str | Path, backend: str = "local",
              progress: bool = True, ray_address: str | None = None,
              on_record: Callable[[dict[str, Any]], None] | None = None
              ) -> list[dict[str, Any]]:
    """Run the cells not yet in ``cache_dir`` and return every cell's record, in order.

    :param cells: from :func:`make_cells`.
    :param cache_dir: one ``<cell key>.json`` per finished cell, written atomically; cells
        whose file matches their fingerprint (same cell, same policy file) are not rerun.
    :param backend: ``"local"`` (this process, one cell at a time) or ``"ray"`` (one Ray
        task per cell; ``ray.init`` is called when Ray is not initialised yet).
    :param progress: a tqdm bar over the cells.
    :param ray_address: passed to ``ray.init(address=...)`` (None: a local Ray, or the one
        ``RAY_ADDRESS`` names).
    :param on_record: called with each record as it finishes (fresh or from the cache).
    """
    from tqdm.auto import tqdm

    if backend not in ("local", "ray"):
        raise ValueError(f"backend: expected 'local' or 'ray', got {backend!r}")
    cache = Path(cache_dir)
    cache.mkdir(parents=True, exist_ok=True)
    records: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for i, cell in enumerate(cells):
        rec = _cached(cell, cache)
        if rec is not None:
            rec["cached"] = True
            records[i] = rec
        else:
            todo.append(i)
    bar = tqdm(total=len(cells), initial=len(records), desc=f"cells ({backend})",
               unit="cell", disable=not progress)
    for i in sorted(records):
        if on_record is not None:
            on_record(records[i])

    def finish(i: int, rec: dict[str, Any]) -> None:
        if rec["status"] == "ok":
            _atomic_write_text(cache / f"{cells[i].key()}.json", json.dumps(rec, indent=1))
        rec["cached"] = False
        records[i] = rec
        bar.set_postfix_str(f"{cells[i].method} k={cells[i].charge_kj:g} "
                            f"U={cells[i].n_uavs} {rec['seconds']:.1f}s")
        bar.update(1)
        if on_record is not None:
            on_record(rec)

    try:
        if backend == "local":
            for i in todo:
                finish(i, run_cell(cells[i]))
        else:
            try:
                import ray
            except ImportError:
                raise ValueError("backend: 'ray' needs Ray (pip install 'uavsb3[ray]' or "
                                 "pip install ray)") from None
            if not ray.is_initialized():
                ray.init(address=ray_address, ignore_reinit_error=True,
                         log_to_driver=False)
            # One task per cell, except the bound: its cells share the F(n) tables of each
            # seed's demand map (an in-process cache), so they run together in one task.
            remote = ray.remote(num_cpus=1)(run_cell)
            remote_many = ray.remote(num_cpus=1)(_run_many)
            pending: dict[Any, list[int]] = {}
            bounds = [i for i in todo if cells[i].method == "bound"]
            if bounds:
                pending[remote_many.remote([cells[i] for i in bounds])] = bounds
            # The rollout's cells (the longest) are submitted first.
            for i in sorted(todo, key=lambda i: cells[i].method != "rollout"):
                if cells[i].method != "bound":
                    pending[remote.remote(cells[i])] = [i]
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                for ref in done:
                    idx = pending.pop(ref)
                    out = ray.get(ref)
                    for i, rec in zip(idx, out if len(idx) > 1 or isinstance(out, list)
                                      else [out], strict=True):
                        finish(i, rec)
    finally:
        bar.close()
    return [records[i] for i in range(len(cells))]


# ---------------------------------------------------------------------------------- tables
SUMMARY_METRICS = ("coverage_ratio", "residual_energy_ratio", "share_serve", "share_fly",
                   "share_charge", "share_rest", "charge_fail_count", "off_grid_count",
                   "no_energy_count")


def _bounds_by_seed(records: Sequence[dict[str, Any]]
                    ) -> dict[tuple[int, float, int], dict[int, float]]:
    """(figure, k, U) -> {seed: certified bound of that seed's field} from the bound cells."""
    out: dict[tuple[int, float, int], dict[int, float]] = {}
    for rec in records:
        if rec["method"] == "bound" and rec["status"] == "ok":
            key = (int(rec["figure"]), float(rec["charge_kj"]), int(rec["n_uavs"]))
            out[key] = {int(e["seed"]): float(e["coverage_ratio"]) for e in rec["episodes"]}
    return out


def _of_bound(rec: dict[str, Any], bounds: dict[tuple[int, float, int], dict[int, float]]
              ) -> tuple[float, float, float]:
    """Mean and 95 % interval over the seeds of coverage / the bound of the same field (NaN
    without a bound cell for every seed, and for the bound itself)."""
    nan = (float("nan"),) * 3
    per_seed = bounds.get((int(rec["figure"]), float(rec["charge_kj"]), int(rec["n_uavs"])))
    eps = rec.get("episodes") or []
    if rec["method"] == "bound" or not per_seed or not eps:
        return nan
    if any(per_seed.get(int(e["seed"]), 0.0) <= 0 for e in eps):
        return nan
    return mean_ci(e["coverage_ratio"] / per_seed[int(e["seed"])] for e in eps)


def summarise(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per record: mean and 95 % t-interval of coverage and residual energy over the
    seeds, of coverage / the certified bound of the same seed's field (``coverage_of_bound``,
    when the records hold the bound's cell), means of the shares and failure counts, the
    status and the source."""
    records = list(records)
    bounds = _bounds_by_seed(records)
    rows = []
    for rec in records:
        row: dict[str, Any] = {k: rec[k] for k in ("figure", "preset", "method", "charge_kj",
                                                     "n_uavs", "horizon")}
        row["label"] = METHODS[rec["method"]]
        row["n_seeds"] = len(rec["seeds"])
        row["seeds"] = " ".join(map(str, rec["seeds"]))
        row["status"] = rec["status"]
        eps = rec.get("episodes") or []
        for m in SUMMARY_METRICS:
            vals = [e[m] for e in eps if m in e]
            if m in ("coverage_ratio", "residual_energy_ratio"):
                if vals:
                    mean, lo, hi = mean_ci(vals)
                else:
                    mean = lo = hi = float("nan")
                row[f"{m}_mean"], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = mean, lo, hi
            else:
                row[m] = float(np.mean(vals)) if vals else float("nan")
        (row["coverage_of_bound_mean"], row["coverage_of_bound_ci_low"],
         row["coverage_of_bound_ci_high"]) = _of_bound(rec, bounds)
        row["seconds"] = float(rec.get("seconds", float("nan")))
        row["source"] = rec.get("source", "")
        row["note"] = rec.get("note", "")
        rows.append(row)
    return rows


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return v


def write_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Write summary (or episode) rows as CSV, atomically; NaN becomes an empty field."""
    import io

    path = Path(path)
    buf = io.StringIO()
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    writer = csv.DictWriter(buf, fieldnames=fields)
    writer.writeheader()
    writer.writerows({k: _fmt(r.get(k, "")) for k in fields} for r in rows)
    _atomic_write_text(path, buf.getvalue())
    return path


def episode_rows(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (record, seed) with every per-episode metric."""
    out = []
    for rec in records:
        for ep in rec.get("episodes") or []:
            out.append({"figure": rec["figure"], "preset": rec["preset"],
                        "method": rec["method"], "charge_kj": rec["charge_kj"],
                        "n_uavs": rec["n_uavs"], "horizon": rec["horizon"], **ep})
    return out


# ---------------------------------------------------------------------------------- plots
_STYLE = {
    "mlp_dagger": dict(color="tab:orange", marker="P"),
    "mlp_exit": dict(color="darkgoldenrod", marker="X", linestyle="--"),
    "dual_dagger": dict(color="tab:pink", marker="h"),
    "dual_exit": dict(color="darkmagenta", marker="p", linestyle="--"),
    "a2c_lstm": dict(color="tab:red", marker="o"),
    "drqn": dict(color="tab:blue", marker="s"),
    "epg": dict(color="tab:green", marker="^"),
    "epg-simultaneous": dict(color="tab:olive", marker="v", linestyle="--"),
    "rollout": dict(color="tab:brown", marker="*", linestyle="-."),
    "greedy": dict(color="tab:purple", marker="D", linestyle=":"),
    "serve": dict(color="tab:gray", marker="x", linestyle=":"),
    "bound": dict(color="black", marker="", linestyle="--"),
}


def plot_figure(rows: Sequence[dict[str, Any]], path: str | Path, figure: int,
                energy_k: float = 1.0, title_note: str = "") -> Path:
    """Panels (a)-(c): coverage vs U per k; (d): residual energy vs U at ``energy_k``.

    Lines are means over seeds, bands the 95 % t-intervals; skipped cells are absent (the
    legend says so).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r["status"] == "ok" and r["figure"] == figure]
    rates = sorted({r["charge_kj"] for r in rows if r["figure"] == figure})
    methods = [m for m in METHODS if any(r["method"] == m for r in rows)]
    missing: dict[str, set[float]] = {}
    for r in rows:
        if r["status"] != "ok" and r["figure"] == figure:
            missing.setdefault(METHODS[r["method"]], set()).add(float(r["charge_kj"]))
    skipped = [f"{name} (k = {', '.join(f'{k:g}' for k in sorted(ks))})"
               for name, ks in sorted(missing.items())]
    n_cov = max(1, len(rates[:3]))
    fig, axes = plt.subplots(1, n_cov + 1, figsize=(4.8 * (n_cov + 1), 4.4),
                             constrained_layout=True)
    letters = "abc"
    for j, k in enumerate(rates[:3]):
        ax = axes[j]
        _draw(ax, ok, methods, k, "coverage_ratio")
        ax.set_title(f"({letters[j]}) coverage, k = {k:g} kJ/slot")
        ax.set_xlabel("number of UAVs U")
        ax.set_ylabel("coverage ratio")
        ax.set_ylim(0, 1.02)
    ek = energy_k if energy_k in rates else (rates[len(rates) // 2] if rates else energy_k)
    ax = axes[n_cov]
    _draw(ax, ok, [m for m in methods if m != "bound"], ek, "residual_energy_ratio")
    ax.set_title(f"(d) residual energy, k = {ek:g} kJ/slot")
    ax.set_xlabel("number of UAVs U")
    ax.set_ylabel("residual energy ratio")
    ax.set_ylim(0, 1.02)
    uavs = sorted({int(r["n_uavs"]) for r in rows if r["figure"] == figure})
    for a in axes:
        a.set_xticks(uavs)
    # Legend entries from every panel (a learned method may have a policy only at some k).
    entries: dict[str, Any] = {}
    for a in axes:
        for handle, label in zip(*a.get_legend_handles_labels()):
            entries.setdefault(label, handle)
    labels, handles = list(entries), list(entries.values())
    if skipped:
        labels = [*labels, "no shipped policy: " + ", ".join(skipped)]
        handles = [*handles, plt.Line2D([], [], linestyle="none")]
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), 8 if n_cov >= 3 else 4),
               frameon=False)
    fig.suptitle(f"Fig. {figure} reproduction: {FIGURES[figure]}{title_note}")

    try:
        return atomic_savefig(fig, path, dpi=110)
    finally:
        plt.close(fig)


def _draw(ax: Any, rows: Sequence[dict[str, Any]], methods: Sequence[str], k: float,
          metric: str) -> None:
    for m in methods:
        pts = sorted((r["n_uavs"], r[f"{metric}_mean"], r[f"{metric}_ci_low"],
                      r[f"{metric}_ci_high"]) for r in rows
                     if r["method"] == m and math.isclose(r["charge_kj"], k))
        pts = [p for p in pts if not math.isnan(p[1])]
        if not pts:
            continue
        x, y, lo, hi = (np.array(v, dtype=float) for v in zip(*pts, strict=True))
        style = _STYLE.get(m, {})
        ax.plot(x, y, label=METHODS[m], markersize=4, **style)
        band = ~np.isnan(lo)
        if band.any():
            ax.fill_between(x[band], lo[band], hi[band], color=style.get("color"), alpha=0.15,
                            linewidth=0)
    ax.grid(alpha=0.3)


# ---------------------------------------------------------------------------------- report
def _table(rows: Sequence[dict[str, Any]]) -> dict[tuple[str, float, int], dict[str, Any]]:
    return {(r["method"], float(r["charge_kj"]), int(r["n_uavs"])): r for r in rows}


def _cmp(a: dict[str, Any] | None, b: dict[str, Any] | None, metric: str = "coverage_ratio"
         ) -> str | None:
    """'>' / '<' when a's 95 % interval lies above / below b's, '≈' when they overlap;
    None when either is missing."""
    if a is None or b is None or a["status"] != "ok" or b["status"] != "ok":
        return None
    am, alo, ahi = _stat(a, metric)
    bm, blo, bhi = _stat(b, metric)
    if math.isnan(am) or math.isnan(bm):
        return None
    if any(math.isnan(v) for v in (alo, ahi, blo, bhi)):
        return ">" if am > bm else "<" if am < bm else "≈"
    if alo > bhi:
        return ">"
    if ahi < blo:
        return "<"
    return "≈"


def _stat(r: dict[str, Any], metric: str) -> tuple[float, float, float]:
    """A row's mean and 95 % interval of ``metric`` (NaN where the row lacks it: a CSV
    written before the column existed)."""
    nan = float("nan")
    return tuple(float(r.get(f"{metric}_{part}", nan)) for part in ("mean", "ci_low",
                                                                   "ci_high"))


def _cell_text(r: dict[str, Any] | None, metric: str = "coverage_ratio") -> str:
    if r is None:
        return "—"
    if r["status"] != "ok":
        return "no shipped policy"
    m, lo, hi = _stat(r, metric)
    if math.isnan(m):
        return "—"
    return f"{m:.3f}" if math.isnan(lo) else f"{m:.3f} ± {(hi - lo) / 2:.3f}"


def _gap(bound: dict[str, Any] | None, r: dict[str, Any] | None) -> str:
    if bound is None or r is None or bound["status"] != "ok" or r["status"] != "ok":
        return "—"
    return f"{bound['coverage_ratio_mean'] - r['coverage_ratio_mean']:.3f}"


def _claims(figure: int, k: float, u: int) -> list[tuple[str, str, str, str]]:
    """The paper's claims (§VI, §VII) that apply to one cell, besides (a) and (b) (claims
    7.1 and 2.2, in :func:`_claims_ab`): (id, text, a, relation b)."""
    out = []
    if figure == 2:
        if k <= 0.5:
            out += [("2.1", "k = 0.5: EPG outperforms A2C", "epg", "a2c_lstm"),
                    ("2.1", "k = 0.5: EPG outperforms DRQN", "epg", "drqn")]
        elif u < 12:
            out += [("2.2'", "k ≥ 1, U < 12: EPG still ahead of A2C (implied)", "epg",
                     "a2c_lstm")]
    else:
        out += [("3.1", "clustered demand: A2C outperforms EPG (§VII)", "a2c_lstm", "epg")]
    return out


def _verdict(claim_a: str, claim_b: str, rel: str | None, weak: bool) -> str:
    if rel is None:
        return "cannot check"
    if weak:  # "a ≥ b": fails only when a is clearly below b
        return "holds" if rel in (">", "≈") else "does not hold"
    return "holds" if rel == ">" else ("not shown (CIs overlap)" if rel == "≈"
                                       else "does not hold")


def figures_markdown(tables: dict[int, list[dict[str, Any]]], command: str | dict[int, str],
                     wall_s: dict[int, float] | None = None) -> str:
    """``results/figures.md``: per figure and k, the coverage table, who wins each cell and
    the gap to the bound; the paper's claims (a) and (b) cell by cell for every learned
    family (:func:`_claims_ab`), its other claims cell by cell, and claim (c) across the two
    figures (:func:`_claim_c`).

    :param tables: figure -> its :func:`summarise` rows.
    :param command: the command that wrote the file, or figure -> the command that wrote
        its tables (named in the file's first lines).
    :param wall_s: figure -> the sum of its cells' seconds.
    """
    wall_s = wall_s or {}
    if isinstance(command, dict):
        command = ", ".join(f"`{command[f]}` (Fig. {f})" if command.get(f) else
                            f"a command not recorded (Fig. {f})" for f in sorted(tables))
    else:
        command = f"`{command}`"
    md = ["# Fig. 2 / Fig. 3 reproduction", "",
          f"Written by {command} (scripts/reproduce.py). Every coverage "
          "and energy number comes from `uavsb3.evaluate`, the bound from "
          "`uavsb3.coverage_upper_bound` (per seed's field, proven). Values are means over "
          "the seeds ± the half-width of the 95 % t-interval. A comparison `>`/`<` means the "
          "two intervals do not overlap; `≈` that they do; `–` that a cell is missing.", "",
          "Learned families (decentralised: each UAV acts on its own observation only): "
          + ", ".join(
              f"{f.label} (cards with algo `{f.algo}`, files `{f.prefix}-<preset>-…`)"
              for f in FAMILIES.values()) + "; each cell uses the shipped policy named in "
          "the list under its figure (uavsb3.experiments.figures: the rule for which card).",
          "",
          "Complete-information methods (they read the simulator's state: planners and "
          "teachers, not decentralised policies, so never among the learned families of the "
          "claims (a), (b), (c) or the \"best of the learned and EPG\" column; EPG is the "
          "paper's baseline): " + ", ".join(METHODS[m] for m in COMPLETE_INFO) + ". The "
          f"{METHODS['rollout']} row is `uavsb3.schedulers.rollout.RolloutScheduler` "
          f"(H = {ROLLOUT['horizon']}, top {ROLLOUT['top_k']}, p_sure {ROLLOUT['p_sure']:g}, "
          f"{ROLLOUT['mode']}, terminal value per kJ measured on seeds "
          f"{', '.join(map(str, ROLLOUT['calib_seeds']))}) over the "
          f"{FAMILIES[ROLLOUT['base']].label} card that row uses in the same cell, sampled; "
          "it runs only in the cells `--rollout-uavs` / `--rollout-rates` name (default "
          f"U ≤ {ROLLOUT_MAX_U}).", "",
          "The paper's §VI gives its results as plots only (no numbers), so its claims are "
          "checked as the qualitative statements it makes about them.", ""]
    for figure in sorted(tables):
        if tables[figure]:
            md += _figure_section(figure, tables[figure], wall_s.get(figure))
    if tables.get(2) and tables.get(3):
        md += _claim_c(_table(tables[2]), _table(tables[3]))
    return "\n".join(md) + "\n"


def _axes(rows: Sequence[dict[str, Any]]) -> tuple[list[str], list[float], list[int]]:
    """The methods (in :data:`METHODS` order), k values and U values of a figure's rows."""
    methods = [m for m in METHODS if any(r["method"] == m for r in rows)]
    return (methods, sorted({float(r["charge_kj"]) for r in rows}),
            sorted({int(r["n_uavs"]) for r in rows}))


def _figure_section(figure: int, rows: Sequence[dict[str, Any]], wall: float | None
                    ) -> list[str]:
    """One figure's part of figures.md."""
    t = _table(rows)
    methods, rates, uavs = _axes(rows)
    r0 = rows[0]
    md = [f"## Fig. {figure}: {FIGURES[figure]}", "",
          f"T = {r0['horizon']}, seeds {r0['seeds']}"
          + (f"; sweep wall time {wall:.0f} s (sum of the cells' own times)"
             if wall is not None else "") + ".", *_sources(rows), ""]
    checks: list[str] = []
    for k in rates:
        md += _coverage_table(t, methods, k, uavs)
        for u in uavs:
            for cid, text, a, b in _claims(figure, k, u):
                rel_ab = _cmp(t.get((a, k, u)), t.get((b, k, u)))
                checks.append(f"| {cid} | {k:g} | {u} | {text} | "
                              f"{METHODS[a]} {rel_ab or '?'} {METHODS[b]} | "
                              f"{_verdict(a, b, rel_ab, False)} |")
    md += _energy_table(t, methods, rates, uavs)
    md += _claims_ab(t, rates, uavs)
    if "rollout" in methods:
        md += _complete_info(t, rates, uavs)
    energy = _energy_claims(figure, t, rates, uavs)
    md += ["### The paper's other claims: summary", "",
           f"A2C and DRQN in these claims are the {_fam('a2c_lstm')} and {_fam('drqn')} rows "
           "(the paper's own training of its policy, and its DQN baseline).", "",
           "| claim | statement | holds | does not hold | not shown (CIs overlap) "
           "| cannot check |", "|---|---|---|---|---|---|",
           *_claim_summary([*checks, *energy]), "",
           "### The paper's other claims, cell by cell", "",
           "| claim | k | U | statement | ours | verdict |", "|---|---|---|---|---|---|",
           *checks, *energy, ""]
    return md


def _sources(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Which policy file each learned (family, k) used, at which U (and the rollout row's
    base policy); which were skipped."""
    used: dict[tuple[str, float, str], list[int]] = {}
    missing: dict[tuple[str, float], str] = {}
    for r in rows:
        if r["method"] not in (*LEARNED, "rollout"):
            continue
        if r["status"] == "ok":
            used.setdefault((r["method"], float(r["charge_kj"]), r["source"]), []).append(
                int(r["n_uavs"]))
        else:
            missing.setdefault((r["method"], float(r["charge_kj"])), r.get("note") or "")
    order = {m: i for i, m in enumerate(METHODS)}
    out = [f"- {METHODS[m]}, k = {k:g}: {'base policy ' if m == 'rollout' else ''}`{src}` "
           f"(U = {', '.join(map(str, sorted(us)))})"
           for (m, k, src), us in sorted(used.items(), key=lambda p: (order[p[0][0]], p[0][1:]))]
    out += [f"- {METHODS[m]}, k = {k:g}: **no shipped policy** (rows skipped)"
            for m, k in sorted(missing, key=lambda p: (order[p[0]], p[1]))]
    return out


def _coverage_table(t: dict, methods: Sequence[str], k: float, uavs: Sequence[int]
                    ) -> list[str]:
    """Coverage of every method at one k, the best of the learned families and EPG, and the
    bound's lead over it."""
    md = [f"### k = {k:g} kJ/slot: coverage ratio", "",
          "| U | " + " | ".join(METHODS[m] for m in methods)
          + " | best of the learned and EPG | bound − best |",
          "|---" * (len(methods) + 3) + "|"]
    for u in uavs:
        rivals = [(t.get((m, k, u)), m) for m in (*LEARNED, "epg")]
        rivals = [(r, m) for r, m in rivals if r is not None and r["status"] == "ok"]
        best = max(rivals, key=lambda p: p[0]["coverage_ratio_mean"], default=None)
        gap = _gap(t.get(("bound", k, u)), best[0] if best else None)
        md.append(f"| {u} | " + " | ".join(_cell_text(t.get((m, k, u))) for m in methods)
                  + f" | {METHODS[best[1]] if best else '—'} | {gap} |")
    return [*md, ""]


def _energy_table(t: dict, methods: Sequence[str], rates: Sequence[float],
                  uavs: Sequence[int]) -> list[str]:
    """Residual energy of every method but the bound, per (k, U)."""
    shown = [m for m in methods if m != "bound"]
    md = ["### Residual energy ratio", "",
          "| k | U | " + " | ".join(METHODS[m] for m in shown) + " |",
          "|---|---" + "|---" * len(shown) + "|"]
    md += [f"| {k:g} | {u} | " + " | ".join(
        _cell_text(t.get((m, k, u)), "residual_energy_ratio") for m in shown) + " |"
        for k in rates for u in uavs]
    return [*md, ""]


# ---------------------------------------------------------------------- claims (a)-(c)
#: The paper's claims checked cell by cell for every learned family.
CLAIM_A = "A2C-LSTM beats DRQN everywhere"
CLAIM_B = "A2C-LSTM matches or beats EPG from U = 12 when k ≥ 1"
CLAIM_C = "EPG degrades under clustered demand while the learners do not"
#: A family below this share of EPG's mean coverage is listed.
EPG_SHARE = 0.95
SKIP = "–"


def _symbol(a: dict[str, Any] | None, b: dict[str, Any] | None,
            metric: str = "coverage_ratio") -> str:
    """:func:`_cmp`'s ``>`` / ``<`` / ``≈``, or ``–`` when either cell is missing."""
    return _cmp(a, b, metric) or SKIP


def _in_b(k: float, u: int) -> bool:
    """Whether claim (b) speaks of the cell (k ≥ 1, U ≥ 12)."""
    return k >= 1 and u >= 12


def _count(symbols: Sequence[str], good: str) -> str:
    """'holds in n of m cells' (m: the cells not skipped; a symbol in ``good`` holds), with
    the other symbols' counts and the skipped cells."""
    ran = [s for s in symbols if s != SKIP]
    n = sum(s in good for s in ran)
    rest = [f"`{s}` in {ran.count(s)}" for s in (">", "≈", "<") if s not in good and s in ran]
    skipped = len(symbols) - len(ran)
    extra = ", ".join([*rest, *([f"{skipped} skipped"] if skipped else [])])
    return f"holds in {n} of {len(ran)} cells" + (f" ({extra})" if extra else "")


def _ratio(a: dict[str, Any] | None, b: dict[str, Any] | None) -> float | None:
    """a's mean coverage over b's (None when either is missing or b's is 0)."""
    if a is None or b is None or a["status"] != "ok" or b["status"] != "ok":
        return None
    am, bm = a["coverage_ratio_mean"], b["coverage_ratio_mean"]
    if math.isnan(am) or math.isnan(bm) or bm <= 0:
        return None
    return am / bm


def _why_missing(t: dict, methods: Sequence[str], rates: Sequence[float],
                 uavs: Sequence[int]) -> list[str]:
    """Why a ``–``: per method and k, the skipped cells' note, or "not run"."""
    out = []
    for m in methods:
        for k in rates:
            rows = [t.get((m, k, u)) for u in uavs]
            if all(r is not None and r["status"] == "ok" for r in rows):
                continue
            notes = {r.get("note") or "skipped" for r in rows if r is not None
                     and r["status"] != "ok"}
            why = "; ".join(sorted(notes)) if notes else "not run (not among the methods)"
            if notes and any(r is None for r in rows):
                why += "; some U not run"
            out.append(f"- {METHODS[m]}, k = {k:g}: {why}")
    return out


def _fam(method: str) -> str:
    """A family as figures.md names it: its label and its cards' file-name prefix."""
    return f"{METHODS[method]} (`{FAMILIES[method].prefix}-…`)"


def _claims_ab(t: dict, rates: Sequence[float], uavs: Sequence[int]) -> list[str]:
    """Claims (a) and (b) and every learned family against EPG: one row per (k, U), a
    symbol per comparison, the family's coverage over EPG's, count lines ((a): A2CLSTM
    against DRQN; (b): one line per family of the paper's dual CNN-LSTM,
    :data:`PAPER_POLICY`, that ran, A2CLSTM's always), the cells below :data:`EPG_SHARE` ×
    EPG and why a cell is skipped."""
    fams = [m for m in LEARNED if any(key[0] == m for key in t)]
    head = ["k", "U", "(a) A2CLSTM vs DRQN"]
    for m in fams:
        head += [f"{METHODS[m]} vs EPG", f"{METHODS[m]} / EPG"]
    md = ["### The paper's claims (a) and (b), cell by cell for every learned family", "",
          f"(a) \"{CLAIM_A}\" (§VII): the {_fam('a2c_lstm')} row against the "
          f"{_fam('drqn')} row in every cell. (b) \"{CLAIM_B}\" (§VI) speaks of the paper's "
          "policy, the dual CNN-LSTM, so it is counted against EPG in the cells with k ≥ 1 and "
          "U ≥ 12 for every learned family of that network, each on its own (b) line: "
          + ", ".join(_fam(m) for m in PAPER_POLICY)
          + f" ({METHODS[PAPER_POLICY[0]]} trained by A2C as in the paper, the others by "
          "imitation); the other families ("
          + ", ".join(_fam(m) for m in LEARNED if m not in PAPER_POLICY)
          + ") are other networks: here they have only their own lines against EPG. Every "
          "learned family is compared with EPG in every cell, with its mean coverage over EPG's "
          "(`F / EPG`). `>` / `<`: the first method's 95 % interval lies above / below the "
          "second's; `≈`: they overlap; `–`: a cell is missing (why: below).", "",
          "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    absent = [METHODS[m] for m in LEARNED if m not in fams]
    if absent:
        md[2:2] = ["Not run: " + ", ".join(absent) + ".", ""]
    sym_a: list[str] = []
    sym: dict[str, list[tuple[float, int, str, float | None]]] = {m: [] for m in fams}
    for k in rates:
        for u in uavs:
            epg = t.get(("epg", k, u))
            a = _symbol(t.get(("a2c_lstm", k, u)), t.get(("drqn", k, u)))
            sym_a.append(a)
            cells = [a]
            for m in fams:
                s, q = _symbol(t.get((m, k, u)), epg), _ratio(t.get((m, k, u)), epg)
                sym[m].append((k, u, s, q))
                cells += [s, "–" if q is None else f"{q:.3f}"]
            md.append(f"| {k:g} | {u} | " + " | ".join(cells) + " |")
    md += ["", f"- (a) \"{CLAIM_A}\" ({METHODS['a2c_lstm']} against {METHODS['drqn']}): "
           f"{_count(sym_a, '>')}."]
    for m in PAPER_POLICY:  # the A2C-trained dual's line even when not run; the others if run
        if m != PAPER_POLICY[0] and m not in fams:
            continue
        b_cells = [s for k, u, s, _ in sym.get(m, []) if _in_b(k, u)]
        md.append(f"- (b) \"{CLAIM_B}\" for {METHODS[m]}, in the cells with k ≥ 1 and "
                  f"U ≥ 12: {_count(b_cells, '>≈')}.")
    for m in fams:
        all_s = [s for _, _, s, _ in sym[m]]
        in_b = [s for k, u, s, _ in sym[m] if _in_b(k, u)]
        md.append(f"- {METHODS[m]} matches or beats EPG (`>` or `≈`): "
                  f"{_count(all_s, '>≈')}; in (b)'s cells (k ≥ 1, U ≥ 12): "
                  f"{_count(in_b, '>≈')}; beats EPG (`>`): {_count(all_s, '>')}.")
    md += ["", f"Cells where a learned family's mean coverage is below {EPG_SHARE:g} × "
           "EPG's:", ""]
    for m in fams:
        low = [f"k = {k:g}, U = {u} ({q:.3f})" for k, u, _, q in sym[m]
               if q is not None and q < EPG_SHARE]
        n = sum(q is not None for *_, q in sym[m])
        md.append(f"- {METHODS[m]}: " + ("; ".join(low) if low else "none")
                  + f" ({len(low)} of {n} cells)")
    why = _why_missing(t, [*fams, "epg"], rates, uavs)
    md += ["", "Skipped cells (`–`):" if why else "No cell skipped.", *why, ""]
    return md


def _complete_info(t: dict, rates: Sequence[float], uavs: Sequence[int]) -> list[str]:
    """The rollout row against EPG and against its base policy's row, in the cells where it
    ran: complete-information methods, apart from the learned families' claims."""
    base = ROLLOUT["base"]
    name, bname = METHODS["rollout"], METHODS[base]
    ran = [(k, u) for k in rates for u in uavs if t.get(("rollout", k, u)) is not None]
    md = ["### Complete-information methods: the rollout row (not among the learned "
          "families' claims)", "",
          f"{name}: a planner that reads and copies the simulator, like EPG, so it is no "
          "decentralised policy and is left out of claims (a), (b), (c) above. Against EPG "
          f"and against its base policy's row ({bname}), in the cells where it ran; "
          "symbols as above.", "",
          f"| k | U | {name} | vs EPG | / EPG | vs {bname} | / {bname} |",
          "|---|---|---|---|---|---|---|"]
    vs_epg, vs_base = [], []
    for k, u in ran:
        r, epg, b = t.get(("rollout", k, u)), t.get(("epg", k, u)), t.get((base, k, u))
        vs_epg.append(_symbol(r, epg))
        vs_base.append(_symbol(r, b))
        q_epg, q_base = _ratio(r, epg), _ratio(r, b)
        md.append(f"| {k:g} | {u} | {_cell_text(r)} | {vs_epg[-1]} | "
                  f"{'–' if q_epg is None else f'{q_epg:.3f}'} | {vs_base[-1]} | "
                  f"{'–' if q_base is None else f'{q_base:.3f}'} |")
    where = {k: [u for kk, u in ran if kk == k] for k in rates}
    md += ["", f"- {name} beats EPG (`>`): {_count(vs_epg, '>')}; beats {bname} (`>`): "
           f"{_count(vs_base, '>')}.",
           "- Ran at: " + "; ".join(f"k = {k:g}: U = {', '.join(map(str, us)) or 'none'}"
                                   for k, us in where.items())
           + " (`--rollout-uavs`, `--rollout-rates`); elsewhere its column is `—`.", ""]
    return md


def _claim_c(t2: dict, t3: dict) -> list[str]:
    """Claim (c): each method's coverage / bound in Fig. 3 against Fig. 2 at the same
    (k, U), with the counts on coverage / bound and on raw coverage."""
    keys = sorted({(k, u) for (_, k, u) in t3} & {(k, u) for (_, k, u) in t2})
    methods = ["epg", *(m for m in LEARNED if any((m, k, u) in t2 for k, u in keys))]
    lower = [q is not None and q < 1 for q in (
        _ratio(t3.get(("bound", k, u)), t2.get(("bound", k, u))) for k, u in keys)]
    head = ["k", "U"]
    for m in methods:
        head += [f"{METHODS[m]} fig2 → fig3", f"{METHODS[m]} fig3 vs fig2"]
    md = [f"## Claim (c): \"{CLAIM_C}\" (Fig. 3 against Fig. 2)", "",
          "Compared on **coverage / bound**: per seed, the method's coverage over the "
          "certified bound of the same field (mean ± half-width of the 95 % interval), not on "
          "raw coverage, because the clustered fields' bound is the lower one in "
          f"{sum(lower)} of the {len(keys)} (k, U) cells here, which lowers raw coverage for "
          "any method. `fig3 vs fig2`: `<` Fig. 3's interval lies below Fig. 2's (degrades), "
          "`>` above, `≈` they overlap, `–` a cell, its bound or its coverage / bound "
          "column (a CSV from before the column) is missing. EPG degrades "
          "where `<`; a learner does not where `>` or `≈`. The counts on raw coverage follow "
          "the table.", "", "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    sym: dict[str, list[str]] = {m: [] for m in methods}
    raw: dict[str, list[str]] = {m: [] for m in methods}
    for k, u in keys:
        cells = []
        for m in methods:
            a, b = t2.get((m, k, u)), t3.get((m, k, u))
            sym[m].append(_symbol(b, a, "coverage_of_bound"))
            raw[m].append(_symbol(b, a))
            cells += [f"{_cell_text(a, 'coverage_of_bound')} → "
                      f"{_cell_text(b, 'coverage_of_bound')}", sym[m][-1]]
        md.append(f"| {k:g} | {u} | " + " | ".join(cells) + " |")
    md.append("")
    for m in methods:
        good, what = ("<", "degrades (`<`)") if m == "epg" else (">≈", "does not degrade "
                                                                  "(`>` or `≈`)")
        md.append(f"- {METHODS[m]} {what}: on coverage / bound {_count(sym[m], good)}; on "
                  f"raw coverage {_count(raw[m], good)}.")
    for m in methods[1:]:
        pairs = [(e, s) for e, s in zip(sym["epg"], sym[m], strict=True) if SKIP not in (e, s)]
        n = sum(e == "<" and s in ">≈" for e, s in pairs)
        skipped = len(keys) - len(pairs)
        md.append(f"- (c) for {METHODS[m]} (EPG degrades and {METHODS[m]} does not, on "
                  f"coverage / bound): holds in {n} of {len(pairs)} cells"
                  + (f" ({skipped} skipped)" if skipped else "") + ".")
    return [*md, ""]


def _claim_summary(rows: Sequence[str]) -> list[str]:
    """Count the verdicts of the cell-by-cell claim rows per (claim, statement)."""
    counts: dict[tuple[str, str], dict[str, int]] = {}
    for row in rows:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        cid, statement, verdict = cells[0], cells[3], cells[-1]
        bucket = ("holds" if verdict == "holds" else "cannot check" if verdict ==
                  "cannot check" else "not shown" if verdict.startswith("not shown")
                  else "does not hold")
        c = counts.setdefault((cid, statement), {})
        c[bucket] = c.get(bucket, 0) + 1
    return [f"| {cid} | {st} | " + " | ".join(str(c.get(b, 0)) for b in (
        "holds", "does not hold", "not shown", "cannot check")) + " |"
        for (cid, st), c in counts.items()]


def _want(rel: str | None, want: str) -> str:
    """Verdict of a strict claim 'a {want} b' given the observed relation."""
    if rel is None:
        return "cannot check"
    if rel == want:
        return "holds"
    return "not shown (CIs overlap)" if rel == "≈" else "does not hold"


def _energy_claims(figure: int, t: dict, rates: Sequence[float], uavs: Sequence[int]
                   ) -> list[str]:
    out = []
    for k in rates:
        if figure == 2 and uavs:
            u = min(uavs)
            for m in ("a2c_lstm", "drqn"):
                rel = _cmp(t.get(("epg", k, u)), t.get((m, k, u)), "residual_energy_ratio")
                out.append(f"| 2.3 | {k:g} | {u} | small U: EPG has lower residual energy "
                           f"than {METHODS[m]} | EPG {rel or '?'} {METHODS[m]} | "
                           f"{_want(rel, '<')} |")
            lo, hi = t.get(("epg", k, min(uavs))), t.get(("epg", k, max(uavs)))
            rel = _cmp(hi, lo, "residual_energy_ratio")
            out.append(f"| 2.4 | {k:g} | {min(uavs)}→{max(uavs)} | EPG's residual energy rises "
                       f"with U (idle UAVs charge) | U={max(uavs)} {rel or '?'} U={min(uavs)} | "
                       f"{_want(rel, '>')} |")
        if figure == 3:
            for u in uavs:
                for m in ("a2c_lstm", "drqn"):
                    rel = _cmp(t.get(("epg", k, u)), t.get((m, k, u)), "residual_energy_ratio")
                    out.append(f"| 3.3 | {k:g} | {u} | EPG keeps more energy than "
                               f"{METHODS[m]} (charges too long) | EPG {rel or '?'} "
                               f"{METHODS[m]} | "
                               f"{_want(rel, '>')} |")
        for m in ("a2c_lstm", "drqn"):
            vals = [t.get((m, k, u)) for u in uavs]
            vals = [v["residual_energy_ratio_mean"] for v in vals
                    if v is not None and v["status"] == "ok"]
            spread = (max(vals) - min(vals)) if len(vals) >= 2 else None
            out.append(f"| {figure}.5 | {k:g} | all | {METHODS[m]}'s residual energy is "
                       f"consistent across U | range {spread:.3f} |"
                       if spread is not None else
                       f"| {figure}.5 | {k:g} | all | {METHODS[m]}'s residual energy is "
                       "consistent across U | ? | cannot check |")
            if spread is not None:
                out[-1] += " holds |" if spread <= 0.1 else " does not hold (range > 0.1) |"
    return out

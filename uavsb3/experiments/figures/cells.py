"""The sweep's cells, the learned families whose shipped cards they evaluate, and the cache.

A :class:`Cell` is one method on one scenario; :func:`run_cell` evaluates it and
:func:`run_cells` runs many, locally or as Ray tasks, each finished cell cached in its own file
(the package docstring, :mod:`uavsb3.experiments.figures`, has the rule for which card a cell
uses).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from uavsb3.core.config import ScenarioConfig
from uavsb3.core.io import atomic_write_text, file_sha256
from uavsb3.evaluation import evaluate
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.schedulers import make_scheduler
from uavsb3.schedulers.base import observed_config
from uavsb3.schedulers.card import find_policy, load_policy, load_shipped, policy_name_fits
from uavsb3.schedulers.manifest import MANIFEST_FILE, manifest_policy
from uavsb3.schedulers.rollout import RolloutScheduler, battery_value_of

__all__ = ["Cell", "Family", "FAMILIES", "LEARNED", "PAPER_POLICY", "METHODS", "FIGURES",
           "RATES", "UAVS", "COMPLETE_INFO", "ROLLOUT", "ROLLOUT_MAX_U", "CACHE_VERSION",
           "rollout_runs", "make_cells", "make_rollout", "run_cell", "run_cells", "cached_record"]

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
        """The family's shipped policy for one cell: the card ``<policies_dir>/manifest.yml``
        names for (family, preset, k, U), its zip checked against the manifest's sha256
        (:func:`~uavsb3.schedulers.manifest.manifest_policy`); in a folder without a
        manifest, the folder rule of the package docstring
        (:func:`~uavsb3.schedulers.card.find_policy`), which the shipped manifest was
        written from.

        :raises CardError: the manifest is malformed, or a zip it names is missing or holds
            other weights.
        """
        if (Path(policies_dir) / MANIFEST_FILE).is_file():
            return manifest_policy(self.method, preset, config.charge_kj, config.n_uavs,
                                   policies_dir)
        return find_policy(self.algo, config, policies_dir, preset=preset, prefix=self.prefix)

    def owns(self, name: str, card: dict[str, Any]) -> bool:
        """Whether the policy ``name`` (file stem) with this card is one of the family's."""
        scenario = card.get("scenario") if isinstance(card.get("scenario"), dict) else {}
        return (str(card.get("algo")) == self.algo
                and policy_name_fits(name, self.prefix, scenario.get("preset")))


#: Learned method -> its family (the order of the table columns).
FAMILIES: dict[str, Family] = {f.method: f for f in (
    Family("mlp_dagger", "MLP student (DAgger)", "maskable_ppo", "mlp_dagger"),
    # the MLP student improved by expert iteration (the rollout planner as its expert)
    Family("mlp_exit", "MLP student (expert iteration)", "maskable_ppo", "mlp_exit"),
    # the paper's dual CNN-LSTM distilled from the MLP student, no RL (algo: its A2CLSTM model)
    Family("dual_dagger", "dual CNN-LSTM (DAgger)", "a2c_lstm", "dual_dagger"),
    # the dual CNN-LSTM improved by expert iteration: the actor update on the rollout
    # advantages of the planner over the mlp_dagger student, with a KL term (update=advantage)
    Family("dual_exit", "dual CNN-LSTM (expert iteration)", "a2c_lstm", "dual_exit"),
    Family("a2c_lstm", "A2CLSTM", "a2c_lstm", "a2c_lstm"),
    Family("drqn", "DRQN", "drqn", "drqn"),
)}
LEARNED = tuple(FAMILIES)
#: The learned families whose policy is the paper's dual CNN-LSTM (``DualEnergyCnnLstmPolicy``),
#: trained as in the paper (``a2c_lstm``, first: claim (b)'s headline line), by imitation
#: (``dual_dagger``) or by expert iteration's actor update on the rollout advantages
#: (``dual_exit``); claim (b), about the paper's policy, is counted for each of them.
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


def cached_record(cell: Cell, cache_dir: str | Path) -> dict[str, Any] | None:
    """The cell's finished record in ``cache_dir`` (``<cell key>.json``), or None: no file, a
    broken one, a skipped cell, or a fingerprint that no longer matches (another policy)."""
    path = Path(cache_dir) / f"{cell.key()}.json"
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
        rec = cached_record(cell, cache)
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


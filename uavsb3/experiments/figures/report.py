"""``results/figures.md``: the coverage and energy tables and the paper's claims, cell by cell.

Every verdict is on the per-seed values (:mod:`.claims`): within a cell on the paired
differences of two methods on the same fields, across cells (claim (c), EPG's energy against
U) on the Welch interval of the difference of means. The per-seed values come with the
summary rows as episode rows (``episodes`` of :func:`figures_markdown`: the records'
episodes, or ``results/fig<N>_episodes.csv``); a row without them is ``–``, never compared
on its summary intervals.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from uavsb3.experiments.figures.cells import (
    COMPLETE_INFO,
    FAMILIES,
    FIGURES,
    LEARNED,
    METHODS,
    PAPER_POLICY,
    ROLLOUT,
    ROLLOUT_MAX_U,
)
from uavsb3.experiments.figures.claims import (
    CLAIM_A,
    CLAIM_B,
    CLAIM_C,
    EPG_SHARE,
    SKIP,
    Diff,
    aggregate_vs_epg,
    in_claim_b,
    paired,
    welch,
)

__all__ = ["figures_markdown", "per_seed_values"]

#: The per-seed metrics the verdicts use.
PER_SEED_METRICS = ("coverage_ratio", "residual_energy_ratio", "coverage_of_bound")
Key = tuple[str, float, int]


def per_seed_values(episodes: Iterable[dict[str, Any]]
                    ) -> dict[int, dict[Key, dict[str, dict[int, float]]]]:
    """figure -> (method, k, U) -> metric -> {seed: value}, from episode rows (one figure's
    or several; :func:`~.tables.episode_rows` or an episodes CSV read back). Coverage / bound
    per seed is the method's coverage over the bound of the same seed's field where the bound
    rows are among the episodes."""
    out: dict[int, dict[Key, dict[str, dict[int, float]]]] = {}
    for e in episodes:
        fig = int(e["figure"])
        key = (str(e["method"]), float(e["charge_kj"]), int(e["n_uavs"]))
        vals = out.setdefault(fig, {}).setdefault(key, {})
        for m in ("coverage_ratio", "residual_energy_ratio"):
            v = e.get(m)
            if v not in (None, ""):
                vals.setdefault(m, {})[int(e["seed"])] = float(v)
    for cells in out.values():
        for (method, k, u), vals in cells.items():
            bound = cells.get(("bound", k, u), {}).get("coverage_ratio", {})
            if method == "bound" or not bound:
                continue
            vals["coverage_of_bound"] = {s: c / bound[s] for s, c in
                                         vals.get("coverage_ratio", {}).items()
                                         if bound.get(s, 0.0) > 0}
    return out


def _table(rows: Sequence[dict[str, Any]],
           per_seed: dict[Key, dict[str, dict[int, float]]] | None = None
           ) -> dict[Key, dict[str, Any]]:
    """(method, k, U) -> the row, with its per-seed values under ``per_seed`` (from
    ``per_seed`` where given, else the row's own ``per_seed`` if it has one)."""
    out = {}
    for r in rows:
        key = (r["method"], float(r["charge_kj"]), int(r["n_uavs"]))
        if per_seed is not None:
            r = {**r, "per_seed": per_seed.get(key, {})}
        out[key] = r
    return out


def _ok(r: dict[str, Any] | None) -> bool:
    return r is not None and r["status"] == "ok"


def _diff(a: dict[str, Any] | None, b: dict[str, Any] | None,
          metric: str = "coverage_ratio") -> Diff | None:
    """The paired difference a − b of ``metric`` on the seeds both cells have (None: a cell
    missing or skipped, no per-seed values, fewer than 2 common seeds)."""
    if not _ok(a) or not _ok(b):
        return None
    return paired((a.get("per_seed") or {}).get(metric), (b.get("per_seed") or {}).get(metric))


def _welch(a: dict[str, Any] | None, b: dict[str, Any] | None,
           metric: str = "coverage_ratio") -> Diff | None:
    """mean(a) − mean(b) of ``metric`` over two cells' seeds with no field in common (the
    Welch interval)."""
    if not _ok(a) or not _ok(b):
        return None
    va, vb = ((r.get("per_seed") or {}).get(metric) for r in (a, b))
    return welch(list(va.values()), list(vb.values())) if va and vb else None


def _symbol(a: dict[str, Any] | None, b: dict[str, Any] | None,
            metric: str = "coverage_ratio") -> str:
    """``>`` / ``<`` where the paired 95 % interval of a − b excludes 0, ``≈`` where it
    contains it, ``–`` where no paired comparison can be made (:func:`_diff`)."""
    d = _diff(a, b, metric)
    return SKIP if d is None else d.symbol


def _shown(d: Diff | None, n: int | None = None) -> str:
    """A table cell: ``>`` / ``<``, or ``≈ [low, high]``; `` (n 3)`` where the comparison had
    other than the section's ``n`` pairs; ``–`` without one."""
    if d is None:
        return SKIP
    text = d.symbol if d.symbol != "≈" else f"≈ {d.interval()}"
    return text + (f" (n {d.n})" if n is not None and d.n != n else "")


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


def _ours(a: str, b: str, d: Diff | None) -> str:
    """The "ours" cell of a claim row: ``A > B (+0.050 [+0.020, +0.080], n 5)``."""
    return (f"{a} {d.symbol} {b} ({d.text()})" if d is not None
            else f"{a} ? {b} (no pairs: a cell skipped, missing or without per-seed values)")


def figures_markdown(tables: dict[int, list[dict[str, Any]]], command: str | dict[int, str],
                     wall_s: dict[int, float] | None = None,
                     episodes: Iterable[dict[str, Any]] | None = None,
                     rebuilt_by: str | None = None) -> str:
    """``results/figures.md``: per figure and k, the coverage table, who wins each cell and
    the gap to the bound; the paper's claims (a) and (b) cell by cell for every learned
    family (:func:`_claims_ab`) and its aggregate over the cells (:func:`_aggregate`), its
    other claims cell by cell, and claim (c) across the two figures (:func:`_claim_c`).

    :param tables: figure -> its :func:`summarise` rows.
    :param command: the command that wrote the file, or figure -> the command that wrote
        its tables (named in the file's first lines).
    :param wall_s: figure -> the sum of its cells' seconds.
    :param episodes: the per-seed episode rows of the figures (:func:`~.tables.episode_rows`
        or an episodes CSV; the bound's rows among them for coverage / bound), which every
        verdict is made on; None: rows that carry ``per_seed`` themselves, else no verdicts
        (``–``).
    :param rebuilt_by: the command that rebuilt the file from those tables without running
        them (named beside the ones that made the tables).
    """
    wall_s = wall_s or {}
    seeds = per_seed_values(episodes) if episodes is not None else None
    tabs = {f: _table(rows, None if seeds is None else seeds.get(f, {}))
            for f, rows in tables.items()}
    if isinstance(command, dict):
        command = ", ".join(f"`{command[f]}` (Fig. {f})" if command.get(f) else
                            f"a command not recorded (Fig. {f})" for f in sorted(tables))
    else:
        command = f"`{command}`"
    md = ["# Fig. 2 / Fig. 3 reproduction", "",
          f"Written by {command} (scripts/reproduce.py)"
          + (f"; rebuilt from their CSVs by `{rebuilt_by}`" if rebuilt_by else "")
          + ". Every coverage "
          "and energy number comes from `uavsb3.evaluate`, the bound from "
          "`uavsb3.coverage_upper_bound` (per seed's field, proven). Values are means over "
          "the seeds ± the half-width of the 95 % t-interval. Every method of a cell runs on the "
          "same fields (seed s is the same field for all), so a comparison of two methods in a "
          "cell is made on the paired per-seed differences (first minus second, e.g. a method "
          "minus EPG): `>` / `<` only where their 95 % t-interval excludes 0, `≈` where it "
          "contains 0, with the interval stated (`≈ [low, high]`), `–` where a cell is "
          "missing; n is the seeds of the figure unless a cell says `(n …)`. Comparisons "
          "across cells (Fig. 3 against Fig. 2, EPG at the largest U against the smallest) "
          "have no field in common and use the Welch interval of the difference of the "
          "means, under the same rule. Beside the cell-by-cell verdicts, the aggregate of "
          "Agarwal et al. 2021 (rliable): per learned family over the cells, the IQM of "
          "coverage / EPG's coverage on the same field and the probability of improvement "
          "over EPG, with stratified-bootstrap 95 % intervals (`scipy.stats.bootstrap`).", "",
          "Learned families (decentralised: each UAV acts on its own observation only): "
          + ", ".join(
              f"{f.label} (cards with algo `{f.algo}`, files `{f.prefix}-<preset>-…`)"
              for f in FAMILIES.values()) + "; each cell uses the shipped policy named in "
          "the list under its figure (the card `policies/manifest.yml` names for the cell; "
          "uavsb3.experiments.figures).",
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
            md += _figure_section(figure, tables[figure], tabs[figure], wall_s.get(figure))
    if tables.get(2) and tables.get(3):
        md += _claim_c(tabs[2], tabs[3])
    return "\n".join(md) + "\n"


def _axes(rows: Sequence[dict[str, Any]]) -> tuple[list[str], list[float], list[int]]:
    """The methods (in :data:`METHODS` order), k values and U values of a figure's rows."""
    methods = [m for m in METHODS if any(r["method"] == m for r in rows)]
    return (methods, sorted({float(r["charge_kj"]) for r in rows}),
            sorted({int(r["n_uavs"]) for r in rows}))


def _figure_section(figure: int, rows: Sequence[dict[str, Any]], t: dict[Key, dict[str, Any]],
                    wall: float | None) -> list[str]:
    """One figure's part of figures.md (``t``: its rows by cell, with their per-seed values)."""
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
                d = _diff(t.get((a, k, u)), t.get((b, k, u)))
                checks.append(f"| {cid} | {k:g} | {u} | {text} | "
                              f"{_ours(METHODS[a], METHODS[b], d)} | "
                              f"{_want(d, '>')} |")
    md += _energy_table(t, methods, rates, uavs)
    md += _claims_ab(t, rates, uavs)
    md += _aggregate(t, rates, uavs)
    if "rollout" in methods:
        md += _complete_info(t, rates, uavs)
    energy = _energy_claims(figure, t, rates, uavs)
    md += ["### The paper's other claims: summary", "",
           f"A2C and DRQN in these claims are the {_fam('a2c_lstm')} and {_fam('drqn')} rows "
           "(the paper's own training of its policy, and its DQN baseline).", "",
           "| claim | statement | holds | does not hold | not shown (interval contains 0) "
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
def _in_b(k: float, u: int) -> bool:
    """Whether claim (b) speaks of the cell (k ≥ 1, U ≥ 12)."""
    return in_claim_b(k, u)


def _n_seeds(t: dict[Key, dict[str, Any]]) -> int | None:
    """The seeds of a figure's cells (the n a paired comparison normally has)."""
    ns = [len(str(r.get("seeds", "")).split()) for r in t.values() if _ok(r)]
    return max(ns) if ns else None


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
    n = _n_seeds(t)
    head = ["k", "U", "(a) A2CLSTM vs DRQN"]
    for m in fams:
        head += [f"{METHODS[m]} vs EPG", f"{METHODS[m]} / EPG"]
    md = ["### The paper's claims (a) and (b), cell by cell for every learned family", "",
          f"(a) \"{CLAIM_A}\" (§VII): the {_fam('a2c_lstm')} row against the "
          f"{_fam('drqn')} row in every cell. (b) \"{CLAIM_B}\" (§VI) speaks of the paper's "
          "policy, the dual CNN-LSTM, so it is counted against EPG in the cells with k ≥ 1 and "
          "U ≥ 12 for every learned family of that network, each on its own (b) line: "
          + ", ".join(_fam(m) for m in PAPER_POLICY)
          + f" ({METHODS[PAPER_POLICY[0]]} trained by A2C as in the paper, "
          f"{METHODS['dual_dagger']} by imitation, {METHODS['dual_exit']} by expert "
          "iteration (the actor update on a lookahead planner's advantages); the other families ("
          + ", ".join(_fam(m) for m in LEARNED if m not in PAPER_POLICY)
          + ") are other networks: here they have only their own lines against EPG. Every "
          "learned family is compared with EPG in every cell, with its mean coverage over EPG's "
          "(`F / EPG`). `>` / `<`: the paired 95 % interval of the per-seed differences "
          "(first minus second) lies above / below 0; `≈ [low, high]`: it contains 0; `–`: "
          f"a cell is missing (why: below). n = {n} seeds a cell"
          " unless a cell says `(n …)`.", "",
          "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    absent = [METHODS[m] for m in LEARNED if m not in fams]
    if absent:
        md[2:2] = ["Not run: " + ", ".join(absent) + ".", ""]
    sym_a: list[str] = []
    sym: dict[str, list[tuple[float, int, str, float | None]]] = {m: [] for m in fams}
    for k in rates:
        for u in uavs:
            epg = t.get(("epg", k, u))
            d = _diff(t.get(("a2c_lstm", k, u)), t.get(("drqn", k, u)))
            sym_a.append(SKIP if d is None else d.symbol)
            cells = [_shown(d, n)]
            for m in fams:
                d, q = _diff(t.get((m, k, u)), epg), _ratio(t.get((m, k, u)), epg)
                sym[m].append((k, u, SKIP if d is None else d.symbol, q))
                cells += [_shown(d, n), "–" if q is None else f"{q:.3f}"]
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
        ran = sum(q is not None for *_, q in sym[m])
        md.append(f"- {METHODS[m]}: " + ("; ".join(low) if low else "none")
                  + f" ({len(low)} of {ran} cells)")
    why = _why_missing(t, [*fams, "epg"], rates, uavs)
    md += ["", "Skipped cells (`–`):" if why else "No cell skipped.", *why, ""]
    return md


def _aggregate(t: dict, rates: Sequence[float], uavs: Sequence[int]) -> list[str]:
    """Per learned family, over its cells with EPG: the IQM of per-seed coverage / EPG's and
    the probability of improvement over EPG with stratified-bootstrap 95 % intervals
    (:func:`~.claims.aggregate_vs_epg`), over every cell and over claim (b)'s."""
    fams = [m for m in LEARNED if any(key[0] == m for key in t)]
    md = ["### Aggregate over the cells: IQM and probability of improvement over EPG", "",
          "Per learned family, pooled over the cells where it and EPG ran (all of them, and "
          "claim (b)'s, k ≥ 1 and U ≥ 12), as Agarwal et al. 2021 (rliable) report RL "
          "results: the interquartile mean of the per-seed ratio coverage / EPG's coverage on "
          "the same field, and the probability of improvement P(F > EPG) (per cell, the share "
          "of (F seed, EPG seed) pairs where F covers more, ties one half, averaged over the "
          "cells); 95 % percentile intervals from 2000 stratified bootstrap resamples (each "
          "cell's seeds resampled on their own, a seed's two values together; "
          "`scipy.stats.bootstrap`, random state 0). IQM > 1 or P > 0.5 with the interval "
          "clear of it is an aggregate lead over EPG; neither says any one cell is.", "",
          "| family | cells | IQM of coverage / EPG [95 % CI] | P(F > EPG) [95 % CI] | "
          "(b)'s cells | IQM in (b)'s cells | P(F > EPG) in (b)'s cells |",
          "|---|---|---|---|---|---|---|"]
    for m in fams:
        texts = []
        for only_b in (False, True):
            cells = []
            for k in rates:
                for u in uavs:
                    if only_b and not _in_b(k, u):
                        continue
                    f, e = t.get((m, k, u)), t.get(("epg", k, u))
                    if not _ok(f) or not _ok(e):
                        continue
                    fv = (f.get("per_seed") or {}).get("coverage_ratio") or {}
                    ev = (e.get("per_seed") or {}).get("coverage_ratio") or {}
                    seeds = sorted(set(fv) & set(ev))
                    if seeds:
                        cells.append(([fv[s] for s in seeds], [ev[s] for s in seeds]))
            agg = aggregate_vs_epg(cells)
            if agg is None:
                texts += ["0", "–", "–"]
                continue
            texts += [f"{agg.cells} ({agg.runs} runs)",
                      f"{agg.iqm:.3f} [{agg.iqm_low:.3f}, {agg.iqm_high:.3f}]",
                      f"{agg.poi:.2f} [{agg.poi_low:.2f}, {agg.poi_high:.2f}]"]
        md.append(f"| {METHODS[m]} | " + " | ".join(texts) + " |")
    return [*md, ""]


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
          "symbols as above (paired per-seed differences).", "",
          f"| k | U | {name} | vs EPG | / EPG | vs {bname} | / {bname} |",
          "|---|---|---|---|---|---|---|"]
    vs_epg, vs_base = [], []
    n = _n_seeds(t)
    for k, u in ran:
        r, epg, b = t.get(("rollout", k, u)), t.get(("epg", k, u)), t.get((base, k, u))
        d_epg, d_base = _diff(r, epg), _diff(r, b)
        vs_epg.append(SKIP if d_epg is None else d_epg.symbol)
        vs_base.append(SKIP if d_base is None else d_base.symbol)
        q_epg, q_base = _ratio(r, epg), _ratio(r, b)
        md.append(f"| {k:g} | {u} | {_cell_text(r)} | {_shown(d_epg, n)} | "
                  f"{'–' if q_epg is None else f'{q_epg:.3f}'} | {_shown(d_base, n)} | "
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
          "any method. The two presets' fields differ, so no seed pairs them: `fig3 vs fig2` "
          "is the Welch 95 % interval of Fig. 3's mean coverage / bound minus Fig. 2's: `<` "
          "below 0 (degrades), `>` above, `≈ [low, high]` it contains 0, `–` a cell, its bound "
          "or its per-seed values are missing. EPG degrades "
          "where `<`; a learner does not where `>` or `≈`. The counts on raw coverage follow "
          "the table.", "", "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    sym: dict[str, list[str]] = {m: [] for m in methods}
    raw: dict[str, list[str]] = {m: [] for m in methods}
    for k, u in keys:
        cells = []
        for m in methods:
            a, b = t2.get((m, k, u)), t3.get((m, k, u))
            d, d_raw = _welch(b, a, "coverage_of_bound"), _welch(b, a)
            sym[m].append(SKIP if d is None else d.symbol)
            raw[m].append(SKIP if d_raw is None else d_raw.symbol)
            cells += [f"{_cell_text(a, 'coverage_of_bound')} → "
                      f"{_cell_text(b, 'coverage_of_bound')}", _shown(d)]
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


def _want(d: Diff | None, want: str) -> str:
    """Verdict of a strict claim 'a {want} b' from the interval of a − b."""
    if d is None:
        return "cannot check"
    if d.symbol == want:
        return "holds"
    return ("not shown (interval contains 0)" if d.symbol == "≈" else "does not hold")


def _energy_claims(figure: int, t: dict, rates: Sequence[float], uavs: Sequence[int]
                   ) -> list[str]:
    out = []
    for k in rates:
        if figure == 2 and uavs:
            u = min(uavs)
            for m in ("a2c_lstm", "drqn"):
                d = _diff(t.get(("epg", k, u)), t.get((m, k, u)), "residual_energy_ratio")
                out.append(f"| 2.3 | {k:g} | {u} | small U: EPG has lower residual energy "
                           f"than {METHODS[m]} | {_ours('EPG', METHODS[m], d)} | "
                           f"{_want(d, '<')} |")
            lo, hi = t.get(("epg", k, min(uavs))), t.get(("epg", k, max(uavs)))
            d = _welch(hi, lo, "residual_energy_ratio")
            out.append(f"| 2.4 | {k:g} | {min(uavs)}→{max(uavs)} | EPG's residual energy rises "
                       f"with U (idle UAVs charge) | "
                       f"{_ours(f'U={max(uavs)}', f'U={min(uavs)}', d)} | {_want(d, '>')} |")
        if figure == 3:
            for u in uavs:
                for m in ("a2c_lstm", "drqn"):
                    d = _diff(t.get(("epg", k, u)), t.get((m, k, u)), "residual_energy_ratio")
                    out.append(f"| 3.3 | {k:g} | {u} | EPG keeps more energy than "
                               f"{METHODS[m]} (charges too long) | "
                               f"{_ours('EPG', METHODS[m], d)} | {_want(d, '>')} |")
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

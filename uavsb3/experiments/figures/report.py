"""``results/figures.md``: the coverage and energy tables and the paper's claims, cell by cell."""

from __future__ import annotations

import math
from collections.abc import Sequence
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

__all__ = ["figures_markdown"]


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
          + f" ({METHODS[PAPER_POLICY[0]]} trained by A2C as in the paper, "
          f"{METHODS['dual_dagger']} by imitation, {METHODS['dual_exit']} by expert "
          "iteration (the actor update on a lookahead planner's advantages); the other families ("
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

"""Scoring and ranking hypotheses, and testing the best one.

:func:`score` counts the published cells a hypothesis reproduces to the printed digit; :func:`search`
scores every hypothesis of :func:`grid` and ranks them (:func:`rank_key`). The measurement options
outside the grid are tried around its best (:func:`ascend`) and in every combination on its top 10
(:func:`measurement_variants`). How sharply the data pick each property: :func:`neighbourhood` (one
property changed at a time) and :func:`split_half_check` (each half of the rows on its own). The
best hypothesis's blind predictions of the held-out rows: :func:`predictions`, :func:`validation`
and, across the best-ranked hypotheses, :func:`prediction_spread`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics.emulation import evaluate
from beetleleg_gen.forensics.hypotheses import (BASELINE, GRID_PROPERTIES, PROPERTIES, TRAJECTORY_PROPERTIES,
                                                Hypothesis, option_labelled)
from beetleleg_gen.forensics.matching import (COLUMNS, PREDICTED_TABLES, SCORED_TABLES, held_out_rows,
                                              printed_decimals, published_rows, rounded, rounds_to, row_fields,
                                              row_key)
from beetleleg_gen.thesis_data import ThesisRow, load_rows

__all__ = ["DEFAULT_BUDGET", "score", "rank_key", "grid", "search", "neighbourhood", "ascend", "measurement_variants",
           "best_per_table", "split_halves", "split_half_check", "prediction_spread", "predictions", "compared_rows",
           "validation"]

#: most hypotheses the grid searches by default (its full product: 6,912)
DEFAULT_BUDGET = 8000


def _tally(rows, results) -> tuple[dict, int, int, list]:
    """Matched cells and errors per table and column: (tallies, matches, cells, xtravel relative errors %)."""
    dec = printed_decimals()
    tables: dict = {}
    total = cells = 0
    rel_x = []
    for r, got in zip(rows, results):
        for c in COLUMNS:
            pv = getattr(r, c)
            if pv is None:
                continue
            ok = rounds_to(got[c], pv, dec[row_key(r)][c])
            d = tables.setdefault(r.table, {}).setdefault(c, {"m": 0, "err": [], "rel": []})
            d["m"] += ok
            e = got[c] - pv
            d["err"].append(abs(e) if math.isfinite(e) else math.inf)
            if pv != 0:
                d["rel"].append(abs(e / pv) * 100 if math.isfinite(e) else math.inf)
            if c == "xtravel_mm":
                rel_x.append(d["rel"][-1])
            total += ok
            cells += 1
    return tables, total, cells, rel_x


def _summary(d: dict, relative: bool = True) -> dict:
    out = {"matches": d["m"], "n": len(d["err"]), "median_abs": float(np.median(d["err"])),
           "worst_abs": float(np.max(d["err"]))}
    if relative:
        out["median_rel_pct"] = float(np.median(d["rel"])) if d["rel"] else math.nan
    return out


def score(hyp: Hypothesis, rows=None) -> dict:
    """Agreement of ``hyp`` with the published cells, per table and column.

    Returns
    -------
    dict
        ``name, matches`` (total), ``cells``, ``tables``: ``{table: {column: {matches, n, median_abs,
        worst_abs, median_rel_pct}}}``, ``median_rel_x_pct`` (all xtravel cells).
    """
    rows = published_rows() if rows is None else tuple(rows)
    tables, total, cells, rel_x = _tally(rows, evaluate(hyp, rows))
    summary = {t: {c: _summary(d) for c, d in cols.items()} for t, cols in tables.items()}
    return {"name": hyp.name, "matches": total, "cells": cells, "tables": summary,
            "median_rel_x_pct": float(np.median(rel_x)) if rel_x else math.nan}


def rank_key(s: dict):
    """Most matched cells first; ties: fewer changes from the text, smaller xtravel error, name."""
    changed = 0 if s["name"] == "text" else len(s["name"].split(" "))
    return (-s["matches"], changed, round(s["median_rel_x_pct"], 9), s["name"])


def grid(budget: int) -> tuple[list[Hypothesis], int]:
    """The hypotheses searched: the full product of :data:`GRID_PROPERTIES` when it fits ``budget``,
    else all with at most k properties changed from the text, k as large as fits. Returns (list, k or -1)."""
    if budget < 1:
        raise InputError(f"budget = {budget} must be >= 1")
    axes = [PROPERTIES[p] for p in GRID_PROPERTIES]
    everything = [BASELINE.with_(**{o.prop: o.value for o in combo}) for combo in itertools.product(*axes)]
    if len(everything) <= budget:
        return everything, -1
    by_k: dict[int, list[Hypothesis]] = {}
    for h in everything:
        by_k.setdefault(len(h.changed), []).append(h)
    chosen: list[Hypothesis] = []
    k = 0
    while k in by_k and len(chosen) + len(by_k[k]) <= budget:
        chosen += by_k[k]
        k += 1
    return chosen, k - 1


def _scored(h: Hypothesis) -> dict:
    return score(h) | {"hypothesis": h}


def search(budget: int = DEFAULT_BUDGET, progress=None) -> dict:
    """Score every hypothesis of :func:`grid`; ranked best first (``progress(done, total)`` as they are)."""
    hyps, k = grid(budget)
    scored = []
    for i, h in enumerate(hyps, 1):
        scored.append(_scored(h))
        if progress is not None and (i % 16 == 0 or i == len(hyps)):
            progress(i, len(hyps))
    scores = sorted(scored, key=rank_key)
    return {"ranked": scores, "searched": len(hyps), "max_changed": k}


def neighbourhood(best: Hypothesis, rows=None) -> dict:
    """For each property, ``best`` with each of its options: how sharply the data pick the value."""
    out = {}
    for prop, options in PROPERTIES.items():
        out[prop] = [score(h, rows) | {"value": o.label, "chosen": o.value == best.values[prop]}
                     for o in options for h in [best.with_(**{prop: o.value})] if h.problem() is None]
    return out


def ascend(best: Hypothesis) -> tuple[Hypothesis, dict]:
    """The measurement options not in the grid, tried around ``best`` by coordinate ascent.

    One :data:`TRAJECTORY_PROPERTIES` option at a time replaces ``best``'s when its neighbourhood ranks it
    higher, repeated until no single change helps (the record options interact). Returns the result and
    its :func:`neighbourhood`.
    """
    nb = neighbourhood(best)
    for _ in range(len(TRAJECTORY_PROPERTIES) + 1):
        changed = False
        for prop in TRAJECTORY_PROPERTIES:
            top = min(nb[prop], key=rank_key)
            if not top["chosen"]:
                best = best.with_(**{prop: option_labelled(prop, top["value"]).value})
                nb = neighbourhood(best)
                changed = True
        if not changed:
            break
    return best, nb


def measurement_variants(ranked: list[dict], top: int = 10) -> list[dict]:
    """The ``top`` best of ``ranked`` with every ``record_ms`` x ``record_stop`` x ``two_link_output``, scored.

    ``two_link_output`` acts on Table 6.1 only; without ``record_ms``, ``record_stop`` stays the text's and
    the text's output (the grid's own hypothesis) is left out, as are hypotheses no program could be.
    """
    return [_scored(h) for s in ranked[:top]
            for r in PROPERTIES["record_ms"] for w in PROPERTIES["record_stop"]
            for o in PROPERTIES["two_link_output"]
            if not (r.value is None and (not w.text or o.text))
            for h in [s["hypothesis"].with_(record_ms=r.value, record_stop=w.value, two_link_output=o.value)]
            if h.problem() is None]


def best_per_table(ranked: list[dict], top: int = 5) -> dict:
    """For each scored table, the ``top`` hypotheses that match most of its cells, named by what it sees.

    A two-link table does not see the three-link options (nor body vs hip: the same point there), a
    three-link table not ``two_link_output``; hypotheses equal in what a table sees are listed once.
    """
    per_table = {}
    for t in SCORED_TABLES:
        skip = ("three_link_model", "femur_g", "point") if t == "6.1" else ("two_link_output",)

        def tkey(sc, t=t):
            return (-sum(c["matches"] for c in sc["tables"][t].values()),) + rank_key(sc)
        seen, entries = set(), []
        for sc in sorted(ranked, key=tkey):
            name = " ".join(f"{o.prop}={o.label}" for o in sc["hypothesis"].changed if o.prop not in skip) or "text"
            if name in seen:
                continue
            seen.add(name)
            entries.append({"name": name, "matches": sum(c["matches"] for c in sc["tables"][t].values()),
                            "cells": sum(c["n"] for c in sc["tables"][t].values()),
                            "columns": {c: f"{d['matches']}/{d['n']}" for c, d in sc["tables"][t].items()}})
            if len(entries) == top:
                break
        per_table[t] = entries
    return per_table


def split_halves(rows=None) -> tuple[tuple[ThesisRow, ...], tuple[ThesisRow, ...]]:
    """The published rows in two halves: alternate rows of each table (deterministic)."""
    rows = published_rows() if rows is None else tuple(rows)
    a, b, seen = [], [], {}
    for r in rows:
        k = seen.get(r.table, 0)
        (a if k % 2 == 0 else b).append(r)
        seen[r.table] = k + 1
    return tuple(a), tuple(b)


def split_half_check(best: Hypothesis) -> list[dict]:
    """Each property of ``best`` chosen again on each half of the rows alone (:func:`split_halves`).

    For every property, the options are scored with all other properties as in ``best`` on the
    first and on the second half; an identified property is picked by both halves, each without
    seeing the other's rows. Returns one dict per property: ``prop, chosen, half_a, half_b`` (labels)
    and the matched cells of the chosen and runner-up options on each half.
    """
    halves = split_halves()
    out = []
    for prop in PROPERTIES:
        entry = {"prop": prop, "chosen": best.option(prop).label}
        for name, rows in zip(("half_a", "half_b"), halves):
            scored = neighbourhood(best, rows)[prop]
            top = min(scored, key=rank_key)
            chosen = next(e for e in scored if e["chosen"])
            others = [e for e in scored if e is not chosen]
            entry[name] = top["value"]
            entry[name + "_matches"] = chosen["matches"]
            entry[name + "_runner_up"] = max((e["matches"] for e in others), default=None)
            entry[name + "_cells"] = chosen["cells"]
        out.append(entry)
    return out


def prediction_spread(ranked: list[dict], top: int = 10) -> dict:
    """How much the held-out rows' predictions move across the best-ranked hypotheses.

    Takes the ``top`` best-ranked hypotheses that differ in something a three-link run sees
    (``two_link_output`` acts on Table 6.1 only) and runs every held-out row under each.

    Returns
    -------
    dict
        ``hypotheses`` (their names, best first) and ``rows``: one dict per held-out row with
        ``table, set, x_mm, y_mm, T2, t_f`` and ``{column}_min``, ``{column}_max`` for each column.
    """
    chosen, keys = [], set()
    for s in ranked:
        h = s["hypothesis"]
        key = h.with_(two_link_output=BASELINE.values["two_link_output"])
        if key not in keys:
            keys.add(key)
            chosen.append(h)
        if len(chosen) == top:
            break
    rows = held_out_rows()
    runs = [evaluate(h, rows) for h in chosen]
    out = []
    for i, r in enumerate(rows):
        d = row_fields(r)
        for c in COLUMNS:
            vals = [run[i][c] for run in runs]
            d[c + "_min"], d[c + "_max"] = rounded(float(min(vals))), rounded(float(max(vals)))
        out.append(d)
    return {"hypotheses": [h.name for h in chosen], "rows": out}


def predictions(hyp: Hypothesis) -> list[dict]:
    """``hyp`` run on every row of Tables 6.1, 7.1, 7.2, 7.3.

    ``withheld`` is True for the held-out rows: their results were withheld from the thesis text
    when the search chose ``hyp`` (see :func:`validation`).
    """
    rows = [r for t in PREDICTED_TABLES for r in load_rows(t)]
    res = evaluate(hyp, rows)
    return [row_fields(r) | {"withheld": r.held_out, **{c: rounded(g[c]) for c in COLUMNS}} for r, g in zip(rows, res)]


def compared_rows(rows, results) -> list[dict]:
    """One dict per row: its fields, each column's result (rounded), the printed value and whether it matches."""
    dec = printed_decimals()
    out = []
    for r, g in zip(rows, results):
        d = row_fields(r)
        for c in COLUMNS:
            pv = getattr(r, c)
            d.update({c: rounded(g[c]), "thesis_" + c: pv,
                      c + "_match": pv is not None and rounds_to(g[c], pv, dec[row_key(r)][c])})
        out.append(d)
    return out


def validation(hyp: Hypothesis) -> dict:
    """The blind predictions of ``hyp`` against the held-out rows, now printed, cell by cell.

    The search never scores these rows (:func:`published_rows` leaves them out), so this is a
    held-out test of the chosen hypothesis; the text-faithful models are scored beside it.

    Returns
    -------
    dict
        ``tables``: ``{table: {column: {matches, n, median_abs, worst_abs}}}`` for ``hyp`` and
        ``text`` the same for the text-faithful models; ``matches``/``cells`` totals of each; ``rows``:
        one dict per held-out row with the prediction, the printed value and ``{column}_match``.
    """
    rows = held_out_rows()
    dec = printed_decimals()
    out: dict = {"hypothesis": hyp.name}
    results = {}
    for tag, h in (("best", hyp), ("text", BASELINE)):
        results[tag] = evaluate(h, rows)
        tables, total, cells, _ = _tally(rows, results[tag])
        out[tag] = {"matches": total, "cells": cells,
                    "tables": {t: {c: _summary(d, relative=False) for c, d in cols.items()}
                               for t, cols in tables.items()}}
    out["rows"] = [d | {"printed_" + c: None if getattr(r, c) is None else f"{getattr(r, c):.{dec[row_key(r)][c]}f}"
                        for c in COLUMNS} for r, d in zip(rows, compared_rows(rows, results["best"]))]
    return out

"""The blind predictions as they were committed, scored against the held-out rows now printed.

``data/blind_predictions.json`` holds what the code committed before the thesis
text printed Tables 7.2 and 7.3 (t_f > 10) predicted for those rows, with the
commit it came from (:func:`load_blind`). :func:`blind_validation` scores those
stored numbers -- not a rerun -- cell by cell with the matching rule
(:func:`~beetleleg_gen.forensics.matching.rounds_to`, to the printed digits),
and says whether today's predictions of the same hypothesis are the same.

Examples
--------
>>> b = load_blind()
>>> b["commit"][:7], len(b["predictions"])
('db5c91a', 33)
>>> v = blind_validation()
>>> v["cells"] == sum(1 for r in held_out_rows() for c in COLUMNS if getattr(r, c) is not None)
True
"""

from __future__ import annotations

import json
from importlib import resources

from beetleleg_gen.forensics.matching import COLUMNS, held_out_rows, printed_decimals, rounds_to, row_key

__all__ = ["load_blind", "blind_validation", "BLIND_FILE"]

#: the file, in the package's data
BLIND_FILE = "blind_predictions.json"


def load_blind() -> dict:
    """The stored blind predictions: ``commit``, ``commit_date``, ``hypothesis``, ``predictions`` (one per row)."""
    text = resources.files("beetleleg_gen.data").joinpath(BLIND_FILE).read_text(encoding="utf-8")
    return json.loads(text)


def _key(d) -> tuple:
    return (d["table"], d["set"], float(d["T2"]), d["t_f"])


def blind_validation(current: list[dict] | None = None) -> dict:
    """The stored predictions against the printed held-out rows.

    Parameters
    ----------
    current : list of dict, optional
        Today's predictions (``predictions`` of the study) to compare with the stored ones.

    Returns
    -------
    dict
        ``commit``, ``hypothesis``, ``matches`` of ``cells``, per table and column ``{matches, n}``, the
        ``misses`` (table, set, T2, t_f, column, printed, predicted), and with ``current``:
        ``same_as_now`` (every stored cell equal to today's) and ``changed`` (those that are not).

    Raises
    ------
    ValueError
        A held-out row without a stored prediction (the file does not belong to these tables).
    """
    blind = load_blind()
    stored = {_key(p): p for p in blind["predictions"]}
    dec = printed_decimals()
    tables: dict = {}
    misses, matches, cells = [], 0, 0
    for r in held_out_rows():
        p = stored.get(row_key(r))
        if p is None:
            raise ValueError(f"{BLIND_FILE} has no prediction for Table {r.table} set {r.set} T2 {r.T2:g}")
        for c in COLUMNS:
            printed = getattr(r, c)
            if printed is None:
                continue
            ok = rounds_to(p[c], printed, dec[row_key(r)][c])
            t = tables.setdefault(r.table, {}).setdefault(c, {"matches": 0, "n": 0})
            t["n"] += 1
            t["matches"] += int(ok)
            cells += 1
            matches += int(ok)
            if not ok:
                misses.append({"table": r.table, "set": r.set, "T2": r.T2, "t_f": r.t_f, "column": c,
                               "printed": f"{printed:.{dec[row_key(r)][c]}f}", "predicted": p[c]})
    out = {"commit": blind["commit"], "commit_date": blind["commit_date"], "hypothesis": blind["hypothesis"],
           "matches": matches, "cells": cells, "tables": tables, "misses": misses}
    if current is not None:
        now = {_key(p): p for p in current}
        changed = [{"table": k[0], "set": k[1], "T2": k[2], "t_f": k[3], "column": c, "stored": p[c],
                    "now": now.get(k, {}).get(c)} for k, p in stored.items() for c in COLUMNS
                   if now.get(k, {}).get(c) != p[c]]
        out.update({"same_as_now": not changed, "changed": changed})
    return out

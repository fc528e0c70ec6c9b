"""The published cells and the rule that matches a value to one.

A value matches a printed ``52.6`` when it lies in ``[52.55, 52.65)`` (:func:`rounds_to`); the digits
of every cell come from the data file's text (:func:`printed_decimals`: ``9.0`` has one decimal, ``18``
none). The search scores only the rows that were public when it was built (:func:`published_rows`);
the rows printed later are its held-out test (:func:`held_out_rows`).

Examples
--------
>>> rounds_to(52.6049, 52.6, 1), rounds_to(52.65, 52.6, 1), rounds_to(52.55, 52.6, 1)
(True, False, True)
>>> rounded([1.23456789, float("nan")])
[1.234568, None]
"""

from __future__ import annotations

import functools
import importlib.resources
import math
import re

from beetleleg_gen.thesis_data import ThesisRow, load_rows

__all__ = ["SCORED_TABLES", "PREDICTED_TABLES", "COLUMNS", "rounds_to", "printed_decimals", "row_key",
           "row_fields", "cell_matches", "published_rows", "held_out_rows", "rounded"]

#: tables whose published rows are scored; tables predicted in ``predictions``
SCORED_TABLES = ("6.1", "7.1", "7.3")
PREDICTED_TABLES = ("6.1", "7.1", "7.2", "7.3")
#: the result columns of every table
COLUMNS = ("time_ms", "xtravel_mm", "ytravel_mm")


def rounds_to(value: float, printed: float, decimals: int) -> bool:
    """True when ``value`` rounds to ``printed`` shown with ``decimals`` decimals: ``[p - u/2, p + u/2)``.

    The value is first rounded to 9 decimals so that grid times such as
    ``52.65000000000001`` count as 52.65.
    """
    if value is None or not math.isfinite(value):
        return False
    half = 0.5 * 10.0 ** (-decimals)
    v = round(float(value), 9)
    return round(printed - half, 9) <= v < round(printed + half, 9)


@functools.lru_cache(maxsize=None)
def printed_decimals() -> dict:
    """Decimals printed in every published cell, from the data file's text (``9.0`` has 1, ``18`` has 0).

    Returns
    -------
    dict
        ``(table, set, T2, t_f) -> {column: decimals}``.
    """
    text = importlib.resources.files("beetleleg_gen").joinpath("data", "thesis_tables.toml").read_text("utf-8")
    out = {}
    for block in re.split(r"^\[\[row\]\]\s*$", text, flags=re.M)[1:]:
        def field(k):
            m = re.search(rf"^\s*{k}\s*=\s*([^\s#]+)", block, re.M)
            return m.group(1) if m else None
        tf = field("t_f")
        key = (field("table").strip('"'), int(field("set")), float(field("T2")), None if tf is None else float(tf))
        out[key] = {c: (len(s.split(".")[1]) if "." in s else 0) for c in COLUMNS if (s := field(c)) is not None}
    return out


def row_key(r: ThesisRow) -> tuple:
    """The key of a row in :func:`printed_decimals`: ``(table, set, T2, t_f)``."""
    return (r.table, r.set, float(r.T2), r.t_f)


def row_fields(r: ThesisRow) -> dict:
    """The fields that name a row in the JSON output: ``table, set, x_mm, y_mm, T2, t_f``."""
    return {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f}


def cell_matches(value: float, r: ThesisRow, column: str) -> bool:
    """True when ``value`` reproduces row ``r``'s printed ``column`` to its printed digits (False: none printed)."""
    printed = getattr(r, column)
    return printed is not None and rounds_to(value, printed, printed_decimals()[row_key(r)][column])


@functools.lru_cache(maxsize=None)
def published_rows() -> tuple[ThesisRow, ...]:
    """The rows the search scores: the tables' rows public when it was built (not the held-out ones)."""
    return tuple(r for t in SCORED_TABLES for r in load_rows(t) if not r.held_out)


def held_out_rows() -> list[ThesisRow]:
    """The held-out validation rows (Tables 7.2 and 7.3, printed since 2026-12-15), in table order."""
    return [r for t in PREDICTED_TABLES for r in load_rows(t) if r.held_out]


def rounded(x, nd: int = 6):
    """``x`` with every float rounded to ``nd`` decimals (non-finite: ``None``), through dicts and lists."""
    if isinstance(x, float):
        return None if not math.isfinite(x) else round(x, nd) + 0.0
    if isinstance(x, dict):
        return {k: rounded(v, nd) for k, v in x.items()}
    if isinstance(x, list):
        return [rounded(v, nd) for v in x]
    return x

"""The thesis's published result tables, as data.

Loads ``beetleleg_gen/data/thesis_tables.toml``: the rows of Tables 6.1
(two-link model), 7.1, 7.2 and 7.3 (three-link model) of Mallysetty (1992),
transcribed from the OCR text of the thesis, one row per (table, set, T2,
t_f). The file's header comment gives the units (mm, ms, and g*cm^2/s^2 for
the torques) and the thesis line of every table.

The results of Table 7.2 (sets 10-17) and of Table 7.3 for t_f = 20..100
were withheld from the thesis text until 2026-12-15 as held-out validation
cases; they are printed since. Those rows carry ``held_out=True``: the
forensic search chose its hypothesis without them and checks its blind
predictions against them.

The file is validated on load: an unknown field, a missing input or result
field or a badly typed value raises ``ValueError`` naming the row and the
field.

This module needs only the standard library (``tomllib``).

Examples
--------
>>> from beetleleg_gen.thesis_data import load_rows, positions, published
>>> rows = load_rows("6.1")
>>> len(rows), positions("6.1")[:2]
(34, [(6.0, 8.0), (6.0, 10.0)])
>>> r = rows[2]
>>> (r.set, r.T2, r.time_ms, r.xtravel_mm, r.ytravel_mm)
(1, 1450.0, 52.6, 12.3, 0.2)
>>> sum(r.held_out for r in load_rows("7.2")), sum(published(r) for r in load_rows("7.2"))
(28, 28)
"""

from __future__ import annotations

import functools
import importlib.resources
from dataclasses import dataclass

import tomllib as _toml

__all__ = ["ThesisRow", "load_rows", "positions", "published"]

_PACKAGE = "beetleleg_gen"
_RESOURCE = ("data", "thesis_tables.toml")

_TABLES = ("6.1", "7.1", "7.2", "7.3")
_MODELS = ("two-link", "three-link")
_INPUTS = ("table", "set", "model", "x_mm", "y_mm", "T2", "line")
_RESULTS = ("time_ms", "xtravel_mm", "ytravel_mm")
_OPTIONAL = ("t_f", "held_out", "doubtful", "note")
_FIELDS = _INPUTS + _RESULTS + _OPTIONAL
_TABLE_FIELDS = ("title", "line", "header_line", "model", "columns_printed")


@dataclass(frozen=True)
class ThesisRow:
    """One row of a thesis result table: one run of the simulation.

    Parameters
    ----------
    table : str
        ``"6.1"``, ``"7.1"``, ``"7.2"`` or ``"7.3"``.
    set : int
        The thesis's set number (initial position). Table 7.3 prints none;
        its rows use set 1, the (6, 8) position.
    model : str
        ``"two-link"`` (Table 6.1) or ``"three-link"``.
    x_mm, y_mm : float
        Initial position of the centre of mass relative to the foot, mm.
    T2 : float
        Torque at joint 2, g*cm^2/s^2 (dyne*cm).
    t_f : float or None
        Friction torque at joint 3, g*cm^2/s^2; ``None`` for the two-link
        model.
    time_ms : float or None
        Time of travel, ms; ``None`` when not printed.
    xtravel_mm, ytravel_mm : float or None
        Travel of the centre of mass in x and y, mm; ``None`` when not printed.
    held_out : bool
        True for a held-out validation row: its results were withheld from
        the thesis text until 2026-12-15, so the forensic search chose its
        hypothesis without them.
    doubtful : bool
        True when the transcription involved a choice the text does not
        settle (see `note`).
    line : int
        Line of ``thesis.txt`` holding this row (one OCR line per set).
    note : str or None
        Remark on an OCR-doubtful or odd cell.

    Examples
    --------
    >>> from beetleleg_gen.thesis_data import load_rows
    >>> row = load_rows("7.3")[0]
    >>> (row.x_mm, row.y_mm, row.T2, row.t_f, row.xtravel_mm)
    (6.0, 8.0, 1400.0, 10.0, 2.92)
    """

    table: str
    set: int
    model: str
    x_mm: float
    y_mm: float
    T2: float
    t_f: float | None
    time_ms: float | None
    xtravel_mm: float | None
    ytravel_mm: float | None
    held_out: bool
    doubtful: bool
    line: int
    note: str | None


def _where(i: int, raw: dict) -> str:
    """Short description of a raw row for error messages."""
    bits = [f"thesis_tables.toml row {i + 1}"]
    parts = [f"{k}={raw[k]!r}" for k in ("table", "set", "T2", "t_f") if k in raw]
    if parts:
        bits.append("(" + ", ".join(parts) + ")")
    return " ".join(bits)


def _is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_tables(tables: object) -> dict:
    if not isinstance(tables, dict):
        raise ValueError("thesis_tables.toml: missing [tables.*] sections")
    for name, meta in tables.items():
        if name not in _TABLES:
            raise ValueError(f"thesis_tables.toml [tables.{name!r}]: unknown table")
        for key in meta:
            if key not in _TABLE_FIELDS:
                raise ValueError(f"thesis_tables.toml [tables.{name!r}]: unknown field {key!r}")
        for key in ("title", "line", "model", "columns_printed"):
            if key not in meta:
                raise ValueError(f"thesis_tables.toml [tables.{name!r}]: missing field {key!r}")
        if meta["model"] not in _MODELS:
            raise ValueError(
                f"thesis_tables.toml [tables.{name!r}]: field 'model' is {meta['model']!r}, "
                f"expected one of {_MODELS}"
            )
    return tables


def _make_row(i: int, raw: dict, tables: dict) -> ThesisRow:
    where = _where(i, raw)

    def fail(field: str, problem: str) -> ValueError:
        return ValueError(f"{where}: field {field!r} {problem}")

    for key in raw:
        if key not in _FIELDS:
            raise fail(key, "is unknown")
    for key in _INPUTS:
        if key not in raw:
            raise fail(key, "is missing")

    table, model = raw["table"], raw["model"]
    if table not in tables:
        raise fail("table", f"is {table!r}, not one of the [tables.*] sections {sorted(tables)}")
    if model != tables[table]["model"]:
        raise fail("model", f"is {model!r} but table {table} is {tables[table]['model']!r}")
    for key in ("set", "line"):
        if not isinstance(raw[key], int) or isinstance(raw[key], bool):
            raise fail(key, f"must be an integer, got {raw[key]!r}")
    for key in ("x_mm", "y_mm", "T2", "t_f") + _RESULTS:
        if key in raw and not _is_number(raw[key]):
            raise fail(key, f"must be a number, got {raw[key]!r}")
    for key in ("held_out", "doubtful"):
        if key in raw and not isinstance(raw[key], bool):
            raise fail(key, f"must be true or false, got {raw[key]!r}")
    if "note" in raw and not isinstance(raw["note"], str):
        raise fail("note", f"must be a string, got {raw['note']!r}")

    if model == "three-link" and "t_f" not in raw:
        raise fail("t_f", "is missing (required for a three-link row)")
    if model == "two-link" and "t_f" in raw:
        raise fail("t_f", "is given for a two-link row (no joint 3)")

    for key in _RESULTS:
        if key not in raw and not raw.get("note"):
            raise fail(key, "is missing from a row with no note explaining why")

    def opt(key: str) -> float | None:
        return float(raw[key]) if key in raw else None

    return ThesisRow(
        table=table,
        set=raw["set"],
        model=model,
        x_mm=float(raw["x_mm"]),
        y_mm=float(raw["y_mm"]),
        T2=float(raw["T2"]),
        t_f=opt("t_f"),
        time_ms=opt("time_ms"),
        xtravel_mm=opt("xtravel_mm"),
        ytravel_mm=opt("ytravel_mm"),
        held_out=raw.get("held_out", False),
        doubtful=raw.get("doubtful", False),
        line=raw["line"],
        note=raw.get("note"),
    )


def _parse(text: str) -> tuple[ThesisRow, ...]:
    """Parse and validate the text of ``thesis_tables.toml``."""
    data = _toml.loads(text)
    for key in data:
        if key not in ("tables", "row"):
            raise ValueError(f"thesis_tables.toml: unknown top-level key {key!r}")
    tables = _check_tables(data.get("tables"))
    raw_rows = data.get("row", [])
    if not raw_rows:
        raise ValueError("thesis_tables.toml: no [[row]] entries")
    return tuple(_make_row(i, raw, tables) for i, raw in enumerate(raw_rows))


def _read_text() -> str:
    res = importlib.resources.files(_PACKAGE)
    for part in _RESOURCE:
        res = res.joinpath(part)
    return res.read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def _all_rows() -> tuple[ThesisRow, ...]:
    return _parse(_read_text())


def _check_table_name(table: str) -> None:
    if table not in _TABLES:
        raise ValueError(f"unknown table {table!r}; expected one of {_TABLES}")


def load_rows(table: str | None = None) -> list[ThesisRow]:
    """Rows of the thesis's result tables, in the thesis's order.

    Parameters
    ----------
    table : str, optional
        ``"6.1"``, ``"7.1"``, ``"7.2"`` or ``"7.3"``; all tables if omitted.

    Returns
    -------
    list of ThesisRow
        Ordered as printed: by table, then set, then T2 (and t_f for
        Table 7.3).

    Raises
    ------
    ValueError
        If `table` is not one of the four tables, or if the data file fails
        validation.

    Examples
    --------
    >>> from beetleleg_gen.thesis_data import load_rows
    >>> [r.T2 for r in load_rows("7.1") if r.set == 4]
    [1500.0, 1600.0, 1700.0, 1800.0]
    >>> len(load_rows())
    98
    """
    rows = _all_rows()
    if table is None:
        return list(rows)
    _check_table_name(table)
    return [r for r in rows if r.table == table]


def positions(table: str | None = None) -> list[tuple[float, float]]:
    """Unique initial positions ``(x_mm, y_mm)`` of a table, in order.

    Parameters
    ----------
    table : str, optional
        ``"6.1"``, ``"7.1"``, ``"7.2"`` or ``"7.3"``; all tables if omitted.

    Returns
    -------
    list of tuple of float
        Each position once, in the order of first appearance.

    Examples
    --------
    >>> from beetleleg_gen.thesis_data import positions
    >>> positions("7.2")[:3]
    [(4.0, 6.0), (4.0, 8.0), (4.0, 10.0)]
    """
    seen: dict[tuple[float, float], None] = {}
    for r in load_rows(table):
        seen.setdefault((r.x_mm, r.y_mm), None)
    return list(seen)


def published(row: ThesisRow) -> bool:
    """Whether the thesis publishes the results of `row`.

    Parameters
    ----------
    row : ThesisRow

    Returns
    -------
    bool
        True when the row has at least one printed result. Since 2026-12-15
        every row does (the held-out rows included); a row may still lack a
        cell the thesis does not print (Table 6.1, set 7, T2 = 1900 has no
        ytravel); its `note` says why.

    Examples
    --------
    >>> from beetleleg_gen.thesis_data import load_rows, published
    >>> [(r.t_f, published(r), r.held_out) for r in load_rows("7.3")][:2]
    [(10.0, True, False), (20.0, True, True)]
    """
    return any(getattr(row, c) is not None for c in _RESULTS)

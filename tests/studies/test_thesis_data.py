"""Pin the shape of the transcription of the thesis's result tables.

The data file is ``src/beetleleg_gen/data/thesis_tables.toml``; the loader is
``beetleleg_gen.thesis_data``. Counts and cells below were read off the OCR
text of the thesis (thesis.txt lines 600-611, 728-739, 741-751, 759-767).
"""

from __future__ import annotations

import ast
import dataclasses
import doctest
import itertools
import sys
import tomllib
from pathlib import Path

import pytest


from beetleleg_gen import thesis_data
from beetleleg_gen.thesis_data import ThesisRow, load_rows, positions, published
from tests.helpers import require_thesis

DATA = Path(thesis_data.__file__).resolve().parent / "data" / "thesis_tables.toml"


# Rows per set, counted from the OCR text (number of T2 values per set line).
ROWS_PER_SET = {
    "6.1": {1: 4, 2: 3, 3: 4, 4: 4, 5: 3, 6: 3, 7: 6, 8: 4, 9: 3},  # lines 601-609
    "7.1": {1: 4, 2: 3, 3: 3, 4: 4, 5: 4, 6: 3, 7: 3, 8: 3, 9: 3},  # lines 729-737
    "7.2": {10: 3, 11: 4, 12: 4, 13: 4, 14: 4, 15: 3, 16: 3, 17: 3},  # lines 742-749
    "7.3": {1: 6},  # lines 760-765
}
ROWS_PER_TABLE = {"6.1": 34, "7.1": 30, "7.2": 28, "7.3": 6}

# ch. 2.2: x in {6, 10, 14}, y in {8, 10, 12}; sets 1-9 in this order.
ORIGINAL = [(6.0, 8.0), (6.0, 10.0), (6.0, 12.0),
            (10.0, 8.0), (10.0, 10.0), (10.0, 12.0),
            (14.0, 8.0), (14.0, 10.0), (14.0, 12.0)]
# Table 7.2, lines 742-749, as printed.
ADDITIONAL = [(4.0, 6.0), (4.0, 8.0), (4.0, 10.0), (6.0, 6.0),
              (8.0, 6.0), (8.0, 8.0), (8.0, 10.0), (8.0, 12.0)]

# The one published row whose cell is not printed (Table 6.1 set 7 has 6 T2
# but only 5 ytravel values).
UNPAIRED = ("6.1", 7, 1900.0)

RESULTS = ("time_ms", "xtravel_mm", "ytravel_mm")


def _row(table, set_, T2, t_f=None):
    hits = [r for r in load_rows(table)
            if r.set == set_ and r.T2 == T2 and (t_f is None or r.t_f == t_f)]
    assert len(hits) == 1, (table, set_, T2, t_f, hits)
    return hits[0]


def _by_set(table):
    rows = load_rows(table)
    return {s: list(g) for s, g in itertools.groupby(rows, key=lambda r: r.set)}


# ---- shape -----------------------------------------------------------------

def test_rows_per_table():
    counts = {t: len(load_rows(t)) for t in ROWS_PER_TABLE}
    assert counts == ROWS_PER_TABLE
    assert len(load_rows()) == sum(ROWS_PER_TABLE.values()) == 98


@pytest.mark.parametrize("table", sorted(ROWS_PER_SET))
def test_rows_per_set(table):
    groups = _by_set(table)
    # groupby on the ordered rows: every set is contiguous and in order
    assert list(groups) == list(ROWS_PER_SET[table])
    assert {s: len(g) for s, g in groups.items()} == ROWS_PER_SET[table]


def test_models_and_friction():
    for r in load_rows("6.1"):
        assert r.model == "two-link" and r.t_f is None
    for t in ("7.1", "7.2"):
        for r in load_rows(t):
            assert r.model == "three-link" and r.t_f == 10.0  # ch. 5, line 347
    rows = load_rows("7.3")
    assert all(r.model == "three-link" and r.T2 == 1400.0 and r.set == 1 for r in rows)
    assert [r.t_f for r in rows] == [10.0, 20.0, 40.0, 60.0, 80.0, 100.0]


def test_published_rows_have_results():
    for r in load_rows():
        if not published(r):
            continue
        missing = [k for k in RESULTS if getattr(r, k) is None]
        if (r.table, r.set, r.T2) == UNPAIRED:
            assert missing == ["ytravel_mm"]
            assert r.doubtful and r.note and "ambiguous" in r.note
        else:
            assert missing == [], r


def test_held_out_rows_are_table_7_2_and_the_friction_rows_of_7_3():
    held = [r for r in load_rows() if r.held_out]
    assert all(published(r) for r in held)
    for r in held:
        assert all(getattr(r, k) is not None for k in RESULTS), r
    # exactly Table 7.2 and the t_f != 10 rows of Table 7.3 (withheld from the text until 2026-12-15)
    assert {(r.table, r.set, r.T2, r.t_f) for r in held} == (
        {(r.table, r.set, r.T2, r.t_f) for r in load_rows("7.2")}
        | {("7.3", 1, 1400.0, tf) for tf in (20.0, 40.0, 60.0, 80.0, 100.0)}
    )
    assert not any(r.held_out for t in ("6.1", "7.1") for r in load_rows(t))
    # the OCR's "6027" at t_f = 40 is kept as the printed 6.27, with a note
    r = _row("7.3", 1, 1400.0, t_f=40.0)
    assert r.xtravel_mm == 6.27 and "6027" in r.note


def test_positions():
    assert positions("6.1") == ORIGINAL
    assert positions("7.1") == ORIGINAL
    assert set(ORIGINAL) == set(itertools.product((6.0, 10.0, 14.0), (8.0, 10.0, 12.0)))
    assert positions("7.2") == ADDITIONAL
    assert positions("7.3") == [(6.0, 8.0)]
    allowed = set(ORIGINAL) | set(ADDITIONAL)
    assert all((r.x_mm, r.y_mm) in allowed for r in load_rows())
    # set numbers map to the same position in 6.1 and 7.1; 7.3 uses set 1
    for t in ("6.1", "7.1"):
        for r in load_rows(t):
            assert (r.x_mm, r.y_mm) == ORIGINAL[r.set - 1]
    for r in load_rows("7.2"):
        assert (r.x_mm, r.y_mm) == ADDITIONAL[r.set - 10]


def test_T2_increasing_within_each_set():
    for t in ("6.1", "7.1", "7.2"):
        for s, g in _by_set(t).items():
            T2 = [r.T2 for r in g]
            assert all(a < b for a, b in zip(T2, T2[1:])), (t, s, T2)


def test_line_numbers_inside_their_table():
    meta = tomllib.loads(DATA.read_text(encoding="utf-8"))["tables"]
    assert {t: meta[t]["line"] for t in meta} == {"6.1": 611, "7.1": 739, "7.2": 751, "7.3": 767}
    for r in load_rows():
        assert meta[r.table]["header_line"] < r.line < meta[r.table]["line"], r
        assert meta[r.table]["model"] == r.model
    for t, g in ((t, _by_set(t)) for t in ("6.1", "7.1", "7.2")):
        for s, rows in g.items():
            assert len({r.line for r in rows}) == 1, (t, s)  # one OCR line per set


# ---- cells -----------------------------------------------------------------

def test_spot_checks():
    r = _row("6.1", 1, 1450.0)  # line 601
    assert (r.time_ms, r.xtravel_mm, r.ytravel_mm) == (52.6, 12.3, 0.2)
    assert _row("6.1", 1, 1400.0).xtravel_mm == 12.4  # also quoted at line 769
    r = _row("6.1", 9, 1200.0)  # line 609
    assert (r.time_ms, r.xtravel_mm, r.ytravel_mm) == (20.5, 2.73, 0.17)
    assert _row("7.1", 4, 1700.0).ytravel_mm == -0.001  # line 732
    assert _row("7.1", 9, 1300.0).ytravel_mm == 0.015  # line 737
    r = _row("7.1", 2, 1100.0)  # line 730
    assert (r.time_ms, r.xtravel_mm, r.ytravel_mm) == (39.8, 4.09, -1.21)
    assert _row("7.1", 6, 1300.0).time_ms == 18.0  # printed "18", line 734
    # Table 7.3's published row repeats Table 7.1 set 1, T2 = 1400
    a, b = _row("7.3", 1, 1400.0, t_f=10.0), _row("7.1", 1, 1400.0)
    assert (a.time_ms, a.xtravel_mm, a.ytravel_mm) == (b.time_ms, b.xtravel_mm, b.ytravel_mm) == (
        28.8, 2.92, -0.09)
    # held-out rows: inputs and results as printed (line 745)
    assert (_row("7.2", 13, 1500.0).time_ms, _row("7.2", 13, 1500.0).xtravel_mm) == (28.8, 3.6)
    assert [r.T2 for r in load_rows("7.2") if r.set == 13] == [1300.0, 1500.0, 1600.0, 1700.0]


def test_table_6_1_set_7_ytravel_pairing_is_flagged():
    rows = _by_set("6.1")[7]
    assert [r.T2 for r in rows] == [1400.0, 1500.0, 1600.0, 1700.0, 1800.0, 1900.0]
    assert [r.ytravel_mm for r in rows] == [-0.7, -0.55, -0.37, -0.21, -0.1, None]
    assert all(r.doubtful and "ambiguous" in r.note for r in rows)
    assert [r for r in load_rows() if r.doubtful] == rows  # the only doubtful rows


def _breaks(values, decreasing):
    """Indices i where values[i] breaks the trend relative to values[i-1]."""
    return [i for i in range(1, len(values))
            if values[i] is not None and values[i - 1] is not None
            and ((values[i] >= values[i - 1]) if decreasing else (values[i] <= values[i - 1]))]


def test_trend_breaks_are_exactly_the_noted_ones():
    """time and xtravel fall, ytravel rises with T2; every break has a note."""
    found = set()
    for t in ("6.1", "7.1"):
        for s, g in _by_set(t).items():
            for col, dec in (("time_ms", True), ("xtravel_mm", True), ("ytravel_mm", False)):
                for i in _breaks([getattr(r, col) for r in g], dec):
                    found.add((t, s, g[i].T2, col))
                    assert g[i].note and col.split("_")[0] in g[i].note, g[i]
    assert found == {("6.1", 7, 1800.0, "xtravel_mm"), ("7.1", 7, 1800.0, "xtravel_mm")}
    assert "5.0" in _row("6.1", 7, 1800.0).note
    assert "0.80" in _row("7.1", 7, 1800.0).note
    # Table 7.1 set 5 xtravel falls, but unevenly (1.98 1.59 1.54 1.30): noted
    for T2 in (1300.0, 1400.0):
        assert "unevenly" in _row("7.1", 5, T2).note


def test_against_the_ocr_text():
    """Every cell equals the OCR's printed value, paired in printed order."""
    path = require_thesis()
    lines = path.read_text(encoding="utf-8").splitlines()
    for t in ("6.1", "7.1"):
        for s, g in _by_set(t).items():
            cells = lines[g[0].line - 1].split("\t")
            assert int(cells[0]) == s
            assert (float(cells[1]), float(cells[2])) == (g[0].x_mm, g[0].y_mm)
            cols = [[float(v) for v in c.split()] for c in cells[3:7]]
            for j, col in enumerate(("T2",) + RESULTS):
                got = [getattr(r, col) for r in g]
                assert got[:len(cols[j])] == cols[j], (t, s, col)
                assert all(v is None for v in got[len(cols[j]):]), (t, s, col)
    for s, g in _by_set("7.2").items():
        cells = lines[g[0].line - 1].split("\t")
        assert int(cells[0]) == s
        assert (float(cells[1]), float(cells[2])) == (g[0].x_mm, g[0].y_mm)
        cols = [[float(v) for v in c.split()] for c in cells[3:7]]
        for j, col in enumerate(("T2",) + RESULTS):
            assert [getattr(r, col) for r in g] == cols[j], (s, col)
    for r in load_rows("7.3"):
        cells = lines[r.line - 1].split("\t")
        assert [float(v) for v in cells[:4]] == [r.x_mm, r.y_mm, r.T2, r.t_f]
        printed = [float(v) for v in cells[4:7]]
        if printed[1] == 6027.0:                     # OCR damage for 6.27 (shared/thesis/README.md)
            assert r.t_f == 40.0 and "6027" in r.note
            printed[1] = 6.27
        assert printed == [r.time_ms, r.xtravel_mm, r.ytravel_mm]


# ---- loader ----------------------------------------------------------------

def test_row_is_frozen():
    r = load_rows("6.1")[0]
    assert isinstance(r, ThesisRow)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.T2 = 0.0  # type: ignore[misc]


def test_unknown_table():
    with pytest.raises(ValueError, match="unknown table"):
        load_rows("6.2")


def _first_row_edit(old, new):
    text = DATA.read_text(encoding="utf-8")
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    "old, new, field",
    [
        # unknown field
        ('ytravel_mm = -1.5\n', 'ytravel_mm = -1.5\nytravle_mm = 1.0\n', "ytravle_mm"),
        # missing input field (first row's T2)
        ('T2 = 1300\ntime_ms = 56.7', 'time_ms = 56.7', "T2"),
        # held_out that is not a boolean
        ('ytravel_mm = -2.2\nheld_out = true', 'ytravel_mm = -2.2\nheld_out = 1', "held_out"),
        # a three-link row without t_f
        ('T2 = 1200\nt_f = 10\ntime_ms = 35.6', 'T2 = 1200\ntime_ms = 35.6', "t_f"),
        # a published row silently missing a result
        ('xtravel_mm = 13.1\n', '', "xtravel_mm"),
    ],
)
def test_validation_errors(old, new, field):
    with pytest.raises(ValueError) as info:
        thesis_data._parse(_first_row_edit(old, new))
    msg = str(info.value)
    assert "\n" not in msg
    assert "row " in msg and repr(field) in msg


def test_data_file_parses_cleanly():
    assert thesis_data._parse(DATA.read_text(encoding="utf-8")) == tuple(load_rows())


def test_module_doctests():
    res = doctest.testmod(thesis_data, optionflags=doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0


def test_imports_only_stdlib_and_numpy():
    tree = ast.parse(Path(thesis_data.__file__).read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, "no relative (project) imports"
            names.add(node.module.split(".")[0])
    extra = names - set(sys.stdlib_module_names) - {"numpy"}
    assert not extra, extra

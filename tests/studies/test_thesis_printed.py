"""Tests for the transcription of the thesis's printed algebra (derive/thesis)."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest
import sympy as sp

from tests.helpers import require_thesis
from beetleleg_gen.derive.thesis import (KINDS, SYMBOLS, VERDICTS, PrintedItem, by_id,
                           load_printed, parse)


ITEMS = load_printed()
BY_ID = by_id(ITEMS)


def _ids(items):
    return [it.id for it in items]


# ------------------------------------------------------------------ parsing
@pytest.mark.parametrize("item", ITEMS, ids=_ids(ITEMS))
def test_every_item_parses(item: PrintedItem):
    value = item.sympy_expr()
    assert isinstance(value, (sp.Basic, sp.MatrixBase))
    assert value.free_symbols <= set(SYMBOLS.values())
    if item.lhs is not None:
        residual = item.sympy_lhs() - item.sympy_rhs() - value
        flat = list(residual) if isinstance(residual, sp.MatrixBase) else [residual]
        assert all(sp.expand(x) == 0 for x in flat), "expr must equal lhs - (rhs)"


def test_ids_unique():
    counts = Counter(_ids(ITEMS))
    assert [i for i, n in counts.items() if n > 1] == []


def test_depends_exist_and_are_used():
    for item in ITEMS:
        for dep in item.depends:
            assert dep in BY_ID, f"{item.id}: unknown dependency {dep}"
            assert dep != item.id


def test_fields_are_valid():
    for item in ITEMS:
        assert item.kind in KINDS
        assert item.model in {"two-link", "three-link"}
        assert item.expected_verdict in VERDICTS, item.id
        if item.ocr != "clean":
            assert item.note, f"{item.id}: ocr={item.ocr} needs a note"
        if item.expected_verdict != "correct":
            assert item.expected_note, f"{item.id}: a non-correct verdict needs a reason"
        if item.label:
            assert item.id.startswith(item.label + ":") or item.label in item.id


def test_symbol_table_is_plain_and_real():
    for name in ("th1", "dth2", "ddth3", "l1", "m3", "T2", "u1"):
        s = SYMBOLS[name]
        assert isinstance(s, sp.Symbol) and not isinstance(s, sp.Function)
        assert s.is_real
    assert all(s.is_real for s in SYMBOLS.values())
    k2 = BY_ID["4.3:K2"].sympy_expr()
    assert not k2.atoms(sp.Function) - k2.atoms(sp.sin, sp.cos)


def test_where_shadows_table_symbols_per_item():
    th1 = SYMBOLS["th1"]
    a1 = BY_ID["A.5:a1"].sympy_expr()
    assert a1 == sp.ImmutableMatrix([sp.cos(th1), sp.sin(th1)])
    # chapter 4's C1 is untouched by A.5's C1 = cos(th1)
    assert SYMBOLS["C1"] in BY_ID["4.x:ddth1"].sympy_expr().free_symbols
    assert parse("C1") == SYMBOLS["C1"]


def test_appendix_and_chapter4_names_are_kept_apart():
    # A.3.5 uses the appendix C4..C9, chapter 4's ddth1 uses C1..C5
    assert all(d.startswith("A.3:") for d in BY_ID["A.3.5:ddth3"].depends)
    assert all(d.startswith("4.") for d in BY_ID["4.x:ddth1"].depends)
    assert "A.4:A11" in BY_ID["A.4:A3"].depends
    assert "A.3:A11" in BY_ID["A.3:A4"].depends


# ----------------------------------------------------------- counts
# minimum numbers of items implied by the task list
MINIMUM = {"4": 40, "5": 56, "A": 53}
MINIMUM_SECTION = {"A.1": 5, "A.2": 6, "A.3": 20, "A.4": 7, "A.5": 15}


def test_counts_per_chapter():
    chapters = Counter(it.chapter for it in ITEMS)
    for chapter, n in MINIMUM.items():
        assert chapters[chapter] >= n, (chapter, chapters[chapter])
    sections = Counter(it.id[:3] for it in ITEMS if it.id.startswith("A."))
    for section, n in MINIMUM_SECTION.items():
        assert sections[section] >= n, (section, sections[section])


def test_models_match_chapters():
    for item in ITEMS:
        if item.chapter == "4" or item.id.startswith("A.1"):
            assert item.model == "two-link", item.id
        else:
            assert item.model == "three-link", item.id


# ------------------------------------------------- line numbers
def _norm(text: str) -> str:
    for junk in (r"\mathbf", r"\boldsymbol", r"\bf", r"\operatorname", r"\text",
                 r"\left", r"\right", r"\,", r"\;", r"\quad", r"\qquad", r"\therefore"):
        text = text.replace(junk, "")
    return re.sub(r"[\\{}\s_^$&*]", "", text)


def _expr_token(text: str) -> str:
    text = re.sub(r"\bddth(\d)", r"ddottheta\1", text)
    text = re.sub(r"\bdth(\d)", r"dottheta\1", text)
    return re.sub(r"[\s*]", "", text)


def _tokens(item: PrintedItem) -> set[str]:
    name = item.name
    toks = set()
    core = _norm(name.replace("/", "").replace(" ", ""))
    if name.startswith("d/dt dL/dthetadot"):
        toks.add("fracddtfracpartialLpartialdottheta" + name[-1])
    elif name.startswith("dL/dthetadot"):
        toks.add("fracpartialLpartialdottheta" + name[-1])
    elif name.startswith("dL/dtheta"):
        toks.add("fracpartialLpartialtheta" + name[-1])
    elif name.startswith("theta"):
        toks.add("theta" + name[5:] + "=")
    elif name.startswith("ddth"):
        toks.add("ddottheta" + name[4:] + "=")
    elif name.endswith("dot"):
        toks.add("dot" + core[:-3])
    elif re.fullmatch(r"[A-Za-z]+\d+", name):
        toks |= {core + "=", re.sub(r"\d+$", "i=", core)}
        if len(core) >= 3:
            toks.add(core)
    else:
        toks.add(core + "=")
    for word in name.split():            # symbol-like words such as "A^-1"
        if "^" in word:
            toks.add(_norm(word))
    if item.lhs is not None and "Matrix" not in item.lhs:
        toks.add(_expr_token(item.lhs))
    return {t for t in toks if t}


@pytest.fixture(scope="module")
def thesis_lines():
    return require_thesis().read_text(encoding="utf-8").splitlines()


@pytest.mark.parametrize("item", ITEMS, ids=_ids(ITEMS))
def test_line_points_at_item(item: PrintedItem, thesis_lines):
    assert 1 <= item.line <= len(thesis_lines), item.line
    lo, hi = max(0, item.line - 4), min(len(thesis_lines), item.line + 3)
    window = thesis_lines[lo:hi]
    raw = "\n".join(window)
    if item.label and (f"({item.label})" in raw or f"{{{item.label}}}" in raw):
        return
    normed = [_norm(line) for line in window]
    toks = _tokens(item)
    assert any(tok in line for tok in toks for line in normed), (
        f"{item.id}: none of {sorted(toks)} near line {item.line}")


def test_line_is_the_printed_line_itself(thesis_lines):
    """Most items sit on exactly their own line (not just near it)."""
    hits = 0
    for item in ITEMS:
        line = _norm(thesis_lines[item.line - 1])
        if any(tok in line for tok in _tokens(item)) or (item.label and item.label in line):
            hits += 1
    assert hits >= 0.9 * len(ITEMS)


# ------------------------------------------------------- loader errors
GOOD = '''
[[item]]
id = "x:one"
label = ""
name = "K1"
model = "two-link"
line = 201
kind = "kinetic"
expr = "1/2*m1*l1**2*dth1**2"
'''


def _write(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text)
    return p


def test_loader_accepts_minimal_file(tmp_path):
    (item,) = load_printed(_write(tmp_path, GOOD))
    assert item.ocr == "clean" and item.depends == () and dict(item.where) == {}
    assert item.sympy_expr() == SYMBOLS["m1"] * SYMBOLS["l1"]**2 * SYMBOLS["dth1"]**2 / 2


@pytest.mark.parametrize("text, words", [
    (GOOD + GOOD, ["x:one", "duplicate"]),
    (GOOD.replace("1/2*m1", "1/2*m1 +* "), ["x:one", "parse"]),
    (GOOD.replace("1/2*m1", "2 m1"), ["x:one", "parse"]),
    (GOOD.replace("1/2*m1", "m7"), ["x:one", "m7"]),
    (GOOD + 'colour = "red"\n', ["x:one", "unknown field", "colour"]),
    (GOOD.replace("line = 201\n", ""), ["x:one", "line"]),
    (GOOD.replace("line = 201", 'line = "201"'), ["x:one", "line"]),
    (GOOD + 'depends = ["x:two"]\n', ["x:one", "x:two"]),
    (GOOD.replace('"kinetic"', '"energy"'), ["x:one", "kind"]),
    (GOOD + 'lhs = "K1"\n', ["x:one", "lhs"]),
    (GOOD + 'where = { S1 = "sin(" }\n', ["x:one", "parse"]),
])
def test_loader_errors_name_item_and_problem(tmp_path, text, words):
    with pytest.raises(ValueError) as info:
        load_printed(_write(tmp_path, text))
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


def test_items_are_frozen_and_hashable():
    item = BY_ID["4.3:K2"]
    with pytest.raises(Exception):
        item.expr = "0"  # type: ignore[misc]
    assert len({item, BY_ID["4.3:K2"]}) == 1

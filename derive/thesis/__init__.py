"""The thesis's printed algebra as data.

``printed.toml`` (next to this module) transcribes every expression that
Mallysetty (1992) prints in chapters 4 and 5 and appendix A, exactly as
printed, author errors included, together with an independent auditor's
verdict on each (see ``FINDINGS.md``). This module loads and validates that
file and turns the transcriptions into sympy expressions over one fixed
symbol table.

Examples
--------
>>> items = load_printed()
>>> k2 = by_id(items)["4.3:K2"]
>>> k2.label, k2.model
('4.3', 'two-link')
>>> k2.sympy_expr().has(SYMBOLS["dth2"])
True
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Mapping

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

__all__ = [
    "DEFAULT_PATH",
    "KINDS",
    "MODELS",
    "OCR_STATES",
    "SYMBOLS",
    "VERDICTS",
    "PrintedItem",
    "by_id",
    "load_printed",
    "parse",
]

#: The transcription shipped with the package.
DEFAULT_PATH = Path(__file__).resolve().parent / "printed.toml"

#: Allowed values of ``kind``.
KINDS = frozenset({
    "position", "velocity", "speed_squared", "kinetic", "potential",
    "lagrangian", "dL_dqdot", "ddt_dL_dqdot", "dL_dq", "coefficient",
    "solved_coefficient", "equation", "initial_angle", "inverse",
    "unit_vector", "body_velocity",
})

#: Allowed values of ``model``.
MODELS = frozenset({"two-link", "three-link"})

#: Allowed values of ``ocr``.
OCR_STATES = frozenset({"clean", "damaged", "ambiguous"})

#: Allowed values of ``expected_verdict``.
VERDICTS = frozenset({
    "correct", "slip", "propagates", "assumption", "ocr", "undecidable",
})

_REQUIRED = ("id", "label", "name", "model", "line", "kind", "expr")
_OPTIONAL = ("where", "depends", "ocr", "note", "lhs", "rhs", "alternatives",
             "expected_verdict", "expected_note")


def _symbol_names() -> list[str]:
    names = []
    for i in (1, 2, 3):
        names += [f"th{i}", f"dth{i}", f"ddth{i}", f"l{i}", f"m{i}", f"T{i}",
                  f"u{i}", f"G{i}"]
    names += ["g", "t3", "tf", "x0", "y0", "xc", "yc", "d", "alpha", "beta",
              "gamma", "v1", "v2", "det"]
    # chapter 4 coefficients
    names += ["D11", "D12", "D122", "D112", "D1", "D22", "D211", "D2", "C", "E"]
    names += [f"C{i}" for i in range(1, 10)]       # ch. 4 C1..C5, A.3 C4..C9
    names += [f"E{i}" for i in range(1, 6)]
    # chapter 5 coefficients
    for letter in "abc":
        names += [f"{letter}{i}" for i in range(1, 11)]
    # appendix A
    names += [f"A{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
    names += [f"B1{j}" for j in (1, 2, 3)] + [f"C1{j}" for j in (1, 2, 3)]
    names += [f"A{i}" for i in range(3, 10)] + [f"B{i}" for i in range(3, 10)]
    return sorted(set(names))


#: The one symbol table: name -> real sympy Symbol.
SYMBOLS: Mapping[str, sp.Symbol] = MappingProxyType(
    {n: sp.Symbol(n, real=True) for n in _symbol_names()})

_GLOBALS: dict[str, Any] = {
    "Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational,
    "Symbol": sp.Symbol, "Function": sp.Function,
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin,
    "acos": sp.acos, "atan": sp.atan, "atan2": sp.atan2, "sqrt": sp.sqrt,
    "Abs": sp.Abs, "pi": sp.pi, "Matrix": sp.ImmutableMatrix,
}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _parse_raw(text: str, local: Mapping[str, Any], allowed: Iterable[str]):
    """Parse ``text`` against ``local``; reject unknown names."""
    try:
        value = parse_expr(text, local_dict=dict(local), global_dict=dict(_GLOBALS),
                           transformations=standard_transformations)
    except Exception as exc:  # sympy raises many kinds of errors
        raise ValueError(f"cannot parse {text!r}: {_one_line(exc)}") from None
    if not isinstance(value, (sp.Basic, sp.MatrixBase)):
        raise ValueError(f"{text!r} is not a sympy expression")
    allowed = set(allowed)
    unknown = sorted({s.name for s in value.free_symbols} - allowed)
    funcs = sorted({type(f).__name__ for f in value.atoms(AppliedUndef)})
    if unknown or funcs:
        raise ValueError(f"unknown name(s) {', '.join(unknown + funcs)} in {text!r}")
    return value


@functools.lru_cache(maxsize=None)
def _parse_cached(text: str, where: tuple[tuple[str, str], ...]):
    local: dict[str, Any] = dict(SYMBOLS)
    for key, value in where:
        if not key.isidentifier():
            raise ValueError(f"where key {key!r} is not an identifier")
        local[key] = _parse_raw(value, SYMBOLS, SYMBOLS)
    return _parse_raw(text, local, SYMBOLS)


def parse(text: str, where: Mapping[str, str] | None = None):
    """Parse a transcription with the fixed symbol table.

    Parameters
    ----------
    text : str
        A sympy expression string (explicit ``*``; ``Matrix([...])`` allowed).
    where : mapping of str to str, optional
        Local abbreviations. Each value is parsed with the fixed table and
        substituted for its key wherever the key occurs in `text` (a key may
        shadow a table symbol, e.g. ``C1 = "cos(th1)"``).

    Returns
    -------
    sympy.Expr or sympy.ImmutableMatrix
        The parsed expression.

    Raises
    ------
    ValueError
        If `text` does not parse or uses a name outside the table.

    Examples
    --------
    >>> parse("C1*l1", {"C1": "cos(th1)"})
    l1*cos(th1)
    """
    return _parse_cached(text, tuple(sorted((where or {}).items())))


@dataclass(frozen=True)
class PrintedItem:
    """One printed expression of the thesis.

    Parameters
    ----------
    id : str
        Unique, stable identifier, e.g. ``"4.3:K2"`` or ``"A.5:v1"``.
    label : str
        The printed equation number, or ``""``.
    name : str
        What the expression is (the left side of a printed equation).
    model : str
        ``"two-link"`` or ``"three-link"``.
    line : int
        1-based line of ``thesis.txt`` where it is printed.
    kind : str
        One of `KINDS`.
    expr : str
        The transcription (for rearranged equations ``lhs - (rhs)``).
    where : mapping of str to str
        Local abbreviations substituted by :meth:`sympy_expr`.
    depends : tuple of str
        Ids of the items whose symbols this item uses.
    ocr : str
        ``"clean"``, ``"damaged"`` or ``"ambiguous"``.
    note : str
        What is damaged or ambiguous in the OCR text, and other readings.
    lhs, rhs : str or None
        Both sides of a rearranged equation.
    alternatives : tuple of str
        Other readings of damaged or ambiguous OCR text, as expressions like
        `expr`: the audit tries each (none matching the derivation makes the
        mismatch the author's; one matching leaves it undecidable).
    expected_verdict : str or None
        The independent audit's verdict, one of `VERDICTS`.
    expected_note : str
        The reason for the verdict.
    """

    id: str
    label: str
    name: str
    model: str
    line: int
    kind: str
    expr: str
    where: Mapping[str, str] = field(default_factory=dict, hash=False)
    depends: tuple[str, ...] = ()
    ocr: str = "clean"
    note: str = ""
    lhs: str | None = None
    rhs: str | None = None
    alternatives: tuple[str, ...] = ()
    expected_verdict: str | None = None
    expected_note: str = ""

    @property
    def chapter(self) -> str:
        """``"4"``, ``"5"`` or ``"A"`` (from the id prefix)."""
        return "A" if self.id.startswith("A.") else self.id.split(".", 1)[0]

    def sympy_expr(self):
        """Return `expr` parsed, with `where` substituted.

        Returns
        -------
        sympy.Expr or sympy.ImmutableMatrix
        """
        return parse(self.expr, self.where)

    def sympy_lhs(self):
        """Return the parsed left side of a rearranged equation, or None."""
        return None if self.lhs is None else parse(self.lhs, self.where)

    def sympy_rhs(self):
        """Return the parsed right side of a rearranged equation, or None."""
        return None if self.rhs is None else parse(self.rhs, self.where)


def _check_str(item_id: str, key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"item {item_id!r}: field {key!r} must be a string, got {type(value).__name__}")
    return value


def _build(raw: Any, index: int) -> PrintedItem:
    if not isinstance(raw, dict):
        raise ValueError(f"item #{index}: not a table")
    item_id = raw.get("id")
    if not isinstance(item_id, str) or not item_id:
        raise ValueError(f"item #{index}: missing or empty 'id'")
    unknown = sorted(set(raw) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise ValueError(f"item {item_id!r}: unknown field(s) {', '.join(unknown)}")
    for key in _REQUIRED:
        if key not in raw:
            raise ValueError(f"item {item_id!r}: missing required field {key!r}")
    line = raw["line"]
    if not isinstance(line, int) or isinstance(line, bool) or line < 1:
        raise ValueError(f"item {item_id!r}: 'line' must be a positive integer, got {line!r}")
    for key in ("label", "name", "model", "kind", "expr", "ocr", "note", "expected_note"):
        if key in raw:
            _check_str(item_id, key, raw[key])
    if raw["model"] not in MODELS:
        raise ValueError(f"item {item_id!r}: model {raw['model']!r} not in {sorted(MODELS)}")
    if raw["kind"] not in KINDS:
        raise ValueError(f"item {item_id!r}: kind {raw['kind']!r} not in {sorted(KINDS)}")
    ocr = raw.get("ocr", "clean")
    if ocr not in OCR_STATES:
        raise ValueError(f"item {item_id!r}: ocr {ocr!r} not in {sorted(OCR_STATES)}")
    verdict = raw.get("expected_verdict")
    if verdict is not None and verdict not in VERDICTS:
        raise ValueError(f"item {item_id!r}: expected_verdict {verdict!r} not in {sorted(VERDICTS)}")
    where = raw.get("where", {})
    if not isinstance(where, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in where.items()):
        raise ValueError(f"item {item_id!r}: 'where' must map strings to strings")
    depends = raw.get("depends", [])
    if not isinstance(depends, list) or not all(isinstance(d, str) for d in depends):
        raise ValueError(f"item {item_id!r}: 'depends' must be a list of ids")
    alternatives = raw.get("alternatives", [])
    if not isinstance(alternatives, list) or not all(isinstance(a, str) for a in alternatives):
        raise ValueError(f"item {item_id!r}: 'alternatives' must be a list of expression strings")
    if alternatives and ocr == "clean":
        raise ValueError(f"item {item_id!r}: 'alternatives' need ocr = 'damaged' or 'ambiguous'")
    if ("lhs" in raw) != ("rhs" in raw):
        raise ValueError(f"item {item_id!r}: 'lhs' and 'rhs' must be given together")
    item = PrintedItem(
        id=item_id, label=raw["label"], name=raw["name"], model=raw["model"],
        line=line, kind=raw["kind"], expr=raw["expr"],
        where=MappingProxyType(dict(where)), depends=tuple(depends), ocr=ocr,
        note=raw.get("note", ""),
        lhs=_check_str(item_id, "lhs", raw["lhs"]) if "lhs" in raw else None,
        rhs=_check_str(item_id, "rhs", raw["rhs"]) if "rhs" in raw else None,
        alternatives=tuple(alternatives), expected_verdict=verdict, expected_note=raw.get("expected_note", ""))
    for key, text in [("expr", item.expr), ("lhs", item.lhs), ("rhs", item.rhs)] + [
            (f"alternatives[{k}]", a) for k, a in enumerate(item.alternatives)]:
        if text is None:
            continue
        try:
            parse(text, item.where)
        except ValueError as exc:
            raise ValueError(f"item {item_id!r}: {key}: {_one_line(exc)}") from None
    return item


def load_printed(path: str | Path | None = None) -> list[PrintedItem]:
    """Load and validate the transcription.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        A TOML file with an array of tables ``[[item]]``; defaults to
        `DEFAULT_PATH`.

    Returns
    -------
    list of PrintedItem
        In file order.

    Raises
    ------
    ValueError
        On any error in the file (invalid TOML, duplicate id, unparsable
        expression, unknown field, missing field, unknown ``depends`` id),
        with a one-line message naming the item and the problem.

    Examples
    --------
    >>> items = load_printed()
    >>> len({it.id for it in items}) == len(items)
    True
    """
    path = Path(DEFAULT_PATH if path is None else path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path.name}: invalid TOML: {_one_line(exc)}") from None
    extra = sorted(set(data) - {"item"})
    if extra:
        raise ValueError(f"{path.name}: unknown top-level key(s) {', '.join(extra)}")
    raws = data.get("item", [])
    if not isinstance(raws, list):
        raise ValueError(f"{path.name}: 'item' must be an array of tables")
    items: list[PrintedItem] = []
    seen: set[str] = set()
    for index, raw in enumerate(raws):
        item = _build(raw, index)
        if item.id in seen:
            raise ValueError(f"item {item.id!r}: duplicate id")
        seen.add(item.id)
        items.append(item)
    for item in items:
        for dep in item.depends:
            if dep not in seen:
                raise ValueError(f"item {item.id!r}: depends on unknown id {dep!r}")
            if dep == item.id:
                raise ValueError(f"item {item.id!r}: depends on itself")
    return items


def by_id(items: Iterable[PrintedItem]) -> dict[str, PrintedItem]:
    """Index items by id.

    Parameters
    ----------
    items : iterable of PrintedItem

    Returns
    -------
    dict of str to PrintedItem
    """
    return {item.id: item for item in items}

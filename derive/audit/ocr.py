"""OCR damage against author error: what an item's OCR state and note allow.

A mismatch on an item whose OCR is ``damaged`` or ``ambiguous`` is not
blamed on the author while a reading of the text could match:

* the item's ``alternatives`` (other readings of the damaged text) are tried
  in turn; one matching makes the item ``undecidable``, none a ``slip``;
* a note saying the OCR lost the dots of a rate (``dth`` for ``ddth``) is
  checked: restoring them must remove the mismatch under some placement;
* a note offering another reading makes it ``undecidable``; a note saying
  the rest was lost, with every printed term a derived term, ``ocr``.

Examples
--------
>>> from beetleleg_gen.derive.audit.counterparts import Counterparts
>>> from beetleleg_gen.derive.thesis import by_id, load_printed
>>> items = load_printed()
>>> verdict, reason = ocr_verdict(by_id(items)["A.5:c2"], [], Counterparts(items))
>>> verdict
'slip'
"""

from __future__ import annotations

import dataclasses

from beetleleg_gen.derive.audit.compare import compare, terms
from beetleleg_gen.derive.audit.counterparts import DIRECT_KINDS, direct_counterpart
from beetleleg_gen.derive.audit.derivation import ALL_PLACEMENTS, derivation
from beetleleg_gen.derive.thesis import SYMBOLS as S
from beetleleg_gen.derive.thesis import PrintedItem

__all__ = ["DAMAGED", "dots_explain", "note_offers_reading", "ocr_verdict"]

#: OCR states under which a mismatch may be the OCR's
DAMAGED = ("damaged", "ambiguous")


def note_offers_reading(item: PrintedItem) -> bool:
    """Damaged or ambiguous, and the note gives an alternative reading."""
    return item.ocr in DAMAGED and "lternative" in (item.note or "")


def dots_explain(item: PrintedItem) -> bool:
    """Is the mismatch only OCR-lost dots (dth for ddth), under some placement?"""
    rep = {S[f"dth{i}"]: S[f"ddth{i}"] for i in (1, 2, 3)}
    tp = terms(item.sympy_expr())
    for pl in ALL_PLACEMENTS:
        value, _ = direct_counterpart(item, derivation(item.model, pl))
        if value is None:
            continue
        td = terms(value)
        p_only, d_only = tp - td, td - tp
        if p_only and {t.xreplace(rep) for t in p_only} == d_only:
            return True
    return False


def _alternatives_verdict(item: PrintedItem, counterparts) -> tuple[str, str]:
    for k, alt in enumerate(item.alternatives):
        printed, derived, subs_real, _ = counterparts.counterpart(dataclasses.replace(item, expr=alt))
        if printed is not None and compare(printed, derived, subs_real)["match"]:
            return "undecidable", (f"the alternative reading {k + 1} of the damaged text matches the derivation: "
                                   "OCR damage and an author error cannot be told apart")
    return "slip", (f"author error: neither the printed reading nor any of the {len(item.alternatives)} "
                    "alternative readings of the damaged text matches the derivation")


def ocr_verdict(item: PrintedItem, printed_only, counterparts) -> tuple[str, str] | None:
    """The verdict the OCR state decides for a mismatched item, or None.

    Parameters
    ----------
    item : PrintedItem
        A mismatched item.
    printed_only : list of str
        The terms only the printed side has.
    counterparts : Counterparts
        To compare the alternative readings.

    Returns
    -------
    tuple or None
        ``(verdict, reason)``; None when the OCR state decides nothing.
    """
    if item.ocr not in DAMAGED:
        return None
    note = item.note or ""
    if item.alternatives:
        return _alternatives_verdict(item, counterparts)
    if "lternative" in note and "dots" in note and item.kind in DIRECT_KINDS and not dots_explain(item):
        return "slip", ("author error: the note's alternative reading (dots lost by the OCR) "
                        "does not remove the mismatch, under any mass placement")
    if "Alternative" in note or "alternative" in note:
        return "undecidable", "mismatch on an item whose note gives an alternative (OCR) reading"
    if not printed_only and any(w in note for w in ("lost", "cannot be transcribed", "incomplete")):
        return "ocr", "every printed term is a derived term; the rest was lost by the OCR (note)"
    return None

"""Verdict rules: what a mismatch is, and which author errors later items inherit.

A mismatched item is, in this order of rules:

1. ``assumption`` when a direct item matches the derivation under another
   mass placement (:func:`~.placement.matching_placements`);
2. whatever its OCR state decides (:func:`~.ocr.ocr_verdict`): ``undecidable``,
   ``ocr`` or ``slip``;
3. otherwise a ``slip``: an author error.

:func:`propagate` then turns a ``slip`` into ``propagates`` when a later item
that depends on it is correct as printed but wrong once it is given the
printed (wrong) value instead of the derived one, and names those items.

Examples
--------
>>> ENGINE_VERDICTS[:3]
('correct', 'slip', 'propagates')
>>> VERDICTS["assumption"]
'follows from a different mass placement'
"""

from __future__ import annotations

from beetleleg_gen.derive.audit.compare import numeric_equal
from beetleleg_gen.derive.audit.counterparts import compared_directly, u_to_dth
from beetleleg_gen.derive.audit.ocr import note_offers_reading, ocr_verdict
from beetleleg_gen.derive.audit.placement import matching_placements
from beetleleg_gen.derive.thesis import SYMBOLS as S
from beetleleg_gen.derive.thesis import PrintedItem

__all__ = ["ENGINE_VERDICTS", "VERDICTS", "classify", "classify_pose", "propagate"]

#: every verdict the engine can give, and what it means (the order of the report's table)
VERDICTS = {
    "correct": "follows from the stated geometry",
    "slip": "author error, not inherited by a later printed item",
    "propagates": "author error inherited by a later item",
    "assumption": "follows from a different mass placement",
    "ocr": "the defect is the OCR's",
    "undecidable": "cannot tell OCR damage from an author error",
    "not_compared": "no derived counterpart built (reason given)",
}

#: verdicts the engine can give
ENGINE_VERDICTS = tuple(VERDICTS)


def classify(item: PrintedItem, r: dict, counterparts) -> None:
    """Set ``r``'s verdict (and ``placement``, ``reason``) for a mismatched item.

    Parameters
    ----------
    item : PrintedItem
    r : dict
        The item's result record, with ``printed_only`` filled in; updated in place.
    counterparts : Counterparts
    """
    if compared_directly(item):
        matches = matching_placements(item)
        if matches:
            r["verdict"] = "assumption"
            r["placement"] = matches
            r["reason"] = "matches the derivation with " + " | ".join(matches)
            return
    decided = ocr_verdict(item, r["printed_only"], counterparts)
    if decided:
        r["verdict"], r["reason"] = decided
        return
    r["verdict"] = "slip"
    r["reason"] = "author error: the printed expression follows from no placement"


def classify_pose(item: PrintedItem, r: dict) -> None:
    """An initial-pose mismatch is ``undecidable`` when the note offers another reading."""
    if note_offers_reading(item):
        r["verdict"] = "undecidable"
        r["reason"] += "; the note gives an alternative (OCR) reading"


def _wrong_with_printed_value(item: PrintedItem, later: PrintedItem, counterparts) -> bool | None:
    """Is ``later`` wrong when given ``item``'s printed value? (None: not comparable)."""
    printed, derived, subs_real, _ = counterparts.counterpart(later)
    if printed is None:
        return None
    if item.kind == "coefficient":
        real = dict(subs_real or {})
        real[S[item.name]] = item.sympy_expr()
        return not numeric_equal(printed, derived, real)
    p2, d2, s2, _ = counterparts.counterpart(later, override={item.id: u_to_dth(item.sympy_expr())})
    return not numeric_equal(p2, d2, s2)


def propagate(items, results: dict, counterparts) -> None:
    """Name, for every ``slip``, the correct later items that inherit it (then ``propagates``).

    Parameters
    ----------
    items : list of PrintedItem
    results : dict
        id -> result record; updated in place.
    counterparts : Counterparts
    """
    for item in items:
        r = results[item.id]
        if r["verdict"] != "slip":
            continue
        for later in items:
            if item.id not in later.depends or results[later.id]["verdict"] == "not_compared":
                continue
            wrong = _wrong_with_printed_value(item, later, counterparts)
            if wrong and results[later.id]["verdict"] == "correct":
                r["propagation"].append(later.id)
        if r["propagation"]:
            r["verdict"] = "propagates"
            r["reason"] += "; inherited by " + ", ".join(r["propagation"])

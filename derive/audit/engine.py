"""The audit of every printed item: compare with its counterpart, classify, propagate.

:func:`audit_items` gives each item of :func:`derive.thesis.load_printed` a
result record (printed, derived, the terms only one side has, exact and
numeric agreement, verdict, propagation, placement, reason, the independent
auditor's expected verdict); :func:`run_audit` adds the counts, the
disagreements with the independent auditor, the mass-placement finding and the
structural checks.

Examples
--------
>>> from beetleleg_gen.derive.thesis import by_id, load_printed
>>> items = load_printed()
>>> r = audit_items([by_id(items)["4.9:D11"]])["4.9:D11"]
>>> r["verdict"], r["exact"], r["numeric"]
('correct', True, True)
>>> result = run_audit()                                   # doctest: +SKIP
>>> result["counts"]["correct"] > 150                      # doctest: +SKIP
True
"""

from __future__ import annotations

import sympy as sp

from beetleleg_gen.derive.audit.compare import compare
from beetleleg_gen.derive.audit.counterparts import Counterparts
from beetleleg_gen.derive.audit.placement import placement_forensics
from beetleleg_gen.derive.audit.pose import initial_pose_check
from beetleleg_gen.derive.audit.structural import structural_checks_printed
from beetleleg_gen.derive.audit.verdicts import ENGINE_VERDICTS, classify, classify_pose, propagate
from beetleleg_gen.derive.thesis import PrintedItem, load_printed

__all__ = ["audit_items", "run_audit"]


def _shown(e) -> str:
    """A derived value as the report shows it (large ones are described, not printed)."""
    if isinstance(e, sp.MatrixBase):
        return str(e.tolist()) if sum(x.count_ops() for x in e) < 300 else "(matrix, see solution of M qdd + C + G = T)"
    if e.count_ops() > 300:
        return "(large expression: the solution of M qdd + C + G = T in the coefficients)"
    return str(e)


def _new_record(item: PrintedItem, reason: str) -> dict:
    return {"id": item.id, "label": item.label, "name": item.name, "model": item.model,
            "line": item.line, "kind": item.kind, "ocr": item.ocr,
            "printed": item.expr, "derived": None, "printed_only": [], "derived_only": [],
            "verdict": None, "propagation": [], "placement": None, "reason": reason,
            "expected_verdict": item.expected_verdict, "exact": None, "numeric": None}


def _audit_pose(item: PrintedItem, r: dict, counterparts: Counterparts) -> None:
    ok, derived_text, reason = initial_pose_check(item, counterparts.der[item.model])
    if ok is None:
        r["verdict"], r["reason"] = "not_compared", reason
        return
    r["derived"] = derived_text
    r["verdict"] = "correct" if ok else "slip"
    r["reason"] = reason
    if not ok:
        classify_pose(item, r)


def _audit_item(item: PrintedItem, counterparts: Counterparts) -> dict:
    """One item's result record, before propagation."""
    printed, derived, subs_real, reason = counterparts.counterpart(item)
    r = _new_record(item, reason)
    if printed is None and item.id.startswith(("A.1:", "A.2:")):
        _audit_pose(item, r, counterparts)
        return r
    if printed is None:
        r["verdict"] = "not_compared"
        return r
    r["derived"] = _shown(derived)
    cmp = compare(printed, derived, subs_real)
    r["printed_only"], r["derived_only"] = cmp["printed_only"], cmp["derived_only"]
    r["exact"], r["numeric"] = cmp["exact"], cmp["numeric"]
    if cmp["match"]:
        r["verdict"] = "correct"
        r["reason"] = ("matches the derivation" + (" (with the correct values of the "
                       "coefficients it depends on)" if subs_real is not None else ""))
    else:
        classify(item, r, counterparts)
    return r


def audit_items(items=None) -> dict:
    """Audit every printed item.

    Parameters
    ----------
    items : list of PrintedItem, optional
        Defaults to :func:`derive.thesis.load_printed`.

    Returns
    -------
    dict
        id -> result dict (printed, derived, printed_only, derived_only,
        verdict, propagation, placement, reason, expected_verdict, ...).
    """
    items = items if items is not None else load_printed()
    counterparts = Counterparts(items)
    results = {item.id: _audit_item(item, counterparts) for item in items}
    propagate(items, results, counterparts)
    return results


def run_audit(items=None) -> dict:
    """Everything: per-item results, counts, the placement finding, structural checks.

    Parameters
    ----------
    items : list of PrintedItem, optional
        As for :func:`audit_items`.

    Returns
    -------
    dict
        ``items`` (id -> result), ``order`` (the ids as transcribed), ``counts``
        (per engine verdict), ``expected_counts`` (per independent verdict),
        ``disagreements`` (compared items whose two verdicts differ),
        ``placement`` (:func:`~.placement.placement_forensics`) and
        ``structural`` (:func:`~.structural.structural_checks_printed`).
    """
    items = items if items is not None else load_printed()
    results = audit_items(items)
    counts = {v: 0 for v in ENGINE_VERDICTS}
    for r in results.values():
        counts[r["verdict"]] += 1
    expected = {}
    for r in results.values():
        expected[r["expected_verdict"]] = expected.get(r["expected_verdict"], 0) + 1
    disagreements = [rid for rid, r in results.items()
                     if r["verdict"] != "not_compared" and r["verdict"] != r["expected_verdict"]]
    return {"items": results, "order": [i.id for i in items], "counts": counts,
            "expected_counts": expected, "disagreements": disagreements,
            "placement": placement_forensics(items), "structural": structural_checks_printed(items)}

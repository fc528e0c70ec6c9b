"""Consequences in numbers: the printed three-link coefficients, taken literally, on Tables 7.1-7.3.

The audit finds the printed three-link coefficients a1..c10 equal to the
derivation with the tibia's mass at the end of link 1 in K and at its centre
in P (spec ``three-link-printed``), while the two-link printed coefficients
equal the stated model. :func:`consequences` runs every row of Tables
7.1-7.3 (held-out rows included: only our two models are compared) with both.
This is the audit's only use of the runtime (the generated kernels, through
:func:`beetleleg_gen.batch.run_cases`); :func:`_run_table_rows` holds it.

Examples
--------
>>> _summary([{"time_ms": 10.0, "d_time_ms": 0.5}, {"time_ms": 20.0, "d_time_ms": -3.0}], ("time_ms",))
{'time_ms': {'median_abs': 1.75, 'worst_abs': 3.0, 'median_rel': 0.1, 'worst_rel': 0.15}}
"""

from __future__ import annotations

from statistics import median

__all__ = ["CONSEQUENCE_MODELS", "QUANTITIES", "consequences"]

#: the model of the rows run, and its printed-coefficient variant
CONSEQUENCE_MODELS = {"three-link": "three-link-printed"}
#: the table quantities compared (printed minus derived)
QUANTITIES = ("time_ms", "xtravel_mm", "ytravel_mm")

_TWO_LINK = ("the printed two-link coefficients (D's, C1..C5, E1..E5) equal the derived ones: "
             "taken literally they change nothing")


def _run_table_rows(step_ms: float) -> tuple[list, list, list]:
    """The runtime calls: the thesis's rows, run with the derived model and with the variant."""
    from beetleleg_gen.batch import run_cases
    from beetleleg_gen.thesis_data import load_rows

    rows = [r for r in load_rows() if r.model in CONSEQUENCE_MODELS]
    cases = [(r.model, r.x_mm, r.y_mm, r.T2, r.t_f) for r in rows]
    variant_cases = [(CONSEQUENCE_MODELS[m], x, y, T2, tf) for m, x, y, T2, tf in cases]
    return rows, run_cases(cases, step_ms=step_ms), run_cases(variant_cases, step_ms=step_ms)


def _difference_row(r, ours: dict, printed: dict) -> dict:
    row = {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f,
           "stop_reason": ours["stop_reason"], "stop_reason_printed": printed["stop_reason"]}
    for q in QUANTITIES:
        row[q] = ours[q]
        row[q + "_printed"] = printed[q]
        row["d_" + q] = printed[q] - ours[q]
    return row


def _summary(rows: list[dict], quantities=QUANTITIES) -> dict:
    """Median and worst absolute (and, except for ytravel, relative) difference per quantity."""
    summary = {}
    for q in quantities:
        d = [abs(r["d_" + q]) for r in rows]
        rel = [abs(r["d_" + q]) / abs(r[q]) for r in rows if q != "ytravel_mm" and r[q]]
        summary[q] = {"median_abs": median(d), "worst_abs": max(d)}
        if rel:
            summary[q].update({"median_rel": median(rel), "worst_rel": max(rel)})
    return summary


def consequences(step_ms: float = 0.1) -> dict:
    """What the printed coefficients, taken literally, do to the thesis's table quantities.

    Parameters
    ----------
    step_ms : float
        RK4 step of both runs.

    Returns
    -------
    dict
        ``rows``: per row the derived and printed-coefficient results and their
        differences; ``summary``: median and worst absolute difference per
        quantity; ``two_link``: why no two-link variant is needed; ``step_ms``.
    """
    rows, ours, printed = _run_table_rows(step_ms)
    out_rows = [_difference_row(r, a, b) for r, a, b in zip(rows, ours, printed)]
    return {"step_ms": step_ms, "rows": out_rows, "summary": _summary(out_rows), "two_link": _TWO_LINK}

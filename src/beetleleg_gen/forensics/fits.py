"""Two fits, shown as identification evidence only: the two-link output length and the knee limit.

No hypothesis has a continuous parameter. These profiles show how sharply Table 6.1 picks the discrete
choices the search made: the length the two-link program wrote its positions with
(:func:`output_length_profile`, for ``two_link_output = unit``) and the knee limit it stopped at
(:func:`theta2_limit_profile`, for ``deg_to_rad``).
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics import runtime
from beetleleg_gen.forensics.emulation import record_index, row_trace, unit_link_params
from beetleleg_gen.forensics.hypotheses import PROPERTIES, Hypothesis, steps_per_record
from beetleleg_gen.forensics.matching import printed_decimals, published_rows, rounds_to, row_key
from beetleleg_gen.thesis_data import ThesisRow

__all__ = ["output_length_profile", "theta2_limit_profile"]


def _two_link_rows() -> list[ThesisRow]:
    return [r for r in published_rows() if r.model == "two-link"]


def _fit_length(a: np.ndarray, b: np.ndarray) -> dict:
    """Least-squares ``L`` of ``b = L a`` with its standard error from the residuals: ``{L_mm, se_mm, n}``."""
    L = float(a @ b / (a @ a))
    res = b - L * a
    se = float(np.sqrt(res @ res / (len(b) - 1) / (a @ a)))
    return {"L_mm": L, "se_mm": se, "n": len(b)}


def _unit_travel(hyp: Hypothesis, rows: list[ThesisRow]) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the body's travel under ``hyp`` with both link lengths 1: x and y (y: rows with a printed
    ytravel only), in cm per cm of link length (the generated body position, :func:`unit_link_params`)."""
    opts = hyp.run_options("two-link")
    n = steps_per_record(hyp.values["record_ms"], float(opts["step_ms"]))
    unit = unit_link_params(runtime.param_vector("two-link", opts["params"]))
    ax, ay = [], []
    for r in rows:
        tr = row_trace("two-link", r, opts)
        last = record_index(len(tr.t_ms), n, hyp.values["record_stop"], opts["event_mode"])
        (x0, y0), (x1, y1) = runtime.body_positions_cm("two-link", tr.angles[[0, last]], unit)
        ax.append(x1 - x0)
        if r.ytravel_mm is not None:
            ay.append(y1 - y0)
    return np.asarray(ax), np.asarray(ay)


def output_length_profile(hyp: Hypothesis, lengths_mm=None) -> dict:
    """How sharply Table 6.1 picks the link length the two-link program wrote its positions with.

    Every published Table 6.1 row is run under ``hyp`` (its stop, step, limits and record rule); the
    body's travel is then written as ``x = L (cos th1 - cos(th1 + th2))``, ``y = L (sin th1 - sin(th1 + th2))``
    for each trial ``L`` (both links the same length, mm). Reported: matched cells per ``L``, and ``L``
    fitted by least squares to the printed xtravel and ytravel -- separately and together -- with its
    standard error (from the residuals). The fit is evidence only; the hypothesis itself is the
    discrete ``two_link_output = unit`` (L = 10 mm, the printed ``1.``).

    Returns
    -------
    dict
        ``profile``: list of ``{L_mm, x_matches, y_matches, n_x, n_y, x_median_rel_pct}``; ``fit``:
        ``{x, y, both}`` each ``{L_mm, se_mm, n}``.
    """
    if lengths_mm is None:
        lengths_mm = [round(9.0 + 0.1 * k, 1) for k in range(21)]
    rows = _two_link_rows()
    dec = printed_decimals()
    ax, ay = _unit_travel(hyp, rows)
    px = np.asarray([r.xtravel_mm for r in rows])
    dx = [dec[row_key(r)]["xtravel_mm"] for r in rows]
    with_y = [r for r in rows if r.ytravel_mm is not None]
    py = np.asarray([r.ytravel_mm for r in with_y])
    dy = [dec[row_key(r)]["ytravel_mm"] for r in with_y]
    profile = []
    for L in lengths_mm:
        xs, ys = L * ax, L * ay
        profile.append({"L_mm": float(L), "x_matches": int(sum(rounds_to(v, q, d) for v, q, d in zip(xs, px, dx))),
                        "y_matches": int(sum(rounds_to(v, q, d) for v, q, d in zip(ys, py, dy))),
                        "n_x": len(px), "n_y": len(py),
                        "x_median_rel_pct": float(np.median(np.abs(xs - px) / np.abs(px)) * 100)})
    return {"profile": profile, "fit": {"x": _fit_length(ax, px), "y": _fit_length(ay, py),
                                        "both": _fit_length(np.concatenate([ax, ay]), np.concatenate([px, py]))}}


def theta2_limit_profile(hyp: Hypothesis, limits_deg=None) -> dict:
    """How sharply Table 6.1's times pick the knee limit the two-link program stopped at.

    Every published Table 6.1 row is run under ``hyp`` with the upper theta2 limit set to each trial
    value (degrees, as the angle acts); reported: time cells matched per value, the interval of values
    that match the most, and where each ``deg_to_rad`` option puts 140 deg. The interval is fitted to
    the data (evidence only); the hypothesis is the discrete ``deg_to_rad`` option.
    """
    if limits_deg is None:
        limits_deg = [round(139.8 + 0.01 * k, 2) for k in range(81)]
    if hyp.values["record_ms"] is not None and hyp.values["time_from"] != "steps":
        raise InputError("theta2_limit_profile times runs by their step count: it needs time_from=steps")
    rows = _two_link_rows()
    opts = hyp.run_options("two-link")
    base = dict(opts["limits_deg"] or {})
    dec = printed_decimals()

    def matches(hi):
        lim = dict(base) | {"theta2": (base.get("theta2", (None, None))[0], hi)}
        ends = runtime.run_ends("two-link", [r.x_mm for r in rows], [r.y_mm for r in rows], [r.T2 for r in rows],
                                None, params=opts["params"], step_ms=opts["step_ms"], event_mode=opts["event_mode"],
                                limits_deg=lim)
        return int(sum(rounds_to(float(t), r.time_ms, dec[row_key(r)]["time_ms"])
                       for t, r in zip(ends.time_ms, rows)))
    profile = [{"theta2_max_deg": float(v), "time_matches": matches(v)} for v in limits_deg]
    best = max(p["time_matches"] for p in profile)
    top = [p["theta2_max_deg"] for p in profile if p["time_matches"] == best]
    at = [i for i, p in enumerate(profile) if p["time_matches"] == best]
    options = []
    for o in PROPERTIES["deg_to_rad"]:
        acting = math.degrees(140.0 * o.value)
        options.append({"deg_to_rad": o.label, "theta2_max_acting_deg": acting, "time_matches": matches(acting)})
    return {"profile": profile, "n": len(rows), "best_matches": best, "best_interval_deg": [min(top), max(top)],
            "contiguous": at == list(range(at[0], at[-1] + 1)), "options": options}

"""Torque tuning in compiled code: scan a T2 grid for a sign change of ytravel, then Brent's method.

Model-independent numba code in *reverse communication*: the generated tuner
owns the loop, runs the model where these functions ask (one run with T2 on its
driven joints gives ``(ytravel_mm, reason, steps)``) and reports the result back
-- no function is passed into compiled code, so the kernels stay cacheable by
numba. The states are tuples of floats laid out as the ``SCAN_*`` and
``BRENT_*`` positions. :func:`tune_result` writes the TUNE_OWN_FIELDS of
:data:`~beetleleg_gen.solvers.layout.TUNE_FIELDS`; the tuner adds the tuned
run's OUT_FIELDS itself (see :mod:`beetleleg_gen.tune` for the statuses).

Examples
--------
>>> import numpy as np
>>> from beetleleg_gen.solvers.layout import N_TUNE, TUNE_STATUS, TUNE_STATUS_CODE
>>> def f(T2):                                   # ytravel crosses 0 at T2 = 1234.5
...     return (T2 - 1234.5) / 100.0, 1.0, 10.0
>>> grid = np.arange(100.0, 4001.0, 50.0)
>>> sc = scan_start(grid[0], *f(grid[0]))
>>> k = 1
>>> while scan_goes_on(sc) and k < len(grid):
...     sc = scan_told(sc, grid[k], *f(grid[k]))
...     k += 1
>>> st, status = brent_start(sc), BRENT_EVALUATE
>>> while scan_bracketed(sc):
...     st, status = brent_step(st, 1e-3, 0.0, 200)
...     if status != BRENT_EVALUATE:
...         break
...     st = brent_told(st, *f(st[BRENT_B])[:2])
>>> res = np.full(N_TUNE, np.nan)
>>> T2 = tune_result(sc, st, status, grid[0], res)
>>> TUNE_STATUS[int(res[TUNE_STATUS_CODE])], round(T2, 6)
('ok', 1234.5)

The same decisions one run at a time (what the generated tuners drive, tune_lanes in lock-step lanes):
the tuner asks for a T2, is told the run's result, and ends with the run at the tuned T2.

>>> from beetleleg_gen.solvers.layout import N_OUT, TUNE_RUNS
>>> row, res2 = np.empty(TUNER_SIZE), np.empty(N_TUNE)
>>> t = tuner_start(row, grid, res2)
>>> while row[TUNER_PHASE] != PHASE_DONE:
...     t = tuner_told(row, grid, *f(t), np.zeros(N_OUT), 1e-3, 0.0, 200, res2)
>>> bool(np.array_equal(res2[:TUNE_RUNS], res[:TUNE_RUNS], equal_nan=True)), int(res2[TUNE_RUNS] - res[TUNE_RUNS])
(True, 1)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from beetleleg_gen.solvers.layout import (
    TUNE_ITERATIONS, TUNE_JUMP, TUNE_MAXITER, TUNE_NAN, TUNE_NO_BRACKET, TUNE_OK, TUNE_REASON_HI, TUNE_REASON_LO,
    TUNE_RUN_OUT, TUNE_RUNS, TUNE_SCAN_REASON_CHANGES, TUNE_STATUS_CODE, TUNE_T2, TUNE_T2_CLOSEST, TUNE_T2_HI, TUNE_T2_LO,
    TUNE_T2_STOPS_AT_START, TUNE_T2_TOL, TUNE_YTRAVEL_CLOSEST_MM, TUNE_YTRAVEL_HI_MM, TUNE_YTRAVEL_LO_MM)

__all__ = ["scan_start", "scan_goes_on", "scan_told", "scan_bracketed", "brent_start", "brent_step", "brent_told",
           "tune_result", "BRENT_EVALUATE", "BRENT_B", "TUNER_SIZE", "TUNER_PHASE", "PHASE_DONE", "tuner_start",
           "tuner_told"]

#: twice the float64 machine epsilon: the bracket width below which T2 cannot be resolved (relative)
TWO_EPS = 4.440892098500626e-16


#: positions in the scan's state tuple: the current bracket end (ta, fa, ra) and the last point
#: (tb, fb, rb), the closest approach to ytravel = 0, the first T2 whose run stopped at t = 0,
#: counters, and flags (1.0 / 0.0): every value finite, the first run moved, an exact zero hit, a
#: sign change bracketed, a later run stopped at t = 0
SCAN_TA, SCAN_FA, SCAN_RA, SCAN_TB, SCAN_FB, SCAN_RB, SCAN_F_FIRST, SCAN_R_FIRST, SCAN_T_BEST, SCAN_F_BEST, \
    SCAN_T_START_STOP, SCAN_RUNS, SCAN_CHANGES, SCAN_FINITE, SCAN_MOVED, SCAN_EXACT, SCAN_BRACKET, \
    SCAN_STOPPED = range(18)


@njit(cache=False, inline='always')
def scan_start(t, f, r, steps):
    """The scan after its first run: at ``t`` (dyne*cm) ytravel ``f`` (mm), stop reason ``r``, ``steps``.

    A run that stopped at t = 0 (``steps == 0``: a constraint fails at the start) ends the
    scan at once: every larger T2 stops at once too.
    """
    moved = steps > 0.0
    return (t, f, r, t, f, r, f, r, t, f, np.nan if moved else t, 1.0, 0.0,
            1.0 if math.isfinite(f) else 0.0, 1.0 if moved else 0.0, 1.0 if (moved and f == 0.0) else 0.0, 0.0, 0.0)


@njit(cache=False, inline='always')
def scan_goes_on(sc):
    """Whether the scan wants the next grid point: it has moved, found no exact zero and no bracket, and
    no run stopped at t = 0."""
    return sc[SCAN_MOVED] == 1.0 and sc[SCAN_EXACT] == 0.0 and sc[SCAN_BRACKET] == 0.0 and sc[SCAN_STOPPED] == 0.0


@njit(cache=False, inline='always')
def scan_bracketed(sc):
    """Whether the scan found a sign change of ytravel (Brent's method takes over)."""
    return sc[SCAN_BRACKET] == 1.0


@njit(cache=False, inline='always')
def scan_told(sc, t, f, r, steps):
    """The scan after the run at the next grid point ``t``: ytravel ``f``, reason ``r``, ``steps``."""
    (ta, fa, ra, tb, fb, rb, f_first, r_first, t_best, f_best, t_start_stop, runs, changes,
     finite, moved, exact, bracket, stopped) = sc
    runs += 1.0
    if steps == 0.0:
        return (ta, fa, ra, tb, fb, rb, f_first, r_first, t_best, f_best, t, runs, changes, finite, moved, exact,
                bracket, 1.0)
    tb = t
    fb = f
    rb = r
    if not math.isfinite(fb):
        finite = 0.0
    elif not math.isfinite(f_best) or abs(fb) < abs(f_best):
        t_best = tb
        f_best = fb
    if rb != ra:
        changes += 1.0
    if fb == 0.0:
        exact = 1.0
        ta = tb
        fa = fb
        ra = rb
    elif (fa < 0.0 and fb > 0.0) or (fa > 0.0 and fb < 0.0):
        bracket = 1.0
    else:
        ta = tb
        fa = fb
        ra = rb
    return (ta, fa, ra, tb, fb, rb, f_first, r_first, t_best, f_best, t_start_stop, runs, changes, finite, moved,
            exact, bracket, stopped)


#: what brent_step asks for next: evaluate f at the state's b (BRENT_B), then call brent_told
BRENT_EVALUATE = -1
#: positions in Brent's state tuple
BRENT_A, BRENT_FA, BRENT_RA, BRENT_B, BRENT_FB, BRENT_RB, BRENT_C, BRENT_FC, BRENT_RC, BRENT_D, BRENT_E, \
    BRENT_ITERS, BRENT_T_BEST, BRENT_F_BEST = range(14)


@njit(cache=False, inline='always')
def brent_start(sc):
    """Brent's state for the scan's bracket ``[ta, tb]`` (ytravel of opposite sign at its ends).

    It carries the point with the smallest ``|f|`` seen so far, kept up to date; the state is a
    tuple of floats laid out as the ``BRENT_*`` positions.
    """
    a, fa, ra, b, fb, rb = sc[SCAN_TA], sc[SCAN_FA], sc[SCAN_RA], sc[SCAN_TB], sc[SCAN_FB], sc[SCAN_RB]
    return (a, fa, ra, b, fb, rb, a, fa, ra, b - a, b - a, 0.0, sc[SCAN_T_BEST], sc[SCAN_F_BEST])


@njit(cache=False, inline='always')
def brent_step(st, tol_mm, tol_T2, maxiter):
    """One step of Brent's method: ``(state, BRENT_EVALUATE)`` with the next point to evaluate at
    ``state[BRENT_B]``, or ``(state, status)`` when done.

    Inverse quadratic / secant steps safeguarded by bisection, until ``|f| <= tol_mm``
    (TUNE_OK) or the bracket is narrower than ``tol_T2 + 2 eps |b|``: TUNE_T2_TOL when
    ``tol_T2`` stopped it, TUNE_JUMP when only float resolution did (a sign change with no
    zero). ``maxiter`` evaluations give TUNE_MAXITER, a non-finite value TUNE_NAN. The final
    bracket is ``b`` (the best point) and ``c`` with their values and tags.
    """
    a, fa, ra, b, fb, rb, c, fc, rc, d, e, iters, t_best, f_best = st
    if (fb > 0.0) == (fc > 0.0):
        c = a
        fc = fa
        rc = ra
        d = b - a
        e = d
    if abs(fc) < abs(fb):
        a = b
        fa = fb
        ra = rb
        b = c
        fb = fc
        rb = rc
        c = a
        fc = fa
        rc = ra
    tol1 = TWO_EPS * abs(b) + 0.5 * tol_T2
    m = 0.5 * (c - b)
    status = BRENT_EVALUATE
    if not math.isfinite(fb):
        status = TUNE_NAN
    elif abs(fb) <= tol_mm:
        status = TUNE_OK
    elif abs(m) <= tol1:
        status = TUNE_JUMP if abs(m) <= TWO_EPS * abs(b) else TUNE_T2_TOL
    elif iters >= maxiter:
        status = TUNE_MAXITER
    if status != BRENT_EVALUATE:
        return (a, fa, ra, b, fb, rb, c, fc, rc, d, e, iters, t_best, f_best), status
    if abs(e) >= tol1 and abs(fa) > abs(fb):
        s = fb / fa
        if a == c:
            pp = 2.0 * m * s
            qq = 1.0 - s
        else:
            qa = fa / fc
            rr = fb / fc
            pp = s * (2.0 * m * qa * (qa - rr) - (b - a) * (rr - 1.0))
            qq = (qa - 1.0) * (rr - 1.0) * (s - 1.0)
        if pp > 0.0:
            qq = -qq
        else:
            pp = -pp
        if 2.0 * pp < min(3.0 * m * qq - abs(tol1 * qq), abs(e * qq)):
            e = d
            d = pp / qq
        else:
            d = m
            e = m
    else:
        d = m
        e = m
    a = b
    fa = fb
    ra = rb
    if abs(d) > tol1:
        b = b + d
    elif m > 0.0:
        b = b + tol1
    else:
        b = b - tol1
    return (a, fa, ra, b, fb, rb, c, fc, rc, d, e, iters, t_best, f_best), status


@njit(cache=False, inline='always')
def brent_told(st, fb, rb):
    """The state after evaluating the proposed point ``state[BRENT_B]``: its value ``fb`` and tag ``rb``."""
    a, fa, ra, b, _, _, c, fc, rc, d, e, iters, t_best, f_best = st
    if math.isfinite(fb) and abs(fb) < abs(f_best):
        t_best = b
        f_best = fb
    return (a, fa, ra, b, fb, rb, c, fc, rc, d, e, iters + 1.0, t_best, f_best)


@njit(cache=False, inline='always')
def tune_result(sc, st, status, t_first, res):
    """Write the TUNE_OWN_FIELDS of one position to ``res`` and return its T2 (NaN when there is none).

    ``sc``: the final scan state; ``st`` and ``status``: Brent's final state and status
    (used only when the scan bracketed a sign change); ``t_first``: the first grid point.
    Statuses: TUNE_OK for an exact zero on the grid or a converged refinement (or
    TUNE_T2_TOL), TUNE_NO_BRACKET when ytravel does not change sign on the grid, TUNE_NAN
    when a scan run gave a non-finite ytravel and there was no bracket; no T2 for
    no_bracket, jump, maxiter and nan. A scan that never moved reports no bracket and no
    closest approach.
    """
    runs = sc[SCAN_RUNS]
    iters = 0.0
    t_best, f_best = sc[SCAN_T_BEST], sc[SCAN_F_BEST]
    lo_t, lo_f, lo_r = t_first, sc[SCAN_F_FIRST], sc[SCAN_R_FIRST]
    hi_t, hi_f, hi_r = sc[SCAN_TB], sc[SCAN_FB], sc[SCAN_RB]
    t2 = np.nan
    code = TUNE_NO_BRACKET
    if sc[SCAN_EXACT] == 1.0:
        code = TUNE_OK
        t2 = sc[SCAN_TA]
        lo_t, lo_f, lo_r = sc[SCAN_TA], sc[SCAN_FA], sc[SCAN_RA]
        hi_t, hi_f, hi_r = sc[SCAN_TA], sc[SCAN_FA], sc[SCAN_RA]
    elif sc[SCAN_BRACKET] == 1.0:
        code = status
        b, fb, rb, c, fc, rc = st[BRENT_B], st[BRENT_FB], st[BRENT_RB], st[BRENT_C], st[BRENT_FC], st[BRENT_RC]
        iters = st[BRENT_ITERS]
        runs += iters
        t_best, f_best = st[BRENT_T_BEST], st[BRENT_F_BEST]
        if b < c:
            lo_t, lo_f, lo_r, hi_t, hi_f, hi_r = b, fb, rb, c, fc, rc
        else:
            lo_t, lo_f, lo_r, hi_t, hi_f, hi_r = c, fc, rc, b, fb, rb
        if code == TUNE_OK or code == TUNE_T2_TOL:
            t2 = b
    elif sc[SCAN_FINITE] == 0.0:
        code = TUNE_NAN
    if sc[SCAN_MOVED] == 0.0:
        t_best = np.nan
        f_best = np.nan
        lo_t = np.nan
        lo_f = np.nan
        lo_r = np.nan
        hi_t = np.nan
        hi_f = np.nan
        hi_r = np.nan
    res[TUNE_STATUS_CODE] = code
    res[TUNE_T2] = t2
    res[TUNE_T2_LO] = lo_t
    res[TUNE_T2_HI] = hi_t
    res[TUNE_YTRAVEL_LO_MM] = lo_f
    res[TUNE_YTRAVEL_HI_MM] = hi_f
    res[TUNE_REASON_LO] = lo_r
    res[TUNE_REASON_HI] = hi_r
    res[TUNE_T2_CLOSEST] = t_best
    res[TUNE_YTRAVEL_CLOSEST_MM] = f_best
    res[TUNE_T2_STOPS_AT_START] = sc[SCAN_T_START_STOP]
    res[TUNE_RUNS] = runs
    res[TUNE_ITERATIONS] = iters
    res[TUNE_SCAN_REASON_CHANGES] = sc[SCAN_CHANGES]
    return t2


#: the whole tuner of one position as a row of floats (:func:`tuner_start`, :func:`tuner_told`): the scan's
#: state (SCAN_*), Brent's (BRENT_*, from TUNER_BRENT), the phase, the next grid index and Brent's status
SCAN_SIZE = SCAN_STOPPED + 1
BRENT_SIZE = BRENT_F_BEST + 1
TUNER_BRENT = SCAN_SIZE
TUNER_PHASE, TUNER_K, TUNER_STATUS = TUNER_BRENT + BRENT_SIZE, TUNER_BRENT + BRENT_SIZE + 1, \
    TUNER_BRENT + BRENT_SIZE + 2
TUNER_SIZE = TUNER_STATUS + 1
#: the phase of a tuner row: the run it asks for is a scan point, a point of Brent's method, or the run at
#: the tuned T2 (whose OUT_FIELDS the result carries); or it asks for none (done)
PHASE_SCAN, PHASE_BRENT, PHASE_FINAL, PHASE_DONE = 0.0, 1.0, 2.0, 3.0


@njit(cache=False, inline='always')
def _scan_of(row):
    """The scan state kept in a tuner row."""
    return (row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9], row[10], row[11],
            row[12], row[13], row[14], row[15], row[16], row[17])


@njit(cache=False, inline='always')
def _brent_of(row):
    """Brent's state kept in a tuner row."""
    b = TUNER_BRENT
    return (row[b], row[b + 1], row[b + 2], row[b + 3], row[b + 4], row[b + 5], row[b + 6], row[b + 7],
            row[b + 8], row[b + 9], row[b + 10], row[b + 11], row[b + 12], row[b + 13])


@njit(cache=False, inline='always')
def _keep_scan(row, sc):
    """The scan state into its place in a tuner row."""
    (row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9], row[10], row[11], row[12],
     row[13], row[14], row[15], row[16], row[17]) = sc


@njit(cache=False, inline='always')
def _keep_brent(row, st):
    """Brent's state into its place in a tuner row."""
    b = TUNER_BRENT
    (row[b], row[b + 1], row[b + 2], row[b + 3], row[b + 4], row[b + 5], row[b + 6], row[b + 7], row[b + 8],
     row[b + 9], row[b + 10], row[b + 11], row[b + 12], row[b + 13]) = st


@njit(cache=False)
def _refine(row, tol_mm, tol_T2, maxiter, t_first, res):
    """After the scan or a point of Brent's method: Brent's next point (dyne*cm), or, when the tuning is
    over (TUNE_OWN_FIELDS written to ``res``), the tuned T2 to run once more (phase PHASE_FINAL) --
    or NaN and phase PHASE_DONE when there is none."""
    sc = _scan_of(row)
    st = _brent_of(row)
    status = row[TUNER_STATUS]
    if scan_bracketed(sc):
        st, status = brent_step(st, tol_mm, tol_T2, maxiter)
        _keep_brent(row, st)
        row[TUNER_STATUS] = status
        if status == BRENT_EVALUATE:
            row[TUNER_PHASE] = PHASE_BRENT
            return st[BRENT_B]
    t2 = tune_result(sc, st, status, t_first, res)
    row[TUNER_PHASE] = PHASE_DONE if math.isnan(t2) else PHASE_FINAL
    return t2


@njit(cache=False, inline='always')
def tuner_start(row, grid, res):
    """A position's tuning begins: ``res`` (TUNE_FIELDS) all NaN, the T2 of its first run returned (dyne*cm)."""
    for k in range(res.shape[0]):
        res[k] = np.nan
    row[TUNER_PHASE] = PHASE_SCAN
    row[TUNER_K] = 0.0
    row[TUNER_STATUS] = BRENT_EVALUATE
    return grid[0]


@njit(cache=False)
def tuner_told(row, grid, f, r, steps, out, tol_mm, tol_T2, maxiter, res):
    """The run the tuner asked for gave ytravel ``f`` (mm), stop reason ``r`` and ``steps``, its OUT_FIELDS
    ``out``: the T2 of the next run (dyne*cm); or the position is done -- ``row[TUNER_PHASE]`` is
    PHASE_DONE, ``res`` complete, NaN returned.

    The decisions of the loop scan -> Brent -> the run at the tuned T2, one run at a time, so that a
    driver can run them where it likes (one position after another, or positions in lock-step lanes);
    every driver gives the same results, bit for bit. (A driver loops on the phase, not on a NaN T2.)
    """
    phase = row[TUNER_PHASE]
    if phase == PHASE_FINAL:
        row[TUNER_PHASE] = PHASE_DONE
        res[TUNE_RUNS] += 1
        for k in range(out.shape[0]):
            res[TUNE_RUN_OUT + k] = out[k]
        return np.nan
    if phase == PHASE_BRENT:
        _keep_brent(row, brent_told(_brent_of(row), f, r))
        return _refine(row, tol_mm, tol_T2, maxiter, grid[0], res)
    k = int(row[TUNER_K])
    sc = scan_start(grid[0], f, r, steps) if k == 0 else scan_told(_scan_of(row), grid[k], f, r, steps)
    _keep_scan(row, sc)
    k += 1
    row[TUNER_K] = k
    if scan_goes_on(sc) and k < grid.shape[0]:
        return grid[k]
    _keep_brent(row, brent_start(sc))
    return _refine(row, tol_mm, tol_T2, maxiter, grid[0], res)

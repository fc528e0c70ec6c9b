"""lambdify + ``scipy.integrate.solve_ivp`` as a contender: the lambdified equations integrated adaptively,
a terminal event per stop constraint; gated at the loosest rtol that meets the accuracy, timed there.

Examples
--------
>>> from beetleleg_gen.bench.contenders.lambdified import Lambdified
>>> from beetleleg_gen.kernels import get_model
>>> m = get_model("two-link")
>>> p = m.params()
>>> run = solve_ivp_run(Lambdified(m, "free"), m.initial_state(6.0, 8.0, p), p, m.torques(1450.0), float("inf"),
...                     "DOP853", 1e-8, 1e-11)
>>> m.stop_reasons[run[1]], bool(run[0] > 0 and run[3] > run[2])
('theta2_max', True)
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.config import ATOL_PER_RTOL, T_MAX_S
from beetleleg_gen.bench.gate import accuracy_gate
from beetleleg_gen.bench.timing import rate, time_call

__all__ = ["solve_ivp_run", "bench_solve_ivp"]


def _event(lam, c: kc.StopConstraint, p, tau, t_f):
    """The event function of one stop constraint, or None for a joint limit that is not there (inf)."""
    if c.kind in ("min", "max"):
        return (lambda t, y: c.value(y, 0.0, 0.0, t_f)) if math.isfinite(c.bound) else None
    if c.kind == "ground":
        return lambda t, y: c.value(y, lam.body(y, p, tau)[1], 0.0, t_f)
    return lambda t, y: c.value(y, 0.0, lam.hold_torque(y, p, tau), t_f)


def solve_ivp_run(lam, y0, p, tau, t_f, method, rtol, atol, t_max=T_MAX_S):
    """One run with scipy's solve_ivp, a terminal event per finite stop constraint.

    Returns ``(xtravel_mm, reason, steps, nfev)``.
    """
    from scipy.integrate import solve_ivp

    events, reasons = [], []
    for c in lam.stops:
        ev = _event(lam, c, p, tau, t_f)
        if ev is not None:
            ev.terminal = True
            ev.direction = -1
            events.append(ev)
            reasons.append(c.reason)

    def fun(t, y):
        return lam.rhs(y, p, tau)[0]
    sol = solve_ivp(fun, (0.0, t_max), np.asarray(y0, dtype=float), method=method, rtol=rtol, atol=atol,
                    events=events)
    x0 = lam.body(y0, p, tau)[0]
    reason, t_end, y_end = lam.max_time_reason, sol.t[-1], sol.y[:, -1]
    for e, r in enumerate(reasons):
        if len(sol.t_events[e]) and sol.t_events[e][0] <= t_end:
            reason, t_end, y_end = r, sol.t_events[e][0], sol.y_events[e][0]
    x1 = lam.body(y_end, p, tau)[0]
    return (x1 - x0) * 10.0, reason, len(sol.t) - 1, sol.nfev


def bench_solve_ivp(lam, method: str, rc, ref, s) -> dict:
    """The loosest rtol of ``s.rtol_list`` meeting the gate on the runs set ``rc`` (reference ``ref``), then
    timed there. Returns the contender's part of bench.json."""
    entry: dict = {"set": "runs", "method": method, "atol_per_rtol": ATOL_PER_RTOL, "tries": [], "accurate": False,
                   "how": "sympy lambdify (cse) of M and tau - C - G, numpy.linalg.solve, scipy solve_ivp with a "
                          "terminal event per stop constraint"}

    def all_runs(rtol, atol):
        return [solve_ivp_run(lam, rc.y0s[i], rc.ps[i], rc.taus[i], rc.t_fs[i], method, rtol, atol)
                for i in range(len(rc))]
    for rtol in s.rtol_list:
        atol = rtol * ATOL_PER_RTOL
        out = all_runs(rtol, atol)
        g = accuracy_gate(ref.xtravel_mm, [o[0] for o in out], ref.reasons, [o[1] for o in out])
        entry["tries"].append({"rtol": rtol, "max_xtravel_error_mm": g["max_xtravel_error_mm"],
                               "accurate": g["accurate"]})
        if g["accurate"]:
            steps, nfev = int(sum(o[2] for o in out)), int(sum(o[3] for o in out))
            t = time_call(lambda: all_runs(rtol, atol), s.repeats, 0.0)
            entry.update(rtol=rtol, atol=atol, gate={"runs": g}, accurate=True, nfev=nfev,
                         steps_note="adaptive steps, not comparable with fixed RK4 steps",
                         **rate(t, len(rc), steps))
            break
    return entry

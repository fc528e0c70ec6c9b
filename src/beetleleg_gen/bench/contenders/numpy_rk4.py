"""A plain numpy RK4 loop as a contender: the generated run loop's algorithm (RK4 with the next step's
first slope reused, the stop located inside the last step by Illinois regula falsi) written in Python over
the lambdified right-hand side.

Examples
--------
The three-link leg held by friction, slipping at joint 3 after 61 steps of 1 ms:

>>> from beetleleg_gen.kernels import get_model
>>> from beetleleg_gen.bench.contenders.lambdified import Lambdified
>>> leg = get_model("three-link")
>>> params = leg.params()
>>> x_mm, reason, steps = rk4_run(Lambdified(leg, "locked"), leg.initial_state(4.0, 12.0, params), params,
...                               leg.torques(1000.0), leg.friction_default, 1e-3)
>>> leg.stop_reasons[reason], steps, round(float(x_mm), 3)
('joint3_slip', 61, 6.402)
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.solvers.layout import AUX_BODY_X_CM

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.cases import subset
from beetleleg_gen.bench.config import T_MAX_S
from beetleleg_gen.bench.gate import Results, choose_h, entry
from beetleleg_gen.bench.timing import rate, time_call

__all__ = ["rk4_run", "bench_numpy_rk4"]


def _step(f, p, tau, y, k1, hs):
    """One RK4 step of size ``hs`` from ``y`` whose first slope ``k1`` is known."""
    k2 = f(y + 0.5 * hs * k1, p, tau)[0]
    k3 = f(y + 0.5 * hs * k2, p, tau)[0]
    k4 = f(y + hs * k3, p, tau)[0]
    return y + hs / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _locate(lam, p, tau, t_f, h, k, y, k1, ga, gb):
    """Where in the step (0, h] constraint ``k`` falls to 0: Illinois regula falsi on the RK4 step's end,
    from its values ``ga`` at the start and ``gb`` at the end."""
    a, b, fa, fb, side = 0.0, h, ga, gb, 0
    for _ in range(200):
        if b - a <= 1e-14:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not a < c < b:
            c = 0.5 * (a + b)
        yc = _step(lam.rhs, p, tau, y, k1, c)
        fc = lam.constraints(yc, lam.rhs(yc, p, tau)[1], t_f)[k]
        if fc <= 0.0:
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
    return b


def rk4_run(lam, y0, p, tau, t_f, h, t_max=T_MAX_S):
    """The generated run loop written in Python (RK4, k1 reuse, Illinois event location).

    Returns ``(xtravel_mm, reason, steps)``.
    """
    f, con = lam.rhs, lam.constraints
    y = np.array(y0, dtype=float)
    k1, aux = f(y, p, tau)
    g = con(y, aux, t_f)
    x_start = aux[AUX_BODY_X_CM]
    hit0 = np.flatnonzero(g <= 0.0)
    if len(hit0):
        return 0.0, lam.stops[int(hit0[0])].reason, 0
    reason, steps = lam.max_time_reason, 0
    for s in range(int(math.ceil(t_max / h))):
        yn = _step(f, p, tau, y, k1, h)
        k1n, auxn = f(yn, p, tau)
        gn = con(yn, auxn, t_f)
        fired = np.flatnonzero(gn <= 0.0)
        steps = s + 1
        if len(fired):
            best, hit = h, -1
            for c in fired:
                tc = _locate(lam, p, tau, t_f, h, int(c), y, k1, g[c], gn[c])
                if hit < 0 or tc < best:
                    best, hit = tc, int(c)
            if best < h:
                yn = _step(f, p, tau, y, k1, best)
                auxn = f(yn, p, tau)[1]
            aux, reason = auxn, lam.stops[hit].reason
            break
        y, k1, g, aux = yn, k1n, gn, auxn
    return (aux[AUX_BODY_X_CM] - x_start) * 10.0, reason, steps


def bench_numpy_rk4(lam, rc, ref: Results, s, h_numba_ms) -> dict:
    """The generated run loop written in Python over numpy arrays, timed on the runs set (its first case
    only with --quick). Being the kernel's algorithm, it starts from the kernel's step (equal work per
    step) and goes finer only if that step is not accurate on its cases."""
    k = 1 if s.quick else len(rc)
    sub = subset(rc, k)
    ref_sub = {"runs": Results(ref.xtravel_mm[:k], ref.reasons[:k], ref.steps[:k])}

    def results_at(h, _set):
        out = [rk4_run(lam, sub.y0s[i], sub.ps[i], sub.taus[i], sub.t_fs[i], h) for i in range(k)]
        return Results(np.array([o[0] for o in out]), np.array([o[1] for o in out]), np.array([o[2] for o in out]))
    h_list = [h for h in s.h_list_ms if h_numba_ms is None or h <= h_numba_ms]
    ch = choose_h("numpy_rk4", results_at, ref_sub, h_list)
    e = entry(ch, "runs", cases=k, how="RK4 + Illinois event location in Python, the lambdified right-hand side")
    if ch["h_ms"] is not None:
        h = ch["h_ms"] / 1000.0
        t = time_call(lambda: results_at(h, "runs"), max(2, min(3, s.repeats)), 0.0)
        e.update(rate(t, k, int(ch["results"]["runs"].steps.sum())))
    return e

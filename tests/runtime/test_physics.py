"""Physics of the generated kernels: energy, convergence order, agreement with scipy's DOP853."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beetleleg_gen.kernels import get_model
from beetleleg_gen.simulate import simulate


def _energy_along(model, frictionless, x, y, T2, step_ms):
    m = get_model(model)
    r = simulate(model, x, y, T2, frictionless=frictionless, step_ms=step_ms, trajectory=True)
    p = m.params()
    E = np.array([m.kernel("energy")(row[1:1 + 2 * m.n].copy(), p) for row in r.trajectory])
    return m, r, E


@pytest.mark.parametrize("model,frictionless", [("two-link", False), ("three-link", True), ("three-link", False)])
def test_energy_is_conserved_without_torque_or_friction(model, frictionless):
    """T2 = 0: gravity only (three-link locked: the hold torque does no work on a fixed joint)."""
    m, r, E = _energy_along(model, frictionless, 6, 8, 0.0, 0.01)
    assert r.steps > 100
    scale = abs(E[0])
    assert np.max(np.abs(E - E[0])) / scale < 1e-9


def test_energy_gain_equals_the_knee_torque_work():
    """dE = T2 * (theta2 - theta2_0): the driven joint is the only source of work."""
    m, r, E = _energy_along("two-link", False, 6, 8, 1450.0, 0.01)
    th2 = r.trajectory[:, 2]
    work = 1450.0 * (th2 - th2[0])
    assert np.max(np.abs(E - E[0] - work)) / np.max(np.abs(work)) < 1e-9


@pytest.mark.parametrize("model,mode,T,ns", [
    ("two-link", "free", 0.02, (25, 50, 100)),
    ("three-link", "locked", 0.02, (25, 50, 100)),
    ("three-link", "free", 0.005, (100, 200, 400)),   # the free body link spins up within ~10 ms
])
def test_rk4_converges_at_fourth_order(model, mode, T, ns):
    m = get_model(model)
    p = m.params()
    tau = m.torques(1400.0)
    y0 = m.initial_state(6, 8, p)
    step = m.kernel("rk4_step")
    code = m.interface.mode_code(mode)

    def integrate(n):
        y = y0.copy()
        for _ in range(n):
            y = step(code, y, T / n, p, tau)
        return y

    ref = integrate(6400)
    errs = [np.max(np.abs(integrate(n) - ref)) for n in ns]
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(3.8 < o < 4.3 for o in orders), orders


def _scipy_run(model, mode, x, y, T2, t_f=math.inf):
    m = get_model(model)
    p = m.params()
    tau = m.torques(T2)
    y0 = m.initial_state(x, y, p)
    ev = m.kernel("eval_rhs")
    code = m.interface.mode_code(mode)
    mod = m.module
    stops = mod.DEFAULT_SETTINGS
    ncon = mod.N_CON

    def aux_of(yv):
        dy, aux = np.empty(2 * m.n), np.empty(mod.N_AUX)
        ev(code, np.ascontiguousarray(yv), p, tau, dy, aux)
        return aux

    def make(k):
        def g(t, yv):
            out = np.empty(ncon)
            m.kernel("constraints")(np.ascontiguousarray(yv), aux_of(yv), stops, t_f, out)
            return out[k]
        g.terminal = True
        g.direction = -1
        return g

    rhs = m.kernel("rhs")
    sol = solve_ivp(lambda t, yv: rhs(code, t, yv, p, tau), (0, 1.0), y0, method="DOP853",
                    rtol=1e-12, atol=1e-12, events=[make(k) for k in range(ncon)])
    hits = [(ts[0], k) for k, ts in enumerate(sol.t_events) if len(ts)]
    t_end, k = min(hits)
    y_end = sol.y_events[k][0]
    a0, a1 = aux_of(y0), aux_of(y_end)
    bx, by = mod.AUX_BODY_X_CM, mod.AUX_BODY_Y_CM
    return t_end * 1e3, (a1[bx] - a0[bx]) * 10, (a1[by] - a0[by]) * 10, m.stop_reasons[mod.REASON_FIRST_STOP + k]


@pytest.mark.parametrize("model,x,y,T2,tf", [("two-link", 6, 8, 1450, None), ("two-link", 10, 8, 1650, None),
                                             ("three-link", 6, 8, 1400, 10.0)])
def test_run_agrees_with_scipy_dop853_at_tight_tolerance(model, x, y, T2, tf):
    ours = simulate(model, x, y, T2, tf, step_ms=0.01)
    mode = "locked" if tf is not None else "free"
    t, xt, yt, reason = _scipy_run(model, mode, x, y, T2, tf if tf is not None else math.inf)
    assert ours.stop_reason == reason
    assert abs(ours.time_ms - t) < 1e-6
    assert abs(ours.xtravel_mm - xt) < 1e-6 and abs(ours.ytravel_mm - yt) < 1e-6


@pytest.mark.parametrize("model,x,y,T2,tf,kw", [
    ("three-link", 6, 8, 1400, None, {"frictionless": True}),
    ("three-link", 8, 18, 1500, None, {"frictionless": True}),
    ("three-link", 6, 8, 1e6, math.inf, {}),
    ("two-link", 6, 8, 1e10, None, {}),
], ids=["frictionless", "frictionless 8,18", "never slips, T2 1e6", "two-link T2 1e10"])
def test_the_default_run_agrees_with_scipy_dop853_where_the_motion_is_hard(model, x, y, T2, tf, kw):
    """The runs h = 0.1 ms got wrong (the released joint, huge torques): converged, and within the
    convergence tolerances of an independent tight DOP853 solution."""
    from beetleleg_gen.convergence import TOL_TIME_MS, TOL_TRAVEL_MM

    ours = simulate(model, x, y, T2, tf, **kw)
    mode = "free" if kw.get("frictionless") or model == "two-link" else "locked"
    t, xt, yt, reason = _scipy_run(model, mode, x, y, T2, tf if tf is not None else math.inf)
    assert ours.converged is True and ours.stop_reason == reason
    assert abs(ours.time_ms - t) <= TOL_TIME_MS
    assert abs(ours.xtravel_mm - xt) <= TOL_TRAVEL_MM and abs(ours.ytravel_mm - yt) <= TOL_TRAVEL_MM

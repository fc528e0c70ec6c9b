"""Generated kernels evaluate to the same numbers as the symbolic equations."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from beetleleg_gen.kernels import get_model


def _numeric(eom, expr, q, qd, tau=None):
    ch = eom.chain
    subs = ch.param_values()
    subs.update(dict(zip(ch.q, q)))
    subs.update(dict(zip(ch.qd, qd)))
    if tau is not None:
        subs.update(dict(zip(eom.tau, tau)))
    return np.array(sp.Matrix(expr).subs(subs).evalf(30), dtype=float)


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_mass_matrix_velocity_and_gravity_kernels_match_sympy(eoms, model):
    eom, m = eoms[model], get_model(model)
    rng = np.random.default_rng(7)
    p = m.params()
    for _ in range(5):
        q = rng.uniform(-3, 3, m.n)
        qd = rng.uniform(-30, 30, m.n)
        np.testing.assert_allclose(m.kernel("mass_matrix")(q, p), _numeric(eom, eom.M, q, qd), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(m.kernel("velocity_terms")(q, qd, p), _numeric(eom, eom.C, q, qd).ravel(),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(m.kernel("gravity_terms")(q, p), _numeric(eom, eom.G, q, qd).ravel(),
                                   rtol=1e-12, atol=1e-12)
        y = np.concatenate([q, qd])
        e_sym = float(eom.energy.subs(eom.chain.param_values()).subs(dict(zip(eom.chain.state, y))))
        assert abs(m.kernel("energy")(y, p) - e_sym) <= 1e-12 * abs(e_sym) + 1e-12


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_free_rhs_solves_the_equations_of_motion(eoms, model):
    eom, m = eoms[model], get_model(model)
    rng = np.random.default_rng(11)
    p = m.params()
    for _ in range(5):
        q, qd = rng.uniform(-3, 3, m.n), rng.uniform(-20, 20, m.n)
        tau = rng.uniform(-2000, 2000, m.n)
        M = _numeric(eom, eom.M, q, qd)
        F = _numeric(eom, eom.forcing(), q, qd, tau).ravel()
        dy = m.kernel("rhs")(m.module.MODE_FREE, 0.0, np.concatenate([q, qd]), p, tau)
        np.testing.assert_allclose(dy[: m.n], qd)
        np.testing.assert_allclose(M @ dy[m.n:], F, rtol=1e-9, atol=1e-9 * np.abs(F).max())


def test_locked_rhs_and_hold_torque_match_the_symbolic_hold_torque(eoms):
    eom, m = eoms["three-link"], get_model("three-link")
    hold = eom.hold_torque()
    rng = np.random.default_rng(5)
    p = m.params()
    for _ in range(4):
        q = rng.uniform(0.3, 2.5, 3)
        qd = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), 0.0])
        tau = np.array([0.0, rng.uniform(500, 2000), 0.0])
        mod = m.module
        dy, aux = np.empty(mod.N_STATE), np.empty(mod.N_AUX)
        m.kernel("eval_rhs")(mod.MODE_LOCKED, np.concatenate([q, qd]), p, tau, dy, aux)
        expect = float(_numeric(eom, sp.Matrix([hold]), q, qd, tau)[0, 0])
        assert abs(aux[mod.AUX_HOLD_TORQUE] - expect) <= 1e-9 * max(1.0, abs(expect))
        assert dy[2] == 0.0 and dy[5] == 0.0
        # the hold torque applied to the free system reproduces the locked accelerations
        tau_h = tau.copy()
        tau_h[2] = aux[mod.AUX_HOLD_TORQUE]
        dy_free = m.kernel("rhs")(mod.MODE_FREE, 0.0, np.concatenate([q, qd]), p, tau_h)
        np.testing.assert_allclose(dy_free[3:5], dy[3:5], rtol=1e-9)
        assert abs(dy_free[5]) < 1e-8 * np.abs(dy_free[3:5]).max()


@pytest.mark.parametrize("model,x,y", [("two-link", 0.6, 0.8), ("two-link", 1.4, 1.2), ("three-link", 0.6, 0.8),
                                       ("three-link", 1.0, 0.6)])
def test_initial_angles_kernel_matches_the_thesis_closed_form(model, x, y):
    """A.1: theta2 = acos((l1^2 + l2^2 - d^2)/(2 l1 l2)), theta1 = acos(...) + atan(y/x); A.2 for link 3."""
    m = get_model(model)
    p = m.params()
    l1, l2 = p[0], p[1]
    r = np.hypot(x, y)
    d = r - (p[2] if model == "three-link" else 0.0)
    th2 = np.arccos((l1**2 + l2**2 - d**2) / (2 * l1 * l2))
    th1 = np.arccos((l1**2 + d**2 - l2**2) / (2 * l1 * d)) + np.arctan(y / x)
    q = m.kernel("initial_angles")(x, y, p)
    np.testing.assert_allclose(q[:2], [th1, th2], rtol=1e-14)
    if model == "three-link":
        gamma = np.arctan(y / x)
        np.testing.assert_allclose(q[2], gamma + np.pi - th1 - th2, rtol=1e-13)
    np.testing.assert_allclose(m.kernel("body_position")(q, p), [x, y], atol=1e-14)


def test_unreachable_pose_comes_back_as_nan():
    m = get_model("two-link")
    assert np.isnan(m.kernel("initial_angles")(3.0, 0.5, m.params())).all()

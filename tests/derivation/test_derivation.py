"""The symbolic derivation: agrees with sympy.physics.mechanics exactly and has the structure physics demands."""

from __future__ import annotations

import random

import pytest
import sympy as sp

from beetleleg_gen.derive.crosscheck import compare_with_mechanics, structural_checks
from beetleleg_gen.derive.equations import EquationsOfMotion


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_lagrange_derivation_equals_sympy_mechanics_exactly(eoms, model):
    assert compare_with_mechanics(eoms[model]) == {"mass_matrix": True, "forcing": True}


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_structure_symmetric_pd_christoffel_gradient_energy_identity(eoms, model):
    checks = structural_checks(eoms[model])
    assert all(checks.values()), checks


def test_crosscheck_catches_a_corrupted_mass_matrix(eoms):
    good = eoms["three-link"]
    bad = EquationsOfMotion(good.chain)
    ch = good.chain
    bad.M = good.M.copy()
    bad.M[0, 1] += ch.mass_symbols[1] * ch.lengths[0] * ch.lengths[1] / 8 * sp.cos(ch.q[1])
    assert compare_with_mechanics(bad)["mass_matrix"] is False
    assert structural_checks(bad)["mass_matrix_symmetric"] is False


def test_crosscheck_catches_a_wrong_velocity_coefficient(eoms):
    good = eoms["two-link"]
    bad = EquationsOfMotion(good.chain)
    ch = good.chain
    bad.C = good.C.copy()
    bad.C[0] += ch.mass_symbols[1] * ch.lengths[0] * ch.lengths[1] * sp.sin(ch.q[1]) * ch.qd[0] ** 2
    assert compare_with_mechanics(bad)["forcing"] is False
    assert structural_checks(bad)["velocity_terms_are_christoffel"] is False


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_equations_are_the_lagrangian_residual(eoms, model):
    eom = eoms[model]
    ch = eom.chain
    lhs = eom.M * sp.Matrix(ch.qdd) + eom.C + eom.G - sp.Matrix(eom.tau)
    assert all(sp.expand(a - b) == 0 for a, b in zip(eom.lagrange_residual(), lhs))


@pytest.mark.slow
@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_relative_angle_speed_formula_equals_vx2_plus_vy2(eoms, model):
    ch = eoms[model].chain
    for k, (vx, vy) in enumerate(ch.mass_velocities):
        assert sp.simplify(sp.expand_trig(ch.speed_squared(k) - (vx**2 + vy**2))) == 0


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_coefficient_form_rebuilds_the_velocity_terms(eoms, model):
    eom = eoms[model]
    qd = eom.chain.qd
    for i, coeffs in enumerate(eom.velocity_coefficients):
        rebuilt = sum((c * qd[j] * qd[k] for (j, k), c in coeffs.items()), sp.Integer(0))
        assert sp.expand(rebuilt - eom.C[i]) == 0


def test_two_link_terms_match_the_textbook_two_link_arm(eoms):
    """The thesis's correct D coefficients (eq. 4.9, 4.13): an independent closed form."""
    eom = eoms["two-link"]
    ch = eom.chain
    l1, l2 = ch.lengths
    m1, m2 = ch.mass_symbols
    t1, t2 = ch.q
    g = ch.g
    expect_M = sp.Matrix([[(m1 + m2) * l1**2 + m2 * l2**2 - 2 * m2 * l1 * l2 * sp.cos(t2),
                           m2 * l2**2 - m2 * l1 * l2 * sp.cos(t2)],
                          [m2 * l2**2 - m2 * l1 * l2 * sp.cos(t2), m2 * l2**2]])
    assert sp.expand(eom.M - expect_M) == sp.zeros(2, 2)
    c = eom.velocity_coefficients
    assert sp.expand(c[0][(1, 1)] - m2 * l1 * l2 * sp.sin(t2)) == 0          # D122
    assert sp.expand(c[0][(0, 1)] - 2 * m2 * l1 * l2 * sp.sin(t2)) == 0      # D112
    assert sp.expand(c[1][(0, 0)] + m2 * l1 * l2 * sp.sin(t2)) == 0          # D211
    assert sp.expand(eom.G[0] - ((m1 + m2) * g * l1 * sp.cos(t1) - m2 * g * l2 * sp.cos(t1 + t2))) == 0
    assert sp.expand(eom.G[1] + m2 * g * l2 * sp.cos(t1 + t2)) == 0


def test_hold_torque_zeroes_the_locked_acceleration(eoms):
    """Applying the hold torque at joint 3 of the free system gives zero theta3 acceleration."""
    eom = eoms["three-link"]
    ch = eom.chain
    rng = random.Random(3)
    hold = eom.hold_torque()
    vals = ch.param_values()
    for _ in range(3):
        point = {q: rng.uniform(0.2, 2.8) for q in ch.q}
        point.update({ch.qd[0]: rng.uniform(-5, 5), ch.qd[1]: rng.uniform(-5, 5), ch.qd[2]: 0})
        torques = {eom.tau[0]: 0, eom.tau[1]: 1400.0, eom.tau[2]: 0}
        t3 = float(hold.subs(vals).subs(torques).subs(point))
        torques[eom.tau[2]] = t3
        M = eom.M.subs(vals).subs(point)
        F = eom.forcing().subs(vals).subs(torques).subs(point)
        qdd = M.LUsolve(F)
        assert abs(float(qdd[2])) < 1e-9


@pytest.mark.parametrize("model,xy", [("two-link", (0.6, 0.8)), ("three-link", (0.6, 0.8)),
                                      ("three-link", (1.4, 1.2))])
def test_initial_pose_puts_the_body_at_the_requested_point(eoms, model, xy):
    eom = eoms[model]
    ch = eom.chain
    pose = eom.initial_pose
    vals = ch.param_values()
    angles = {q: float(a.subs(vals).subs({pose.x: xy[0], pose.y: xy[1]})) for q, a in zip(ch.q, pose.angles)}
    bx, by = (float(c.subs(vals).subs(angles)) for c in ch.body_position)
    assert abs(bx - xy[0]) < 1e-12 and abs(by - xy[1]) < 1e-12
    knee = [float(c.subs(vals).subs(angles)) for c in ch.joint_positions[1]]
    # knee above the foot-body line (A.1)
    assert knee[1] * xy[0] - knee[0] * xy[1] > 0
    if model == "three-link":
        hip = [float(c.subs(vals).subs(angles)) for c in ch.joint_positions[2]]
        cross = hip[0] * xy[1] - hip[1] * xy[0]
        assert abs(cross) < 1e-12 and hip[0] * xy[0] + hip[1] * xy[1] > 0   # link 3 on the foot-body line

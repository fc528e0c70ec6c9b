"""Independent derivations that the equations of motion must agree with.

:func:`mechanics_equations` builds the same chain with
``sympy.physics.mechanics`` (reference frames, points, particles, joint torques
as frame loads) and takes its equations with ``LagrangesMethod``; it shares
nothing with :mod:`beetleleg_gen.derive.chain` but the spec. :func:`structural_checks`
verifies properties any correct mass matrix, velocity and gravity terms have.

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> from beetleleg_gen.derive.equations import EquationsOfMotion
>>> eom = EquationsOfMotion.from_spec(load_spec(MODELS_DIR / "two_link.toml"))
>>> compare_with_mechanics(eom)
{'mass_matrix': True, 'forcing': True}
"""

from __future__ import annotations

import sympy as sp
from sympy.physics import mechanics as me

from beetleleg_gen.derive.equations import EquationsOfMotion

__all__ = ["mechanics_equations", "compare_with_mechanics", "structural_checks"]


def mechanics_equations(eom: EquationsOfMotion):
    """Mass matrix and forcing of the spec's chain by ``sympy.physics.mechanics``.

    Returns
    -------
    M, F : sympy.Matrix
        ``M qddot = F``, in the plain symbols of :class:`derive.chain.Chain`.
    """
    spec = eom.chain.spec
    ch = eom.chain
    n = spec.n
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = [me.dynamicsymbols(f"q{i + 1}", 1) for i in range(n)]
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frames, joints = [], [O]
    parent = N
    for i, j in enumerate(spec.joints):
        offset = sp.nsimplify(j.offset_deg / 180, rational=True) * sp.pi
        F = parent.orientnew(f"B{i + 1}", "Axis", (q[i] + offset, parent.z))
        frames.append(F)
        P = joints[-1].locatenew(f"J{i + 1}", ch.lengths[i] * F.x)
        P.v2pt_theory(joints[-1], N, F)
        joints.append(P)
        parent = F
    particles = []
    for k, m in enumerate(spec.masses):
        base = joints[m.link]
        Pk = base.locatenew(f"K{k + 1}", sp.nsimplify(m.at_kinetic, rational=True) * ch.lengths[m.link] * frames[m.link].x)
        Pk.v2pt_theory(base, N, frames[m.link])
        Vk = base.locatenew(f"V{k + 1}", sp.nsimplify(m.at_potential, rational=True) * ch.lengths[m.link] * frames[m.link].x)
        particle = me.Particle(f"p{k + 1}", Pk, ch.mass_symbols[k])
        particle.potential_energy = ch.mass_symbols[k] * ch.g * Vk.pos_from(O).dot(N.y)
        particles.append(particle)
    loads = []
    for i in range(n):
        loads.append((frames[i], eom.tau[i] * N.z))
        if i > 0:
            loads.append((frames[i - 1], -eom.tau[i] * N.z))
    Lag = me.Lagrangian(N, *particles)
    lm = me.LagrangesMethod(Lag, q, forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    back = {}
    for i in range(n):
        back[u[i]] = ch.qd[i]
        back[q[i]] = ch.q[i]
    # replace derivatives before the coordinates themselves
    M = lm.mass_matrix.subs({k: v for k, v in back.items() if k in u}).subs(back)
    F = lm.forcing.subs({k: v for k, v in back.items() if k in u}).subs(back)
    return M, F


def _zero(expr) -> bool:
    return sp.simplify(sp.expand_trig(sp.expand(expr))) == 0


def compare_with_mechanics(eom: EquationsOfMotion) -> dict:
    """Whether our ``M`` and ``tau - C - G`` equal those of :func:`mechanics_equations` exactly."""
    M, F = mechanics_equations(eom)
    ours_F = eom.forcing()
    return {
        "mass_matrix": all(_zero(a - b) for a, b in zip(M, eom.M)),
        "forcing": all(_zero(a - b) for a, b in zip(F, ours_F)),
    }


def structural_checks(eom: EquationsOfMotion, samples: int = 20, seed: int = 1) -> dict:
    """Properties any correct derivation has, independent of the thesis.

    - ``M`` symmetric, and positive definite at random configurations;
    - ``C_i`` equal to the Christoffel form
      ``sum_jk 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qdot_j qdot_k``;
    - ``G`` the gradient of a potential (its Jacobian symmetric);
    - ``qdot^T (Mdot/2 - Cmat) qdot = 0`` with ``Cmat`` the Christoffel matrix
      (the energy identity: velocity terms do no work).

    Returns
    -------
    dict of str to bool
    """
    import random

    ch = eom.chain
    q, qd, n = ch.q, ch.qd, ch.n
    M = eom.M
    out = {"mass_matrix_symmetric": all(sp.expand(M[i, j] - M[j, i]) == 0 for i in range(n) for j in range(n))}
    rng = random.Random(seed)
    values = ch.param_values()
    pd = True
    for _ in range(samples):
        point = {qi: rng.uniform(-3.1, 3.1) for qi in q}
        Mn = sp.Matrix(M.subs(values).subs(point)).evalf()
        pd &= all(Mn[:k, :k].det() > 0 for k in range(1, n + 1))
    out["mass_matrix_positive_definite"] = bool(pd)
    gamma = [[[sp.Rational(1, 2) * (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i]))
               for k in range(n)] for j in range(n)] for i in range(n)]
    christ = [sp.expand(sum(gamma[i][j][k] * qd[j] * qd[k] for j in range(n) for k in range(n))) for i in range(n)]
    out["velocity_terms_are_christoffel"] = all(sp.expand(christ[i] - eom.C[i]) == 0 for i in range(n))
    JG = eom.G.jacobian(q)
    out["gravity_is_gradient"] = all(sp.expand(JG[i, j] - JG[j, i]) == 0 for i in range(n) for j in range(n))
    Cmat = sp.Matrix(n, n, lambda i, j: sum(gamma[i][j][k] * qd[k] for k in range(n)))
    Mdot = M.applyfunc(ch.time_derivative)
    qv = sp.Matrix(qd)
    out["energy_identity"] = sp.expand((qv.T * (Mdot / 2 - Cmat) * qv)[0, 0]) == 0
    return out

"""Equations of motion of a chain, derived from its Lagrangian.

``T_i = d/dt dL/d(qdot_i) - dL/dq_i`` (thesis eq. 3.2) is written as

    M(q) qddot + C(q, qdot) + G(q) = tau

with ``M`` the mass matrix, ``C`` the velocity-product (Coriolis/centrifugal)
vector, ``G`` the gravity vector and ``tau`` the applied joint torques
(dyne*cm). ``C`` is also given in the thesis's coefficient form,
``C_i = sum_{j<=k} D_ijk qdot_j qdot_k`` (its D_122, D_112, a_4..a_9 ...).

For a joint held by friction (mode ``friction``) the module also derives the
locked system -- that joint's rate and acceleration zero, the others solving
the reduced equations -- and the torque needed to hold it (thesis A.4).

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> eom = EquationsOfMotion.from_spec(load_spec(MODELS_DIR / "two_link.toml"))
>>> eom.M[1, 1]
l2**2*m2
>>> eom.velocity_coefficients[0][(0, 1)]
2*l1*l2*m2*sin(theta2)
"""

from __future__ import annotations

import sympy as sp

from beetleleg_gen.derive.chain import Chain
from beetleleg_gen.derive.spec import Spec

__all__ = ["EquationsOfMotion", "InitialPose"]


class InitialPose:
    """Joint angles from the body's position relative to the foot (thesis A.1, A.2).

    The links after the second are laid along the line from the foot to the
    body (A.2), which puts the hip at distance ``d = r - sum(l_aligned)`` from
    the foot on that line; the first two links then solve the triangle foot,
    knee, hip with the knee above (or below) that line (A.1).

    Attributes
    ----------
    x, y : sympy.Symbol
        The body's position relative to the foot (cm).
    d : sympy.Expr
        Foot-hip distance (cm); the pose exists for ``|l1 - l2| <= d <= l1 + l2``.
    angles : list of sympy.Expr
        ``theta_i`` (rad, before wrapping into (-pi, pi]).
    """

    def __init__(self, chain: Chain):
        spec = chain.spec
        self.x = sp.Symbol("x_b", real=True)
        self.y = sp.Symbol("y_b", real=True)
        l1, l2 = chain.lengths[0], chain.lengths[1]
        r = sp.sqrt(self.x**2 + self.y**2)
        self.r = r
        self.d = r - sum((chain.lengths[k] for k in spec.aligned_links), sp.Integer(0))
        d = self.d
        beta = sp.atan2(self.y, self.x)
        interior = sp.acos((l1**2 + l2**2 - d**2) / (2 * l1 * l2))
        alpha = sp.acos((l1**2 + d**2 - l2**2) / (2 * l1 * d))
        sign = 1 if spec.knee == "above" else -1
        offsets = [sp.nsimplify(j.offset_deg / 180.0, rational=True) * sp.pi for j in spec.joints]
        phi1 = beta + sign * alpha
        phi2 = phi1 + sp.pi + sign * interior
        angles = [phi1 - offsets[0], phi2 - phi1 - offsets[1]]
        prev = phi2
        for k in spec.aligned_links:
            angles.append(beta - prev - offsets[k])
            prev = beta
        self.angles = angles
        self.interior = interior
        self.alpha = alpha
        self.beta = beta


class EquationsOfMotion:
    """Mass matrix, velocity terms, gravity and derived quantities of a chain.

    Parameters
    ----------
    chain : Chain

    Attributes
    ----------
    M : sympy.Matrix
        Mass matrix, ``d^2 K / d qdot_i d qdot_j`` (g*cm^2).
    C : sympy.Matrix
        Velocity-product terms, ``sum_k d(dK/dqdot_i)/dq_k qdot_k - dK/dq_i`` (dyne*cm).
    G : sympy.Matrix
        Gravity terms, ``dP/dq_i`` (dyne*cm).
    velocity_coefficients : list of dict
        ``velocity_coefficients[i][(j, k)]`` (``j <= k``) is the coefficient of
        ``qdot_j qdot_k`` in ``C_i`` (zero entries omitted).
    tau : list of sympy.Symbol
        Applied torques ``T_i``.
    energy : sympy.Expr
        ``K + P`` (erg).
    locked : int or None
        Index of the friction joint, if any.
    """

    def __init__(self, chain: Chain):
        self.chain = chain
        q, qd = chain.q, chain.qd
        n = chain.n
        K, P = chain.K, chain.P
        self.tau = [sp.Symbol(f"T{i + 1}", real=True) for i in range(n)]
        self.M = sp.Matrix(n, n, lambda i, j: sp.expand(sp.diff(K, qd[i], qd[j])))
        momenta = [sp.diff(K, qdi) for qdi in qd]
        self.C = sp.Matrix([
            sp.expand(sum((sp.diff(momenta[i], q[k]) * qd[k] for k in range(n)), sp.Integer(0))
                      - sp.diff(K, q[i]))
            for i in range(n)])
        self.G = sp.Matrix([sp.expand(sp.diff(P, qi)) for qi in q])
        self.velocity_coefficients = [self._coefficients(self.C[i]) for i in range(n)]
        self.energy = K + P
        self.initial_pose = InitialPose(chain)

        modes = [j.mode for j in chain.spec.joints]
        self.locked = modes.index("friction") if "friction" in modes else None

    @classmethod
    def from_spec(cls, spec: Spec) -> "EquationsOfMotion":
        """Derive the equations of motion of ``spec``'s chain."""
        return cls(Chain(spec))

    def _coefficients(self, expr: sp.Expr) -> dict:
        qd = self.chain.qd
        out = {}
        for j in range(len(qd)):
            for k in range(j, len(qd)):
                c = sp.diff(expr, qd[j], qd[k])
                if j == k:
                    c = c / 2
                c = sp.expand(c)
                if c != 0:
                    out[(j, k)] = c
        return out

    # -- derived systems ----------------------------------------------------
    def lagrange_residual(self) -> sp.Matrix:
        """``d/dt dL/dqdot - dL/dq - tau`` computed straight from ``L`` (for checks)."""
        ch = self.chain
        L = ch.L
        out = []
        for i in range(ch.n):
            p = sp.diff(L, ch.qd[i])
            ddt = sum((sp.diff(p, ch.q[k]) * ch.qd[k] + sp.diff(p, ch.qd[k]) * ch.qdd[k]
                       for k in range(ch.n)), sp.Integer(0))
            out.append(sp.expand(ddt - sp.diff(L, ch.q[i]) - self.tau[i]))
        return sp.Matrix(out)

    def forcing(self) -> sp.Matrix:
        """``tau - C - G``: the right-hand side of ``M qddot = ...``."""
        return sp.Matrix(self.tau) - self.C - self.G

    def locked_system(self):
        """The equations with the friction joint held fixed.

        Returns
        -------
        free : list of int
            Indices of the joints that still move.
        M_rr : sympy.Matrix
            Mass matrix of the moving joints.
        b_r : sympy.Matrix
            ``tau_r - C_r - G_r`` with the locked joint's rate set to zero.
        M_jr : sympy.Matrix
            Row of the locked joint, moving columns.
        h_j : sympy.Expr
            ``C_j + G_j - tau_j`` at zero locked rate, so that the holding torque
            is ``M_jr qddot_r + h_j`` (thesis A.4's T3 with c_1, c_2, c_4.., c_10).
        """
        j = self.locked
        if j is None:
            raise ValueError(f"model {self.chain.spec.name!r} has no friction joint")
        zero = {self.chain.qd[j]: 0}
        free = [i for i in range(self.chain.n) if i != j]
        M_rr = self.M.extract(free, free)
        b = self.forcing().subs(zero)
        b_r = sp.Matrix([sp.expand(b[i]) for i in free])
        M_jr = self.M.extract([j], free)
        h_j = sp.expand((self.C[j] + self.G[j]).subs(zero) - self.tau[j])
        return free, M_rr, b_r, M_jr, h_j

    def hold_torque(self) -> sp.Expr:
        """Torque needed at the friction joint to keep it locked (dyne*cm), in closed form."""
        free, M_rr, b_r, M_jr, h_j = self.locked_system()
        qdd_r = M_rr.LUsolve(b_r)
        return (M_jr * qdd_r)[0, 0] + h_j

"""What a user would write instead of generated kernels: the model's equations from sympy (the derivation
stage, :mod:`beetleleg_gen.derive`), lambdified to numpy.

The equations are derived again from the model's spec, a path that does not go through the code generator;
:mod:`~beetleleg_gen.bench.contenders.solve_ivp` and :mod:`~beetleleg_gen.bench.contenders.numpy_rk4`
integrate them.

Examples
--------
>>> from beetleleg_gen.kernels import get_model
>>> m = get_model("two-link")
>>> lam = Lambdified(m, "free")
>>> p = m.params()
>>> dy, aux = lam.rhs(m.initial_state(6.0, 8.0, p), p, m.torques(1450.0))
>>> [round(float(v), 6) for v in aux[AUX_BODY_X_CM:AUX_BODY_Y_CM + 1]], float(aux[AUX_MASS_OK])
([0.6, 0.8], 1.0)
>>> [c.kind for c in lam.stops]
['min', 'max', 'min', 'max', 'ground']
"""

from __future__ import annotations

import numpy as np

from beetleleg_gen.solvers.layout import AUX_BODY_X_CM, AUX_BODY_Y_CM, AUX_FIELDS, AUX_HOLD_TORQUE, AUX_MASS_OK

from beetleleg_gen.bench import kernel_calls as kc

__all__ = ["Lambdified"]


class Lambdified:
    """The model's equations from sympy, lambdified to numpy, as a user would write them.

    ``rhs(y, p, tau)`` solves ``M qddot = tau - C - G`` with ``numpy.linalg.solve`` (joint 3's rate and
    acceleration zero when locked) and returns ``dy/dt`` and ``[hold torque, body x, body y]``.

    Attributes
    ----------
    stops : tuple of StopConstraint
        The stop constraints of the runs, in the order of the stop reasons (the kernels' stop settings).

    Raises
    ------
    ImportError
        Without sympy or the derivation stage.
    """

    def __init__(self, model, mode: str):
        import sympy as sp

        from beetleleg_gen.derive.equations import EquationsOfMotion
        from beetleleg_gen.derive.spec import load_spec

        eom = EquationsOfMotion.from_spec(load_spec(kc.spec_file(model)))
        ch = eom.chain
        self.n = n = ch.n
        self.mode = mode
        args = [*ch.q, *ch.qd, *[prm.symbol for prm in ch.params], *eom.tau]
        bx, by = ch.body_position
        self._body = sp.lambdify(args, [bx, by], modules="numpy", cse=True)
        if mode == "free":
            self.free = list(range(n))
            self._M = sp.lambdify(args, eom.M, modules="numpy", cse=True)
            self._b = sp.lambdify(args, eom.forcing(), modules="numpy", cse=True)
            self._hold = None
        else:
            free, M_rr, b_r, M_jr, h_j = eom.locked_system()
            self.free = free
            self._M = sp.lambdify(args, M_rr, modules="numpy", cse=True)
            self._b = sp.lambdify(args, b_r, modules="numpy", cse=True)
            self._hold = sp.lambdify(args, [*M_jr, h_j], modules="numpy", cse=True)
        self.rate_idx = np.array([n + i for i in self.free])
        self.free_idx = np.array(self.free)
        self.stops = kc.stop_constraints(model, kc.stop_limits(model, kc.located_stops(model)))
        self.max_time_reason = kc.max_time_reason(model)

    def rhs(self, y, p, tau):
        """``dy/dt`` and ``[hold torque, body x, body y]`` at state ``y``."""
        a = (*y, *p, *tau)
        qdd = np.linalg.solve(self._M(*a), self._b(*a).ravel())
        dy = np.zeros(2 * self.n)
        dy[self.free_idx] = y[self.rate_idx]
        dy[self.rate_idx] = qdd
        bx, by = self._body(*a)
        hold = 0.0
        if self._hold is not None:
            c = self._hold(*a)
            hold = float(np.dot(c[:-1], qdd) + c[-1])
        aux = np.empty(len(AUX_FIELDS))
        aux[AUX_HOLD_TORQUE], aux[AUX_BODY_X_CM], aux[AUX_BODY_Y_CM] = hold, bx, by
        aux[AUX_MASS_OK] = 1.0          # numpy's solve raises on a singular matrix instead
        return dy, aux

    def body(self, y, p, tau):
        """The body's position ``(x, y)`` (cm) at state ``y``."""
        return self._body(*y, *p, *tau)

    def hold_torque(self, y, p, tau) -> float:
        """The torque holding the locked joint at state ``y`` (0 when none is held)."""
        return self.rhs(y, p, tau)[1][0]

    def constraints(self, y, aux, t_f):
        """Stop-constraint values in the order of :attr:`stops` (a run stops when one is <= 0)."""
        return np.array([c.value(y, aux[AUX_BODY_Y_CM], aux[AUX_HOLD_TORQUE], t_f) for c in self.stops])

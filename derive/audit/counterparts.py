"""The derived counterpart of a printed item: what the derivation says the item should be.

Three levels:

* direct items (positions, velocities, energies, Lagrangian terms, the final
  coefficients D11.., a1..c10, appendix A.5's Kane quantities) are expressions
  in the angles and rates, taken from a :class:`~.derivation.Derivation`;
* items built from coefficients *by symbol* (the ``T_i = ...`` rows, solved
  coefficients, inverses, the theta-ddot equations) are checked with the
  coefficients kept as symbols against :func:`~.solved.solved_system`, the
  printed formula getting the correct values of what it depends on; their
  numeric check substitutes the derived coefficient values;
* A.1/A.2 (the initial pose) have no symbolic counterpart: see :mod:`.pose`.

Examples
--------
>>> from beetleleg_gen.derive.thesis import by_id, load_printed
>>> items = load_printed()
>>> cp = Counterparts(items)
>>> printed, derived, subs_real, reason = cp.counterpart(by_id(items)["4.9:D11"])
>>> derived, subs_real
(l1**2*m1 + l1**2*m2 - 2*l1*l2*m2*cos(th2) + l2**2*m2, None)
>>> printed, derived, subs_real, reason = cp.counterpart(by_id(items)["4.x:C1"])
>>> printed                                    # C = D11*D22 - D12**2 substituted
(-D12*T2 + D22*T1)/(D11*D22 - D12**2)
>>> compared_directly(by_id(items)["4.9:D11"]), compared_directly(by_id(items)["4.x:C1"])
(True, False)
"""

from __future__ import annotations

import sympy as sp

from beetleleg_gen.derive.audit.derivation import STATED, Derivation, derivation
from beetleleg_gen.derive.audit.solved import solved_system
from beetleleg_gen.derive.thesis import SYMBOLS as S
from beetleleg_gen.derive.thesis import PrintedItem

__all__ = ["DIRECT_KINDS", "Counterparts", "compared_directly", "direct_counterpart", "kane_counterpart",
           "u_to_dth"]

#: kinds compared as expressions in the angles and rates (where a mass placement can matter)
DIRECT_KINDS = ("kinetic", "potential", "lagrangian", "dL_dqdot", "ddt_dL_dqdot", "dL_dq",
                "coefficient", "position", "velocity", "speed_squared")

#: the direct kinds whose counterpart exists for every name (a coefficient needs a known name)
_ALWAYS_DIRECT = tuple(k for k in DIRECT_KINDS if k != "coefficient")


def compared_directly(item: PrintedItem) -> bool:
    """True for items compared directly (where a mass placement can matter)."""
    return item.kind in DIRECT_KINDS


def _index(name: str) -> int:
    return int(name.replace("^2", "")[-1]) - 1


def _mass_of_point(name: str, n: int) -> int | None:
    base = name.replace("dot", "").replace("^2", "")
    if base[1:] == "c":
        return n - 1
    try:
        return int(base[1:]) - 1
    except ValueError:
        return None


def _point_counterpart(item: PrintedItem, der: Derivation):
    m = _mass_of_point(item.name, der.n)
    if m is None or item.name[0] not in "xy":
        return None, f"no mapping for {item.kind} {item.name!r}"
    point = der.pos_k[m] if item.kind == "position" else der.vel(m)
    return point["xy".index(item.name[0])], ""


def direct_counterpart(item: PrintedItem, der: Derivation):
    """Derived value of a direct item (positions .. coefficients), or ``None``.

    Returns
    -------
    tuple
        ``(value, reason)``; ``value`` is None when there is no counterpart.
    """
    k, name = item.kind, item.name
    if item.id.startswith("A.5"):
        return kane_counterpart(item, der)
    if item.chapter in ("A",) and k in ("position", "velocity"):
        return None, "appendix A geometry is not mapped"
    if k in ("position", "velocity"):
        return _point_counterpart(item, der)
    if k == "speed_squared":
        return der.conv(der.chain.speed_squared(_mass_of_point(name, der.n))), ""
    if k == "kinetic":
        i = _index(name)
        return S[f"m{i + 1}"] * der.conv(der.chain.speed_squared(i)) / 2, ""
    if k == "potential":
        return der.potential(_index(name)), ""
    if k == "lagrangian":
        return der.L, ""
    if k == "dL_dqdot":
        return sp.diff(der.L, der.qd[_index(name)]), ""
    if k == "ddt_dL_dqdot":
        return der.ddt(sp.diff(der.L, der.qd[_index(name)])), ""
    if k == "dL_dq":
        return sp.diff(der.L, der.q[_index(name)]), ""
    if k == "coefficient" and name in der.coefficients:
        return der.coefficients[name], ""
    return None, f"kind {k!r} / name {name!r} not mapped"


def u_to_dth(expr):
    """A.5's generalized speeds u_i are the joint rates dth_i."""
    rep = {S[f"u{i}"]: S[f"dth{i}"] for i in (1, 2, 3)}
    return expr.xreplace(rep) if isinstance(expr, sp.Basic) else expr.subs(rep)


def kane_counterpart(item: PrintedItem, der: Derivation):
    """A.5 (Kane's method): frame unit vectors, angular velocities, point velocities.

    Returns
    -------
    tuple
        ``(value, reason)`` as :func:`direct_counterpart`.
    """
    name = item.name
    jp = [tuple(der.conv(c) for c in p) for p in der.chain.joint_positions]
    if len(jp) < 4:
        return None, "A.5 needs the three-link joint positions"

    def unit(k):
        (x0, y0), (x1, y1) = jp[k], jp[k + 1]
        return sp.Matrix([x1 - x0, y1 - y0]) / S[f"l{k + 1}"]

    def perp(v):                       # x2 = x3 cross x1
        return sp.Matrix([-v[1], v[0]])

    if item.kind == "velocity" and name.startswith("N_omega_"):
        k = "ABC".index(name[-1])
        return sum(der.qd[: k + 1], sp.Integer(0)), ""
    if item.kind == "unit_vector" and len(name) == 2 and name[0] in "abc" and name[1] in "12":
        k = "abc".index(name[0])
        v = unit(k)
        return (v if name[1] == "1" else perp(v)), ""
    if item.kind == "body_velocity":
        if name.startswith("N_V_P"):
            k = int(name[-1])
            return sp.Matrix([der.ddt(jp[k][0]), der.ddt(jp[k][1])]), ""
        if name in ("v1", "v2"):
            return der.ddt(jp[3]["v1v2".index(name) // 2]), ""
    return None, f"A.5 item {name!r} not mapped"


class Counterparts:
    """Printed and derived sides of the items of one transcription, under the stated geometry.

    Parameters
    ----------
    items : list of PrintedItem
        The items (dependencies are looked up among them).
    """

    def __init__(self, items):
        self.items = items
        self.by_id = {i.id: i for i in items}
        self.der = {m: derivation(m, STATED[m]) for m in STATED}
        #: per model, generic coefficient symbol -> derived value
        self.real = {m: {S[n]: v for n, v in d.coefficients.items()} for m, d in self.der.items()}

    def counterpart(self, item: PrintedItem, override=None):
        """``(printed, derived, subs_real, reason)``; ``printed`` None when nothing is compared.

        Parameters
        ----------
        item : PrintedItem
        override : dict, optional
            Item id -> value to use instead of the derived value of that
            dependency (or of the item itself): how an error propagates.
        """
        der = self.der[item.model]
        if item.id.startswith(("A.1:", "A.2:")):
            return None, None, None, "initial pose: compared numerically by initial_pose_check"
        if item.id in ("A.5:vmag", "A.5:vdir"):
            return self._kane_speed(item, override)
        if item.kind == "equation" and item.name == "T3" and not item.depends:
            return None, None, None, "friction law, not a derived equation"
        direct = item.kind in _ALWAYS_DIRECT or (
            item.kind == "coefficient" and item.name in der.coefficients) or item.id.startswith("A.5")
        if direct:
            value, reason = direct_counterpart(item, der)
            if value is None:
                return None, None, None, reason
            printed = u_to_dth(item.sympy_expr())
            if override and item.id in override:
                printed = override[item.id]
            return printed, value, None, ""
        printed, derived, reason = self._from_symbols(item, override)
        if printed is None:
            return None, None, None, reason
        return printed, derived, self.real[item.model], ""

    def _dep_value(self, dep_id, model, override=None):
        """Value of a dependency at the symbol level (None: no derived value)."""
        if override and dep_id in override:
            return override[dep_id]
        dep = self.by_id[dep_id]
        if dep.kind == "coefficient" and dep.name in self.der[model].coefficients:
            return S[dep.name]                     # generic symbol (real values by subs_real)
        return solved_system(model).values.get(dep_id)

    def _from_symbols(self, item, override=None):
        """Printed (dependencies substituted) and derived, for items built from symbols."""
        subs = {}
        for dep in item.depends:
            if dep not in self.by_id:
                return None, None, f"depends on {dep!r}, which is not an item"
            v = self._dep_value(dep, item.model, override)
            if v is None:
                return None, None, f"dependency {dep} has no derived value"
            subs[S[self.by_id[dep].name]] = v
        # symbols named in `where` (A.3:Ainv) are already mapped by the loader
        printed = item.sympy_expr()
        printed = printed.xreplace(subs) if isinstance(printed, sp.Basic) else printed.subs(subs)
        system = solved_system(item.model)
        qdd = system.locked_qdd if item.id.startswith("A.4") and system.locked_qdd else system.qdd
        name = item.name
        if item.lhs is not None or item.kind == "equation" and name.startswith("rearranged"):
            # the torque symbols stand for the rows of M qdd + C + G
            t_subs = {S[f"T{i + 1}"]: row for i, row in enumerate(system.rows)}
            derived = sp.zeros(*printed.shape) if isinstance(printed, sp.MatrixBase) else sp.Integer(0)
            printed = printed.xreplace(t_subs) if isinstance(printed, sp.Basic) else printed.subs(t_subs)
        elif item.kind == "equation" and name in ("T1", "T2", "T3"):
            derived = system.rows[int(name[1]) - 1]
        elif item.kind == "equation" and name.startswith("ddth"):
            derived = qdd[int(name[-1]) - 1]
        elif item.kind in ("solved_coefficient", "inverse", "coefficient"):
            derived = system.value(item.id)
            if derived is None:
                return None, None, f"no solved value for {item.id}"
        else:
            return None, None, f"equation {name!r} not mapped"
        return printed, derived, ""

    def _kane_speed(self, item, override=None):
        """|v| and direction of the body velocity from the derived v1, v2."""
        der = self.der[item.model]
        vals = {}
        for dep in item.depends:
            if override and dep in override:
                vals[self.by_id[dep].name] = override[dep]
            else:
                vals[self.by_id[dep].name] = kane_counterpart(self.by_id[dep], der)[0]
        printed = item.sympy_expr().xreplace({S["v1"]: vals["v1"], S["v2"]: vals["v2"]})
        vx, vy = (kane_counterpart(self.by_id[i], der)[0] for i in ("A.5:v1", "A.5:v2"))
        derived = sp.sqrt(vx ** 2 + vy ** 2) if item.id == "A.5:vmag" else sp.atan(vy / vx)
        return printed, derived, None, ""

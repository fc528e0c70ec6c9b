"""The initial pose (appendix A.1/A.2) checked numerically against ``initial_pose``.

The printed formulas for the starting joint angles are inverse-trigonometric;
they are evaluated at :data:`POSE_POINTS` (body positions relative to the
foot, on the thesis's domain) with the derived values of everything they use
(d, x_o, y_o, alpha, beta, gamma, theta1, theta2) and compared with
:attr:`derive.equations.EquationsOfMotion.initial_pose`. Angles are compared
by their cosine and sine (the pose's angles are not wrapped).

Examples
--------
>>> from beetleleg_gen.derive.audit.derivation import STATED, derivation
>>> from beetleleg_gen.derive.thesis import by_id, load_printed
>>> ok, derived, reason = initial_pose_check(by_id(load_printed())["A.1:th1"],
...                                          derivation("two-link", STATED["two-link"]))
>>> ok, derived
(True, 'initial_pose.angles[0]')
"""

from __future__ import annotations

import math

import sympy as sp

from beetleleg_gen.derive.thesis import SYMBOLS as S

__all__ = ["POSE_LENGTHS", "POSE_POINTS", "initial_pose_check"]

#: body positions relative to the foot (cm) at which the initial-pose formulas
#: are checked: x > 0, reachable, knee above the foot-body line (Fig. A.1.1)
POSE_POINTS = ((0.8, 0.9), (1.2, 0.6), (1.0, 1.2), (1.4, 0.35))
#: link lengths (cm) for the pose check (ch. 2: 10.4, 11.9, 2.2 mm)
POSE_LENGTHS = (1.04, 1.19, 0.22)

_ANGLES = {"theta1": 0, "theta2": 1, "theta3": 2}
_MAPPED = (*_ANGLES, "alpha", "beta", "gamma", "d^2", "x_o", "y_o")


def _pose_at(der, xb, yb):
    """The derived pose at body position ``(xb, yb)`` and the printed formulas' inputs."""
    pose, ch = der.eom.initial_pose, der.chain
    at = {ch.lengths[i]: POSE_LENGTHS[i] for i in range(der.n)}
    at.update({pose.x: xb, pose.y: yb})

    def ev(e):
        return complex(sp.sympify(e).xreplace(at).evalf(30)).real

    d, beta = ev(pose.d), ev(pose.beta)
    angles = [ev(a) for a in pose.angles]
    env = {S[f"l{i + 1}"]: POSE_LENGTHS[i] for i in range(der.n)}
    env.update({S["d"]: d, S["alpha"]: ev(pose.alpha), S["beta"]: beta, S["gamma"]: beta,
                S["th1"]: angles[0], S["th2"]: angles[1]})
    if der.n == 2:
        env.update({S["x0"]: xb, S["y0"]: yb})
    else:
        env.update({S["xc"]: xb, S["yc"]: yb, S["x0"]: d * sp.cos(beta), S["y0"]: d * sp.sin(beta),
                    S["th3"]: angles[2]})
    return {"d": d, "beta": beta, "alpha": env[S["alpha"]], "angles": angles}, env


def _angle_check(item, pose, printed) -> tuple[bool, str]:
    name = item.name
    if name in _ANGLES:
        want, text = pose["angles"][_ANGLES[name]], f"initial_pose.angles[{_ANGLES[name]}]"
    elif name == "alpha":
        want, text = pose["alpha"], "initial_pose.alpha"
    elif item.id == "A.2:gamma_def":
        want, text = pose["beta"], "initial_pose.beta (link 3 along the foot-body line)"
    else:
        want, text = pose["beta"], "initial_pose.beta = atan2(y, x)"
    pv = complex(printed.evalf(30))
    if abs(pv.imag) > 1e-12:
        return False, text
    pv = pv.real
    return abs(math.cos(pv) - math.cos(want)) < 1e-9 and abs(math.sin(pv) - math.sin(want)) < 1e-9, text


def _length_check(item, der, pose, printed) -> tuple[bool, str]:
    d, beta = pose["d"], pose["beta"]
    if item.name in ("x_o", "y_o"):
        want = d * (math.cos(beta) if item.name == "x_o" else math.sin(beta))
        text = "initial_pose.d * (cos, sin)(initial_pose.beta): the hip"
    elif item.id == "A.1:dsq_cos":
        ch = der.chain
        hx, hy = ch.joint_positions[2]
        at = {ch.lengths[i]: POSE_LENGTHS[i] for i in range(der.n)}
        at.update({ch.q[0]: pose["angles"][0], ch.q[1]: pose["angles"][1]})
        want = float((hx ** 2 + hy ** 2).xreplace(at).evalf(30))
        text = "|hip|^2 from the joint positions at the initial pose"
    else:
        want, text = d ** 2, "initial_pose.d**2"
    return abs(float(printed.evalf(30)) - want) < 1e-9, text


def initial_pose_check(item, der):
    """Compare an A.1/A.2 item with ``initial_pose`` (numerically, on the thesis's domain).

    Parameters
    ----------
    item : PrintedItem
        An A.1/A.2 item.
    der : Derivation
        The item's model under the stated geometry.

    Returns
    -------
    tuple
        ``(ok or None, derived text, reason)``; ``ok`` None when the item's
        name is not mapped.
    """
    if item.name not in _MAPPED:
        return None, "", f"initial-pose item {item.name!r} not mapped"
    ok, derived_text = True, ""
    for xb, yb in POSE_POINTS:
        pose, env = _pose_at(der, xb, yb)
        printed = item.sympy_expr().xreplace(env)
        if item.name in _ANGLES or item.name in ("alpha", "beta", "gamma"):
            good, derived_text = _angle_check(item, pose, printed)
        else:
            good, derived_text = _length_check(item, der, pose, printed)
        ok &= good
    pts = ", ".join(f"({x}, {y})" for x, y in POSE_POINTS)
    reason = (f"numerically {'equal' if ok else 'different'} at body positions {pts} cm "
              f"(l = {POSE_LENGTHS[:der.n]} cm); no exact check for inverse-trig formulas")
    return bool(ok), derived_text, reason

"""The muscles of a spec: its ``[[muscle]]`` entries, read and validated.

A muscle (:class:`Muscle`) is a rigid-tendon Hill-type musculotendon along a
straight pathway between two :class:`Attachment` points on links, or of a
constant moment arm about a joint; :data:`MUSCLE_PARAMETERS` are its parameters
(spec key, kernel parameter, what it is), and :func:`_muscles` reads the entries
of a spec (:mod:`beetleleg_gen.derive.spec`, section Muscles, says what a spec
gives), refusing names that would collide with the kernels' muscle quantities
(:data:`MUSCLE_SYMBOL_PREFIXES`). Units are the file's: mm, mm/s, deg, ms, dyne;
:mod:`beetleleg_gen.derive.muscles` builds the sympy model from them.

Examples
--------
>>> _attachment("leg.toml: muscle 1", "origin", {"link": "femur", "at": 0.2}, {"tibia": 0, "femur": 1})
Attachment(link=1, at=0.2, offset_mm=0.0)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from beetleleg_gen.derive.spec_checks import _check_keys, _did_you_mean, _fail, _number, _profile, _string, _unique
from beetleleg_gen.derive.spec_names import _name

if TYPE_CHECKING:  # pragma: no cover
    from beetleleg_gen.derive.spec import Joint

__all__ = ["Attachment", "MUSCLE_PARAMETERS", "Muscle", "MUSCLE_SYMBOL_PREFIXES"]


@dataclass(frozen=True)
class Attachment:
    """Where a muscle's pathway ends on a link.

    Attributes
    ----------
    link : int
        Index (0-based) of the link.
    at : float
        Fraction of the link's length from its proximal joint.
    offset_mm : float
        Distance off the link's line, mm, to its left (counter-clockwise from the link's direction).
    """

    link: int
    at: float
    offset_mm: float = 0.0


#: a muscle's parameters: (spec key, kernel parameter name (with unit; ``{m}`` the muscle), what it is)
MUSCLE_PARAMETERS = (
    ("peak_isometric_force_dyne", "F_max_{m}_dyne", "peak isometric force of muscle {m}, dyne"),
    ("optimal_fiber_length_mm", "l_M_opt_{m}_cm", "optimal fibre length of muscle {m}, cm"),
    ("tendon_slack_length_mm", "l_T_slack_{m}_cm", "tendon slack length of muscle {m}, cm"),
    ("max_fiber_velocity_mm_s", "v_M_max_{m}_cm_s", "maximal fibre (shortening) velocity of muscle {m}, cm/s"),
    ("optimal_pennation_deg", "alpha_opt_{m}_rad", "optimal pennation angle of muscle {m}, rad"),
    ("fiber_damping", "beta_{m}", "fibre damping coefficient of muscle {m} (per unit normalised fibre velocity)"),
    ("activation_time_ms", "tau_a_{m}_s", "activation time constant of muscle {m}, s"),
    ("deactivation_time_ms", "tau_d_{m}_s", "deactivation time constant of muscle {m}, s"),
)


@dataclass(frozen=True)
class Muscle:
    """A Hill-type musculotendon (De Groote et al. 2016, rigid tendon) between two links or about a joint.

    The pathway is either straight between ``origin`` and ``insertion`` (``sympy.physics.mechanics``
    ``LinearPathway``), or of constant moment arm about ``joint``: its length is
    ``l_T_slack + l_M_opt cos(alpha_opt) - moment_arm (theta_joint - optimal_angle)``, the fibre at its
    optimal length at ``optimal_angle_deg``, and a positive moment arm turns the joint's angle up.

    Attributes
    ----------
    name : str
    origin, insertion : Attachment or None
        The pathway's ends (both given, or neither).
    joint : int or None
        The joint of a constant-moment-arm muscle (0-based).
    moment_arm_mm, optimal_angle_deg : float
        Its moment arm (mm, signed) and the joint angle (deg) at which the fibre is optimal.
    peak_isometric_force_dyne, optimal_fiber_length_mm, tendon_slack_length_mm, max_fiber_velocity_mm_s,
    optimal_pennation_deg, fiber_damping, activation_time_ms, deactivation_time_ms : float
        The musculotendon's parameters in the file's units (:data:`MUSCLE_PARAMETERS`).
    initial_activation : float
        Activation at the start of a run, in [0, 1].
    excitation_ms : tuple of (float, float) or None
        The default excitation profile, knots (time ms, excitation in [0, 1]); None: excitation 0.
    """

    name: str
    origin: Attachment | None
    insertion: Attachment | None
    joint: int | None
    moment_arm_mm: float
    optimal_angle_deg: float
    peak_isometric_force_dyne: float
    optimal_fiber_length_mm: float
    tendon_slack_length_mm: float
    max_fiber_velocity_mm_s: float
    optimal_pennation_deg: float
    fiber_damping: float
    activation_time_ms: float
    deactivation_time_ms: float
    initial_activation: float = 0.0
    excitation_ms: tuple[tuple[float, float], ...] | None = None


_MUSCLE_KEYS = ({"name", "origin", "insertion", "joint", "moment_arm_mm", "optimal_angle_deg",
                 "initial_activation", "excitation_ms"} | {k for k, _, _ in MUSCLE_PARAMETERS})
_MUSCLE_REQUIRED = {"name"} | {k for k, _, _ in MUSCLE_PARAMETERS}
_ATTACHMENT_KEYS = {"link", "at", "offset_mm"}


def _attachment(where: str, key: str, value: object, link_index: dict) -> Attachment:
    """A muscle's ``origin``/``insertion``: ``{link = "femur", at = 0.2, offset_mm = 0.3}``."""
    t = _check_keys(f"{where}: {key}", value, _ATTACHMENT_KEYS, {"link", "at"})
    link = _string(f"{where}: {key}", "link", t["link"])
    if link not in link_index:
        raise _fail(where, f"{key} link = {link!r} is not a link of this spec{_did_you_mean(link, link_index)}; "
                           f"links: {', '.join(link_index)}")
    return Attachment(link_index[link], _number(where, f"{key} at", t["at"], lo=-1.0, hi=2.0),
                      _number(where, f"{key} offset_mm", t.get("offset_mm", 0.0)))


#: names the derivation makes from a muscle's name (symbols of the generated kernels: kernel locals)
MUSCLE_SYMBOL_PREFIXES = ("act_", "exc_", "Fmax_", "lMopt_", "lTslack_", "vMmax_", "alpha_", "beta_", "taua_",
                          "taud_")


def _muscles(path: str, raw_list: object, link_index: dict, joints: list[Joint]) -> tuple[Muscle, ...]:
    """The ``[[muscle]]`` entries (see :class:`Muscle`)."""
    if not isinstance(raw_list, list):
        raise _fail(path, "muscle must be an array of tables: [[muscle]]")
    joint_index = {j.name: i for i, j in enumerate(joints)}
    taken = {j.coordinate for j in joints} | {"d" + j.coordinate for j in joints}
    out = []
    for i, raw in enumerate(raw_list):
        w = f"{path}: muscle {i + 1}"
        t = _check_keys(w, raw, _MUSCLE_KEYS, _MUSCLE_REQUIRED)
        name = _name(w, "muscle", t["name"])
        w = f"{w} ({name})"
        for prefix in MUSCLE_SYMBOL_PREFIXES:
            if prefix + name in taken:
                raise _fail(w, f"name {name!r} is not allowed: {prefix + name!r} would be both a coordinate (or "
                               "rate) and a muscle quantity of the generated kernels; rename one of them")
        points = [k for k in ("origin", "insertion") if k in t]
        arm = [k for k in ("joint", "moment_arm_mm", "optimal_angle_deg") if k in t]
        if points and arm or not points and not arm:
            raise _fail(w, "give its pathway either as origin and insertion (points on links) or as joint, "
                           "moment_arm_mm and optimal_angle_deg (a constant moment arm), one of the two")
        origin = insertion = joint = None
        moment_arm = optimal_angle = 0.0
        if points:
            if len(points) != 2:
                raise _fail(w, f"missing field {({'origin', 'insertion'} - set(points)).pop()!r}: a straight "
                               "pathway needs both origin and insertion")
            origin = _attachment(w, "origin", t["origin"], link_index)
            insertion = _attachment(w, "insertion", t["insertion"], link_index)
            if origin.link == insertion.link:
                raise _fail(w, "origin and insertion are on the same link: the muscle would span no joint")
        else:
            missing = sorted({"joint", "moment_arm_mm", "optimal_angle_deg"} - set(arm))
            if missing:
                raise _fail(w, f"missing field {missing[0]!r}: a constant-moment-arm pathway needs joint, "
                               "moment_arm_mm and optimal_angle_deg")
            jname = _string(w, "joint", t["joint"])
            if jname not in joint_index:
                raise _fail(w, f"joint = {jname!r} is not a joint of this spec{_did_you_mean(jname, joint_index)}; "
                               f"joints: {', '.join(joint_index)}")
            joint = joint_index[jname]
            moment_arm = _number(w, "moment_arm_mm", t["moment_arm_mm"])
            if moment_arm == 0.0:
                raise _fail(w, "moment_arm_mm = 0 would make the muscle act on nothing: give a signed, non-zero "
                               "moment arm (mm)")
            optimal_angle = _number(w, "optimal_angle_deg", t["optimal_angle_deg"], lo=-360, hi=360)
        values = {}
        for key, _, _ in MUSCLE_PARAMETERS:
            if key == "optimal_pennation_deg":
                values[key] = _number(w, key, t[key], lo=0.0, hi=89.0)
            elif key == "fiber_damping":
                values[key] = _number(w, key, t[key])
                if values[key] < 0:
                    raise _fail(w, f"fiber_damping = {t[key]!r} must be >= 0")
            else:
                values[key] = _number(w, key, t[key], positive=True)
        excitation = None
        if "excitation_ms" in t:
            excitation = _profile(w, t["excitation_ms"], "excitation_ms", "excitation")
            bad = next((v for _, v in excitation if not 0.0 <= v <= 1.0), None)
            if bad is not None:
                raise _fail(w, f"excitation_ms value {bad!r} must be within [0, 1]")
        out.append(Muscle(name, origin, insertion, joint, moment_arm, optimal_angle, **values,
                          initial_activation=_number(w, "initial_activation", t.get("initial_activation", 0.0),
                                                     lo=0.0, hi=1.0),
                          excitation_ms=excitation))
    _unique(path, "muscle name", [m.name for m in out])
    upper = [m.name.upper() for m in out]          # the torque table's constants: TORQUE_EXCITATION_<MUSCLE>
    for k, name in enumerate(upper):
        if name in upper[:k]:
            raise _fail(path, f"muscle names {out[upper.index(name)].name!r} and {out[k].name!r} differ only in "
                              "case: they would name the same constant (TORQUE_EXCITATION_<MUSCLE>)")
    return tuple(out)

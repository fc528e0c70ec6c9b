"""Geometry specs: the declarative description of a planar leg model.

A spec is a TOML file (see ``derive/models/``) describing a planar serial chain
pinned at the foot: its joints (how each is actuated and its angle limits), its
links (lengths) and its point masses (which link, where along it). This module
reads and validates it into plain frozen dataclasses; nothing here knows sympy.
Its value checks (and :class:`SpecError`), name rules and muscle entries live in
:mod:`~beetleleg_gen.derive.spec_checks`, :mod:`~beetleleg_gen.derive.spec_names`
and :mod:`~beetleleg_gen.derive.spec_muscles`; their public names are importable
from here.

Units: lengths in the file are in mm, masses in g, gravity in cm/s^2. The
dataclasses keep the file's units; :mod:`beetleleg_gen.derive.chain` converts to cgs.

Names
-----
Every name in a spec ends up in generated code, as a module or file name, an
identifier or a key, so each follows a stated pattern (at most
:data:`MAX_NAME_LENGTH` characters):

* the model name (``[model] name``, and ``variant_of``): lower-case words joined
  by ``-``, :data:`MODEL_NAME_PATTERN` (``two-link``, ``three-link-printed``).
  Its module (and file) name replaces ``-`` by ``_`` (``two_link``), which must
  not be a Python keyword; two specs whose module names are equal are refused
  by :func:`check_unique_modules`, naming both files.
* joint, coordinate, link and mass names: Python identifiers,
  :data:`NAME_PATTERN`, not a keyword, not a dunder (``__x__``), not a name
  the generated module defines at its top level (:data:`GENERATED_MODULE_NAMES`:
  ``mass_matrix``, ``run``, ``tune`` ...; no upper-case name such as ``MODEL``
  or ``OUT_REASON``: those are its constants; no name starting with ``_``: its
  private kernels), unique within their kind.
* coordinates also become local variables of the generated kernels, beside
  their rates ``d<coordinate>``: neither may be a kernel local or argument
  (:data:`KERNEL_LOCAL_NAMES`: ``q``, ``p``, ``M``, ``l1``, ``m2``, ``x0``,
  ``s12`` ...), a Python builtin, or another coordinate.

Stops
-----
A run stops when a joint leaves its ``limits_deg``, when the body point reaches
``[body] min_height_mm``, or when a friction joint slips; each is optional. A
joint without ``limits_deg`` never stops a run, and a spec without
``min_height_mm`` has no ground (``Spec.min_height_mm`` is ``-inf``): a chain
with neither, such as a pendulum, runs until its time is up.

Muscles
-------
A ``[[muscle]]`` entry (optional, any number; :class:`Muscle`) is a rigid-tendon Hill-type
musculotendon (``sympy.physics.biomechanics``, De Groote 2016; :mod:`beetleleg_gen.derive.muscles`)
along a straight pathway between ``origin`` and ``insertion`` (``{link = NAME, at = FRACTION,
offset_mm = MM}``) or of a constant ``moment_arm_mm`` about ``joint`` (fibre optimal at
``optimal_angle_deg``), with its parameters in mm, mm/s, deg, ms and dyne
(:data:`MUSCLE_PARAMETERS`: positive, the pennation in [0, 89] deg and the fibre damping >= 0), an
``initial_activation`` and an ``excitation_ms`` default profile (both in [0, 1]). Its activation becomes a
state (``act_<muscle>``), its excitation an input column of the torque table.

Parameter names (``l1_cm``, ``m2_g``, ``g_cm_s2``) are made by the derivation,
not read from the spec. Free text (``title``, ``source``, ``variant_note``) may
be any printable text on one line: no newlines, tabs or other control
characters. Quotes and backslashes are allowed; it is the code printer's job to
write them into generated code as literals.

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> spec = load_spec(MODELS_DIR / "two_link.toml")
>>> spec.name, [j.mode for j in spec.joints], spec.links[1].length_mm
('two-link', ['free', 'driven'], 11.9)
>>> spec.module_name, spec.driven_joints
('two_link', (1,))
>>> identifier_problem("lambda")
'it is a Python keyword'
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

# the checks, name rules and muscle entries a spec is read with; every public name they had here stays
# importable from here (MAX_PROFILE_KNOTS and MUSCLE_SYMBOL_PREFIXES are imported for that alone)
from beetleleg_gen.derive.spec_checks import (MAX_PROFILE_KNOTS, SpecError, _check_keys, _did_you_mean, _fail,
                                              _number, _profile, _string, _text, _unique)
from beetleleg_gen.derive.spec_names import (GENERATED_MODULE_NAMES, KERNEL_LOCAL_NAMES, MAX_NAME_LENGTH,
                                             MODEL_NAME_PATTERN, NAME_PATTERN, _model_name, _name, identifier_problem,
                                             model_name_problem)
from beetleleg_gen.derive.spec_muscles import MUSCLE_PARAMETERS, MUSCLE_SYMBOL_PREFIXES, Attachment, Muscle, _muscles

__all__ = [
    "MODELS_DIR",
    "JOINT_MODES",
    "MODEL_NAME_PATTERN",
    "NAME_PATTERN",
    "MAX_NAME_LENGTH",
    "GENERATED_MODULE_NAMES",
    "KERNEL_LOCAL_NAMES",
    "SpecError",
    "Joint",
    "Link",
    "PointMass",
    "Attachment",
    "Muscle",
    "MUSCLE_PARAMETERS",
    "Spec",
    "load_spec",
    "parse_spec",
    "model_paths",
    "model_name_problem",
    "identifier_problem",
    "check_unique_modules",
]

MODELS_DIR = Path(__file__).resolve().parent / "models"
JOINT_MODES = ("free", "driven", "friction")


@dataclass(frozen=True)
class Joint:
    """A revolute joint; joint ``i`` connects link ``i`` to link ``i-1`` (or the ground).

    Attributes
    ----------
    name : str
        Anatomical name (``foot``, ``knee``, ``coxa``).
    coordinate : str
        Name of its generalized coordinate (``theta1`` ...).
    offset_deg : float
        Constant added to the joint angle: the absolute direction of link i is
        ``phi_i = phi_(i-1) + theta_i + offset_i`` (degrees).
    mode : str
        ``free`` (no torque), ``driven`` (a constant torque given per run) or
        ``friction`` (locked while the holding torque stays within t_f).
    limits_deg : tuple of float or None
        ``(low, high)`` in degrees: a run stops when the angle leaves it.
    friction_default : float or None
        Default t_f in g*cm^2/s^2 for a ``friction`` joint.
    profile_ms_torque : tuple of (float, float) or None
        A ``driven`` joint's default torque profile, knots (time ms, torque g*cm^2/s^2) with
        increasing times: a run given no torque for the joint follows it (linear between knots,
        the end values held outside them).
    damping_dyne_cm_s : float
        Viscous damping at the joint, g*cm^2/s (dyne*cm per rad/s): the torque -c * rate acts on its
        coordinate (0: none, the default; a joint held by friction feels it only while it slips).
        A spec that gives it gets the parameter ``damping<i>_dyne_cm_s``.
    """

    name: str
    coordinate: str
    offset_deg: float
    mode: str
    limits_deg: tuple[float, float] | None
    friction_default: float | None
    profile_ms_torque: tuple[tuple[float, float], ...] | None = None
    damping_dyne_cm_s: float = 0.0


@dataclass(frozen=True)
class Link:
    """A rigid link of the chain; ``length_mm`` in mm."""

    name: str
    length_mm: float


@dataclass(frozen=True)
class PointMass:
    """A point mass on a link.

    Attributes
    ----------
    name : str
        Name of the mass (``tibia``, ``body`` ...).
    link : int
        Index (0-based) of the link carrying it.
    mass_g : float
        Mass in g.
    at_kinetic, at_potential : float
        Fraction of the link's length from its proximal joint at which the mass
        sits in the kinetic and in the potential energy. They are equal for a
        consistent model; the thesis's printed algebra is not always consistent,
        and the spec can say so.
    inertia_g_mm2 : float
        Moment of inertia of the mass about its own point, turning with its link, g*mm^2 (0: a point
        mass, the default). A spec that gives it gets the parameter ``inertia<k>_g_cm2`` (cgs).
    """

    name: str
    link: int
    mass_g: float
    at_kinetic: float
    at_potential: float
    inertia_g_mm2: float = 0.0


@dataclass(frozen=True)
class Spec:
    """A validated geometry spec (units of the file: mm, g, cm/s^2).

    ``variant_of`` names the model this one is a documented variant of (for
    example the mass placement the thesis's printed coefficients imply);
    variants are generated like any model but are not part of the default
    model list. ``min_height_mm`` is ``-inf`` when the spec gives no ground
    (no body-height stop).
    """

    name: str
    title: str
    source: str
    path: str
    text_sha256: str
    gravity_cm_s2: float
    joints: tuple[Joint, ...]
    links: tuple[Link, ...]
    masses: tuple[PointMass, ...]
    body_mass: int
    min_height_mm: float
    knee: str
    aligned_links: tuple[int, ...]
    variant_of: str | None = None
    variant_note: str = ""
    muscles: tuple[Muscle, ...] = ()

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom of the free chain)."""
        return len(self.joints)

    @property
    def module_name(self) -> str:
        """Python module name of the generated kernels (``two_link``)."""
        return self.name.replace("-", "_")

    @property
    def driven_joints(self) -> tuple[int, ...]:
        """Indices (0-based) of the joints with ``mode = "driven"``, in chain order.

        Empty for a passive model (every joint ``free`` or ``friction``, e.g. a
        pendulum): such a spec is valid, and the generated module says so
        (``DRIVEN_JOINTS = ()``) so that a run can refuse a non-zero torque.
        """
        return tuple(i for i, j in enumerate(self.joints) if j.mode == "driven")


_TOP_KEYS = {"model", "joint", "link", "mass", "body", "initial", "muscle"}
_MODEL_KEYS = {"name", "title", "source", "gravity_cm_s2", "variant_of", "variant_note"}
_MODEL_REQUIRED = {"name", "title", "source", "gravity_cm_s2"}
_JOINT_KEYS = {"name", "coordinate", "offset_deg", "mode", "limits_deg", "friction_default", "profile_ms_torque",
               "damping_dyne_cm_s"}
_LINK_KEYS = {"name", "length_mm"}
_MASS_KEYS = {"name", "link", "mass_g", "at", "at_kinetic", "at_potential", "inertia_g_mm2"}
_BODY_KEYS = {"point", "min_height_mm"}
_INITIAL_KEYS = {"knee", "aligned_links"}


def parse_spec(text: str, path: str = "<string>") -> Spec:
    """Parse and validate a spec from TOML text.

    Parameters
    ----------
    text : str
        The TOML document.
    path : str
        Where it came from, for error messages and generated headers.

    Returns
    -------
    Spec

    Raises
    ------
    SpecError
        On any malformed, missing, unknown or out-of-range field.

    Examples
    --------
    >>> parse_spec('[model]\\nname = "x"')
    Traceback (most recent call last):
    ...
    beetleleg_gen.derive.spec_checks.SpecError: <string>: missing table [body]
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(path, f"not valid TOML ({exc})") from None
    if not doc:
        raise _fail(path, "the spec is empty: it needs the tables [model], [[joint]], [[link]], [[mass]], "
                          "[body] and [initial] (see derive/models/two_link.toml)")
    unknown = sorted(set(doc) - _TOP_KEYS)
    if unknown:
        raise _fail(path, f"unknown table {unknown[0]!r}{_did_you_mean(unknown[0], _TOP_KEYS - set(doc))}; "
                          f"allowed: {', '.join(sorted(_TOP_KEYS))}")
    for key in ("body", "initial", "model"):
        if key not in doc:
            raise _fail(path, f"missing table [{key}]")
    for key in ("joint", "link", "mass"):
        if not isinstance(doc.get(key), list) or not doc[key]:
            raise _fail(path, f"needs at least one [[{key}]] entry")

    model = _check_keys(f"{path}: [model]", doc["model"], _MODEL_KEYS, _MODEL_REQUIRED)
    where = f"{path}: [model]"
    name = _model_name(where, "name", model["name"])
    gravity = _number(where, "gravity_cm_s2", model["gravity_cm_s2"], positive=True)

    links = []
    for i, raw in enumerate(doc["link"]):
        w = f"{path}: link {i + 1}"
        t = _check_keys(w, raw, _LINK_KEYS, _LINK_KEYS)
        links.append(Link(_name(w, "link", t["name"]), _number(w, "length_mm", t["length_mm"], positive=True)))
    _unique(path, "link name", [lk.name for lk in links])
    link_index = {lk.name: i for i, lk in enumerate(links)}

    joints = []
    for i, raw in enumerate(doc["joint"]):
        w = f"{path}: joint {i + 1}"
        t = _check_keys(w, raw, _JOINT_KEYS, {"name", "coordinate", "offset_deg", "mode"})
        mode = t["mode"]
        if mode not in JOINT_MODES:
            raise _fail(w, f"mode = {mode!r}; allowed: {', '.join(JOINT_MODES)}")
        limits = None
        if "limits_deg" in t:
            lim = t["limits_deg"]
            if not isinstance(lim, list) or len(lim) != 2:
                raise _fail(w, f"limits_deg = {lim!r} must be [low, high]")
            lo = _number(w, "limits_deg[0]", lim[0], lo=-360, hi=360)
            hi = _number(w, "limits_deg[1]", lim[1], lo=-360, hi=360)
            if not lo < hi:
                raise _fail(w, f"limits_deg = {lim!r} must have low < high")
            limits = (lo, hi)
        friction = None
        if mode == "friction":
            if "friction_default" not in t:
                raise _fail(w, "missing field 'friction_default' (t_f in g*cm^2/s^2) for mode = 'friction'")
            friction = _number(w, "friction_default", t["friction_default"], lo=0.0)
        elif "friction_default" in t:
            raise _fail(w, "friction_default is only allowed on a joint with mode = 'friction'")
        profile = None
        if "profile_ms_torque" in t:
            if mode != "driven":
                raise _fail(w, "profile_ms_torque is only allowed on a joint with mode = 'driven'")
            profile = _profile(w, t["profile_ms_torque"])
        joints.append(Joint(_name(w, "joint", t["name"]), _name(w, "coordinate", t["coordinate"]),
                            _number(w, "offset_deg", t["offset_deg"], lo=-360, hi=360),
                            mode, limits, friction, profile,
                            _number(w, "damping_dyne_cm_s", t.get("damping_dyne_cm_s", 0.0), lo=0.0)))
    if len(joints) != len(links):
        raise _fail(path, f"{len(joints)} joints but {len(links)} links: a serial chain has one joint per link")
    if len(links) < 2:
        raise _fail(path, f"{len(links)} link: a leg needs at least 2 (the initial pose solves the triangle "
                          "foot, knee, hip of the first two)")
    if sum(j.mode == "friction" for j in joints) > 1:
        raise _fail(path, "at most one joint may have mode = 'friction'")
    _unique(path, "joint name", [j.name for j in joints])
    upper = [j.name.upper() for j in joints]      # the torque table's constants: TORQUE_KNEE_DYNE_CM
    for k, joint_upper in enumerate(upper):
        if joint_upper in upper[:k]:
            raise _fail(path, f"joint names {joints[upper.index(joint_upper)].name!r} and {joints[k].name!r} differ "
                              "only in case: they would name the same constant (TORQUE_<JOINT>_DYNE_CM)")
    _unique(path, "coordinate", [j.coordinate for j in joints])
    coordinates = {j.coordinate for j in joints}
    for i, j in enumerate(joints):
        if "d" + j.coordinate in coordinates:
            raise _fail(f"{path}: joint {i + 1}",
                        f"coordinate {j.coordinate!r} is not allowed: its rate {'d' + j.coordinate!r} "
                        "is another joint's coordinate; rename one of them")

    masses = []
    for i, raw in enumerate(doc["mass"]):
        w = f"{path}: mass {i + 1}"
        t = _check_keys(w, raw, _MASS_KEYS, {"name", "link", "mass_g"})
        if _string(w, "link", t["link"]) not in link_index:
            raise _fail(w, f"link = {t['link']!r} is not a link of this spec; links: {', '.join(link_index)}")
        at = t.get("at")
        if at is None and not ("at_kinetic" in t and "at_potential" in t):
            raise _fail(w, "needs 'at' (or both 'at_kinetic' and 'at_potential')")
        ak = _number(w, "at_kinetic", t.get("at_kinetic", at), lo=0.0, hi=1.0)
        ap = _number(w, "at_potential", t.get("at_potential", at), lo=0.0, hi=1.0)
        masses.append(PointMass(_name(w, "mass", t["name"]), link_index[t["link"]],
                                _number(w, "mass_g", t["mass_g"], positive=True), ak, ap,
                                _number(w, "inertia_g_mm2", t.get("inertia_g_mm2", 0.0), lo=0.0)))
    _unique(path, "mass name", [m.name for m in masses])
    mass_index = {m.name: i for i, m in enumerate(masses)}

    body = _check_keys(f"{path}: [body]", doc["body"], _BODY_KEYS, {"point"})
    if _string(f"{path}: [body]", "point", body["point"]) not in mass_index:
        raise _fail(f"{path}: [body]", f"point = {body['point']!r} is not a mass of this spec; "
                                       f"masses: {', '.join(mass_index)}")
    body_mass = mass_index[body["point"]]
    bm = masses[body_mass]
    if bm.link != len(links) - 1 or bm.at_kinetic != 1.0 or bm.at_potential != 1.0:
        raise _fail(f"{path}: [body]", f"point = {body['point']!r} must sit at the end (at = 1) of the last link")

    init = _check_keys(f"{path}: [initial]", doc["initial"], _INITIAL_KEYS, _INITIAL_KEYS)
    if _string(f"{path}: [initial]", "knee", init["knee"]) not in ("above", "below"):
        raise _fail(f"{path}: [initial]", f"knee = {init['knee']!r}; allowed: above, below")
    aligned = init["aligned_links"]
    if not isinstance(aligned, list) or any(not isinstance(a, str) or a not in link_index for a in aligned):
        raise _fail(f"{path}: [initial]", f"aligned_links = {aligned!r} must list link names")
    aligned_idx = tuple(link_index[a] for a in aligned)
    if aligned_idx != tuple(range(2, len(links))):
        raise _fail(f"{path}: [initial]",
                    "aligned_links must list every link after the second, in order "
                    "(the initial pose solves the first two links and lays the rest along the foot-body line)")
    for i in aligned_idx:
        if joints[i].mode == "driven":
            raise _fail(f"{path}: joint {i + 1}", "a link laid along the foot-body line cannot be driven")
    muscles = _muscles(path, doc["muscle"], link_index, joints) if "muscle" in doc else ()

    return Spec(
        name=name,
        title=_text(where, "title", model["title"]),
        source=_text(where, "source", model["source"]),
        path=path,
        text_sha256=hashlib.sha256(text.encode()).hexdigest(),
        gravity_cm_s2=gravity,
        joints=tuple(joints),
        links=tuple(links),
        masses=tuple(masses),
        body_mass=body_mass,
        min_height_mm=(_number(f"{path}: [body]", "min_height_mm", body["min_height_mm"])
                       if "min_height_mm" in body else -math.inf),
        knee=init["knee"],
        aligned_links=aligned_idx,
        variant_of=_model_name(where, "variant_of", model["variant_of"]) if "variant_of" in model else None,
        variant_note=_text(where, "variant_note", model["variant_note"]) if "variant_note" in model else "",
        muscles=muscles,
    )


def load_spec(path: str | Path) -> Spec:
    """Read and validate the spec at ``path`` (see :func:`parse_spec`).

    Raises
    ------
    SpecError
        When the file is missing, a folder, unreadable or not UTF-8 text (the
        message names the file), or its content is malformed.
    """
    p = Path(path)
    try:
        shown = str(p.resolve().relative_to(MODELS_DIR.parent.parent))
    except ValueError:
        shown = str(p)
    if p.is_dir():
        raise SpecError(f"{shown}: cannot read spec: it is a folder; give a spec file (*.toml)")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise SpecError(f"{shown}: cannot read spec ({exc.strerror})") from None
    try:
        text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")  # as text mode reads it
    except UnicodeDecodeError as exc:
        raise SpecError(f"{shown}: cannot read spec: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                        f"{exc.start}); save it as UTF-8") from None
    return parse_spec(text, shown)


def check_unique_modules(specs) -> None:
    """Refuse specs whose generated modules would share a name.

    Parameters
    ----------
    specs : iterable of Spec

    Raises
    ------
    SpecError
        Naming both files and the module name they collide on.
    """
    seen: dict[str, Spec] = {}
    for spec in specs:
        other = seen.setdefault(spec.module_name, spec)
        if other is not spec:
            raise SpecError(f"{other.path} and {spec.path}: model names {other.name!r} and {spec.name!r} "
                            f"both generate module {spec.module_name!r}: model names must differ after "
                            "'-' -> '_'")


def model_paths() -> list[Path]:
    """The shipped specs, sorted by file name."""
    return sorted(MODELS_DIR.glob("*.toml"))

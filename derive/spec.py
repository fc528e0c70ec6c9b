"""Geometry specs: the declarative description of a planar leg model.

A spec is a TOML file (see ``derive/models/``) describing a planar serial chain
pinned at the foot: its joints (how each is actuated and its angle limits), its
links (lengths) and its point masses (which link, where along it). This module
reads and validates it into plain frozen dataclasses; nothing here knows sympy.

Units: lengths in the file are in mm, masses in g, gravity in cm/s^2. The
dataclasses keep the file's units; :mod:`beetleleg_gen.derive.chain` converts to cgs.

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> spec = load_spec(MODELS_DIR / "two_link.toml")
>>> spec.name, [j.mode for j in spec.joints], spec.links[1].length_mm
('two-link', ['free', 'driven'], 11.9)
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "MODELS_DIR",
    "JOINT_MODES",
    "SpecError",
    "Joint",
    "Link",
    "PointMass",
    "Spec",
    "load_spec",
    "parse_spec",
    "model_paths",
]

MODELS_DIR = Path(__file__).resolve().parent / "models"
JOINT_MODES = ("free", "driven", "friction")


class SpecError(ValueError):
    """A malformed geometry spec; the message is one line naming file, field and value."""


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
    """

    name: str
    coordinate: str
    offset_deg: float
    mode: str
    limits_deg: tuple[float, float] | None
    friction_default: float | None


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
    """

    name: str
    link: int
    mass_g: float
    at_kinetic: float
    at_potential: float


@dataclass(frozen=True)
class Spec:
    """A validated geometry spec (units of the file: mm, g, cm/s^2).

    ``variant_of`` names the model this one is a documented variant of (for
    example the mass placement the thesis's printed coefficients imply);
    variants are generated like any model but are not part of the default
    model list.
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

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom of the free chain)."""
        return len(self.joints)

    @property
    def module_name(self) -> str:
        """Python module name of the generated kernels (``two_link``)."""
        return self.name.replace("-", "_")


_TOP_KEYS = {"model", "joint", "link", "mass", "body", "initial"}
_MODEL_KEYS = {"name", "title", "source", "gravity_cm_s2", "variant_of", "variant_note"}
_MODEL_REQUIRED = {"name", "title", "source", "gravity_cm_s2"}
_JOINT_KEYS = {"name", "coordinate", "offset_deg", "mode", "limits_deg", "friction_default"}
_LINK_KEYS = {"name", "length_mm"}
_MASS_KEYS = {"name", "link", "mass_g", "at", "at_kinetic", "at_potential"}
_BODY_KEYS = {"point", "min_height_mm"}
_INITIAL_KEYS = {"knee", "aligned_links"}


def _fail(where: str, msg: str) -> SpecError:
    return SpecError(f"{where}: {msg}")


def _check_keys(where: str, table: object, allowed: set[str], required: set[str]) -> dict:
    if not isinstance(table, dict):
        raise _fail(where, f"expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(where, f"unknown field {unknown[0]!r}; allowed: {', '.join(sorted(allowed))}")
    missing = sorted(required - set(table))
    if missing:
        raise _fail(where, f"missing field {missing[0]!r}")
    return table


def _number(where: str, key: str, value: object, *, positive: bool = False,
            lo: float | None = None, hi: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(where, f"{key} = {value!r} is not a number")
    x = float(value)
    if not math.isfinite(x):
        raise _fail(where, f"{key} = {value!r} must be finite")
    if positive and x <= 0:
        raise _fail(where, f"{key} = {value!r} must be > 0")
    if lo is not None and x < lo or hi is not None and x > hi:
        raise _fail(where, f"{key} = {value!r} must be within [{lo}, {hi}]")
    return x


def _string(where: str, key: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise _fail(where, f"{key} = {value!r} must be a non-empty string")
    return value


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
    derive.spec.SpecError: <string>: missing table [body]
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(path, f"not valid TOML ({exc})") from None
    unknown = sorted(set(doc) - _TOP_KEYS)
    if unknown:
        raise _fail(path, f"unknown table {unknown[0]!r}; allowed: {', '.join(sorted(_TOP_KEYS))}")
    for key in ("body", "initial", "model"):
        if key not in doc:
            raise _fail(path, f"missing table [{key}]")
    for key in ("joint", "link", "mass"):
        if not isinstance(doc.get(key), list) or not doc[key]:
            raise _fail(path, f"needs at least one [[{key}]] entry")

    model = _check_keys(f"{path}: [model]", doc["model"], _MODEL_KEYS, _MODEL_REQUIRED)
    name = _string(f"{path}: [model]", "name", model["name"])
    where = f"{path}: [model]"
    gravity = _number(where, "gravity_cm_s2", model["gravity_cm_s2"], positive=True)

    links = []
    for i, raw in enumerate(doc["link"]):
        w = f"{path}: link {i + 1}"
        t = _check_keys(w, raw, _LINK_KEYS, _LINK_KEYS)
        links.append(Link(_string(w, "name", t["name"]), _number(w, "length_mm", t["length_mm"], positive=True)))
    link_index = {lk.name: i for i, lk in enumerate(links)}
    if len(link_index) != len(links):
        raise _fail(path, "link names must be unique")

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
        joints.append(Joint(_string(w, "name", t["name"]), _string(w, "coordinate", t["coordinate"]),
                            _number(w, "offset_deg", t["offset_deg"], lo=-360, hi=360),
                            mode, limits, friction))
    if len(joints) != len(links):
        raise _fail(path, f"{len(joints)} joints but {len(links)} links: a serial chain has one joint per link")
    if sum(j.mode == "friction" for j in joints) > 1:
        raise _fail(path, "at most one joint may have mode = 'friction'")
    if len({j.coordinate for j in joints}) != len(joints):
        raise _fail(path, "joint coordinates must be unique")

    masses = []
    for i, raw in enumerate(doc["mass"]):
        w = f"{path}: mass {i + 1}"
        t = _check_keys(w, raw, _MASS_KEYS, {"name", "link", "mass_g"})
        if t["link"] not in link_index:
            raise _fail(w, f"link = {t['link']!r} is not a link of this spec; links: {', '.join(link_index)}")
        at = t.get("at")
        if at is None and not ("at_kinetic" in t and "at_potential" in t):
            raise _fail(w, "needs 'at' (or both 'at_kinetic' and 'at_potential')")
        ak = _number(w, "at_kinetic", t.get("at_kinetic", at), lo=0.0, hi=1.0)
        ap = _number(w, "at_potential", t.get("at_potential", at), lo=0.0, hi=1.0)
        masses.append(PointMass(_string(w, "name", t["name"]), link_index[t["link"]],
                                _number(w, "mass_g", t["mass_g"], positive=True), ak, ap))
    mass_index = {m.name: i for i, m in enumerate(masses)}
    if len(mass_index) != len(masses):
        raise _fail(path, "mass names must be unique")

    body = _check_keys(f"{path}: [body]", doc["body"], _BODY_KEYS, _BODY_KEYS)
    if body["point"] not in mass_index:
        raise _fail(f"{path}: [body]", f"point = {body['point']!r} is not a mass of this spec")
    body_mass = mass_index[body["point"]]
    bm = masses[body_mass]
    if bm.link != len(links) - 1 or bm.at_kinetic != 1.0 or bm.at_potential != 1.0:
        raise _fail(f"{path}: [body]", f"point = {body['point']!r} must sit at the end (at = 1) of the last link")

    init = _check_keys(f"{path}: [initial]", doc["initial"], _INITIAL_KEYS, _INITIAL_KEYS)
    if init["knee"] not in ("above", "below"):
        raise _fail(f"{path}: [initial]", f"knee = {init['knee']!r}; allowed: above, below")
    aligned = init["aligned_links"]
    if not isinstance(aligned, list) or any(a not in link_index for a in aligned):
        raise _fail(f"{path}: [initial]", f"aligned_links = {aligned!r} must list link names")
    aligned_idx = tuple(link_index[a] for a in aligned)
    if aligned_idx != tuple(range(2, len(links))):
        raise _fail(f"{path}: [initial]",
                    "aligned_links must list every link after the second, in order "
                    "(the initial pose solves the first two links and lays the rest along the foot-body line)")
    for i in aligned_idx:
        if joints[i].mode == "driven":
            raise _fail(f"{path}: joint {i + 1}", "a link laid along the foot-body line cannot be driven")

    return Spec(
        name=name,
        title=_string(where, "title", model["title"]),
        source=_string(where, "source", model["source"]),
        path=path,
        text_sha256=hashlib.sha256(text.encode()).hexdigest(),
        gravity_cm_s2=gravity,
        joints=tuple(joints),
        links=tuple(links),
        masses=tuple(masses),
        body_mass=body_mass,
        min_height_mm=_number(f"{path}: [body]", "min_height_mm", body["min_height_mm"]),
        knee=init["knee"],
        aligned_links=aligned_idx,
        variant_of=_string(where, "variant_of", model["variant_of"]) if "variant_of" in model else None,
        variant_note=_string(where, "variant_note", model["variant_note"]) if "variant_note" in model else "",
    )


def load_spec(path: str | Path) -> Spec:
    """Read and validate the spec at ``path`` (see :func:`parse_spec`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{p}: cannot read spec ({exc.strerror})") from None
    try:
        shown = str(p.resolve().relative_to(MODELS_DIR.parent.parent))
    except ValueError:
        shown = str(p)
    return parse_spec(text, shown)


def model_paths() -> list[Path]:
    """The shipped specs, sorted by file name."""
    return sorted(MODELS_DIR.glob("*.toml"))

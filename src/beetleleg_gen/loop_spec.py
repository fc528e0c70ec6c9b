"""Closed-loop specs: the TOML description of two two-link legs on pinned feet joined by the body, read and
checked into a :class:`LoopSpec` (the parameter vector of the loop's generated kernels, which take every
length, mass and place at run time).

:func:`load_loop_spec` reads one (``derive/models/loop/hind_middle_loop.toml`` is the shipped one,
``hind-middle-loop``: :func:`loop_models`); :mod:`beetleleg_gen.loop` starts and runs it.

Examples
--------
>>> spec = load_loop_spec(loop_models()["hind-middle-loop"])
>>> spec.joints[:3], spec.driven
(('hind_foot', 'hind_knee', 'hind_hip'), ('hind_knee', 'middle_knee'))
"""

from __future__ import annotations

import importlib.util
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.settings import check_finite

__all__ = ["COORDINATES", "SHIPPED_DIR", "LoopSpec", "kernel_module", "load_loop_spec", "loop_models",
           "is_loop_spec", "resolve_spec"]

#: the shipped loop specs (beetleleg_gen.derive.models.loop: derive/models/loop/ of the repository)
SHIPPED_DIR = Path(importlib.util.find_spec("beetleleg_gen.derive").origin).parent / "models" / "loop"

#: the loop's generalised coordinates, in the kernels' order: the hind leg's tibia, knee and hip angles, the
#: middle leg's tibia and knee angles
COORDINATES = ("theta1", "theta2", "theta3", "phi1", "phi2")
_LEG_KEYS = {"name", "foot_x_mm", "tibia_mm", "femur_mm", "tibia_mass_g", "tibia_mass_at", "femur_mass_g",
             "femur_mass_at", "knee"}
_BODY_KEYS = {"length_mm", "com_mm", "mass_g", "inertia_g_cm2", "hip_offset_deg", "min_height_mm"}
_LOOP_KEYS = {"foot_lift", "baumgarte_alpha_1_s", "baumgarte_beta_1_s", "project"}
_JOINT_KEYS = {"name", "coordinate", "mode", "limits_deg", "profile_ms_torque"}
_TOP_KEYS = {"model", "leg", "body", "joint", "loop", "initial"}


def kernel_module():
    """The loop's generated kernels (``beetleleg_gen.generated.loop.two_legs_body``), imported on first use."""
    from beetleleg_gen.generated.loop import two_legs_body

    return two_legs_body


@dataclass(frozen=True)
class LoopSpec:
    """A closed-loop spec, read and checked.

    Attributes
    ----------
    name, title, source : str
    path : Path
    params : numpy.ndarray
        The kernels' parameter vector (cgs; ``PARAM_NAMES`` of the generated module).
    joints : tuple of str
        Joint name of each coordinate (``theta1, theta2, theta3, phi1, phi2``).
    modes : tuple of str
        ``free`` or ``driven``, per coordinate.
    limits_rad : tuple of (float, float)
        Each coordinate's limits (rad; +-inf: none).
    knees : dict
        ``{"hind": "above"|"below", "middle": ...}``: the knee above or below the line from the foot to the hip.
    min_height_mm : float
    foot_lift : bool
    project : bool
    initial : tuple of float or None
        The spec's default start: body x, y (mm) and angle (deg).
    profiles : dict
        A driven joint's default torque profile ``{joint: ((t_ms, dyne_cm), ...)}``.
    """

    name: str
    title: str
    source: str
    path: Path
    params: np.ndarray = field(repr=False)
    joints: tuple
    modes: tuple
    limits_rad: tuple
    knees: dict
    min_height_mm: float
    foot_lift: bool
    project: bool
    initial: tuple | None
    profiles: dict

    def param(self, name: str) -> float:
        """One parameter by its name in the kernels' ``PARAM_NAMES`` (cgs)."""
        return float(self.params[kernel_module().PARAM_NAMES.index(name)])

    @property
    def driven(self) -> tuple[str, ...]:
        """The driven joints' names."""
        return tuple(j for j, m in zip(self.joints, self.modes) if m == "driven")


def _table(where: str, data, keys: set, required: set) -> dict:
    if not isinstance(data, dict):
        raise InputError(f"{where} must be a table")
    unknown = sorted(set(data) - keys)
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(sorted(keys))}")
    missing = sorted(required - set(data))
    if missing:
        raise InputError(f"{where}: missing key {missing[0]!r}")
    return data


def _num(where: str, key: str, value, *, positive=False, nonnegative=False, fraction=False) -> float:
    x = check_finite(f"{where} {key}", value, positive=positive, nonnegative=nonnegative)
    if fraction and not 0.0 <= x <= 1.0:
        raise InputError(f"{where} {key} = {x:g} must be a fraction of the link in [0, 1]")
    return x


def is_loop_spec(path: str | Path) -> bool:
    """True when ``path`` is a TOML file with a ``[[leg]]`` list (a closed-loop spec, not a chain)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
        return False
    return isinstance(data.get("leg"), list)


def loop_models() -> dict[str, Path]:
    """The shipped loop specs: model name -> path."""
    out = {}
    for path in sorted(SHIPPED_DIR.glob("*.toml")):
        with open(path, "rb") as fh:
            out[tomllib.load(fh)["model"]["name"]] = path
    return out


def load_loop_spec(path: str | Path) -> LoopSpec:
    """Read and check a closed-loop spec (see ``derive/models/loop/hind_middle_loop.toml``).

    Raises
    ------
    InputError
        One line naming the file and the value: not TOML, an unknown or missing key, a leg other than
        ``hind`` and ``middle``, a non-positive length or mass, a fraction outside [0, 1], a knee other
        than above/below, a joint mode other than free/driven, limits not increasing.
    """
    from beetleleg_gen.torques import check_profile

    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise InputError(f"loop spec {str(path)!r} cannot be read: {exc.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"loop spec {path}: not valid TOML: {str(exc).splitlines()[0]}") from None
    w = str(path)
    _table(w, data, _TOP_KEYS, {"model", "leg", "body", "joint"})
    model = _table(f"{w}: [model]", data["model"], {"name", "title", "source", "gravity_cm_s2"},
                   {"name", "title", "source", "gravity_cm_s2"})
    legs = data["leg"]
    if not isinstance(legs, list) or not all(isinstance(leg, dict) for leg in legs) or \
            sorted(str(leg.get("name")) for leg in legs) != ["hind", "middle"]:
        raise InputError(f"{w}: [[leg]] must be two legs named 'hind' and 'middle'")
    leg = {}
    for item in legs:
        where = f"{w}: [[leg]] {item['name']}"
        _table(where, item, _LEG_KEYS, _LEG_KEYS)
        if item["knee"] not in ("above", "below"):
            raise InputError(f"{where}: knee = {item['knee']!r}; allowed: above, below")
        leg[item["name"]] = {
            "foot_x": _num(where, "foot_x_mm", item["foot_x_mm"]) / 10.0,
            "tibia": _num(where, "tibia_mm", item["tibia_mm"], positive=True) / 10.0,
            "femur": _num(where, "femur_mm", item["femur_mm"], positive=True) / 10.0,
            "tibia_g": _num(where, "tibia_mass_g", item["tibia_mass_g"], positive=True),
            "tibia_at": _num(where, "tibia_mass_at", item["tibia_mass_at"], fraction=True),
            "femur_g": _num(where, "femur_mass_g", item["femur_mass_g"], positive=True),
            "femur_at": _num(where, "femur_mass_at", item["femur_mass_at"], fraction=True),
            "knee": item["knee"]}
    where = f"{w}: [body]"
    body = _table(where, data["body"], _BODY_KEYS, _BODY_KEYS - {"hip_offset_deg", "min_height_mm"})
    length = _num(where, "length_mm", body["length_mm"], positive=True)
    com = _num(where, "com_mm", body["com_mm"])
    if not 0.0 <= com <= length:
        raise InputError(f"{where} com_mm = {com:g} must lie on the body, in [0, length_mm = {length:g}]")
    body_g = _num(where, "mass_g", body["mass_g"], positive=True)
    inertia = _num(where, "inertia_g_cm2", body["inertia_g_cm2"], positive=True)
    offset = math.radians(_num(where, "hip_offset_deg", body.get("hip_offset_deg", 0.0)))
    min_height = body.get("min_height_mm")
    min_height = -math.inf if min_height is None else _num(where, "min_height_mm", min_height)
    loop = _table(f"{w}: [loop]", data.get("loop", {}), _LOOP_KEYS, set())
    for key in ("foot_lift", "project"):
        if not isinstance(loop.get(key, True), bool):
            raise InputError(f"{w}: [loop] {key} = {loop[key]!r} must be true or false")
    alpha = _num(f"{w}: [loop]", "baumgarte_alpha_1_s", loop.get("baumgarte_alpha_1_s", 0.0), nonnegative=True)
    beta = _num(f"{w}: [loop]", "baumgarte_beta_1_s", loop.get("baumgarte_beta_1_s", 0.0), nonnegative=True)
    joints = data["joint"]
    if not isinstance(joints, list):
        raise InputError(f"{w}: [[joint]] must be a list of tables")
    by_coord = {}
    for j in joints:
        where = f"{w}: [[joint]] {j.get('name', '?') if isinstance(j, dict) else j!r}"
        _table(where, j, _JOINT_KEYS, {"name", "coordinate", "mode"})
        if j["coordinate"] not in COORDINATES:
            raise InputError(f"{where}: coordinate = {j['coordinate']!r}; allowed: {', '.join(COORDINATES)}")
        if j["coordinate"] in by_coord:
            raise InputError(f"{where}: coordinate {j['coordinate']} is given twice")
        if j["mode"] not in ("free", "driven"):
            raise InputError(f"{where}: mode = {j['mode']!r}; allowed: free, driven")
        by_coord[j["coordinate"]] = j
    missing = [c for c in COORDINATES if c not in by_coord]
    if missing:
        raise InputError(f"{w}: [[joint]]: no joint for coordinate {missing[0]} (every one of "
                         f"{', '.join(COORDINATES)} needs one)")
    limits, modes, names, profiles = [], [], [], {}
    for c in COORDINATES:
        j = by_coord[c]
        where = f"{w}: [[joint]] {j['name']}"
        if not isinstance(j["name"], str) or not j["name"].isidentifier():
            raise InputError(f"{where}: name = {j['name']!r} must be a Python identifier")
        lim = j.get("limits_deg")
        if lim is None:
            limits.append((-math.inf, math.inf))
        else:
            if not isinstance(lim, list) or len(lim) != 2:
                raise InputError(f"{where}: limits_deg = {lim!r} must be [low, high]")
            lo, hi = (_num(where, "limits_deg", v) for v in lim)
            if not lo < hi:
                raise InputError(f"{where}: limits_deg = [{lo:g}, {hi:g}]: low must be below high")
            limits.append((math.radians(lo), math.radians(hi)))
        modes.append(j["mode"])
        names.append(j["name"])
        if "profile_ms_torque" in j:
            if j["mode"] != "driven":
                raise InputError(f"{where}: profile_ms_torque on a joint that is not driven")
            profiles[j["name"]] = check_profile(j["name"], j["profile_ms_torque"])
    if len(set(names)) != len(names):
        raise InputError(f"{w}: [[joint]]: two joints share a name")
    init = data.get("initial")
    if init is not None:
        _table(f"{w}: [initial]", init, {"x_mm", "y_mm", "angle_deg"}, {"x_mm", "y_mm", "angle_deg"})
        init = tuple(_num(f"{w}: [initial]", k, init[k]) for k in ("x_mm", "y_mm", "angle_deg"))
    for key in ("name", "title", "source"):
        if not isinstance(model[key], str) or not model[key].strip() or any(ord(ch) < 32 for ch in model[key]):
            raise InputError(f"{w}: [model] {key} = {model[key]!r} must be one line of text")
    h, m = leg["hind"], leg["middle"]
    values = {
        "hind_tibia_cm": h["tibia"], "hind_femur_cm": h["femur"], "body_cm": length / 10.0,
        "middle_tibia_cm": m["tibia"], "middle_femur_cm": m["femur"],
        "hind_foot_x_cm": h["foot_x"], "middle_foot_x_cm": m["foot_x"], "hip_offset_rad": offset,
        "hind_tibia_g": h["tibia_g"], "hind_tibia_at": h["tibia_at"], "hind_femur_g": h["femur_g"],
        "hind_femur_at": h["femur_at"], "body_g": body_g, "body_at": com / length,
        "body_inertia_g_cm2": inertia, "middle_tibia_g": m["tibia_g"], "middle_tibia_at": m["tibia_at"],
        "middle_femur_g": m["femur_g"], "middle_femur_at": m["femur_at"],
        "gravity_cm_s2": _num(f"{w}: [model]", "gravity_cm_s2", model["gravity_cm_s2"], nonnegative=True),
        "baumgarte_alpha_1_s": alpha, "baumgarte_beta_1_s": beta,
    }
    params = np.array([values[n] for n in kernel_module().PARAM_NAMES], dtype=np.float64)
    return LoopSpec(name=model["name"], title=model["title"], source=model["source"], path=path, params=params,
                    joints=tuple(names), modes=tuple(modes), limits_rad=tuple(limits),
                    knees={"hind": h["knee"], "middle": m["knee"]},
                    min_height_mm=min_height * 10.0, foot_lift=loop.get("foot_lift", True),
                    project=loop.get("project", True), initial=init, profiles=profiles)


def resolve_spec(model) -> LoopSpec:
    """A :class:`LoopSpec` from a shipped model's name, a spec file (.toml) or a LoopSpec itself."""
    if isinstance(model, LoopSpec):
        return model
    shipped = loop_models()
    if isinstance(model, str) and model in shipped:
        return load_loop_spec(shipped[model])
    if isinstance(model, (str, Path)) and Path(model).suffix == ".toml":
        return load_loop_spec(model)
    raise InputError(f"unknown loop model {model!r}; allowed: {', '.join(shipped)} or a loop spec file (.toml)")

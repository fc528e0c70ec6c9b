"""The generated kernel modules, loaded and wrapped with their metadata.

Each model of ``generated/`` (installed as :mod:`beetleleg_gen.generated`) is
one module of numba functions; :class:`Model` adds what a caller needs around
them: parameter vectors with validated overrides, the initial state from a
body position (mm), the stop limits. No sympy is imported here.

Examples
--------
>>> m = get_model("two-link")
>>> m.param_names
('l1_cm', 'l2_cm', 'm1_g', 'm2_g', 'g_cm_s2')
>>> [round(a, 3) for a in m.initial_angles_deg(6.0, 8.0)]
[124.47, 52.765]
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from types import ModuleType

import numpy as np

from beetleleg_gen import solvers
from beetleleg_gen.errors import InputError
from beetleleg_gen.generated import MODELS, VARIANTS
from beetleleg_gen.interface import KernelInterface
from beetleleg_gen.settings import check_finite

__all__ = ["Model", "Drive", "get_model", "model_names", "register_model", "require", "resolve_model", "load_module_file",
           "check_finite", "StaleKernelsError"]


_SINGLE_RUN: dict = {}


def _single_run(model: Model):
    """:meth:`Model.single_run_kernel` of ``run``, looked up once per module."""
    key = id(model.module)
    if key not in _SINGLE_RUN:
        from beetleleg_gen import aot

        aot_run = aot.load_run(model)
        jit = model.kernel("run")
        _SINGLE_RUN[key] = (model.module, jit if aot_run is None else aot.checked_run(aot_run, jit))
    return _SINGLE_RUN[key][1]


class StaleKernelsError(RuntimeError):
    """A generated module was rendered against other solver sources than the ones installed."""


def model_names(include_variants: bool = False) -> list[str]:
    """Names of the generated models (``three-link``, ``two-link``).

    Documented variants (``three-link-printed``: the mass placement of the
    thesis's printed coefficients) are listed only with ``include_variants``.
    """
    return sorted(n for n in MODELS if include_variants or n not in VARIANTS)


@dataclass(frozen=True)
class Model:
    """A generated model and its metadata.

    Attributes
    ----------
    name : str
        Model name, as in its spec (``two-link``).
    module : module
        The generated kernel module.
    """

    name: str
    module: ModuleType

    # -- metadata --------------------------------------------------------
    @property
    def title(self) -> str:
        return self.module.TITLE

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.module.N_JOINTS

    @property
    def param_names(self) -> tuple[str, ...]:
        return self.module.PARAM_NAMES

    @property
    def stop_reasons(self) -> tuple[str, ...]:
        return self.module.STOP_REASONS

    @property
    def friction_joint(self) -> int:
        """Index of the joint held by friction, or -1."""
        return self.module.FRICTION_JOINT

    @property
    def friction_default(self) -> float:
        """Default friction torque t_f of that joint, dyne*cm (NaN when none)."""
        return self.module.FRICTION_DEFAULT

    @property
    def driven(self) -> tuple[int, ...]:
        return self.module.DRIVEN_JOINTS

    # -- inputs ------------------------------------------------------------
    def params(self, overrides: dict | None = None) -> np.ndarray:
        """Parameter vector (cgs), the spec's defaults with ``overrides`` by name applied.

        Raises
        ------
        InputError
            For an unknown name or a value that is not finite and > 0.
        """
        p = self.module.DEFAULT_PARAMS.copy()
        may_be_zero = {f"{k}_{m}{u}" for m in self.muscle_names for k, u in (("beta", ""), ("alpha_opt", "_rad"))}
        for key, value in (overrides or {}).items():
            if key not in self.param_names:
                raise InputError(f"unknown parameter {key!r} for model {self.name}; "
                                 f"allowed: {', '.join(self.param_names)}")
            if key in may_be_zero:          # a muscle's fibre damping or pennation angle: >= 0
                v = check_finite(key, value)
                if v < 0:
                    raise InputError(f"{key} = {v:g} must be >= 0")
                p[self.param_names.index(key)] = v
                continue
            p[self.param_names.index(key)] = check_finite(key, value, positive=True)
        return p

    @property
    def muscle_names(self) -> tuple[str, ...]:
        """The muscles' names, as in the spec (often none); muscle k's activation is state ``2 n + k``."""
        return getattr(self.module, "MUSCLE_NAMES", ())

    @property
    def state_names(self) -> tuple[str, ...]:
        """The state's entries by name: coordinates (rad), rates ``d<coordinate>`` (rad/s), activations
        ``act_<muscle>`` (0..1)."""
        return getattr(self.module, "STATE_NAMES", tuple(self.module.COORDINATES)
                       + tuple("d" + c for c in self.module.COORDINATES))

    @property
    def muscle_start(self) -> np.ndarray:
        """Each muscle's activation at a run's start (the spec's ``initial_activation``)."""
        return np.array(getattr(self.module, "MUSCLE_STATE_START", ()), dtype=float)

    @property
    def default_excitations(self) -> dict[str, tuple]:
        """The spec's default excitation profiles by muscle: ``{"extensor": ((t_ms, e), ...)}``."""
        return {name: tuple(tuple(pt) for pt in pts)
                for name, pts in getattr(self.module, "DEFAULT_EXCITATION_PROFILES", ())}

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints' names, as in the spec (``foot``, ``knee`` ...)."""
        return self.module.JOINT_NAMES

    @property
    def default_profiles(self) -> dict[str, tuple]:
        """The spec's default torque profiles by driven joint: ``{"knee": ((t_ms, dyne_cm), ...)}`` (often empty)."""
        return {name: tuple(tuple(pt) for pt in pts) for name, pts in getattr(self.module, "DEFAULT_TORQUE_PROFILES", ())}

    def _driven_joint(self, name, what: str) -> int:
        """The index of driven joint ``name``; a one-line InputError for any other name."""
        driven = ", ".join(self.joint_names[j] for j in self.driven) or "none"
        if name not in self.joint_names:
            raise InputError(f"{what} for unknown joint {name!r} of model {self.name}; driven joints: {driven}")
        j = self.joint_names.index(name)
        if j not in self.driven:
            raise InputError(f"{what} for joint {name!r} of model {self.name}, which is {self.module.JOINT_MODES[j]}, "
                             f"not driven: only driven joints take a torque ({driven})")
        return j

    def torques(self, torque) -> np.ndarray:
        """Joint torque vector: ``torque`` (dyne*cm) on each driven joint, 0 elsewhere.

        ``torque`` is one number (every driven joint), one number per driven joint in order, or a
        dict by joint name (``{"knee": 1400}``: only driven joints; those not named get 0).

        Examples
        --------
        >>> m = get_model("three-link")
        >>> m.torques(1400).tolist(), m.torques({"knee": 1200}).tolist()
        ([0.0, 1400.0, 0.0], [0.0, 1200.0, 0.0])
        >>> m.torques({"foot": 5})
        Traceback (most recent call last):
        ...
        beetleleg_gen.errors.InputError: torque for joint 'foot' of model three-link, which is free, not driven: only driven joints take a torque (knee)
        """
        tau = np.zeros(self.n)
        if isinstance(torque, dict):
            for name, v in torque.items():
                tau[self._driven_joint(name, "torque")] = check_finite(f"torque {name}", v)
            return tau
        if not self.driven:
            given = [check_finite("torque", v) for v in np.atleast_1d(np.asarray(torque, dtype=object))]
            if any(v != 0.0 for v in given):
                shown = ", ".join(f"{v:g}" for v in given)
                raise InputError(f"model {self.name} has no driven joint: torque {shown} cannot be applied; "
                                 "give torque=0")
            return tau
        values = np.atleast_1d(np.asarray(torque, dtype=float)) if not np.isscalar(torque) else [torque]
        if len(values) == 1:
            values = list(values) * len(self.driven)
        if len(values) != len(self.driven):
            raise InputError(f"torque needs {len(self.driven)} values for model {self.name}, got {len(values)}")
        for j, v in zip(self.driven, values):
            tau[j] = check_finite("torque", v)
        return tau

    def initial_angles(self, x_mm: float, y_mm: float, params: np.ndarray | None = None,
                       stops: np.ndarray | None = None) -> np.ndarray:
        """Joint angles (rad) with the body at (x_mm, y_mm) from the foot (thesis A.1/A.2).

        The start is checked against ``stops`` (a :meth:`stop_settings` array; default the spec's limits).

        Raises
        ------
        InputError
            When no pose of this leg puts the body there, or it starts outside
            a joint limit or at/below the ground.
        """
        x = check_finite("x_mm", x_mm)
        y = check_finite("y_mm", y_mm)
        p = self.module.DEFAULT_PARAMS if params is None else params
        q = self.module.initial_angles(x / 10.0, y / 10.0, p)
        if np.isnan(q).any():
            lengths = [p[self.param_names.index(f"l{k + 1}_cm")] * 10 for k in range(self.n)]
            l1, l2 = lengths[0], lengths[1]
            d = math.hypot(x, y) - sum(lengths[2:])
            raise InputError(
                f"body position ({x:g}, {y:g}) mm is out of reach of the {self.name} leg: the foot-hip "
                f"distance is {d:.3g} mm, allowed [{abs(l1 - l2):.3g}, {l1 + l2:.3g}] mm")
        ifc = self.interface
        stops = self.module.DEFAULT_SETTINGS if stops is None else stops
        for i, coord in enumerate(ifc.coordinates):
            lo, hi = ifc.limit(stops, coord, "low"), ifc.limit(stops, coord, "high")
            if not lo < q[i] < hi:
                raise InputError(
                    f"body position ({x:g}, {y:g}) mm starts with theta{i + 1} = {math.degrees(q[i]):.2f} deg, "
                    f"outside its limits [{math.degrees(lo):g}, {math.degrees(hi):g}] deg")
        floor = ifc.min_height_cm(stops)
        if not y / 10.0 > floor:
            raise InputError(f"y_mm = {y:g} must be above the ground (> {floor * 10:g} mm)")
        return q

    def excitation_inputs(self, excitation) -> tuple[dict[int, float], dict[int, tuple], dict]:
        """Each muscle's excitation as input columns: (constants, profiles) keyed by input index n + k,
        and the excitations by muscle name as a run reports them (a number or knots)."""
        from beetleleg_gen.torques import check_excitation

        names = self.muscle_names
        given = {} if excitation is None else excitation
        if not isinstance(given, dict):
            raise InputError(f"excitation = {excitation!r}: give a dict by muscle name, e.g. "
                             "{'extensor': [(0, 0), (5, 1)]} or {'extensor': 0.5}")
        for name in given:
            if name not in names:
                from difflib import get_close_matches

                close = get_close_matches(str(name), names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise InputError(f"excitation for unknown muscle {name!r} of model {self.name}{hint}; muscles: "
                                 f"{', '.join(names) or 'none'}")
        constants: dict[int, float] = {}
        profiles: dict[int, tuple] = {}
        shown: dict = {}
        defaults = self.default_excitations
        for k, name in enumerate(names):
            v = given.get(name, defaults.get(name, 0.0))
            if isinstance(v, (int, float, np.floating)) and not isinstance(v, bool):
                e = check_finite(f"excitation {name}", v)
                if not 0.0 <= e <= 1.0:
                    raise InputError(f"excitation {name} = {e:g} must be within [0, 1]")
                constants[self.n + k] = shown[name] = e
            else:
                profiles[self.n + k] = shown[name] = check_excitation(name, v)
        return constants, profiles, shown

    def drive(self, torque=None, profile: dict | None = None, excitation: dict | None = None) -> "Drive":
        """The joint torques of a run: constants and profiles by joint, and the kernels' torque table.

        Parameters
        ----------
        torque : float, sequence or dict, optional
            Constant torques, dyne*cm, as for :meth:`torques`.
        profile : dict, optional
            Piecewise-linear torque profiles by driven joint name: ``{"knee": [(0, 0), (20, 1400)]}``,
            knots (time ms, torque dyne*cm) with increasing times, linear between them and held at the
            end values outside (:mod:`beetleleg_gen.torques`).
        excitation : dict, optional
            Each muscle's excitation (0..1) by name: a constant or knots (time ms, excitation), as a
            profile; a muscle not named follows the spec's ``excitation_ms``, else 0.

        Each driven joint takes the torque given for it, or its profile, or else the spec's default
        profile (:attr:`default_profiles`); a joint given both a torque and a profile, or a driven joint
        given neither (with no default), is refused. A joint not driven takes none.

        Returns
        -------
        Drive

        Examples
        --------
        >>> m = get_model("two-link")
        >>> d = m.drive(profile={"knee": [(0, 0), (20, 1400)]})
        >>> d.table.tolist(), d.constants, d.profiles
        ([[0.0, 0.0, 0.0], [0.02, 0.0, 1400.0]], {}, {'knee': ((0.0, 0.0), (20.0, 1400.0))})
        >>> m.drive(1450).table.tolist()
        [[0.0, 0.0, 1450.0]]
        """
        from beetleleg_gen.torques import check_profile

        profiles: dict[int, tuple] = {}
        if profile is not None:
            if not isinstance(profile, dict):
                raise InputError(f"torque profile = {profile!r}: give a dict by joint name, e.g. "
                                 "{'knee': [(0, 0), (20, 1400)]}")
            for name, pts in profile.items():
                profiles[self._driven_joint(name, "torque profile")] = check_profile(name, pts)
        constants: dict[int, float] = {}
        if torque is not None:
            if isinstance(torque, dict):
                named = [self._driven_joint(name, "torque") for name in torque]
            else:
                named = list(self.driven)
            tau = self.torques(torque)
            for j in named:
                if j in profiles:
                    raise InputError(f"joint {self.joint_names[j]!r} is given both a torque and a torque profile: "
                                     "give one")
                constants[j] = float(tau[j])
        defaults = self.default_profiles
        for j in self.driven:
            name = self.joint_names[j]
            if j in constants or j in profiles:
                continue
            if name in defaults:
                profiles[j] = check_profile(name, defaults[name])
                continue
            raise InputError(f"no torque for driven joint {name!r} of model {self.name}: give a torque (--torque, "
                             "torque=; dyne*cm) or a torque profile (--torque-profile, torque_profile=)")
        e_constants, e_profiles, excitations = self.excitation_inputs(excitation)
        table = self.interface.torque_table({**constants, **e_constants}, {**profiles, **e_profiles})
        return Drive(constants={self.joint_names[j]: v for j, v in sorted(constants.items())},
                     profiles={self.joint_names[j]: pts for j, pts in sorted(profiles.items())}, table=table,
                     excitations=excitations)

    def initial_state_from(self, initial: dict, params: np.ndarray | None = None, stops: np.ndarray | None = None,
                           held: bool = False) -> np.ndarray:
        """The state ``[q, qdot, activations]`` (rad, rad/s, 0..1) from joint angles and rates given directly.

        Parameters
        ----------
        initial : dict
            Every coordinate's angle in degrees (``theta1``, ``theta2`` ...) and any rate in deg/s
            (``dtheta1`` ...; those not given are 0), and any muscle's activation ``act_<muscle>`` (0..1;
            default the spec's ``initial_activation``).
        params, stops
            As for :meth:`initial_angles`: the start is checked against the joint limits of ``stops``
            (open intervals) and must put the body above the ground.
        held : bool
            The friction joint is held (run mode ``locked``): its rate must be 0.

        Raises
        ------
        InputError
            A name that is not a coordinate or rate, a missing angle, a value that is not finite, an
            angle outside its limits, the body at or below the ground, a held joint given a rate.

        Examples
        --------
        >>> m = get_model("two-link")
        >>> y0 = m.initial_state_from({"theta1": 90, "theta2": 100, "dtheta1": 180})
        >>> [round(float(v), 6) for v in y0]
        [1.570796, 1.745329, 3.141593, 0.0]
        >>> m.initial_state_from({"theta1": 90})
        Traceback (most recent call last):
        ...
        beetleleg_gen.errors.InputError: initial state of two-link: give every angle (degrees): missing theta2; rates dtheta1, dtheta2 (deg/s) default to 0
        """
        ifc = self.interface
        coords = ifc.coordinates
        rates = tuple("d" + c for c in coords)
        acts = tuple("act_" + m for m in self.muscle_names)
        if not isinstance(initial, dict):
            raise InputError(f"initial = {initial!r}: give a dict of angles (degrees) and rates (deg/s) by coordinate, "
                             f"e.g. {{'{coords[0]}': 60}}")
        for key in initial:
            if key not in coords + rates + acts:
                raise InputError(f"initial state: unknown coordinate {key!r} of model {self.name}; allowed: "
                                 f"{', '.join(coords + rates + acts)} (angles deg, rates deg/s, activations 0..1)")
        act = self.muscle_start.copy()
        for k, a in enumerate(acts):
            if a in initial:
                act[k] = check_finite(f"initial {a}", initial[a])
                if not 0.0 <= act[k] <= 1.0:
                    raise InputError(f"initial {a} = {act[k]:g} must be within [0, 1]")
        missing = [c for c in coords if c not in initial]
        if missing:
            raise InputError(f"initial state of {self.name}: give every angle (degrees): missing {', '.join(missing)}; "
                             f"rates {', '.join(rates)} (deg/s) default to 0")
        q = np.array([math.radians(check_finite(f"initial {c} (deg)", initial[c])) for c in coords])
        qd = np.array([math.radians(check_finite(f"initial {r} (deg/s)", initial.get(r, 0.0))) for r in rates])
        stops = self.module.DEFAULT_SETTINGS if stops is None else stops
        for i, c in enumerate(coords):
            lo, hi = ifc.limit(stops, c, "low"), ifc.limit(stops, c, "high")
            if not lo < q[i] < hi:
                raise InputError(f"initial {c} = {math.degrees(q[i]):g} deg is outside its limits "
                                 f"({math.degrees(lo):g}, {math.degrees(hi):g}) deg")
        if held and self.friction_joint >= 0 and qd[self.friction_joint] != 0.0:
            r = rates[self.friction_joint]
            raise InputError(f"initial {r} = {math.degrees(qd[self.friction_joint]):g} deg/s: joint "
                             f"{self.joint_names[self.friction_joint]!r} is held by friction, its rate must be 0 "
                             "(or release it: frictionless)")
        p = self.module.DEFAULT_PARAMS if params is None else params
        y_cm = float(self.module.body_position(q, p)[1])
        floor = ifc.min_height_cm(stops)
        if not y_cm > floor:
            shown = ", ".join(f"{c} = {initial[c]:g}" for c in coords)
            raise InputError(f"initial angles {shown} deg put the body at y = {y_cm * 10:g} mm: it must start above "
                             f"the ground (> {floor * 10:g} mm)")
        return np.concatenate([q, qd, act])

    def initial_angles_deg(self, x_mm: float, y_mm: float) -> list[float]:
        """:meth:`initial_angles` in degrees, as a list."""
        return [math.degrees(a) for a in self.initial_angles(x_mm, y_mm)]

    def initial_state(self, x_mm: float, y_mm: float, params: np.ndarray | None = None,
                      stops: np.ndarray | None = None) -> np.ndarray:
        """State at rest with the body at (x_mm, y_mm): ``[q, 0]``, then each muscle's start activation
        (:attr:`muscle_start`) (``stops``: as :meth:`initial_angles`)."""
        return np.concatenate([self.initial_angles(x_mm, y_mm, params, stops), np.zeros(self.n), self.muscle_start])

    def run_mode(self, frictionless: bool) -> str:
        """``locked`` for a model with a friction joint (unless frictionless), else ``free``."""
        return "locked" if self.friction_joint >= 0 and not frictionless else "free"

    @property
    def variant_of(self) -> str | None:
        """The model this one is a documented variant of, or None."""
        return VARIANTS.get(self.name)

    @property
    def interface(self) -> KernelInterface:
        """The named layouts of this model's kernel arrays (:class:`~beetleleg_gen.interface.KernelInterface`)."""
        return KernelInterface.of(self.module)

    def stop_settings(self, event_mode: str = "located", limits_deg: dict | None = None) -> np.ndarray:
        """The kernels' settings array with the event mode and joint-limit overrides applied (a copy).

        See :meth:`beetleleg_gen.interface.KernelInterface.settings_array`.

        Examples
        --------
        >>> m = get_model("two-link")
        >>> s = m.stop_settings(limits_deg={"theta2": (None, 150)})
        >>> [round(math.degrees(m.interface.limit(s, "theta2", side)), 6) for side in ("low", "high")]
        [40.0, 150.0]
        """
        return self.interface.settings_array(event_mode, limits_deg)

    def kernel(self, name: str):
        """A generated function by name."""
        return getattr(self.module, name)

    def single_run_kernel(self, name: str):
        """The kernel for single runs of ``name`` (``run``, ``run_dopri5``): for ``run``, the one compiled
        ahead of time for this module when it was built (:mod:`beetleleg_gen.aot`: a first run in a fresh
        process compiles nothing), taken for the arguments it was compiled for; otherwise, and for any
        other name, :meth:`kernel`."""
        if name != "run":
            return self.kernel(name)
        return _single_run(self)


@dataclass(frozen=True)
class Drive:
    """The joint torques of a run (:meth:`Model.drive`).

    Attributes
    ----------
    constants : dict
        Constant torques by joint name, dyne*cm.
    profiles : dict
        Torque profiles by joint name: ``((t_ms, dyne_cm), ...)``.
    table : numpy.ndarray
        The kernels' torque table (``TORQUE_COLUMNS``: time s, each joint's torque dyne*cm, each
        muscle's excitation).
    excitations : dict
        Each muscle's excitation by name: a constant (0..1) or knots ``((t_ms, e), ...)``.
    """

    constants: dict
    profiles: dict
    table: np.ndarray
    excitations: dict = field(default_factory=dict)



#: models loaded from specs outside the package (:func:`beetleleg_gen.model_cache.load_model`), by name
_LOADED: dict[str, Model] = {}


def register_model(model: Model) -> Model:
    """Make a model loaded from a spec known by its name to :func:`get_model` (a later one replaces it)."""
    _LOADED[model.name] = model
    return model


def get_model(name: str) -> Model:
    """The model called ``name``: a generated one, or one loaded from a spec in this process.

    Raises
    ------
    InputError
        For a name that is neither.
    """
    if name in _LOADED:
        return _LOADED[name]
    if name not in MODELS:
        loaded = f"; loaded from specs: {', '.join(sorted(_LOADED))}" if _LOADED else ""
        raise InputError(f"unknown model {name!r}; allowed: {', '.join(model_names(include_variants=True))}"
                         f"{loaded} (or give a spec file: --spec PATH, spec=PATH)")
    return _shipped_model(name)


@lru_cache(maxsize=None)
def _shipped_model(name: str) -> Model:
    module = importlib.import_module(f"beetleleg_gen.generated.{MODELS[name][0]}")
    check_solver_sources(module)
    return Model(name, module)


def require(**values) -> None:
    """Refuse a required argument left out (None), naming it (an API that also takes ``spec=``
    gives its positional arguments defaults)."""
    missing = [name for name, v in values.items() if v is None]
    if missing:
        raise InputError(f"{', '.join(missing)} {'is' if len(missing) == 1 else 'are'} required")


def resolve_model(model=None, spec=None) -> Model:
    """The model a call names: ``model`` (a name or a :class:`Model`) or ``spec`` (a spec file's path).

    Raises
    ------
    InputError
        When both or neither are given, or as :func:`get_model` / :func:`beetleleg_gen.model_cache.load_model`.
    """
    if model is not None and spec is not None:
        raise InputError(f"give a model ({model if isinstance(model, str) else model.name!r}) or spec= "
                         f"({str(spec)!r}), not both")
    if model is None and spec is None:
        raise InputError(f"give a model ({', '.join(model_names())}) or spec= (a spec file's path)")
    if spec is not None:
        from beetleleg_gen.model_cache import load_model

        return load_model(spec)
    return model if isinstance(model, Model) else get_model(model)


def load_module_file(path, name: str, *, keep: bool = True) -> ModuleType:
    """Import the generated module at ``path`` (any folder) as ``name``, without compiling a kernel.

    ``keep``: leave it in ``sys.modules`` (numba's cache and a later import find it there); a module
    whose import fails is never left there.
    """
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    if keep:
        sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None) if keep else None
        raise
    return module


def check_solver_sources(module: ModuleType) -> None:
    """Refuse a generated module rendered against other solver sources than the installed ones.

    numba caches a kernel with the solver code it calls but watches only the
    kernel's own file; a module whose ``SOLVER_SHA256`` differs from
    :func:`beetleleg_gen.solvers.source_hash` could run stale solver code.

    Raises
    ------
    StaleKernelsError
        Naming the module and the command that fixes it (``make derive``).
    """
    if getattr(module, "SOLVER_SHA256", None) != solvers.source_hash():
        raise StaleKernelsError(f"{module.__name__} was generated against other solver sources than "
                                f"beetleleg_gen.solvers: run `make derive` (python -m beetleleg_gen.derive)")

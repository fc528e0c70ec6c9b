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
import math
from dataclasses import dataclass
from functools import lru_cache
from types import ModuleType

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.generated import MODELS, VARIANTS

__all__ = ["Model", "get_model", "model_names", "check_finite"]


def model_names(include_variants: bool = False) -> list[str]:
    """Names of the generated models (``three-link``, ``two-link``).

    Documented variants (``three-link-printed``: the mass placement of the
    thesis's printed coefficients) are listed only with ``include_variants``.
    """
    return sorted(n for n in MODELS if include_variants or n not in VARIANTS)


def check_finite(name: str, value, *, positive: bool = False, nonnegative: bool = False,
                 allow_inf: bool = False) -> float:
    """Validate one number from a user; raise :class:`InputError` naming it otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r} is not a number") from None
    if math.isnan(x):
        raise InputError(f"{name} = nan is not allowed: give a finite number")
    if math.isinf(x) and not (allow_inf and x > 0):
        raise InputError(f"{name} = {x} is not allowed: give a finite number")
    if positive and not x > 0:
        raise InputError(f"{name} = {x:g} must be > 0")
    if nonnegative and not x >= 0:
        raise InputError(f"{name} = {x:g} must be >= 0")
    return x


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
        for key, value in (overrides or {}).items():
            if key not in self.param_names:
                raise InputError(f"unknown parameter {key!r} for model {self.name}; "
                                 f"allowed: {', '.join(self.param_names)}")
            p[self.param_names.index(key)] = check_finite(key, value, positive=True)
        return p

    def torques(self, torque) -> np.ndarray:
        """Joint torque vector: ``torque`` (dyne*cm) on each driven joint, 0 elsewhere."""
        tau = np.zeros(self.n)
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
            l1, l2 = p[0] * 10, p[1] * 10
            extra = sum(p[k] * 10 for k in range(2, self.n))
            d = math.hypot(x, y) - extra
            raise InputError(
                f"body position ({x:g}, {y:g}) mm is out of reach of the {self.name} leg: the foot-hip "
                f"distance is {d:.3g} mm, allowed [{abs(l1 - l2):.3g}, {l1 + l2:.3g}] mm")
        stops = self.module.STOPS if stops is None else stops
        for i in range(self.n):
            lo, hi = stops[2 * i], stops[2 * i + 1]
            if not lo < q[i] < hi:
                raise InputError(
                    f"body position ({x:g}, {y:g}) mm starts with theta{i + 1} = {math.degrees(q[i]):.2f} deg, "
                    f"outside its limits [{math.degrees(lo):g}, {math.degrees(hi):g}] deg")
        if not y / 10.0 > stops[2 * self.n]:
            raise InputError(f"y_mm = {y:g} must be above the ground (> {stops[2 * self.n] * 10:g} mm)")
        return q

    def initial_angles_deg(self, x_mm: float, y_mm: float) -> list[float]:
        """:meth:`initial_angles` in degrees, as a list."""
        return [math.degrees(a) for a in self.initial_angles(x_mm, y_mm)]

    def initial_state(self, x_mm: float, y_mm: float, params: np.ndarray | None = None,
                      stops: np.ndarray | None = None) -> np.ndarray:
        """State at rest with the body at (x_mm, y_mm): ``[q, 0]`` (``stops``: as :meth:`initial_angles`)."""
        return np.concatenate([self.initial_angles(x_mm, y_mm, params, stops), np.zeros(self.n)])

    def run_mode(self, frictionless: bool) -> str:
        """``locked`` for a model with a friction joint (unless frictionless), else ``free``."""
        return "locked" if self.friction_joint >= 0 and not frictionless else "free"

    @property
    def variant_of(self) -> str | None:
        """The model this one is a documented variant of, or None."""
        return VARIANTS.get(self.name)

    def stop_settings(self, event_mode: str = "located", limits_deg: dict | None = None) -> np.ndarray:
        """The STOPS array with the event mode set (a copy; the module's is never changed).

        ``located`` (default): the stop is found inside the last step;
        ``grid_before`` / ``grid_after``: the run ends on the last grid point
        inside the limits / the first past them.

        ``limits_deg`` overrides joint limits: ``{"theta2": (40, 150)}`` (degrees; a side
        given as None keeps the spec's value, ``-inf``/``inf`` removes it).

        Examples
        --------
        >>> m = get_model("two-link")
        >>> [round(math.degrees(a), 6) for a in m.stop_settings(limits_deg={"theta2": (None, 150)})[2:4]]
        [40.0, 150.0]
        """
        modes = self.module.EVENT_MODES
        if event_mode not in modes:
            raise InputError(f"event mode {event_mode!r}; allowed: {', '.join(modes)}")
        stops = self.module.STOPS.copy()
        stops[self.module.EVENT_MODE_INDEX] = modes.index(event_mode)
        coords = self.module.COORDINATES
        for name, pair in (limits_deg or {}).items():
            if name not in coords:
                raise InputError(f"joint limit for unknown coordinate {name!r}; allowed: {', '.join(coords)}")
            try:
                lo, hi = pair
            except (TypeError, ValueError):
                raise InputError(f"joint limit {name} = {pair!r} must be a pair (low, high) in degrees") from None
            i = coords.index(name)
            for k, v in ((0, lo), (1, hi)):
                if v is None:
                    continue
                try:
                    v = float(v)
                except (TypeError, ValueError):
                    raise InputError(f"joint limit {name} = {pair!r}: {v!r} is not a number of degrees") from None
                if math.isnan(v):
                    raise InputError(f"joint limit {name} = {pair!r}: NaN is not allowed (degrees or +-inf)")
                stops[2 * i + k] = math.radians(v)
            if not stops[2 * i] < stops[2 * i + 1]:
                raise InputError(f"joint limit {name} = [{math.degrees(stops[2 * i]):g}, "
                                 f"{math.degrees(stops[2 * i + 1]):g}] deg: the low limit must be below the high one")
        return stops

    def kernel(self, name: str):
        """A generated function by name."""
        return getattr(self.module, name)


@lru_cache(maxsize=None)
def get_model(name: str) -> Model:
    """The generated model called ``name``.

    Raises
    ------
    InputError
        For a name that is not a generated model.
    """
    if name not in MODELS:
        raise InputError(f"unknown model {name!r}; allowed: {', '.join(model_names(include_variants=True))}")
    module = importlib.import_module(f"beetleleg_gen.generated.{MODELS[name][0]}")
    return Model(name, module)

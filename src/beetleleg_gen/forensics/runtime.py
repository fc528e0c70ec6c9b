"""Every call the forensic study makes into the runtime, in one place.

The study runs the generated models through the runtime -- batch runs to the stop, single runs with
every step recorded -- and reads joint and body positions from the generated kinematics. Each call
into :mod:`beetleleg_gen.kernels`, :mod:`beetleleg_gen.batch`, :mod:`beetleleg_gen.simulate` and the
generated model modules, and every result field or trajectory column the study reads, is in this
file, so a change of the kernel interface is made here alone.

Models are named as the runtime names them (``"two-link"``, ``"three-link-printed"``). A run takes
its parameters as overrides by name (``{"m1_g": 0.02}``); the kinematics take the model's parameter
vector (:func:`param_vector`, :func:`with_params`), in the model's ``PARAM_NAMES`` order. Positions
and velocities are those of the generated modules: cm and cm/s, relative to the foot.

Examples
--------
>>> p = param_vector("two-link", {})
>>> [round(float(v), 3) for v in body_positions_cm("two-link", [[math.pi / 2, math.pi / 2]], p)[0]]
[1.19, 1.04]
>>> [round(float(v), 3) for v in body_positions_cm("two-link", [[math.pi / 2, math.pi / 2]],
...                                                 with_params("two-link", p, l1_cm=1.0, l2_cm=1.0))[0]]
[1.0, 1.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beetleleg_gen.settings import RunSettings
from beetleleg_gen.batch import initial_states, run_batch
from beetleleg_gen.kernels import check_finite, get_model
from beetleleg_gen.simulate import simulate

__all__ = ["Ends", "Trace", "check_finite", "check_start", "has_friction", "friction_default", "joint_limits_rad",
           "param_vector", "param_value", "with_params", "run_ends", "start_angles", "run_trace",
           "body_positions_cm", "joint_positions_cm", "body_velocities_cm_s"]


def _model(model):
    """The :class:`~beetleleg_gen.kernels.Model` of ``model`` (a name, or a Model already)."""
    return get_model(model) if isinstance(model, str) else model


# -- metadata and inputs ----------------------------------------------------------------------
def has_friction(model) -> bool:
    """True when ``model`` has a joint held by friction (its runs take a friction torque t_f)."""
    return _model(model).friction_joint >= 0


def friction_default(model) -> float:
    """The spec's friction torque t_f of ``model``'s friction joint, dyne*cm (NaN when it has none)."""
    return _model(model).friction_default


def joint_limits_rad(model) -> dict[str, tuple[float, float]]:
    """The spec's joint limits of ``model``: ``coordinate -> (low, high)``, rad (``+-inf``: none).

    Examples
    --------
    >>> [round(math.degrees(v), 6) for v in joint_limits_rad("two-link")["theta2"]]
    [40.0, 140.0]
    """
    m = _model(model)
    ifc, s = m.interface, m.module.DEFAULT_SETTINGS
    return {name: (ifc.limit(s, name, "low"), ifc.limit(s, name, "high")) for name in ifc.coordinates}


def param_vector(model, params: dict | None) -> np.ndarray:
    """``model``'s parameter vector (a fresh copy) with ``params`` overrides by name applied."""
    return _model(model).params(params)


def param_value(model, p: np.ndarray, name: str) -> float:
    """The parameter ``name`` (``"l1_cm"``, ...) of the parameter vector ``p`` of ``model``."""
    return float(p[_model(model).param_names.index(name)])


def with_params(model, p: np.ndarray, **values: float) -> np.ndarray:
    """A copy of the parameter vector ``p`` of ``model`` with ``values`` set by name (``l1_cm=1.0``)."""
    names = _model(model).param_names
    q = np.array(p, dtype=np.float64)
    for name, v in values.items():
        q[names.index(name)] = v
    return q


def check_start(model, x_mm: float, y_mm: float, params: dict | None, event_mode: str,
                limits_deg: dict | None) -> None:
    """Raise :class:`~beetleleg_gen.errors.InputError` unless a run of ``model`` can start at (x_mm, y_mm).

    The start must have a pose and lie inside the joint limits of ``limits_deg`` (as a run enforces them).
    """
    m = _model(model)
    m.initial_angles(x_mm, y_mm, m.params(params), m.stop_settings(event_mode, limits_deg))


# -- runs ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Ends:
    """Where a batch of runs stopped.

    Attributes
    ----------
    time_ms, xtravel_mm, ytravel_mm : numpy.ndarray
        Time of travel and the body's travel of each run (the kernel's).
    angles_end : numpy.ndarray
        Joint angles at the stop, one row per run, rad.
    """

    time_ms: np.ndarray
    xtravel_mm: np.ndarray
    ytravel_mm: np.ndarray
    angles_end: np.ndarray


def run_ends(model, x_mm, y_mm, T2, t_f, *, params: dict | None, step_ms: float, event_mode: str,
             limits_deg: dict | None) -> Ends:
    """Run many cases of ``model`` from rest to their stops (:func:`beetleleg_gen.batch.run_batch`).

    ``t_f`` (friction torques, one per case) is passed only to a model with a friction joint; the other
    keywords are those of ``run_batch``.
    """
    n = _model(model).n
    res = run_batch(model, x_mm, y_mm, T2, t_f if has_friction(model) else None,
                    settings=_emulating(step_ms, params, event_mode, limits_deg))
    return Ends(res.time_ms.copy(), res.xtravel_mm.copy(), res.ytravel_mm.copy(), res.y_end[:, :n].copy())


def _emulating(step_ms, params, event_mode, limits_deg) -> RunSettings:
    """Run settings of an emulated program: its own fixed step, no error estimate (the step is part of the
    hypothesis, not an approximation to refine)."""
    return RunSettings(step_ms=step_ms, params=params, event_mode=event_mode, limits_deg=limits_deg, check=False)


def start_angles(model, x_mm, y_mm, params: dict | None) -> np.ndarray:
    """Joint angles at rest with the body at each (x_mm, y_mm), one row per case, rad (as a batch starts)."""
    y0, _ = initial_states(model, x_mm, y_mm, params)
    return y0[:, :_model(model).n].copy()


@dataclass(frozen=True)
class Trace:
    """One run with every step recorded: row 0 the start, one row per step, the last row the stop.

    Attributes
    ----------
    time_ms : float
        The run's time of travel (the stop rule's).
    t_ms : numpy.ndarray
        Time of each row, ms.
    states : numpy.ndarray
        State of each row: the joint angles (rad), then their rates (rad/s), in the model's order.
    body_mm : numpy.ndarray
        The body's position of each row as the kernel recorded it, mm (columns x, y).
    """

    time_ms: float
    t_ms: np.ndarray
    states: np.ndarray
    body_mm: np.ndarray

    @property
    def angles(self) -> np.ndarray:
        """Joint angles of each row, rad."""
        return self.states[:, :self.states.shape[1] // 2]


def run_trace(model, x_mm: float, y_mm: float, T2: float, t_f: float | None, *, params: dict | None,
              step_ms: float, event_mode: str, limits_deg: dict | None) -> Trace:
    """Run one case of ``model`` recording every step (:func:`beetleleg_gen.simulate.simulate`).

    ``t_f`` is passed only to a model with a friction joint. The arrays are read-only (a trace may be cached).
    """
    m = _model(model)
    r = simulate(m, x_mm, y_mm, T2, t_f if has_friction(m) else None, trajectory=True,
                 settings=_emulating(step_ms, params, event_mode, limits_deg))
    traj, cols = r.trajectory, r.trajectory_columns
    coords = m.module.COORDINATES
    states = traj[:, [cols.index(c) for c in coords] + [cols.index("d" + c) for c in coords]]
    body = traj[:, [cols.index("body_x_cm"), cols.index("body_y_cm")]] * 10.0
    t_ms = traj[:, cols.index("t_s")] * 1e3
    for a in (states, body, t_ms):
        a.setflags(write=False)
    return Trace(r.time_ms, t_ms, states, body)


# -- the generated kinematics, row by row -------------------------------------------------------------
def _each_row(kernel, rows, p: np.ndarray) -> np.ndarray:
    """``kernel(row, p)`` (an (x, y) pair) for every row of ``rows``: array (rows, 2)."""
    rows = np.array(rows, dtype=np.float64)          # a writable C-contiguous copy: the kernels' compiled type
    out = np.empty((len(rows), 2))
    for i in range(len(rows)):
        out[i] = kernel(rows[i], p)
    return out


def body_positions_cm(model, angles, p: np.ndarray) -> np.ndarray:
    """The body's (x, y) relative to the foot for each row of joint ``angles`` (generated ``body_position``), cm."""
    return _each_row(_model(model).module.body_position, angles, p)


def joint_positions_cm(model, angles, p: np.ndarray, joint: int) -> np.ndarray:
    """The (x, y) of ``joint`` (0 the foot, k the end of link k) for each row of ``angles``, cm.

    From the generated ``joint_positions``.
    """
    jp = _model(model).module.joint_positions
    return _each_row(lambda q, pv: jp(q, pv)[joint], angles, p)


def body_velocities_cm_s(model, states, p: np.ndarray) -> np.ndarray:
    """The body's (vx, vy) for each row of ``states`` (angles, then rates), cm/s (generated ``body_velocity``)."""
    return _each_row(_model(model).module.body_velocity, states, p)

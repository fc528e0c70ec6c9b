"""Running a hypothesis: the numbers the original program would have printed for each row.

A hypothesis's run options (:meth:`~beetleleg_gen.forensics.hypotheses.Hypothesis.run_options`) go to
the runtime (:mod:`beetleleg_gen.forensics.runtime`); its measurement options are applied to the
results here. Without recorded outputs a model's rows run as one batch and the travel is the kernel's
(``point = body``) or that of the coxa, the end of link 2 (``point = hip``), between the start and the
stop. With ``record_ms`` each row runs once with every step recorded and the outputs are read at the
last record (:func:`record_index`). The two-link program's own ways of writing the body's position
(``two_link_output``) are read from the recorded steps too (:func:`two_link_positions`). Positions and
velocities come from the generated kinematics (``body_position``, ``joint_positions``,
``body_velocity``), with the link lengths a program wrote them with set in the parameter vector. Every
run is cached: the search asks for the same runs under many hypotheses.
"""

from __future__ import annotations

import functools

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics import runtime
from beetleleg_gen.forensics.hypotheses import Hypothesis, steps_per_record
from beetleleg_gen.thesis_data import ThesisRow

__all__ = ["evaluate", "record_index", "two_link_positions", "unit_link_params", "row_trace"]

#: the joint whose travel ``point = hip`` reports: the coxa, at the end of link 2 (0 is the foot)
HIP_JOINT = 2


def _params_key(params: dict) -> tuple:
    return tuple(sorted(params.items()))


def _limits_key(limits: dict | None):
    return None if limits is None else tuple(sorted(limits.items()))


def _unkey(key):
    return None if key is None else dict(key)


def _hip_mm(model: str, angles, p: np.ndarray) -> np.ndarray:
    """The hip (:data:`HIP_JOINT`) relative to the foot for each row of joint ``angles``, mm (x, y)."""
    return runtime.joint_positions_cm(model, angles, p, HIP_JOINT) * 10.0


@functools.lru_cache(maxsize=1024)
def _start_hip(model: str, rows: tuple, params: tuple) -> np.ndarray:
    """The hip at the start of each of ``rows``, mm: it depends on the parameters, not on step, stop or limits."""
    pd = dict(params)
    q0 = runtime.start_angles(model, [r.x_mm for r in rows], [r.y_mm for r in rows], pd)
    return _hip_mm(model, q0, runtime.param_vector(model, pd))


@functools.lru_cache(maxsize=4096)
def _batch(model: str, rows: tuple, params: tuple, step_ms: float, event_mode: str, limits=None) -> dict:
    """Time, body travel and hip travel of ``rows`` run as one batch of ``model``."""
    pd = dict(params)
    ends = runtime.run_ends(model, [r.x_mm for r in rows], [r.y_mm for r in rows], [r.T2 for r in rows],
                            [r.t_f for r in rows], params=pd, step_ms=step_ms, event_mode=event_mode,
                            limits_deg=_unkey(limits))
    h0 = _start_hip(model, rows, params)
    h1 = _hip_mm(model, ends.angles_end, runtime.param_vector(model, pd))
    return {"time_ms": ends.time_ms, "body": (ends.xtravel_mm, ends.ytravel_mm),
            "hip": (h1[:, 0] - h0[:, 0], h1[:, 1] - h0[:, 1])}


@functools.lru_cache(maxsize=4096)
def _trace(model: str, row: ThesisRow, params: tuple, step_ms: float, event_mode: str, limits=None) -> runtime.Trace:
    return runtime.run_trace(model, row.x_mm, row.y_mm, row.T2, row.t_f, params=dict(params), step_ms=step_ms,
                             event_mode=event_mode, limits_deg=_unkey(limits))


def row_trace(model: str, row: ThesisRow, opts: dict) -> runtime.Trace:
    """One row of ``model`` run under the run options ``opts`` with every step recorded (cached).

    Parameters
    ----------
    model : str
        The model the row runs with (:meth:`Hypothesis.model_name`).
    row : ThesisRow
    opts : dict
        :meth:`Hypothesis.run_options` of the row's model.
    """
    return _trace(model, row, _params_key(opts["params"]), float(opts["step_ms"]), opts["event_mode"],
                  _limits_key(opts["limits_deg"]))


def record_index(n_rows: int, every: int | None, record_stop: str = "before",
                 event_mode: str = "grid_after") -> int:
    """Index of the last written output row of a trajectory of ``n_rows`` rows.

    The trajectory has row 0 at the start and one row per step; its last row depends on
    ``event_mode``: ``grid_after`` -- the stopping step (the first past a limit); ``grid_before`` --
    the last step inside the limits (a written step like any other; the stopping step never
    happens); ``located`` -- the stop located inside the last step (off the step grid, so never
    a record). Outputs are written every ``every`` steps from the start (``None``: the final state
    is the output). ``record_stop`` says whether a stopping step (``grid_after``) that falls on a
    record is written (``"at"``) or not (``"before"``).

    Examples
    --------
    >>> record_index(531, 10), record_index(531, 10, "at"), record_index(531, None)
    (520, 530, 530)
    >>> record_index(530, 10), record_index(530, 10, "at")
    (520, 520)
    >>> record_index(531, 10, "before", "grid_before"), record_index(531, 10, "at", "located")
    (530, 520)
    """
    last = n_rows - 1
    if record_stop not in ("before", "at"):
        raise InputError(f"record_stop = {record_stop!r}; allowed: before, at")
    if event_mode not in ("located", "grid_before", "grid_after"):
        raise InputError(f"event mode {event_mode!r}; allowed: located, grid_before, grid_after")
    if every is None or last <= 0:
        return max(last, 0)
    if event_mode == "located" or (event_mode == "grid_after" and record_stop == "before"):
        return ((last - 1) // every) * every
    return (last // every) * every


@functools.lru_cache(maxsize=8192)
def _recorded(model: str, row: ThesisRow, params: tuple, step_ms: float, event_mode: str, record_ms, point: str,
              time_from: str = "steps", record_stop: str = "before", limits=None) -> tuple[float, float, float]:
    """(time, xtravel, ytravel) of one row with outputs written every ``record_ms``, of the body or the hip."""
    tr = _trace(model, row, params, step_ms, event_mode, limits)
    last = record_index(len(tr.t_ms), steps_per_record(record_ms, step_ms), record_stop, event_mode)
    if point == "hip":
        pos = _hip_mm(model, tr.angles[[0, last]], runtime.param_vector(model, dict(params)))
    else:
        pos = tr.body_mm[[0, last]]
    t = tr.t_ms[last] if time_from == "record" else tr.time_ms
    return t, pos[1, 0] - pos[0, 0], pos[1, 1] - pos[0, 1]


def unit_link_params(p: np.ndarray) -> np.ndarray:
    """The two-link parameter vector ``p`` with both link lengths 1 cm: the printed ``1.`` of ch. 4.2."""
    return runtime.with_params("two-link", p, l1_cm=1.0, l2_cm=1.0)


def _single_length_params(p: np.ndarray) -> np.ndarray:
    """The two-link parameter vector ``p`` with l1 for both links (the one length symbol of ch. 4.2's x_2)."""
    return runtime.with_params("two-link", p, l2_cm=runtime.param_value("two-link", p, "l1_cm"))


def two_link_positions(angles, output: str, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The body's (x, y) in mm as a two-link program would write them under ``output``.

    Parameters
    ----------
    angles : array_like
        Rows of joint angles (theta1, theta2), rad.
    output : str
        ``state``: the generated body position (x = l1 cos th1 - l2 cos(th1 + th2), y likewise, ch. 4.2);
        ``y_l1``: l1 for both links in y; ``unit``: 1 cm for both links in x and y (the printed
        ``x_2 = 1.cos th1 - 1.cos(th1 + th2)``).
    p : numpy.ndarray
        The two-link parameter vector of the run (the dynamics' lengths).

    Returns
    -------
    x, y : numpy.ndarray
        One value per row of ``angles``.

    Examples
    --------
    >>> x, y = two_link_positions([[np.pi / 2, np.pi / 2]], "unit", runtime.param_vector("two-link", {}))
    >>> round(float(x[0]), 12), round(float(y[0]), 12)
    (10.0, 10.0)
    """
    pos = runtime.body_positions_cm("two-link", angles, unit_link_params(p) if output == "unit" else p) * 10.0
    y = pos[:, 1]
    if output == "y_l1":
        y = runtime.body_positions_cm("two-link", angles, _single_length_params(p))[:, 1] * 10.0
    return pos[:, 0], y


def _velocity_sum(model: str, states: np.ndarray, p: np.ndarray, output: str, dt: float) -> tuple[float, float]:
    """Travel (mm) as the sum of the body velocity at each of ``states`` times ``dt`` (s): ``vsum``/``vsum_y_l1``."""
    v = runtime.body_velocities_cm_s(model, states, p)
    vy = v[:, 1] if output == "vsum" else runtime.body_velocities_cm_s(model, states, _single_length_params(p))[:, 1]
    return float(np.sum(v[:, 0]) * dt * 10.0), float(np.sum(vy) * dt * 10.0)


@functools.lru_cache(maxsize=8192)
def _two_link_output(model: str, row: ThesisRow, params: tuple, step_ms: float, event_mode: str,
                     record_ms, time_from: str, output: str, record_stop: str = "before",
                     limits=None) -> tuple[float, float, float]:
    """(time, xtravel, ytravel) of a two-link row under ``two_link_output`` (see :data:`PROPERTIES`).

    Records are every ``record_ms / step_ms`` steps from the start (every step without ``record_ms``),
    the last one chosen by :func:`record_index`. ``state``, ``y_l1`` and ``unit`` take the positions
    (:func:`two_link_positions`) at the last record; ``vsum*`` sums the body velocity (thesis A.5) at
    every record but the last times the record interval.
    """
    tr = _trace(model, row, params, step_ms, event_mode, limits)
    p = runtime.param_vector(model, dict(params))
    n = steps_per_record(record_ms, step_ms)
    last = record_index(len(tr.t_ms), n, record_stop, event_mode)
    if output in ("state", "y_l1", "unit"):
        x, y = two_link_positions(tr.angles[[0, last]], output, p)
        xt, yt = x[1] - x[0], y[1] - y[0]
    else:
        xt, yt = _velocity_sum(model, tr.states[np.arange(0, last + 1, n or 1)[:-1]], p, output,
                               (n or 1) * step_ms * 1e-3)
    t = tr.t_ms[last] if (time_from == "record" and record_ms is not None) else tr.time_ms
    return float(t), float(xt), float(yt)


def _evaluate_model(hyp: Hypothesis, base: str, rows: list[ThesisRow]) -> list[tuple]:
    """(time, xtravel, ytravel) of each of ``rows`` (all of model ``base``) under ``hyp``."""
    v = hyp.values
    opts = hyp.run_options(base)
    run = (hyp.model_name(base), _params_key(opts["params"]), float(opts["step_ms"]), opts["event_mode"])
    lim = _limits_key(opts["limits_deg"])
    if base == "two-link" and v["two_link_output"] != "state":
        return [_two_link_output(run[0], r, *run[1:], v["record_ms"], v["time_from"], v["two_link_output"],
                                 v["record_stop"], lim) for r in rows]
    if v["record_ms"] is None:
        b = _batch(run[0], tuple(rows), *run[1:], lim)
        xs, ys = b[v["point"]]
        return [(b["time_ms"][k], xs[k], ys[k]) for k in range(len(rows))]
    return [_recorded(run[0], r, *run[1:], v["record_ms"], v["point"], v["time_from"], v["record_stop"], lim)
            for r in rows]


def evaluate(hyp: Hypothesis, rows) -> list[dict]:
    """Results of ``hyp`` for ``rows`` (ThesisRow): one dict per row with ``time_ms, xtravel_mm, ytravel_mm``."""
    rows = list(rows)
    out: list[dict | None] = [None] * len(rows)
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(r.model, []).append(i)
    for base, idx in groups.items():
        for i, (t, x, y) in zip(idx, _evaluate_model(hyp, base, [rows[i] for i in idx])):
            out[i] = {"time_ms": float(t), "xtravel_mm": float(x), "ytravel_mm": float(y)}
    return out

"""Running a hypothesis: the numbers the original program would have printed for each row.

A hypothesis's run options (:meth:`~beetleleg_gen.forensics.hypotheses.Hypothesis.run_options`) go to
the runtime (:mod:`beetleleg_gen.forensics.runtime`); its measurement options are applied to the
results here. Without recorded outputs a model's rows run as one batch and the travel is the kernel's
(``point = body``) or that of the coxa, the end of link 2 (``point = hip``), between the start and the
stop. With ``record_ms`` each row runs once with every step recorded and the outputs are read at the
last record (:func:`record_index`). The two-link program's own ways of writing the body's position
(``two_link_output``) are read from the recorded steps too (:func:`two_link_positions`). Every run is
cached: the search asks for the same runs under many hypotheses.
"""

from __future__ import annotations

import functools

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics import runtime
from beetleleg_gen.forensics.hypotheses import Hypothesis, steps_per_record
from beetleleg_gen.thesis_data import ThesisRow

__all__ = ["evaluate", "record_index", "two_link_positions", "row_trace"]


def _params_key(params: dict) -> tuple:
    return tuple(sorted(params.items()))


def _limits_key(limits: dict | None):
    return None if limits is None else tuple(sorted(limits.items()))


def _unkey(key):
    return None if key is None else dict(key)


def _hip(angles: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip (end of link 2) relative to the foot, mm, from theta1, theta2 (thesis A.1: x = l1 c1 - l2 c12)."""
    th1, th2 = angles[..., 0], angles[..., 1]
    return (p[0] * np.cos(th1) - p[1] * np.cos(th1 + th2)) * 10.0, (p[0] * np.sin(th1) - p[1] * np.sin(th1 + th2)) * 10.0


@functools.lru_cache(maxsize=4096)
def _batch(model: str, rows: tuple, params: tuple, step_ms: float, event_mode: str, limits=None) -> dict:
    """Time, body travel and hip travel of ``rows`` run as one batch of ``model``."""
    xs, ys, pd = [r.x_mm for r in rows], [r.y_mm for r in rows], dict(params)
    ends = runtime.run_ends(model, xs, ys, [r.T2 for r in rows], [r.t_f for r in rows], params=pd, step_ms=step_ms,
                            event_mode=event_mode, limits_deg=_unkey(limits))
    q0 = runtime.start_angles(model, xs, ys, pd)
    p = runtime.param_vector(model, pd)
    hx0, hy0 = _hip(q0, p)
    hx1, hy1 = _hip(ends.angles_end, p)
    return {"time_ms": ends.time_ms, "body": (ends.xtravel_mm, ends.ytravel_mm), "hip": (hx1 - hx0, hy1 - hy0)}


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
        x, y = _hip(tr.angles, runtime.param_vector(model, dict(params)))
    else:
        x, y = tr.body_mm[:, 0], tr.body_mm[:, 1]
    t = tr.t_ms[last] if time_from == "record" else tr.time_ms
    return t, x[last] - x[0], y[last] - y[0]


def two_link_positions(th1, th2, output: str, l1_cm: float, l2_cm: float):
    """The body's (x, y) in mm as a two-link program would write them under ``output``.

    ``state``: x = l1 cos th1 - l2 cos(th1 + th2), y = l1 sin th1 - l2 sin(th1 + th2) (ch. 4.2);
    ``y_l1``: l1 for both links in y; ``unit``: 1 cm for both links in x and y (the printed
    ``x_2 = 1.cos th1 - 1.cos(th1 + th2)``).

    Examples
    --------
    >>> x, y = two_link_positions(np.pi / 2, np.pi / 2, "unit", 1.04, 1.19)
    >>> round(float(x), 12), round(float(y), 12)
    (10.0, 10.0)
    """
    if output == "unit":
        l1_cm = l2_cm = 1.0
    ly = l1_cm if output == "y_l1" else l2_cm
    x = (l1_cm * np.cos(th1) - l2_cm * np.cos(th1 + th2)) * 10.0
    y = (l1_cm * np.sin(th1) - ly * np.sin(th1 + th2)) * 10.0
    return x, y


@functools.lru_cache(maxsize=8192)
def _two_link_output(model: str, row: ThesisRow, params: tuple, step_ms: float, event_mode: str,
                     record_ms, time_from: str, output: str, record_stop: str = "before",
                     limits=None) -> tuple[float, float, float]:
    """(time, xtravel, ytravel) of a two-link row under ``two_link_output`` (see :data:`PROPERTIES`).

    Records are every ``record_ms / step_ms`` steps from the start (every step without ``record_ms``),
    the last one chosen by :func:`record_index`. ``state``, ``y_l1`` and ``unit`` take the positions
    (:func:`two_link_positions`) at the last record; ``vsum*`` sums the body velocity at every record
    but the last times the record interval.
    """
    tr = _trace(model, row, params, step_ms, event_mode, limits)
    p = runtime.param_vector(model, dict(params))
    l1, l2 = p[0], p[1]
    th1, th2 = tr.angles[:, 0], tr.angles[:, 1]
    n = steps_per_record(record_ms, step_ms)
    last = record_index(len(tr.t_ms), n, record_stop, event_mode)
    if output in ("state", "y_l1", "unit"):
        x, y = two_link_positions(th1, th2, output, l1, l2)
        xt, yt = x[last] - x[0], y[last] - y[0]
    else:
        ly = l1 if output == "vsum_y_l1" else l2
        w1, w2 = tr.states[:, 2], tr.states[:, 3]
        idx = np.arange(0, last + 1, n or 1)
        a, b, u1, u12 = th1[idx], th1[idx] + th2[idx], w1[idx], w1[idx] + w2[idx]
        vx = -u1 * l1 * np.sin(a) + l2 * u12 * np.sin(b)          # A.5 v1 (l3 = 0), cm/s
        vy = u1 * l1 * np.cos(a) - ly * u12 * np.cos(b)
        dt = (n or 1) * step_ms * 1e-3
        xt, yt = float(np.sum(vx[:-1]) * dt * 10.0), float(np.sum(vy[:-1]) * dt * 10.0)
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

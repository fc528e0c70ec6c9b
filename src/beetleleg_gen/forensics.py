"""Forensic reproduction: which implementation choices produced the thesis's tables?

The text-faithful models do not reproduce Tables 6.1 and 7.1 of Mallysetty
(1992) to their printed digits. This module states *discrete, documented*
alternatives to the text -- of the model (mass values, the printed mass
placement), of the integration (fixed RK4 step h, stop detected on the step
grid, the degree-to-radian factor of the joint limits) and of the measurement
(which point's travel, how often outputs were recorded and whether the
stopping step was written, how the two-link program wrote its positions) --
runs every combination within a budget against the published rows of Tables
6.1, 7.1 and 7.3, and ranks them by how many printed cells they reproduce *to
the printed digit*: a value matches a printed ``52.6`` when it lies in
``[52.55, 52.65)`` (:func:`rounds_to`).

No hypothesis has a continuous parameter: every property takes one of a few
values, each with a one-line rationale a reader can check against the thesis.
Two fits are reported as identification evidence only, and say so
(:func:`output_length_profile`, :func:`theta2_limit_profile`).

Each property is one :class:`Option` list in :data:`PROPERTIES`; a
:class:`Hypothesis` picks one option per property and maps onto the run
options of :func:`beetleleg_gen.batch.run_batch` (model name, ``params``
overrides, ``step_ms``, ``event_mode``, ``limits_deg``) plus measurement
choices applied to the results (``point``: body or hip; ``record_ms``:
outputs written only every k ms, ``record_stop``: whether the stopping step is
written when it falls on a record (:func:`record_index`), and ``time_from``:
time of travel from the step count or from the last record;
``two_link_output``: how the two-link rows' travel was written -- from the
state, with 1 cm for both links (:func:`two_link_positions`), with l1 for
both links in y, or as a sum of the A.5 body velocity over the records -- all
but ``point`` evaluated from :func:`beetleleg_gen.simulate.simulate`
trajectory rows). Nothing here changes a module's state: parameters go
through ``Model.params(overrides)`` (a copy) and stops through
``Model.stop_settings`` (a copy); the text-faithful model stays the default
everywhere else.

``python -m beetleleg_gen.forensics [--out DIR] [--budget N]`` writes
``DIR/forensics.md`` and ``DIR/forensics.json`` (default ``out/forensics``);
``--hypothesis NAME --case MODEL,X_MM,Y_MM,T2[,T_F]`` (repeatable) prints what
that hypothesis gives for any case, as JSON, without the search (``NAME`` as
the report prints it, ``text``, or ``best``).

Examples
--------
>>> rounds_to(52.6049, 52.6, 1), rounds_to(52.65, 52.6, 1), rounds_to(52.55, 52.6, 1)
(True, False, True)
>>> BASELINE.name
'text'
"""

from __future__ import annotations

import functools
import importlib.resources
import itertools
import math
import re
import sys
import time
from dataclasses import dataclass

import numpy as np

from beetleleg_gen.batch import initial_states, run_batch
from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import get_model
from beetleleg_gen.output import OutputFolder, json_text
from beetleleg_gen.thesis_data import ThesisRow, load_rows

__all__ = ["Option", "Hypothesis", "PROPERTIES", "GRID_PROPERTIES", "BASELINE", "rounds_to", "printed_decimals",
           "evaluate", "score", "search", "neighbourhood", "split_half_check", "output_length_profile",
           "theta2_limit_profile", "record_index", "two_link_positions", "predictions", "render_markdown", "main"]

#: tables whose published rows are scored; tables predicted in ``predictions``
SCORED_TABLES = ("6.1", "7.1", "7.3")
PREDICTED_TABLES = ("6.1", "7.1", "7.2", "7.3")
COLUMNS = ("time_ms", "xtravel_mm", "ytravel_mm")
DEFAULT_BUDGET = 8000


@dataclass(frozen=True)
class Option:
    """One value of one property, with the reason it is a candidate.

    ``value`` is what the run uses (a number, a model name, an event mode);
    ``text`` marks the value the thesis's text states (the default models).
    """

    prop: str
    value: object
    label: str
    rationale: str
    text: bool = False


def _opts(prop, *items):
    return tuple(Option(prop, v, lab, why, txt) for v, lab, why, txt in items)


#: every property and its candidate values; the text-faithful value first
PROPERTIES: dict[str, tuple[Option, ...]] = {
    "three_link_model": _opts(
        "three_link_model",
        ("three-link", "text", "ch. 5.1: tibia and femur masses at the centres of their links", True),
        ("three-link-printed", "printed", "the printed coefficients a1..c10 imply the tibia mass at the end of "
         "link 1 in kinetic energy, centre in potential (make audit)", False)),
    "tibia_g": _opts(
        "tibia_g",
        (0.01, "0.01", "ch. 2.1: 'the tibia and femur have masses of 0.01gm each'", True),
        (0.02, "0.02", "ch. 2.1: 'the hind leg has a mass of 0.02gm' -- the whole leg's mass on the tibia", False)),
    "femur_g": _opts(
        "femur_g",
        (0.01, "0.01", "ch. 2.1: 0.01 g each (three-link only; the two-link femur is massless)", True),
        (0.02, "0.02", "ch. 2.1: the whole leg's 0.02 g on the femur (three-link only)", False)),
    "body_g": _opts(
        "body_g",
        (1.1, "1.1", "ch. 2.1: 'the total mass of the beetle is 1.1gm', all at the body", True),
        (1.08, "1.08", "total 1.1 g minus the leg's 0.02 g", False),
        (1.12, "1.12", "body 1.1 g plus the leg's 0.02 g", False)),
    "g_cm_s2": _opts(
        "g_cm_s2",
        (981.0, "981", "standard gravity in cgs, as in the specs", True),
        (980.0, "980", "the textbook rounding 980 cm/s^2", False)),
    "deg_to_rad": _opts(
        "deg_to_rad",
        (math.pi / 180.0, "pi/180", "the joint limits of ch. 6 (0-180 deg, 40-140 deg) converted exactly", True),
        (3.14 / 180.0, "3.14/180", "pi written as 3.14 in the degree-to-radian factor: 140 deg acts as 139.93 deg",
         False),
        (0.01745, "0.01745", "pi/180 = 0.0174533 written to four significant figures: 140 deg acts as 139.97 deg",
         False),
        (0.0175, "0.0175", "pi/180 written to three significant figures: 140 deg -> 2.45 rad, acting as 140.37 deg",
         False)),
    "step_ms": _opts(
        "step_ms",
        (0.1, "0.1", "the project's default fixed RK4 step (ch. 3.2 gives no value)", True),
        (0.05, "0.05", "a finer fixed step", False),
        (0.01, "0.01", "a fine fixed step (close to the located stop)", False),
        (0.2, "0.2", "a coarser fixed step", False),
        (0.5, "0.5", "a coarse fixed step", False),
        (1.0, "1", "1 ms, the coarsest plausible step for ~10-60 ms runs", False)),
    "stop": _opts(
        "stop",
        ("located", "located", "the stop root-found inside the last step (project default)", True),
        ("grid_before", "grid_before", "App. B: constraints checked after each step; last step inside the limits "
         "kept", False),
        ("grid_after", "grid_after", "App. B: constraints checked after each step; the run ends on the first step "
         "past a limit and time of travel = steps x h", False)),
    "point": _opts(
        "point",
        ("body", "body", "ch. 2.3: xtravel/ytravel of the centre of mass", True),
        ("hip", "hip", "travel of the coxa (end of link 2) instead; same as body for the two-link model", False)),
    "record_ms": _opts(
        "record_ms",
        (None, "every_step", "outputs taken from the final state", True),
        (0.5, "0.5", "outputs recorded every 0.5 ms; travel from the last record before the stop, time from the "
         "step count", False),
        (1.0, "1", "outputs recorded every 1 ms (same rule)", False),
        (2.0, "2", "outputs recorded every 2 ms (same rule)", False)),
    "record_stop": _opts(
        "record_stop",
        ("before", "before", "with record_ms: the stopping step is not written; travel from the last record "
         "strictly before it (a loop that writes, steps, then breaks on a violated limit)", True),
        ("at", "at", "with record_ms: the stopping step is written when it falls on a record (a loop that steps, "
         "writes every k ms, then checks the limits)", False)),
    "time_from": _opts(
        "time_from",
        ("steps", "steps", "time of travel = steps x h of the run (the stop rule decides the last step)", True),
        ("record", "record", "time of travel = time of the last recorded output (with record_ms; else as steps)",
         False)),
    "two_link_output": _opts(
        "two_link_output",
        ("state", "state", "ch. 2.3, 4.2: xtravel/ytravel of the body from the integrated angles (two-link rows)", True),
        ("y_l1", "y_l1", "two-link rows: the body's y written with l1 for both links, y = l1 sin th1 - l1 "
         "sin(th1 + th2): ch. 4.2's printed x_2 (thesis line 208) has one length symbol for both links; read "
         "as l1 and carried over to y", False),
        ("vsum", "vsum", "two-link rows: travel = sum of the body's linear velocity (A.5; ch. 6: 'the "
         "program calculates the linear velocity of the center of mass') at each recorded output times the "
         "record interval (Euler, left rule, up to the last record); the three-link rows of Table 7.1 are matched by "
         "recorded positions instead (record_ms), so this reads the two-link run's output differently", False),
        ("vsum_y_l1", "vsum_y_l1", "two-link rows: the velocity sum, with l1 for both links in the "
         "y velocity (the single-length slip of ch. 4.2's printed x_2, thesis line 208)", False),
        ("unit", "unit", "two-link rows: the body's x written with 1 cm for both link lengths, "
         "x = 1.cos th1 - 1.cos(th1 + th2) exactly as ch. 4.2 prints x_2 (thesis line 208; '1.' "
         "reads as the C constant 1.0), and y likewise (printed with l_1, l_2 on line 210); the dynamics "
         "keep 10.4 and 11.9 mm", False)),
}

#: properties that act only when outputs are recorded (``record_ms`` set)
RECORD_ONLY = ("record_stop", "time_from")

#: properties evaluated per row from trajectories (not in the grid)
TRAJECTORY_PROPERTIES = ("record_ms", "record_stop", "time_from", "two_link_output")

#: properties searched exhaustively (``record_ms`` and ``time_from`` need one trajectory per run: they are
#: tried around the grid's best and on its top 10 only)
GRID_PROPERTIES = ("three_link_model", "tibia_g", "femur_g", "body_g", "g_cm_s2", "deg_to_rad", "step_ms", "stop",
                   "point")


@dataclass(frozen=True)
class Hypothesis:
    """One option per property (``choices``: property -> value).

    Examples
    --------
    >>> h = BASELINE.with_(stop="grid_after", femur_g=0.02)
    >>> h.name
    'femur_g=0.02 stop=grid_after'
    >>> h.run_options("two-link")["params"]
    {'m1_g': 0.01, 'm2_g': 1.1, 'g_cm_s2': 981.0}
    """

    choices: tuple[tuple[str, object], ...]

    @property
    def values(self) -> dict:
        return dict(self.choices)

    def option(self, prop: str) -> Option:
        v = self.values[prop]
        return next(o for o in PROPERTIES[prop] if o.value == v)

    @property
    def changed(self) -> list[Option]:
        """The options that differ from the text and act, in :data:`PROPERTIES` order.

        ``record_stop`` and ``time_from`` act only with ``record_ms``; without it they are left out
        (so that a name says what a hypothesis does).
        """
        idle = RECORD_ONLY if self.values["record_ms"] is None else ()
        return [self.option(p) for p in PROPERTIES if not self.option(p).text and p not in idle]

    def problem(self) -> str | None:
        """Why no program could be this hypothesis (outputs every ``record_ms`` must be whole steps), or None."""
        v = self.values
        if v["record_ms"] is not None:
            k = v["record_ms"] / v["step_ms"]
            if abs(k - round(k)) > 1e-9:
                return f"record_ms = {v['record_ms']:g} is not a whole number of steps of {v['step_ms']:g} ms"
        return None

    @property
    def name(self) -> str:
        ch = self.changed
        return " ".join(f"{o.prop}={o.label}" for o in ch) if ch else "text"

    @property
    def rationale(self) -> str:
        ch = self.changed
        return "; ".join(f"{o.prop}={o.label}: {o.rationale}" for o in ch) if ch else "the text-faithful models"

    def with_(self, **changes) -> "Hypothesis":
        v = self.values
        for k, x in changes.items():
            if k not in PROPERTIES:
                raise InputError(f"unknown property {k!r}; allowed: {', '.join(PROPERTIES)}")
            if not any(o.value == x for o in PROPERTIES[k]):
                raise InputError(f"{k} = {x!r} is not a listed option")
            v[k] = x
        return Hypothesis(tuple((p, v[p]) for p in PROPERTIES))

    @staticmethod
    def parse(text: str) -> "Hypothesis":
        """The hypothesis named ``text`` as the report prints it (``"text"`` or ``prop=label`` pairs).

        Examples
        --------
        >>> Hypothesis.parse("femur_g=0.02 stop=grid_after") == BASELINE.with_(femur_g=0.02, stop="grid_after")
        True
        >>> Hypothesis.parse("text") == BASELINE
        True
        """
        words = text.split()
        if words == ["text"]:
            return BASELINE
        if not words:
            raise InputError("hypothesis '' is empty; give 'text' or prop=label pairs as the report names them")
        changes = {}
        for w in words:
            prop, sep, label = w.partition("=")
            if not sep or prop not in PROPERTIES:
                raise InputError(f"hypothesis term {w!r} must be prop=label with prop one of: {', '.join(PROPERTIES)}")
            if prop in changes:
                raise InputError(f"hypothesis names {prop} twice; give each property once")
            opt = next((o for o in PROPERTIES[prop] if o.label == label), None)
            if opt is None:
                raise InputError(f"{prop}={label!r} is not an option; allowed: "
                                 + ", ".join(o.label for o in PROPERTIES[prop]))
            changes[prop] = opt.value
        hyp = BASELINE.with_(**changes)
        idle = [p for p in RECORD_ONLY if p in changes and not hyp.option(p).text and hyp.values["record_ms"] is None]
        if idle:
            raise InputError(f"{idle[0]} acts only when outputs are recorded: give record_ms too")
        if hyp.problem():
            raise InputError(hyp.problem())
        return hyp

    def model_name(self, base: str) -> str:
        return self.values["three_link_model"] if base == "three-link" else base

    def run_options(self, base: str) -> dict:
        """``run_batch``/``simulate`` keyword options for a row of model ``base``."""
        v = self.values
        if base == "two-link":
            params = {"m1_g": v["tibia_g"], "m2_g": v["body_g"], "g_cm_s2": v["g_cm_s2"]}
        else:
            params = {"m1_g": v["tibia_g"], "m2_g": v["femur_g"], "m3_g": v["body_g"], "g_cm_s2": v["g_cm_s2"]}
        return {"params": params, "step_ms": v["step_ms"], "event_mode": v["stop"],
                "limits_deg": limits_as_converted(get_model(self.model_name(base)), v["deg_to_rad"])}


def limits_as_converted(model, factor: float) -> dict | None:
    """The joint limits a program enforces when it converts the spec's degrees with ``factor`` rad/deg.

    Returned as true degrees for :meth:`~beetleleg_gen.kernels.Model.stop_settings` (``None`` for the
    exact factor).

    Examples
    --------
    >>> lim = limits_as_converted(get_model("two-link"), 0.0175)
    >>> [round(v, 3) for v in lim["theta2"]]
    [40.107, 140.375]
    """
    if factor == math.pi / 180.0:
        return None
    ifc = model.interface
    stops = model.module.DEFAULT_SETTINGS
    out = {}
    for name in ifc.coordinates:
        pair = []
        for v in (ifc.limit(stops, name, "low"), ifc.limit(stops, name, "high")):
            deg = round(math.degrees(v), 9) if math.isfinite(v) else v
            pair.append(math.degrees(deg * factor) if math.isfinite(deg) else deg)
        out[name] = tuple(pair)
    return out


BASELINE = Hypothesis(tuple((p, PROPERTIES[p][0].value) for p in PROPERTIES))


# -- the matching rule ------------------------------------------------------------------
def rounds_to(value: float, printed: float, decimals: int) -> bool:
    """True when ``value`` rounds to ``printed`` shown with ``decimals`` decimals: ``[p - u/2, p + u/2)``.

    The value is first rounded to 9 decimals so that grid times such as
    ``52.65000000000001`` count as 52.65.
    """
    if value is None or not math.isfinite(value):
        return False
    half = 0.5 * 10.0 ** (-decimals)
    v = round(float(value), 9)
    return round(printed - half, 9) <= v < round(printed + half, 9)


@functools.lru_cache(maxsize=None)
def printed_decimals() -> dict:
    """Decimals printed in every published cell, from the data file's text (``9.0`` has 1, ``18`` has 0).

    Returns
    -------
    dict
        ``(table, set, T2, t_f) -> {column: decimals}``.
    """
    text = importlib.resources.files("beetleleg_gen").joinpath("data", "thesis_tables.toml").read_text("utf-8")
    out = {}
    for block in re.split(r"^\[\[row\]\]\s*$", text, flags=re.M)[1:]:
        def field(k):
            m = re.search(rf"^\s*{k}\s*=\s*([^\s#]+)", block, re.M)
            return m.group(1) if m else None
        tf = field("t_f")
        key = (field("table").strip('"'), int(field("set")), float(field("T2")), None if tf is None else float(tf))
        out[key] = {c: (len(s.split(".")[1]) if "." in s else 0) for c in COLUMNS if (s := field(c)) is not None}
    return out


def row_key(r: ThesisRow):
    return (r.table, r.set, float(r.T2), r.t_f)


# -- running a hypothesis --------------------------------------------------------------
def _hip(angles: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip (end of link 2) relative to the foot, mm, from theta1, theta2 (thesis A.1: x = l1 c1 - l2 c12)."""
    th1, th2 = angles[..., 0], angles[..., 1]
    return (p[0] * np.cos(th1) - p[1] * np.cos(th1 + th2)) * 10.0, (p[0] * np.sin(th1) - p[1] * np.sin(th1 + th2)) * 10.0


def _limits_key(limits: dict | None):
    return None if limits is None else tuple(sorted(limits.items()))


@functools.lru_cache(maxsize=4096)
def _batch(model: str, rows: tuple, params: tuple, step_ms: float, event_mode: str, limits=None) -> dict:
    m = get_model(model)
    xs = [r.x_mm for r in rows]
    ys = [r.y_mm for r in rows]
    tf = [r.t_f for r in rows] if m.friction_joint >= 0 else None
    pd = dict(params)
    res = run_batch(m, xs, ys, [r.T2 for r in rows], tf, step_ms=step_ms, params=pd, event_mode=event_mode,
                    limits_deg=None if limits is None else dict(limits))
    y0, _ = initial_states(m, xs, ys, pd)
    p = m.params(pd)
    hx0, hy0 = _hip(y0[:, :m.n], p)
    hx1, hy1 = _hip(res.y_end[:, :m.n], p)
    return {"time_ms": res.time_ms.copy(), "body": (res.xtravel_mm.copy(), res.ytravel_mm.copy()),
            "hip": (hx1 - hx0, hy1 - hy0), "reason": res.stop_reasons}


@functools.lru_cache(maxsize=4096)
def _trajectory(model: str, row: ThesisRow, params: tuple, step_ms: float, event_mode: str, limits=None):
    """(time_ms, trajectory rows, column names) of one run: row 0 the start, every step, the last row the stop."""
    from beetleleg_gen.simulate import simulate

    m = get_model(model)
    r = simulate(m, row.x_mm, row.y_mm, row.T2, row.t_f if m.friction_joint >= 0 else None, trajectory=True,
                 step_ms=step_ms, params=dict(params), event_mode=event_mode,
                 limits_deg=None if limits is None else dict(limits))
    traj = r.trajectory
    traj.setflags(write=False)
    return r.time_ms, traj, m.module.TRAJ_COLUMNS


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


def _every(record_ms, step_ms: float) -> int | None:
    """Steps between records; ``record_ms`` must be a whole number of steps."""
    if record_ms is None:
        return None
    k = record_ms / step_ms
    if k < 1 - 1e-9 or abs(k - round(k)) > 1e-9:
        raise InputError(f"record_ms = {record_ms:g} is not a whole number of steps of {step_ms:g} ms")
    return int(round(k))


def _recorded(model: str, row: ThesisRow, opts: dict, record_ms: float, point: str, time_from: str = "steps",
              record_stop: str = "before"):
    t_ms, traj, cols = _trajectory(model, row, tuple(sorted(opts["params"].items())), float(opts["step_ms"]),
                                   opts["event_mode"], _limits_key(opts.get("limits_deg")))
    m = get_model(model)
    last = record_index(len(traj), _every(record_ms, opts["step_ms"]), record_stop, opts["event_mode"])
    if point == "hip":
        p = m.params(opts["params"])
        ang = traj[:, [cols.index("theta1"), cols.index("theta2")]]
        x, y = _hip(ang, p)
    else:
        x, y = traj[:, cols.index("body_x_cm")] * 10.0, traj[:, cols.index("body_y_cm")] * 10.0
    t = traj[last, cols.index("t_s")] * 1e3 if time_from == "record" else t_ms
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
    t_ms, traj, cols = _trajectory(model, row, params, step_ms, event_mode, limits)
    p = get_model(model).params(dict(params))
    l1, l2 = p[0], p[1]
    th1, th2 = traj[:, cols.index("theta1")], traj[:, cols.index("theta2")]
    n = _every(record_ms, step_ms)
    last = record_index(len(traj), n, record_stop, event_mode)
    if output in ("state", "y_l1", "unit"):
        x, y = two_link_positions(th1, th2, output, l1, l2)
        xt, yt = x[last] - x[0], y[last] - y[0]
    else:
        ly = l1 if output == "vsum_y_l1" else l2
        w1, w2 = traj[:, cols.index("dtheta1")], traj[:, cols.index("dtheta2")]
        idx = np.arange(0, last + 1, n or 1)
        a, b, u1, u12 = th1[idx], th1[idx] + th2[idx], w1[idx], w1[idx] + w2[idx]
        vx = -u1 * l1 * np.sin(a) + l2 * u12 * np.sin(b)          # A.5 v1 (l3 = 0), cm/s
        vy = u1 * l1 * np.cos(a) - ly * u12 * np.cos(b)
        dt = (n or 1) * step_ms * 1e-3
        xt, yt = float(np.sum(vx[:-1]) * dt * 10.0), float(np.sum(vy[:-1]) * dt * 10.0)
    t = traj[last, cols.index("t_s")] * 1e3 if (time_from == "record" and record_ms is not None) else t_ms
    return float(t), float(xt), float(yt)


@functools.lru_cache(maxsize=8192)
def _recorded_cached(model, row, params, step_ms, event_mode, record_ms, point, time_from, record_stop="before",
                     limits=None):
    return _recorded(model, row, {"params": dict(params), "step_ms": step_ms, "event_mode": event_mode,
                                  "limits_deg": None if limits is None else dict(limits)},
                     record_ms, point, time_from, record_stop)


def evaluate(hyp: Hypothesis, rows) -> list[dict]:
    """Results of ``hyp`` for ``rows`` (ThesisRow): one dict per row with ``time_ms, xtravel_mm, ytravel_mm``."""
    rows = list(rows)
    out: list[dict | None] = [None] * len(rows)
    v = hyp.values
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(r.model, []).append(i)
    for base, idx in groups.items():
        opts = hyp.run_options(base)
        model = hyp.model_name(base)
        lim = _limits_key(opts["limits_deg"])
        if base == "two-link" and v["two_link_output"] != "state":
            key = tuple(sorted(opts["params"].items()))
            for i in idx:
                t, x, y = _two_link_output(model, rows[i], key, float(opts["step_ms"]), opts["event_mode"],
                                           v["record_ms"], v["time_from"], v["two_link_output"], v["record_stop"], lim)
                out[i] = {"time_ms": t, "xtravel_mm": x, "ytravel_mm": y}
        elif v["record_ms"] is None:
            b = _batch(model, tuple(rows[i] for i in idx), tuple(sorted(opts["params"].items())),
                       float(opts["step_ms"]), opts["event_mode"], lim)
            xs, ys = b[v["point"]]
            for k, i in enumerate(idx):
                out[i] = {"time_ms": float(b["time_ms"][k]), "xtravel_mm": float(xs[k]), "ytravel_mm": float(ys[k])}
        else:
            for i in idx:
                t, x, y = _recorded_cached(model, rows[i], tuple(sorted(opts["params"].items())),
                                           float(opts["step_ms"]), opts["event_mode"], v["record_ms"], v["point"],
                                           v["time_from"], v["record_stop"], lim)
                out[i] = {"time_ms": float(t), "xtravel_mm": float(x), "ytravel_mm": float(y)}
    return out


@functools.lru_cache(maxsize=None)
def published_rows() -> tuple[ThesisRow, ...]:
    """The rows the search scores: the tables' rows public when it was built (not the held-out ones)."""
    return tuple(r for t in SCORED_TABLES for r in load_rows(t) if not r.held_out)


def held_out_rows() -> list[ThesisRow]:
    """The held-out validation rows (Tables 7.2 and 7.3, printed since 2026-12-15), in table order."""
    return [r for t in PREDICTED_TABLES for r in load_rows(t) if r.held_out]


def score(hyp: Hypothesis, rows=None) -> dict:
    """Agreement of ``hyp`` with the published cells, per table and column.

    Returns
    -------
    dict
        ``name, matches`` (total), ``cells``, ``tables``: ``{table: {column: {matches, n, median_abs,
        worst_abs, median_rel_pct}}}``, ``median_rel_x_pct`` (all xtravel cells).
    """
    rows = published_rows() if rows is None else tuple(rows)
    res = evaluate(hyp, rows)
    dec = printed_decimals()
    tables: dict = {}
    total = cells = 0
    rel_x = []
    for r, got in zip(rows, res):
        for c in COLUMNS:
            pv = getattr(r, c)
            if pv is None:
                continue
            ok = rounds_to(got[c], pv, dec[row_key(r)][c])
            d = tables.setdefault(r.table, {}).setdefault(c, {"m": 0, "err": [], "rel": []})
            d["m"] += ok
            e = got[c] - pv
            d["err"].append(abs(e) if math.isfinite(e) else math.inf)
            if pv != 0:
                d["rel"].append(abs(e / pv) * 100 if math.isfinite(e) else math.inf)
            if c == "xtravel_mm":
                rel_x.append(d["rel"][-1])
            total += ok
            cells += 1
    summary = {t: {c: {"matches": d["m"], "n": len(d["err"]), "median_abs": float(np.median(d["err"])),
                       "worst_abs": float(np.max(d["err"])),
                       "median_rel_pct": float(np.median(d["rel"])) if d["rel"] else math.nan}
                   for c, d in cols.items()} for t, cols in tables.items()}
    return {"name": hyp.name, "matches": total, "cells": cells, "tables": summary,
            "median_rel_x_pct": float(np.median(rel_x)) if rel_x else math.nan}


def _rank_key(s: dict):
    """Most matched cells first; ties: fewer changes from the text, smaller xtravel error, name."""
    changed = 0 if s["name"] == "text" else len(s["name"].split(" "))
    return (-s["matches"], changed, round(s["median_rel_x_pct"], 9), s["name"])


def grid(budget: int) -> tuple[list[Hypothesis], int]:
    """The hypotheses searched: the full product of :data:`GRID_PROPERTIES` when it fits ``budget``,
    else all with at most k properties changed from the text, k as large as fits. Returns (list, k or -1)."""
    if budget < 1:
        raise InputError(f"budget = {budget} must be >= 1")
    axes = [PROPERTIES[p] for p in GRID_PROPERTIES]
    everything = [BASELINE.with_(**{o.prop: o.value for o in combo}) for combo in itertools.product(*axes)]
    if len(everything) <= budget:
        return everything, -1
    by_k: dict[int, list[Hypothesis]] = {}
    for h in everything:
        by_k.setdefault(len(h.changed), []).append(h)
    chosen: list[Hypothesis] = []
    k = 0
    while k in by_k and len(chosen) + len(by_k[k]) <= budget:
        chosen += by_k[k]
        k += 1
    return chosen, k - 1


def search(budget: int = DEFAULT_BUDGET) -> dict:
    """Score every hypothesis of :func:`grid`; ranked best first."""
    hyps, k = grid(budget)
    scores = sorted((score(h) | {"hypothesis": h} for h in hyps), key=_rank_key)
    return {"ranked": scores, "searched": len(hyps), "max_changed": k}


def neighbourhood(best: Hypothesis, rows=None) -> dict:
    """For each property, ``best`` with each of its options: how sharply the data pick the value."""
    out = {}
    for prop, options in PROPERTIES.items():
        out[prop] = [score(h, rows) | {"value": o.label, "chosen": o.value == best.values[prop]}
                     for o in options for h in [best.with_(**{prop: o.value})] if h.problem() is None]
    return out


def split_halves(rows=None) -> tuple[tuple[ThesisRow, ...], tuple[ThesisRow, ...]]:
    """The published rows in two halves: alternate rows of each table (deterministic)."""
    rows = published_rows() if rows is None else tuple(rows)
    a, b, seen = [], [], {}
    for r in rows:
        k = seen.get(r.table, 0)
        (a if k % 2 == 0 else b).append(r)
        seen[r.table] = k + 1
    return tuple(a), tuple(b)


def split_half_check(best: Hypothesis) -> list[dict]:
    """Each property of ``best`` chosen again on each half of the rows alone (:func:`split_halves`).

    For every property, the options are scored with all other properties as in ``best`` on the
    first and on the second half; an identified property is picked by both halves, each without
    seeing the other's rows. Returns one dict per property: ``prop, chosen, half_a, half_b`` (labels)
    and the matched cells of the chosen and runner-up options on each half.
    """
    halves = split_halves()
    out = []
    for prop in PROPERTIES:
        entry = {"prop": prop, "chosen": best.option(prop).label}
        for name, rows in zip(("half_a", "half_b"), halves):
            scored = neighbourhood(best, rows)[prop]
            top = min(scored, key=_rank_key)
            chosen = next(e for e in scored if e["chosen"])
            others = [e for e in scored if e is not chosen]
            entry[name] = top["value"]
            entry[name + "_matches"] = chosen["matches"]
            entry[name + "_runner_up"] = max((e["matches"] for e in others), default=None)
            entry[name + "_cells"] = chosen["cells"]
        out.append(entry)
    return out


def _two_link_rows() -> list[ThesisRow]:
    return [r for r in published_rows() if r.model == "two-link"]


def output_length_profile(hyp: Hypothesis, lengths_mm=None) -> dict:
    """How sharply Table 6.1 picks the link length the two-link program wrote its positions with.

    Every published Table 6.1 row is run under ``hyp`` (its stop, step, limits and record rule); the
    body's travel is then written as ``x = L (cos th1 - cos(th1 + th2))``, ``y = L (sin th1 - sin(th1 + th2))``
    for each trial ``L`` (both links the same length, mm). Reported: matched cells per ``L``, and ``L``
    fitted by least squares to the printed xtravel and ytravel -- separately and together -- with its
    standard error (from the residuals). The fit is evidence only; the hypothesis itself is the
    discrete ``two_link_output = unit`` (L = 10 mm, the printed ``1.``).

    Returns
    -------
    dict
        ``profile``: list of ``{L_mm, x_matches, y_matches, n_x, n_y, x_median_rel_pct}``; ``fit``:
        ``{x, y, both}`` each ``{L_mm, se_mm, n}``.
    """
    if lengths_mm is None:
        lengths_mm = [round(9.0 + 0.1 * k, 1) for k in range(21)]
    rows = _two_link_rows()
    opts = hyp.run_options("two-link")
    key = tuple(sorted(opts["params"].items()))
    lim = _limits_key(opts["limits_deg"])
    n = _every(hyp.values["record_ms"], float(opts["step_ms"]))
    dec = printed_decimals()
    ax, ay, px, py, dx, dy = [], [], [], [], [], []
    for r in rows:
        _, traj, cols = _trajectory("two-link", r, key, float(opts["step_ms"]), opts["event_mode"], lim)
        last = record_index(len(traj), n, hyp.values["record_stop"], opts["event_mode"])
        th1, th2 = traj[:, cols.index("theta1")], traj[:, cols.index("theta2")]
        a = lambda f, i: f(th1[i]) - f(th1[i] + th2[i])  # noqa: E731
        ax.append(a(np.cos, last) - a(np.cos, 0))
        px.append(r.xtravel_mm)
        dx.append(dec[row_key(r)]["xtravel_mm"])
        if r.ytravel_mm is not None:
            ay.append(a(np.sin, last) - a(np.sin, 0))
            py.append(r.ytravel_mm)
            dy.append(dec[row_key(r)]["ytravel_mm"])
    ax, ay, px, py = map(np.asarray, (ax, ay, px, py))
    profile = []
    for L in lengths_mm:
        xs, ys = L * ax, L * ay
        profile.append({"L_mm": float(L), "x_matches": int(sum(rounds_to(v, q, d) for v, q, d in zip(xs, px, dx))),
                        "y_matches": int(sum(rounds_to(v, q, d) for v, q, d in zip(ys, py, dy))),
                        "n_x": len(px), "n_y": len(py),
                        "x_median_rel_pct": float(np.median(np.abs(xs - px) / np.abs(px)) * 100)})

    def fit(a, b):
        L = float(a @ b / (a @ a))
        res = b - L * a
        se = float(np.sqrt(res @ res / (len(b) - 1) / (a @ a)))
        return {"L_mm": L, "se_mm": se, "n": len(b)}
    return {"profile": profile, "fit": {"x": fit(ax, px), "y": fit(ay, py),
                                        "both": fit(np.concatenate([ax, ay]), np.concatenate([px, py]))}}


def theta2_limit_profile(hyp: Hypothesis, limits_deg=None) -> dict:
    """How sharply Table 6.1's times pick the knee limit the two-link program stopped at.

    Every published Table 6.1 row is run under ``hyp`` with the upper theta2 limit set to each trial
    value (degrees, as the angle acts); reported: time cells matched per value, the interval of values
    that match the most, and where each ``deg_to_rad`` option puts 140 deg. The interval is fitted to
    the data (evidence only); the hypothesis is the discrete ``deg_to_rad`` option.
    """
    if limits_deg is None:
        limits_deg = [round(139.8 + 0.01 * k, 2) for k in range(81)]
    if hyp.values["record_ms"] is not None and hyp.values["time_from"] != "steps":
        raise InputError("theta2_limit_profile times runs by their step count: it needs time_from=steps")
    rows = _two_link_rows()
    opts = hyp.run_options("two-link")
    m = get_model("two-link")
    base = dict(opts["limits_deg"] or {})
    dec = printed_decimals()

    def matches(hi):
        lim = dict(base) | {"theta2": (base.get("theta2", (None, None))[0], hi)}
        res = run_batch(m, [r.x_mm for r in rows], [r.y_mm for r in rows], [r.T2 for r in rows],
                        step_ms=opts["step_ms"], params=opts["params"], event_mode=opts["event_mode"],
                        limits_deg=lim)
        return int(sum(rounds_to(float(t), r.time_ms, dec[row_key(r)]["time_ms"]) for t, r in zip(res.time_ms, rows)))
    profile = [{"theta2_max_deg": float(v), "time_matches": matches(v)} for v in limits_deg]
    best = max(p["time_matches"] for p in profile)
    top = [p["theta2_max_deg"] for p in profile if p["time_matches"] == best]
    at = [i for i, p in enumerate(profile) if p["time_matches"] == best]
    options = []
    for o in PROPERTIES["deg_to_rad"]:
        acting = math.degrees(140.0 * o.value)
        options.append({"deg_to_rad": o.label, "theta2_max_acting_deg": acting, "time_matches": matches(acting)})
    return {"profile": profile, "n": len(rows), "best_matches": best, "best_interval_deg": [min(top), max(top)],
            "contiguous": at == list(range(at[0], at[-1] + 1)), "options": options}


def prediction_spread(ranked: list[dict], top: int = 10) -> dict:
    """How much the held-out rows' predictions move across the best-ranked hypotheses.

    Takes the ``top`` best-ranked hypotheses that differ in something a three-link run sees
    (``two_link_output`` acts on Table 6.1 only) and runs every held-out row under each.

    Returns
    -------
    dict
        ``hypotheses`` (their names, best first) and ``rows``: one dict per held-out row with
        ``table, set, x_mm, y_mm, T2, t_f`` and ``{column}_min``, ``{column}_max`` for each column.
    """
    chosen, keys = [], set()
    for s in ranked:
        h = s["hypothesis"]
        key = h.with_(two_link_output=BASELINE.values["two_link_output"])
        if key not in keys:
            keys.add(key)
            chosen.append(h)
        if len(chosen) == top:
            break
    rows = held_out_rows()
    runs = [evaluate(h, rows) for h in chosen]
    out = []
    for i, r in enumerate(rows):
        d = {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f}
        for c in COLUMNS:
            vals = [run[i][c] for run in runs]
            d[c + "_min"], d[c + "_max"] = _round(float(min(vals))), _round(float(max(vals)))
        out.append(d)
    return {"hypotheses": [h.name for h in chosen], "rows": out}


def predictions(hyp: Hypothesis) -> list[dict]:
    """``hyp`` run on every row of Tables 6.1, 7.1, 7.2, 7.3.

    ``withheld`` is True for the held-out rows: their results were withheld from the thesis text
    when the search chose ``hyp`` (see :func:`validation`).
    """
    rows = [r for t in PREDICTED_TABLES for r in load_rows(t)]
    res = evaluate(hyp, rows)
    return [{"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f,
             "withheld": r.held_out, **{c: _round(g[c]) for c in COLUMNS}} for r, g in zip(rows, res)]


def validation(hyp: Hypothesis) -> dict:
    """The blind predictions of ``hyp`` against the held-out rows, now printed, cell by cell.

    The search never scores these rows (:func:`published_rows` leaves them out), so this is a
    held-out test of the chosen hypothesis; the text-faithful models are scored beside it.

    Returns
    -------
    dict
        ``tables``: ``{table: {column: {matches, n, median_abs, worst_abs}}}`` for ``hyp`` and
        ``text`` the same for the text-faithful models; ``matches``/``cells`` totals of each; ``rows``:
        one dict per held-out row with the prediction, the printed value and ``{column}_match``.
    """
    rows = held_out_rows()
    dec = printed_decimals()
    out: dict = {"hypothesis": hyp.name, "rows": []}
    for tag, h in (("best", hyp), ("text", BASELINE)):
        res = evaluate(h, rows)
        tables: dict = {}
        total = cells = 0
        for r, g in zip(rows, res):
            d = {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f}
            for c in COLUMNS:
                pv = getattr(r, c)
                ok = pv is not None and rounds_to(g[c], pv, dec[row_key(r)][c])
                d.update({c: _round(g[c]), "thesis_" + c: pv, c + "_match": ok,
                          "printed_" + c: None if pv is None else f"{pv:.{dec[row_key(r)][c]}f}"})
                if pv is None:
                    continue
                e = tables.setdefault(r.table, {}).setdefault(c, {"matches": 0, "err": []})
                e["matches"] += ok
                e["err"].append(abs(g[c] - pv) if math.isfinite(g[c]) else math.inf)
                total += ok
                cells += 1
            if tag == "best":
                out["rows"].append(d)
        out[tag] = {"matches": total, "cells": cells,
                    "tables": {t: {c: {"matches": e["matches"], "n": len(e["err"]),
                                       "median_abs": float(np.median(e["err"])), "worst_abs": float(np.max(e["err"]))}
                                   for c, e in cols.items()} for t, cols in tables.items()}}
    return out


# -- report -----------------------------------------------------------------------------
def _round(x, nd=6):
    if isinstance(x, float):
        return None if not math.isfinite(x) else round(x, nd) + 0.0
    if isinstance(x, dict):
        return {k: _round(v, nd) for k, v in x.items()}
    if isinstance(x, list):
        return [_round(v, nd) for v in x]
    return x


def _cell(s: dict, table: str, col: str) -> str:
    d = s["tables"].get(table, {}).get(col)
    return "-" if d is None else f"{d['matches']}/{d['n']}"


def _ranking_table(ranked: list[dict], top: int) -> list[str]:
    head = ("| rank | hypothesis | matched | 6.1 time | 6.1 x | 6.1 y | 7.1 time | 7.1 x | 7.1 y | 7.3 (t/x/y) | "
            "6.1 x med % / worst mm | 7.1 x med % / worst mm | 6.1 time worst ms |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for i, s in enumerate(ranked[:top], 1):
        t = s["tables"]
        x61, x71 = t["6.1"]["xtravel_mm"], t["7.1"]["xtravel_mm"]
        w61 = x61["worst_abs"]
        lines.append(
            f"| {i} | `{s['name']}` | {s['matches']}/{s['cells']} | {_cell(s, '6.1', 'time_ms')} | "
            f"{_cell(s, '6.1', 'xtravel_mm')} | {_cell(s, '6.1', 'ytravel_mm')} | {_cell(s, '7.1', 'time_ms')} | "
            f"{_cell(s, '7.1', 'xtravel_mm')} | {_cell(s, '7.1', 'ytravel_mm')} | "
            f"{'/'.join(_cell(s, '7.3', c).split('/')[0] for c in COLUMNS)} of {_cell(s, '7.3', 'time_ms').split('/')[-1]} | "
            f"{x61['median_rel_pct']:.2f} / {w61:.2f} mm | "
            f"{x71['median_rel_pct']:.2f} / {x71['worst_abs']:.3f} mm | {t['6.1']['time_ms']['worst_abs']:.3f} |")
    return lines


def render_markdown(result: dict) -> str:
    """``forensics.md`` from the result of :func:`run` (a reader of the thesis can follow it)."""
    best = result["best"]
    ranked = result["ranked"]
    L = ["# Forensics: which program produced the thesis's tables?", "",
         "Mallysetty (1992), Tables 6.1 (two-link), 7.1 and 7.3 (three-link): every published cell against "
         "discrete, documented alternatives to the text (`beetleleg_gen/forensics.py`, `PROPERTIES`). A model "
         "value *matches* a printed cell when it rounds to the printed digits (52.6 matches [52.55, 52.65); "
         "'9.0' has one decimal, '18' none). No hypothesis has a continuous parameter; the two fits under "
         "Identification are evidence only.", "",
         f"Searched: {result['searched']} hypotheses (the full product of {', '.join(GRID_PROPERTIES)}"
         + ("" if result["max_changed"] < 0 else f", at most {result['max_changed']} properties changed from the "
            "text, to fit the budget") + f") x {result['rows']} published rows. The measurement options "
         "(`record_ms`: outputs written every k ms; `record_stop`: whether the stopping step is written when it "
         "falls on a record; `time_from`; `two_link_output`: how the two-link program wrote the body's position, "
         "Table 6.1 only) need one trajectory per run: they are evaluated from `simulate(..., trajectory=True)` "
         "rows, around the grid's best hypothesis (one property at a time, repeated until none helps), and "
         "`record_ms` x `record_stop` x `two_link_output` in every combination on the grid's top 10. The runs "
         "of the grid use the batch kernel; hip travel is computed from the start and end angles.", "",
         "## Ranking (top 10)", "",
         "Counts are matched cells / published cells; x columns: median relative error and worst absolute "
         "error of xtravel.", ""]
    L += _ranking_table(ranked, 10)
    L += ["", f"Ranked: the {result['searched']} grid hypotheses plus the top 10 of them with every combination "
          f"of `record_ms`, `record_stop` and `two_link_output` ({result['searched_extra']} more). "
          f"The text-faithful models (`text`) rank {result['text_rank']} of {len(ranked)} "
          f"({result['text_score']['matches']}/{result['text_score']['cells']} cells).", "",
          "### Best per table", "", "Each table on its own (ties broken as in the overall ranking; for Table 6.1 only the properties a "
          "two-link run sees are named):", "",
          "| table | rank | hypothesis | matched | time | xtravel | ytravel |", "|---|---|---|---|---|---|---|"]
    for t, entries in result["best_per_table"].items():
        for i, e in enumerate(entries, 1):
            L.append(f"| {t} | {i} | `{e['name']}` | {e['matches']}/{e['cells']} | "
                     + " | ".join(e["columns"].get(c, "-") for c in COLUMNS) + " |")
    L += ["", "## Best hypothesis", "", f"`{best['name']}`", ""]
    for o in result["best_options"]:
        L.append(f"* **{o['prop']} = {o['label']}** — {o['rationale']}")
    L += ["", "## Identification: each property of the best hypothesis against its alternatives", "",
          "Each row is the best hypothesis with one property changed (all else kept).", ""]
    for prop, entries in result["neighbourhood"].items():
        L += [f"### {prop}", "", "| value | matched | 6.1 time | 6.1 x | 6.1 y | 7.1 time | 7.1 x | 7.1 y | "
              "x median rel. err. (all) |", "|---|---|---|---|---|---|---|---|---|"]
        for e in entries:
            mark = " (chosen)" if e["chosen"] else ""
            L.append(f"| {e['value']}{mark} | {e['matches']}/{e['cells']} | {_cell(e, '6.1', 'time_ms')} | "
                     f"{_cell(e, '6.1', 'xtravel_mm')} | {_cell(e, '6.1', 'ytravel_mm')} | "
                     f"{_cell(e, '7.1', 'time_ms')} | {_cell(e, '7.1', 'xtravel_mm')} | "
                     f"{_cell(e, '7.1', 'ytravel_mm')} | {e['median_rel_x_pct']:.2f} % |")
        L.append("")
    L += ["### Split-half check", "",
          "Each property chosen again on half of the published rows alone (alternate rows of each table; all "
          "other properties as in the best hypothesis): an identified property is picked by both halves, each "
          "without the other's rows. Cells: matched with the chosen option / best alternative / published.", "",
          "| property | chosen (all rows) | half A picks | half A cells | half B picks | half B cells |",
          "|---|---|---|---|---|---|"]
    for e in result["split_half"]:
        L.append(f"| {e['prop']} | {e['chosen']} | {e['half_a']} | {e['half_a_matches']} / "
                 f"{e['half_a_runner_up']} / {e['half_a_cells']} | {e['half_b']} | {e['half_b_matches']} / "
                 f"{e['half_b_runner_up']} / {e['half_b_cells']} |")
    L.append("")
    L += _fit_sections(result)
    L += ["## The issue's bar", ""]
    for k, v in result["bar"].items():
        L.append(f"* {k}: {v}")
    L += ["", "## Row by row (best hypothesis, published rows)", "",
          "| table | set | x, y | T2 | time (thesis → best) | xtravel | ytravel |", "|---|---|---|---|---|---|---|"]
    for p in result["rows_detail"]:
        def c(col):
            ok = "" if p[col + "_match"] else " ✗"
            th = "-" if p["thesis_" + col] is None else f"{p['thesis_' + col]:g}"
            return f"{th} → {p[col]:.3f}{ok}" if p[col] is not None else f"{th} → -"
        L.append(f"| {p['table']} | {p['set']} | ({p['x_mm']:g}, {p['y_mm']:g}) | {p['T2']:g} | {c('time_ms')} | "
                 f"{c('xtravel_mm')} | {c('ytravel_mm')} |")
    spread = result["prediction_spread"]
    val = result["validation"]
    L += ["", "## Validation: the blind predictions against the held-out rows", "",
          "The results of Table 7.2 (sets 10-17) and of Table 7.3 for t_f = 20-100 were withheld from the thesis "
          "text until 2026-12-15; the search above never scores them. Each cell: the printed value, then the best "
          "hypothesis's prediction (✗: it does not round to the printed digits) and in brackets the range over the "
          f"{len(spread['hypotheses'])} best-ranked hypotheses that differ in something a three-link run sees "
          "(`prediction_spread`).", ""]
    for tag, label in (("best", "best hypothesis"), ("text", "text-faithful models")):
        v = val[tag]
        per = "; ".join(f"Table {t}: " + ", ".join(f"{c.split('_')[0]} {d['matches']}/{d['n']} (median |err| "
                                                    f"{d['median_abs']:.3g})" for c, d in cols.items())
                        for t, cols in v["tables"].items())
        L.append(f"* {label}: **{v['matches']} of {v['cells']}** held-out cells to the printed digit -- {per}")
    L += ["", "| table | set | x, y | T2 | t_f | time_ms | xtravel_mm | ytravel_mm |", "|---|---|---|---|---|---|---|---|"]
    rng = {(d["table"], d["set"], d["T2"], d["t_f"]): d for d in spread["rows"]}
    for p in val["rows"]:
        d = rng[(p["table"], p["set"], p["T2"], p["t_f"])]

        def vc(c, p=p, d=d):
            mark = "" if p[c + "_match"] else " ✗"
            return (f"{p['printed_' + c]} → {p[c]:.3f}{mark} [{d[c + '_min']:.3f}, {d[c + '_max']:.3f}]"
                    if p[c] is not None else "-")
        L.append(f"| {p['table']} | {p['set']} | ({p['x_mm']:g}, {p['y_mm']:g}) | {p['T2']:g} | {p['t_f']:g} | "
                 + " | ".join(vc(c) for c in COLUMNS) + " |")
    L += ["", "## Findings and what they do not explain", ""] + [f"* {f}" for f in result["findings"]] + [""]
    return "\n".join(L)


def _fit_sections(result: dict) -> list[str]:
    """The two fitted-evidence sections (output length, knee limit) of the report."""
    ol, tl = result["output_length"], result["theta2_limit"]
    f = ol["fit"]
    L = ["### Two-link output length (a fit, shown as evidence only)", "",
         "Table 6.1's rows run under the best hypothesis, their travel written with one trial length L for both "
         "links (`x = L (cos th1 - cos(th1 + th2))`, the same for y). The hypothesis is the discrete `unit` "
         "(L = 10 mm, the printed `1.`); the least-squares L is fitted to the printed cells to show how sharply "
         "the data pick it:", "",
         f"* from xtravel ({f['x']['n']} cells): L = {f['x']['L_mm']:.3f} ± {f['x']['se_mm']:.3f} mm; "
         f"from ytravel ({f['y']['n']}): {f['y']['L_mm']:.2f} ± {f['y']['se_mm']:.2f} mm; both: "
         f"{f['both']['L_mm']:.3f} ± {f['both']['se_mm']:.3f} mm (the true links: 10.4 and 11.9 mm).", "",
         "| L (mm) | " + " | ".join(f"{e['L_mm']:g}" for e in ol["profile"]) + " |",
         "|---|" + "---|" * len(ol["profile"]),
         "| 6.1 x matched | " + " | ".join(str(e["x_matches"]) for e in ol["profile"]) + " |",
         "| 6.1 y matched | " + " | ".join(str(e["y_matches"]) for e in ol["profile"]) + " |", "",
         "### Knee limit (a fitted interval, shown as evidence only)", "",
         f"Table 6.1's times under the best hypothesis with the upper theta2 limit set to each trial value: the "
         f"most matched, {tl['best_matches']} of {tl['n']}, for limits in [{tl['best_interval_deg'][0]:.2f}, "
         f"{tl['best_interval_deg'][1]:.2f}] deg" + (" (one contiguous run)." if tl["contiguous"] else
                                                     " (not one contiguous run)."), "",
         "| deg_to_rad | 140 deg acts as | 6.1 times matched |", "|---|---|---|"]
    for o in tl["options"]:
        L.append(f"| {o['deg_to_rad']} | {o['theta2_max_acting_deg']:.3f} deg | {o['time_matches']}/{tl['n']} |")
    prof = [e for e in tl["profile"] if round(e["theta2_max_deg"] * 100) % 5 == 0]
    L += ["", "| theta2 limit (deg) | " + " | ".join(f"{e['theta2_max_deg']:.2f}" for e in prof) + " |",
          "|---|" + "---|" * len(prof),
          "| 6.1 times matched | " + " | ".join(str(e["time_matches"]) for e in prof) + " |", ""]
    return L


def _findings(result: dict) -> list[str]:
    """Plain statements derived from the numbers (no hand-written claims about values)."""
    best = result["best_hyp"]
    nb = result["neighbourhood"]
    out = []
    for prop in PROPERTIES:
        entries = nb[prop]
        chosen = next(e for e in entries if e["chosen"])
        others = [e for e in entries if not e["chosen"]]
        if not others:
            continue
        runner = max(others, key=lambda e: e["matches"])
        gap = chosen["matches"] - runner["matches"]
        verdict = ("identified" if gap >= 5 else "weakly preferred" if gap > 0 else "not identified (tie)"
                   if gap == 0 else "not the best single change")
        out.append(f"{prop} = {best.option(prop).label}: {chosen['matches']} matched cells vs "
                   f"{runner['matches']} for the next option ({runner['value']}): {verdict}.")
    by_set: dict = {}
    for d in result["rows_detail"]:
        by_set.setdefault((d["table"], d["set"]), []).append(d)
    for (table, st), ds in sorted(by_set.items()):
        for col in ("time_ms", "xtravel_mm"):
            pub = [d["thesis_" + col] for d in ds]
            if len(pub) < 3 or any(v is None for v in pub):
                continue
            sp = np.sign(np.diff(pub))
            if len(set(sp[sp != 0])) > 1:
                got = [d[col] for d in ds]
                same = bool(np.array_equal(sp, np.sign(np.diff(got))))
                out.append(f"Table {table} set {st} {col} is not monotonic in T2 as printed "
                           f"({' '.join(f'{v:g}' for v in pub)}); the best hypothesis gives "
                           f"{' '.join(f'{v:.3f}' for v in got)}: the pattern of rises and falls is "
                           + ("reproduced." if same else "not reproduced."))
    if "split_half" in result:
        sh = result["split_half"]
        both = [e["prop"] for e in sh if e["half_a"] == e["half_b"] == e["chosen"]]
        tied = [e["prop"] for e in sh if e["prop"] in both and any(
            e[h + "_matches"] == e[h + "_runner_up"] for h in ("half_a", "half_b"))]
        other = [f"{e['prop']} (A: {e['half_a']}, B: {e['half_b']})" for e in sh if e["prop"] not in both]
        out.append(f"Split halves: {len(both)} of {len(sh)} properties are picked by each half of the rows on its own"
                   + (f" ({', '.join(tied)} only by the tie-break toward the text)" if tied else "")
                   + (f"; not by both: {', '.join(other)}" if other else "") + ".")
    if "output_length" in result:
        fx = result["output_length"]["fit"]["x"]
        z = abs(fx["L_mm"] - 10.0) / fx["se_mm"] if fx["se_mm"] > 0 else math.inf
        out.append(f"Fitted as evidence (not used): the length Table 6.1's xtravel implies for both links is "
                   f"{fx['L_mm']:.3f} ± {fx['se_mm']:.3f} mm, {z:.1f} standard errors from the printed `1.` "
                   f"(10 mm) and {abs(fx['L_mm'] - 10.4) / fx['se_mm']:.0f} from the tibia's 10.4 mm.")
        fy = result["output_length"]["fit"]["y"]
        zy = abs(fy["L_mm"] - 10.0) / fy["se_mm"] if fy["se_mm"] > 0 else math.inf
        out.append(f"Fitted as evidence (not used): from ytravel alone (small values, crossing zero) the length "
                   f"is {fy['L_mm']:.2f} ± {fy['se_mm']:.2f} mm, {zy:.1f} standard errors from 10 mm: y's "
                   f"evidence for `unit` is weaker than x's (the thesis prints y_2 with l_1, l_2).")
    if "theta2_limit" in result:
        tl = result["theta2_limit"]
        lo, hi = tl["best_interval_deg"]
        inside = [o["deg_to_rad"] for o in tl["options"] if lo - 0.005 <= o["theta2_max_acting_deg"] <= hi + 0.005]
        out.append(f"Fitted as evidence (not used): Table 6.1's times put the knee limit in [{lo:.2f}, {hi:.2f}] deg "
                   f"({tl['best_matches']}/{tl['n']} times); of the deg_to_rad options "
                   + (", ".join(inside) if inside else "none") + " lands there.")
    missed = {}
    for d in result["rows_detail"]:
        for c in COLUMNS:
            if d["thesis_" + c] is not None and not d[c + "_match"]:
                missed.setdefault((d["table"], c), []).append(
                    f"set {d['set']} T2 {d['T2']:g}: {d['thesis_' + c]:g} vs {d[c]:.3f}")
    for (table, c), items in sorted(missed.items()):
        out.append(f"Still unmatched, Table {table} {c} ({len(items)}): " + "; ".join(items) + ".")
    if "validation" in result:
        v = result["validation"]
        miss = [f"{d['table']} set {d['set']} T2 {d['T2']:g} t_f {d['t_f']:g} {c.split('_')[0]}: printed "
                f"{d['printed_' + c]}, predicted {d[c]:.3f}" for d in v["rows"] for c in COLUMNS
                if d["thesis_" + c] is not None and not d[c + "_match"]]
        out.append(f"Held-out validation: the best hypothesis, chosen without Tables 7.2 and 7.3 (t_f > 10), "
                   f"predicted {v['best']['matches']} of their {v['best']['cells']} cells to the printed digit "
                   f"(the text-faithful models: {v['text']['matches']}). Missed: " + ("; ".join(miss) or "none") + ".")
    return out


def run(budget: int = DEFAULT_BUDGET, progress=None) -> dict:
    """The whole forensic search; a JSON-ready dict (plus ``best_hyp``)."""
    found = search(budget)
    ranked = found["ranked"]
    best_hyp = ranked[0]["hypothesis"]
    # measurement options not in the grid: try them around the grid's best, keep one only if it scores better
    # (coordinate ascent, repeated until no single change helps: the record options interact)
    nb = neighbourhood(best_hyp)
    for _ in range(len(TRAJECTORY_PROPERTIES) + 1):
        changed = False
        for prop in TRAJECTORY_PROPERTIES:
            top = min(nb[prop], key=_rank_key)
            if not top["chosen"]:
                best_hyp = best_hyp.with_(**{prop: next(o.value for o in PROPERTIES[prop] if o.label == top["value"])})
                nb = neighbourhood(best_hyp)
                changed = True
        if not changed:
            break
    # the measurement options outside the grid, on the grid's top 10 -- every record_ms x record_stop x
    # two_link_output combination (two_link_output acts on Table 6.1 only): they join the ranking
    extra = [score(h) | {"hypothesis": h} for s in found["ranked"][:10]
             for r in PROPERTIES["record_ms"] for w in PROPERTIES["record_stop"]
             for o in PROPERTIES["two_link_output"]
             if not (r.value is None and (not w.text or o.text))
             for h in [s["hypothesis"].with_(record_ms=r.value, record_stop=w.value, two_link_output=o.value)]
             if h.problem() is None]
    extra.append(score(best_hyp) | {"hypothesis": best_hyp})          # the ascent's result is ranked too
    seen_names = {s["name"] for s in ranked}
    extra = [e for e in extra if e["name"] not in seen_names and not seen_names.add(e["name"])]
    ranked = sorted(ranked + extra, key=_rank_key)
    if ranked[0]["hypothesis"] != best_hyp:                            # a combination beat the ascent
        best_hyp = ranked[0]["hypothesis"]
        nb = neighbourhood(best_hyp)
    per_table = {}
    for t in SCORED_TABLES:
        # a two-link table does not see the three-link options (nor body vs hip: the same point there)
        skip = ("three_link_model", "femur_g", "point") if t == "6.1" else ("two_link_output",)
        def tkey(sc, t=t):
            return (-sum(c["matches"] for c in sc["tables"][t].values()),) + _rank_key(sc)
        seen, entries = set(), []
        for sc in sorted(ranked, key=tkey):
            h = sc["hypothesis"]
            name = " ".join(f"{o.prop}={o.label}" for o in h.changed if o.prop not in skip) or "text"
            if name in seen:
                continue
            seen.add(name)
            entries.append({"name": name, "matches": sum(c["matches"] for c in sc["tables"][t].values()),
                            "cells": sum(c["n"] for c in sc["tables"][t].values()),
                            "columns": {c: f"{d['matches']}/{d['n']}" for c, d in sc["tables"][t].items()}})
            if len(entries) == 5:
                break
        per_table[t] = entries
    best = score(best_hyp)
    text_names = [s["name"] for s in ranked]
    text_score = score(BASELINE)
    rows = published_rows()
    res = evaluate(best_hyp, rows)
    dec = printed_decimals()
    detail = []
    for r, g in zip(rows, res):
        d = {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f}
        for c in COLUMNS:
            d[c] = _round(g[c])
            d["thesis_" + c] = getattr(r, c)
            d[c + "_match"] = getattr(r, c) is not None and rounds_to(g[c], getattr(r, c), dec[row_key(r)][c])
        detail.append(d)
    t61 = [d for d in detail if d["table"] == "6.1"]
    t71 = [d for d in detail if d["table"] == "7.1"]
    worst61 = max(abs(d["time_ms"] - d["thesis_time_ms"]) for d in t61)
    bar = {
        "Table 7.1 time to the printed digit (>= 29 of 30)":
            f"{sum(d['time_ms_match'] for d in t71)} of {len(t71)} -> "
            + ("met" if sum(d["time_ms_match"] for d in t71) >= 29 else "not met"),
        "Table 6.1 time within 0.2 ms in every row":
            f"worst {worst61:.3f} ms -> " + ("met" if worst61 <= 0.2 + 1e-9 else "not met"),
        "xtravel median error < 0.5 % in both tables":
            f"6.1 {best['tables']['6.1']['xtravel_mm']['median_rel_pct']:.2f} %, 7.1 "
            f"{best['tables']['7.1']['xtravel_mm']['median_rel_pct']:.2f} % -> "
            + ("met" if max(best["tables"][t]["xtravel_mm"]["median_rel_pct"] for t in ("6.1", "7.1")) < 0.5
               else "not met"),
    }
    result = {
        "searched": found["searched"], "searched_extra": len(extra), "max_changed": found["max_changed"], "budget": budget, "rows": len(rows),
        "ranked": [{k: v for k, v in s.items() if k != "hypothesis"} | {"rationale": s["hypothesis"].rationale,
                    "choices": {k: v for k, v in s["hypothesis"].choices}} for s in ranked],
        "best": best | {"rationale": best_hyp.rationale, "choices": dict(best_hyp.choices)},
        "best_options": [{"prop": o.prop, "label": o.label, "rationale": o.rationale} for o in best_hyp.changed],
        "neighbourhood": nb, "text_score": text_score, "text_rank": text_names.index("text") + 1,
        "best_per_table": per_table, "bar": bar, "rows_detail": detail, "predictions": predictions(best_hyp),
        "prediction_spread": prediction_spread(ranked), "validation": validation(best_hyp), "best_hyp": best_hyp,
    }
    result["split_half"] = split_half_check(best_hyp)
    result["output_length"] = output_length_profile(best_hyp)
    result["theta2_limit"] = theta2_limit_profile(best_hyp)
    result["findings"] = _findings(result)
    return result


def json_result(result: dict, top: int = 50) -> dict:
    """The ``forensics.json`` content: floats rounded to 6 decimals, the top ``top`` of the ranking."""
    keep = {k: v for k, v in result.items() if k != "best_hyp"}
    keep["ranked"] = keep["ranked"][:top]
    return _round(keep)


def parse_case(text: str) -> ThesisRow:
    """``two-link,6,8,1450`` or ``three-link,6,8,1400,40`` (model, x mm, y mm, T2 and t_f in dyne*cm)."""
    from beetleleg_gen.kernels import check_finite

    parts = [p.strip() for p in text.split(",")]
    if not parts or parts[0] not in ("two-link", "three-link") or len(parts) not in (4, 5):
        raise InputError(f"--case {text!r} must be MODEL,X_MM,Y_MM,T2[,T_F] with MODEL two-link or three-link")
    model = parts[0]
    if model == "two-link" and len(parts) == 5:
        raise InputError(f"--case {text!r}: the two-link model has no friction joint (give no T_F)")
    try:
        vals = [float(v) for v in parts[1:]]
    except ValueError:
        raise InputError(f"--case {text!r}: X_MM, Y_MM, T2 and T_F must be numbers") from None
    x, y, T2 = (check_finite(n, v) for n, v in zip(("x_mm", "y_mm", "T2"), vals[:3]))
    tf = None
    if model == "three-link":
        tf = check_finite("t_f", vals[3], nonnegative=True, allow_inf=True) if len(vals) == 4 else \
            get_model("three-link").friction_default
    return ThesisRow(table="case", set=0, model=model, x_mm=x, y_mm=y, T2=T2, t_f=tf, time_ms=None,
                     xtravel_mm=None, ytravel_mm=None, held_out=False, doubtful=False, line=0, note=None)


def run_cases(hyp: Hypothesis, cases) -> list[dict]:
    """``hyp`` on ad-hoc cases (:func:`parse_case` rows): one dict per case, in order.

    Raises
    ------
    InputError
        For a case whose body position has no starting pose.
    """
    cases = list(cases)
    if hyp.problem():
        raise InputError(hyp.problem())
    for r in cases:                      # a clear error for a start with no pose, before any run
        m = get_model(hyp.model_name(r.model))
        opts = hyp.run_options(r.model)
        m.initial_angles(r.x_mm, r.y_mm, m.params(opts["params"]),
                         m.stop_settings(opts["event_mode"], opts["limits_deg"]))
    res = evaluate(hyp, cases)
    for r, g in zip(cases, res):
        if not all(math.isfinite(g[c]) for c in COLUMNS):
            raise InputError(f"case {r.model} ({r.x_mm:g}, {r.y_mm:g}) mm, T2 = {r.T2:g} gave no result under "
                             f"{hyp.name}")
    return [{"model": r.model, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f, "hypothesis": hyp.name,
             **{c: _round(g[c]) for c in COLUMNS}} for r, g in zip(cases, res)]


def main(argv=None) -> int:
    """Command-line entry point."""
    parser = ArgumentParser(prog="beetleleg_gen.forensics", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="out/forensics", help="output folder (default out/forensics)")
    parser.add_argument("--budget", type=int, default=DEFAULT_BUDGET,
                        help=f"most hypotheses searched (default {DEFAULT_BUDGET})")
    parser.add_argument("--case", action="append", default=[], metavar="MODEL,X_MM,Y_MM,T2[,T_F]",
                        help="run this case under --hypothesis and print JSON instead of searching "
                             "(e.g. three-link,8,8,1500,40); repeatable")
    parser.add_argument("--hypothesis", metavar="NAME",
                        help="for --case: a hypothesis as the report names it (quoted), 'text', or 'best' "
                             "(run the search first)")
    args = parser.parse_args(argv)
    if args.budget < 1:
        raise InputError(f"--budget = {args.budget} must be >= 1")
    if args.case or args.hypothesis is not None:
        if not args.case or args.hypothesis is None:
            raise InputError("--case and --hypothesis go together: give both, e.g. --hypothesis best "
                             "--case two-link,6,8,1450")
        cases = [parse_case(c) for c in args.case]
        hyp = run(args.budget)["best_hyp"] if args.hypothesis.strip() == "best" else Hypothesis.parse(args.hypothesis)
        print(json_text(run_cases(hyp, cases)), end="")
        return 0
    t0 = time.perf_counter()
    folder = OutputFolder(args.out, tool="beetleleg_gen.forensics")
    with folder:
        result = run(args.budget)
        folder.write_text("forensics.md", render_markdown(result))
        folder.write_text("forensics.json", json_text(json_result(result)))
        target = folder.commit({"tool": "beetleleg_gen.forensics"})
    dt = time.perf_counter() - t0
    print(f"forensics: wrote {target}/ (forensics.md, forensics.json), {result['searched']} hypotheses, "
          f"best: {result['best']['name']} in {dt:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("beetleleg_gen.forensics", main))

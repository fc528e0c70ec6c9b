"""The hypotheses as data: every property, its candidate options, and how a choice becomes run options.

Each property (a mass value, the degree-to-radian factor, the step, the stop rule, how outputs were
recorded, ...) is one :class:`Option` list in :data:`PROPERTIES`, the text-faithful value first. A
:class:`Hypothesis` picks one option per property; :meth:`Hypothesis.run_options` maps it onto the
arguments of :func:`beetleleg_gen.batch.run_batch` and :func:`beetleleg_gen.simulate.simulate` (model
name, ``params`` overrides, ``step_ms``, ``event_mode``, ``limits_deg``). The measurement options
(``point``, ``record_ms``, ``record_stop``, ``time_from``, ``two_link_output``) are applied to the
results by :mod:`beetleleg_gen.forensics.emulation`.

Examples
--------
>>> BASELINE.name
'text'
>>> BASELINE.with_(record_ms=1.0, record_stop="at").name
'record_ms=1 record_stop=at'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics import runtime

__all__ = ["Option", "Hypothesis", "PROPERTIES", "RECORD_ONLY", "TRAJECTORY_PROPERTIES", "GRID_PROPERTIES",
           "BASELINE", "option_labelled", "steps_per_record", "limits_as_converted"]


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


#: every property's candidate values as (value, label, rationale, text-faithful), the text-faithful value first
_CATALOGUE: dict[str, tuple[tuple, ...]] = {
    "three_link_model": (
        ("three-link", "text", "ch. 5.1: tibia and femur masses at the centres of their links", True),
        ("three-link-printed", "printed", "the printed coefficients a1..c10 imply the tibia mass at the end of "
         "link 1 in kinetic energy, centre in potential (make audit)", False)),
    "tibia_g": (
        (0.01, "0.01", "ch. 2.1: 'the tibia and femur have masses of 0.01gm each'", True),
        (0.02, "0.02", "ch. 2.1: 'the hind leg has a mass of 0.02gm' -- the whole leg's mass on the tibia", False)),
    "femur_g": (
        (0.01, "0.01", "ch. 2.1: 0.01 g each (three-link only; the two-link femur is massless)", True),
        (0.02, "0.02", "ch. 2.1: the whole leg's 0.02 g on the femur (three-link only)", False)),
    "body_g": (
        (1.1, "1.1", "ch. 2.1: 'the total mass of the beetle is 1.1gm', all at the body", True),
        (1.08, "1.08", "total 1.1 g minus the leg's 0.02 g", False),
        (1.12, "1.12", "body 1.1 g plus the leg's 0.02 g", False)),
    "g_cm_s2": (
        (981.0, "981", "standard gravity in cgs, as in the specs", True),
        (980.0, "980", "the textbook rounding 980 cm/s^2", False)),
    "deg_to_rad": (
        (math.pi / 180.0, "pi/180", "the joint limits of ch. 6 (0-180 deg, 40-140 deg) converted exactly", True),
        (3.14 / 180.0, "3.14/180", "pi written as 3.14 in the degree-to-radian factor: 140 deg acts as 139.93 deg",
         False),
        (0.01745, "0.01745", "pi/180 = 0.0174533 written to four significant figures: 140 deg acts as 139.97 deg",
         False),
        (0.0175, "0.0175", "pi/180 written to three significant figures: 140 deg -> 2.45 rad, acting as 140.37 deg",
         False)),
    "step_ms": (
        (0.1, "0.1", "the project's default fixed RK4 step (ch. 3.2 gives no value)", True),
        (0.05, "0.05", "a finer fixed step", False),
        (0.01, "0.01", "a fine fixed step (close to the located stop)", False),
        (0.2, "0.2", "a coarser fixed step", False),
        (0.5, "0.5", "a coarse fixed step", False),
        (1.0, "1", "1 ms, the coarsest plausible step for ~10-60 ms runs", False)),
    "stop": (
        ("located", "located", "the stop root-found inside the last step (project default)", True),
        ("grid_before", "grid_before", "App. B: constraints checked after each step; last step inside the limits "
         "kept", False),
        ("grid_after", "grid_after", "App. B: constraints checked after each step; the run ends on the first step "
         "past a limit and time of travel = steps x h", False)),
    "point": (
        ("body", "body", "ch. 2.3: xtravel/ytravel of the centre of mass", True),
        ("hip", "hip", "travel of the coxa (end of link 2) instead; same as body for the two-link model", False)),
    "record_ms": (
        (None, "every_step", "outputs taken from the final state", True),
        (0.5, "0.5", "outputs recorded every 0.5 ms; travel from the last record before the stop, time from the "
         "step count", False),
        (1.0, "1", "outputs recorded every 1 ms (same rule)", False),
        (2.0, "2", "outputs recorded every 2 ms (same rule)", False)),
    "record_stop": (
        ("before", "before", "with record_ms: the stopping step is not written; travel from the last record "
         "strictly before it (a loop that writes, steps, then breaks on a violated limit)", True),
        ("at", "at", "with record_ms: the stopping step is written when it falls on a record (a loop that steps, "
         "writes every k ms, then checks the limits)", False)),
    "time_from": (
        ("steps", "steps", "time of travel = steps x h of the run (the stop rule decides the last step)", True),
        ("record", "record", "time of travel = time of the last recorded output (with record_ms; else as steps)",
         False)),
    "two_link_output": (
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

#: every property and its candidate values (:class:`Option`); the text-faithful value first
PROPERTIES: dict[str, tuple[Option, ...]] = {
    prop: tuple(Option(prop, v, label, why, txt) for v, label, why, txt in items) for prop, items in _CATALOGUE.items()}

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
        """The choices as a dict, property -> value."""
        return dict(self.choices)

    def option(self, prop: str) -> Option:
        """The :class:`Option` chosen for ``prop``."""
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
        try:
            steps_per_record(self.values["record_ms"], self.values["step_ms"])
        except InputError as exc:
            return str(exc)
        return None

    @property
    def name(self) -> str:
        """The hypothesis as the report names it: ``prop=label`` for each acting change, or ``text``."""
        ch = self.changed
        return " ".join(f"{o.prop}={o.label}" for o in ch) if ch else "text"

    @property
    def rationale(self) -> str:
        """Why each change is a candidate, one clause per changed property."""
        ch = self.changed
        return "; ".join(f"{o.prop}={o.label}: {o.rationale}" for o in ch) if ch else "the text-faithful models"

    def with_(self, **changes) -> "Hypothesis":
        """A copy with ``changes`` (property = value) applied.

        Raises
        ------
        InputError
            For an unknown property or a value that is not one of its options.
        """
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
            changes[prop] = option_labelled(prop, label).value
        hyp = BASELINE.with_(**changes)
        idle = [p for p in RECORD_ONLY if p in changes and not hyp.option(p).text and hyp.values["record_ms"] is None]
        if idle:
            raise InputError(f"{idle[0]} acts only when outputs are recorded: give record_ms too")
        if hyp.problem():
            raise InputError(hyp.problem())
        return hyp

    def model_name(self, base: str) -> str:
        """The model a row of model ``base`` runs with (the three-link variant is a property)."""
        return self.values["three_link_model"] if base == "three-link" else base

    def run_options(self, base: str) -> dict:
        """``run_batch``/``simulate`` keyword options for a row of model ``base``.

        Returns
        -------
        dict
            ``params`` (overrides by name), ``step_ms``, ``event_mode``, ``limits_deg``.
        """
        v = self.values
        if base == "two-link":
            params = {"m1_g": v["tibia_g"], "m2_g": v["body_g"], "g_cm_s2": v["g_cm_s2"]}
        else:
            params = {"m1_g": v["tibia_g"], "m2_g": v["femur_g"], "m3_g": v["body_g"], "g_cm_s2": v["g_cm_s2"]}
        return {"params": params, "step_ms": v["step_ms"], "event_mode": v["stop"],
                "limits_deg": limits_as_converted(self.model_name(base), v["deg_to_rad"])}


def option_labelled(prop: str, label: str) -> Option:
    """The option of ``prop`` the report labels ``label``.

    Raises
    ------
    InputError
        When ``prop`` has no option of that label.

    Examples
    --------
    >>> option_labelled("deg_to_rad", "0.0175").value
    0.0175
    """
    opt = next((o for o in PROPERTIES[prop] if o.label == label), None)
    if opt is None:
        raise InputError(f"{prop}={label!r} is not an option; allowed: " + ", ".join(o.label for o in PROPERTIES[prop]))
    return opt


def steps_per_record(record_ms: float | None, step_ms: float) -> int | None:
    """Steps between two written outputs (``None``: only the final state is the output).

    Raises
    ------
    InputError
        When ``record_ms`` is not a whole number of steps of ``step_ms``.

    Examples
    --------
    >>> steps_per_record(1.0, 0.1), steps_per_record(None, 0.1)
    (10, None)
    """
    if record_ms is None:
        return None
    k = record_ms / step_ms
    if k < 1 - 1e-9 or abs(k - round(k)) > 1e-9:
        raise InputError(f"record_ms = {record_ms:g} is not a whole number of steps of {step_ms:g} ms")
    return int(round(k))


def limits_as_converted(model, factor: float) -> dict | None:
    """The joint limits a program enforces when it converts the spec's degrees with ``factor`` rad/deg.

    Parameters
    ----------
    model : str or beetleleg_gen.kernels.Model
        The model (or its name) whose spec limits are converted.
    factor : float
        The program's degree-to-radian factor.

    Returns
    -------
    dict or None
        ``coordinate -> (low, high)`` in true degrees, for ``limits_deg`` of a run (``None`` for the exact
        factor).

    Examples
    --------
    >>> lim = limits_as_converted("two-link", 0.0175)
    >>> [round(v, 3) for v in lim["theta2"]]
    [40.107, 140.375]
    """
    if factor == math.pi / 180.0:
        return None
    out = {}
    for name, limits in runtime.joint_limits_rad(model).items():
        pair = []
        for v in limits:
            deg = round(math.degrees(v), 9) if math.isfinite(v) else v
            pair.append(math.degrees(deg * factor) if math.isfinite(deg) else deg)
        out[name] = tuple(pair)
    return out


#: the text-faithful models: the first option of every property
BASELINE = Hypothesis(tuple((p, PROPERTIES[p][0].value) for p in PROPERTIES))

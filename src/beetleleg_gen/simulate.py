"""Single runs: from a body position and a knee torque to the thesis's table quantities.

A run starts from rest with the body at (x, y) mm from the foot (or from joint
angles and rates given directly, ``initial=``), applies a constant torque T2 at
the knee (or torques by joint name, or piecewise-linear torque profiles in time,
``torque_profile=``), integrates with fixed-step RK4 and stops when a
constraint fires -- a joint angle leaves its limits, the body reaches the
ground, or (three-link) the torque needed to hold joint 3 exceeds the friction
torque t_f. The stop is located inside the last step. Reported as in the
thesis (ch. 2.3): time of travel (ms), xtravel and ytravel (mm) of the body's
centre of mass.

Command line::

    python -m beetleleg_gen.simulate --model two-link --x-mm 6 --y-mm 8 --torque 1450 --json
    python -m beetleleg_gen.simulate --model three-link --initial theta1=130,theta2=45,theta3=60 --torque-profile knee=0:0,20:1400,100:1400

Examples
--------
>>> r = simulate("two-link", 6, 8, 1450)
>>> r.stop_reason, round(r.time_ms, 2)
('theta2_max', 52.5)
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from beetleleg_gen.animation import animation_file, write_animation
from beetleleg_gen.cli import ArgumentParser, output_file, run_cli
from beetleleg_gen.convergence import ERROR_FIELDS, refine, warn_not_converged
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, check_finite, get_model, model_names, resolve_model
from beetleleg_gen.run_plots import plot_file, write_run_plot
from beetleleg_gen.settings import (DEFAULT_STEP_MS, DEFAULT_T_MAX_MS, FOOT_CONTACT_MODES,  # noqa: F401
                                    FOOT_MU_DEFAULT, MAX_STEP_MS, RELEASED_STEP_MS, RunSettings, settings_from)

__all__ = ["RunResult", "simulate", "main", "write_trajectory_csv"]


@dataclass(frozen=True)
class RunResult:
    """Outcome of one run. Lengths in mm, times in ms, torques in dyne*cm (g*cm^2/s^2).

    Attributes
    ----------
    time_ms : float
        Time of travel: from rest to the stop.
    xtravel_mm, ytravel_mm : float
        The body's displacement from start to stop (thesis ch. 2.3).
    stop_reason : str
        Which constraint stopped the run (``theta2_max``, ``joint3_slip``, ...).
    final_state : tuple of float
        Joint angles (rad) and rates (rad/s) at the stop.
    step_ms : float
        The RK4 step of the reported run, ms (refined when no step was given); NaN for dopri5.
    converged : bool or None
        Whether the step-doubling error estimate is within tolerance (None: not checked).
    err_time_ms, err_xtravel_mm, err_ytravel_mm : float
        That estimate, ms and mm (:mod:`beetleleg_gen.convergence`).
    trajectory : numpy.ndarray or None
        Rows of ``trajectory_columns`` when asked for.
    torques_dyne_cm : dict
        The constant torque of each driven joint given one, by joint name (``T2`` is the first
        driven joint's, NaN when it follows a profile).
    torque_profiles : dict
        The torque profile of each driven joint that follows one: ``((t_ms, dyne_cm), ...)``.
    coordinates : tuple of str
        The coordinates' names (``theta1`` ...), in the order of ``final_state``.
    energy_start_erg, energy_end_erg : float
        Total mechanical energy, kinetic + potential (the generated ``energy``), at the start and
        at the stop, erg (g*cm^2/s^2).
    grf_y_min_dyn : float
        The least vertical force of the ground on the pinned foot over the run, dyne (from the
        dynamics; tracked by the kernel at the start, every accepted step and the located end).
    friction_ratio_max : float
        The greatest |F_x|/F_y of that force while F_y > 0 (NaN, JSON null: F_y was never > 0).
    foot_contact : str
        ``ignore`` (the foot pinned, the force only reported) or ``check`` (a run stops with
        ``foot_lift`` / ``foot_slip``); ``foot_mu`` the friction coefficient it checks against.
    steps : int
        Steps taken: RK4 steps, or dopri5's accepted steps.
    integrator : str
        ``rk4`` or ``dopri5`` (:class:`~beetleleg_gen.settings.RunSettings`).
    rtol, atol : float or None
        dopri5's tolerances (relative; absolute on each state component, rad and rad/s); None for rk4.
    rejected_steps : int or None
        The steps dopri5 rejected (its error estimate too large); None for rk4.
    after_slip : str
        ``stop`` (the run ends when the friction joint slips) or ``continue`` (stick-slip).
    friction_kinetic : float or None
        The kinetic friction torque t_k of a continued run, dyne*cm (None otherwise).
    slip_events, slip_reversals : int
        A continued run's stick -> slip transitions, and its slips that reversed direction without
        sticking (0 for any other run).
    slip_time_ms : float
        The time a continued run slipped, ms.

    ``to_dict`` reports the last five only for a continued run (every other run's JSON is as before).

    :meth:`to_dict` (the CLI's ``--json``) reports ``final_state`` by name: each coordinate's angle
    (rad) and rate (rad/s), keyed ``theta1``, ``dtheta1`` ...
    """

    model: str
    x_mm: float
    y_mm: float
    T2: float
    t_f: float | None
    frictionless: bool
    step_ms: float
    event_mode: str
    time_ms: float
    xtravel_mm: float
    ytravel_mm: float
    stop_reason: str
    steps: int
    initial_angles_deg: tuple[float, ...]
    final_angles_deg: tuple[float, ...]
    final_state: tuple[float, ...]
    final_body_velocity_cm_s: tuple[float, float]
    hold_torque_end: float | None
    converged: bool | None = None
    err_time_ms: float = math.nan
    err_xtravel_mm: float = math.nan
    err_ytravel_mm: float = math.nan
    trajectory: np.ndarray | None = None
    trajectory_columns: tuple[str, ...] = ()
    torques_dyne_cm: dict = field(default_factory=dict)
    torque_profiles: dict = field(default_factory=dict)
    coordinates: tuple[str, ...] = ()
    energy_start_erg: float = math.nan
    energy_end_erg: float = math.nan
    excitations: dict = field(default_factory=dict)
    state_names: tuple[str, ...] = ()
    grf_y_min_dyn: float = math.nan
    friction_ratio_max: float = math.nan
    foot_contact: str = "ignore"
    foot_mu: float = math.nan
    integrator: str = "rk4"
    rtol: float | None = None
    atol: float | None = None
    rejected_steps: int | None = None
    after_slip: str = "stop"
    friction_kinetic: float | None = None
    slip_events: int = 0
    slip_reversals: int = 0
    slip_time_ms: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready fields (no trajectory): NaN as None (JSON null), infinities as ``"inf"``/``"-inf"``;
        ``final_state`` as a dict by coordinate (angles rad, rates ``d<coordinate>`` rad/s)."""
        d = asdict(self)
        d.pop("trajectory")
        d.pop("trajectory_columns")
        if self.after_slip != "continue":
            for k in _CONTINUED_FIELDS:
                d.pop(k)
        coords = d.pop("coordinates")
        names = d.pop("state_names")
        if not d["excitations"]:
            d.pop("excitations")        # a model without muscles reports as before
        if names:
            d["final_state"] = {name: d["final_state"][i] for i, name in enumerate(names)}
        elif coords:
            n = len(coords)
            d["final_state"] = {**{c: d["final_state"][i] for i, c in enumerate(coords)},
                                **{"d" + c: d["final_state"][n + i] for i, c in enumerate(coords)}}
        return _json_ready(d)

    def to_dataframe(self):
        """The trajectory as a pandas DataFrame, the trajectory CSV's columns and units (ms, deg, rad/s, mm)."""
        from beetleleg_gen.tidy import trajectory_frame

        return trajectory_frame(self)


#: the result fields of a run continued past a slip, reported only for such a run
_CONTINUED_FIELDS = ("after_slip", "friction_kinetic", "slip_events", "slip_reversals", "slip_time_ms")


def _json_ready(v):
    if isinstance(v, dict):
        return {k: _json_ready(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_ready(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def simulate(model: str | Model | None = None, x_mm: float | None = None, y_mm: float | None = None,
             torque=None, friction: float | None = None, *, spec=None, frictionless: bool | None = None, step_ms: float | None = None,
             t_max_ms: float | None = None, trajectory: bool = False,
             params: dict | None = None, event_mode: str | None = None,
             limits_deg: dict | None = None, settings: RunSettings | None = None,
             initial: dict | None = None, torque_profile: dict | None = None,
             excitation: dict | None = None, foot_contact: str | None = None,
             foot_mu: float | None = None, integrator: str | None = None, rtol: float | None = None,
             atol: float | None = None, after_slip: str | None = None,
             friction_kinetic: float | None = None) -> RunResult:
    """Run one case: from rest with the body at a position, or from given joint angles and rates.

    Parameters
    ----------
    model : str or Model
        ``two-link`` or ``three-link`` (see :func:`beetleleg_gen.kernels.model_names`), or a model
        loaded from a spec (:func:`beetleleg_gen.model_cache.load_model`). Give this or ``spec``.
    x_mm, y_mm : float, optional
        Start at rest with the body's centre of mass here relative to the foot, mm. Give these
        or ``initial``.
    torque : float, sequence or dict, optional
        Constant torque, dyne*cm (g*cm^2/s^2): one number for every driven joint (the knee T2),
        or by joint name, ``{"knee": 1400}`` (:meth:`~beetleleg_gen.kernels.Model.torques`). A
        joint that is not driven takes none.
    friction : float, optional
        Friction torque t_f at the joint held by friction, dyne*cm (``inf``:
        never slips). Default: the spec's (10 for the three-link model).
    frictionless : bool
        Let that joint turn freely instead (no friction, no stop on slip).
    step_ms : float, optional
        Fixed RK4 step, ms. None (default): the run mode's start step, halved until the run
        converges (:mod:`beetleleg_gen.convergence`). Not with ``integrator="dopri5"``.
    t_max_ms : float
        Give up after this long (stop reason ``max_time``), ms.
    trajectory : bool
        Record every step.
    params : dict, optional
        Overrides of the model's parameters by name (cgs: ``l1_cm``, ``m2_g`` ...).
    event_mode : str
        ``located`` (default): the stop is found inside the last step;
        ``grid_before``/``grid_after``: the run ends on the grid point before/after it.
    limits_deg : dict, optional
        Joint limit overrides, degrees: ``{"theta2": (40, 150)}`` (see
        :meth:`~beetleleg_gen.kernels.Model.stop_settings`).
    settings : RunSettings, optional
        All of ``frictionless`` ... ``limits_deg`` at once (then give none of them separately;
        ``friction``, this run's t_f, may still be given).
    spec : str or os.PathLike, optional
        A spec file (any path) instead of ``model``: derived and cached on first use
        (:func:`beetleleg_gen.model_cache.load_model`).
    initial : dict, optional
        Start from these joint angles, **degrees**, and rates, **deg/s**, by coordinate:
        ``{"theta1": 60, "theta2": 120, "dtheta1": 10}`` -- every angle, rates default 0 (a joint
        held by friction must have rate 0); checked against the joint limits and the ground like
        a body position (:meth:`~beetleleg_gen.kernels.Model.initial_state_from`).
    excitation : dict, optional
        A model with muscles: each muscle's excitation (0..1) by name, a constant or knots (time ms,
        excitation) (:meth:`~beetleleg_gen.kernels.Model.drive`); default the spec's ``excitation_ms``, else 0.
    torque_profile : dict, optional
        Time-varying torques by driven joint: ``{"knee": [(0, 0), (20, 1400), (100, 1400)]}``, knots
        (time ms, torque dyne*cm), linear between them and held at the end values outside; the
        kernels evaluate it at every RK4 stage (:mod:`beetleleg_gen.torques`). A driven joint given
        neither a torque nor a profile takes the spec's default profile, if it has one.
    foot_contact : str, optional
        ``ignore`` (default: the foot is pinned, as in the thesis) or ``check``: stop with
        ``foot_lift`` where the ground's vertical force on the foot would become negative, with
        ``foot_slip`` where its horizontal force would exceed ``foot_mu`` times the vertical.
    foot_mu : float, optional
        Friction coefficient between foot and ground (>= 0; default 0.6, an assumption: the
        thesis gives none; ``inf``: only a lift stops the run). See
        :class:`~beetleleg_gen.settings.RunSettings`.
    integrator : str, optional
        ``rk4`` (default: fixed step, the thesis's) or ``dopri5``: the adaptive Dormand-Prince 5(4)
        pair (the generated ``run_dopri5``), steps chosen to ``rtol``/``atol``, the stop located on
        its dense output.
    rtol, atol : float, optional
        dopri5's relative and absolute tolerances (default 1e-8, 1e-10;
        :class:`~beetleleg_gen.settings.RunSettings`).
    after_slip : str, optional
        ``stop`` (default: the run ends when the friction joint slips, as in the thesis) or
        ``continue``: stick-slip -- it slips with the kinetic friction torque against its rate,
        sticks again where the rate reaches 0 and the torque needed to hold it is within t_f, and
        the run ends on the other stops. Its start step is the released joint's (0.005 ms).
    friction_kinetic : float, optional
        Kinetic friction torque t_k while it slips, dyne*cm, 0 <= t_k <= t_f (default t_f).

    Returns
    -------
    RunResult

    Raises
    ------
    InputError
        Bad input: out-of-reach position, NaN, a non-positive step, a start given both ways or
        neither, a torque for a joint that is not driven, ...

    Examples
    --------
    >>> r = simulate("two-link", initial={"theta1": 124.47, "theta2": 52.77}, torque={"knee": 1450})
    >>> r.stop_reason, round(r.x_mm, 2), round(r.y_mm, 2)
    ('theta2_max', 6.0, 8.0)
    >>> r = simulate("two-link", 6, 8, torque_profile={"knee": [(0, 0), (10, 1450)]})
    >>> r.stop_reason, r.T2, r.torque_profiles
    ('theta2_max', nan, {'knee': ((0.0, 0.0), (10.0, 1450.0))})
    """
    m = resolve_model(model, spec)
    s = settings_from(settings, frictionless=frictionless, step_ms=step_ms, t_max_ms=t_max_ms, params=params,
                      event_mode=event_mode, limits_deg=limits_deg, foot_contact=foot_contact, foot_mu=foot_mu,
                      integrator=integrator, rtol=rtol, atol=atol, after_slip=after_slip,
                      friction_kinetic=friction_kinetic)
    rs = (s if friction is None else s.replace(friction=friction)).resolve(m)
    ifc = m.interface
    drive = m.drive(torque, torque_profile, excitation)
    tau = drive.table
    if initial is not None:
        if x_mm is not None or y_mm is not None:
            raise InputError("give the start as a body position (x_mm, y_mm) or as joint angles (initial), not both")
        y0 = m.initial_state_from(initial, rs.params, rs.kernel_settings, held=rs.locked)
    elif x_mm is None or y_mm is None:
        raise InputError("give the start: a body position (x_mm and y_mm) or joint angles (initial)")
    else:
        y0 = m.initial_state(x_mm, y_mm, rs.params, rs.kernel_settings)
    s = rs.settings
    kernel = m.single_run_kernel(rs.kernel_name("run"))

    def run(h_s, t_max_s, traj):
        y_end = np.empty(len(m.state_names))
        out = ifc.out_buffer()
        kernel(rs.mode_code, y0, rs.params, tau, rs.t_f, rs.kernel_settings, *rs.integration_args(h_s), t_max_s, traj,
               y_end, out)
        d = ifc.decode_runs(out)
        d["y_end"] = y_end[None]
        d["t_max_s"] = np.array([t_max_s])
        return d

    r = refine(lambda idx, h_s, t_max_s: run(h_s, t_max_s, ifc.trajectory_buffer(0)), 1, rs.h_s, s.t_max_s,
               auto=rs.auto, check=rs.check)
    h_s, t_max_s = float(r["step_ms"][0]) / 1e3, float(r["t_max_s"][0])
    if rs.adaptive:                     # no fixed step: dopri5 chose its own
        r["step_ms"][:] = math.nan
    traj = None
    if trajectory:
        # a row per step, the start and the stop, and one per stick-slip transition (dopri5 counts them apart)
        transitions = 2 * int(r["slip_events"][0]) + int(r["slip_reversals"][0])
        buf = ifc.trajectory_buffer(int(r["steps"][0]) + transitions + 2)
        rows = int(run(h_s, t_max_s, buf)["rows"][0])
        traj = buf[:rows].copy()
    y_end = r["y_end"][0]
    v = m.kernel("body_velocity")(y_end, rs.params)
    reason = m.stop_reasons[int(r["reason"][0])]
    converged = r["converged"][0]
    if initial is None:
        x_mm, y_mm = float(x_mm), float(y_mm)
    else:
        x_mm, y_mm = float(r["x_start_cm"][0]) * 10.0, float(r["y_start_cm"][0]) * 10.0
    first = m.joint_names[m.driven[0]] if m.driven else None
    T2 = drive.constants.get(first, math.nan) if first else 0.0
    if not r["failed"][0]:          # a failed run (non_finite, singular_mass) says so by its stop reason
        torque_text = (f"T2 = {max(drive.constants.values()):g}" if drive.constants and not drive.profiles
                       else "torque profile " + ", ".join(drive.profiles) if drive.profiles else "no torque")
        warn_not_converged(f"simulate {m.name} ({x_mm:g}, {y_mm:g}) mm, {torque_text}", [converged], r["step_ms"])
    energy = m.kernel("energy")
    return RunResult(
        model=m.name, x_mm=x_mm, y_mm=y_mm, T2=T2,
        t_f=float(rs.t_f) if rs.locked else None, frictionless=bool(s.frictionless),
        step_ms=float(r["step_ms"][0]), event_mode=s.event_mode, time_ms=float(r["time_ms"][0]),
        xtravel_mm=float(r["xtravel_mm"][0]), ytravel_mm=float(r["ytravel_mm"][0]),
        stop_reason=reason, steps=int(r["steps"][0]),
        initial_angles_deg=tuple(math.degrees(a) for a in y0[: m.n]),
        final_angles_deg=tuple(math.degrees(a) for a in y_end[: m.n]),
        final_state=tuple(float(v_) for v_ in y_end),
        final_body_velocity_cm_s=(float(v[0]), float(v[1])),
        hold_torque_end=float(r["hold_torque_end"][0]) if rs.locked else None,
        converged=converged, **{f: float(r[f][0]) for f in ERROR_FIELDS},
        trajectory=traj, trajectory_columns=tuple(m.module.TRAJ_COLUMNS) if trajectory else (),
        torques_dyne_cm=dict(drive.constants), torque_profiles=dict(drive.profiles),
        coordinates=tuple(ifc.coordinates), excitations=dict(drive.excitations), state_names=tuple(m.state_names),
        energy_start_erg=float(energy(y0, rs.params)), energy_end_erg=float(energy(y_end, rs.params)),
        grf_y_min_dyn=float(r["grf_y_min_dyn"][0]), friction_ratio_max=float(r["friction_ratio_max"][0]),
        foot_contact=s.foot_contact, foot_mu=float(s.foot_mu),
        integrator=rs.integrator, rtol=rs.rtol, atol=rs.atol,
        rejected_steps=int(r["rejected"][0]) if rs.adaptive else None,
        after_slip="continue" if rs.continued else "stop",
        friction_kinetic=(float(rs.t_f if s.friction_kinetic is None else s.friction_kinetic) if rs.continued
                          else None),
        slip_events=int(r["slip_events"][0]), slip_reversals=int(r["slip_reversals"][0]),
        slip_time_ms=float(r["slip_time_ms"][0]),
    )


def write_trajectory_csv(result: RunResult, path: str | Path, ground_reaction: bool = True) -> None:
    """Write a run's trajectory as CSV (t in ms, angles in deg, body in mm), atomically.

    With ``ground_reaction`` (default) the last columns are the ground's force on the foot,
    ``grf_x_dyn`` and ``grf_y_dyn`` (dyne); without, the columns the thesis study's trajectory
    files have always had.

    Through :func:`beetleleg_gen.output.write_file`: a new file gets the umask's
    mode, an existing regular file is replaced keeping its mode, a symbolic link
    to one is written through; a folder, FIFO, device or missing folder is
    refused with a one-line :class:`InputError`.
    """
    from beetleleg_gen.output import write_file

    if result.trajectory is None:
        raise InputError("this result has no trajectory: run with trajectory=True")
    table = get_model(result.model).interface.trajectory_table(result.trajectory, ground_reaction,
                                                               phase=result.after_slip == "continue")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([name for name, _ in table])
    numbers = np.column_stack([values for _, values in table if values.dtype != object])
    texts = [values for _, values in table if values.dtype == object]      # the phase, last
    for i, row in enumerate(numbers):
        w.writerow([repr(float(x)) for x in row] + [t[i] for t in texts])
    write_file(path, buf.getvalue(), what="trajectory")


def _parse_param(text: str) -> tuple[str, float]:
    if "=" not in text:
        raise InputError(f"--param {text!r} must be NAME=VALUE")
    k, v = text.split("=", 1)
    return k.strip(), check_finite(k.strip(), v, positive=True)


def _parse_limit(text: str) -> tuple[str, tuple[float, float]]:
    """``theta2=40:150`` -> ("theta2", (40.0, 150.0)); an empty side keeps the spec's limit."""
    name, sep, rng = text.partition("=")
    lo, sep2, hi = rng.partition(":")
    if not sep or not sep2:
        raise InputError(f"--limit {text!r} must be NAME=LOW:HIGH in degrees, e.g. theta2=40:150")

    def side(v):
        if not v.strip():
            return None
        try:
            x = float(v)
        except ValueError:
            raise InputError(f"--limit {text!r}: {v!r} is not a number of degrees") from None
        if math.isnan(x):
            raise InputError(f"--limit {text!r}: NaN is not allowed (degrees or +-inf)")
        return x
    return name.strip(), (side(lo), side(hi))


def build_parser() -> ArgumentParser:
    ap = ArgumentParser(
        prog="python -m beetleleg_gen.simulate",
        description="Run one case of a leg model -- from rest with the body at a position, or from given joint "
                    "angles and rates -- and report the thesis's table quantities (time of travel, xtravel, "
                    "ytravel).",
        epilog="Exit status: 0 a result (a given --step-ms too coarse to converge is kept, with one warning "
               "line on stderr); 1 the run diverged (stop reason non_finite) or its mass matrix became "
               "singular (singular_mass): one line on stderr, the result (JSON with --json) still printed; "
               "2 bad input: one line on stderr, nothing run.",
    )
    which = ap.add_mutually_exclusive_group(required=True)
    which.add_argument("--model", choices=model_names(include_variants=True),
                       help="which model (three-link-printed: the mass placement of the thesis's printed "
                            "coefficients)")
    which.add_argument("--spec", metavar="PATH", type=Path,
                       help="a spec file (any path) instead: derived, checked and cached on first use "
                            "(python -m beetleleg_gen.derive PATH does that ahead)")
    ap.add_argument("--x-mm", type=float, default=None,
                    help="start at rest with the body centre of mass this far forward of the foot, mm "
                         "(with --y-mm; or give --initial)")
    ap.add_argument("--y-mm", type=float, default=None, help="... and this far above the foot, mm")
    ap.add_argument("--initial", action="append", default=[], metavar="theta1=DEG,...,dtheta1=DEG/S",
                    help="start from joint angles instead of --x-mm/--y-mm: every angle in degrees, rates "
                         "d<coordinate> in deg/s (default 0), e.g. theta1=60,theta2=120; checked against the "
                         "joint limits and the ground; repeatable")
    ap.add_argument("--torque", action="append", default=[], metavar="DYNE_CM|JOINT=DYNE_CM,...",
                    help="constant torque, dyne*cm (g*cm^2/s^2): one number for every driven joint (the knee "
                         "T2), or by joint name, e.g. knee=1400 (several comma-separated or repeated; only "
                         "driven joints)")
    ap.add_argument("--torque-profile", action="append", default=[], metavar="JOINT=T_MS:DYNE_CM,...|JOINT=FILE.csv",
                    help="a time-varying torque on a driven joint: knots time (ms) : torque (dyne*cm), e.g. "
                         "knee=0:0,20:1400,100:1400, or a CSV file of two columns (time ms, torque dyne*cm); "
                         "linear between knots, the end values held outside them, evaluated at every RK4 "
                         "stage; repeatable, one joint each. Default: the spec's profile, if any")
    ap.add_argument("--excitation", action="append", default=[], metavar="MUSCLE=T_MS:E,...|MUSCLE=E|MUSCLE=FILE.csv",
                    help="a muscle's excitation (0..1, dimensionless): knots time (ms) : excitation, e.g. "
                         "extensor=0:0,5:1, a constant (extensor=0.5) or a CSV file of two columns; linear "
                         "between knots, as --torque-profile; repeatable, one muscle each. Default: the spec's "
                         "excitation_ms, else 0")
    ap.add_argument("--friction", type=float, default=None,
                    help="friction torque t_f at joint 3, dyne*cm ('inf': never slips; default 10)")
    ap.add_argument("--frictionless", action="store_true",
                    help="let joint 3 turn freely (no friction, no slip stop)")
    ap.add_argument("--after-slip", default=None, choices=("stop", "continue"),
                    help="when joint 3 slips: stop there (default, the thesis's run), or continue as stick-slip "
                         "(it slips with kinetic friction, may stick again; the run ends on the other stops; "
                         "JSON adds slip_events, slip_reversals, slip_time_ms, the trajectory the phase)")
    ap.add_argument("--friction-kinetic", type=float, default=None, metavar="TK",
                    help="kinetic friction torque t_k while joint 3 slips, dyne*cm, 0 <= TK <= t_f (default: "
                         "t_f, the --friction value); with --after-slip continue")
    ap.add_argument("--step-ms", type=float, default=None,
                    help=f"fixed RK4 step, ms (default: start at {DEFAULT_STEP_MS:g} ms, {RELEASED_STEP_MS:g} ms "
                         "frictionless, and halve until the run converges)")
    ap.add_argument("--integrator", default=None, choices=("rk4", "dopri5"),
                    help="rk4: fixed-step classical RK4, the thesis's (default; with --after-slip continue and no --step-ms: "
                         "dopri5); dopri5: the adaptive "
                         "Dormand-Prince 5(4) pair, steps chosen to --rtol/--atol, the stop located on its "
                         "dense output")
    ap.add_argument("--rtol", type=float, default=None,
                    help="dopri5's relative tolerance (default 1e-8)")
    ap.add_argument("--atol", type=float, default=None,
                    help="dopri5's absolute tolerance on each joint angle (rad) and rate (rad/s) (default 1e-10)")
    ap.add_argument("--event", default="located", choices=("located", "grid_before", "grid_after"),
                    help="where a run ends: located inside the last step (default), or on the grid "
                         "point before / after the constraint is crossed")
    ap.add_argument("--t-max-ms", type=float, default=DEFAULT_T_MAX_MS,
                    help="stop with 'max_time' after this long, ms (default 2000)")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="override a model parameter (cgs), e.g. l1_cm=1.04; repeatable")
    ap.add_argument("--limit", action="append", default=[], metavar="NAME=LOW:HIGH",
                    help="override a joint limit, degrees, e.g. theta2=40:150 (an empty side keeps the "
                         "spec's); repeatable")
    add_foot_options(ap)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--trajectory", metavar="FILE.csv", type=output_file,
                    help="write the body's trajectory as CSV (a new or regular file; a link to one is followed)")
    ap.add_argument("--plot", metavar="FILE", type=plot_file,
                    help="plot joint angles, rates and body position against time (.png, .svg or .pdf)")
    ap.add_argument("--animate", metavar="FILE", type=animation_file,
                    help="animate the leg: foot, joints, body and its path (.gif; .mp4 with ffmpeg)")
    return ap


def add_foot_options(ap) -> None:
    """``--foot-contact ignore|check`` and ``--foot-mu MU``: the options of every run command (simulate, sweep)."""
    ap.add_argument("--foot-contact", choices=FOOT_CONTACT_MODES, default="ignore",
                    help="ignore (default: the foot is pinned, as in the thesis; the ground's force on it is "
                         "reported) or check: stop with foot_lift where the ground's vertical force on the foot "
                         "would become negative, with foot_slip where its horizontal force would exceed "
                         "--foot-mu times the vertical (located inside the step)")
    ap.add_argument("--foot-mu", type=float, default=None, metavar="MU",
                    help=f"friction coefficient between foot and ground, >= 0, for --foot-contact check (and the "
                         f"sweep's foot_contact.csv verdict) (default {FOOT_MU_DEFAULT:g}: an assumption, the thesis "
                         "gives none; 'inf': the foot never slides, only a lift stops the run)")


def _parse_named(option: str, texts, what: str) -> dict[str, str]:
    """``NAME=VALUE[,NAME=VALUE...]`` from each of ``texts`` (repeated options) -> {name: value text}."""
    out: dict[str, str] = {}
    for text in texts:
        for item in text.split(","):
            name, sep, value = item.partition("=")
            name = name.strip()
            if not sep or not name:
                raise InputError(f"{option} {text!r}: {item.strip()!r} must be NAME=VALUE ({what})")
            if name in out:
                raise InputError(f"{option}: {name} is given twice")
            out[name] = value.strip()
    return out


def parse_initial(texts) -> dict[str, float] | None:
    """``--initial theta1=60,theta2=120,dtheta1=10`` -> {"theta1": 60.0, ...} (deg, deg/s); None when not given."""
    if not texts:
        return None
    return {k: check_finite(f"--initial {k}", v) for k, v in
            _parse_named("--initial", texts, "an angle in degrees or a rate in deg/s, e.g. theta1=60").items()}


def parse_torque(texts):
    """``--torque`` values: None (not given), one number (every driven joint) or {joint: dyne*cm}."""
    if not texts:
        return None
    if len(texts) == 1 and "=" not in texts[0]:
        return check_finite("--torque", texts[0])
    if any("=" not in t for t in texts):
        bare = next(t for t in texts if "=" not in t)
        raise InputError(f"--torque {bare!r}: one number means every driven joint; give it alone, or name each "
                         "joint (e.g. knee=1400)")
    return {k: check_finite(f"--torque {k}", v) for k, v in
            _parse_named("--torque", texts, "a joint name and a torque in dyne*cm, e.g. knee=1400").items()}


def parse_profiles(texts) -> dict | None:
    """``--torque-profile knee=0:0,20:1400`` or ``knee=FILE.csv`` (repeatable, one joint each) -> {joint: knots}."""
    from beetleleg_gen.torques import profile_from_text

    out: dict = {}
    for text in texts:
        name, sep, value = text.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"--torque-profile {text!r} must be JOINT=T_MS:DYNE_CM,... or JOINT=FILE.csv, "
                             "e.g. knee=0:0,20:1400")
        if name in out:
            raise InputError(f"--torque-profile: joint {name} is given twice")
        out[name] = profile_from_text(value.strip(), name)
    return out or None


def parse_excitations(texts) -> dict | None:
    """``--excitation extensor=0:0,5:1`` / ``extensor=0.5`` / ``extensor=FILE.csv`` (repeatable) -> {muscle: value}."""
    from beetleleg_gen.torques import excitation_from_text

    out: dict = {}
    for text in texts:
        name, sep, value = text.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"--excitation {text!r} must be MUSCLE=T_MS:E,..., MUSCLE=E or MUSCLE=FILE.csv, "
                             "e.g. extensor=0:0,5:1")
        if name in out:
            raise InputError(f"--excitation: muscle {name} is given twice")
        out[name] = excitation_from_text(value.strip(), name)
    return out or None


def main(argv=None) -> int:
    from beetleleg_gen.loop import wants_loop

    if wants_loop(sys.argv[1:] if argv is None else argv):     # a closed-loop model: beetleleg_gen.loop's run
        from beetleleg_gen.loop import main as loop_main

        return loop_main(argv, prog="python -m beetleleg_gen.simulate")
    args = build_parser().parse_args(argv)
    initial = parse_initial(args.initial)
    if initial is not None and (args.x_mm is not None or args.y_mm is not None):
        raise InputError("give the start either as --x-mm and --y-mm or as --initial, not both")
    if initial is None and (args.x_mm is None or args.y_mm is None):
        raise InputError("give the start: --x-mm and --y-mm (the body's position, mm), or --initial "
                         "theta1=DEG,... (every joint angle)")
    torque = parse_torque(args.torque)
    profiles = parse_profiles(args.torque_profile)
    params = dict(_parse_param(t) for t in args.param)
    limits: dict = {}
    for name, (lo, hi) in map(_parse_limit, args.limit):    # a repeated joint: later sides given win
        old_lo, old_hi = limits.get(name, (None, None))
        limits[name] = (old_lo if lo is None else lo, old_hi if hi is None else hi)
    r = simulate(args.model, args.x_mm, args.y_mm, torque, args.friction, spec=args.spec,
                 frictionless=args.frictionless, step_ms=args.step_ms, t_max_ms=args.t_max_ms,
                 trajectory=bool(args.trajectory or args.plot or args.animate), params=params, event_mode=args.event,
                 limits_deg=limits or None, initial=initial, torque_profile=profiles,
                 excitation=parse_excitations(args.excitation),
                 foot_contact=args.foot_contact, foot_mu=args.foot_mu,
                 integrator=args.integrator, rtol=args.rtol, atol=args.atol, after_slip=args.after_slip,
                 friction_kinetic=args.friction_kinetic)
    if args.trajectory:
        write_trajectory_csv(r, args.trajectory)
    if args.plot:
        write_run_plot(r, args.plot)
    if args.animate:
        write_animation(r, args.animate)
    if args.json:
        print(json.dumps(r.to_dict(), sort_keys=True, allow_nan=False))
    else:
        tf = "" if r.t_f is None else f", t_f = {r.t_f:g}"
        drive = ", ".join([f"{j} = {v:g} dyne*cm" for j, v in r.torques_dyne_cm.items()]
                          + [f"{j} profile of {len(pts)} knots" for j, pts in r.torque_profiles.items()]
                          + [f"{m} excitation " + (f"{e:g}" if isinstance(e, float) else f"profile of {len(e)} knots")
                             for m, e in r.excitations.items()]) or "no torque"
        how = (f"h = {r.step_ms:g} ms" if r.integrator == "rk4" else
               f"dopri5 rtol = {r.rtol:g}, atol = {r.atol:g}: {r.steps} steps, {r.rejected_steps} rejected")
        print(f"{r.model} from ({r.x_mm:g}, {r.y_mm:g}) mm, {drive}{tf}, {how}")
        print(f"  stop reason     {r.stop_reason}")
        print(f"  time of travel  {r.time_ms:.3f} ms")
        print(f"  xtravel         {r.xtravel_mm:.4f} mm")
        print(f"  ytravel         {r.ytravel_mm:.4f} mm")
        print("  angles (deg)    " + ", ".join(f"{a:.2f}" for a in r.initial_angles_deg)
              + " -> " + ", ".join(f"{a:.2f}" for a in r.final_angles_deg))
        print(f"  energy (erg)    {r.energy_start_erg:.6g} -> {r.energy_end_erg:.6g} (kinetic + potential)")
        if r.after_slip == "continue":
            print(f"  slips           {r.slip_events} (reversals {r.slip_reversals}), {r.slip_time_ms:.3f} ms slipping, "
                  f"t_k = {r.friction_kinetic:g}")
        if r.foot_contact == "check":
            print(f"  foot contact    min F_y {r.grf_y_min_dyn:.6g} dyne, max |F_x|/F_y {r.friction_ratio_max:.4g} "
                  f"(mu = {r.foot_mu:g})")
        if r.converged is not None:
            print(f"  converged       {'yes' if r.converged else 'NO'} (step-doubling error {r.err_time_ms:.2g} ms, "
                  f"{r.err_xtravel_mm:.2g} / {r.err_ytravel_mm:.2g} mm)")
        if args.trajectory:
            print(f"  trajectory      {args.trajectory} ({len(r.trajectory)} rows)")
    if r.stop_reason == "non_finite":
        print(f"python -m beetleleg_gen.simulate: the run diverged: its state stopped being finite at "
              f"{r.time_ms:g} ms (exit 1)", file=sys.stderr)
        return 1
    if r.stop_reason == "singular_mass":
        print(f"python -m beetleleg_gen.simulate: the run stopped at {r.time_ms:g} ms: its mass matrix is singular "
              "there (not positive definite to 12 digits: a link with next to no mass?) (exit 1)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("python -m beetleleg_gen.simulate", main))

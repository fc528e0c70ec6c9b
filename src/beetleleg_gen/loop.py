"""The closed loop of the hind and the middle leg joined by the body: start, runs, the command (its specs:
:mod:`beetleleg_gen.loop_spec`).

The loop's kernels (``beetleleg_gen.generated.loop.two_legs_body``, derived by
:mod:`beetleleg_gen.derive.loop`) take every length, mass and place as run-time
parameters, so any spec of this topology -- two two-link legs on pinned feet and
the body as the rigid link between their hips -- runs without a derivation:
:func:`load_loop_spec` reads it (``derive/models/loop/hind_middle_loop.toml`` is
the shipped one, ``hind-middle-loop``), :func:`initial_state` puts the body at a
position and orientation (inverse kinematics of each leg), :func:`simulate_loop`
runs it (RK4 at a fixed step, the 7 x 7 index-1 system solved in every
right-hand side, the state projected back onto the constraint after every step;
stops: joint limits, the body's height, ``foot_lift`` when a foot's normal force
from the multipliers becomes negative).

Command line: ``python -m beetleleg_gen.loop`` (also ``python -m
beetleleg_gen.simulate --model hind-middle-loop ...`` or ``--spec LOOP.toml``)::

    python -m beetleleg_gen.loop --model hind-middle-loop --x-mm 6 --y-mm 8 --angle-deg 0 \\
        --torque hind_knee=1400 --t-max-ms 50 --json

Examples
--------
>>> r = simulate_loop("hind-middle-loop", 6.0, 8.0, 0.0, t_max_ms=1.0, step_ms=0.01)
>>> r.stop_reason, r.closure_max_cm < 1e-10
('max_time', True)
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beetleleg_gen.convergence import MIN_STEPS, TOL_TIME_MS, TOL_TRAVEL_MM, NotConvergedWarning
from beetleleg_gen.errors import InputError
from beetleleg_gen.loop_spec import (COORDINATES, SHIPPED_DIR, LoopSpec, is_loop_spec, kernel_module,
                                     load_loop_spec, loop_models, resolve_spec)
from beetleleg_gen.settings import check_finite

__all__ = ["LoopSpec", "LoopResult", "load_loop_spec", "loop_models", "initial_state", "simulate_loop",
           "is_loop_spec", "wants_loop", "main", "SHIPPED_DIR"]


def wants_loop(argv) -> bool:
    """True when command-line arguments name a closed-loop model (``--model NAME`` of :func:`loop_models`)
    or a loop spec (``--spec PATH``, :func:`is_loop_spec`): ``simulate`` then runs :func:`main`."""
    argv = list(argv)
    for i, a in enumerate(argv):
        for opt, test in (("--model", lambda v: v in loop_models()), ("--spec", is_loop_spec)):
            if a == opt and i + 1 < len(argv) and test(argv[i + 1]):
                return True
            if a.startswith(opt + "=") and test(a[len(opt) + 1:]):
                return True
    return False


def _two_link_ik(foot, hip, l1, l2, knee, leg, pose_text):
    """(tibia angle, knee angle) with the leg's tip at ``hip`` (cm), the knee above/below the foot-hip line."""
    dx, dy = hip[0] - foot[0], hip[1] - foot[1]
    d = math.hypot(dx, dy)
    lo, hi = abs(l1 - l2), l1 + l2
    if not lo <= d <= hi:
        raise InputError(
            f"the loop cannot close at {pose_text}: the {leg} leg's hip is {d * 10:.4g} mm from its foot, "
            f"its reach is [{lo * 10:.4g}, {hi * 10:.4g}] mm")
    beta = math.atan2(dy, dx)
    interior = math.acos(max(-1.0, min(1.0, (l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2))))
    alpha = math.acos(max(-1.0, min(1.0, (l1 * l1 + d * d - l2 * l2) / (2 * l1 * d)))) if d > 0 else 0.0
    sign = (1.0 if knee == "above" else -1.0) * (1.0 if dx >= 0 else -1.0)
    return beta + sign * alpha, sign * interior


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def initial_state(spec: LoopSpec, x_mm: float, y_mm: float, angle_deg: float,
                  params: np.ndarray | None = None) -> np.ndarray:
    """The state at rest (10 values, rad and rad/s) with the body's centre of mass at (x_mm, y_mm) from
    the hind foot and its axis at angle_deg from the x axis: each leg's inverse kinematics.

    Raises
    ------
    InputError
        When a leg cannot reach its hip (the loop cannot close at that pose), a coordinate starts outside
        its limits, or the body starts at or below its minimum height.
    """
    x = check_finite("x_mm", x_mm) / 10.0
    y = check_finite("y_mm", y_mm) / 10.0
    psi = math.radians(check_finite("angle_deg", angle_deg))
    pose_text = f"body ({x_mm:g}, {y_mm:g}) mm, angle {angle_deg:g} deg"
    names = kernel_module().PARAM_NAMES
    pv = spec.params if params is None else params

    def P(name):
        return float(pv[names.index(name)])

    axis = (math.cos(psi), math.sin(psi))
    a = P("body_at") * P("body_cm")
    hip = (x - a * axis[0], y - a * axis[1])
    front = (hip[0] + P("body_cm") * axis[0], hip[1] + P("body_cm") * axis[1])
    t1, t2 = _two_link_ik((P("hind_foot_x_cm"), 0.0), hip, P("hind_tibia_cm"), P("hind_femur_cm"),
                          spec.knees["hind"], "hind", pose_text)
    f1, f2 = _two_link_ik((P("middle_foot_x_cm"), 0.0), front, P("middle_tibia_cm"), P("middle_femur_cm"),
                          spec.knees["middle"], "middle", pose_text)
    t3 = _wrap(psi - (t1 + t2 + math.pi) - P("hip_offset_rad"))
    q = [_wrap(t1), t2, t3, _wrap(f1), f2]
    for c, j, v, (lo, hi) in zip(COORDINATES, spec.joints, q, spec.limits_rad):
        if not lo < v < hi:
            raise InputError(f"{pose_text} starts with {c} ({j}) = {math.degrees(v):.2f} deg, outside its limits "
                             f"[{math.degrees(lo):g}, {math.degrees(hi):g}] deg")
    if not y * 10.0 > spec.min_height_mm:
        raise InputError(f"y_mm = {y_mm:g} must be above the body's minimum height ({spec.min_height_mm:g} mm)")
    return np.array(q + [0.0] * 5, dtype=np.float64)


def _torque_table(spec: LoopSpec, torque, profiles) -> tuple[np.ndarray, dict, dict]:
    """The kernels' torque table and the constants and profiles of the run, by joint."""
    from beetleleg_gen.torques import check_profile

    profiles = {**spec.profiles, **{k: check_profile(k, v) for k, v in (profiles or {}).items()}}
    if torque is None:
        consts = {}
    elif isinstance(torque, dict):
        consts = {k: check_finite(f"torque {k}", v) for k, v in torque.items()}
    else:
        consts = {j: check_finite("torque", torque) for j in spec.driven}
    for j in list(consts) + list(profiles):
        if j not in spec.driven:
            raise InputError(f"joint {j!r} is not driven; the driven joints of {spec.name}: "
                             f"{', '.join(spec.driven) or 'none'}")
    both = sorted(set(consts) & set(profiles) - set(spec.profiles))
    if both:
        raise InputError(f"joint {both[0]} is given a torque and a torque profile: give one")
    for j in consts:
        profiles.pop(j, None)
    times = sorted({t for pts in profiles.values() for t, _ in pts}) or [0.0]
    table = np.zeros((len(times), 6))
    table[:, 0] = np.array(times) / 1000.0
    from beetleleg_gen.torques import profile_value

    for i, j in enumerate(spec.joints):
        if j in consts:
            table[:, 1 + i] = consts[j]
        elif j in profiles:
            table[:, 1 + i] = profile_value(profiles[j], times)
    return table, consts, profiles


@dataclass
class LoopResult:
    """One run of a closed loop. Times ms, lengths mm, angles deg, forces dyne, energy erg.

    ``closure_max_cm`` is the largest loop-closure error |Phi| of a state the run kept (after the
    projection), ``drift_max_cm`` the largest an RK4 step left before it; ``trajectory`` is in the
    kernels' units (``trajectory_columns``), None unless asked for. ``err_*`` is the step-doubling
    error estimate (the run repeated at twice its step), ``converged`` as for the chain models: the
    same stop, at least 16 steps, within 0.01 ms and 0.001 mm.
    """

    model: str
    stop_reason: str
    lifted_foot: str | None
    time_ms: float
    steps: int
    step_ms: float
    x_mm: float
    y_mm: float
    angle_deg: float
    xtravel_mm: float
    ytravel_mm: float
    rotation_deg: float
    initial_state: dict
    final_state: dict
    energy_start_erg: float
    energy_end_erg: float
    closure_max_cm: float
    drift_max_cm: float
    normal_force_start_dyne: dict
    normal_force_end_dyne: dict
    torques_dyne_cm: dict
    torque_profiles: dict
    converged: bool
    err_time_ms: float
    err_xtravel_mm: float
    err_ytravel_mm: float
    project: bool
    baumgarte_1_s: tuple
    trajectory: np.ndarray | None = field(default=None, repr=False)
    trajectory_columns: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready fields (no trajectory; non-finite numbers as None)."""
        out = {}
        for k, v in self.__dict__.items():
            if k in ("trajectory", "trajectory_columns"):
                continue
            out[k] = _json_ready(v)
        return out


def _json_ready(v):
    if isinstance(v, dict):
        return {k: _json_ready(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_ready(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


#: most steps a run may take
MAX_STEPS = 10_000_000


def simulate_loop(model="hind-middle-loop", x_mm: float | None = None, y_mm: float | None = None,
                  angle_deg: float | None = None, torque=None, *, torque_profile: dict | None = None,
                  step_ms: float = 0.01, t_max_ms: float = 100.0, project: bool | None = None,
                  baumgarte: tuple | None = None, foot_lift: bool | None = None, params: dict | None = None,
                  stops: bool = True,
                  initial_rates: dict | None = None, trajectory: bool = False, record_every: int = 1) -> LoopResult:
    """Run a closed loop from rest (or from given rates) with the body at (x_mm, y_mm), angle_deg.

    Parameters
    ----------
    model : str or Path or LoopSpec
        A shipped loop model's name (``hind-middle-loop``), a loop spec file, or a loaded spec.
    x_mm, y_mm, angle_deg : float
        The body's centre of mass from the hind foot (mm) and its axis from the x axis (deg); default:
        the spec's ``[initial]``.
    torque : float or dict, optional
        Constant torque (dyne*cm) of every driven joint, or by joint name.
    torque_profile : dict, optional
        ``{joint: [(t_ms, dyne_cm), ...]}``, linear between knots, held outside.
    step_ms, t_max_ms : float
        The RK4 step and the longest run (ms).
    project : bool, optional
        Project onto the constraint after every step (default: the spec's ``[loop] project``).
    baumgarte : (alpha, beta), optional
        The Baumgarte gains (1/s; default the spec's).
    foot_lift : bool, optional
        Stop when a foot's normal force becomes negative (default: the spec's).
    params : dict, optional
        Parameters overridden by name (``PARAM_NAMES`` of the kernels, cgs), e.g. ``{"gravity_cm_s2": 0}``.
    stops : bool
        False: no joint limit, height or foot_lift stop (the run ends at t_max or when it fails).
    initial_rates : dict, optional
        ``{coordinate: deg/s}`` of the independent coordinates ``theta1, theta2, theta3``; the middle leg's
        rates follow from the constraint.
    trajectory : bool
        Keep every ``record_every``-th step's row.

    Raises
    ------
    InputError
        A bad value, an unknown joint, a pose where the loop cannot close.
    """
    spec = resolve_spec(model)
    mod = kernel_module()
    if (x_mm is None) != (y_mm is None) or (x_mm is None and angle_deg is not None):
        raise InputError("give the body's pose as x_mm, y_mm (and angle_deg), or none for the spec's [initial]")
    if x_mm is None:
        if spec.initial is None:
            raise InputError(f"{spec.name} has no [initial] pose: give x_mm, y_mm and angle_deg")
        x_mm, y_mm, angle_deg = spec.initial
    angle_deg = 0.0 if angle_deg is None else angle_deg
    h = check_finite("step_ms", step_ms, positive=True)
    t_max = check_finite("t_max_ms", t_max_ms, positive=True)
    if t_max / h > MAX_STEPS:
        raise InputError(f"t_max_ms / step_ms = {t_max / h:.3g} steps; at most {MAX_STEPS:,} allowed")
    every = int(record_every)
    if every < 1:
        raise InputError(f"record_every = {record_every!r} must be a positive integer")
    p = spec.params.copy()
    if baumgarte is not None:
        a, b = (check_finite("baumgarte", v, nonnegative=True) for v in baumgarte)
        p[mod.PARAM_NAMES.index("baumgarte_alpha_1_s")] = a
        p[mod.PARAM_NAMES.index("baumgarte_beta_1_s")] = b
    for k, v in (params or {}).items():
        if k not in mod.PARAM_NAMES:
            raise InputError(f"unknown loop parameter {k!r}; allowed: {', '.join(mod.PARAM_NAMES)}")
        p[mod.PARAM_NAMES.index(k)] = check_finite(k, v)
    x0 = initial_state(spec, x_mm, y_mm, angle_deg, p)
    if initial_rates:
        for k, v in initial_rates.items():
            if k not in COORDINATES[:3]:
                raise InputError(f"initial rate of {k!r}: give the rates of theta1, theta2, theta3 (deg/s)")
            x0[5 + COORDINATES.index(k)] = math.radians(check_finite(f"rate {k}", v))
        _dependent_rates(x0, p)
    table, consts, profiles = _torque_table(spec, torque, torque_profile)
    project = spec.project if project is None else bool(project)
    lift = spec.foot_lift if foot_lift is None else bool(foot_lift)
    settings = np.empty(mod.N_SETTINGS)
    for k, (lo, hi) in enumerate(spec.limits_rad):
        settings[2 * k], settings[2 * k + 1] = (lo, hi) if stops else (-math.inf, math.inf)
    settings[10] = spec.min_height_mm / 10.0 if stops else -math.inf
    settings[11] = 1.0 if lift and stops else 0.0
    n_steps = int(math.ceil(t_max / h * (1.0 - 1e-12)))
    rows = (n_steps // every + 3) if trajectory else 2
    traj = np.zeros((rows, mod.N_TRAJ))
    x_end = np.empty(10)
    out = np.empty(mod.N_OUT)
    mod.run(x0, p, table, settings, h / 1000.0, t_max / 1000.0, project, every, traj, x_end, out)
    reason = mod.STOP_REASONS[int(out[0])]
    # the step-doubling error estimate: the same run at twice the step
    x_end2, out2 = np.empty(10), np.empty(mod.N_OUT)
    mod.run(x0, p, table, settings, 2 * h / 1000.0, t_max / 1000.0, project, 1, np.zeros((2, mod.N_TRAJ)),
            x_end2, out2)
    lifted = None
    if reason == "foot_lift":
        lifted = "hind" if int(out[0]) - 1 == mod.STOP_HIND_LIFT else "middle"
    pose0, pose1 = np.empty(3), np.empty(3)
    mod.body_pose(x0[:5], p, pose0)
    mod.body_pose(x_end[:5], p, pose1)
    aux0, aux1 = np.empty(mod.N_AUX), np.empty(mod.N_AUX)
    mod.deriv(0.0, x0, p, table, np.empty(10), aux0)
    mod.deriv(out[1], x_end, p, table, np.empty(10), aux1)
    i_n = [mod.AUX_NAMES.index("hind_normal_dyne"), mod.AUX_NAMES.index("middle_normal_dyne")]
    pose2 = np.empty(3)
    mod.body_pose(x_end2[:5], p, pose2)
    err_t = abs(out2[1] - out[1]) * 1000.0
    err_x, err_y = abs(pose2[0] - pose1[0]) * 10.0, abs(pose2[1] - pose1[1]) * 10.0
    converged = bool(out2[0] == out[0] and out[2] >= MIN_STEPS and err_t <= TOL_TIME_MS
                     and err_x <= TOL_TRAVEL_MM and err_y <= TOL_TRAVEL_MM)
    if not converged:
        warnings.warn(f"simulate_loop {spec.name}: the run at h = {h:g} ms is not converged (step-doubling error "
                      f"{err_t:.2g} ms, {err_x:.2g} / {err_y:.2g} mm; stop {reason} vs "
                      f"{mod.STOP_REASONS[int(out2[0])]} at twice the step): give a smaller --step-ms",
                      NotConvergedWarning, stacklevel=2)
    names = list(COORDINATES) + ["d" + c for c in COORDINATES]
    n_rows = int(out[3])
    return LoopResult(
        model=spec.name, stop_reason=reason, lifted_foot=lifted, time_ms=out[1] * 1000.0, steps=int(out[2]),
        step_ms=h, x_mm=float(x_mm), y_mm=float(y_mm), angle_deg=float(angle_deg),
        xtravel_mm=(pose1[0] - pose0[0]) * 10.0, ytravel_mm=(pose1[1] - pose0[1]) * 10.0,
        rotation_deg=math.degrees(pose1[2] - pose0[2]),
        initial_state=dict(zip(names, map(float, x0))), final_state=dict(zip(names, map(float, x_end))),
        energy_start_erg=float(mod.energy(x0, p)), energy_end_erg=float(mod.energy(x_end, p)),
        closure_max_cm=float(out[5]), drift_max_cm=float(out[4]),
        normal_force_start_dyne={"hind": float(aux0[i_n[0]]), "middle": float(aux0[i_n[1]])},
        normal_force_end_dyne={"hind": float(aux1[i_n[0]]), "middle": float(aux1[i_n[1]])},
        torques_dyne_cm=consts, torque_profiles={k: [list(pt) for pt in v] for k, v in profiles.items()},
        converged=converged, err_time_ms=err_t, err_xtravel_mm=err_x, err_ytravel_mm=err_y,
        project=project, baumgarte_1_s=(float(p[mod.PARAM_NAMES.index("baumgarte_alpha_1_s")]),
                                        float(p[mod.PARAM_NAMES.index("baumgarte_beta_1_s")])),
        trajectory=traj[:n_rows].copy() if trajectory else None, trajectory_columns=mod.TRAJECTORY_COLUMNS)


def _dependent_rates(x: np.ndarray, p: np.ndarray) -> None:
    """Set the middle leg's rates (x[8], x[9]) from the hind chain's so that Phi_q qd = 0."""
    mod = kernel_module()
    J = np.empty((2, 5))
    mod.constraint_jacobian(x[:5], p, J)
    rhs = -J[:, :3] @ x[5:8]
    x[8:10] = np.linalg.solve(J[:, 3:], rhs)


# ==== the command ============================================================================

def build_parser(prog: str = "python -m beetleleg_gen.loop"):
    from beetleleg_gen.cli import ArgumentParser, output_file
    from beetleleg_gen.run_plots import plot_file

    ap = ArgumentParser(prog=prog, description="Run the closed loop of the hind and the middle leg joined by the "
                                               "body (thesis ch. 8).")
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--model", default=None, help="a shipped loop model (hind-middle-loop; the default)")
    src.add_argument("--spec", default=None, help="a loop spec file (TOML with [[leg]] hind and middle)")
    ap.add_argument("--x-mm", type=float, default=None, help="the body's centre of mass ahead of the hind foot, mm")
    ap.add_argument("--y-mm", type=float, default=None, help="... and above it, mm")
    ap.add_argument("--angle-deg", type=float, default=None, help="the body's axis from the x axis, deg (default 0)")
    ap.add_argument("--torque", action="append", default=[],
                    help="constant torque, dyne*cm: one number for every driven joint, or JOINT=VALUE,...")
    ap.add_argument("--torque-profile", action="append", default=[],
                    help="JOINT=T_MS:DYNE_CM,... or JOINT=FILE.csv (piecewise linear)")
    ap.add_argument("--step-ms", type=float, default=0.01, help="RK4 step, ms (default 0.01)")
    ap.add_argument("--t-max-ms", type=float, default=100.0, help="longest run, ms (default 100)")
    ap.add_argument("--no-project", action="store_true",
                    help="do not project onto the constraint after each step (Baumgarte alone, if set)")
    ap.add_argument("--baumgarte", default=None, metavar="ALPHA:BETA", help="Baumgarte gains, 1/s")
    ap.add_argument("--no-foot-lift", action="store_true", help="do not stop when a foot's normal force < 0")
    ap.add_argument("--json", action="store_true", help="print the result as one JSON object")
    ap.add_argument("--trajectory", metavar="FILE.csv", type=output_file, default=None,
                    help="write every step's row (t_ms, angles deg, rates deg/s, body mm/deg, forces dyne)")
    ap.add_argument("--plot", metavar="FILE", type=plot_file, default=None,
                    help="plot the body's pose, the feet's ground reactions and the joint angles against time "
                         "(.png, .svg or .pdf)")
    return ap


def _trajectory_csv(r: LoopResult, path) -> None:
    from beetleleg_gen.output import write_file

    cols = list(r.trajectory_columns)
    head, conv = [], []
    for c in cols:
        if c == "t_s":
            head.append("t_ms"), conv.append(1000.0)
        elif c in COORDINATES or c.startswith("d") and c[1:] in COORDINATES:
            head.append(f"{c}_deg" if c in COORDINATES else f"{c}_deg_s"), conv.append(180.0 / math.pi)
        elif c.endswith("_cm"):
            head.append(c[:-3] + "_mm"), conv.append(10.0)
        elif c.endswith("_rad"):
            head.append(c[:-4] + "_deg"), conv.append(180.0 / math.pi)
        else:
            head.append(c), conv.append(1.0)
    lines = [",".join(head)]
    i_angle = cols.index("body_angle_rad")
    for row in r.trajectory:
        row = row.copy()
        row[i_angle] = _wrap(row[i_angle])                   # the body's axis in (-180, 180] deg
        lines.append(",".join(repr(float(v * k)) for v, k in zip(row, conv)))
    write_file(path, "\n".join(lines) + "\n", what="trajectory")


def main(argv=None, prog: str = "python -m beetleleg_gen.loop") -> int:
    from beetleleg_gen.simulate import parse_profiles, parse_torque

    args = build_parser(prog).parse_args(argv)
    model = args.spec if args.spec is not None else (args.model or "hind-middle-loop")
    if args.spec is not None and not Path(args.spec).is_file():
        raise InputError(f"--spec {args.spec!r}: no such file")
    baumgarte = None
    if args.baumgarte is not None:
        parts = args.baumgarte.split(":")
        if len(parts) != 2:
            raise InputError(f"--baumgarte {args.baumgarte!r} must be ALPHA:BETA (1/s), e.g. 100:100")
        baumgarte = tuple(check_finite("--baumgarte", v, nonnegative=True) for v in parts)
    r = simulate_loop(model, args.x_mm, args.y_mm, args.angle_deg, parse_torque(args.torque),
                      torque_profile=parse_profiles(args.torque_profile), step_ms=args.step_ms,
                      t_max_ms=args.t_max_ms, project=False if args.no_project else None, baumgarte=baumgarte,
                      foot_lift=False if args.no_foot_lift else None,
                      trajectory=bool(args.trajectory or args.plot))
    if args.trajectory:
        _trajectory_csv(r, args.trajectory)
    if args.plot:
        from beetleleg_gen.loop_plots import write_loop_plot

        write_loop_plot(r, args.plot)
    if args.json:
        print(json.dumps(r.to_dict(), sort_keys=True, allow_nan=False))
    else:
        print(f"{r.model} from body ({r.x_mm:g}, {r.y_mm:g}) mm, angle {r.angle_deg:g} deg, h = {r.step_ms:g} ms")
        print(f"  stop reason     {r.stop_reason}" + (f" ({r.lifted_foot} foot)" if r.lifted_foot else ""))
        print(f"  time            {r.time_ms:.4f} ms")
        print(f"  xtravel         {r.xtravel_mm:.4f} mm")
        print(f"  ytravel         {r.ytravel_mm:.4f} mm")
        print(f"  rotation        {r.rotation_deg:.4f} deg")
        print(f"  energy (erg)    {r.energy_start_erg:.10g} -> {r.energy_end_erg:.10g}")
        print(f"  closure error   {r.closure_max_cm:.3g} cm (largest kept), {r.drift_max_cm:.3g} cm (largest "
              "before a projection)")
        print(f"  converged       {'yes' if r.converged else 'NO'} (step-doubling error {r.err_time_ms:.2g} ms, "
              f"{r.err_xtravel_mm:.2g} / {r.err_ytravel_mm:.2g} mm)")
    if r.stop_reason in ("non_finite", "singular_mass"):
        print(f"{prog}: the run stopped at {r.time_ms:g} ms: {r.stop_reason} (exit 1)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    from beetleleg_gen.cli import run_cli

    sys.exit(run_cli("python -m beetleleg_gen.loop", main))

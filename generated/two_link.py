"""Two-link hind leg: tibia + femur, body mass at the femur's end -- numba kernels.
GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.

Spec:      derive/models/two_link.toml
Template:  derive/templates/model.py.jinja (+ util.jinja)
Inputs:    sha256 42b674af072f7f0f3980aa0d4961a89a40b61557258978bdd8bc8208f444bb8d (spec, templates, derive generator modules, sympy 1.14.0)
Source:    Mallysetty 1992, ch. 2 (parameters), ch. 4 (model), ch. 6 (constraints), A.1 (initial angles)

Units are cgs: lengths cm, masses g, time s, angles rad, torques dyne*cm
(g*cm^2/s^2), energy erg.

State y (length 4): [theta1, theta2, dtheta1, dtheta2]
Parameters p: [l1_cm, l2_cm, m1_g, m2_g, g_cm_s2]
Torques tau (length 2): applied torque on each joint's coordinate.
Stop constraints (STOP_REASONS[1:]): theta1_min, theta1_max, theta2_min, theta2_max, body_height.
Batch kernels (initial_states, run_batch_*, tune_*) loop over cases with numba
prange, each case running the single-case kernel on its own buffers.
"""

import math

import numpy as np
from numba import njit, prange

MODEL = 'two-link'
TITLE = "Two-link hind leg: tibia + femur, body mass at the femur's end"
SPEC_PATH = 'derive/models/two_link.toml'
SPEC_SHA256 = 'b9f0c4bc4a7d99f278c26d858fc5f3e97c80406db038f8dffcf3069e6f47466c'
INPUTS_SHA256 = '42b674af072f7f0f3980aa0d4961a89a40b61557258978bdd8bc8208f444bb8d'

N_JOINTS = 2
N_STATE = 4
JOINT_NAMES = ('foot', 'knee')
COORDINATES = ('theta1', 'theta2')
JOINT_MODES = ('free', 'driven')
LINK_NAMES = ('tibia', 'femur')
MASS_NAMES = ('tibia', 'body')
#: joints driven by a constant torque
DRIVEN_JOINTS = (1,)
#: joint held by Coulomb friction (-1: none) and its default t_f (dyne*cm)
FRICTION_JOINT = -1
FRICTION_DEFAULT = math.nan

PARAM_NAMES = ('l1_cm', 'l2_cm', 'm1_g', 'm2_g', 'g_cm_s2')
PARAM_DOCS = ('length of link 1 (tibia), cm', 'length of link 2 (femur), cm', 'point mass 1 (tibia), g', 'point mass 2 (body), g', 'gravitational acceleration, cm/s^2')
DEFAULT_PARAMS = np.array((1.04, 1.19, 0.01, 1.1, 981.0))

#: stop settings: [low, high] of each joint angle (rad; -inf/inf: none), the body's minimum
#: height (cm), then the event mode (0: stop located inside the step, 1: last grid point
#: inside the limits, 2: first grid point past them)
STOPS = np.array((0.0, 3.141592653589793, 0.6981317007977318, 2.443460952792061, 0.0, 0.0))
EVENT_MODE_INDEX = 5
EVENT_MODES = ("located", "grid_before", "grid_after")
STOP_REASONS = ('none', 'theta1_min', 'theta1_max', 'theta2_min', 'theta2_max', 'body_height', 'max_time')
RUN_MODES = ('free',)
#: the fields run_*() writes to `out`
OUT_FIELDS = ("reason", "t_end_s", "x_start_cm", "y_start_cm", "x_end_cm", "y_end_cm", "steps", "rows", "hold_torque_end")
#: the columns run_*() writes to `traj`
TRAJ_COLUMNS = ('t_s', 'theta1', 'theta2', 'dtheta1', 'dtheta2', 'body_x_cm', 'body_y_cm', 'hold_torque')
N_AUX = 3
N_CON = 5
#: status codes of initial_states(): why a body position gives no starting pose
INIT_STATUS = ("ok", "unreachable", "theta1_limit", "theta2_limit", "below_ground")
#: status codes of tune_*(): ok (|ytravel| <= tol), no_bracket (no sign change on the grid),
#: jump (ytravel changes sign between torques a few ulps apart: no zero), t2_tol (converged
#: on T2 only), maxiter, nan (a run gave a non-finite ytravel)
TUNE_STATUS = ("ok", "no_bracket", "jump", "t2_tol", "maxiter", "nan")
#: the fields tune_*() writes per position, then OUT_FIELDS of the run at T2
TUNE_FIELDS = ("status", "T2", "T2_lo", "T2_hi", "ytravel_lo_mm", "ytravel_hi_mm", "reason_lo", "reason_hi", "T2_closest", "ytravel_closest_mm", "T2_stops_at_start", "runs", "iterations", "scan_reason_changes") + OUT_FIELDS


@njit(cache=True, fastmath=False)
def mass_matrix(q, p):
    """Mass matrix M(q), g*cm^2."""
    # ops: 2 add, 8 mul, 2 pow, 2 sub
    M = np.empty((2, 2))
    l1 = p[0]
    l2 = p[1]
    m1 = p[2]
    m2 = p[3]
    c2 = math.cos(q[1])
    x0 = l1*l1
    x1 = l2*l2
    x2 = m2*x1
    x3 = c2*l1*l2*m2
    M[0, 0] = m1*x0 + m2*x0 + x2 - 2.0*x3
    M[0, 1] = m2*x1 - x3
    M[1, 1] = x2
    M[1, 0] = M[0, 1]
    return M


@njit(cache=True, fastmath=False)
def velocity_terms(q, qd, p):
    """Velocity-product (Coriolis/centrifugal) terms C(q, qdot), dyne*cm."""
    # ops: 1 add, 8 mul, 1 neg, 2 pow
    C = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    m2 = p[3]
    dtheta1 = qd[0]
    dtheta2 = qd[1]
    s2 = math.sin(q[1])
    x0 = l1*l2*m2*s2
    C[0] = 2.0*dtheta1*dtheta2*x0 + dtheta2*dtheta2*x0
    C[1] = -dtheta1*dtheta1*x0
    return C


@njit(cache=True, fastmath=False)
def gravity_terms(q, p):
    """Gravity terms G(q) = dP/dq, dyne*cm."""
    # ops: 2 add, 7 mul, 1 neg
    G = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    m1 = p[2]
    m2 = p[3]
    g = p[4]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    c12 = c1*c2 - s1*s2
    x0 = c1*g*l1
    x1 = -c12*g*l2*m2
    G[0] = m1*x0 + m2*x0 + x1
    G[1] = x1
    return G


@njit(cache=True, fastmath=False)
def energy(y, p):
    """Total energy K + P of state y, erg (g*cm^2/s^2)."""
    # ops: 6 add, 2 div, 18 mul, 4 pow, 3 sub
    l1 = p[0]
    l2 = p[1]
    m1 = p[2]
    m2 = p[3]
    g = p[4]
    dtheta1 = y[2]
    dtheta2 = y[3]
    s1 = math.sin(y[0])
    c1 = math.cos(y[0])
    s2 = math.sin(y[1])
    c2 = math.cos(y[1])
    s12 = s1*c2 + c1*s2
    x0 = dtheta1*dtheta1
    x1 = l1*l1*x0
    x2 = l1*s1
    x3 = l2*l2
    x4 = 2.0*dtheta1*dtheta2
    x5 = c2*l1*l2
    E = g*(m1*x2 + m2*(-l2*s12 + x2)) + (0.5)*m1*x1 + (0.5)*m2*(dtheta2*dtheta2*x3 + x0*x3 - 2.0*x0*x5 + x1 + x3*x4 - x4*x5)
    return E


@njit(cache=True, fastmath=False)
def body_position(q, p):
    """Body centre of mass (x, y) relative to the foot, cm."""
    # ops: 4 mul, 2 sub
    out = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    out[0] = c1*l1 - c12*l2
    out[1] = l1*s1 - l2*s12
    return out


@njit(cache=True, fastmath=False)
def body_velocity(y, p):
    """Body centre-of-mass velocity (vx, vy) of state y, cm/s (thesis A.5)."""
    # ops: 1 add, 9 mul, 3 sub
    out = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    dtheta1 = y[2]
    dtheta2 = y[3]
    s1 = math.sin(y[0])
    c1 = math.cos(y[0])
    s2 = math.sin(y[1])
    c2 = math.cos(y[1])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    x0 = c12*l2
    out[0] = dtheta1*(-l1*s1 + l2*s12) + dtheta2*l2*s12
    out[1] = dtheta1*(c1*l1 - x0) - dtheta2*x0
    return out


@njit(cache=True, fastmath=False)
def joint_positions(q, p):
    """Foot, then the end of each link: array (n+1, 2), cm."""
    # ops: 4 mul, 2 sub
    out = np.zeros((3, 2))
    l1 = p[0]
    l2 = p[1]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    x0 = c1*l1
    x1 = l1*s1
    out[1, 0] = x0
    out[1, 1] = x1
    out[2, 0] = -c12*l2 + x0
    out[2, 1] = -l2*s12 + x1
    return out


@njit(cache=True, fastmath=False)
def initial_angles(x_cm, y_cm, p):
    """Joint angles (rad, wrapped to (-pi, pi]) with the body at (x_cm, y_cm) from the foot
    (thesis A.1/A.2); all NaN when the pose does not exist (foot-hip distance d
    outside [|l1 - l2|, l1 + l2])."""
    # ops: 2 acos, 4 add, 1 atan2, 4 div, 3 mul, 5 pow, 3 sub
    q = np.full(2, np.nan)
    l1 = p[0]
    l2 = p[1]
    x_b = x_cm
    y_b = y_cm
    x0 = x_b*x_b
    x1 = y_b*y_b
    x2 = x0 + x1
    x3 = math.sqrt(x2)
    x4 = l1*l1
    x5 = l2*l2
    x6 = (0.5)/l1
    d = x3
    a0 = math.acos(x6*(x2 + x4 - x5)/x3) + math.atan2(y_b, x_b)
    a1 = math.acos(x6*(-x0 - x1 + x4 + x5)/l2)
    if not (d > 0.0 and d <= l1 + l2 and d >= abs(l1 - l2)):
        return q
    q[0] = math.atan2(math.sin(a0), math.cos(a0))
    q[1] = math.atan2(math.sin(a1), math.cos(a1))
    return q


@njit(cache=True, fastmath=False, inline='always')
def _deriv_free(u0, u1, u2, u3, P, T):
    """All joints free. Returns (dy, aux): dy/dt of the state (u0.. angles rad, then rates rad/s)
    and aux = (0, body x (cm), body y (cm)); P parameters, T joint torques (dyne*cm), as tuples."""
    # ops: 5 add, 26 mul, 4 pow, 8 sub; solve: 2 div, 5 mul, 1 pow, 3 sub
    l1 = P[0]
    l2 = P[1]
    m1 = P[2]
    m2 = P[3]
    g = P[4]
    T1 = T[0]
    T2 = T[1]
    dtheta1 = u2
    dtheta2 = u3
    s1 = math.sin(u0)
    c1 = math.cos(u0)
    s2 = math.sin(u1)
    c2 = math.cos(u1)
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    x0 = l1*l1
    x1 = l2*l2
    x2 = m2*x1
    x3 = l1*l2*m2
    x4 = c2*x3
    x5 = c1*l1
    x6 = g*m2
    x7 = s2*x3
    x8 = c12*l2
    M00 = m1*x0 + m2*x0 + x2 - 2.0*x4
    M01 = m2*x1 - x4
    M11 = x2
    b0 = T1 + c12*g*l2*m2 - 2.0*dtheta1*dtheta2*x7 - dtheta2*dtheta2*x7 - g*m1*x5 - x5*x6
    b1 = T2 + dtheta1*dtheta1*x7 + x6*x8
    bx = x5 - x8
    by = l1*s1 - l2*s12
    z0 = 1.0/(M00)
    z1 = (-M01*b0*z0 + b1)/(-M01*M01*z0 + M11)
    a0 = z0*(-M01*z1 + b0)
    a1 = z1
    return (u2, u3, a0, a1), (0.0, bx, by)


@njit(cache=True, fastmath=False, inline='always')
def _constraints(s, x, L, t_f):
    """Stop-constraint values for state tuple s, aux tuple x, limits L (a run stops when one is <= 0)."""
    return (s[0] - L[0], L[1] - s[0], s[1] - L[2], L[3] - s[1], x[2] - L[4],)


@njit(cache=True, fastmath=False)
def constraints(y, aux, stops, t_f, out):
    """Stop-constraint values (a run stops when one reaches <= 0), in STOP_REASONS[1:] order."""
    g = _constraints((y[0], y[1], y[2], y[3],), (aux[0], aux[1], aux[2]), (stops[0], stops[1], stops[2], stops[3], stops[4],), t_f)
    for c in range(5):
        out[c] = g[c]


@njit(cache=True, fastmath=False, inline='always')
def _record(traj, row, t, s, x):
    traj[row, 0] = t
    traj[row, 1] = s[0]
    traj[row, 2] = s[1]
    traj[row, 3] = s[2]
    traj[row, 4] = s[3]
    traj[row, 5] = x[1]
    traj[row, 6] = x[2]
    traj[row, 7] = x[0]


@njit(cache=True, fastmath=False)
def eval_free(y, p, tau, dy, aux):
    """Array form of _deriv_free: dy = f(y) for parameters p and torques tau; aux as there."""
    d, x = _deriv_free(y[0], y[1], y[2], y[3], (p[0], p[1], p[2], p[3], p[4],), (tau[0], tau[1],))
    dy[0] = d[0]
    dy[1] = d[1]
    dy[2] = d[2]
    dy[3] = d[3]
    aux[0] = x[0]
    aux[1] = x[1]
    aux[2] = x[2]


@njit(cache=True, fastmath=False, inline='always')
def _step_free(s, k1, h, P, T):
    """One classical RK4 step of size h (s) from the state tuple s, whose slope k1 is given."""
    hh = 0.5 * h
    k2, x = _deriv_free(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], P, T)
    k3, x = _deriv_free(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], P, T)
    k4, x = _deriv_free(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), )


@njit(cache=True, fastmath=False)
def _deriv_free_call(u0, u1, u2, u3, P, T):
    """_deriv_free out of line: for the paths a run takes once (start, located stop), so that only
    the step loop carries inlined copies of the right-hand side (compile time)."""
    return _deriv_free(u0, u1, u2, u3, P, T)


@njit(cache=True, fastmath=False)
def _step_free_call(s, k1, h, P, T):
    """_step_free out of line, its slopes by _deriv_free_call (same arithmetic, same bits)."""
    hh = 0.5 * h
    k2, x = _deriv_free_call(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], P, T)
    k3, x = _deriv_free_call(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], P, T)
    k4, x = _deriv_free_call(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), )


@njit(cache=True, fastmath=False)
def rk4_step_free(y, h, p, tau):
    """One RK4 step of size h (s) from state y with the free right-hand side (returns a new array)."""
    P = (p[0], p[1], p[2], p[3], p[4],)
    T = (tau[0], tau[1],)
    s = (y[0], y[1], y[2], y[3],)
    k1, x = _deriv_free(s[0], s[1], s[2], s[3], P, T)
    sn = _step_free(s, k1, h, P, T)
    out = np.empty(4)
    out[0] = sn[0]
    out[1] = sn[1]
    out[2] = sn[2]
    out[3] = sn[3]
    return out


@njit(cache=True, fastmath=False)
def rhs_free(t, y, p, tau):
    """dy/dt of the free system (allocating; for scipy's solve_ivp and tests)."""
    dy = np.empty(4)
    aux = np.empty(3)
    eval_free(y, p, tau, dy, aux)
    return dy


@njit(cache=True, fastmath=False)
def _locate_free(k, s, k1, h, ga, gb, P, T, L, t_f):
    """Time tau in (0, h] at which stop constraint k reaches zero inside the step.

    Illinois (modified regula falsi) on g_k(RK4(s, tau)), bracketed by
    g_k(s) = ga > 0 and g_k(RK4(s, h)) = gb <= 0. Returns the smallest tau found
    with g_k <= 0, within 1e-14 s of the root.
    """
    a = 0.0
    b = h
    fa = ga
    fb = gb
    side = 0
    for _ in range(200):
        if b - a <= 1e-14:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (c > a and c < b):
            c = 0.5 * (a + b)
        sc = _step_free_call(s, k1, c, P, T)
        kc, xc = _deriv_free_call(sc[0], sc[1], sc[2], sc[3], P, T)
        fc = _constraints(sc, xc, L, t_f)[k]
        if fc <= 0.0:
            b = c
            fb = fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a = c
            fa = fc
            if side == 1:
                fb *= 0.5
            side = 1
    return b


@njit(cache=True, fastmath=False)
def run_free(y0, p, tau, t_f, stops, h, t_max, traj, y_end, out):
    """Integrate the free system from y0 with fixed RK4 step h (s) until a stop constraint fires.

    Parameters: p (PARAM_NAMES), tau joint torques (dyne*cm), t_f friction torque
    (dyne*cm; inf never slips), stops (STOPS layout, rad and cm), h and t_max (s),
    traj (rows x TRAJ_COLUMNS, or 0 rows for none). With the default event mode
    (stops[EVENT_MODE_INDEX] = 0) the stop is located inside the last step by
    root finding, not rounded to the grid; mode 1 ends on the last grid point
    inside the limits, mode 2 on the first grid point past them (as a program
    that checks its constraints only after each step would).

    The state, its slope and the constraint values live in registers (tuples):
    each step evaluates the right-hand side four times, the fourth also being
    the next step's first stage.

    Writes the final state to y_end and OUT_FIELDS to out; returns nothing.
    """
    P = (p[0], p[1], p[2], p[3], p[4],)
    T = (tau[0], tau[1],)
    L = (stops[0], stops[1], stops[2], stops[3], stops[4],)
    event_mode = int(stops[EVENT_MODE_INDEX])
    s = (y0[0], y0[1], y0[2], y0[3],)
    k1, x = _deriv_free_call(s[0], s[1], s[2], s[3], P, T)
    g = _constraints(s, x, L, t_f)
    x_start = x[1]
    y_start = x[2]
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, 0, 0.0, s, x)
        nrow = 1
    reason = 0
    for c in range(5):
        if g[c] <= 0.0:
            reason = c + 1
            break
    t_end = 0.0
    steps = 0
    if reason == 0:
        nmax = int(math.ceil(t_max / h))
        reason = 6
        for step in range(nmax):
            sn = _step_free(s, k1, h, P, T)
            k1n, xn = _deriv_free(sn[0], sn[1], sn[2], sn[3], P, T)
            gn = _constraints(sn, xn, L, t_f)
            if gn[0] > 0.0 and gn[1] > 0.0 and gn[2] > 0.0 and gn[3] > 0.0 and gn[4] > 0.0:
                s = sn
                k1 = k1n
                g = gn
                x = xn
                steps = step + 1
                t_end = steps * h
                if nrow < rows:
                    _record(traj, nrow, t_end, s, x)
                    nrow += 1
                continue
            # a constraint was crossed inside this step
            hit = -1
            best = h
            for c in range(5):
                if gn[c] <= 0.0:
                    tc = _locate_free(c, s, k1, h, g[c], gn[c], P, T, L, t_f)
                    if hit < 0 or tc < best:
                        best = tc
                        hit = c
            reason = hit + 1
            if event_mode == 1:
                # the last grid point still inside the limits
                t_end = step * h
                steps = step
                break
            if event_mode == 0 and best < h:
                sn = _step_free_call(s, k1, best, P, T)
                k1n, xn = _deriv_free_call(sn[0], sn[1], sn[2], sn[3], P, T)
            t_end = step * h + (best if event_mode == 0 else h)
            steps = step + 1
            s = sn
            x = xn
            if nrow < rows:
                _record(traj, nrow, t_end, s, x)
                nrow += 1
            break
    y_end[0] = s[0]
    y_end[1] = s[1]
    y_end[2] = s[2]
    y_end[3] = s[3]
    out[0] = reason
    out[1] = t_end
    out[2] = x_start
    out[3] = y_start
    out[4] = x[1]
    out[5] = x[2]
    out[6] = steps
    out[7] = nrow
    out[8] = x[0]


@njit(parallel=True, cache=True, fastmath=False)
def initial_states(xs_cm, ys_cm, ps, stops, y0s, status):
    """Rest states [q, 0] for many body positions at once, in parallel (numba prange).

    Row i puts the body at (xs_cm[i], ys_cm[i]) cm from the foot with the
    parameters ps[i] (PARAM_NAMES); the angles come from initial_angles, so
    row i equals the single-position state bit for bit. status[i] is an index
    into INIT_STATUS: 0 ok; 1 unreachable (no pose); 1 + j when theta_j starts
    outside its open interval (stops[2j - 2], stops[2j - 1]); 4 when the
    body starts at or below stops[4] (cm). The checks and their order
    are those of Model.initial_angles. Rows not ok are written as NaN.
    """
    for i in prange(xs_cm.shape[0]):
        q = initial_angles(xs_cm[i], ys_cm[i], ps[i])
        code = 0
        for j in range(2):
            if np.isnan(q[j]):
                code = 1
        if code == 0:
            for j in range(2):
                if code == 0 and not (stops[2 * j] < q[j] and q[j] < stops[2 * j + 1]):
                    code = 2 + j
        if code == 0 and not ys_cm[i] > stops[4]:
            code = 4
        status[i] = code
        for j in range(2):
            y0s[i, j] = q[j] if code == 0 else np.nan
            y0s[i, 2 + j] = 0.0 if code == 0 else np.nan


@njit(parallel=True, cache=True, fastmath=False)
def run_batch_free(y0s, ps, taus, t_fs, stops, h, t_max, y_ends, outs):
    """Many independent free runs in one call, in parallel over cases (numba prange).

    Row i of y0s (cases x N_STATE), ps (cases x len(PARAM_NAMES)), taus (cases x
    N_JOINTS, dyne*cm) and t_fs (cases, dyne*cm) is one case of run_free, with
    the shared stops, h and t_max (s); its final state goes to y_ends[i] and its
    OUT_FIELDS to outs[i]. Each case runs the single-run kernel itself, on its own
    buffers, so the results equal run_free's bit for bit whatever the thread count.
    Cases are dealt round-robin to 64 lanes (prange splits the lanes in
    contiguous blocks): neighbouring cases, which tend to take alike times, go to
    different threads.
    """
    n = y0s.shape[0]
    lanes = min(n, 64)
    traj = np.empty((0, 8))
    for lane in prange(lanes):
        for i in range(lane, n, lanes):
            run_free(y0s[i], ps[i], taus[i], t_fs[i], stops, h, t_max, traj, y_ends[i], outs[i])



@njit(cache=True, fastmath=False)
def _ytravel_free(T2, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out):
    """ytravel (mm) of one free run with T2 (dyne*cm) on every driven joint; OUT_FIELDS in out."""
    for j in range(2):
        tau[j] = 0.0
    tau[1] = T2
    run_free(y0, p, tau, t_f, stops, h, t_max, traj, y_end, out)
    return (out[5] - out[3]) * 10.0


@njit(cache=True, fastmath=False)
def tune_one_free(y0, p, t_f, stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_end, res):
    """The driven torque T2 (dyne*cm) that gives ytravel = 0 from the rest state y0 (free runs).

    Bracket: ytravel is evaluated at grid[0], grid[1], ... (increasing T2)
    until it changes sign or is exactly 0; no sign change on the whole grid
    gives status no_bracket and no T2. A run stopped at t = 0 (a constraint
    fails at the start, e.g. joint 3 slips at once) ends the scan, since every
    larger T2 stops at once too; that T2 is reported as T2_stops_at_start.

    Refine: Brent's method (inverse quadratic / secant steps safeguarded by
    bisection) on the bracket, until |ytravel| <= tol_mm (status ok) or the
    bracket is narrower than tol_T2 + 4 eps |T2|. A bracket closed to that
    width with |ytravel| > tol_mm is t2_tol when tol_T2 stopped it (converged on
    T2 only; that T2 is given), else jump: ytravel changes sign between two
    torques a few ulps apart, a discontinuity with no zero (no T2 is given).
    maxiter refinement runs give maxiter; a non-finite ytravel, nan.

    Writes TUNE_FIELDS to res (times s, lengths mm and cm as named, reasons as
    STOP_REASONS indices) and the final state of the run at T2 to y_end; the
    trailing OUT_FIELDS are that run's, exactly as run_free gives them
    (NaN when there is no T2: no_bracket, jump, maxiter, nan).
    """
    tau = np.zeros(2)
    traj = np.empty((0, 8))
    out = np.empty(9)
    for k in range(res.shape[0]):
        res[k] = np.nan
    for k in range(4):
        y_end[k] = np.nan
    ng = grid.shape[0]
    runs = 0
    changes = 0
    # -- scan upward for a sign change; a run stopped at t = 0 ends the scan --
    t_start_stop = np.nan
    ta = grid[0]
    fa = _ytravel_free(ta, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
    ra = out[0]
    runs += 1
    f_first = fa
    r_first = ra
    t_best = ta
    f_best = fa
    tb = ta
    fb = fa
    rb = ra
    bracket = False
    finite = math.isfinite(fa)
    moved = out[6] > 0.0
    if not moved:
        t_start_stop = ta
    exact = moved and fa == 0.0
    k = 1
    while moved and not exact and not bracket and k < ng:
        t = grid[k]
        f = _ytravel_free(t, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
        k += 1
        runs += 1
        if out[6] == 0.0:
            t_start_stop = t
            break
        tb = t
        fb = f
        rb = out[0]
        if not math.isfinite(fb):
            finite = False
        elif not math.isfinite(f_best) or abs(fb) < abs(f_best):
            t_best = tb
            f_best = fb
        if rb != ra:
            changes += 1
        if fb == 0.0:
            exact = True
            ta = tb
            fa = fb
            ra = rb
        elif (fa < 0.0 and fb > 0.0) or (fa > 0.0 and fb < 0.0):
            bracket = True
        else:
            ta = tb
            fa = fb
            ra = rb
    status = 1
    iters = 0
    lo_t = grid[0]
    lo_f = f_first
    lo_r = r_first
    hi_t = tb
    hi_f = fb
    hi_r = rb
    t2 = np.nan
    if exact:
        status = 0
        t2 = ta
        lo_t = ta
        lo_f = fa
        lo_r = ra
        hi_t = ta
        hi_f = fa
        hi_r = ra
    elif bracket:
        # Brent: b best so far, c the contrapoint (f(b), f(c) of opposite sign), a the previous b
        a = ta
        b = tb
        c = ta
        fc = fa
        rc = ra
        d = b - a
        e = d
        status = 4
        while True:
            if (fb > 0.0) == (fc > 0.0):
                c = a
                fc = fa
                rc = ra
                d = b - a
                e = d
            if abs(fc) < abs(fb):
                a = b
                fa = fb
                ra = rb
                b = c
                fb = fc
                rb = rc
                c = a
                fc = fa
                rc = ra
            tol1 = 4.440892098500626e-16 * abs(b) + 0.5 * tol_T2
            m = 0.5 * (c - b)
            if not math.isfinite(fb):
                status = 5
                break
            if abs(fb) <= tol_mm:
                status = 0
                break
            if abs(m) <= tol1:
                if abs(m) <= 4.440892098500626e-16 * abs(b):
                    status = 2
                else:
                    status = 3
                break
            if iters >= maxiter:
                status = 4
                break
            if abs(e) >= tol1 and abs(fa) > abs(fb):
                s = fb / fa
                if a == c:
                    pp = 2.0 * m * s
                    qq = 1.0 - s
                else:
                    qa = fa / fc
                    rr = fb / fc
                    pp = s * (2.0 * m * qa * (qa - rr) - (b - a) * (rr - 1.0))
                    qq = (qa - 1.0) * (rr - 1.0) * (s - 1.0)
                if pp > 0.0:
                    qq = -qq
                else:
                    pp = -pp
                if 2.0 * pp < min(3.0 * m * qq - abs(tol1 * qq), abs(e * qq)):
                    e = d
                    d = pp / qq
                else:
                    d = m
                    e = m
            else:
                d = m
                e = m
            a = b
            fa = fb
            ra = rb
            if abs(d) > tol1:
                b = b + d
            elif m > 0.0:
                b = b + tol1
            else:
                b = b - tol1
            fb = _ytravel_free(b, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
            rb = out[0]
            runs += 1
            iters += 1
            if math.isfinite(fb) and abs(fb) < abs(f_best):
                t_best = b
                f_best = fb
        if b < c:
            lo_t = b
            lo_f = fb
            lo_r = rb
            hi_t = c
            hi_f = fc
            hi_r = rc
        else:
            lo_t = c
            lo_f = fc
            lo_r = rc
            hi_t = b
            hi_f = fb
            hi_r = rb
        if status == 0 or status == 3:
            t2 = b
    elif not finite:
        status = 5
    if not moved:
        t_best = np.nan
        f_best = np.nan
        lo_t = np.nan
        lo_f = np.nan
        lo_r = np.nan
        hi_t = np.nan
        hi_f = np.nan
        hi_r = np.nan
    res[0] = status
    res[1] = t2
    res[2] = lo_t
    res[3] = hi_t
    res[4] = lo_f
    res[5] = hi_f
    res[6] = lo_r
    res[7] = hi_r
    res[8] = t_best
    res[9] = f_best
    res[10] = t_start_stop
    res[11] = runs
    res[12] = iters
    res[13] = changes
    if math.isnan(t2):
        for k in range(4):
            y_end[k] = np.nan
    else:
        _ytravel_free(t2, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
        res[11] = runs + 1
        for k in range(9):
            res[14 + k] = out[k]


@njit(parallel=True, cache=True, fastmath=False)
def tune_free(y0s, ps, t_fs, stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results):
    """tune_one_free for many positions at once, in parallel over rows (numba prange).

    Row i: rest state y0s[i], parameters ps[i], friction torque t_fs[i]
    (dyne*cm); shared stops, h and t_max (s), the T2 scan grid (dyne*cm,
    increasing) and tolerances tol_mm (ytravel, mm) and tol_T2 (dyne*cm).
    TUNE_FIELDS go to results[i], the final state at T2 to y_ends[i]; each row
    is computed on its own, so the results do not depend on the thread count.
    Rows are dealt round-robin to 64 lanes, as in the batch kernels.
    """
    n = y0s.shape[0]
    lanes = min(n, 64)
    for lane in prange(lanes):
        for i in range(lane, n, lanes):
            tune_one_free(
                y0s[i], ps[i], t_fs[i], stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends[i], results[i])

"""Two-link hind leg: tibia + femur, body mass at the femur's end -- numba kernels.
GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.

Spec:      derive/models/two_link.toml
Template:  derive/templates/model.py.jinja (+ util.jinja)
Inputs:    sha256 f1dd589cc2aa8ccd96fa7e626e20fe2b9a7a30676387cc9ecef208033363ef49 (spec, templates, derive/*.py, sympy 1.14.0)
Source:    Mallysetty 1992, ch. 2 (parameters), ch. 4 (model), ch. 6 (constraints), A.1 (initial angles)

Units are cgs: lengths cm, masses g, time s, angles rad, torques dyne*cm
(g*cm^2/s^2), energy erg.

State y (length 4): [theta1, theta2, dtheta1, dtheta2]
Parameters p: [l1_cm, l2_cm, m1_g, m2_g, g_cm_s2]
Torques tau (length 2): applied torque on each joint's coordinate.
Stop constraints (STOP_REASONS[1:]): theta1_min, theta1_max, theta2_min, theta2_max, body_height.
"""

import math

import numpy as np
from numba import njit

MODEL = 'two-link'
TITLE = "Two-link hind leg: tibia + femur, body mass at the femur's end"
SPEC_PATH = 'derive/models/two_link.toml'
SPEC_SHA256 = 'b9f0c4bc4a7d99f278c26d858fc5f3e97c80406db038f8dffcf3069e6f47466c'
INPUTS_SHA256 = 'f1dd589cc2aa8ccd96fa7e626e20fe2b9a7a30676387cc9ecef208033363ef49'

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

#: stop limits: [low, high] of each joint angle (rad; -inf/inf: none), then the body's minimum height (cm)
STOPS = np.array((0.0, 3.141592653589793, 0.6981317007977318, 2.443460952792061, 0.0))
STOP_REASONS = ('none', 'theta1_min', 'theta1_max', 'theta2_min', 'theta2_max', 'body_height', 'max_time')
RUN_MODES = ('free',)
#: the fields run_*() writes to `out`
OUT_FIELDS = ("reason", "t_end_s", "x_start_cm", "y_start_cm", "x_end_cm", "y_end_cm", "steps", "rows", "hold_torque_end")
#: the columns run_*() writes to `traj`
TRAJ_COLUMNS = ('t_s', 'theta1', 'theta2', 'dtheta1', 'dtheta2', 'body_x_cm', 'body_y_cm', 'hold_torque')
N_AUX = 3
N_CON = 5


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


@njit(cache=True, fastmath=False)
def eval_free(y, p, tau, dy, aux):
    """All joints free: dy = f(y) for torques tau; aux = [0, body x (cm), body y (cm)]."""
    # ops: 5 add, 26 mul, 4 pow, 8 sub; solve: 2 div, 5 mul, 1 pow, 3 sub
    l1 = p[0]
    l2 = p[1]
    m1 = p[2]
    m2 = p[3]
    g = p[4]
    T1 = tau[0]
    T2 = tau[1]
    dtheta1 = y[2]
    dtheta2 = y[3]
    s1 = math.sin(y[0])
    c1 = math.cos(y[0])
    s2 = math.sin(y[1])
    c2 = math.cos(y[1])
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
    aux[1] = x5 - x8
    aux[2] = l1*s1 - l2*s12
    z0 = 1.0/(M00)
    z1 = (-M01*b0*z0 + b1)/(-M01*M01*z0 + M11)
    dy[2] = z0*(-M01*z1 + b0)
    dy[3] = z1
    dy[0] = y[2]
    dy[1] = y[3]
    aux[0] = 0.0


@njit(cache=True, fastmath=False)
def constraints(y, aux, stops, t_f, out):
    """Stop-constraint values (a run stops when one reaches <= 0), in STOP_REASONS[1:] order."""
    out[0] = y[0] - stops[0]
    out[1] = stops[1] - y[0]
    out[2] = y[1] - stops[2]
    out[3] = stops[3] - y[1]
    out[4] = aux[2] - stops[4]


@njit(cache=True, fastmath=False)
def _record(traj, row, t, y, aux):
    traj[row, 0] = t
    for i in range(4):
        traj[row, 1 + i] = y[i]
    traj[row, 5] = aux[1]
    traj[row, 6] = aux[2]
    traj[row, 7] = aux[0]


@njit(cache=True, fastmath=False)
def _rk4_free(y, k1, h, p, tau, out, k2, k3, k4, tmp, aux):
    """One classical RK4 step of size h (s) from y, whose slope k1 is given; result in out."""
    hh = 0.5 * h
    for i in range(4):
        tmp[i] = y[i] + hh * k1[i]
    eval_free(tmp, p, tau, k2, aux)
    for i in range(4):
        tmp[i] = y[i] + hh * k2[i]
    eval_free(tmp, p, tau, k3, aux)
    for i in range(4):
        tmp[i] = y[i] + h * k3[i]
    eval_free(tmp, p, tau, k4, aux)
    h6 = h / 6.0
    for i in range(4):
        out[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, fastmath=False)
def rk4_step_free(y, h, p, tau):
    """One RK4 step of size h (s) from state y with the free right-hand side."""
    k1 = np.empty(4)
    aux = np.empty(3)
    eval_free(y, p, tau, k1, aux)
    out = np.empty(4)
    _rk4_free(y, k1, h, p, tau, out, np.empty(4), np.empty(4),
        np.empty(4), np.empty(4), aux)
    return out


@njit(cache=True, fastmath=False)
def rhs_free(t, y, p, tau):
    """dy/dt of the free system (allocating; for scipy's solve_ivp and tests)."""
    dy = np.empty(4)
    aux = np.empty(3)
    eval_free(y, p, tau, dy, aux)
    return dy


@njit(cache=True, fastmath=False)
def _locate_free(k, y, k1, h, ga, gb, p, tau, t_f, stops, ytmp, k2, k3, k4, tmp, aux, g):
    """Time tau in (0, h] at which stop constraint k reaches zero inside the step.

    Illinois (modified regula falsi) on g_k(RK4(y, tau)), bracketed by
    g_k(y) = ga > 0 and g_k(RK4(y, h)) = gb <= 0. Returns the smallest tau found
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
        _rk4_free(y, k1, c, p, tau, ytmp, k2, k3, k4, tmp, aux)
        eval_free(ytmp, p, tau, k2, aux)
        constraints(ytmp, aux, stops, t_f, g)
        fc = g[k]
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
    traj (rows x TRAJ_COLUMNS, or 0 rows for none). The stop is located inside
    the last step by root finding, not rounded to the grid.

    Writes the final state to y_end and OUT_FIELDS to out; returns nothing.
    """
    k1 = np.empty(4)
    k1n = np.empty(4)
    k2 = np.empty(4)
    k3 = np.empty(4)
    k4 = np.empty(4)
    tmp = np.empty(4)
    y = y0.copy()
    yn = np.empty(4)
    ytmp = np.empty(4)
    aux = np.empty(3)
    auxn = np.empty(3)
    auxt = np.empty(3)
    g = np.empty(5)
    gn = np.empty(5)
    gt = np.empty(5)
    eval_free(y, p, tau, k1, aux)
    constraints(y, aux, stops, t_f, g)
    x_start = aux[1]
    y_start = aux[2]
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, 0, 0.0, y, aux)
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
            _rk4_free(y, k1, h, p, tau, yn, k2, k3, k4, tmp, auxt)
            eval_free(yn, p, tau, k1n, auxn)
            constraints(yn, auxn, stops, t_f, gn)
            hit = -1
            best = h
            for c in range(5):
                if gn[c] <= 0.0:
                    tc = _locate_free(c, y, k1, h, g[c], gn[c], p, tau, t_f, stops,
                                          ytmp, k2, k3, k4, tmp, auxt, gt)
                    if hit < 0 or tc < best:
                        best = tc
                        hit = c
            if hit >= 0:
                if best < h:
                    _rk4_free(y, k1, best, p, tau, yn, k2, k3, k4, tmp, auxt)
                    eval_free(yn, p, tau, k1n, auxn)
                t_end = step * h + best
                reason = hit + 1
                steps = step + 1
                y, yn = yn, y
                aux, auxn = auxn, aux
                if nrow < rows:
                    _record(traj, nrow, t_end, y, aux)
                    nrow += 1
                break
            y, yn = yn, y
            k1, k1n = k1n, k1
            g, gn = gn, g
            aux, auxn = auxn, aux
            steps = step + 1
            t_end = steps * h
            if nrow < rows:
                _record(traj, nrow, t_end, y, aux)
                nrow += 1
    for i in range(4):
        y_end[i] = y[i]
    out[0] = reason
    out[1] = t_end
    out[2] = x_start
    out[3] = y_start
    out[4] = aux[1]
    out[5] = aux[2]
    out[6] = steps
    out[7] = nrow
    out[8] = aux[0]

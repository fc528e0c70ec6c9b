"""Three-link hind leg with the mass placement of the thesis's printed coefficients -- numba kernels.
GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.

Spec:      derive/models/three_link_printed.toml
Template:  derive/templates/model.py.jinja (+ util.jinja)
Inputs:    sha256 e2bd893a300f07f718cf78c761ca6443263d61beba06d8c13c82010b039ddc78 (spec, templates, derive generator modules, sympy 1.14.0)
Source:    Mallysetty 1992, eq. 5.11-5.13 as printed (K1 5.3 and P1 5.4 inconsistent with ch. 5.1)

Units are cgs: lengths cm, masses g, time s, angles rad, torques dyne*cm
(g*cm^2/s^2), energy erg.

State y (length 6): [theta1, theta2, theta3, dtheta1, dtheta2, dtheta3]
Parameters p: [l1_cm, l2_cm, l3_cm, m1_g, m2_g, m3_g, g_cm_s2]
Torques tau (length 3): applied torque on each joint's coordinate.
Stop constraints (STOP_REASONS[1:]): theta1_min, theta1_max, theta2_min, theta2_max, theta3_min, theta3_max, body_height, joint3_slip, joint3_slip.
Batch kernels (initial_states, run_batch_*, tune_*) loop over cases with numba
prange, each case running the single-case kernel on its own buffers.
"""

import math

import numpy as np
from numba import njit, prange

MODEL = 'three-link-printed'
TITLE = "Three-link hind leg with the mass placement of the thesis's printed coefficients"
SPEC_PATH = 'derive/models/three_link_printed.toml'
SPEC_SHA256 = '4fb51889f953a9fac03014170e3a9a222ccad04a56d6ea12d8b2e80799b578c5'
INPUTS_SHA256 = 'e2bd893a300f07f718cf78c761ca6443263d61beba06d8c13c82010b039ddc78'

N_JOINTS = 3
N_STATE = 6
JOINT_NAMES = ('foot', 'knee', 'coxa')
COORDINATES = ('theta1', 'theta2', 'theta3')
JOINT_MODES = ('free', 'driven', 'friction')
LINK_NAMES = ('tibia', 'femur', 'body')
MASS_NAMES = ('tibia', 'femur', 'body')
#: joints driven by a constant torque
DRIVEN_JOINTS = (1,)
#: joint held by Coulomb friction (-1: none) and its default t_f (dyne*cm)
FRICTION_JOINT = 2
FRICTION_DEFAULT = 10.0

PARAM_NAMES = ('l1_cm', 'l2_cm', 'l3_cm', 'm1_g', 'm2_g', 'm3_g', 'g_cm_s2')
PARAM_DOCS = ('length of link 1 (tibia), cm', 'length of link 2 (femur), cm', 'length of link 3 (body), cm', 'point mass 1 (tibia), g', 'point mass 2 (femur), g', 'point mass 3 (body), g', 'gravitational acceleration, cm/s^2')
DEFAULT_PARAMS = np.array((1.04, 1.19, 0.22, 0.01, 0.01, 1.1, 981.0))

#: stop settings: [low, high] of each joint angle (rad; -inf/inf: none), the body's minimum
#: height (cm), then the event mode (0: stop located inside the step, 1: last grid point
#: inside the limits, 2: first grid point past them)
STOPS = np.array((0.0, 3.141592653589793, 0.0, 3.141592653589793, -math.inf, math.inf, 0.0, 0.0))
EVENT_MODE_INDEX = 7
EVENT_MODES = ("located", "grid_before", "grid_after")
STOP_REASONS = ('none', 'theta1_min', 'theta1_max', 'theta2_min', 'theta2_max', 'theta3_min', 'theta3_max', 'body_height', 'joint3_slip', 'joint3_slip', 'max_time')
RUN_MODES = ('free', 'locked')
#: the fields run_*() writes to `out`
OUT_FIELDS = ("reason", "t_end_s", "x_start_cm", "y_start_cm", "x_end_cm", "y_end_cm", "steps", "rows", "hold_torque_end")
#: the columns run_*() writes to `traj`
TRAJ_COLUMNS = ('t_s', 'theta1', 'theta2', 'theta3', 'dtheta1', 'dtheta2', 'dtheta3', 'body_x_cm', 'body_y_cm', 'hold_torque')
N_AUX = 3
N_CON = 9
#: status codes of initial_states(): why a body position gives no starting pose
INIT_STATUS = ("ok", "unreachable", "theta1_limit", "theta2_limit", "theta3_limit", "below_ground")
#: status codes of tune_*(): ok (|ytravel| <= tol), no_bracket (no sign change on the grid),
#: jump (ytravel changes sign between torques a few ulps apart: no zero), t2_tol (converged
#: on T2 only), maxiter, nan (a run gave a non-finite ytravel)
TUNE_STATUS = ("ok", "no_bracket", "jump", "t2_tol", "maxiter", "nan")
#: the fields tune_*() writes per position, then OUT_FIELDS of the run at T2
TUNE_FIELDS = ("status", "T2", "T2_lo", "T2_hi", "ytravel_lo_mm", "ytravel_hi_mm", "reason_lo", "reason_hi", "T2_closest", "ytravel_closest_mm", "T2_stops_at_start", "runs", "iterations", "scan_reason_changes") + OUT_FIELDS


@njit(cache=True, fastmath=False)
def mass_matrix(q, p):
    """Mass matrix M(q), g*cm^2."""
    # ops: 9 add, 2 div, 18 mul, 1 neg, 3 pow, 5 sub
    M = np.empty((3, 3))
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    m1 = p[3]
    m2 = p[4]
    m3 = p[5]
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s3 = math.sin(q[2])
    c3 = math.cos(q[2])
    c23 = c2*c3 - s2*s3
    x0 = l1*l1
    x1 = c2*l1*l2
    x2 = m2*x1
    x3 = m3*x1
    x4 = l3*m3
    x5 = c23*l1*x4
    x6 = l2*l2
    x7 = l3*l3*m3
    x8 = c3*l2*x4
    x9 = (0.25)*m2*x6 + m3*x6 + x7 + 2.0*x8
    x10 = -x5
    x11 = x7 + x8
    M[0, 0] = m1*x0 + m2*x0 + m3*x0 - x2 - 2.0*x3 - 2.0*x5 + x9
    M[0, 1] = x10 - 0.5*x2 - x3 + x9
    M[0, 2] = x10 + x11
    M[1, 1] = x9
    M[1, 2] = x11
    M[2, 2] = x7
    M[1, 0] = M[0, 1]
    M[2, 0] = M[0, 2]
    M[2, 1] = M[1, 2]
    return M


@njit(cache=True, fastmath=False)
def velocity_terms(q, qd, p):
    """Velocity-product (Coriolis/centrifugal) terms C(q, qdot), dyne*cm."""
    # ops: 10 add, 2 div, 36 mul, 1 neg, 3 pow, 9 sub
    C = np.empty(3)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    m2 = p[4]
    m3 = p[5]
    dtheta1 = qd[0]
    dtheta2 = qd[1]
    dtheta3 = qd[2]
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s3 = math.sin(q[2])
    c3 = math.cos(q[2])
    s23 = s2*c3 + c2*s3
    x0 = l2*s2
    x1 = l1*m2*x0
    x2 = dtheta1*dtheta2
    x3 = dtheta2*dtheta2
    x4 = l1*m3
    x5 = x3*x4
    x6 = l3*s23
    x7 = dtheta3*dtheta3
    x8 = x4*x6
    x9 = 2.0*x2
    x10 = 2.0*dtheta3
    x11 = x10*x8
    x12 = l2*l3*m3*s3
    x13 = x10*x12
    x14 = dtheta1*x13
    x15 = dtheta2*x13
    x16 = x12*x7
    x17 = dtheta1*dtheta1
    x18 = x0*x17
    x19 = x17*x8
    C[0] = dtheta1*x11 + dtheta2*x11 + x0*x4*x9 + x0*x5 + x1*x2 + (0.5)*x1*x3 - x14 - x15 - x16 + x5*x6 + x7*x8 + x8*x9
    C[1] = -0.5*l1*m2*x18 - x14 - x15 - x16 - x18*x4 - x19
    C[2] = x12*x17 + x12*x3 + x12*x9 - x19
    return C


@njit(cache=True, fastmath=False)
def gravity_terms(q, p):
    """Gravity terms G(q) = dP/dq, dyne*cm."""
    # ops: 3 add, 2 div, 12 mul, 2 neg, 4 sub
    G = np.empty(3)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    m1 = p[3]
    m2 = p[4]
    m3 = p[5]
    g = p[6]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s3 = math.sin(q[2])
    c3 = math.cos(q[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    c123 = c12*c3 - s12*s3
    x0 = g*m2
    x1 = c1*l1
    x2 = g*m3
    x3 = c12*l2
    x4 = (0.5)*x0*x3
    x5 = x2*x3
    x6 = c123*l3*x2
    x7 = -x6
    G[0] = (0.5)*g*m1*x1 + x0*x1 + x1*x2 - x4 - x5 + x7
    G[1] = -x4 - x5 - x6
    G[2] = x7
    return G


@njit(cache=True, fastmath=False)
def energy(y, p):
    """Total energy K + P of state y, erg (g*cm^2/s^2)."""
    # ops: 22 add, 7 div, 49 mul, 6 pow, 10 sub
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    m1 = p[3]
    m2 = p[4]
    m3 = p[5]
    g = p[6]
    dtheta1 = y[3]
    dtheta2 = y[4]
    dtheta3 = y[5]
    s1 = math.sin(y[0])
    c1 = math.cos(y[0])
    s2 = math.sin(y[1])
    c2 = math.cos(y[1])
    s3 = math.sin(y[2])
    c3 = math.cos(y[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    c23 = c2*c3 - s2*s3
    s123 = s12*c3 + c12*s3
    x0 = dtheta1*dtheta1
    x1 = l1*l1*x0
    x2 = (0.5)*m1
    x3 = l1*s1
    x4 = l2*s12
    x5 = l2*l2
    x6 = dtheta1*dtheta2
    x7 = x5*x6
    x8 = c2*l2
    x9 = l1*x6
    x10 = x8*x9
    x11 = x0*x5
    x12 = dtheta2*dtheta2
    x13 = x12*x5
    x14 = l1*x0
    x15 = x14*x8
    x16 = l3*l3
    x17 = 2.0*x16
    x18 = dtheta3*x17
    x19 = 2.0*l3
    x20 = c23*x19
    x21 = dtheta1*dtheta3
    x22 = c3*l2
    x23 = x19*x22
    E = g*(m2*(x3 - 0.5*x4) + m3*(l1*s1 - l3*s123 - x4) + x2*x3) + (0.5)*m2*(x1 - x10 + (0.25)*x11 + (0.25)*x13 - x15 + (0.5)*x7) + (0.5)*m3*(dtheta1*x18 + dtheta2*dtheta3*x23 + dtheta2*x18 + dtheta3*dtheta3*x16 - l1*x20*x21 + 4.0*l3*x22*x6 + x0*x16 + x0*x23 + x1 - 2.0*x10 + x11 + x12*x16 + x12*x23 + x13 - x14*x20 - 2.0*x15 + x17*x6 - x20*x9 + x21*x23 + 2.0*x7) + x1*x2
    return E


@njit(cache=True, fastmath=False)
def body_position(q, p):
    """Body centre of mass (x, y) relative to the foot, cm."""
    # ops: 6 mul, 4 sub
    out = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s3 = math.sin(q[2])
    c3 = math.cos(q[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    out[0] = c1*l1 - c12*l2 - c123*l3
    out[1] = l1*s1 - l2*s12 - l3*s123
    return out


@njit(cache=True, fastmath=False)
def body_velocity(y, p):
    """Body centre-of-mass velocity (vx, vy) of state y, cm/s (thesis A.5)."""
    # ops: 4 add, 12 mul, 4 sub
    out = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    dtheta1 = y[3]
    dtheta2 = y[4]
    dtheta3 = y[5]
    s1 = math.sin(y[0])
    c1 = math.cos(y[0])
    s2 = math.sin(y[1])
    c2 = math.cos(y[1])
    s3 = math.sin(y[2])
    c3 = math.cos(y[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    x0 = l3*s123
    x1 = l2*s12 + x0
    x2 = c123*l3
    x3 = c12*l2 + x2
    out[0] = dtheta1*(-l1*s1 + x1) + dtheta2*x1 + dtheta3*x0
    out[1] = dtheta1*(c1*l1 - x3) - dtheta2*x3 - dtheta3*x2
    return out


@njit(cache=True, fastmath=False)
def joint_positions(q, p):
    """Foot, then the end of each link: array (n+1, 2), cm."""
    # ops: 8 mul, 6 sub
    out = np.zeros((4, 2))
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    s1 = math.sin(q[0])
    c1 = math.cos(q[0])
    s2 = math.sin(q[1])
    c2 = math.cos(q[1])
    s3 = math.sin(q[2])
    c3 = math.cos(q[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    x0 = c1*l1
    x1 = l1*s1
    x2 = c12*l2
    x3 = l2*s12
    out[1, 0] = x0
    out[1, 1] = x1
    out[2, 0] = x0 - x2
    out[2, 1] = x1 - x3
    out[3, 0] = c1*l1 - c123*l3 - x2
    out[3, 1] = l1*s1 - l3*s123 - x3
    return out


@njit(cache=True, fastmath=False)
def initial_angles(x_cm, y_cm, p):
    """Joint angles (rad, wrapped to (-pi, pi]) with the body at (x_cm, y_cm) from the foot
    (thesis A.1/A.2); all NaN when the pose does not exist (foot-hip distance d
    outside [|l1 - l2|, l1 + l2])."""
    # ops: 2 acos, 4 add, 1 atan2, 4 div, 3 mul, 1 neg, 6 pow, 5 sub
    q = np.full(3, np.nan)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    x_b = x_cm
    y_b = y_cm
    x0 = -l3 + math.sqrt(x_b*x_b + y_b*y_b)
    x1 = l1*l1
    x2 = l2*l2
    x3 = x0*x0
    x4 = (0.5)/l1
    x5 = math.acos(x4*(x1 - x2 + x3)/x0)
    x6 = math.acos(x4*(x1 + x2 - x3)/l2)
    d = x0
    a0 = x5 + math.atan2(y_b, x_b)
    a1 = x6
    a2 = -x5 - x6 - math.pi
    if not (d > 0.0 and d <= l1 + l2 and d >= abs(l1 - l2)):
        return q
    q[0] = math.atan2(math.sin(a0), math.cos(a0))
    q[1] = math.atan2(math.sin(a1), math.cos(a1))
    q[2] = math.atan2(math.sin(a2), math.cos(a2))
    return q


@njit(cache=True, fastmath=False, inline='always')
def _deriv_free(u0, u1, u2, u3, u4, u5, P, T):
    """All joints free. Returns (dy, aux): dy/dt of the state (u0.. angles rad, then rates rad/s)
    and aux = (0, body x (cm), body y (cm)); P parameters, T joint torques (dyne*cm), as tuples."""
    # ops: 25 add, 6 div, 87 mul, 1 neg, 6 pow, 24 sub; solve: 3 div, 15 mul, 3 pow, 11 sub
    l1 = P[0]
    l2 = P[1]
    l3 = P[2]
    m1 = P[3]
    m2 = P[4]
    m3 = P[5]
    g = P[6]
    T1 = T[0]
    T2 = T[1]
    T3 = T[2]
    dtheta1 = u3
    dtheta2 = u4
    dtheta3 = u5
    s1 = math.sin(u0)
    c1 = math.cos(u0)
    s2 = math.sin(u1)
    c2 = math.cos(u1)
    s3 = math.sin(u2)
    c3 = math.cos(u2)
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s23 = s2*c3 + c2*s3
    c23 = c2*c3 - s2*s3
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    x0 = l1*l1
    x1 = l1*l2
    x2 = c2*x1
    x3 = m2*x2
    x4 = m3*x2
    x5 = l3*m3
    x6 = l1*x5
    x7 = c23*x6
    x8 = l2*l2
    x9 = l3*l3*m3
    x10 = l2*x5
    x11 = c3*x10
    x12 = (0.25)*m2*x8 + m3*x8 + 2.0*x11 + x9
    x13 = -x7
    x14 = x11 + x9
    x15 = c1*l1
    x16 = g*m2
    x17 = g*m3
    x18 = s2*x1
    x19 = m2*x18
    x20 = dtheta1*dtheta2
    x21 = dtheta2*dtheta2
    x22 = m3*x18
    x23 = s23*x6
    x24 = dtheta3*dtheta3
    x25 = 2.0*x20
    x26 = 2.0*dtheta3
    x27 = x23*x26
    x28 = (0.5)*x19
    x29 = c12*l2
    x30 = dtheta1*dtheta1
    x31 = s3*x10
    x32 = x26*x31
    x33 = c123*l3
    x34 = x17*x33 + x23*x30
    M00 = m1*x0 + m2*x0 + m3*x0 + x12 - x3 - 2.0*x4 - 2.0*x7
    M01 = x12 + x13 - 0.5*x3 - x4
    M02 = x13 + x14
    M11 = x12
    M12 = x14
    M22 = x9
    b0 = T1 + (0.5)*c12*g*l2*m2 + c12*g*l2*m3 + c123*g*l3*m3 + 2.0*dtheta1*dtheta3*l2*l3*m3*s3 - dtheta1*x27 + 2.0*dtheta2*dtheta3*l2*l3*m3*s3 - dtheta2*x27 - 0.5*g*m1*x15 + l2*l3*m3*s3*x24 - x15*x16 - x15*x17 - x19*x20 - x21*x22 - x21*x23 - x21*x28 - x22*x25 - x23*x24 - x23*x25
    b1 = T2 + dtheta1*x32 + dtheta2*x32 + (0.5)*x16*x29 + x17*x29 + x22*x30 + x24*x31 + x28*x30 + x34
    b2 = T3 - x21*x31 - x25*x31 - x30*x31 + x34
    bx = c1*l1 - x29 - x33
    by = l1*s1 - l2*s12 - l3*s123
    z0 = 1.0/(M00)
    z1 = M01*z0
    z2 = -M02*z1 + M12
    z3 = 1.0/((-M01*M01*z0 + M11))
    z4 = b0*z1
    z5 = (-M02*b0*z0 + b2 - z2*z3*(b1 - z4))/(-M02*M02*z0 + M22 - z2*z2*z3)
    z6 = z3*(b1 - z2*z5 - z4)
    a0 = z0*(-M01*z6 - M02*z5 + b0)
    a1 = z6
    a2 = z5
    return (u3, u4, u5, a0, a1, a2), (0.0, bx, by)


@njit(cache=True, fastmath=False, inline='always')
def _deriv_locked(u0, u1, u2, u3, u4, u5, P, T):
    """Joint 3 locked (its rate must be 0). Returns (dy, aux): dy/dt of the state and
    aux = (torque needed to hold joint 3 (dyne*cm, thesis A.4), body x (cm), body y (cm))."""
    # ops: 20 add, 6 div, 69 mul, 1 neg, 5 pow, 20 sub; solve: 2 div, 5 mul, 1 pow, 3 sub
    l1 = P[0]
    l2 = P[1]
    l3 = P[2]
    m1 = P[3]
    m2 = P[4]
    m3 = P[5]
    g = P[6]
    T1 = T[0]
    T2 = T[1]
    T3 = T[2]
    dtheta1 = u3
    dtheta2 = u4
    s1 = math.sin(u0)
    c1 = math.cos(u0)
    s2 = math.sin(u1)
    c2 = math.cos(u1)
    s3 = math.sin(u2)
    c3 = math.cos(u2)
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s23 = s2*c3 + c2*s3
    c23 = c2*c3 - s2*s3
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    x0 = l1*l1
    x1 = l1*l2
    x2 = c2*x1
    x3 = m2*x2
    x4 = m3*x2
    x5 = l3*m3
    x6 = l1*x5
    x7 = c23*x6
    x8 = l2*l2
    x9 = l3*l3*m3
    x10 = c3*l2*x5
    x11 = (0.25)*m2*x8 + m3*x8 + 2.0*x10 + x9
    x12 = -x7
    x13 = c1*l1
    x14 = g*m2
    x15 = g*m3
    x16 = c123*l3
    x17 = x15*x16
    x18 = s2*x1
    x19 = m2*x18
    x20 = dtheta1*dtheta2
    x21 = dtheta2*dtheta2
    x22 = m3*x18
    x23 = s23*x6
    x24 = 2.0*x20
    x25 = (0.5)*x19
    x26 = c12*l2
    x27 = dtheta1*dtheta1
    x28 = x17 + x23*x27
    x29 = x10 + x9
    M00 = m1*x0 + m2*x0 + m3*x0 + x11 - x3 - 2.0*x4 - 2.0*x7
    M01 = x11 + x12 - 0.5*x3 - x4
    M11 = x11
    b0 = T1 + (0.5)*c12*g*l2*m2 + c12*g*l2*m3 - 0.5*g*m1*x13 - x13*x14 - x13*x15 + x17 - x19*x20 - x21*x22 - x21*x23 - x21*x25 - x22*x24 - x23*x24
    b1 = T2 + (0.5)*x14*x26 + x15*x26 + x22*x27 + x25*x27 + x28
    Mj0 = x12 + x29
    Mj1 = x29
    hj = -T3 + 2.0*dtheta1*dtheta2*l2*l3*m3*s3 + l2*l3*m3*s3*x21 + l2*l3*m3*s3*x27 - x28
    bx = c1*l1 - x16 - x26
    by = l1*s1 - l2*s12 - l3*s123
    z0 = 1.0/(M00)
    z1 = (-M01*b0*z0 + b1)/(-M01*M01*z0 + M11)
    a0 = z0*(-M01*z1 + b0)
    a1 = z1
    hold = Mj0*a0 + Mj1*a1 + hj
    return (u3, u4, 0.0, a0, a1, 0.0), (hold, bx, by)


@njit(cache=True, fastmath=False, inline='always')
def _constraints(s, x, L, t_f):
    """Stop-constraint values for state tuple s, aux tuple x, limits L (a run stops when one is <= 0)."""
    return (s[0] - L[0], L[1] - s[0], s[1] - L[2], L[3] - s[1], s[2] - L[4], L[5] - s[2], x[2] - L[6], t_f - x[0], t_f + x[0],)


@njit(cache=True, fastmath=False)
def constraints(y, aux, stops, t_f, out):
    """Stop-constraint values (a run stops when one reaches <= 0), in STOP_REASONS[1:] order."""
    g = _constraints((y[0], y[1], y[2], y[3], y[4], y[5],), (aux[0], aux[1], aux[2]), (stops[0], stops[1], stops[2], stops[3], stops[4], stops[5], stops[6],), t_f)
    for c in range(9):
        out[c] = g[c]


@njit(cache=True, fastmath=False, inline='always')
def _record(traj, row, t, s, x):
    traj[row, 0] = t
    traj[row, 1] = s[0]
    traj[row, 2] = s[1]
    traj[row, 3] = s[2]
    traj[row, 4] = s[3]
    traj[row, 5] = s[4]
    traj[row, 6] = s[5]
    traj[row, 7] = x[1]
    traj[row, 8] = x[2]
    traj[row, 9] = x[0]


@njit(cache=True, fastmath=False)
def eval_free(y, p, tau, dy, aux):
    """Array form of _deriv_free: dy = f(y) for parameters p and torques tau; aux as there."""
    d, x = _deriv_free(y[0], y[1], y[2], y[3], y[4], y[5], (p[0], p[1], p[2], p[3], p[4], p[5], p[6],), (tau[0], tau[1], tau[2],))
    dy[0] = d[0]
    dy[1] = d[1]
    dy[2] = d[2]
    dy[3] = d[3]
    dy[4] = d[4]
    dy[5] = d[5]
    aux[0] = x[0]
    aux[1] = x[1]
    aux[2] = x[2]


@njit(cache=True, fastmath=False, inline='always')
def _step_free(s, k1, h, P, T):
    """One classical RK4 step of size h (s) from the state tuple s, whose slope k1 is given."""
    hh = 0.5 * h
    k2, x = _deriv_free(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], s[4] + hh * k1[4], s[5] + hh * k1[5], P, T)
    k3, x = _deriv_free(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], s[4] + hh * k2[4], s[5] + hh * k2[5], P, T)
    k4, x = _deriv_free(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], s[4] + h * k3[4], s[5] + h * k3[5], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), s[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), s[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]), )


@njit(cache=True, fastmath=False)
def _deriv_free_call(u0, u1, u2, u3, u4, u5, P, T):
    """_deriv_free out of line: for the paths a run takes once (start, located stop), so that only
    the step loop carries inlined copies of the right-hand side (compile time)."""
    return _deriv_free(u0, u1, u2, u3, u4, u5, P, T)


@njit(cache=True, fastmath=False)
def _step_free_call(s, k1, h, P, T):
    """_step_free out of line, its slopes by _deriv_free_call (same arithmetic, same bits)."""
    hh = 0.5 * h
    k2, x = _deriv_free_call(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], s[4] + hh * k1[4], s[5] + hh * k1[5], P, T)
    k3, x = _deriv_free_call(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], s[4] + hh * k2[4], s[5] + hh * k2[5], P, T)
    k4, x = _deriv_free_call(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], s[4] + h * k3[4], s[5] + h * k3[5], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), s[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), s[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]), )


@njit(cache=True, fastmath=False)
def rk4_step_free(y, h, p, tau):
    """One RK4 step of size h (s) from state y with the free right-hand side (returns a new array)."""
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    T = (tau[0], tau[1], tau[2],)
    s = (y[0], y[1], y[2], y[3], y[4], y[5],)
    k1, x = _deriv_free(s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    sn = _step_free(s, k1, h, P, T)
    out = np.empty(6)
    out[0] = sn[0]
    out[1] = sn[1]
    out[2] = sn[2]
    out[3] = sn[3]
    out[4] = sn[4]
    out[5] = sn[5]
    return out


@njit(cache=True, fastmath=False)
def rhs_free(t, y, p, tau):
    """dy/dt of the free system (allocating; for scipy's solve_ivp and tests)."""
    dy = np.empty(6)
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
        kc, xc = _deriv_free_call(sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], P, T)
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
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    T = (tau[0], tau[1], tau[2],)
    L = (stops[0], stops[1], stops[2], stops[3], stops[4], stops[5], stops[6],)
    event_mode = int(stops[EVENT_MODE_INDEX])
    s = (y0[0], y0[1], y0[2], y0[3], y0[4], y0[5],)
    k1, x = _deriv_free_call(s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    g = _constraints(s, x, L, t_f)
    x_start = x[1]
    y_start = x[2]
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, 0, 0.0, s, x)
        nrow = 1
    reason = 0
    for c in range(9):
        if g[c] <= 0.0:
            reason = c + 1
            break
    t_end = 0.0
    steps = 0
    if reason == 0:
        nmax = int(math.ceil(t_max / h))
        reason = 10
        for step in range(nmax):
            sn = _step_free(s, k1, h, P, T)
            k1n, xn = _deriv_free(sn[0], sn[1], sn[2], sn[3], sn[4], sn[5], P, T)
            gn = _constraints(sn, xn, L, t_f)
            if gn[0] > 0.0 and gn[1] > 0.0 and gn[2] > 0.0 and gn[3] > 0.0 and gn[4] > 0.0 and gn[5] > 0.0 and gn[6] > 0.0 and gn[7] > 0.0 and gn[8] > 0.0:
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
            for c in range(9):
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
                k1n, xn = _deriv_free_call(sn[0], sn[1], sn[2], sn[3], sn[4], sn[5], P, T)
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
    y_end[4] = s[4]
    y_end[5] = s[5]
    out[0] = reason
    out[1] = t_end
    out[2] = x_start
    out[3] = y_start
    out[4] = x[1]
    out[5] = x[2]
    out[6] = steps
    out[7] = nrow
    out[8] = x[0]


@njit(cache=True, fastmath=False)
def eval_locked(y, p, tau, dy, aux):
    """Array form of _deriv_locked: dy = f(y) for parameters p and torques tau; aux as there."""
    d, x = _deriv_locked(y[0], y[1], y[2], y[3], y[4], y[5], (p[0], p[1], p[2], p[3], p[4], p[5], p[6],), (tau[0], tau[1], tau[2],))
    dy[0] = d[0]
    dy[1] = d[1]
    dy[2] = d[2]
    dy[3] = d[3]
    dy[4] = d[4]
    dy[5] = d[5]
    aux[0] = x[0]
    aux[1] = x[1]
    aux[2] = x[2]


@njit(cache=True, fastmath=False, inline='always')
def _step_locked(s, k1, h, P, T):
    """One classical RK4 step of size h (s) from the state tuple s, whose slope k1 is given."""
    hh = 0.5 * h
    k2, x = _deriv_locked(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], s[4] + hh * k1[4], s[5] + hh * k1[5], P, T)
    k3, x = _deriv_locked(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], s[4] + hh * k2[4], s[5] + hh * k2[5], P, T)
    k4, x = _deriv_locked(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], s[4] + h * k3[4], s[5] + h * k3[5], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), s[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), s[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]), )


@njit(cache=True, fastmath=False)
def _deriv_locked_call(u0, u1, u2, u3, u4, u5, P, T):
    """_deriv_locked out of line: for the paths a run takes once (start, located stop), so that only
    the step loop carries inlined copies of the right-hand side (compile time)."""
    return _deriv_locked(u0, u1, u2, u3, u4, u5, P, T)


@njit(cache=True, fastmath=False)
def _step_locked_call(s, k1, h, P, T):
    """_step_locked out of line, its slopes by _deriv_locked_call (same arithmetic, same bits)."""
    hh = 0.5 * h
    k2, x = _deriv_locked_call(s[0] + hh * k1[0], s[1] + hh * k1[1], s[2] + hh * k1[2], s[3] + hh * k1[3], s[4] + hh * k1[4], s[5] + hh * k1[5], P, T)
    k3, x = _deriv_locked_call(s[0] + hh * k2[0], s[1] + hh * k2[1], s[2] + hh * k2[2], s[3] + hh * k2[3], s[4] + hh * k2[4], s[5] + hh * k2[5], P, T)
    k4, x = _deriv_locked_call(s[0] + h * k3[0], s[1] + h * k3[1], s[2] + h * k3[2], s[3] + h * k3[3], s[4] + h * k3[4], s[5] + h * k3[5], P, T)
    h6 = h / 6.0
    return (s[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]), s[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]), s[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]), s[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]), s[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]), s[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]), )


@njit(cache=True, fastmath=False)
def rk4_step_locked(y, h, p, tau):
    """One RK4 step of size h (s) from state y with the locked right-hand side (returns a new array)."""
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    T = (tau[0], tau[1], tau[2],)
    s = (y[0], y[1], y[2], y[3], y[4], y[5],)
    k1, x = _deriv_locked(s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    sn = _step_locked(s, k1, h, P, T)
    out = np.empty(6)
    out[0] = sn[0]
    out[1] = sn[1]
    out[2] = sn[2]
    out[3] = sn[3]
    out[4] = sn[4]
    out[5] = sn[5]
    return out


@njit(cache=True, fastmath=False)
def rhs_locked(t, y, p, tau):
    """dy/dt of the locked system (allocating; for scipy's solve_ivp and tests)."""
    dy = np.empty(6)
    aux = np.empty(3)
    eval_locked(y, p, tau, dy, aux)
    return dy


@njit(cache=True, fastmath=False)
def _locate_locked(k, s, k1, h, ga, gb, P, T, L, t_f):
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
        sc = _step_locked_call(s, k1, c, P, T)
        kc, xc = _deriv_locked_call(sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], P, T)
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
def run_locked(y0, p, tau, t_f, stops, h, t_max, traj, y_end, out):
    """Integrate the locked system from y0 with fixed RK4 step h (s) until a stop constraint fires.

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
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    T = (tau[0], tau[1], tau[2],)
    L = (stops[0], stops[1], stops[2], stops[3], stops[4], stops[5], stops[6],)
    event_mode = int(stops[EVENT_MODE_INDEX])
    s = (y0[0], y0[1], y0[2], y0[3], y0[4], y0[5],)
    k1, x = _deriv_locked_call(s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    g = _constraints(s, x, L, t_f)
    x_start = x[1]
    y_start = x[2]
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, 0, 0.0, s, x)
        nrow = 1
    reason = 0
    for c in range(9):
        if g[c] <= 0.0:
            reason = c + 1
            break
    t_end = 0.0
    steps = 0
    if reason == 0:
        nmax = int(math.ceil(t_max / h))
        reason = 10
        for step in range(nmax):
            sn = _step_locked(s, k1, h, P, T)
            k1n, xn = _deriv_locked(sn[0], sn[1], sn[2], sn[3], sn[4], sn[5], P, T)
            gn = _constraints(sn, xn, L, t_f)
            if gn[0] > 0.0 and gn[1] > 0.0 and gn[2] > 0.0 and gn[3] > 0.0 and gn[4] > 0.0 and gn[5] > 0.0 and gn[6] > 0.0 and gn[7] > 0.0 and gn[8] > 0.0:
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
            for c in range(9):
                if gn[c] <= 0.0:
                    tc = _locate_locked(c, s, k1, h, g[c], gn[c], P, T, L, t_f)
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
                sn = _step_locked_call(s, k1, best, P, T)
                k1n, xn = _deriv_locked_call(sn[0], sn[1], sn[2], sn[3], sn[4], sn[5], P, T)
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
    y_end[4] = s[4]
    y_end[5] = s[5]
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
    outside its open interval (stops[2j - 2], stops[2j - 1]); 5 when the
    body starts at or below stops[6] (cm). The checks and their order
    are those of Model.initial_angles. Rows not ok are written as NaN.
    """
    for i in prange(xs_cm.shape[0]):
        q = initial_angles(xs_cm[i], ys_cm[i], ps[i])
        code = 0
        for j in range(3):
            if np.isnan(q[j]):
                code = 1
        if code == 0:
            for j in range(3):
                if code == 0 and not (stops[2 * j] < q[j] and q[j] < stops[2 * j + 1]):
                    code = 2 + j
        if code == 0 and not ys_cm[i] > stops[6]:
            code = 5
        status[i] = code
        for j in range(3):
            y0s[i, j] = q[j] if code == 0 else np.nan
            y0s[i, 3 + j] = 0.0 if code == 0 else np.nan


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
    traj = np.empty((0, 10))
    for lane in prange(lanes):
        for i in range(lane, n, lanes):
            run_free(y0s[i], ps[i], taus[i], t_fs[i], stops, h, t_max, traj, y_ends[i], outs[i])



@njit(cache=True, fastmath=False)
def _ytravel_free(T2, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out):
    """ytravel (mm) of one free run with T2 (dyne*cm) on every driven joint; OUT_FIELDS in out."""
    for j in range(3):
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
    tau = np.zeros(3)
    traj = np.empty((0, 10))
    out = np.empty(9)
    for k in range(res.shape[0]):
        res[k] = np.nan
    for k in range(6):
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
        for k in range(6):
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


@njit(parallel=True, cache=True, fastmath=False)
def run_batch_locked(y0s, ps, taus, t_fs, stops, h, t_max, y_ends, outs):
    """Many independent locked runs in one call, in parallel over cases (numba prange).

    Row i of y0s (cases x N_STATE), ps (cases x len(PARAM_NAMES)), taus (cases x
    N_JOINTS, dyne*cm) and t_fs (cases, dyne*cm) is one case of run_locked, with
    the shared stops, h and t_max (s); its final state goes to y_ends[i] and its
    OUT_FIELDS to outs[i]. Each case runs the single-run kernel itself, on its own
    buffers, so the results equal run_locked's bit for bit whatever the thread count.
    Cases are dealt round-robin to 64 lanes (prange splits the lanes in
    contiguous blocks): neighbouring cases, which tend to take alike times, go to
    different threads.
    """
    n = y0s.shape[0]
    lanes = min(n, 64)
    traj = np.empty((0, 10))
    for lane in prange(lanes):
        for i in range(lane, n, lanes):
            run_locked(y0s[i], ps[i], taus[i], t_fs[i], stops, h, t_max, traj, y_ends[i], outs[i])



@njit(cache=True, fastmath=False)
def _ytravel_locked(T2, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out):
    """ytravel (mm) of one locked run with T2 (dyne*cm) on every driven joint; OUT_FIELDS in out."""
    for j in range(3):
        tau[j] = 0.0
    tau[1] = T2
    run_locked(y0, p, tau, t_f, stops, h, t_max, traj, y_end, out)
    return (out[5] - out[3]) * 10.0


@njit(cache=True, fastmath=False)
def tune_one_locked(y0, p, t_f, stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_end, res):
    """The driven torque T2 (dyne*cm) that gives ytravel = 0 from the rest state y0 (locked runs).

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
    trailing OUT_FIELDS are that run's, exactly as run_locked gives them
    (NaN when there is no T2: no_bracket, jump, maxiter, nan).
    """
    tau = np.zeros(3)
    traj = np.empty((0, 10))
    out = np.empty(9)
    for k in range(res.shape[0]):
        res[k] = np.nan
    for k in range(6):
        y_end[k] = np.nan
    ng = grid.shape[0]
    runs = 0
    changes = 0
    # -- scan upward for a sign change; a run stopped at t = 0 ends the scan --
    t_start_stop = np.nan
    ta = grid[0]
    fa = _ytravel_locked(ta, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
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
        f = _ytravel_locked(t, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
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
            fb = _ytravel_locked(b, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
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
        for k in range(6):
            y_end[k] = np.nan
    else:
        _ytravel_locked(t2, y0, p, t_f, stops, h, t_max, tau, traj, y_end, out)
        res[11] = runs + 1
        for k in range(9):
            res[14 + k] = out[k]


@njit(parallel=True, cache=True, fastmath=False)
def tune_locked(y0s, ps, t_fs, stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results):
    """tune_one_locked for many positions at once, in parallel over rows (numba prange).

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
            tune_one_locked(
                y0s[i], ps[i], t_fs[i], stops, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends[i], results[i])

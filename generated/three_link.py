"""Three-link hind leg: tibia + femur + coxa-to-body link held by friction -- numba kernels.
GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.

Spec:      derive/models/three_link.toml
Templates: derive/templates/model.py.jinja (+ util.jinja, interface.jinja, solver/*.jinja)
Inputs:    sha256 71a4ba53ca3578cc71bd4da2953e9fa72a6e40bf0b4af36ac380660d9518fa9f (spec, templates, generator modules, solver sources, sympy 1.14.0)
Source:    Mallysetty 1992, ch. 2 (parameters), ch. 5 (model), ch. 7 (constraints), A.2 (initial angles), A.4 (friction)
Options:   CodegenConfig(trig='poly', lane_width=8)

Units are cgs: lengths cm, masses g, time s, angles rad, torques dyne*cm
(g*cm^2/s^2), energy erg.

State y (length 6): [theta1, theta2, theta3, dtheta1, dtheta2, dtheta3]
Parameters p: [l1_cm, l2_cm, l3_cm, m1_g, m2_g, m3_g, g_cm_s2]
Torques tau (length 3): applied torque on each joint's coordinate.
Run modes (argument `mode`): free = MODE_FREE, locked = MODE_LOCKED.

Sections: the interface (named layouts of every kernel array), the model's
algebra (from the symbolic derivation), then the solver kernels instantiated
for it (RK4 step, in-step event location, run loop, the adaptive Dormand-Prince run loop, batch,
tuner). Solver code
that does not depend on the model is in beetleleg_gen.solvers.
"""

import math

import numpy as np
from numba import njit, prange

from beetleleg_gen.solvers import roots, sharing, tuning
from beetleleg_gen.solvers.trig import scos, ssin, ssincos, vcos, vsin, vsincos  # noqa: F401 -- not all used
from beetleleg_gen.solvers.layout import (  # noqa: F401 -- re-exported: the interface of this module
    AUX_BODY_X_CM, AUX_BODY_Y_CM, AUX_FIELDS, AUX_GRF_X_DYN, AUX_GRF_Y_DYN, AUX_HOLD_TORQUE, AUX_MASS_OK,
    EVENT_GRID_BEFORE, EVENT_LOCATED, EVENT_MODES, N_AUX, N_OUT, N_TUNE, OUT_FIELDS, OUT_FRICTION_RATIO_MAX,
    OUT_GRF_Y_MIN_DYN, OUT_HOLD_TORQUE_END, OUT_REASON, OUT_REJECTED, OUT_ROWS, OUT_SLIP_EVENTS, OUT_SLIP_REVERSALS,
    OUT_SLIP_TIME_S, OUT_STEPS, OUT_T_END_S, OUT_X_END_CM, OUT_X_START_CM, OUT_Y_END_CM, OUT_Y_START_CM,
    REASON_NONE, SOLVED, TUNE_FIELDS, TUNE_RUN_OUT, TUNE_RUNS, TUNE_STATUS, TUNE_T2)

# ==== Interface: the named layouts of this module's kernel arrays ============================
MODEL = 'three-link'
TITLE = 'Three-link hind leg: tibia + femur + coxa-to-body link held by friction'
SPEC_PATH = 'derive/models/three_link.toml'
SPEC_SHA256 = 'b5e253c076173faa31ad8f85c7db6b74a44e4062877358c640375d85087c080e'
INPUTS_SHA256 = '71a4ba53ca3578cc71bd4da2953e9fa72a6e40bf0b4af36ac380660d9518fa9f'
#: sha256 of the runtime solver sources these kernels compile against (beetleleg_gen.solvers)
SOLVER_SHA256 = '5d683b76a11c4d6e824335cc7e326f3cb7ec72e9e381a985054cfda2359c4cd8'

N_JOINTS = 3
N_STATE = 6
#: the state y by name: each coordinate (rad), its rate (rad/s), then each muscle's activation (0..1)
STATE_NAMES = ('theta1', 'theta2', 'theta3', 'dtheta1', 'dtheta2', 'dtheta3')
#: muscles (rigid-tendon musculotendons, De Groote 2016; derive/muscles.py), their activations at a
#: run's start and the spec's default excitation profiles ((muscle, ((time ms, excitation), ...)), ...)
MUSCLE_NAMES = ()
N_MUSCLES = 0
MUSCLE_STATE_START = ()
DEFAULT_EXCITATION_PROFILES = ()
JOINT_NAMES = ('foot', 'knee', 'coxa')
COORDINATES = ('theta1', 'theta2', 'theta3')
JOINT_MODES = ('free', 'driven', 'friction')
LINK_NAMES = ('tibia', 'femur', 'body')
MASS_NAMES = ('tibia', 'femur', 'body')
#: joints driven by a torque given per run
DRIVEN_JOINTS = (1,)
#: the spec's default torque profiles: (driven joint, ((time ms, torque dyne*cm), ...)) -- a run
#: given no torque for that joint follows it
DEFAULT_TORQUE_PROFILES = ()
#: joint held by Coulomb friction (-1: none) and its default t_f (dyne*cm)
FRICTION_JOINT = 2
FRICTION_DEFAULT = 10.0

#: parameters p, cgs (lengths cm, masses g, gravity cm/s^2)
PARAM_NAMES = ('l1_cm', 'l2_cm', 'l3_cm', 'm1_g', 'm2_g', 'm3_g', 'g_cm_s2')
PARAM_DOCS = ('length of link 1 (tibia), cm', 'length of link 2 (femur), cm', 'length of link 3 (body), cm', 'point mass 1 (tibia), g', 'point mass 2 (femur), g', 'point mass 3 (body), g', 'gravitational acceleration, cm/s^2')
DEFAULT_PARAMS = np.array((1.04, 1.19, 0.22, 0.01, 0.01, 1.1, 981.0))

#: run modes: the right-hand side a run integrates
RUN_MODES = ('free', 'locked')
MODE_FREE = 0
MODE_LOCKED = 1

#: a run's settings array: joint-angle limits (rad; -inf/inf: none), the body's minimum height
#: (cm), the foot's contact (0.0 ignore, 1.0 check: stop on foot_lift / foot_slip) and the foot's
#: friction coefficient mu (dimensionless), the event mode (an index into EVENT_MODES)
SETTINGS_FIELDS = ('theta1_low_rad', 'theta1_high_rad', 'theta2_low_rad', 'theta2_high_rad', 'theta3_low_rad', 'theta3_high_rad', 'min_height_cm', 'foot_contact', 'foot_mu', 'event_mode', 'after_slip', 'friction_kinetic_dyne_cm')
S_THETA1_LOW_RAD = 0
S_THETA1_HIGH_RAD = 1
S_THETA2_LOW_RAD = 2
S_THETA2_HIGH_RAD = 3
S_THETA3_LOW_RAD = 4
S_THETA3_HIGH_RAD = 5
S_MIN_HEIGHT_CM = 6
S_FOOT_CONTACT = 7
S_FOOT_MU = 8
S_EVENT_MODE = 9
S_AFTER_SLIP = 10
S_FRICTION_KINETIC_DYNE_CM = 11
N_SETTINGS = 12
N_LIMIT_SETTINGS = 9
DEFAULT_SETTINGS = np.array((0.0, 3.141592653589793, 0.0, 3.141592653589793, -math.inf, math.inf, 0.0, 0.0, 0.6, 0.0, 0.0, -1.0))

#: stop constraints, in the order _constraints returns them: (name, kind, joint, side); kind is
#: joint_limit (bound in SETTINGS), height (SETTINGS), hold_torque (bound +-t_f, dyne*cm), foot_lift
#: (the ground's vertical force on the foot reaches 0), foot_slip (its horizontal force reaches
#: +-S_FOOT_MU times the vertical); the foot rows only with S_FOOT_CONTACT 1.0
STOP_TABLE = (
    ('theta1_min', 'joint_limit', 0, 'low'),
    ('theta1_max', 'joint_limit', 0, 'high'),
    ('theta2_min', 'joint_limit', 1, 'low'),
    ('theta2_max', 'joint_limit', 1, 'high'),
    ('theta3_min', 'joint_limit', 2, 'low'),
    ('theta3_max', 'joint_limit', 2, 'high'),
    ('body_height', 'height', -1, 'low'),
    ('joint3_slip', 'hold_torque', 2, 'high'),
    ('joint3_slip', 'hold_torque', 2, 'low'),
    ('foot_lift', 'foot_lift', -1, 'low'),
    ('foot_slip', 'foot_slip', -1, 'high'),
    ('foot_slip', 'foot_slip', -1, 'low'),
)
N_CON = 12
#: OUT_REASON codes: none (not stopped), STOP_TABLE[c] as code REASON_FIRST_STOP + c, max_time
#: (t_max reached), non_finite (the state stopped being a number: diverged), singular_mass (the mass
#: matrix solved at a finite state of the last step was not positive definite: an elimination pivot
#: not above MASS_PIVOT_RTOL times its diagonal entry)
STOP_REASONS = ('none', 'theta1_min', 'theta1_max', 'theta2_min', 'theta2_max', 'theta3_min', 'theta3_max', 'body_height', 'joint3_slip', 'joint3_slip', 'foot_lift', 'foot_slip', 'foot_slip', 'max_time', 'non_finite', 'singular_mass', 'slip_chatter')
REASON_FIRST_STOP = 1
REASON_MAX_TIME = 13
REASON_NON_FINITE = 14
REASON_SINGULAR_MASS = 15
REASON_SLIP_CHATTER = 16

#: what a run does when the friction joint slips (S_AFTER_SLIP): stop (the thesis's run) or continue as a
#: hybrid stick-slip system -- stick (MODE_LOCKED, |hold torque| <= t_f), slip (MODE_FREE, the kinetic
#: friction torque -t_k*d on the joint, d = +-1 the slip direction), stick again where its rate reaches 0
#: and the torque needed to hold it is within t_f (solver/hybrid.jinja)
AFTER_SLIP_MODES = ('stop', 'continue')
AFTER_SLIP_STOP = 0
AFTER_SLIP_CONTINUE = 1
#: a continued run stops as slip_chatter after this many transitions in a row without time passing
#: (a Zeno guard: it has not been met on the thesis's models)
HYBRID_MAX_ZERO_PHASES = 16

#: the columns of the torque table `tau` a run takes: one row per knot, its time (s) then each joint's
#: torque (dyne*cm), then each muscle's excitation (0..1); linear between knots (times increasing), the
#: end values held outside the table; one row is a constant torque. Column TORQUE_JOINT + j is joint j's.
TORQUE_COLUMNS = ('t_s', 'foot_dyne_cm', 'knee_dyne_cm', 'coxa_dyne_cm')
TORQUE_T_S = 0
TORQUE_FOOT_DYNE_CM = 1
TORQUE_KNEE_DYNE_CM = 2
TORQUE_COXA_DYNE_CM = 3
TORQUE_JOINT = TORQUE_FOOT_DYNE_CM
#: column TORQUE_EXCITATION + k is muscle k's excitation (0..1; no muscles: N_TORQUE)
TORQUE_EXCITATION = 4
N_TORQUE = 4

#: the columns run() records per step in `traj` (s, rad, rad/s, cm, dyne*cm; the ground's force on
#: the foot, grf_x_dyn and grf_y_dyn, dyne)
TRAJ_COLUMNS = ('t_s', 'theta1', 'theta2', 'theta3', 'dtheta1', 'dtheta2', 'dtheta3', 'body_x_cm', 'body_y_cm', 'hold_torque', 'grf_x_dyn', 'grf_y_dyn', 'phase')
TRAJ_T_S = 0
TRAJ_THETA1 = 1
TRAJ_THETA2 = 2
TRAJ_THETA3 = 3
TRAJ_DTHETA1 = 4
TRAJ_DTHETA2 = 5
TRAJ_DTHETA3 = 6
TRAJ_BODY_X_CM = 7
TRAJ_BODY_Y_CM = 8
TRAJ_HOLD_TORQUE = 9
TRAJ_GRF_X_DYN = 10
TRAJ_GRF_Y_DYN = 11
TRAJ_PHASE = 12
TRAJ_STATE = TRAJ_THETA1
N_TRAJ = 13

#: status codes of initial_states(): why a body position gives no starting pose
INIT_STATUS = ('ok', 'unreachable', 'theta1_limit', 'theta2_limit', 'theta3_limit', 'below_ground')
INIT_OK = 0
INIT_UNREACHABLE = 1
INIT_THETA1_LIMIT = 2
INIT_THETA2_LIMIT = 3
INIT_THETA3_LIMIT = 4
INIT_BELOW_GROUND = 5

#: solver constants (beetleleg_gen.derive.codegen.CodegenConfig)
EVENT_XTOL_S = 1e-14
EVENT_MAXITER = 200
#: the mass matrix counts as positive definite when every pivot of its elimination exceeds this
#: times its diagonal entry (AUX_MASS_OK; a run stops as singular_mass otherwise)
MASS_PIVOT_RTOL = 1e-12
BATCH_LANES = 64


# ==== Model algebra: the symbolic derivation, printed ========================================


@njit(cache=True, fastmath=False, error_model='numpy')
def mass_matrix(q, p):
    """Mass matrix M(q), g*cm^2."""
    # ops: 9 add, 3 div, 18 mul, 1 neg, 3 pow, 5 sub
    M = np.empty((3, 3))
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    m1 = p[3]
    m2 = p[4]
    m3 = p[5]
    s2, c2 = ssincos(q[1])
    s3, c3 = ssincos(q[2])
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
    M[0, 0] = (0.25)*m1*x0 + m2*x0 + m3*x0 - x2 - 2.0*x3 - 2.0*x5 + x9
    M[0, 1] = x10 - 0.5*x2 - x3 + x9
    M[0, 2] = x10 + x11
    M[1, 1] = x9
    M[1, 2] = x11
    M[2, 2] = x7
    M[1, 0] = M[0, 1]
    M[2, 0] = M[0, 2]
    M[2, 1] = M[1, 2]
    return M


@njit(cache=True, fastmath=False, error_model='numpy')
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
    s2, c2 = ssincos(q[1])
    s3, c3 = ssincos(q[2])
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


@njit(cache=True, fastmath=False, error_model='numpy')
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
    s1, c1 = ssincos(q[0])
    s2, c2 = ssincos(q[1])
    s3, c3 = ssincos(q[2])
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


@njit(cache=True, fastmath=False, error_model='numpy')
def energy(y, p):
    """Total energy K + P of state y, erg (g*cm^2/s^2)."""
    # ops: 22 add, 8 div, 49 mul, 6 pow, 10 sub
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
    s1, c1 = ssincos(y[0])
    s2, c2 = ssincos(y[1])
    s3, c3 = ssincos(y[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    c23 = c2*c3 - s2*s3
    s123 = s12*c3 + c12*s3
    x0 = dtheta1*dtheta1
    x1 = l1*l1*x0
    x2 = l1*s1
    x3 = l2*s12
    x4 = l2*l2
    x5 = dtheta1*dtheta2
    x6 = x4*x5
    x7 = c2*l2
    x8 = l1*x5
    x9 = x7*x8
    x10 = x0*x4
    x11 = dtheta2*dtheta2
    x12 = x11*x4
    x13 = l1*x0
    x14 = x13*x7
    x15 = l3*l3
    x16 = 2.0*x15
    x17 = dtheta3*x16
    x18 = 2.0*l3
    x19 = c23*x18
    x20 = dtheta1*dtheta3
    x21 = c3*l2
    x22 = x18*x21
    E = g*((0.5)*m1*x2 + m2*(x2 - 0.5*x3) + m3*(l1*s1 - l3*s123 - x3)) + (0.125)*m1*x1 + (0.5)*m2*(x1 + (0.25)*x10 + (0.25)*x12 - x14 + (0.5)*x6 - x9) + (0.5)*m3*(dtheta1*x17 + dtheta2*dtheta3*x22 + dtheta2*x17 + dtheta3*dtheta3*x15 - l1*x19*x20 + 4.0*l3*x21*x5 + x0*x15 + x0*x22 + x1 + x10 + x11*x15 + x11*x22 + x12 - x13*x19 - 2.0*x14 + x16*x5 - x19*x8 + x20*x22 + 2.0*x6 - 2.0*x9)
    return E


@njit(cache=True, fastmath=False, error_model='numpy')
def body_position(q, p):
    """Body centre of mass (x, y) relative to the foot, cm."""
    # ops: 6 mul, 4 sub
    out = np.empty(2)
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    s1, c1 = ssincos(q[0])
    s2, c2 = ssincos(q[1])
    s3, c3 = ssincos(q[2])
    s12 = s1*c2 + c1*s2
    c12 = c1*c2 - s1*s2
    s123 = s12*c3 + c12*s3
    c123 = c12*c3 - s12*s3
    out[0] = c1*l1 - c12*l2 - c123*l3
    out[1] = l1*s1 - l2*s12 - l3*s123
    return out


@njit(cache=True, fastmath=False, error_model='numpy')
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
    s1, c1 = ssincos(y[0])
    s2, c2 = ssincos(y[1])
    s3, c3 = ssincos(y[2])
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


@njit(cache=True, fastmath=False, error_model='numpy')
def joint_positions(q, p):
    """Foot, then the end of each link: array (n+1, 2), cm."""
    # ops: 8 mul, 6 sub
    out = np.zeros((4, 2))
    l1 = p[0]
    l2 = p[1]
    l3 = p[2]
    s1, c1 = ssincos(q[0])
    s2, c2 = ssincos(q[1])
    s3, c3 = ssincos(q[2])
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


@njit(cache=True, fastmath=False, error_model='numpy')
def initial_angles(x_cm, y_cm, p):
    """Joint angles (rad, wrapped to (-pi, pi]) with the body at (x_cm, y_cm) from the foot
    (thesis A.1/A.2); all NaN when the pose does not exist (foot-hip distance d
    outside [|l1 - l2|, l1 + l2])."""
    # ops: 2 acos, 4 add, 1 atan2, 4 div, 3 mul, 1 neg, 6 pow, 5 sub
    q = np.empty(3)
    for i in range(3):
        q[i] = math.nan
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


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _deriv_free(u0, u1, u2, u3, u4, u5, P, T):
    """All joints free. Returns (dy, aux): dy/dt of the state (u0.. angles rad, then rates rad/s)
    and aux = (0, body x (cm), body y (cm), mass_ok, ground force on the foot x, y (dyne)); P
    parameters, T joint torques (dyne*cm), as tuples. mass_ok 0.0 (M not positive definite,
    MASS_PIVOT_RTOL): the accelerations and the ground force are NaN."""
    # ops: 25 add, 7 div, 87 mul, 1 neg, 6 pow, 24 sub; solve: 3 div, 15 mul, 3 pow, 11 sub; ground force: 16 add, 2 div, 25 mul, 1 neg, 3 pow, 4 sub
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
    s1, c1 = ssincos(u0)
    s2, c2 = ssincos(u1)
    s3, c3 = ssincos(u2)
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
    M00 = (0.25)*m1*x0 + m2*x0 + m3*x0 + x12 - x3 - 2.0*x4 - 2.0*x7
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
    z3 = -M01*M01*z0 + M11
    z4 = 1.0/(z3)
    z5 = -M02*M02*z0 + M22 - z2*z2*z4
    z6 = b0*z1
    z7 = (-M02*b0*z0 + b2 - z2*z4*(b1 - z6))/z5
    z8 = z4*(b1 - z2*z7 - z6)
    a0 = z0*(-M01*z8 - M02*z7 + b0)
    a1 = z8
    a2 = z7
    mass_bad = (M00 <= 0.0) | (z3 <= MASS_PIVOT_RTOL*M11) | (z5 <= MASS_PIVOT_RTOL*M22)
    mass_ok = 0.0 if mass_bad else 1.0
    a0 = math.nan if mass_bad else a0
    a1 = math.nan if mass_bad else a1
    a2 = math.nan if mass_bad else a2
    f0 = a0 + a1
    f1 = a2 + f0
    f2 = dtheta1 + dtheta2
    f3 = (dtheta3 + f2)*(dtheta3 + f2)
    f4 = l3*m3
    f5 = (0.5)*l2*m2 + l2*m3
    f6 = f2*f2
    f7 = dtheta1*dtheta1
    f8 = (0.5)*l1*m1 + l1*m2 + l1*m3
    fx = f4*(c123*f3 + f1*s123) + f5*(c12*f6 + f0*s12) + f8*(-a0*s1 - c1*f7)
    fy = f4*(-c123*f1 + f3*s123) + f5*(-c12*f0 + f6*s12) + f8*(a0*c1 - f7*s1) + g*(m1 + m2 + m3)
    return (u3, u4, u5, a0, a1, a2), (0.0, bx, by, mass_ok, fx, fy)


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _deriv_locked(u0, u1, u2, u3, u4, u5, P, T):
    """Joint 3 locked (its rate must be 0). Returns (dy, aux): dy/dt of the state and
    aux = (torque needed to hold joint 3 (dyne*cm, thesis A.4), body x (cm), body y (cm),
    mass_ok: 0.0 when the free joints' mass matrix is not positive definite, accelerations NaN,
    ground force on the foot x, y (dyne; joint 3's acceleration 0))."""
    # ops: 20 add, 7 div, 69 mul, 1 neg, 5 pow, 20 sub; solve: 2 div, 5 mul, 1 pow, 3 sub; ground force: 14 add, 2 div, 25 mul, 1 neg, 2 pow, 4 sub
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
    s1, c1 = ssincos(u0)
    s2, c2 = ssincos(u1)
    s3, c3 = ssincos(u2)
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
    M00 = (0.25)*m1*x0 + m2*x0 + m3*x0 + x11 - x3 - 2.0*x4 - 2.0*x7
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
    z1 = -M01*M01*z0 + M11
    z2 = (-M01*b0*z0 + b1)/z1
    a0 = z0*(-M01*z2 + b0)
    a1 = z2
    mass_bad = (M00 <= 0.0) | (z1 <= MASS_PIVOT_RTOL*M11)
    mass_ok = 0.0 if mass_bad else 1.0
    a0 = math.nan if mass_bad else a0
    a1 = math.nan if mass_bad else a1
    hold = Mj0*a0 + Mj1*a1 + hj
    f0 = a0 + a1
    f1 = (dtheta1 + dtheta2)*(dtheta1 + dtheta2)
    f2 = l3*m3
    f3 = (0.5)*l2*m2 + l2*m3
    f4 = dtheta1*dtheta1
    f5 = (0.5)*l1*m1 + l1*m2 + l1*m3
    fx = f2*(c123*f1 + f0*s123) + f3*(c12*f1 + f0*s12) + f5*(-a0*s1 - c1*f4)
    fy = f2*(-c123*f0 + f1*s123) + f3*(-c12*f0 + f1*s12) + f5*(a0*c1 - f4*s1) + g*(m1 + m2 + m3)
    return (u3, u4, 0.0, a0, a1, 0.0), (hold, bx, by, mass_ok, fx, fy)


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _lanes_deriv_free(u0, u1, u2, u3, u4, u5, P, T):
    """All joints free. Returns (dy, aux): dy/dt of the state (u0.. angles rad, then rates rad/s)
    and aux = (0, body x (cm), body y (cm), mass_ok, ground force on the foot x, y (dyne)); P
    parameters, T joint torques (dyne*cm), as tuples. mass_ok 0.0 (M not positive definite,
    MASS_PIVOT_RTOL): the accelerations and the ground force are NaN.
    The lane kernel's copy: the same arithmetic, sin and cos inlined (vectorisable)."""
    # ops: 25 add, 7 div, 87 mul, 1 neg, 6 pow, 24 sub; solve: 3 div, 15 mul, 3 pow, 11 sub; ground force: 16 add, 2 div, 25 mul, 1 neg, 3 pow, 4 sub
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
    s1, c1 = vsincos(u0)
    s2, c2 = vsincos(u1)
    s3, c3 = vsincos(u2)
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
    M00 = (0.25)*m1*x0 + m2*x0 + m3*x0 + x12 - x3 - 2.0*x4 - 2.0*x7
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
    z3 = -M01*M01*z0 + M11
    z4 = 1.0/(z3)
    z5 = -M02*M02*z0 + M22 - z2*z2*z4
    z6 = b0*z1
    z7 = (-M02*b0*z0 + b2 - z2*z4*(b1 - z6))/z5
    z8 = z4*(b1 - z2*z7 - z6)
    a0 = z0*(-M01*z8 - M02*z7 + b0)
    a1 = z8
    a2 = z7
    mass_bad = (M00 <= 0.0) | (z3 <= MASS_PIVOT_RTOL*M11) | (z5 <= MASS_PIVOT_RTOL*M22)
    mass_ok = 0.0 if mass_bad else 1.0
    a0 = math.nan if mass_bad else a0
    a1 = math.nan if mass_bad else a1
    a2 = math.nan if mass_bad else a2
    f0 = a0 + a1
    f1 = a2 + f0
    f2 = dtheta1 + dtheta2
    f3 = (dtheta3 + f2)*(dtheta3 + f2)
    f4 = l3*m3
    f5 = (0.5)*l2*m2 + l2*m3
    f6 = f2*f2
    f7 = dtheta1*dtheta1
    f8 = (0.5)*l1*m1 + l1*m2 + l1*m3
    fx = f4*(c123*f3 + f1*s123) + f5*(c12*f6 + f0*s12) + f8*(-a0*s1 - c1*f7)
    fy = f4*(-c123*f1 + f3*s123) + f5*(-c12*f0 + f6*s12) + f8*(a0*c1 - f7*s1) + g*(m1 + m2 + m3)
    return (u3, u4, u5, a0, a1, a2), (0.0, bx, by, mass_ok, fx, fy)


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _lanes_deriv_locked(u0, u1, u2, u3, u4, u5, P, T):
    """Joint 3 locked (its rate must be 0). Returns (dy, aux): dy/dt of the state and
    aux = (torque needed to hold joint 3 (dyne*cm, thesis A.4), body x (cm), body y (cm),
    mass_ok: 0.0 when the free joints' mass matrix is not positive definite, accelerations NaN,
    ground force on the foot x, y (dyne; joint 3's acceleration 0)).
    The lane kernel's copy: the same arithmetic, sin and cos inlined (vectorisable)."""
    # ops: 20 add, 7 div, 69 mul, 1 neg, 5 pow, 20 sub; solve: 2 div, 5 mul, 1 pow, 3 sub; ground force: 14 add, 2 div, 25 mul, 1 neg, 2 pow, 4 sub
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
    s1, c1 = vsincos(u0)
    s2, c2 = vsincos(u1)
    s3, c3 = vsincos(u2)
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
    M00 = (0.25)*m1*x0 + m2*x0 + m3*x0 + x11 - x3 - 2.0*x4 - 2.0*x7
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
    z1 = -M01*M01*z0 + M11
    z2 = (-M01*b0*z0 + b1)/z1
    a0 = z0*(-M01*z2 + b0)
    a1 = z2
    mass_bad = (M00 <= 0.0) | (z1 <= MASS_PIVOT_RTOL*M11)
    mass_ok = 0.0 if mass_bad else 1.0
    a0 = math.nan if mass_bad else a0
    a1 = math.nan if mass_bad else a1
    hold = Mj0*a0 + Mj1*a1 + hj
    f0 = a0 + a1
    f1 = (dtheta1 + dtheta2)*(dtheta1 + dtheta2)
    f2 = l3*m3
    f3 = (0.5)*l2*m2 + l2*m3
    f4 = dtheta1*dtheta1
    f5 = (0.5)*l1*m1 + l1*m2 + l1*m3
    fx = f2*(c123*f1 + f0*s123) + f3*(c12*f1 + f0*s12) + f5*(-a0*s1 - c1*f4)
    fy = f2*(-c123*f0 + f1*s123) + f3*(-c12*f0 + f1*s12) + f5*(a0*c1 - f4*s1) + g*(m1 + m2 + m3)
    return (u3, u4, 0.0, a0, a1, 0.0), (hold, bx, by, mass_ok, fx, fy)


@njit(cache=True, fastmath=False, error_model='numpy')
def _deriv_call(mode, u0, u1, u2, u3, u4, u5, P, T):
    """The right-hand side of run mode `mode`, (dy/dt, aux) as _deriv_<mode>, out of line: for the
    paths a run takes once (start, located stop), so that only the step loops carry inlined copies
    of the right-hand sides (compile time; they call _deriv_<mode> themselves, chosen by mode)."""
    if mode == MODE_LOCKED:
        return _deriv_locked(u0, u1, u2, u3, u4, u5, P, T)
    return _deriv_free(u0, u1, u2, u3, u4, u5, P, T)


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _constraints(s, x, L, t_f):
    """Stop-constraint values (STOP_TABLE order) for state tuple s, aux tuple x, limit settings L and
    friction torque t_f (dyne*cm): a run stops when one is <= 0. The foot's rows (the ground's force
    on it, dyne: F_y, mu F_y -+ F_x) are +inf unless L[S_FOOT_CONTACT] is 1.0 (check); the slip rows
    also with mu = inf (friction never limits: only a lift stops the run)."""
    return (
        s[0] - L[S_THETA1_LOW_RAD],
        L[S_THETA1_HIGH_RAD] - s[0],
        s[1] - L[S_THETA2_LOW_RAD],
        L[S_THETA2_HIGH_RAD] - s[1],
        s[2] - L[S_THETA3_LOW_RAD],
        L[S_THETA3_HIGH_RAD] - s[2],
        x[AUX_BODY_Y_CM] - L[S_MIN_HEIGHT_CM],
        t_f - x[AUX_HOLD_TORQUE],
        t_f + x[AUX_HOLD_TORQUE],
        x[AUX_GRF_Y_DYN] if L[S_FOOT_CONTACT] != 0.0 else math.inf,
        L[S_FOOT_MU] * x[AUX_GRF_Y_DYN] - x[AUX_GRF_X_DYN] if L[S_FOOT_CONTACT] != 0.0 and L[S_FOOT_MU] < math.inf else math.inf,
        L[S_FOOT_MU] * x[AUX_GRF_Y_DYN] + x[AUX_GRF_X_DYN] if L[S_FOOT_CONTACT] != 0.0 and L[S_FOOT_MU] < math.inf else math.inf,
    )


@njit(cache=True, fastmath=False, error_model='numpy')
def _constraints_call(s, x, L, t_f):
    """_constraints out of line: for the places a run passes once (its start, a phase's start, the
    root finder), so that only the step loops carry an inlined copy of it (compile time)."""
    return _constraints(s, x, L, t_f)


@njit(cache=True, fastmath=False, error_model='numpy')
def constraints(y, aux, settings, t_f, out):
    """Array form of _constraints: out[c] for each row c of STOP_TABLE."""
    g = _constraints((y[0], y[1], y[2], y[3], y[4], y[5],), (aux[AUX_HOLD_TORQUE], aux[AUX_BODY_X_CM], aux[AUX_BODY_Y_CM], aux[AUX_MASS_OK], aux[AUX_GRF_X_DYN], aux[AUX_GRF_Y_DYN], ),
                     (settings[S_THETA1_LOW_RAD], settings[S_THETA1_HIGH_RAD], settings[S_THETA2_LOW_RAD], settings[S_THETA2_HIGH_RAD], settings[S_THETA3_LOW_RAD], settings[S_THETA3_HIGH_RAD], settings[S_MIN_HEIGHT_CM], settings[S_FOOT_CONTACT], settings[S_FOOT_MU], ), t_f)
    for c in range(N_CON):
        out[c] = g[c]


# ==== Solver kernels, instantiated for this model ============================================


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _advance(mode, s, k1, h, P, Tm, Te):
    """One classical RK4 step of size h (s) from the state tuple s, whose slope k1 is given, and the
    slope at its end: (state, slope, aux) there -- the next step's first stage.

    Stages k2, k3, k4 at s + h/2 k1, s + h/2 k2, s + h k3, then the end point
    s + h/6 (k1 + 2 k2 + 2 k3 + k4), take turns at one call of the right-hand side:
    numba types and lowers one inlined copy of it per run mode, not four. The joint torques
    are Tm at the step's middle (k2, k3) and Te at its end (k4 and the end point's slope);
    k1 was taken with the torques at its start. The aux returned is the end point's.
    """
    acc = k1
    k = k1
    u = s
    x = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, )
    h6 = h / 6.0
    for stage in range(4):
        if stage < 3:
            ch = (1.0 if stage == 2 else 0.5) * h
            u = (s[0] + ch * k[0], s[1] + ch * k[1], s[2] + ch * k[2], s[3] + ch * k[3], s[4] + ch * k[4], s[5] + ch * k[5], )
        else:
            u = (s[0] + h6 * acc[0], s[1] + h6 * acc[1], s[2] + h6 * acc[2], s[3] + h6 * acc[3], s[4] + h6 * acc[4], s[5] + h6 * acc[5], )
        if mode == MODE_LOCKED:
            k, x = _deriv_locked(u[0], u[1], u[2], u[3], u[4], u[5], P, Tm if stage < 2 else Te)
        else:
            k, x = _deriv_free(u[0], u[1], u[2], u[3], u[4], u[5], P, Tm if stage < 2 else Te)
        if stage < 3:
            w = 1.0 if stage == 2 else 2.0
            acc = (acc[0] + w * k[0], acc[1] + w * k[1], acc[2] + w * k[2], acc[3] + w * k[3], acc[4] + w * k[4], acc[5] + w * k[5], )
    return u, k, x



@njit(cache=True, fastmath=False, error_model='numpy')
def _advance_call(mode, s, k1, h, P, Tm, Te):
    """_advance out of line, its slopes by _deriv_call: for the paths a run takes once (the root finder,
    the located stop), so that only the step loop carries inlined right-hand sides (same arithmetic,
    same bits). Rendered from the same macro as _advance: calling _advance here instead would inline
    a copy of the right-hand side per run mode into it too, +0.9 s of cold compile (three-link).
    Its aux's mass_ok is the smallest of the four stages' (0.0: the mass matrix at a stage was not
    positive definite; what _fault reads), which the step loop does not need."""
    acc = k1
    k = k1
    u = s
    x = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, )
    ok = 1.0
    h6 = h / 6.0
    for stage in range(4):
        if stage < 3:
            ch = (1.0 if stage == 2 else 0.5) * h
            u = (s[0] + ch * k[0], s[1] + ch * k[1], s[2] + ch * k[2], s[3] + ch * k[3], s[4] + ch * k[4], s[5] + ch * k[5], )
        else:
            u = (s[0] + h6 * acc[0], s[1] + h6 * acc[1], s[2] + h6 * acc[2], s[3] + h6 * acc[3], s[4] + h6 * acc[4], s[5] + h6 * acc[5], )
        k, x = _deriv_call(mode, u[0], u[1], u[2], u[3], u[4], u[5], P, Tm if stage < 2 else Te)
        ok = min(ok, x[AUX_MASS_OK])
        if stage < 3:
            w = 1.0 if stage == 2 else 2.0
            acc = (acc[0] + w * k[0], acc[1] + w * k[1], acc[2] + w * k[2], acc[3] + w * k[3], acc[4] + w * k[4], acc[5] + w * k[5], )
    return u, k, (x[AUX_HOLD_TORQUE], x[AUX_BODY_X_CM], x[AUX_BODY_Y_CM], ok, x[AUX_GRF_X_DYN], x[AUX_GRF_Y_DYN], )



@njit(cache=True, fastmath=False, error_model='numpy')
def eval_rhs(mode, y, p, tau, dy, aux):
    """Array form of _deriv_call: dy = f(y) for parameters p and joint torques tau (dyne*cm, one per
    joint); aux as AUX_FIELDS."""
    d, x = _deriv_call(mode, y[0], y[1], y[2], y[3], y[4], y[5], (p[0], p[1], p[2], p[3], p[4], p[5], p[6],), (tau[0], tau[1], tau[2],))
    for i in range(N_STATE):
        dy[i] = d[i]
    for i in range(N_AUX):
        aux[i] = x[i]


@njit(cache=True, fastmath=False, error_model='numpy')
def rk4_step(mode, y, h, p, tau):
    """One RK4 step of size h (s) from state y in run mode `mode` with constant joint torques tau
    (dyne*cm, one per joint; returns a new array)."""
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    T = (tau[0], tau[1], tau[2],)
    s = (y[0], y[1], y[2], y[3], y[4], y[5],)
    k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    sn, kn, xn = _advance_call(mode, s, k1, h, P, T, T)
    out = np.empty(N_STATE)
    for i in range(N_STATE):
        out[i] = sn[i]
    return out


@njit(cache=True, fastmath=False, error_model='numpy')
def _torque_at(tau, k, t):
    """(segment, joint torques) at time t (s) of the torque table tau (rows: knots, TORQUE_COLUMNS).

    Linear between knots, the end values held outside the table; the search starts from segment k
    (the knot at or before an earlier time), so a run walks its table once. A one-row table is a
    constant: its values are returned as they are, bit for bit. Out of line (not inlined in the
    step loop: +1 s of cold compile); a run with a constant table calls it once, at its start.
    Callers pass k as an int64 (``int(0)`` for the first segment): numba compiles a function once
    more for each constant int argument (its type is ``Literal[int]``), +0.2 s of cold compile.
    """
    last = tau.shape[0] - 1
    while k < last and tau[k + 1, TORQUE_T_S] <= t:
        k += 1
    if k == last or t <= tau[k, TORQUE_T_S]:
        return k, (tau[k, TORQUE_JOINT + 0], tau[k, TORQUE_JOINT + 1], tau[k, TORQUE_JOINT + 2], )
    w = (t - tau[k, TORQUE_T_S]) / (tau[k + 1, TORQUE_T_S] - tau[k, TORQUE_T_S])
    return k, (tau[k, TORQUE_JOINT + 0] + w * (tau[k + 1, TORQUE_JOINT + 0] - tau[k, TORQUE_JOINT + 0]), tau[k, TORQUE_JOINT + 1] + w * (tau[k + 1, TORQUE_JOINT + 1] - tau[k, TORQUE_JOINT + 1]), tau[k, TORQUE_JOINT + 2] + w * (tau[k + 1, TORQUE_JOINT + 2] - tau[k, TORQUE_JOINT + 2]), )


@njit(cache=True, fastmath=False, error_model='numpy')
def torques_at(tau, t, out):
    """Array form of _torque_at: the joint torques (dyne*cm) of torque table tau at time t (s) into out."""
    k, T = _torque_at(tau, int(0), t)
    for j in range(N_JOINTS):
        out[j] = T[j]


@njit(cache=True, fastmath=False, error_model='numpy')
def rhs(mode, t, y, p, tau):
    """dy/dt in run mode `mode` (allocating; for scipy's solve_ivp and tests)."""
    dy = np.empty(N_STATE)
    aux = np.empty(N_AUX)
    eval_rhs(mode, y, p, tau, dy, aux)
    return dy



@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _stop_value(mode, k, s, k1, t, P, tau, seg, t0, L, t_f):
    """Stop constraint k after an RK4 step of length t (s) from s at time t0 (s); torques from the
    table tau, searched from its segment seg (at t0)."""
    sc, kc, xc = _advance_call(mode, s, k1, t, P, _torque_at(tau, seg, t0 + 0.5 * t)[1],
                               _torque_at(tau, seg, t0 + t)[1])
    return _constraints_call(sc, xc, L, t_f)[k]


@njit(cache=True, fastmath=False, error_model='numpy')
def _locate(mode, k, s, k1, h, ga, gb, P, tau, seg, t0, L, t_f):
    """Time in (0, h] at which stop constraint k reaches zero inside the step from s (at time t0, s;
    torques from the table tau, its segment seg at t0).

    Bracketed by g_k(s) = ga > 0 and g_k(RK4(s, h)) = gb <= 0: Illinois (roots.illinois_*)
    on g_k along the RK4 step of variable length, to EVENT_XTOL_S or EVENT_MAXITER
    evaluations; the smallest time found with g_k <= 0.
    """
    st = roots.illinois_start(h, ga, gb)
    for _ in range(EVENT_MAXITER):
        if roots.illinois_width(st) <= EVENT_XTOL_S:
            break
        c = roots.illinois_next(st)
        st = roots.illinois_told(st, c, _stop_value(mode, k, s, k1, c, P, tau, seg, t0, L, t_f))
    return roots.illinois_root(st)



#: a run's phase at the friction joint: 0.0 sticking (MODE_LOCKED), +1.0 / -1.0 slipping with its
#: rate positive / negative (MODE_FREE); the trajectory's `phase` column
PHASE_STICK = 0.0
#: what a transition was (_stick_slip): stick -> slip, slip -> stick, slip -> slip the other way
HYBRID_SLIP = 1
HYBRID_STICK = 2
HYBRID_REVERSE = 3
#: the STOP_TABLE rows HOLD_ROW_FIRST .. HOLD_ROW_END - 1 are the hold-torque bounds (the breakaway of
#: a continued run; the rows after them, the foot's contact, stay stops in both phases); index N_CON
#: stands for a slip phase's own event, its rate reaching 0 (_slip_rate)
HOLD_ROW_FIRST = 7
HOLD_ROW_END = 9
SLIP_RATE_ROW = N_CON
#: a phase this short (s; a few of the event locator's tolerance) counts as zero-length for the Zeno
#: guard (HYBRID_MAX_ZERO_PHASES in a row end a run as slip_chatter), and a run that makes more than
#: HYBRID_MAX_TRANSITIONS transitions in all ends so too
HYBRID_ZERO_PHASE_S = 4e-14
HYBRID_MAX_TRANSITIONS = 100000


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _is_transition(hit):
    """Whether the event row hit (a STOP_TABLE row, or SLIP_RATE_ROW) changes a continued run's phase
    (a hold-torque bound: the breakaway; the slip's rate reaching 0) rather than stopping it."""
    return (hit >= HOLD_ROW_FIRST and hit < HOLD_ROW_END) or hit == SLIP_RATE_ROW


@njit(cache=True, fastmath=False, error_model='numpy')
def _phase_stop(g):
    """The first stop constraint of a new phase's start that is already crossed (g[c] <= 0; the
    hold-torque rows aside, which the transition itself decided): its row, or -1 for none. The
    ground's force on the foot jumps at a transition (the accelerations do), so a foot row can be."""
    for c in range(N_CON):
        if g[c] <= 0.0 and not (c >= HOLD_ROW_FIRST and c < HOLD_ROW_END):
            return c
    return -1


@njit(cache=True, fastmath=False, error_model='numpy')
def _slip_table(tau, f):
    """The torque table tau with f (dyne*cm) added to the friction joint's torque at every knot: what a
    slip phase integrates, f = -t_k*d being the kinetic friction against the slip direction d."""
    out = np.empty((tau.shape[0], N_TORQUE))
    for r in range(tau.shape[0]):
        for c in range(N_TORQUE):
            out[r, c] = tau[r, c]
        out[r, TORQUE_JOINT + FRICTION_JOINT] += f
    return out


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _slip_rate(s, d):
    """A slip phase's event value: d times the friction joint's rate (rad/s) in the state tuple s;
    positive while it slips in direction d, zero where it stops (stick or reverse there)."""
    return d * s[5]


@njit(cache=True, fastmath=False, error_model='numpy')
def _phase(d, tau, t_k, t_f):
    """What a phase integrates: (run mode, torque table, the t_f its stop constraints see).

    Stick (d = 0): MODE_LOCKED, the run's table, t_f (its hold-torque rows are the breakaway).
    Slip (d = +-1): MODE_FREE, the table with the kinetic friction -t_k*d on the joint (dyne*cm),
    and t_f = inf: the hold-torque rows are not constraints of a slip (its own event is _slip_rate).
    """
    if d == 0.0:
        return MODE_LOCKED, _slip_table(tau, 0.0), t_f
    return MODE_FREE, _slip_table(tau, -t_k * d), math.inf


@njit(cache=True, fastmath=False, error_model='numpy')
def _stick_slip(d, s, P, T, t_f):
    """The phase after a transition from phase d at the state tuple s: (new d, state, kind).

    T are the joint torques of the run's table at that instant (dyne*cm, no friction in them).
    The locked model's torque needed to hold the joint there, hold = M_j.qdd - b_j (dyne*cm), decides.
    With friction torque f on the joint its acceleration is (M^-1)_jj (f - hold), (M^-1)_jj > 0,
    so under kinetic friction |f| = t_k <= |hold| it moves against the sign of hold: the slip
    direction is d = -sign(hold), and the friction -t_k*d = t_k*sign(hold) opposes it.

    * From stick (d = 0; |hold| reached t_f): slip, d = -sign(hold) -- HYBRID_SLIP.
    * From slip (its rate reached 0): the rate is set to exactly 0; |hold| <= t_f sticks
      (HYBRID_STICK), else it slips on with d = -sign(hold), the other way (HYBRID_REVERSE).
    """
    u = (s[0], s[1], s[2], s[3], s[4], 0.0, )
    # int(): an int64 -- the constant alone (Literal[int]) would compile _deriv_call a second time,
    # +2.7-4.1 s of cold compile (three-link)
    k, x = _deriv_call(int(MODE_LOCKED), u[0], u[1], u[2], u[3], u[4], u[5], P, T)
    hold = x[AUX_HOLD_TORQUE]
    dn = -1.0 if hold > 0.0 else 1.0
    if d == 0.0:
        return dn, u, HYBRID_SLIP
    if abs(hold) <= t_f:
        return PHASE_STICK, u, HYBRID_STICK
    return dn, u, HYBRID_REVERSE


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _slip_rate_after(mode, d, s, k1, t, P, tau, seg, t0):
    """_slip_rate after an RK4 step of length t (s) from s at time t0 (s), torques from the table tau."""
    sc, kc, xc = _advance_call(mode, s, k1, t, P, _torque_at(tau, seg, t0 + 0.5 * t)[1],
                               _torque_at(tau, seg, t0 + t)[1])
    return _slip_rate(sc, d)


@njit(cache=True, fastmath=False, error_model='numpy')
def _locate_rate(mode, d, s, k1, h, ga, gb, P, tau, seg, t0):
    """Time in (0, h] at which a slip in direction d stops (its rate reaches 0) inside the RK4 step
    from s at time t0 (s): Illinois on _slip_rate along the step of variable length, bracketed by
    ga >= 0 at the start and gb <= 0 at the end, as _locate does for the stop constraints."""
    st = roots.illinois_start(h, ga, gb)
    for _ in range(EVENT_MAXITER):
        if roots.illinois_width(st) <= EVENT_XTOL_S:
            break
        c = roots.illinois_next(st)
        st = roots.illinois_told(st, c, _slip_rate_after(mode, d, s, k1, c, P, tau, seg, t0))
    return roots.illinois_root(st)



@njit(cache=True, fastmath=False, error_model='numpy')
def _record(traj, row, t, s, x, phase):
    """Write one TRAJ_COLUMNS row: time t (s), the state tuple s, the aux tuple x, the phase (PHASE_STICK,
    or the slip direction +-1.0). Out of line: a run records from several places, and numba types every
    inlined copy again (compile time; LLVM still inlines it). Row 0 is passed as ``int(0)``: a constant
    (numba's Literal[int]) would compile a second version of it."""
    traj[row, TRAJ_T_S] = t
    for i in range(N_STATE):
        traj[row, TRAJ_STATE + i] = s[i]
    traj[row, TRAJ_BODY_X_CM] = x[AUX_BODY_X_CM]
    traj[row, TRAJ_BODY_Y_CM] = x[AUX_BODY_Y_CM]
    traj[row, TRAJ_HOLD_TORQUE] = x[AUX_HOLD_TORQUE]
    traj[row, TRAJ_GRF_X_DYN] = x[AUX_GRF_X_DYN]
    traj[row, TRAJ_GRF_Y_DYN] = x[AUX_GRF_Y_DYN]
    traj[row, TRAJ_PHASE] = phase


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _foot_track(fmin, rmax, x):
    """The run's least vertical ground force on the foot fmin (dyne) and greatest |F_x|/F_y rmax
    among states with F_y > 0 (NaN: none yet), updated with the aux tuple x of one more state."""
    fy = x[AUX_GRF_Y_DYN]
    if fy < fmin:
        fmin = fy
    if fy > 0.0:
        r = abs(x[AUX_GRF_X_DYN]) / fy
        if not r <= rmax:
            rmax = r
    return fmin, rmax


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _finite(v):
    """Whether every number of the tuple v is finite."""
    for x in v:
        if not math.isfinite(x):
            return False
    return True


@njit(cache=True, fastmath=False, error_model='numpy')
def _fault(mode, s, k1, h, P, T0, Tm, Te):
    """Why the RK4 step of size h (s) from the finite state tuple s (slope k1) gave a state or slope
    that is not finite: REASON_SINGULAR_MASS when the mass matrix solved at s or at one of the
    step's stages is not positive definite (AUX_MASS_OK 0.0 there; the stages' smallest comes with
    the step), else REASON_NON_FINITE (the numbers overflowed). The joint torques at the step's
    start, middle and end are T0, Tm, Te. Out of line: a run calls it once."""
    k, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
    sn, kn, xn = _advance_call(mode, s, k1, h, P, Tm, Te)
    if x[AUX_MASS_OK] == 0.0 or xn[AUX_MASS_OK] == 0.0:
        return REASON_SINGULAR_MASS
    return REASON_NON_FINITE


@njit(cache=True, fastmath=False, error_model='numpy')
def run(mode, y0, p, tau, t_f, settings, h, t_max, traj, y_end, out):
    """Integrate run mode `mode` from y0 with fixed RK4 step h (s) until a stop constraint fires.

    Parameters: mode (MODE_*), p (PARAM_NAMES), tau the joint torques as a table (rows: knots;
    TORQUE_COLUMNS: time s, then each joint's torque dyne*cm; linear between knots, the end
    values held outside it, evaluated at the RK4 stage times; at least one row, times increasing;
    one row: constant torques), t_f
    friction torque (dyne*cm; inf never slips), settings (SETTINGS_FIELDS: rad, cm, event mode), h and
    t_max (s), traj (rows x TRAJ_COLUMNS, or 0 rows for none). With the default event mode
    (EVENT_LOCATED) the stop is located inside the last step by root finding, not rounded to
    the grid; EVENT_GRID_BEFORE ends on the last grid point inside the limits, EVENT_GRID_AFTER
    on the first grid point past them (as a program that checks its constraints only after
    each step would).

    With settings[S_AFTER_SLIP] = AFTER_SLIP_CONTINUE (and mode MODE_LOCKED) the run goes on past a
    slip as a hybrid stick-slip system (solver/hybrid.jinja): the breakaway (a hold-torque row
    crossed) and a slip's end (its rate crossing 0) are located inside the step like a stop, the
    phase changes there (_stick_slip) and the run continues from that instant with a fresh RK4
    grid; a slip integrates MODE_FREE with the kinetic friction -t_k*d (t_k =
    settings[S_FRICTION_KINETIC_DYNE_CM], negative: t_f). OUT_SLIP_EVENTS counts stick -> slip
    transitions, OUT_SLIP_REVERSALS the slips that reversed without sticking, OUT_SLIP_TIME_S the
    time slipping; the partial steps to the transitions count in OUT_STEPS and are recorded.
    HYBRID_MAX_ZERO_PHASES transitions in a row at one instant (phases shorter than HYBRID_ZERO_PHASE_S), or
    more than HYBRID_MAX_TRANSITIONS in all, end the run as REASON_SLIP_CHATTER.

    The state, its slope and the constraint values live in registers (tuples): each step
    evaluates the right-hand side four times, the fourth also being the next step's first
    stage. A step whose state (or aux) is not finite ends the run at the last finite state, with
    REASON_SINGULAR_MASS when the mass matrix at one of that step's stages was not positive
    definite (_fault), else REASON_NON_FINITE. Writes the final state to y_end and OUT_FIELDS to out; returns nothing.
    The ground's force on the foot (aux) is tracked over the run -- the start, every accepted step and
    the end (located, or on the grid) -- into OUT_GRF_Y_MIN_DYN (least F_y, dyne) and
    OUT_FRICTION_RATIO_MAX (greatest |F_x|/F_y while F_y > 0); with S_FOOT_CONTACT 1.0 the run stops
    as foot_lift / foot_slip where F_y would become negative / |F_x| exceed S_FOOT_MU F_y.
    """
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    L = (settings[S_THETA1_LOW_RAD], settings[S_THETA1_HIGH_RAD], settings[S_THETA2_LOW_RAD], settings[S_THETA2_HIGH_RAD], settings[S_THETA3_LOW_RAD], settings[S_THETA3_HIGH_RAD], settings[S_MIN_HEIGHT_CM], settings[S_FOOT_CONTACT], settings[S_FOOT_MU], )
    event_mode = int(settings[S_EVENT_MODE])
    s = (y0[0], y0[1], y0[2], y0[3], y0[4], y0[5],)
    hybrid = int(settings[S_AFTER_SLIP]) == AFTER_SLIP_CONTINUE and mode == MODE_LOCKED
    t_k = settings[S_FRICTION_KINETIC_DYNE_CM]
    if t_k < 0.0:           # not given: the static friction t_f
        t_k = t_f
    d = PHASE_STICK         # the phase: PHASE_STICK (also every run not continued), or the slip direction
    tau_run = tau           # the phase's torque table and the t_f its constraints see (_phase)
    tf_run = t_f
    slips = 0
    reversals = 0
    slip_time = 0.0
    t_slip = 0.0            # when the current slip began (s)
    zero_phases = 0
    transitions = 0
    tb = 0.0                # the RK4 grid restarts at each transition: time (s) and step index of its origin
    sb = 0
    seg, T0 = _torque_at(tau, int(0), 0.0)
    varying = tau.shape[0] > 1          # a one-row table is a constant: its torques stay in registers
    k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
    g = _constraints_call(s, x, L, t_f)
    x_start = x[AUX_BODY_X_CM]
    y_start = x[AUX_BODY_Y_CM]
    fmin, rmax = _foot_track(math.inf, math.nan, x)
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, int(0), 0.0, s, x, d)
        nrow = 1
    reason = REASON_NONE
    for c in range(N_CON):
        if g[c] <= 0.0:
            reason = REASON_FIRST_STOP + c
            break
    if hybrid and reason >= REASON_FIRST_STOP and _is_transition(reason - REASON_FIRST_STOP):
        # it slips at the start (the rows before the hold torque's are all > 0)
        d, s, kind = _stick_slip(PHASE_STICK, s, P, T0, t_f)
        slips = 1
        mode, tau_run, tf_run = _phase(d, tau, t_k, t_f)
        seg, T0 = _torque_at(tau_run, int(0), 0.0)
        k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
        g = _constraints_call(s, x, L, tf_run)
        fmin, rmax = _foot_track(fmin, rmax, x)
        reason = REASON_NONE
        for c in range(N_CON):
            if g[c] <= 0.0:
                reason = REASON_FIRST_STOP + c
                break
    w = 0.0                 # the slip phase's event value (_slip_rate) at s
    t_end = 0.0
    steps = 0
    if reason == REASON_NONE:
        nmax = int(math.ceil(t_max / h))
        reason = REASON_MAX_TIME
        step = 0
        while step < nmax:
            t0 = tb + (step - sb) * h
            if varying:
                segm, Tm = _torque_at(tau_run, seg, t0 + 0.5 * h)
                sege, Te = _torque_at(tau_run, segm, t0 + h)
            else:
                Tm = T0
                Te = T0
                sege = seg
            sn, k1n, xn = _advance(mode, s, k1, h, P, Tm, Te)
            gn = _constraints(sn, xn, L, tf_run)
            wn = _slip_rate(sn, d) if d != PHASE_STICK else 1.0
            if gn[0] > 0.0 and gn[1] > 0.0 and gn[2] > 0.0 and gn[3] > 0.0 and gn[4] > 0.0 and gn[5] > 0.0 and gn[6] > 0.0 and gn[7] > 0.0 and gn[8] > 0.0 and gn[9] > 0.0 and gn[10] > 0.0 and gn[11] > 0.0 and wn > 0.0:
                s = sn
                k1 = k1n
                g = gn
                x = xn
                seg = sege
                steps = step + 1
                w = wn
                t_end = tb + (steps - sb) * h
                step += 1
                fmin, rmax = _foot_track(fmin, rmax, x)
                if nrow < rows:
                    _record(traj, nrow, t_end, s, x, d)
                    nrow += 1
                continue
            if not (_finite(sn) and _finite(xn)):
                # the state (or what it implies) is no longer a number: the last finite state is reported
                reason = _fault(mode, s, k1, h, P, _torque_at(tau_run, seg, t0)[1], Tm, Te)
                t_end = t0
                steps = step
                break
            # a constraint was crossed inside this step: the first one in time stops the run
            hit = -1
            best = h
            for c in range(N_CON):
                if gn[c] <= 0.0:
                    tc = _locate(mode, c, s, k1, h, g[c], gn[c], P, tau_run, seg, t0, L, tf_run)
                    if hit < 0 or tc < best:
                        best = tc
                        hit = c
            if wn <= 0.0:
                tc = _locate_rate(mode, d, s, k1, h, w, wn, P, tau_run, seg, t0)
                if hit < 0 or tc < best:
                    best = tc
                    hit = SLIP_RATE_ROW
            if hybrid and _is_transition(hit):
                # a transition, located like a stop: the phase changes there and the run goes on
                if best < h:
                    sn, k1n, xn = _advance_call(mode, s, k1, best, P, _torque_at(tau_run, seg, t0 + 0.5 * best)[1],
                                                _torque_at(tau_run, seg, t0 + best)[1])
                t_c = t0 + best
                step += 1
                steps = step
                t_end = t_c
                s = sn
                x = xn
                fmin, rmax = _foot_track(fmin, rmax, x)
                if nrow < rows:
                    _record(traj, nrow, t_c, s, x, d)
                    nrow += 1
                zero_phases = zero_phases + 1 if t_c - tb <= HYBRID_ZERO_PHASE_S else 0
                transitions += 1
                if zero_phases >= HYBRID_MAX_ZERO_PHASES or transitions > HYBRID_MAX_TRANSITIONS:
                    reason = REASON_SLIP_CHATTER
                    break
                seg, Tc = _torque_at(tau, seg, t_c)
                d, s, kind = _stick_slip(d, s, P, Tc, t_f)
                if kind == HYBRID_SLIP:
                    slips += 1
                    t_slip = t_c
                elif kind == HYBRID_STICK:
                    slip_time += t_c - t_slip
                else:
                    reversals += 1
                mode, tau_run, tf_run = _phase(d, tau, t_k, t_f)
                T0 = _torque_at(tau_run, seg, t_c)[1]
                k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
                g = _constraints_call(s, x, L, tf_run)
                fmin, rmax = _foot_track(fmin, rmax, x)
                c = _phase_stop(g)
                if c >= 0:          # the new phase starts past a stop (the foot's force jumped): it ends here
                    reason = REASON_FIRST_STOP + c
                    break
                w = 0.0
                tb = t_c
                sb = step
                nmax = sb + int(math.ceil((t_max - tb) / h))
                continue
            reason = REASON_FIRST_STOP + hit
            if event_mode == EVENT_GRID_BEFORE:
                t_end = t0
                steps = step
                break
            if event_mode == EVENT_LOCATED and best < h:
                sn, k1n, xn = _advance_call(mode, s, k1, best, P, _torque_at(tau_run, seg, t0 + 0.5 * best)[1],
                                            _torque_at(tau_run, seg, t0 + best)[1])
            t_end = t0 + (best if event_mode == EVENT_LOCATED else h)
            steps = step + 1
            s = sn
            x = xn
            fmin, rmax = _foot_track(fmin, rmax, x)
            if nrow < rows:
                _record(traj, nrow, t_end, s, x, d)
                nrow += 1
            break
    for i in range(N_STATE):
        y_end[i] = s[i]
    out[OUT_REASON] = reason
    out[OUT_T_END_S] = t_end
    out[OUT_X_START_CM] = x_start
    out[OUT_Y_START_CM] = y_start
    out[OUT_X_END_CM] = x[AUX_BODY_X_CM]
    out[OUT_Y_END_CM] = x[AUX_BODY_Y_CM]
    out[OUT_STEPS] = steps
    out[OUT_ROWS] = nrow
    out[OUT_HOLD_TORQUE_END] = x[AUX_HOLD_TORQUE]
    out[OUT_GRF_Y_MIN_DYN] = fmin
    out[OUT_FRICTION_RATIO_MAX] = rmax
    out[OUT_REJECTED] = 0               # a fixed step is never rejected
    if d != PHASE_STICK:
        slip_time += t_end - t_slip
    out[OUT_SLIP_EVENTS] = slips
    out[OUT_SLIP_REVERSALS] = reversals
    out[OUT_SLIP_TIME_S] = slip_time



#: Dormand-Prince 5(4) (beetleleg_gen.solvers.dopri): stage times as fractions of the step, and
#: scipy RK45's step-size control -- factor SAFETY * err^DP_EXPONENT clipped to [MIN, MAX]
STAGE_C = (0.0, 0.2, 0.3, 0.8, 0.8888888888888888, 1.0, 1.0)
DP_SAFETY = 0.9
DP_MIN_FACTOR = 0.2
DP_MAX_FACTOR = 10.0
DP_EXPONENT = -0.2


@njit(cache=True, fastmath=False, error_model='numpy')
def _dp_step(mode, s, K1, t, h, P, tau, seg, varying, T0, rtol, atol):
    """One Dormand-Prince 5(4) step of size h (s) from the state tuple s at time t (s), whose slope
    K1 is given: (5th-order state, the seven slopes K1..K7, the aux at the new state, error norm).

    The six new stages take turns at one call of the right-hand side (one inlined copy per run
    mode, as _advance). Not inlined into run_dopri5 at numba's level (LLVM may still inline it):
    measured, that costs 1.3 s less cold compile (two-link: 3.2 instead of 4.5 s of CPU for
    run_dopri5) and 0-5 % of a run's time. The sixth stage's input is the new state, so K7 = f(new state) is the next
    step's K1 (FSAL) and the aux returned is the new state's. Torques: T0 (a constant table) or
    the table tau at each stage's time, searched from segment seg (at t). The error norm is scipy's:
    the RMS over the state of (local error estimate) / (atol + max(|s|, |new|) rtol) (a component
    whose estimate is exactly 0 counts 0, even with atol = 0); a step is accepted when it is < 1
    (NaN: never).
    """
    K2 = K1
    K3 = K1
    K4 = K1
    K5 = K1
    K6 = K1
    K7 = K1
    u = s
    x = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, )
    T = T0
    for stage in range(6):
        if varying:
            T = _torque_at(tau, seg, t + STAGE_C[stage + 1] * h)[1]
        if stage == 0:
            u = (s[0] + h * (0.2 * K1[0]), s[1] + h * (0.2 * K1[1]), s[2] + h * (0.2 * K1[2]), s[3] + h * (0.2 * K1[3]), s[4] + h * (0.2 * K1[4]), s[5] + h * (0.2 * K1[5]), )
        elif stage == 1:
            u = (s[0] + h * (0.075 * K1[0] + 0.225 * K2[0]), s[1] + h * (0.075 * K1[1] + 0.225 * K2[1]), s[2] + h * (0.075 * K1[2] + 0.225 * K2[2]), s[3] + h * (0.075 * K1[3] + 0.225 * K2[3]), s[4] + h * (0.075 * K1[4] + 0.225 * K2[4]), s[5] + h * (0.075 * K1[5] + 0.225 * K2[5]), )
        elif stage == 2:
            u = (s[0] + h * (0.9777777777777777 * K1[0] + -3.7333333333333334 * K2[0] + 3.5555555555555554 * K3[0]), s[1] + h * (0.9777777777777777 * K1[1] + -3.7333333333333334 * K2[1] + 3.5555555555555554 * K3[1]), s[2] + h * (0.9777777777777777 * K1[2] + -3.7333333333333334 * K2[2] + 3.5555555555555554 * K3[2]), s[3] + h * (0.9777777777777777 * K1[3] + -3.7333333333333334 * K2[3] + 3.5555555555555554 * K3[3]), s[4] + h * (0.9777777777777777 * K1[4] + -3.7333333333333334 * K2[4] + 3.5555555555555554 * K3[4]), s[5] + h * (0.9777777777777777 * K1[5] + -3.7333333333333334 * K2[5] + 3.5555555555555554 * K3[5]), )
        elif stage == 3:
            u = (s[0] + h * (2.9525986892242035 * K1[0] + -11.595793324188385 * K2[0] + 9.822892851699436 * K3[0] + -0.2908093278463649 * K4[0]), s[1] + h * (2.9525986892242035 * K1[1] + -11.595793324188385 * K2[1] + 9.822892851699436 * K3[1] + -0.2908093278463649 * K4[1]), s[2] + h * (2.9525986892242035 * K1[2] + -11.595793324188385 * K2[2] + 9.822892851699436 * K3[2] + -0.2908093278463649 * K4[2]), s[3] + h * (2.9525986892242035 * K1[3] + -11.595793324188385 * K2[3] + 9.822892851699436 * K3[3] + -0.2908093278463649 * K4[3]), s[4] + h * (2.9525986892242035 * K1[4] + -11.595793324188385 * K2[4] + 9.822892851699436 * K3[4] + -0.2908093278463649 * K4[4]), s[5] + h * (2.9525986892242035 * K1[5] + -11.595793324188385 * K2[5] + 9.822892851699436 * K3[5] + -0.2908093278463649 * K4[5]), )
        elif stage == 4:
            u = (s[0] + h * (2.8462752525252526 * K1[0] + -10.757575757575758 * K2[0] + 8.906422717743473 * K3[0] + 0.2784090909090909 * K4[0] + -0.2735313036020583 * K5[0]), s[1] + h * (2.8462752525252526 * K1[1] + -10.757575757575758 * K2[1] + 8.906422717743473 * K3[1] + 0.2784090909090909 * K4[1] + -0.2735313036020583 * K5[1]), s[2] + h * (2.8462752525252526 * K1[2] + -10.757575757575758 * K2[2] + 8.906422717743473 * K3[2] + 0.2784090909090909 * K4[2] + -0.2735313036020583 * K5[2]), s[3] + h * (2.8462752525252526 * K1[3] + -10.757575757575758 * K2[3] + 8.906422717743473 * K3[3] + 0.2784090909090909 * K4[3] + -0.2735313036020583 * K5[3]), s[4] + h * (2.8462752525252526 * K1[4] + -10.757575757575758 * K2[4] + 8.906422717743473 * K3[4] + 0.2784090909090909 * K4[4] + -0.2735313036020583 * K5[4]), s[5] + h * (2.8462752525252526 * K1[5] + -10.757575757575758 * K2[5] + 8.906422717743473 * K3[5] + 0.2784090909090909 * K4[5] + -0.2735313036020583 * K5[5]), )
        else:
            u = (s[0] + h * (0.09114583333333333 * K1[0] + 0.44923629829290207 * K3[0] + 0.6510416666666666 * K4[0] + -0.322376179245283 * K5[0] + 0.13095238095238096 * K6[0]), s[1] + h * (0.09114583333333333 * K1[1] + 0.44923629829290207 * K3[1] + 0.6510416666666666 * K4[1] + -0.322376179245283 * K5[1] + 0.13095238095238096 * K6[1]), s[2] + h * (0.09114583333333333 * K1[2] + 0.44923629829290207 * K3[2] + 0.6510416666666666 * K4[2] + -0.322376179245283 * K5[2] + 0.13095238095238096 * K6[2]), s[3] + h * (0.09114583333333333 * K1[3] + 0.44923629829290207 * K3[3] + 0.6510416666666666 * K4[3] + -0.322376179245283 * K5[3] + 0.13095238095238096 * K6[3]), s[4] + h * (0.09114583333333333 * K1[4] + 0.44923629829290207 * K3[4] + 0.6510416666666666 * K4[4] + -0.322376179245283 * K5[4] + 0.13095238095238096 * K6[4]), s[5] + h * (0.09114583333333333 * K1[5] + 0.44923629829290207 * K3[5] + 0.6510416666666666 * K4[5] + -0.322376179245283 * K5[5] + 0.13095238095238096 * K6[5]), )
        if mode == MODE_LOCKED:
            k, x = _deriv_locked(u[0], u[1], u[2], u[3], u[4], u[5], P, T)
        else:
            k, x = _deriv_free(u[0], u[1], u[2], u[3], u[4], u[5], P, T)
        if stage == 0:
            K2 = k
        elif stage == 1:
            K3 = k
        elif stage == 2:
            K4 = k
        elif stage == 3:
            K5 = k
        elif stage == 4:
            K6 = k
        else:
            K7 = k
    err = 0.0
    e = h * (-0.0012326388888888888 * K1[0] + 0.0042527702905061394 * K3[0] + -0.03697916666666667 * K4[0] + 0.05086379716981132 * K5[0] + -0.0419047619047619 * K6[0] + 0.025 * K7[0])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[0]), abs(u[0])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[1] + 0.0042527702905061394 * K3[1] + -0.03697916666666667 * K4[1] + 0.05086379716981132 * K5[1] + -0.0419047619047619 * K6[1] + 0.025 * K7[1])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[1]), abs(u[1])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[2] + 0.0042527702905061394 * K3[2] + -0.03697916666666667 * K4[2] + 0.05086379716981132 * K5[2] + -0.0419047619047619 * K6[2] + 0.025 * K7[2])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[2]), abs(u[2])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[3] + 0.0042527702905061394 * K3[3] + -0.03697916666666667 * K4[3] + 0.05086379716981132 * K5[3] + -0.0419047619047619 * K6[3] + 0.025 * K7[3])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[3]), abs(u[3])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[4] + 0.0042527702905061394 * K3[4] + -0.03697916666666667 * K4[4] + 0.05086379716981132 * K5[4] + -0.0419047619047619 * K6[4] + 0.025 * K7[4])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[4]), abs(u[4])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[5] + 0.0042527702905061394 * K3[5] + -0.03697916666666667 * K4[5] + 0.05086379716981132 * K5[5] + -0.0419047619047619 * K6[5] + 0.025 * K7[5])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[5]), abs(u[5])) * rtol
        err += e * e
    err = math.sqrt(err / N_STATE)
    return u, (K1, K2, K3, K4, K5, K6, K7), x, err



@njit(cache=True, fastmath=False, error_model='numpy')
def _dp_step_call(mode, s, K1, t, h, P, tau, seg, varying, T0, rtol, atol):
    """_dp_step out of line, its slopes by _deriv_call (same arithmetic, same bits), for _dp_fault;
    its aux's mass_ok is the smallest of the six stages'."""
    K2 = K1
    K3 = K1
    K4 = K1
    K5 = K1
    K6 = K1
    K7 = K1
    u = s
    x = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, )
    ok = 1.0
    T = T0
    for stage in range(6):
        if varying:
            T = _torque_at(tau, seg, t + STAGE_C[stage + 1] * h)[1]
        if stage == 0:
            u = (s[0] + h * (0.2 * K1[0]), s[1] + h * (0.2 * K1[1]), s[2] + h * (0.2 * K1[2]), s[3] + h * (0.2 * K1[3]), s[4] + h * (0.2 * K1[4]), s[5] + h * (0.2 * K1[5]), )
        elif stage == 1:
            u = (s[0] + h * (0.075 * K1[0] + 0.225 * K2[0]), s[1] + h * (0.075 * K1[1] + 0.225 * K2[1]), s[2] + h * (0.075 * K1[2] + 0.225 * K2[2]), s[3] + h * (0.075 * K1[3] + 0.225 * K2[3]), s[4] + h * (0.075 * K1[4] + 0.225 * K2[4]), s[5] + h * (0.075 * K1[5] + 0.225 * K2[5]), )
        elif stage == 2:
            u = (s[0] + h * (0.9777777777777777 * K1[0] + -3.7333333333333334 * K2[0] + 3.5555555555555554 * K3[0]), s[1] + h * (0.9777777777777777 * K1[1] + -3.7333333333333334 * K2[1] + 3.5555555555555554 * K3[1]), s[2] + h * (0.9777777777777777 * K1[2] + -3.7333333333333334 * K2[2] + 3.5555555555555554 * K3[2]), s[3] + h * (0.9777777777777777 * K1[3] + -3.7333333333333334 * K2[3] + 3.5555555555555554 * K3[3]), s[4] + h * (0.9777777777777777 * K1[4] + -3.7333333333333334 * K2[4] + 3.5555555555555554 * K3[4]), s[5] + h * (0.9777777777777777 * K1[5] + -3.7333333333333334 * K2[5] + 3.5555555555555554 * K3[5]), )
        elif stage == 3:
            u = (s[0] + h * (2.9525986892242035 * K1[0] + -11.595793324188385 * K2[0] + 9.822892851699436 * K3[0] + -0.2908093278463649 * K4[0]), s[1] + h * (2.9525986892242035 * K1[1] + -11.595793324188385 * K2[1] + 9.822892851699436 * K3[1] + -0.2908093278463649 * K4[1]), s[2] + h * (2.9525986892242035 * K1[2] + -11.595793324188385 * K2[2] + 9.822892851699436 * K3[2] + -0.2908093278463649 * K4[2]), s[3] + h * (2.9525986892242035 * K1[3] + -11.595793324188385 * K2[3] + 9.822892851699436 * K3[3] + -0.2908093278463649 * K4[3]), s[4] + h * (2.9525986892242035 * K1[4] + -11.595793324188385 * K2[4] + 9.822892851699436 * K3[4] + -0.2908093278463649 * K4[4]), s[5] + h * (2.9525986892242035 * K1[5] + -11.595793324188385 * K2[5] + 9.822892851699436 * K3[5] + -0.2908093278463649 * K4[5]), )
        elif stage == 4:
            u = (s[0] + h * (2.8462752525252526 * K1[0] + -10.757575757575758 * K2[0] + 8.906422717743473 * K3[0] + 0.2784090909090909 * K4[0] + -0.2735313036020583 * K5[0]), s[1] + h * (2.8462752525252526 * K1[1] + -10.757575757575758 * K2[1] + 8.906422717743473 * K3[1] + 0.2784090909090909 * K4[1] + -0.2735313036020583 * K5[1]), s[2] + h * (2.8462752525252526 * K1[2] + -10.757575757575758 * K2[2] + 8.906422717743473 * K3[2] + 0.2784090909090909 * K4[2] + -0.2735313036020583 * K5[2]), s[3] + h * (2.8462752525252526 * K1[3] + -10.757575757575758 * K2[3] + 8.906422717743473 * K3[3] + 0.2784090909090909 * K4[3] + -0.2735313036020583 * K5[3]), s[4] + h * (2.8462752525252526 * K1[4] + -10.757575757575758 * K2[4] + 8.906422717743473 * K3[4] + 0.2784090909090909 * K4[4] + -0.2735313036020583 * K5[4]), s[5] + h * (2.8462752525252526 * K1[5] + -10.757575757575758 * K2[5] + 8.906422717743473 * K3[5] + 0.2784090909090909 * K4[5] + -0.2735313036020583 * K5[5]), )
        else:
            u = (s[0] + h * (0.09114583333333333 * K1[0] + 0.44923629829290207 * K3[0] + 0.6510416666666666 * K4[0] + -0.322376179245283 * K5[0] + 0.13095238095238096 * K6[0]), s[1] + h * (0.09114583333333333 * K1[1] + 0.44923629829290207 * K3[1] + 0.6510416666666666 * K4[1] + -0.322376179245283 * K5[1] + 0.13095238095238096 * K6[1]), s[2] + h * (0.09114583333333333 * K1[2] + 0.44923629829290207 * K3[2] + 0.6510416666666666 * K4[2] + -0.322376179245283 * K5[2] + 0.13095238095238096 * K6[2]), s[3] + h * (0.09114583333333333 * K1[3] + 0.44923629829290207 * K3[3] + 0.6510416666666666 * K4[3] + -0.322376179245283 * K5[3] + 0.13095238095238096 * K6[3]), s[4] + h * (0.09114583333333333 * K1[4] + 0.44923629829290207 * K3[4] + 0.6510416666666666 * K4[4] + -0.322376179245283 * K5[4] + 0.13095238095238096 * K6[4]), s[5] + h * (0.09114583333333333 * K1[5] + 0.44923629829290207 * K3[5] + 0.6510416666666666 * K4[5] + -0.322376179245283 * K5[5] + 0.13095238095238096 * K6[5]), )
        k, x = _deriv_call(mode, u[0], u[1], u[2], u[3], u[4], u[5], P, T)
        ok = min(ok, x[AUX_MASS_OK])
        if stage == 0:
            K2 = k
        elif stage == 1:
            K3 = k
        elif stage == 2:
            K4 = k
        elif stage == 3:
            K5 = k
        elif stage == 4:
            K6 = k
        else:
            K7 = k
    err = 0.0
    e = h * (-0.0012326388888888888 * K1[0] + 0.0042527702905061394 * K3[0] + -0.03697916666666667 * K4[0] + 0.05086379716981132 * K5[0] + -0.0419047619047619 * K6[0] + 0.025 * K7[0])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[0]), abs(u[0])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[1] + 0.0042527702905061394 * K3[1] + -0.03697916666666667 * K4[1] + 0.05086379716981132 * K5[1] + -0.0419047619047619 * K6[1] + 0.025 * K7[1])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[1]), abs(u[1])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[2] + 0.0042527702905061394 * K3[2] + -0.03697916666666667 * K4[2] + 0.05086379716981132 * K5[2] + -0.0419047619047619 * K6[2] + 0.025 * K7[2])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[2]), abs(u[2])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[3] + 0.0042527702905061394 * K3[3] + -0.03697916666666667 * K4[3] + 0.05086379716981132 * K5[3] + -0.0419047619047619 * K6[3] + 0.025 * K7[3])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[3]), abs(u[3])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[4] + 0.0042527702905061394 * K3[4] + -0.03697916666666667 * K4[4] + 0.05086379716981132 * K5[4] + -0.0419047619047619 * K6[4] + 0.025 * K7[4])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[4]), abs(u[4])) * rtol
        err += e * e
    e = h * (-0.0012326388888888888 * K1[5] + 0.0042527702905061394 * K3[5] + -0.03697916666666667 * K4[5] + 0.05086379716981132 * K5[5] + -0.0419047619047619 * K6[5] + 0.025 * K7[5])
    if e != 0.0:                        # atol = 0 and a component 0 at both ends (a locked rate): no error
        e /= atol + max(abs(s[5]), abs(u[5])) * rtol
        err += e * e
    err = math.sqrt(err / N_STATE)
    return u, (K1, K2, K3, K4, K5, K6, K7), (x[AUX_HOLD_TORQUE], x[AUX_BODY_X_CM], x[AUX_BODY_Y_CM], ok, x[AUX_GRF_X_DYN], x[AUX_GRF_Y_DYN], ), err



@njit(cache=True, fastmath=False, error_model='numpy')
def _dp_fault(mode, s, K1, t, h, P, tau, seg, varying, T0, rtol, atol):
    """Why the step size fell below its floor from the finite state s at time t: REASON_SINGULAR_MASS
    when the mass matrix at s or at a stage of the last step tried (size h, s) was not positive
    definite, else REASON_NON_FINITE (the numbers overflowed, or the solution cannot be resolved
    in floating point). Out of line: a run calls it once."""
    k, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0 if not varying else _torque_at(tau, seg, t)[1])
    sn, K, xn, err = _dp_step_call(mode, s, K1, t, h, P, tau, seg, varying, T0, rtol, atol)
    if x[AUX_MASS_OK] == 0.0 or xn[AUX_MASS_OK] == 0.0:
        return REASON_SINGULAR_MASS
    return REASON_NON_FINITE


@njit(cache=True, fastmath=False, error_model='numpy')
def _dp_initial_step(mode, s, K1, t, t_end, P, tau, seg, varying, T0, rtol, atol):
    """The first step (s) from state s at time t with slope K1, at most t_end - t: scipy's
    select_initial_step (Hairer, Norsett & Wanner, sec. II.4) for an error estimator of order 4.
    One more evaluation of the right-hand side, out of line."""
    d0 = 0.0
    d1 = 0.0
    for i in range(N_STATE):
        sc = atol + abs(s[i]) * rtol
        if sc > 0.0:                    # atol = 0: a component at 0 does not count
            d0 += (s[i] / sc) ** 2
            d1 += (K1[i] / sc) ** 2
    d0 = math.sqrt(d0 / N_STATE)
    d1 = math.sqrt(d1 / N_STATE)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_end - t)
    u = (s[0] + h0 * K1[0], s[1] + h0 * K1[1], s[2] + h0 * K1[2], s[3] + h0 * K1[3], s[4] + h0 * K1[4], s[5] + h0 * K1[5], )
    T = T0 if not varying else _torque_at(tau, seg, t + h0)[1]
    k, x = _deriv_call(mode, u[0], u[1], u[2], u[3], u[4], u[5], P, T)
    d2 = 0.0
    for i in range(N_STATE):
        sc = atol + abs(s[i]) * rtol
        if sc > 0.0:
            d2 += ((k[i] - K1[i]) / sc) ** 2
    d2 = math.sqrt(d2 / N_STATE) / h0
    if not math.isfinite(d2):
        h1 = h0 * 1e-3
    elif d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5)
    return min(100.0 * h0, h1, t_end - t)


@njit(cache=True, fastmath=False, error_model='numpy')
def _dense_coeffs(K):
    """The dense output of a step with slopes K = (K1, ..., K7): the coefficients (Q1, Q2, Q3, Q4) of
    y(t + tau) = y + tau (Q1 + th (Q2 + th (Q3 + th Q4))), th = tau / h (beetleleg_gen.solvers.dopri.P)."""
    K1, K2, K3, K4, K5, K6, K7 = K
    return (
        (1.0 * K1[0], 1.0 * K1[1], 1.0 * K1[2], 1.0 * K1[3], 1.0 * K1[4], 1.0 * K1[5], ),
        (-2.8535800653862835 * K1[0] + 4.023133379230305 * K3[0] + -3.7324019615885042 * K4[0] + 2.5548038301849423 * K5[0] + -1.3744241142186024 * K6[0] + 1.3824689317781436 * K7[0], -2.8535800653862835 * K1[1] + 4.023133379230305 * K3[1] + -3.7324019615885042 * K4[1] + 2.5548038301849423 * K5[1] + -1.3744241142186024 * K6[1] + 1.3824689317781436 * K7[1], -2.8535800653862835 * K1[2] + 4.023133379230305 * K3[2] + -3.7324019615885042 * K4[2] + 2.5548038301849423 * K5[2] + -1.3744241142186024 * K6[2] + 1.3824689317781436 * K7[2], -2.8535800653862835 * K1[3] + 4.023133379230305 * K3[3] + -3.7324019615885042 * K4[3] + 2.5548038301849423 * K5[3] + -1.3744241142186024 * K6[3] + 1.3824689317781436 * K7[3], -2.8535800653862835 * K1[4] + 4.023133379230305 * K3[4] + -3.7324019615885042 * K4[4] + 2.5548038301849423 * K5[4] + -1.3744241142186024 * K6[4] + 1.3824689317781436 * K7[4], -2.8535800653862835 * K1[5] + 4.023133379230305 * K3[5] + -3.7324019615885042 * K4[5] + 2.5548038301849423 * K5[5] + -1.3744241142186024 * K6[5] + 1.3824689317781436 * K7[5], ),
        (3.0717434641059005 * K1[0] + -6.249321565289 * K3[0] + 10.068970589843675 * K4[0] + -6.399112377351017 * K5[0] + 3.272657752246729 * K6[0] + -3.764937863556287 * K7[0], 3.0717434641059005 * K1[1] + -6.249321565289 * K3[1] + 10.068970589843675 * K4[1] + -6.399112377351017 * K5[1] + 3.272657752246729 * K6[1] + -3.764937863556287 * K7[1], 3.0717434641059005 * K1[2] + -6.249321565289 * K3[2] + 10.068970589843675 * K4[2] + -6.399112377351017 * K5[2] + 3.272657752246729 * K6[2] + -3.764937863556287 * K7[2], 3.0717434641059005 * K1[3] + -6.249321565289 * K3[3] + 10.068970589843675 * K4[3] + -6.399112377351017 * K5[3] + 3.272657752246729 * K6[3] + -3.764937863556287 * K7[3], 3.0717434641059005 * K1[4] + -6.249321565289 * K3[4] + 10.068970589843675 * K4[4] + -6.399112377351017 * K5[4] + 3.272657752246729 * K6[4] + -3.764937863556287 * K7[4], 3.0717434641059005 * K1[5] + -6.249321565289 * K3[5] + 10.068970589843675 * K4[5] + -6.399112377351017 * K5[5] + 3.272657752246729 * K6[5] + -3.764937863556287 * K7[5], ),
        (-1.1270175653862835 * K1[0] + 2.675424484351598 * K3[0] + -5.685526961588504 * K4[0] + 3.5219323679207912 * K5[0] + -1.7672812570757455 * K6[0] + 2.382468931778144 * K7[0], -1.1270175653862835 * K1[1] + 2.675424484351598 * K3[1] + -5.685526961588504 * K4[1] + 3.5219323679207912 * K5[1] + -1.7672812570757455 * K6[1] + 2.382468931778144 * K7[1], -1.1270175653862835 * K1[2] + 2.675424484351598 * K3[2] + -5.685526961588504 * K4[2] + 3.5219323679207912 * K5[2] + -1.7672812570757455 * K6[2] + 2.382468931778144 * K7[2], -1.1270175653862835 * K1[3] + 2.675424484351598 * K3[3] + -5.685526961588504 * K4[3] + 3.5219323679207912 * K5[3] + -1.7672812570757455 * K6[3] + 2.382468931778144 * K7[3], -1.1270175653862835 * K1[4] + 2.675424484351598 * K3[4] + -5.685526961588504 * K4[4] + 3.5219323679207912 * K5[4] + -1.7672812570757455 * K6[4] + 2.382468931778144 * K7[4], -1.1270175653862835 * K1[5] + 2.675424484351598 * K3[5] + -5.685526961588504 * K4[5] + 3.5219323679207912 * K5[5] + -1.7672812570757455 * K6[5] + 2.382468931778144 * K7[5], ),
    )


@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _dense_at(s, Q, h, tau):
    """The dense output at tau (s) into the step of size h from s (4th order; Q from _dense_coeffs)."""
    th = tau / h
    Q1, Q2, Q3, Q4 = Q
    return (s[0] + tau * (Q1[0] + th * (Q2[0] + th * (Q3[0] + th * Q4[0]))), s[1] + tau * (Q1[1] + th * (Q2[1] + th * (Q3[1] + th * Q4[1]))), s[2] + tau * (Q1[2] + th * (Q2[2] + th * (Q3[2] + th * Q4[2]))), s[3] + tau * (Q1[3] + th * (Q2[3] + th * (Q3[3] + th * Q4[3]))), s[4] + tau * (Q1[4] + th * (Q2[4] + th * (Q3[4] + th * Q4[4]))), s[5] + tau * (Q1[5] + th * (Q2[5] + th * (Q3[5] + th * Q4[5]))), )


@njit(cache=True, fastmath=False, error_model='numpy')
def _dense_state(mode, s, Q, h, tau, P, tau_table, seg, varying, T0, t0):
    """(state, aux, torques) of the dense output at tau (s) into the step from s at time t0: the aux
    (hold torque, body position) from the right-hand side at the interpolated state."""
    u = _dense_at(s, Q, h, tau)
    T = T0 if not varying else _torque_at(tau_table, seg, t0 + tau)[1]
    k, x = _deriv_call(mode, u[0], u[1], u[2], u[3], u[4], u[5], P, T)
    return u, x, T


@njit(cache=True, fastmath=False, error_model='numpy')
def _dense_locate(mode, c, s, Q, h, ga, gb, P, tau_table, seg, varying, T0, t0, L, t_f):
    """Time in (0, h] at which stop constraint c reaches zero on the dense output of the step of size
    h from s (at time t0, s): bracketed by ga > 0 at the step's start and gb <= 0 at its end; Illinois
    (roots.illinois_*) to EVENT_XTOL_S or EVENT_MAXITER evaluations, each taking the right-hand side
    at the interpolated state for the aux the constraint reads; the smallest time found with
    g_c <= 0."""
    st = roots.illinois_start(h, ga, gb)
    for _ in range(EVENT_MAXITER):
        if roots.illinois_width(st) <= EVENT_XTOL_S:
            break
        tc = roots.illinois_next(st)
        u, x, T = _dense_state(mode, s, Q, h, tc, P, tau_table, seg, varying, T0, t0)
        st = roots.illinois_told(st, tc, _constraints_call(u, x, L, t_f)[c])
    return roots.illinois_root(st)


@njit(cache=True, fastmath=False, error_model='numpy')
def _transition(mode, c, t, s, x, P, T, t_f, settings):
    """The hybrid hook: what happens when stop constraint c (STOP_TABLE row) fires at time t (s) in
    run mode `mode`, the located state tuple s with its aux x, parameters P, joint torques T
    (dyne*cm), friction torque t_f (dyne*cm) and the run's settings array.

    Returns (reason, new_mode, new_state): reason != REASON_NONE ends the run with that OUT_REASON;
    REASON_NONE continues the run in run mode new_mode from new_state (a tuple like s) at the same
    time t -- run_dopri5 then restarts its integrator there (a new first step, the slope evaluated
    again). Today every constraint stops the run (REASON_FIRST_STOP + c); a hybrid model's phase
    changes (stick-slip at the friction joint) replace this function.
    """
    return REASON_FIRST_STOP + c, mode, s


@njit(cache=True, fastmath=False, error_model='numpy')
def _dense_locate_rate(s, Q, h, d, ga, gb):
    """Time in (0, h] at which a slip in direction d stops (_slip_rate reaches 0) on the dense output
    of the step of size h from s: bracketed by ga >= 0 and gb <= 0, Illinois as _dense_locate (the
    rate is a state component: no right-hand side needed)."""
    st = roots.illinois_start(h, ga, gb)
    for _ in range(EVENT_MAXITER):
        if roots.illinois_width(st) <= EVENT_XTOL_S:
            break
        tc = roots.illinois_next(st)
        st = roots.illinois_told(st, tc, _slip_rate(_dense_at(s, Q, h, tc), d))
    return roots.illinois_root(st)


@njit(cache=True, fastmath=False, error_model='numpy')
def run_dopri5(mode, y0, p, tau, t_f, settings, rtol, atol, t_max, traj, y_end, out):
    """Integrate run mode `mode` from y0 with the adaptive Dormand-Prince 5(4) pair until a stop
    constraint fires: run() with the fixed step h replaced by error control to relative tolerance
    rtol and absolute tolerance atol (on each state component, rad and rad/s).

    Same arguments (but rtol, atol for h), trajectory and OUT_FIELDS as run(): traj rows are the
    start, every accepted step and the located end (and at a transition that continues the run two
    rows of the same time: the state before it and the new one); OUT_STEPS counts accepted steps
    (the one cut short by the stop included, as run() counts its last step), OUT_REJECTED rejected
    ones. Steps follow scipy's RK45 (error norm, SAFETY, MIN/MAX factor, no growth right
    after a rejection, initial step by _dp_initial_step); the last step is cut to end at t_max
    (REASON_MAX_TIME). After each accepted step the constraints are evaluated at its end (the FSAL
    slope's aux); one that crossed zero is located on the step's dense output (_dense_locate) and
    the first in time decides: with EVENT_LOCATED the run ends there, on the dense output (with
    EVENT_GRID_BEFORE / EVENT_GRID_AFTER at the step's start / end). At a located event
    _transition is asked what happens: a stop, or a new run mode and state from which the
    integration restarts (a constraint at or below zero right after a restart fires again only
    after it has been positive). A step whose error norm is not finite is rejected (step x
    DP_MIN_FACTOR); when the step falls below 10 ulps of t (or is NaN: a slope not finite at the
    start) the run ends at the last accepted state with REASON_SINGULAR_MASS or REASON_NON_FINITE
    (_dp_fault). The ground's force on the foot is tracked as run() tracks it (_foot_track: the
    start, every accepted step, the end) into OUT_GRF_Y_MIN_DYN and OUT_FRICTION_RATIO_MAX.

    With settings[S_AFTER_SLIP] = AFTER_SLIP_CONTINUE (and mode MODE_LOCKED) the run goes on past a
    slip as in run() (solver/hybrid.jinja): the breakaway (a hold-torque row) and the end of a slip
    (_slip_rate reaching 0, located on the dense output by _dense_locate_rate) change the phase
    (_stick_slip, _phase) and the integrator restarts there; the slip counters as in run(). The
    foot's force is tracked on both sides of a transition, and a new phase that starts with a foot
    row already crossed (the force jumps with the accelerations) ends the run there with that stop.
    """
    P = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],)
    L = (settings[S_THETA1_LOW_RAD], settings[S_THETA1_HIGH_RAD], settings[S_THETA2_LOW_RAD], settings[S_THETA2_HIGH_RAD], settings[S_THETA3_LOW_RAD], settings[S_THETA3_HIGH_RAD], settings[S_MIN_HEIGHT_CM], settings[S_FOOT_CONTACT], settings[S_FOOT_MU], )
    event_mode = int(settings[S_EVENT_MODE])
    s = (y0[0], y0[1], y0[2], y0[3], y0[4], y0[5],)
    hybrid = int(settings[S_AFTER_SLIP]) == AFTER_SLIP_CONTINUE and mode == MODE_LOCKED
    t_k = settings[S_FRICTION_KINETIC_DYNE_CM]
    if t_k < 0.0:           # not given: the static friction t_f
        t_k = t_f
    d = PHASE_STICK
    tau_run = tau
    tf_run = t_f
    slips = 0
    reversals = 0
    slip_time = 0.0
    t_slip = 0.0
    zero_phases = 0
    transitions = 0
    t_phase = 0.0           # when the current phase began (s)
    seg, T0 = _torque_at(tau, int(0), 0.0)
    varying = tau.shape[0] > 1          # a one-row table is a constant: its torques stay in registers
    k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
    g = _constraints_call(s, x, L, t_f)
    x_start = x[AUX_BODY_X_CM]
    y_start = x[AUX_BODY_Y_CM]
    fmin, rmax = _foot_track(math.inf, math.nan, x)
    rows = traj.shape[0]
    nrow = 0
    if rows > 0:
        _record(traj, int(0), 0.0, s, x, d)
        nrow = 1
    reason = REASON_NONE
    for c in range(N_CON):
        if g[c] <= 0.0:
            reason = REASON_FIRST_STOP + c
            break
    if hybrid and reason >= REASON_FIRST_STOP and _is_transition(reason - REASON_FIRST_STOP):
        d, s, kind = _stick_slip(PHASE_STICK, s, P, T0, t_f)      # it slips at the start
        slips = 1
        mode, tau_run, tf_run = _phase(d, tau, t_k, t_f)
        seg, T0 = _torque_at(tau_run, int(0), 0.0)
        k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
        g = _constraints_call(s, x, L, tf_run)
        fmin, rmax = _foot_track(fmin, rmax, x)
        reason = REASON_NONE
        for c in range(N_CON):
            if g[c] <= 0.0:
                reason = REASON_FIRST_STOP + c
                break
    w = 0.0                 # the slip phase's event value (_slip_rate) at s
    t = 0.0
    steps = 0
    rejected = 0
    h = 0.0
    if reason == REASON_NONE:
        h = _dp_initial_step(mode, s, k1, t, t_max, P, tau_run, seg, varying, T0, rtol, atol)
    after_reject = False
    while reason == REASON_NONE:
        if t >= t_max:
            reason = REASON_MAX_TIME
            break
        if not h >= 10.0 * max(abs(t) * 2.220446049250313e-16, 5e-324):       # NaN too: no step to take
            reason = _dp_fault(mode, s, k1, t, h, P, tau_run, seg, varying, T0, rtol, atol)
            break
        last = h >= t_max - t
        if last:
            h = t_max - t
        sn, K, xn, err = _dp_step(mode, s, k1, t, h, P, tau_run, seg, varying, T0, rtol, atol)
        if not err < 1.0:
            rejected += 1
            after_reject = True
            h = h * (max(DP_MIN_FACTOR, DP_SAFETY * err ** DP_EXPONENT) if math.isfinite(err) else DP_MIN_FACTOR)
            continue
        if err == 0.0:
            factor = DP_MAX_FACTOR
        else:
            factor = min(DP_MAX_FACTOR, DP_SAFETY * err ** DP_EXPONENT)
        if after_reject:
            factor = min(1.0, factor)
        after_reject = False
        t_new = t_max if last else t + h
        steps += 1
        gn = _constraints(sn, xn, L, tf_run)
        wn = _slip_rate(sn, d) if d != PHASE_STICK else 1.0
        if (gn[0] > 0.0 or g[0] <= 0.0) and (gn[1] > 0.0 or g[1] <= 0.0) and (gn[2] > 0.0 or g[2] <= 0.0) and (gn[3] > 0.0 or g[3] <= 0.0) and (gn[4] > 0.0 or g[4] <= 0.0) and (gn[5] > 0.0 or g[5] <= 0.0) and (gn[6] > 0.0 or g[6] <= 0.0) and (gn[7] > 0.0 or g[7] <= 0.0) and (gn[8] > 0.0 or g[8] <= 0.0) and (gn[9] > 0.0 or g[9] <= 0.0) and (gn[10] > 0.0 or g[10] <= 0.0) and (gn[11] > 0.0 or g[11] <= 0.0) and wn > 0.0:
            s = sn
            k1 = K[6]
            x = xn
            g = gn
            w = wn
            t = t_new
            fmin, rmax = _foot_track(fmin, rmax, x)
            if varying:
                seg, T0 = _torque_at(tau_run, seg, t)
            if nrow < rows:
                _record(traj, nrow, t, s, x, d)
                nrow += 1
            h = h * factor
            continue
        # a constraint crossed zero inside this step: locate each on the dense output, the first in time wins
        Q = _dense_coeffs(K)
        hit = -1
        best = h
        for c in range(N_CON):
            if gn[c] <= 0.0 and g[c] > 0.0:
                tc = _dense_locate(mode, c, s, Q, h, g[c], gn[c], P, tau_run, seg, varying, T0, t, L, tf_run)
                if hit < 0 or tc < best:
                    best = tc
                    hit = c
        if wn <= 0.0:
            tc = _dense_locate_rate(s, Q, h, d, w, wn)
            if hit < 0 or tc < best:
                best = tc
                hit = SLIP_RATE_ROW
        if event_mode == EVENT_GRID_BEFORE:
            steps -= 1
            reason = REASON_FIRST_STOP + hit
            break
        if event_mode == EVENT_LOCATED and best < h:
            se, xe, Te = _dense_state(mode, s, Q, h, best, P, tau_run, seg, varying, T0, t)
            te = t + best
        else:
            se = sn
            xe = xn
            te = t_new
            Te = T0 if not varying else _torque_at(tau_run, seg, te)[1]
        if nrow < rows:
            _record(traj, nrow, te, se, xe, d)
            nrow += 1
        if event_mode != EVENT_GRID_BEFORE:
            fmin, rmax = _foot_track(fmin, rmax, xe)
        if hybrid and _is_transition(hit):
            # a stick-slip transition: the phase changes at te and the integrator restarts there
            s = se
            x = xe
            zero_phases = zero_phases + 1 if te - t_phase <= HYBRID_ZERO_PHASE_S else 0
            transitions += 1
            t = te
            if zero_phases >= HYBRID_MAX_ZERO_PHASES or transitions > HYBRID_MAX_TRANSITIONS:
                reason = REASON_SLIP_CHATTER
                break
            seg, Tc = _torque_at(tau, seg, t)
            d, s, kind = _stick_slip(d, s, P, Tc, t_f)
            if kind == HYBRID_SLIP:
                slips += 1
                t_slip = t
            elif kind == HYBRID_STICK:
                slip_time += t - t_slip
            else:
                reversals += 1
            t_phase = t
            mode, tau_run, tf_run = _phase(d, tau, t_k, t_f)
            T0 = _torque_at(tau_run, seg, t)[1]
            k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
            g = _constraints_call(s, x, L, tf_run)
            fmin, rmax = _foot_track(fmin, rmax, x)
            c = _phase_stop(g)
            if c >= 0:          # the new phase starts past a stop (the foot's force jumped): it ends here
                reason = REASON_FIRST_STOP + c
                break
            w = 0.0
            h = _dp_initial_step(mode, s, k1, t, t_max, P, tau_run, seg, varying, T0, rtol, atol)
            after_reject = False
            continue
        reason, mode, se = _transition(mode, hit, te, se, xe, P, Te, t_f, settings)
        s = se
        x = xe
        t = te
        if reason != REASON_NONE:
            break
        # a hybrid transition: restart the integrator in the new mode from the new state
        if varying:
            seg, T0 = _torque_at(tau_run, seg, t)
        k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T0)
        g = _constraints_call(s, x, L, tf_run)
        if nrow < rows:
            _record(traj, nrow, t, s, x, d)
            nrow += 1
        h = _dp_initial_step(mode, s, k1, t, t_max, P, tau_run, seg, varying, T0, rtol, atol)
        after_reject = False
    for i in range(N_STATE):
        y_end[i] = s[i]
    out[OUT_REASON] = reason
    out[OUT_T_END_S] = t
    out[OUT_X_START_CM] = x_start
    out[OUT_Y_START_CM] = y_start
    out[OUT_X_END_CM] = x[AUX_BODY_X_CM]
    out[OUT_Y_END_CM] = x[AUX_BODY_Y_CM]
    out[OUT_STEPS] = steps
    out[OUT_ROWS] = nrow
    out[OUT_HOLD_TORQUE_END] = x[AUX_HOLD_TORQUE]
    out[OUT_GRF_Y_MIN_DYN] = fmin
    out[OUT_FRICTION_RATIO_MAX] = rmax
    out[OUT_REJECTED] = rejected
    if d != PHASE_STICK:
        slip_time += t - t_slip
    out[OUT_SLIP_EVENTS] = slips
    out[OUT_SLIP_REVERSALS] = reversals
    out[OUT_SLIP_TIME_S] = slip_time


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def run_batch_dopri5(mode, y0s, ps, taus, t_fs, settings, rtol, atol, t_max, y_ends, outs):
    """run_batch with run_dopri5: many independent adaptive runs in one call, in parallel over cases
    (numba prange, the cases shared among BATCH_LANES workers as in run_batch); each case's results equal
    run_dopri5's bit for bit."""
    n = y0s.shape[0]
    lanes = min(n, BATCH_LANES)
    traj = np.empty((0, N_TRAJ))
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for lane in prange(lanes):
        i = sharing.take(counter)
        while i < n:
            run_dopri5(mode, y0s[i], ps[i], taus[i], t_fs[i], settings, rtol, atol, t_max, traj, y_ends[i], outs[i])
            i = sharing.take(counter)



@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def initial_states(xs_cm, ys_cm, ps, settings, y0s, status):
    """Rest states [q, 0] for many body positions at once, in parallel (numba prange).

    Row i puts the body at (xs_cm[i], ys_cm[i]) cm from the foot with the parameters ps[i]
    (PARAM_NAMES); the angles come from initial_angles, so row i equals the single-position
    state bit for bit. status[i] is an INIT_STATUS code: INIT_OK; INIT_UNREACHABLE (no pose);
    INIT_<coordinate>_LIMIT when that angle starts outside its open interval of limits in
    settings; INIT_BELOW_GROUND when the body starts at or below S_MIN_HEIGHT_CM. The checks
    and their order are those of the runtime's single-run check. Rows not ok are NaN.
    """
    for i in prange(xs_cm.shape[0]):
        q = initial_angles(xs_cm[i], ys_cm[i], ps[i])
        code = INIT_OK
        for j in range(N_JOINTS):
            if np.isnan(q[j]):
                code = INIT_UNREACHABLE
        if code == INIT_OK and not (settings[S_THETA1_LOW_RAD] < q[0] and q[0] < settings[S_THETA1_HIGH_RAD]):
            code = INIT_THETA1_LIMIT
        if code == INIT_OK and not (settings[S_THETA2_LOW_RAD] < q[1] and q[1] < settings[S_THETA2_HIGH_RAD]):
            code = INIT_THETA2_LIMIT
        if code == INIT_OK and not (settings[S_THETA3_LOW_RAD] < q[2] and q[2] < settings[S_THETA3_HIGH_RAD]):
            code = INIT_THETA3_LIMIT
        if code == INIT_OK and not ys_cm[i] > settings[S_MIN_HEIGHT_CM]:
            code = INIT_BELOW_GROUND
        status[i] = code
        for j in range(N_JOINTS):
            y0s[i, j] = q[j] if code == INIT_OK else np.nan
            y0s[i, N_JOINTS + j] = 0.0 if code == INIT_OK else np.nan


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def run_batch(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs):
    """Many independent runs of run mode `mode` in one call, in parallel over cases (numba prange).

    Row i of y0s (cases x N_STATE), ps (cases x len(PARAM_NAMES)), taus (cases x knots x
    TORQUE_COLUMNS: each case's torque table, s and dyne*cm; a table shorter than the others
    repeats its last row) and t_fs (cases, dyne*cm) is one case of run(), with the shared settings, h and
    t_max (s); its final state goes to y_ends[i] and its OUT_FIELDS to outs[i]. Each case runs
    the single-run kernel itself, on its own buffers, so the results equal run()'s bit for bit
    whatever the thread count. prange splits BATCH_LANES workers among the threads, and each worker
    takes the next case not yet taken (beetleleg_gen.solvers.sharing) until none is left, so a
    thread on a slower core takes fewer cases and the threads finish together.
    """
    n = y0s.shape[0]
    lanes = min(n, BATCH_LANES)
    traj = np.empty((0, N_TRAJ))
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for lane in prange(lanes):
        i = sharing.take(counter)
        while i < n:
            run(mode, y0s[i], ps[i], taus[i], t_fs[i], settings, h, t_max, traj, y_ends[i], outs[i])
            i = sharing.take(counter)



@njit(cache=True, fastmath=False, error_model='numpy', inline='always')
def _drive(T2, tau):
    """Constant joint torques into the one-row torque table tau: T2 (dyne*cm) on every driven joint,
    0 elsewhere. (The tuner tunes a constant torque: no profile.)"""
    tau[0, TORQUE_T_S] = 0.0
    for j in range(N_JOINTS):
        tau[0, TORQUE_JOINT + j] = 0.0
    tau[0, TORQUE_JOINT + 1] = T2


@njit(cache=True, fastmath=False, error_model='numpy')
def _tune_told(row, grid, out, tol_mm, tol_T2, maxiter, res):
    """The tuner row of a position told the run it asked for (OUT_FIELDS out): the next T2 (dyne*cm) to
    run, or the tuning is over (row's phase tuning.PHASE_DONE, TUNE_FIELDS complete in res).

    ytravel (mm) = 10 (y_end - y_start), NaN for a run that diverged (REASON_NON_FINITE) or met a
    mass matrix that is not positive definite (REASON_SINGULAR_MASS): its last regular state is no
    answer. Out of line: every tuner's driver calls it (tune_one, tune_lanes).
    """
    f = (out[OUT_Y_END_CM] - out[OUT_Y_START_CM]) * 10.0
    if out[OUT_REASON] == REASON_NON_FINITE or out[OUT_REASON] == REASON_SINGULAR_MASS:
        f = np.nan
    return tuning.tuner_told(row, grid, f, out[OUT_REASON], out[OUT_STEPS], out, tol_mm, tol_T2, maxiter, res)


@njit(cache=True, fastmath=False, error_model='numpy')
def tune_one(mode, y0, p, t_f, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, y_end, res):
    """The driven torque T2 (dyne*cm) giving ytravel = 0 from the rest state y0.

    Scans grid (T2, increasing) for a sign change of ytravel, then refines by Brent's
    method to |ytravel| <= tol_mm (mm) or a bracket narrower than tol_T2 (dyne*cm), at
    most maxiter refinement runs: the decisions are beetleleg_gen.solvers.tuning's
    (tuner_told), the runs this model's, one after another (tune_lanes runs them in lanes).
    Writes TUNE_FIELDS to res (reasons as STOP_REASONS codes) and the final state of the
    run at T2 to y_end; the trailing OUT_FIELDS are that run's, exactly as run()
    gives them (NaN when there is no T2: no_bracket, jump, maxiter, nan).
    """
    tau = np.zeros((1, N_TORQUE))
    traj = np.empty((0, N_TRAJ))
    out = np.empty(N_OUT)
    row = np.empty(tuning.TUNER_SIZE)
    T2 = tuning.tuner_start(row, grid, res)
    while row[tuning.TUNER_PHASE] != tuning.PHASE_DONE:
        _drive(T2, tau)
        run(mode, y0, p, tau, t_f, settings, h, t_max, traj, y_end, out)
        T2 = _tune_told(row, grid, out, tol_mm, tol_T2, maxiter, res)
    if math.isnan(res[TUNE_T2]):
        for k in range(N_STATE):
            y_end[k] = np.nan


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def tune(mode, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results):
    """tune_one for many positions at once, in parallel over rows (numba prange).

    Row i: rest state y0s[i], parameters ps[i], friction torque t_fs[i] (dyne*cm); shared
    settings, h and t_max (s), the T2 scan grid (dyne*cm, increasing) and tolerances tol_mm
    (ytravel, mm) and tol_T2 (dyne*cm). TUNE_FIELDS go to results[i], the final state at T2 to
    y_ends[i]; each row is computed on its own, so the results do not depend on the thread
    count. The rows are shared among BATCH_LANES workers as run_batch shares its cases.    """
    n = y0s.shape[0]
    lanes = min(n, BATCH_LANES)
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for lane in prange(lanes):
        i = sharing.take(counter)
        while i < n:
            tune_one(mode, y0s[i], ps[i], t_fs[i], settings, h, t_max, grid, tol_mm, tol_T2, maxiter,
                     y_ends[i], results[i])
            i = sharing.take(counter)





@njit(cache=True, fastmath=False, error_model='numpy')
def tune_one_dopri5(mode, y0, p, t_f, settings, rtol, atol, t_max, grid, tol_mm, tol_T2, maxiter, y_end, res):
    """The driven torque T2 (dyne*cm) giving ytravel = 0 from the rest state y0.

    Scans grid (T2, increasing) for a sign change of ytravel, then refines by Brent's
    method to |ytravel| <= tol_mm (mm) or a bracket narrower than tol_T2 (dyne*cm), at
    most maxiter refinement runs: the decisions are beetleleg_gen.solvers.tuning's
    (tuner_told), the runs this model's.
    Writes TUNE_FIELDS to res (reasons as STOP_REASONS codes) and the final state of the
    run at T2 to y_end; the trailing OUT_FIELDS are that run's, exactly as run_dopri5()
    gives them (NaN when there is no T2: no_bracket, jump, maxiter, nan).
    """
    tau = np.zeros((1, N_TORQUE))
    traj = np.empty((0, N_TRAJ))
    out = np.empty(N_OUT)
    row = np.empty(tuning.TUNER_SIZE)
    T2 = tuning.tuner_start(row, grid, res)
    while row[tuning.TUNER_PHASE] != tuning.PHASE_DONE:
        _drive(T2, tau)
        run_dopri5(mode, y0, p, tau, t_f, settings, rtol, atol, t_max, traj, y_end, out)
        T2 = _tune_told(row, grid, out, tol_mm, tol_T2, maxiter, res)
    if math.isnan(res[TUNE_T2]):
        for k in range(N_STATE):
            y_end[k] = np.nan


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def tune_dopri5(mode, y0s, ps, t_fs, settings, rtol, atol, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results):
    """tune_one for many positions at once, in parallel over rows (numba prange).

    Row i: rest state y0s[i], parameters ps[i], friction torque t_fs[i] (dyne*cm); shared
    settings, h and t_max (s), the T2 scan grid (dyne*cm, increasing) and tolerances tol_mm
    (ytravel, mm) and tol_T2 (dyne*cm). TUNE_FIELDS go to results[i], the final state at T2 to
    y_ends[i]; each row is computed on its own, so the results do not depend on the thread
    count. The rows are shared among BATCH_LANES workers as run_batch shares its cases.
    Every run by run_dopri5: tolerances rtol, atol in place of the step h.    """
    n = y0s.shape[0]
    lanes = min(n, BATCH_LANES)
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for lane in prange(lanes):
        i = sharing.take(counter)
        while i < n:
            tune_one_dopri5(mode, y0s[i], ps[i], t_fs[i], settings, rtol, atol, t_max, grid, tol_mm, tol_T2, maxiter,
                     y_ends[i], results[i])
            i = sharing.take(counter)



#: lanes of one block: cases in lock-step, the loops over them vectorised (CodegenConfig.lane_width)
LANE_WIDTH = 8
#: rows of a block's lane buffer (one float64 row of LANE_WIDTH per quantity), and where each starts:
#: state, its slope, the new state's (or a stage's) slope, the RK4 sum, the new state (or a stage's point), its
#: aux, the state's aux, the state's and the new state's constraints, parameters, torques, t_f, steps
#: taken, case (-1 idle), fired, the least vertical ground force on the foot so far (dyne) and the
#: greatest |F_x|/F_y (run()'s tracking)
LANE_ROW_Y, LANE_ROW_K1, LANE_ROW_K, LANE_ROW_ACC, LANE_ROW_U = 0, 6, 12, 18, 24
LANE_ROW_X, LANE_ROW_XC, LANE_ROW_G, LANE_ROW_GN = 30, 36, 42, 54
LANE_ROW_P, LANE_ROW_T, LANE_ROW_TF, LANE_ROW_STEP = 66, 73, 76, 77
LANE_ROW_CASE, LANE_ROW_FIRED, LANE_ROW_FMIN, LANE_ROW_RMAX = 78, 79, 80, 81
LANE_ROWS = 82


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_copy(B, dst, src, rows):
    """Rows src.. of the lane buffer B copied to rows dst.."""
    for r in range(rows):
        for l in range(LANE_WIDTH):
            B[(dst + r) * LANE_WIDTH + l] = B[(src + r) * LANE_WIDTH + l]


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_stage_free(B, c, w):
    """One RK4 stage of every lane, run mode free: the point u = y + c k (k: LANE_ROW_K), its slope
    to LANE_ROW_K, u to LANE_ROW_U, its aux to LANE_ROW_X, and the sum acc += w k -- _advance's
    arithmetic, lane by lane (the loop over the lanes is what LLVM vectorises)."""
    for l in range(LANE_WIDTH):
        u0 = B[0 + l] + c * B[96 + l]
        u1 = B[8 + l] + c * B[104 + l]
        u2 = B[16 + l] + c * B[112 + l]
        u3 = B[24 + l] + c * B[120 + l]
        u4 = B[32 + l] + c * B[128 + l]
        u5 = B[40 + l] + c * B[136 + l]
        k, x = _lanes_deriv_free(u0, u1, u2, u3, u4, u5, (B[528 + l], B[536 + l], B[544 + l], B[552 + l], B[560 + l], B[568 + l], B[576 + l]), (B[584 + l], B[592 + l], B[600 + l]))
        B[192 + l] = u0
        B[96 + l] = k[0]
        B[144 + l] = B[144 + l] + w * k[0]
        B[200 + l] = u1
        B[104 + l] = k[1]
        B[152 + l] = B[152 + l] + w * k[1]
        B[208 + l] = u2
        B[112 + l] = k[2]
        B[160 + l] = B[160 + l] + w * k[2]
        B[216 + l] = u3
        B[120 + l] = k[3]
        B[168 + l] = B[168 + l] + w * k[3]
        B[224 + l] = u4
        B[128 + l] = k[4]
        B[176 + l] = B[176 + l] + w * k[4]
        B[232 + l] = u5
        B[136 + l] = k[5]
        B[184 + l] = B[184 + l] + w * k[5]
        B[240 + l] = x[0]
        B[248 + l] = x[1]
        B[256 + l] = x[2]
        B[264 + l] = x[3]
        B[272 + l] = x[4]
        B[280 + l] = x[5]


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_stage_locked(B, c, w):
    """One RK4 stage of every lane, run mode locked: the point u = y + c k (k: LANE_ROW_K), its slope
    to LANE_ROW_K, u to LANE_ROW_U, its aux to LANE_ROW_X, and the sum acc += w k -- _advance's
    arithmetic, lane by lane (the loop over the lanes is what LLVM vectorises)."""
    for l in range(LANE_WIDTH):
        u0 = B[0 + l] + c * B[96 + l]
        u1 = B[8 + l] + c * B[104 + l]
        u2 = B[16 + l] + c * B[112 + l]
        u3 = B[24 + l] + c * B[120 + l]
        u4 = B[32 + l] + c * B[128 + l]
        u5 = B[40 + l] + c * B[136 + l]
        k, x = _lanes_deriv_locked(u0, u1, u2, u3, u4, u5, (B[528 + l], B[536 + l], B[544 + l], B[552 + l], B[560 + l], B[568 + l], B[576 + l]), (B[584 + l], B[592 + l], B[600 + l]))
        B[192 + l] = u0
        B[96 + l] = k[0]
        B[144 + l] = B[144 + l] + w * k[0]
        B[200 + l] = u1
        B[104 + l] = k[1]
        B[152 + l] = B[152 + l] + w * k[1]
        B[208 + l] = u2
        B[112 + l] = k[2]
        B[160 + l] = B[160 + l] + w * k[2]
        B[216 + l] = u3
        B[120 + l] = k[3]
        B[168 + l] = B[168 + l] + w * k[3]
        B[224 + l] = u4
        B[128 + l] = k[4]
        B[176 + l] = B[176 + l] + w * k[4]
        B[232 + l] = u5
        B[136 + l] = k[5]
        B[184 + l] = B[184 + l] + w * k[5]
        B[240 + l] = x[0]
        B[248 + l] = x[1]
        B[256 + l] = x[2]
        B[264 + l] = x[3]
        B[272 + l] = x[4]
        B[280 + l] = x[5]


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_step(mode, B, h):
    """One RK4 step of every lane, as _advance: the new state, its slope and aux in LANE_ROW_U,
    LANE_ROW_K, LANE_ROW_X."""
    _lanes_copy(B, LANE_ROW_K, LANE_ROW_K1, N_STATE)
    _lanes_copy(B, LANE_ROW_ACC, LANE_ROW_K1, N_STATE)
    h6 = h / 6.0
    for stage in range(4):
        if stage < 3:
            c = (1.0 if stage == 2 else 0.5) * h
            w = 1.0 if stage == 2 else 2.0
        else:
            _lanes_copy(B, LANE_ROW_K, LANE_ROW_ACC, N_STATE)
            c = h6
            w = 0.0
        if mode == MODE_FREE:
            _lanes_stage_free(B, c, w)
        elif True:
            _lanes_stage_locked(B, c, w)


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_check(B, L, nmax, lanes):
    """The stop constraints of every lane's new state into LANE_ROW_GN; LANE_ROW_FIRED 1.0 where one
    is <= 0 (or not a number) or the run reaches nmax steps, for lanes holding a case; where none is,
    the new state's ground force on the foot updates LANE_ROW_FMIN / LANE_ROW_RMAX as run()'s
    _foot_track does (by selects). (`lanes` is LANE_WIDTH, passed at run time: a constant trip count
    lets LLVM unroll this small loop fully before it could vectorise it.)"""
    for l in range(lanes):
        gn = _constraints((B[192 + l], B[200 + l], B[208 + l], B[216 + l], B[224 + l], B[232 + l]), (B[240 + l], B[248 + l], B[256 + l], B[264 + l], B[272 + l], B[280 + l]), L, B[608 + l])
        B[432 + l] = gn[0]
        B[440 + l] = gn[1]
        B[448 + l] = gn[2]
        B[456 + l] = gn[3]
        B[464 + l] = gn[4]
        B[472 + l] = gn[5]
        B[480 + l] = gn[6]
        B[488 + l] = gn[7]
        B[496 + l] = gn[8]
        B[504 + l] = gn[9]
        B[512 + l] = gn[10]
        B[520 + l] = gn[11]
        inside = (gn[0] > 0.0) & (gn[1] > 0.0) & (gn[2] > 0.0) & (gn[3] > 0.0) & (gn[4] > 0.0) & (gn[5] > 0.0) & (gn[6] > 0.0) & (gn[7] > 0.0) & (gn[8] > 0.0) & (gn[9] > 0.0) & (gn[10] > 0.0) & (gn[11] > 0.0)
        fy = B[280 + l]
        r = abs(B[272 + l]) / fy
        fmin = B[640 + l]
        rmax = B[648 + l]
        B[640 + l] = fy if inside & (fy < fmin) else fmin
        B[648 + l] = r if inside & (fy > 0.0) & (not r <= rmax) else rmax
        ok = inside & (B[616 + l] + 1.0 < nmax)
        fired = 0.0 if ok else 1.0
        B[632 + l] = fired if B[624 + l] >= 0.0 else 0.0


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_write(i, s, x, reason, t_end, steps, fmin, rmax, y_ends, outs):
    """Case i's final state and OUT_FIELDS (its start position was written when it started); fmin and
    rmax: its tracked ground force on the foot (OUT_GRF_Y_MIN_DYN, OUT_FRICTION_RATIO_MAX)."""
    for j in range(N_STATE):
        y_ends[i, j] = s[j]
    outs[i, OUT_REASON] = reason
    outs[i, OUT_T_END_S] = t_end
    outs[i, OUT_X_END_CM] = x[AUX_BODY_X_CM]
    outs[i, OUT_Y_END_CM] = x[AUX_BODY_Y_CM]
    outs[i, OUT_STEPS] = steps
    outs[i, OUT_ROWS] = 0
    outs[i, OUT_HOLD_TORQUE_END] = x[AUX_HOLD_TORQUE]
    outs[i, OUT_GRF_Y_MIN_DYN] = fmin
    outs[i, OUT_FRICTION_RATIO_MAX] = rmax
    outs[i, OUT_REJECTED] = 0
    outs[i, OUT_SLIP_EVENTS] = 0.0       # the lanes run no stick-slip (a continued run takes run_batch)
    outs[i, OUT_SLIP_REVERSALS] = 0.0
    outs[i, OUT_SLIP_TIME_S] = 0.0


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_start(mode, B, l, i, y0s, ps, taus, t_fs, L, nmax, y_ends, outs):
    """Lane l takes case i: True, or False when the run stops at its start (written at once, as
    run() ends it; the lane is left as it was)."""
    s = (y0s[i][0], y0s[i][1], y0s[i][2], y0s[i][3], y0s[i][4], y0s[i][5],)
    P = (ps[i][0], ps[i][1], ps[i][2], ps[i][3], ps[i][4], ps[i][5], ps[i][6],)
    T = _torque_at(taus[i], int(0), 0.0)[1]      # constant torques: a one-row table (the caller checks)
    t_f = t_fs[i]
    k1, x = _deriv_call(mode, s[0], s[1], s[2], s[3], s[4], s[5], P, T)
    g = _constraints_call(s, x, L, t_f)
    outs[i, OUT_X_START_CM] = x[AUX_BODY_X_CM]
    outs[i, OUT_Y_START_CM] = x[AUX_BODY_Y_CM]
    reason = REASON_NONE
    for c in range(N_CON):
        if g[c] <= 0.0:
            reason = REASON_FIRST_STOP + c
            break
    if reason == REASON_NONE and nmax <= 0:
        reason = REASON_MAX_TIME
    fmin, rmax = _foot_track(math.inf, math.nan, x)
    if reason != REASON_NONE:
        _lanes_write(i, s, x, reason, 0.0, 0, fmin, rmax, y_ends, outs)
        return False
    B[0 + l] = s[0]
    B[48 + l] = k1[0]
    B[8 + l] = s[1]
    B[56 + l] = k1[1]
    B[16 + l] = s[2]
    B[64 + l] = k1[2]
    B[24 + l] = s[3]
    B[72 + l] = k1[3]
    B[32 + l] = s[4]
    B[80 + l] = k1[4]
    B[40 + l] = s[5]
    B[88 + l] = k1[5]
    B[288 + l] = x[0]
    B[296 + l] = x[1]
    B[304 + l] = x[2]
    B[312 + l] = x[3]
    B[320 + l] = x[4]
    B[328 + l] = x[5]
    B[336 + l] = g[0]
    B[344 + l] = g[1]
    B[352 + l] = g[2]
    B[360 + l] = g[3]
    B[368 + l] = g[4]
    B[376 + l] = g[5]
    B[384 + l] = g[6]
    B[392 + l] = g[7]
    B[400 + l] = g[8]
    B[408 + l] = g[9]
    B[416 + l] = g[10]
    B[424 + l] = g[11]
    B[528 + l] = P[0]
    B[536 + l] = P[1]
    B[544 + l] = P[2]
    B[552 + l] = P[3]
    B[560 + l] = P[4]
    B[568 + l] = P[5]
    B[576 + l] = P[6]
    B[584 + l] = T[0]
    B[592 + l] = T[1]
    B[600 + l] = T[2]
    B[608 + l] = t_f
    B[640 + l] = fmin
    B[648 + l] = rmax
    B[616 + l] = 0.0
    B[624 + l] = i
    return True


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_fill(mode, B, l, counter, y0s, ps, taus, t_fs, L, nmax, y_ends, outs):
    """Lane l takes the next case not yet taken (sharing.take: counter is shared by the blocks) that
    does not stop at its start; with none left the lane idles (case -1)."""
    while True:
        i = sharing.take(counter)
        if i >= y0s.shape[0]:
            B[624 + l] = -1.0
            return
        if _lanes_start(mode, B, l, i, y0s, ps, taus, t_fs, L, nmax, y_ends, outs):
            return


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_finish(mode, B, l, L, event_mode, h, taus, y_ends, outs):
    """The run of lane l has stopped in its last step (or reached t_max): the end run() gives it --
    non-finite state, stop located inside the step by _locate, the event modes -- written out."""
    s = (B[0 + l], B[8 + l], B[16 + l], B[24 + l], B[32 + l], B[40 + l])
    k1 = (B[48 + l], B[56 + l], B[64 + l], B[72 + l], B[80 + l], B[88 + l])
    x = (B[288 + l], B[296 + l], B[304 + l], B[312 + l], B[320 + l], B[328 + l])
    g = (B[336 + l], B[344 + l], B[352 + l], B[360 + l], B[368 + l], B[376 + l], B[384 + l], B[392 + l], B[400 + l], B[408 + l], B[416 + l], B[424 + l])
    sn = (B[192 + l], B[200 + l], B[208 + l], B[216 + l], B[224 + l], B[232 + l])
    xn = (B[240 + l], B[248 + l], B[256 + l], B[264 + l], B[272 + l], B[280 + l])
    gn = (B[432 + l], B[440 + l], B[448 + l], B[456 + l], B[464 + l], B[472 + l], B[480 + l], B[488 + l], B[496 + l], B[504 + l], B[512 + l], B[520 + l])
    P = (B[528 + l], B[536 + l], B[544 + l], B[552 + l], B[560 + l], B[568 + l], B[576 + l])
    T = (B[584 + l], B[592 + l], B[600 + l])
    t_f = B[608 + l]
    step = int(B[616 + l])
    i = int(B[624 + l])
    fmin = B[640 + l]
    rmax = B[648 + l]
    if gn[0] > 0.0 and gn[1] > 0.0 and gn[2] > 0.0 and gn[3] > 0.0 and gn[4] > 0.0 and gn[5] > 0.0 and gn[6] > 0.0 and gn[7] > 0.0 and gn[8] > 0.0 and gn[9] > 0.0 and gn[10] > 0.0 and gn[11] > 0.0:
        steps = step + 1
        _lanes_write(i, sn, xn, REASON_MAX_TIME, steps * h, steps, fmin, rmax, y_ends, outs)
        return
    if not (_finite(sn) and _finite(xn)):
        _lanes_write(i, s, x, _fault(mode, s, k1, h, P, T, T, T), step * h, step, fmin, rmax, y_ends, outs)
        return
    hit = -1
    best = h
    for c in range(N_CON):
        if gn[c] <= 0.0:
            tc = _locate(mode, c, s, k1, h, g[c], gn[c], P, taus[i], 0, step * h, L, t_f)
            if hit < 0 or tc < best:
                best = tc
                hit = c
    reason = REASON_FIRST_STOP + hit
    if event_mode == EVENT_GRID_BEFORE:
        _lanes_write(i, s, x, reason, step * h, step, fmin, rmax, y_ends, outs)
        return
    if event_mode == EVENT_LOCATED and best < h:
        sn, k1n, xn = _advance_call(mode, s, k1, best, P, T, T)
    t_end = step * h + (best if event_mode == EVENT_LOCATED else h)
    fmin, rmax = _foot_track(fmin, rmax, xn)
    _lanes_write(i, sn, xn, reason, t_end, step + 1, fmin, rmax, y_ends, outs)


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_block(mode, counter, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs, width):
    """Runs of the cases, on `width` <= LANE_WIDTH lanes in lock-step: each lane takes the next case
    not yet taken (from counter, shared by the blocks) when its run stops. Returns the vector steps
    taken."""
    L = (settings[S_THETA1_LOW_RAD], settings[S_THETA1_HIGH_RAD], settings[S_THETA2_LOW_RAD], settings[S_THETA2_HIGH_RAD], settings[S_THETA3_LOW_RAD], settings[S_THETA3_HIGH_RAD], settings[S_MIN_HEIGHT_CM], settings[S_FOOT_CONTACT], settings[S_FOOT_MU], )
    event_mode = int(settings[S_EVENT_MODE])
    nmax = int(math.ceil(t_max / h))
    B = np.zeros(LANE_ROWS * LANE_WIDTH)
    for j in range(7):
        for l in range(LANE_WIDTH):
            B[(LANE_ROW_P + j) * LANE_WIDTH + l] = 1.0     # idle lanes: finite arithmetic
    active = 0
    for l in range(LANE_WIDTH):
        B[LANE_ROW_CASE * LANE_WIDTH + l] = -1.0
        if l < width:
            _lanes_fill(mode, B, l, counter, y0s, ps, taus, t_fs, L, nmax, y_ends, outs)
            if B[LANE_ROW_CASE * LANE_WIDTH + l] >= 0.0:
                active += 1
    vsteps = 0
    while active > 0:
        vsteps += 1
        _lanes_step(mode, B, h)
        _lanes_check(B, L, nmax, LANE_WIDTH)
        for l in range(LANE_WIDTH):
            if B[LANE_ROW_FIRED * LANE_WIDTH + l] == 0.0:
                continue
            _lanes_finish(mode, B, l, L, event_mode, h, taus, y_ends, outs)
            _lanes_fill(mode, B, l, counter, y0s, ps, taus, t_fs, L, nmax, y_ends, outs)
            if B[LANE_ROW_CASE * LANE_WIDTH + l] < 0.0:
                active -= 1
                continue
            # the new case's start goes where the advance below takes the lanes' next state from
            _lanes_copy_lane(B, l)
        _lanes_copy(B, LANE_ROW_Y, LANE_ROW_U, N_STATE)
        _lanes_copy(B, LANE_ROW_K1, LANE_ROW_K, N_STATE)
        _lanes_copy(B, LANE_ROW_XC, LANE_ROW_X, N_AUX)
        _lanes_copy(B, LANE_ROW_G, LANE_ROW_GN, N_CON)
        for l in range(LANE_WIDTH):
            B[LANE_ROW_STEP * LANE_WIDTH + l] += 1.0
    return vsteps


@njit(cache=True, fastmath=False, error_model='numpy')
def _lanes_copy_lane(B, l):
    """Lane l's start (state, slope, aux, constraints) into the rows the advance reads, step -1."""
    for r in range(N_STATE):
        B[(LANE_ROW_U + r) * LANE_WIDTH + l] = B[(LANE_ROW_Y + r) * LANE_WIDTH + l]
        B[(LANE_ROW_K + r) * LANE_WIDTH + l] = B[(LANE_ROW_K1 + r) * LANE_WIDTH + l]
    for r in range(N_AUX):
        B[(LANE_ROW_X + r) * LANE_WIDTH + l] = B[(LANE_ROW_XC + r) * LANE_WIDTH + l]
    for r in range(N_CON):
        B[(LANE_ROW_GN + r) * LANE_WIDTH + l] = B[(LANE_ROW_G + r) * LANE_WIDTH + l]
    B[LANE_ROW_STEP * LANE_WIDTH + l] = -1.0


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def run_batch_lanes(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs, width, blocks, vsteps):
    """run_batch in lock-step lanes: bit for bit the results of run() on every case, for any width,
    blocks and thread count (every lane does run()'s arithmetic; sin and cos are the vectorisable
    beetleleg_gen.solvers.trig functions in both).

    `blocks` blocks of `width` <= LANE_WIDTH lanes in lock-step (prange splits the blocks among
    threads: one block per thread is enough) share the cases: each lane takes the next case not yet
    taken (beetleleg_gen.solvers.sharing) when its run stops, so a thread on a slower core takes
    fewer cases and the threads finish together; the stop of a run is located by run()'s scalar
    code. vsteps[b] (length >= blocks) gets the vector steps of block b (lane utilisation = steps /
    (width * sum)); how the cases fall to blocks changes from call to call, their results do not.
    """
    n = y0s.shape[0]
    nb = max(1, min(n, blocks))
    w = max(1, min(width, LANE_WIDTH))
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for b in prange(nb):
        vsteps[b] = _lanes_block(mode, counter, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs, w)


@njit(cache=True, fastmath=False, error_model='numpy')
def _tune_lanes_next(mode, B, l, i, T2, counter, y0s, ps, taus, t_fs, L, nmax, grid, tol_mm, tol_T2, maxiter, tuners,
                     y_ends, outs, results):
    """Lane l takes its next run: position i's at T2 (dyne*cm) when its tuner (tuners[i]) asks for one,
    else the first run of the next position not yet taken (sharing.take: counter is shared by the
    blocks); a run that stops at its start is told to the tuner at once (as tune_one would). With no
    position left the lane idles (case -1). The lane's case is the position: its runs' results go to
    y_ends[i], outs[i]."""
    while True:
        if i < 0 or tuners[i, tuning.TUNER_PHASE] == tuning.PHASE_DONE:
            if i >= 0 and math.isnan(results[i, TUNE_T2]):
                for k in range(N_STATE):
                    y_ends[i, k] = np.nan
            i = sharing.take(counter)
            if i >= y0s.shape[0]:
                B[624 + l] = -1.0
                return
            T2 = tuning.tuner_start(tuners[i], grid, results[i])
        _drive(T2, taus[i])
        if _lanes_start(mode, B, l, i, y0s, ps, taus, t_fs, L, nmax, y_ends, outs):
            return
        T2 = _tune_told(tuners[i], grid, outs[i], tol_mm, tol_T2, maxiter, results[i])


@njit(cache=True, fastmath=False, error_model='numpy')
def _tune_lanes_block(mode, counter, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, taus, outs,
                      tuners, y_ends, results, width):
    """Tuning on `width` <= LANE_WIDTH lanes in lock-step: a lane runs one position's runs one after
    another, as its tuner asks for them, then the next position not yet taken (from counter, shared
    by the blocks). Position i's runs use taus[i] and outs[i], its tuner's state tuners[i]; its
    TUNE_FIELDS and final state go to results[i], y_ends[i]. Returns the vector steps taken."""
    L = (settings[S_THETA1_LOW_RAD], settings[S_THETA1_HIGH_RAD], settings[S_THETA2_LOW_RAD], settings[S_THETA2_HIGH_RAD], settings[S_THETA3_LOW_RAD], settings[S_THETA3_HIGH_RAD], settings[S_MIN_HEIGHT_CM], settings[S_FOOT_CONTACT], settings[S_FOOT_MU], )
    event_mode = int(settings[S_EVENT_MODE])
    nmax = int(math.ceil(t_max / h))
    B = np.zeros(LANE_ROWS * LANE_WIDTH)
    for j in range(7):
        for l in range(LANE_WIDTH):
            B[(LANE_ROW_P + j) * LANE_WIDTH + l] = 1.0     # idle lanes: finite arithmetic
    active = 0
    for l in range(LANE_WIDTH):
        B[LANE_ROW_CASE * LANE_WIDTH + l] = -1.0
        if l < width:
            _tune_lanes_next(mode, B, l, int(-1), 0.0, counter, y0s, ps, taus, t_fs, L, nmax, grid, tol_mm, tol_T2,
                             maxiter, tuners, y_ends, outs, results)
            if B[LANE_ROW_CASE * LANE_WIDTH + l] >= 0.0:
                active += 1
    vsteps = 0
    while active > 0:
        vsteps += 1
        _lanes_step(mode, B, h)
        _lanes_check(B, L, nmax, LANE_WIDTH)
        for l in range(LANE_WIDTH):
            if B[LANE_ROW_FIRED * LANE_WIDTH + l] == 0.0:
                continue
            i = int(B[LANE_ROW_CASE * LANE_WIDTH + l])
            _lanes_finish(mode, B, l, L, event_mode, h, taus, y_ends, outs)
            T2 = _tune_told(tuners[i], grid, outs[i], tol_mm, tol_T2, maxiter, results[i])
            _tune_lanes_next(mode, B, l, i, T2, counter, y0s, ps, taus, t_fs, L, nmax, grid, tol_mm, tol_T2,
                             maxiter, tuners, y_ends, outs, results)
            if B[LANE_ROW_CASE * LANE_WIDTH + l] < 0.0:
                active -= 1
                continue
            _lanes_copy_lane(B, l)
        _lanes_copy(B, LANE_ROW_Y, LANE_ROW_U, N_STATE)
        _lanes_copy(B, LANE_ROW_K1, LANE_ROW_K, N_STATE)
        _lanes_copy(B, LANE_ROW_XC, LANE_ROW_X, N_AUX)
        _lanes_copy(B, LANE_ROW_G, LANE_ROW_GN, N_CON)
        for l in range(LANE_WIDTH):
            B[LANE_ROW_STEP * LANE_WIDTH + l] += 1.0
    return vsteps


@njit(parallel=True, cache=True, fastmath=False, error_model='numpy')
def tune_lanes(mode, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results, width, blocks,
               vsteps):
    """tune in lock-step lanes: bit for bit tune's results (every run is run()'s, every decision
    tune_one's: beetleleg_gen.solvers.tuning.tuner_told), for any width, blocks and thread count.

    `blocks` blocks (prange splits them among threads: one per thread is enough) share the positions:
    each of a block's `width` <= LANE_WIDTH lanes tunes one position at a time, its runs taken in
    turn as its tuner asks for them, then the next position not yet taken
    (beetleleg_gen.solvers.sharing), so the threads finish together. Arguments as tune's, then
    width, blocks and vsteps (length >= blocks: the vector steps of each block).
    """
    n = y0s.shape[0]
    nb = max(1, min(n, blocks))
    w = max(1, min(width, LANE_WIDTH))
    taus = np.zeros((n, 1, N_TORQUE))
    outs = np.empty((n, N_OUT))
    tuners = np.empty((n, tuning.TUNER_SIZE))
    counter = np.empty(1, dtype=np.int64)      # np.empty, not np.zeros: no compile of np.zeros for int64
    counter[0] = 0
    for b in prange(nb):
        vsteps[b] = _tune_lanes_block(mode, counter, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter,
                                      taus, outs, tuners, y_ends, results, w)


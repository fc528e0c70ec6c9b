"""Code generation: render a model's equations into a numba kernel module.

One function does the work, in SymForce's order: build the template context
from the derived equations (:func:`kernel_context`), render it with jinja2
(``StrictUndefined``: a missing variable is an error), and write the result
only where it changed (:func:`write_generated`). Each generated file says it is
generated, from which spec and templates, carries a hash of all its inputs and
the operation count of each kernel.

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> src = render_model(load_spec(MODELS_DIR / "two_link.toml"))
>>> src.splitlines()[1]
'GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.'
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path

import jinja2
import sympy as sp

from beetleleg_gen import solvers
from beetleleg_gen.derive import fingerprint
from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.fingerprint import GENERATOR_SOURCES, TEMPLATE_DIR
from beetleleg_gen.derive.interface import AFTER_SLIP_MODES, model_interface
from beetleleg_gen.derive.printer import NumbaPrinter, TrigBasis
from beetleleg_gen.derive.spec import Spec, load_spec, model_paths
from beetleleg_gen.solvers.layout import AUX_FIELDS

__all__ = [
    "CodegenConfig",
    "DEFAULT_LANE_WIDTH",
    "GENERATED_DIR",
    "GENERATOR_SOURCES",
    "TEMPLATE_DIR",
    "inputs_hash",
    "kernel_context",
    "render_model",
    "render_all",
    "render_init",
    "write_generated",
]

ROOT = Path(__file__).resolve().parent.parent
GENERATED_DIR = ROOT / "generated"
MODEL_TEMPLATE = "model.py.jinja"
#: CodegenConfig.trig -> the functions called for sin and cos of one joint angle
TRIG_FUNCTIONS = {"libm": ("math.sin", "math.cos"), "poly": ("ssin", "scos", "ssincos")}
#: the lane kernel's right-hand sides call the same functions inlined into numba's IR (vectorisable)
_LANE_TRIG = {"ssincos": "vsincos", "ssin": "vsin", "scos": "vcos"}
#: CodegenConfig.lane_fuse unless given: the lane kernel's RK4 step fused for models of up to this many joints
LANE_FUSE_MAX_JOINTS = 2
#: CodegenConfig.lane_width with trig="poly" unless given: 8 float64 = one AVX-512 register, two AVX2 ones
DEFAULT_LANE_WIDTH = 8
INIT_TEMPLATE = "init.py.jinja"


@dataclass(frozen=True)
class CodegenConfig:
    """Options of the numba backend.

    Attributes
    ----------
    cache : bool
        ``@njit(cache=True)``: compiled kernels are cached on disk, so a second
        process does not compile again.
    fastmath : bool
        ``fastmath`` for the kernels. Off: results stay bit-reproducible.
    error_model : str
        numba's ``error_model``: ``numpy`` -- a division by zero (a singular mass matrix, say)
        gives inf or NaN, which ends the run as ``non_finite``, never an exception; the same
        IEEE arithmetic as ``python`` otherwise.
    event_xtol_s : float
        Absolute tolerance (s) of the stop-time root finder inside the last step.
    event_maxiter : int
        Iteration cap of that root finder.
    inline_cores : bool
        ``inline='always'`` on the scalar cores (right-hand side, RK4 step,
        constraints): numba inlines them into the run loop itself instead of
        leaving it to LLVM.
    batch_lanes : int
        The scalar batch kernels' workers: prange splits them among the threads and each takes
        the next case not yet taken (results do not depend on it; at least the thread count).
    trig : str
        The sine and cosine of the joint angles in the model's algebra: ``"poly"`` (the default) --
        :func:`beetleleg_gen.solvers.trig.ssincos` (``ssin``, ``scos`` where only one is used;
        within 1 ulp, branch-free, the same bits on every machine), called; the lane kernel's own
        copies of the right-hand sides inline the same arithmetic (``vsincos``), which vectorises;
        ``"libm"`` -- ``math.sin``/``math.cos`` (the C library's: its last bits depend on the glibc,
        and never vectorised). Results of the two differ in the last bits.
    lane_width : int or None
        0: no lane kernel. W > 0 (needs ``trig="poly"``): the module also has ``run_batch_lanes``,
        W cases per block in lock-step in vector registers (8 float64 = one AVX-512 register or two
        AVX2 ones), every case's result bit for bit run()'s (``derive/templates/solver/lanes.jinja``).
        None (the default): 8 with ``trig="poly"``, 0 with ``"libm"``. A model with muscles gets no
        lane kernel (not yet written for them): its batches run the scalar kernel.
    lane_fuse : bool or None
        How the lane kernel takes an RK4 step: True, all four stages of a lane in one loop over the
        lanes (``_lanes_rk4_<mode>``: the lane's state in registers throughout; four inlined copies
        of the right-hand side per run mode); False, one loop over the lanes per stage
        (``_lanes_stage_<mode>``: one copy, the stages' points and sums through the lane buffer).
        Same bits either way. None (the default): fused for a model of up to LANE_FUSE_MAX_JOINTS
        joints -- measured on the sweep set at h = 0.1 ms, one thread: two-link 1.18x faster for
        +2.8 s of the lane kernel's cold compile (18 -> 21 s), three-link 1.15x for +20 s (26 -> 47 s:
        numba types every inlined copy of its larger right-hand sides).
    mass_pivot_rtol : float
        The mass matrix a right-hand side solves counts as positive definite when each pivot of
        its elimination exceeds this times its diagonal entry (rounding leaves about 1e-15 of it);
        otherwise the accelerations are NaN, ``mass_ok`` is 0 and a run stops as ``singular_mass``.
    hybrid_max_zero_phases : int
        A run continued past a slip (stick-slip, ``solver/hybrid.jinja``) stops as ``slip_chatter``
        after this many stick-slip transitions in a row with no time passing between them (Zeno: phases
        shorter than 4 event_xtol_s), or after hybrid_max_transitions transitions in all.
    """

    cache: bool = True
    fastmath: bool = False
    error_model: str = "numpy"
    event_xtol_s: float = 1e-14
    event_maxiter: int = 200
    inline_cores: bool = True
    batch_lanes: int = 64
    mass_pivot_rtol: float = 1e-12
    trig: str = "poly"
    lane_width: int | None = None
    lane_fuse: bool | None = None
    hybrid_max_zero_phases: int = 16
    hybrid_max_transitions: int = 100_000

    def __post_init__(self):
        if self.trig not in TRIG_FUNCTIONS:
            raise ValueError(f"CodegenConfig.trig must be one of {sorted(TRIG_FUNCTIONS)}, not {self.trig!r}")
        if self.lane_width is None:
            object.__setattr__(self, "lane_width", DEFAULT_LANE_WIDTH if self.trig == "poly" else 0)
        if self.lane_width < 0 or (self.lane_width and self.trig != "poly"):
            raise ValueError("CodegenConfig.lane_width > 0 needs trig='poly' (libm's sin and cos never "
                             f"vectorise); got lane_width={self.lane_width!r}, trig={self.trig!r}")

    def fuses_lanes(self, n_joints: int) -> bool:
        """Whether the lane kernel of a model of ``n_joints`` joints takes its RK4 steps fused (``lane_fuse``)."""
        return n_joints <= LANE_FUSE_MAX_JOINTS if self.lane_fuse is None else bool(self.lane_fuse)


@dataclass
class Kernel:
    """One generated function: its signature, docstring, body and op count."""

    name: str
    args: str
    doc: str
    body: list[str]
    ops: str = ""
    returns: str = ""
    inline: bool = False


def inputs_hash(spec: Spec) -> str:
    """sha256 over everything a generated file depends on.

    The spec's text, the templates, the derivation modules that produce the
    code (:data:`GENERATOR_SOURCES`), the runtime solver sources the kernels
    call (:func:`beetleleg_gen.solvers.source_hash`) and the sympy version:
    change any and the checked-in file is stale (:func:`beetleleg_gen.derive.fingerprint.inputs_hash`).
    """
    return fingerprint.inputs_hash(spec.text_sha256, sp.__version__)


class _Emitter:
    """Turns lists of ``(target, expression)`` into CSE'd lines of code."""

    def __init__(self, eom: EquationsOfMotion, config: CodegenConfig):
        ch = eom.chain
        self.eom = eom
        self.n = ch.n
        self.basis = TrigBasis(ch.q, TRIG_FUNCTIONS[config.trig])
        self.printer = NumbaPrinter()
        self.params = {p.symbol: k for k, p in enumerate(ch.params)}

    def _inputs(self, state: str):
        """Code reading each input symbol, for ``state`` = ``"y"`` or ``"q"``."""
        ch = self.eom.chain
        n = self.n
        code = {}
        scalar = state == "s"
        for i in range(n):
            code[ch.q[i]] = {"y": f"y[{i}]", "q": f"q[{i}]", "s": f"u{i}"}[state]
            code[ch.qd[i]] = {"y": f"y[{n + i}]", "q": f"qd[{i}]", "s": f"u{n + i}"}[state]
            code[self.eom.tau[i]] = f"T[{i}]" if scalar else f"tau[{i}]"
        for k, (act, exc) in enumerate(zip(ch.muscles.states, ch.muscles.inputs)):
            code[act] = {"y": f"y[{2 * n + k}]", "q": f"y[{2 * n + k}]", "s": f"u{2 * n + k}"}[state]
            code[exc] = f"T[{n + k}]" if scalar else f"tau[{n + k}]"
        for s, k in self.params.items():
            code[s] = f"P[{k}]" if scalar else f"p[{k}]"
        return code

    def block(self, outputs, state: str = "y", trig: bool = True, extra_inputs=None, prefix: str = "x"):
        """Lines assigning each target, sharing common subexpressions (named ``<prefix><k>``).

        Returns
        -------
        lines : list of str
        ops : str
            ``sympy.count_ops`` of the emitted expressions, by kind.
        """
        exprs = [self.basis.rewrite(e) if trig else sp.sympify(e) for _, e in outputs]
        repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), order="canonical")
        used = set()
        for _, e in repl:
            used |= e.free_symbols
        for e in reduced:
            used |= e.free_symbols
        code = self._inputs(state)
        if extra_inputs:
            code.update(extra_inputs)
        lines = []
        ordered = sorted((s for s in used if s in code), key=lambda s: (code[s][0], code[s]))
        for s in ordered:
            if s in self.basis.index and trig and not any(s in e.free_symbols for e in reduced) \
                    and not any(s in e.free_symbols for _, e in repl):
                continue
            lines.append(f"{s.name} = {code[s]}")
        if trig:
            angle_code = {a: code[a] for a in self.basis.angles}
            lines += self.basis.prologue(used, angle_code)
        for s, e in repl:
            lines.append(f"{s.name} = {self.printer.doprint(e)}")
        for (target, _), e in zip(outputs, reduced):
            lines.append(f"{target} = {self.printer.doprint(e)}")
        ops = sp.count_ops([e for _, e in repl] + list(reduced), visual=True)
        return lines, _ops_text(ops)

    def ground_reaction(self, before, accelerations, locked: bool = False):
        """Lines computing the ground's force on the foot, ``fx`` and ``fy`` (dyne), after a solve.

        ``accelerations`` maps each joint index that moves to the local holding its solved
        acceleration (``a0`` ...); with ``locked`` the friction joint's rate and acceleration are
        zero. A block of its own, after the accelerations, with its own common subexpressions
        (``f<k>``): a line assigning only names the lines ``before`` it assign (the right-hand
        side's inputs, sines and cosines: the same values) is left out, and nothing of the solve or of the lines before changes (same bits).
        """
        ch = self.eom.chain
        fx, fy = self.eom.ground_reaction(locked=locked)
        solved = {ch.qdd[i]: sp.Symbol(name, real=True) for i, name in accelerations.items()}
        fx, fy = fx.xreplace(solved), fy.xreplace(solved)       # the solve's locals themselves (a0 ...)
        lines, ops = self.block([("fx", fx), ("fy", fy)], state="s", prefix="f")
        assigned = {name.strip() for ln in before for name in ln.split(" = ", 1)[0].split(",")}
        return [ln for ln in lines
                if not {name.strip() for name in ln.split(" = ", 1)[0].split(",")} <= assigned], ops

    def solve(self, size: int, matrix_names, rhs_names, out_names):
        """Lines solving ``A x = b`` for a symmetric ``size`` x ``size`` system held in named locals,
        guarded: ``mass_ok`` is 0.0 and every x NaN when a pivot of the elimination is not above
        ``MASS_PIVOT_RTOL`` times its diagonal entry (A not positive definite to rounding), else 1.0
        (also when A holds a NaN: that is a state gone non-finite, not a singular matrix).

        Up to :data:`SYMBOLIC_SOLVE_MAX` unknowns (the thesis's models) the solution is sympy's
        ``LUsolve`` in closed form, shared by CSE, and the pivots are its own subexpressions (one
        common-subexpression pass over the solution and the pivots), so the solution's arithmetic is
        that of the unguarded solve, bit for bit; beyond, :meth:`solve_by_elimination` (a closed
        form grows exponentially with the size, and CSE over it took minutes at 8 links).
        """
        if size > SYMBOLIC_SOLVE_MAX:
            return self.solve_by_elimination(size, matrix_names, rhs_names, out_names)
        A = sp.Matrix(size, size, lambda i, j: sp.Symbol(matrix_names[min(i, j)][max(i, j)]))
        b = sp.Matrix([sp.Symbol(nm) for nm in rhs_names])
        x = A.LUsolve(b)
        _, U, perm = A.LUdecomposition()
        assert not perm, "the elimination of a symmetric positive definite matrix needs no row exchange"
        pivots = [U[k, k] for k in range(size)]
        repl, reduced = sp.cse(list(x) + pivots, symbols=sp.numbered_symbols("z"), order="canonical")
        sol, piv = reduced[:size], reduced[size:]
        lines = [f"{s.name} = {self.printer.doprint(e)}" for s, e in repl]
        lines += [f"{nm} = {self.printer.doprint(e)}" for nm, e in zip(out_names, sol)]
        lines += _mass_guard([self.printer.doprint(e) for e in piv], matrix_names, out_names)
        ops = sp.count_ops([e for _, e in repl] + list(sol), visual=True)
        return lines, _ops_text(ops)


    def solve_by_elimination(self, size: int, matrix_names, rhs_names, out_names):
        """Straight-line Gaussian elimination (no pivoting: the matrix is positive definite) of ``A x = b``.

        Works on the upper triangle of the symmetric ``A``: for each pivot ``k``,
        ``f = 1/A_kk``, ``A_ij -= A_ki A_kj f`` and ``b_i -= A_ki b_k f`` (``i, j > k``),
        then back substitution; every intermediate is a named local ``z<n>``.
        O(size^3) lines.
        """
        A = [[sp.Symbol(matrix_names[min(i, j)][max(i, j)]) for j in range(size)] for i in range(size)]
        b = [sp.Symbol(nm) for nm in rhs_names]
        names = sp.numbered_symbols("z")
        lines, exprs = [], []

        def emit(expr):
            z = next(names)
            lines.append(f"{z.name} = {self.printer.doprint(expr)}")
            exprs.append(expr)
            return z

        inv, pivots = [None] * size, [None] * size
        for k in range(size):
            pivots[k] = self.printer.doprint(A[k][k])       # the pivot: A_kk after the eliminations above
            inv[k] = emit(1 / A[k][k])
            for i in range(k + 1, size):
                f = emit(A[k][i] * inv[k])
                for j in range(i, size):
                    A[i][j] = emit(A[i][j] - f * A[k][j])
                b[i] = emit(b[i] - f * b[k])
        x = [None] * size
        for i in reversed(range(size)):
            rest = sum((A[i][j] * x[j] for j in range(i + 1, size)), sp.Integer(0))
            x[i] = emit((b[i] - rest) * inv[i])
        lines += [f"{nm} = {xi.name}" for nm, xi in zip(out_names, x)]
        lines += _mass_guard(pivots, matrix_names, out_names)
        return lines, _ops_text(sp.count_ops(exprs, visual=True))


def _mass_guard(pivots, matrix_names, out_names) -> list[str]:
    """Lines after a solve: ``mass_ok`` 0.0 and every solution NaN when a pivot (code text, in order) is
    not above ``MASS_PIVOT_RTOL`` times its diagonal entry (the first: not above 0), else ``mass_ok`` 1.0."""
    tests = [f"({pivots[0]} <= 0.0)"]
    tests += [f"({pivots[k]} <= MASS_PIVOT_RTOL*{matrix_names[k][k]})" for k in range(1, len(pivots))]
    return ([f"mass_bad = {' | '.join(tests)}", "mass_ok = 0.0 if mass_bad else 1.0"]
            + [f"{nm} = math.nan if mass_bad else {nm}" for nm in out_names])


#: the largest linear system solved in closed form (sympy LUsolve + CSE); larger ones by elimination
SYMBOLIC_SOLVE_MAX = 3


def _ops_text(visual) -> str:
    if visual == 0:
        return "0"
    terms = []
    for term in sp.Add.make_args(visual):
        coeff, sym = term.as_coeff_Mul()
        terms.append((str(sym), int(coeff)))
    return ", ".join(f"{count} {name.lower()}" for name, count in sorted(terms))


def _angle_wrap(code: str) -> str:
    return f"math.atan2(math.sin({code}), math.cos({code}))"


def kernel_context(spec: Spec, config: CodegenConfig | None = None, eom: EquationsOfMotion | None = None) -> dict:
    """Everything the model template needs, derived from ``spec`` (or from ``eom``, its equations, when given)."""
    config = config or CodegenConfig()
    eom = eom if eom is not None else EquationsOfMotion.from_spec(spec)
    ch = eom.chain
    n = ch.n
    em = _Emitter(eom, config)
    kernels: list[Kernel] = []
    ijs = [(i, j) for i in range(n) for j in range(i, n)]
    mnames = [[f"M{min(i, j)}{max(i, j)}" for j in range(n)] for i in range(n)]

    # -- M, C, G, energy, kinematics -----------------------------------------
    lines, ops = em.block([(f"M[{i}, {j}]", eom.M[i, j]) for i, j in ijs], state="q")
    lines += [f"M[{j}, {i}] = M[{i}, {j}]" for i, j in ijs if i != j]
    kernels.append(Kernel("mass_matrix", "q, p", "Mass matrix M(q), g*cm^2.",
                          [f"M = np.empty(({n}, {n}))"] + lines, ops, "M"))
    lines, ops = em.block([(f"C[{i}]", eom.C[i]) for i in range(n)], state="q")
    kernels.append(Kernel("velocity_terms", "q, qd, p",
                          "Velocity-product (Coriolis/centrifugal) terms C(q, qdot), dyne*cm.",
                          [f"C = np.empty({n})"] + lines, ops, "C"))
    lines, ops = em.block([(f"G[{i}]", eom.G[i]) for i in range(n)], state="q")
    kernels.append(Kernel("gravity_terms", "q, p", "Gravity terms G(q) = dP/dq, dyne*cm.",
                          [f"G = np.empty({n})"] + lines, ops, "G"))
    lines, ops = em.block([("E", eom.energy)], state="y")
    kernels.append(Kernel("energy", "y, p", "Total energy K + P of state y, erg (g*cm^2/s^2).",
                          lines, ops, "E"))
    bx, by = ch.body_position
    lines, ops = em.block([("out[0]", bx), ("out[1]", by)], state="q")
    kernels.append(Kernel("body_position", "q, p",
                          "Body centre of mass (x, y) relative to the foot, cm.",
                          ["out = np.empty(2)"] + lines, ops, "out"))
    vx, vy = ch.body_velocity
    lines, ops = em.block([("out[0]", vx), ("out[1]", vy)], state="y")
    kernels.append(Kernel("body_velocity", "y, p",
                          "Body centre-of-mass velocity (vx, vy) of state y, cm/s (thesis A.5).",
                          ["out = np.empty(2)"] + lines, ops, "out"))
    outs = []
    for k, (px, py) in enumerate(ch.joint_positions[1:], start=1):
        outs += [(f"out[{k}, 0]", px), (f"out[{k}, 1]", py)]
    lines, ops = em.block(outs, state="q")
    kernels.append(Kernel("joint_positions", "q, p",
                          "Foot, then the end of each link: array (n+1, 2), cm.",
                          [f"out = np.zeros(({n + 1}, 2))"] + lines, ops, "out"))

    # -- initial pose (A.1 / A.2) -----------------------------------------------
    pose = eom.initial_pose
    xin = {pose.x: "x_cm", pose.y: "y_cm"}
    outs = [("d", pose.d)] + [(f"a{i}", a) for i, a in enumerate(pose.angles)]
    lines, ops = em.block(outs, state="q", trig=False, extra_inputs=xin)
    # np.empty and a loop, not np.full: no compile of np.full's implementation (0.2 s of a cold first run)
    body = [f"q = np.empty({n})", f"for i in range({n}):", "    q[i] = math.nan"] + lines + [
        "if not (d > 0.0 and d <= l1 + l2 and d >= abs(l1 - l2)):",
        "    return q",
    ] + [f"q[{i}] = {_angle_wrap(f'a{i}')}" for i in range(n)]
    kernels.append(Kernel(
        "initial_angles", "x_cm, y_cm, p",
        "Joint angles (rad, wrapped to (-pi, pi]) with the body at (x_cm, y_cm) from the foot\n"
        "    (thesis A.1/A.2); all NaN when the pose does not exist (foot-hip distance d\n"
        "    outside [|l1 - l2|, l1 + l2]).",
        body, ops, "q"))

    # -- muscles (rigid-tendon musculotendons, derive/muscles.py) -------------------
    mus = ch.muscles
    nm = len(mus)
    if nm:
        if config.lane_width:       # the lane kernel does not take muscles yet: the scalar batch kernel runs them
            config = dataclasses.replace(config, lane_width=0)
        outs = []
        for k in range(nm):
            outs += [(f"out[{k}, 0]", mus.length[k]), (f"out[{k}, 1]", mus.velocity[k]),
                     (f"out[{k}, 2]", mus.tendon_force[k])]
        lines, ops = em.block(outs, state="y")
        kernels.append(Kernel(
            "muscle_states", "y, p",
            "Per muscle (MUSCLE_NAMES): musculotendon length (cm), its lengthening rate (cm/s) and the\n"
            "    tendon force (dyne, contractile) of state y: array (muscles, 3). Rigid tendon (De Groote 2016).",
            [f"out = np.empty(({nm}, 3))"] + lines, ops, "out"))

    # -- right-hand sides ---------------------------------------------------------
    # Scalar cores: state, parameters and torques in, derivatives and aux out as
    # tuples; the run loop keeps everything in registers (no arrays per step).
    ns = 2 * n + nm
    state_args = ", ".join(f"u{i}" for i in range(ns))
    forcing = eom.forcing()
    outs = [(mnames[i][j], eom.M[i, j]) for i, j in ijs]
    outs += [(f"b{i}", forcing[i]) for i in range(n)]
    outs += [("bx", bx), ("by", by)]
    outs += [(f"v{k}", mus.rates[k]) for k in range(nm)]
    lines, ops = em.block(outs, state="s")
    sol, sops = em.solve(n, mnames, [f"b{i}" for i in range(n)], [f"a{i}" for i in range(n)])
    grf, gops = em.ground_reaction(lines, {i: f"a{i}" for i in range(n)})
    derivs = [f"u{n + i}" for i in range(n)] + [f"a{i}" for i in range(n)] + [f"v{k}" for k in range(nm)]
    kernels.append(Kernel(
        "_deriv_free", f"{state_args}, P, T",
        "All joints free. Returns (dy, aux): dy/dt of the state (u0.. angles rad, then rates rad/s)\n"
        "    and aux = (0, body x (cm), body y (cm), mass_ok, ground force on the foot x, y (dyne)); P\n"
        "    parameters, T joint torques (dyne*cm), as tuples. mass_ok 0.0 (M not positive definite,\n"
        "    MASS_PIVOT_RTOL): the accelerations and the ground force are NaN.",
        lines + sol + grf, f"{ops}; solve: {sops}; ground force: {gops}",
        f"({', '.join(derivs)}), (0.0, bx, by, mass_ok, fx, fy)", inline=True))

    locked = eom.locked
    if locked is not None:
        free, M_rr, b_r, M_jr, h_j = eom.locked_system()
        r = len(free)
        rn = [[f"M{min(a, b)}{max(a, b)}" for b in range(r)] for a in range(r)]
        outs = [(rn[a][b], M_rr[a, b]) for a in range(r) for b in range(a, r)]
        outs += [(f"b{a}", b_r[a]) for a in range(r)]
        outs += [(f"Mj{a}", M_jr[0, a]) for a in range(r)]
        outs += [("hj", h_j), ("bx", bx), ("by", by)]
        outs += [(f"v{k}", mus.rates[k]) for k in range(nm)]
        lines, ops = em.block(outs, state="s")
        sol, sops = em.solve(r, rn, [f"b{a}" for a in range(r)], [f"a{a}" for a in range(r)])
        hold = ["hold = " + " + ".join([f"Mj{a}*a{a}" for a in range(r)] + ["hj"])]
        grf, gops = em.ground_reaction(lines, {i: f"a{a}" for a, i in enumerate(free)}, locked=True)
        d = ["0.0"] * ns
        for a, i in enumerate(free):
            d[i], d[n + i] = f"u{n + i}", f"a{a}"
        for k in range(nm):
            d[2 * n + k] = f"v{k}"
        kernels.append(Kernel(
            "_deriv_locked", f"{state_args}, P, T",
            f"Joint {locked + 1} locked (its rate must be 0). Returns (dy, aux): dy/dt of the state and\n"
            f"    aux = (torque needed to hold joint {locked + 1} (dyne*cm, thesis A.4), body x (cm), body y (cm),\n"
            f"    mass_ok: 0.0 when the free joints' mass matrix is not positive definite, accelerations NaN,\n"
            f"    ground force on the foot x, y (dyne; joint {locked + 1}'s acceleration 0)).",
            lines + sol + hold + grf, f"{ops}; solve: {sops}; ground force: {gops}",
            f"({', '.join(d)}), (hold, bx, by, mass_ok, fx, fy)", inline=True))

    if nm:
        for k in kernels:
            if k.name.startswith("_deriv_"):
                k.doc += ("\n    Muscles: the state's last N_MUSCLES entries are their activations (u{0}..), dy/dt there their\n"
                          "    activation dynamics; T carries each muscle's excitation after the joint torques.").format(2 * n)
    if config.lane_width:
        for k in [k for k in kernels if k.name.startswith("_deriv_")]:
            body = [re.sub(r"\b(ssincos|ssin|scos)\(", lambda m: _LANE_TRIG[m.group(1)] + "(", line)
                    for line in k.body]
            kernels.append(Kernel("_lanes" + k.name, k.args, k.doc + "\n    The lane kernel's copy: the same "
                                  "arithmetic, sin and cos inlined (vectorisable).", body, k.ops, k.returns,
                                  inline=True))

    joints = spec.joints
    return {
        "spec": spec,
        "spec_path": spec.path,
        "model_template": MODEL_TEMPLATE,
        "inputs_hash": inputs_hash(spec),
        "solver_hash": solvers.source_hash(),
        "sympy_version": sp.__version__,
        "config": config,
        "ifc": model_interface(spec),
        "after_slip_modes": AFTER_SLIP_MODES,
        "n": n,
        "n_state": ns,
        "n_inputs": n + nm,
        "muscle_names": [mu.name for mu in mus.muscles],
        "muscle_start": [float(a) for a in mus.start],
        "default_excitations": [(mu.name, mu.excitation_ms) for mu in mus.muscles if mu.excitation_ms],
        "n_aux": len(AUX_FIELDS),
        "aux_fields": AUX_FIELDS,
        "n_params": len(ch.params),
        "params": ch.params,
        "coordinates": [j.coordinate for j in joints],
        "joint_names": [j.name for j in joints],
        "joint_modes": [j.mode for j in joints],
        "driven": [i for i, j in enumerate(joints) if j.mode == "driven"],
        "default_profiles": [(j.name, j.profile_ms_torque) for j in joints if j.profile_ms_torque],
        "locked": -1 if locked is None else locked,
        "friction_default": (joints[locked].friction_default if locked is not None else math.nan),
        "link_names": [lk.name for lk in spec.links],
        "mass_names": [m.name for m in spec.masses],
        "kernels": kernels,
        "dp": _dopri_context(),
    }


def _dopri_context() -> dict:
    """The Dormand--Prince 5(4) pair for the dopri5 template: :data:`beetleleg_gen.solvers.dopri.FLOATS`,
    the dense-output matrix by column (``PT[k]``: the x^(k+1) coefficients of K1..K7) and the
    controller's constants."""
    from beetleleg_gen.solvers import dopri

    f = dopri.FLOATS
    return {**f, "PT": tuple(tuple(row[k] for row in f["P"]) for k in range(4)), "SAFETY": dopri.SAFETY,
            "MIN_FACTOR": dopri.MIN_FACTOR, "MAX_FACTOR": dopri.MAX_FACTOR, "ERROR_ORDER": dopri.ERROR_ORDER}


def _literal(x) -> str:
    """A float literal that round-trips (``inf``/``nan`` as ``math.inf``/``math.nan``)."""
    if isinstance(x, float):
        if math.isnan(x):
            return "math.nan"
        if math.isinf(x):
            return "math.inf" if x > 0 else "-math.inf"
        return repr(x)
    return repr(x)


def _docstring_text(text) -> str:
    """``text`` made safe inside a triple-quoted docstring: backslashes and quotes escaped,
    control characters as escapes (it renders as the text; it can never close the string)."""
    out = []
    for ch in str(text):
        if ch in '\\"':
            out.append("\\" + ch)
        elif ch.isprintable():
            out.append(ch)
        else:
            out.append(ch.encode("unicode_escape").decode("ascii"))
    return "".join(out)


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    env.filters["py"] = _literal
    env.filters["doc"] = _docstring_text
    env.filters["pytuple"] = lambda xs: "(" + "".join(_literal(x) + ", " for x in xs).rstrip(" ") + ")" \
        if len(xs) == 1 else "(" + ", ".join(_literal(x) for x in xs) + ")"
    return env


def render_model(spec: Spec, config: CodegenConfig | None = None, eom: EquationsOfMotion | None = None) -> str:
    """Source of the generated kernel module of ``spec`` (checked to be valid Python before it is returned).

    ``eom``, the equations already derived from ``spec``, saves deriving them again.

    Raises
    ------
    SyntaxError
        When the templates rendered something that does not parse -- a bug of the generator,
        never of the spec: nothing is written then.
    """
    src = _environment().get_template(MODEL_TEMPLATE).render(**kernel_context(spec, config, eom))
    compile(src, f"generated/{spec.module_name}.py", "exec")
    return src


def render_all(specs=None, config: CodegenConfig | None = None) -> dict[str, str]:
    """``{file name: source}`` for every spec plus the package ``__init__.py``."""
    specs = specs if specs is not None else [load_spec(p) for p in model_paths()]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"two specs share a model name: {sorted(names)}")
    files = {f"{s.module_name}.py": render_model(s, config) for s in specs}
    files["__init__.py"] = render_init(specs)
    return dict(sorted(files.items()))


def render_init(specs) -> str:
    """Source of generated/__init__.py, listing the models of ``specs``."""
    return _environment().get_template(INIT_TEMPLATE).render(
        models=sorted((s.name, s.module_name, s.title, s.variant_of) for s in specs), template=INIT_TEMPLATE)


def write_generated(out_dir: Path = GENERATED_DIR, files: dict[str, str] | None = None) -> list[str]:
    """Write the rendered files; return the names of those that changed.

    Files are written to a temporary name then renamed, so an interrupted
    run leaves no half-written module; stale ``*.py`` files are removed.
    """
    files = files if files is not None else render_all()
    out_dir.mkdir(parents=True, exist_ok=True)
    changed = []
    for name, text in files.items():
        path = out_dir / name
        if path.exists() and path.read_text(encoding="utf-8") == text:
            continue
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
        changed.append(name)
    for path in sorted(out_dir.glob("*.py")):
        if path.name not in files:
            path.unlink()
            changed.append(path.name)
    return changed

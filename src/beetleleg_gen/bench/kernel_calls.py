"""Every place the bench touches the generated kernels' interface, gathered in one module.

The bench calls the numba kernels of ``generated/`` by name and hands them arrays in the layouts they
declare (:mod:`beetleleg_gen.interface` reads them by name). Nothing else in :mod:`beetleleg_gen.bench`
reads a generated module, so a change of the kernel interface is made here (the hand-written C in
``bench/`` keeps its own frozen copy of these layouts, see
:mod:`beetleleg_gen.bench.contenders.c_harness`). What is assumed, each function saying it again:

names
    ``run`` (one run), ``run_batch`` (many runs; may be missing), ``eval_rhs`` (one right-hand side into
    arrays), ``_deriv_<mode>`` (the scalar right-hand side the run loop inlines; may be missing), all but
    the last taking the run mode's code (``MODE_FREE``, ``MODE_LOCKED``) first; module constants
    ``DEFAULT_SETTINGS`` / ``SETTINGS_FIELDS``, ``STOP_TABLE``, ``OUT_FIELDS``, ``AUX_FIELDS``,
    ``TRAJ_COLUMNS``, ``STOP_REASONS``, ``SPEC_SHA256``, ``SPEC_PATH``.
argument order
    ``run(mode, y0, p, tau, t_f, settings, h, t_max, traj, y_end, out)``,
    ``run_batch(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs)`` (``tau``: a torque table,
    one row per knot of ``TORQUE_COLUMNS``; the bench's torques are constant: one row, :func:`torque_tables`),
    ``eval_rhs(mode, y, p, tau, dy, aux)``, ``_deriv_<mode>(u0, ..., u<2n-1>, P, T) -> (dy, aux)``
    (``P``, ``T`` tuples of the parameters and torques).
layouts
    the settings array by ``SETTINGS_FIELDS`` (limits rad, ground cm, event mode); an ``out`` row by
    ``OUT_FIELDS`` (:func:`out_layout`); ``aux``: ``AUX_FIELDS``; ``traj``: one column per
    ``TRAJ_COLUMNS`` (the bench asks for no rows).
stop reasons
    0 none, then one per row of ``STOP_TABLE`` (:func:`stop_constraints`), then max_time
    (:func:`max_time_reason`); their names are ``STOP_REASONS``.

Examples
--------
>>> import numpy as np
>>> from types import SimpleNamespace
>>> from beetleleg_gen.kernels import get_model
>>> m = get_model("two-link")
>>> run_name("free"), batch_name("free"), batch_kernel(m, "free") is not None
('run[free]', 'run_batch[free]', True)
>>> cons = stop_constraints(m, stop_limits(m, located_stops(m)))
>>> [reason_names(m)[c.reason] for c in cons], reason_names(m)[max_time_reason(m)]
(['theta1_min', 'theta1_max', 'theta2_min', 'theta2_max', 'body_height'], 'max_time')
>>> p = m.params()
>>> one = SimpleNamespace(y0s=m.initial_state(6.0, 8.0, p)[None], ps=p[None], taus=m.torques(1450.0)[None],
...                       t_fs=np.array([np.inf]))
>>> go, y_ends, outs = single_calls(run_kernel(m, "free"), located_stops(m), empty_traj(m), n_out(m), one,
...                                 1e-4, 2.0)
>>> go()
>>> xtravel_mm, reasons, steps = decode_outs(outs, out_layout(m))
>>> reason_names(m)[reasons[0]], bool(steps[0] > 0)
('theta2_max', True)
"""

from __future__ import annotations

from pathlib import PurePosixPath
from typing import NamedTuple

import numpy as np

__all__ = ["RUN_FUNCTION", "StopLimits", "StopConstraint", "KernelCall", "run_name", "batch_name", "run_kernel",
           "batch_kernel", "dopri5_kernels", "module_file", "spec_sha256", "spec_file", "reason_names", "default_stops",
           "located_stops", "stop_limits", "stop_constraints", "max_time_reason", "n_out", "out_layout",
           "torque_tables", "empty_traj", "single_calls", "batch_call", "decode_outs", "rhs_function", "aux_named", "rhs_loop"]

#: the generated function a run calls (its name in the LLVM IR)
RUN_FUNCTION = "run"
#: the out fields the bench reads
_OUT_READ = ("reason", "x_start_cm", "x_end_cm", "steps")


class KernelCall(NamedTuple):
    """A generated kernel, the run-mode code it takes as its first argument, and ``tables``: the
    function turning the bench's constant joint torques (cases x joints, dyne*cm) into the kernel's
    torque tables (cases x 1 knot x ``TORQUE_COLUMNS``)."""

    fn: object
    mode: int
    tables: object = None


class StopLimits(NamedTuple):
    """The stop settings decoded from a ``STOPS`` array: joint angle limits (rad) and the ground (cm)."""

    lows: tuple[float, ...]
    highs: tuple[float, ...]
    ground_cm: float


class StopConstraint(NamedTuple):
    """One stop constraint: the run stops when its value falls to <= 0 and reports ``reason``.

    ``kind`` is ``min`` (``q[joint] - bound``), ``max`` (``bound - q[joint]``), ``ground`` (body height -
    bound), ``slip_pos`` (``t_f - hold torque``) or ``slip_neg`` (``t_f + hold torque``).
    """

    reason: int
    kind: str
    joint: int
    bound: float

    def value(self, q, body_y_cm: float, hold: float, t_f: float) -> float:
        """The constraint's value at joint angles ``q``, body height, hold torque and friction ``t_f``."""
        if self.kind == "min":
            return q[self.joint] - self.bound
        if self.kind == "max":
            return self.bound - q[self.joint]
        if self.kind == "ground":
            return body_y_cm - self.bound
        return t_f - hold if self.kind == "slip_pos" else t_f + hold


# -- names and metadata ---------------------------------------------------------------------------------

def run_name(mode: str) -> str:
    """How the bench names the one-run kernel in a run mode (``run[locked]``)."""
    return f"run[{mode}]"


def batch_name(mode: str) -> str:
    """How the bench names the batch kernel in a run mode."""
    return f"run_batch[{mode}]"


def run_kernel(model, mode: str) -> KernelCall:
    """``run(mode, y0, p, tau, t_f, settings, h, t_max, traj, y_end, out)`` of a model, with the mode's code."""
    return KernelCall(model.kernel(RUN_FUNCTION), model.interface.mode_code(mode), lambda taus: torque_tables(model, taus))


def batch_kernel(model, mode: str) -> KernelCall | None:
    """``run_batch(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs)``, or None when not generated."""
    fn = getattr(model.module, "run_batch", None)
    return None if fn is None else KernelCall(fn, model.interface.mode_code(mode),
                                              lambda taus: torque_tables(model, taus))


def dopri5_kernels(model, mode: str) -> tuple[KernelCall | None, KernelCall | None]:
    """``run_dopri5(mode, y0, p, tau, t_f, settings, rtol, atol, t_max, traj, y_end, out)`` and
    ``run_batch_dopri5(mode, y0s, ps, taus, t_fs, settings, rtol, atol, t_max, y_ends, outs)`` of a model (the
    adaptive Dormand-Prince 5(4) kernels), each None when not generated."""
    code = model.interface.mode_code(mode)
    return tuple(None if getattr(model.module, name, None) is None else
                 KernelCall(getattr(model.module, name), code, lambda taus: torque_tables(model, taus))
                 for name in ("run_dopri5", "run_batch_dopri5"))


def lanes_kernel(model, mode: str) -> KernelCall | None:
    """``run_batch_lanes(mode, y0s, ..., outs, width, blocks, vsteps)``, or None when the module has no lane
    kernel (``CodegenConfig.lane_width`` 0, the default)."""
    fn = getattr(model.module, "run_batch_lanes", None)
    return None if fn is None else KernelCall(fn, model.interface.mode_code(mode),
                                              lambda taus: torque_tables(model, taus))


def lane_width(model) -> int:
    """The module's ``LANE_WIDTH`` (0 without a lane kernel)."""
    return int(getattr(model.module, "LANE_WIDTH", 0))


def lanes_call(lanes: KernelCall, stops, n_out_: int, cases, h_s: float, t_max: float, width: int,
               blocks: int):
    """A function doing every case in one ``run_batch_lanes`` call, its output arrays and the per-block
    vector steps: ``(go, y_ends, outs, vsteps)``."""
    y_ends = np.empty_like(cases.y0s)
    outs = np.empty((len(cases.t_fs), n_out_))
    vsteps = np.zeros(max(1, blocks), dtype=np.int64)
    fn, mode = lanes.fn, lanes.mode
    taus = lanes.tables(cases.taus) if lanes.tables is not None else cases.taus

    def go():
        fn(mode, cases.y0s, cases.ps, taus, cases.t_fs, stops, h_s, t_max, y_ends, outs, width, blocks,
           vsteps)
    return go, y_ends, outs, vsteps


def tune_calls(model, mode: str, y0s, ps, t_fs, h_s: float, t_max: float, tune_settings):
    """The tuner kernels on positions (rest states ``y0s``, parameters ``ps``, friction torques ``t_fs``):
    ``(scalar, lanes, runs)`` -- ``scalar()`` and ``lanes()`` each return ``(go, results, y_ends)``, ``go()``
    filling its own TUNE_FIELDS rows and final states by ``tune`` or by ``tune_lanes`` as
    :func:`beetleleg_gen.tune.tune` calls it (its blocks per thread); ``runs(results)`` is the runs they
    took. None when the module has no lane tuner."""
    from beetleleg_gen.tune import _lanes_tuner

    mod = model.module
    if not hasattr(mod, "tune_lanes"):
        return None
    s = tune_settings
    args = (model.interface.mode_code(mode), np.ascontiguousarray(y0s), np.ascontiguousarray(ps),
            np.ascontiguousarray(t_fs), mod.DEFAULT_SETTINGS.copy(), h_s, t_max, s.grid(), float(s.tol_mm),
            float(s.tol_T2), int(s.maxiter))
    n = len(y0s)

    def call(kernel):
        res, ye = np.empty((n, mod.N_TUNE)), np.empty((n, mod.N_STATE))
        return (lambda: kernel(*args, ye, res)), res, ye

    return (lambda: call(mod.tune), lambda: call(_lanes_tuner(mod.tune_lanes, mod.LANE_WIDTH)),
            lambda res: int(np.nansum(res[:, mod.TUNE_RUNS])))


def lane_step_loop(model, mode: str):
    """The lane kernel's loop over the lanes that steps run mode ``mode``: ``(function, args)`` --
    ``_lanes_rk4_<mode>(B, h)`` (the four RK4 stages fused, ``CodegenConfig.lane_fuse``) or
    ``_lanes_stage_<mode>(B, c, w)`` (one stage) -- with arguments to call it on a zero lane buffer;
    None without a lane kernel."""
    mod = model.module
    if not hasattr(mod, "LANE_ROWS"):
        return None
    B = np.zeros(mod.LANE_ROWS * mod.LANE_WIDTH)
    fused = getattr(mod, f"_lanes_rk4_{mode}", None)
    return (fused, (B, 1e-4)) if fused is not None else (getattr(mod, f"_lanes_stage_{mode}"), (B, 0.5, 2.0))


def lane_step_compiled(model, mode: str):
    """The lane kernel's step loop of run mode ``mode`` (:func:`lane_step_loop`) compiled afresh (not from
    numba's cache, whose code numba will not show), called once: a dispatcher to inspect, or None without
    a lane kernel."""
    import numba

    loop = lane_step_loop(model, mode)
    if loop is None:
        return None
    fn, args = loop
    fresh = numba.njit(error_model="numpy")(fn.py_func)
    fresh(*args)
    return fresh


def module_file(model) -> str:
    """File name of the generated module (``two_link.py``)."""
    return model.module.__name__.rsplit(".", 1)[-1] + ".py"


def spec_sha256(model) -> str:
    """SHA-256 of the spec the module was generated from."""
    return model.module.SPEC_SHA256


def spec_file(model):
    """The spec file the module was generated from (``SPEC_PATH`` names a file of ``derive/models/``)."""
    from beetleleg_gen.derive.spec import MODELS_DIR

    return MODELS_DIR / PurePosixPath(model.module.SPEC_PATH).name


def reason_names(model) -> tuple[str, ...]:
    """Stop reason names by the index a run reports (``STOP_REASONS``)."""
    return model.stop_reasons


# -- stops ----------------------------------------------------------------------------------------------

def default_stops(model) -> np.ndarray:
    """The module's default settings array (its default event mode)."""
    return model.module.DEFAULT_SETTINGS


def located_stops(model) -> np.ndarray:
    """A settings array with the stop located inside the step (what the C and the Python contenders do)."""
    return model.interface.settings_array("located")


def stop_limits(model, settings: np.ndarray) -> StopLimits:
    """The joint-angle limits (rad, per joint) and the ground (cm) of a settings array."""
    ifc = model.interface
    return StopLimits(tuple(ifc.limit(settings, c, "low") for c in ifc.coordinates),
                      tuple(ifc.limit(settings, c, "high") for c in ifc.coordinates), ifc.min_height_cm(settings))


def stop_constraints(model, limits: StopLimits) -> tuple[StopConstraint, ...]:
    """The stop constraints of ``STOP_TABLE``, in the order of the reasons a run reports (``STOP_REASONS``),
    but the foot's contact rows (inactive in :func:`located_stops`: ``foot_contact`` ignore)."""
    mod = model.module
    kinds = {("joint_limit", "low"): "min", ("joint_limit", "high"): "max", ("height", "low"): "ground",
             ("hold_torque", "high"): "slip_pos", ("hold_torque", "low"): "slip_neg"}
    cons = []
    for c, (_, kind, joint, side) in enumerate(mod.STOP_TABLE):
        if kind in ("foot_lift", "foot_slip"):  # the foot's contact: never fires with foot_contact ignore,
            continue                            # the bench's settings (located_stops)
        k = kinds[(kind, side)]
        bound = {"min": lambda: limits.lows[joint], "max": lambda: limits.highs[joint],
                 "ground": lambda: limits.ground_cm}.get(k, lambda: 0.0)()
        cons.append(StopConstraint(mod.REASON_FIRST_STOP + c, k, joint if kind == "joint_limit" else -1, bound))
    return tuple(cons)


def max_time_reason(model) -> int:
    """The reason a run reports when no stop fired before t_max."""
    return model.module.REASON_MAX_TIME


# -- runs -----------------------------------------------------------------------------------------------

def n_out(model) -> int:
    """Length of an ``out`` row (``OUT_FIELDS``)."""
    return len(model.module.OUT_FIELDS)


def out_layout(model) -> dict:
    """The columns of an ``out`` row the bench reads, by name (from ``OUT_FIELDS``)."""
    return {name: model.module.OUT_FIELDS.index(name) for name in _OUT_READ}


def torque_tables(model, taus) -> np.ndarray:
    """Constant joint torques (cases x joints, dyne*cm) as the kernels' torque tables: one knot at t = 0 each
    (cases x 1 x ``TORQUE_COLUMNS``), the torques exactly."""
    mod = model.module
    taus = np.atleast_2d(np.asarray(taus, dtype=float))
    tables = np.zeros((len(taus), 1, mod.N_TORQUE))
    tables[:, 0, mod.TORQUE_JOINT:mod.TORQUE_JOINT + mod.N_JOINTS] = taus
    return tables


def empty_traj(model) -> np.ndarray:
    """A trajectory array with no rows: the runs record none."""
    return np.empty((0, len(model.module.TRAJ_COLUMNS)))


def single_calls(run: KernelCall, stops, traj, n_out_: int, cases, h_s: float, t_max: float):
    """A function calling ``run`` once per case (arguments prepared beforehand), and its output arrays.

    ``cases`` has rows ``y0s``, ``ps``, ``taus`` and ``t_fs`` (a :class:`~beetleleg_gen.bench.cases.Cases`).
    Returns ``(go, y_ends, outs)``; ``go()`` fills ``y_ends`` (one state per case) and ``outs`` (one out row
    per case).
    """
    n = len(cases.t_fs)
    y_ends = np.empty_like(cases.y0s)
    outs = np.empty((n, n_out_))
    fn, mode, tables = run
    tabs = tables(cases.taus)
    args = [(cases.y0s[i], cases.ps[i], tabs[i], float(cases.t_fs[i]), y_ends[i], outs[i])
            for i in range(n)]

    def go():
        for y0, p, tau, t_f, y_end, out in args:
            fn(mode, y0, p, tau, t_f, stops, h_s, t_max, traj, y_end, out)
    return go, y_ends, outs


def batch_call(batch: KernelCall, stops, n_out_: int, cases, h_s: float, t_max: float):
    """A function doing every case in one ``run_batch`` call, and its output arrays (as :func:`single_calls`)."""
    y_ends = np.empty_like(cases.y0s)
    outs = np.empty((len(cases.t_fs), n_out_))
    fn, mode, tables = batch
    tabs = tables(cases.taus)

    def go():
        fn(mode, cases.y0s, cases.ps, tabs, cases.t_fs, stops, h_s, t_max, y_ends, outs)
    return go, y_ends, outs


def decode_outs(outs: np.ndarray, layout: dict):
    """``(xtravel_mm, reasons, steps)`` of out rows: x_end - x_start in mm, the stop reason index, RK4 steps.

    ``layout`` names the columns (the kernels': :func:`out_layout`; the C passes its own).
    """
    xtravel = (outs[:, layout["x_end_cm"]] - outs[:, layout["x_start_cm"]]) * 10.0
    return xtravel, outs[:, layout["reason"]].astype(int), outs[:, layout["steps"]].astype(np.int64)


# -- one right-hand side ----------------------------------------------------------------------------------

def rhs_function(model, mode: str):
    """``f(y, p, tau) -> (dy, aux)`` through ``eval_rhs(mode, y, p, tau, dy, aux)``; aux as ``AUX_FIELDS``."""
    ev = model.kernel("eval_rhs")
    code = model.interface.mode_code(mode)
    ns, n_aux = 2 * model.n, len(model.module.AUX_FIELDS)

    def f(y, p, tau):
        dy, aux = np.empty(ns), np.empty(n_aux)
        ev(code, y, p, tau, dy, aux)
        return dy, aux
    return f


def aux_named(model, aux, names) -> np.ndarray:
    """The entries of an ``aux`` array (``AUX_FIELDS``) called ``names``, in that order."""
    fields = list(model.module.AUX_FIELDS)
    return np.asarray(aux)[[fields.index(n) for n in names]]


def rhs_loop(model, mode: str):
    """An njit loop of n right-hand sides (per-evaluation cost), each result feeding the next state.

    Uses the generated scalar core ``_deriv_<mode>`` (what the run loop inlines) when there is one, else the
    array form ``eval_rhs``. Returns ``(loop, name)``; ``loop(n, y0, p, tau)`` returns the sum of the body
    heights (so that nothing is optimised away).
    """
    import numba

    deriv = getattr(model.module, f"_deriv_{mode}", None)
    body_y = model.module.AUX_FIELDS.index("body_y_cm")
    if deriv is None:
        ev = model.kernel("eval_rhs")
        n_aux, by, code = len(model.module.AUX_FIELDS), body_y, model.interface.mode_code(mode)

        @numba.njit
        def loop(n, y0, p, tau):
            y = y0.copy()
            dy = np.empty_like(y)
            aux = np.empty(n_aux)
            acc = 0.0
            for _ in range(n):
                ev(code, y, p, tau, dy, aux)
                for i in range(y.shape[0]):
                    y[i] += 1e-9 * dy[i]
                acc += aux[by]
            return acc
        return loop, f"eval_rhs[{mode}]"
    ns, npar, nt = 2 * model.n, len(model.param_names), model.n
    u = ", ".join(f"u{i}" for i in range(ns))
    src = (f"def loop(n, y0, p, tau):\n"
           f"    P = ({''.join(f'p[{i}], ' for i in range(npar))})\n"
           f"    T = ({''.join(f'tau[{i}], ' for i in range(nt))})\n"
           f"    {u} = {', '.join(f'y0[{i}]' for i in range(ns))}\n"
           f"    acc = 0.0\n"
           f"    for _ in range(n):\n"
           f"        d, x = deriv({u}, P, T)\n"
           f"        {u} = {', '.join(f'u{i} + 1e-9 * d[{i}]' for i in range(ns))}\n"
           f"        acc += x[{body_y}]\n"
           f"    return acc\n")
    scope = {"deriv": deriv}
    exec(compile(src, f"<bench rhs loop {model.name}>", "exec"), scope)
    return numba.njit(scope["loop"]), f"_deriv_{mode}"

"""Batch runs: many cases of one model in one compiled call, parallel over cores.

A *case* is one run of :func:`beetleleg_gen.simulate.simulate`: a body
position (x, y) mm, a knee torque T2 and, for a model with a friction joint, a
friction torque t_f (dyne*cm). :func:`run_batch` validates the inputs in
Python once, computes every starting pose with the generated
``initial_states`` kernel and runs every case with ``run_batch``: numba
``prange`` loops over the cases, each running the single-run kernel on its own
buffers. No Python runs per case, and the results equal single runs bit for
bit whatever the thread count (``tests/test_batch.py`` checks it).

Positions with no starting pose are not errors: they are reported per case
(:attr:`BatchResult.start_status`: ``unreachable``, ``theta2_limit``,
``below_ground`` ...) and are not run.

Examples
--------
>>> r = run_batch("two-link", [6, 10, 40], [8, 8, 8], [1450, 1650, 1500])
>>> r.start_status
('ok', 'ok', 'unreachable')
>>> [round(float(v), 2) for v in r.time_ms[:2]], r.stop_reasons[:2]
([52.5, 36.02], ('theta2_max', 'theta2_max'))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from beetleleg_gen.convergence import ERROR_FIELDS, refine, warn_not_converged
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, check_finite, get_model, require, resolve_model
from beetleleg_gen.settings import DEFAULT_STEP_MS, DEFAULT_T_MAX_MS, ResolvedSettings, RunSettings, settings_from

__all__ = ["BatchResult", "run_batch", "initial_states", "set_threads", "max_threads", "as_values",
           "chunked", "reason_labels", "run_cases", "broadcast_cases", "threads_of", "LANES_MIN_CASES"]

#: a batch call with fewer cases runs the scalar run_batch even when the module has a lane kernel: a few
#: cases gain nothing from the lanes, and a spec's module not yet in numba's cache would compile the lane
#: kernel (seconds) for them. Either way the results are the same, bit for bit.
LANES_MIN_CASES = 64


def max_threads() -> int:
    """Number of threads numba may use here (``NUMBA_NUM_THREADS``, normally the core count)."""
    return int(numba.config.NUMBA_NUM_THREADS)


def set_threads(threads: int | None) -> int:
    """Use ``threads`` threads for the batch kernels (``None``: all); returns the number set.

    Raises
    ------
    InputError
        Unless ``1 <= threads <= max_threads()``.
    """
    top = max_threads()
    if threads is None:
        n = top
    else:
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or not 1 <= threads <= top:
            raise InputError(f"threads = {threads!r} is not allowed: give an integer in [1, {top}]")
        n = int(threads)
    numba.set_num_threads(n)
    return n


def as_values(name: str, values, *, positive: bool = False, nonnegative: bool = False,
              allow_inf: bool = False) -> np.ndarray:
    """A 1-D float array of user values, each checked by :func:`~beetleleg_gen.kernels.check_finite`.

    Raises
    ------
    InputError
        Naming ``name`` and the first bad value (NaN, inf, out of range, not a number).
    """
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{name} = {values!r} is not a list of numbers") from None
    if arr.ndim != 1:
        raise InputError(f"{name} must be a flat list of numbers, got shape {arr.shape}")
    bad = ~np.isfinite(arr) if not allow_inf else (np.isnan(arr) | (arr == -np.inf))
    if positive:
        bad |= ~(arr > 0)
    if nonnegative:
        bad |= ~(arr >= 0)
    if bad.any():
        check_finite(name, arr[np.argmax(bad)], positive=positive, nonnegative=nonnegative, allow_inf=allow_inf)
    return arr


def chunked(total: int, progress, min_chunk: int):
    """Slices covering ``range(total)``: one slice without ``progress``, else about 2 % each."""
    if progress is None or total <= min_chunk:
        return [slice(0, total)]
    size = max(min_chunk, math.ceil(total / 50))
    return [slice(i, min(i + size, total)) for i in range(0, total, size)]


def reason_labels(model: Model) -> tuple[str, ...]:
    """The model's ``STOP_REASONS`` with repeated names told apart by a sign, in order.

    The three-link model has two ``joint3_slip`` constraints: the torque needed to
    hold joint 3 reaching +t_f (``joint3_slip+``) or -t_f (``joint3_slip-``); every model two
    ``foot_slip`` ones: the ground's horizontal force on the foot reaching +mu F_y (``foot_slip+``)
    or -mu F_y (``foot_slip-``).
    """
    names = model.stop_reasons
    out = []
    for k, name in enumerate(names):
        same = [j for j, n in enumerate(names) if n == name]
        out.append(name if len(same) == 1 else name + ("+" if same.index(k) == 0 else "-"))
    return tuple(out)


def broadcast_cases(rs: ResolvedSettings, t_f, **named):
    """Validate per-case inputs and broadcast them (and t_f) against each other.

    Parameters
    ----------
    rs : ResolvedSettings
        The runs' settings for their model; t_f is per case only in its ``locked`` mode.
    t_f : float, array or None
        Friction torque (dyne*cm); None for the settings' (the model's default unless given).
    **named
        The other inputs by name (``x_mm=...``), scalars or sequences.

    Returns
    -------
    arrays : list of numpy.ndarray
        The named inputs, in the order given, all of one length.
    t_fs : numpy.ndarray
        Friction torque per case (:meth:`~beetleleg_gen.settings.ResolvedSettings.friction_per_case`).
    """
    arrays = [as_values(k, v) for k, v in named.items()]
    per_case_tf = t_f is not None and rs.mode == "locked"
    if per_case_tf:
        arrays.append(as_values("friction", t_f, nonnegative=True, allow_inf=True))
    try:
        arrays = np.broadcast_arrays(*arrays)
    except ValueError:
        names = list(named) + ["t_f"]
        raise InputError(f"{', '.join(names[:-1])} and t_f must have the same length (or be single values), got "
                         + ", ".join(str(len(a)) for a in arrays)) from None
    k = len(named)
    tfs = rs.friction_per_case(arrays[k] if per_case_tf else t_f, len(arrays[0]))
    return list(arrays[:k]), tfs


class threads_of:
    """Context manager: numba's thread count set from :attr:`RunSettings.threads` for its duration
    (None: numba's current count, all it may use unless :func:`set_threads` changed it)."""

    def __init__(self, settings: RunSettings):
        self.threads = settings.threads
        self.old = None

    def __enter__(self):
        if self.threads is not None:
            self.old = numba.get_num_threads()
            numba.set_num_threads(int(self.threads))
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            numba.set_num_threads(self.old)
        return False


def initial_states(model: str | Model | None = None, x_mm=None, y_mm=None, params: dict | None = None,
                   stops: np.ndarray | None = None, *, spec=None):
    """Rest states for many body positions, with a status per position instead of errors.

    Parameters
    ----------
    model : str or Model
    x_mm, y_mm : array_like
        Body centre of mass relative to the foot, mm (same length).
    params : dict, optional
        Parameter overrides by name (cgs), as for :func:`~beetleleg_gen.simulate.simulate`.
    stops : numpy.ndarray, optional
        The limits a start must lie inside (a kernels' settings array, ``Model.stop_settings``);
        default the spec's.
    spec : str or os.PathLike, optional
        A spec file (any path) instead of ``model``: derived and cached on first use
        (:func:`beetleleg_gen.model_cache.load_model`).

    Returns
    -------
    y0s : numpy.ndarray
        (positions, N_STATE) states ``[q, 0]`` (rad, rad/s); NaN rows where no pose.
    status : tuple of str
        ``ok`` or why not (``INIT_STATUS`` of the generated module: ``unreachable``,
        ``theta<i>_limit``, ``below_ground``).
    """
    m = resolve_model(model, spec)
    require(x_mm=x_mm, y_mm=y_mm)
    xs = as_values("x_mm", x_mm)
    ys = as_values("y_mm", y_mm)
    if xs.shape != ys.shape:
        raise InputError(f"x_mm and y_mm need the same length, got {len(xs)} and {len(ys)}")
    p = m.params(params)
    mod = m.module
    n = len(xs)
    y0s = np.empty((n, mod.N_STATE))
    codes = np.empty(n, dtype=np.int64)
    if n:
        mod.initial_states(xs / 10.0, ys / 10.0, np.tile(p, (n, 1)), mod.DEFAULT_SETTINGS if stops is None else stops,
                           y0s, codes)
    return y0s, tuple(mod.INIT_STATUS[c] for c in codes)


@dataclass(frozen=True)
class BatchResult:
    """Outcome of :func:`run_batch`, one entry per case. Lengths mm, times ms, torques dyne*cm.

    Attributes
    ----------
    model : str
    mode : str
        ``free`` or ``locked`` (the run kernel used).
    x_mm, y_mm, T2 : numpy.ndarray
        The cases' inputs (T2 NaN when the cases follow torque profiles).
    t_f : numpy.ndarray
        Friction torque of each case; NaN for a model (or mode) without friction.
    start_status : tuple of str
        ``ok`` for cases that ran, else why there is no starting pose.
    reason : numpy.ndarray of int
        Index into the model's ``STOP_REASONS``; -1 for cases not run.
    time_ms, xtravel_mm, ytravel_mm : numpy.ndarray
        Time of travel and the body's travel (thesis ch. 2.3); NaN when not run.
    steps : numpy.ndarray of int
        RK4 steps taken (-1 when not run).
    hold_torque_end : numpy.ndarray
        Torque holding the friction joint at the stop (locked mode), else NaN.
    y_end : numpy.ndarray
        (cases, N_STATE) final states.
    step_ms : numpy.ndarray
        The RK4 step of each case's reported run, ms (refined per case when no step was given).
    converged : numpy.ndarray of object
        True / False from each case's step-doubling error estimate (None: not run or not checked).
    err_time_ms, err_xtravel_mm, err_ytravel_mm : numpy.ndarray
        That estimate: |result - result at twice the step| (:mod:`beetleleg_gen.convergence`).
    torque_profiles : dict
        The torque profiles every case followed, by joint (``((t_ms, dyne_cm), ...)``); empty for T2.
    grf_y_min_dyn, friction_ratio_max : numpy.ndarray
        The ground's force on the pinned foot over each run (tracked by the kernel at the start, every
        accepted step and the located end): the least vertical force, dyne, and the greatest |F_x|/F_y
        while F_y > 0 (NaN: none, or not run).
    integrator : str
        ``rk4`` or ``dopri5``; with dopri5 ``steps`` counts accepted steps, ``step_ms`` is NaN and
        there is no step-doubling estimate (``converged`` None).
    rtol, atol : float or None
        dopri5's tolerances; None for rk4.
    rejected : numpy.ndarray of int or None
        Steps dopri5 rejected per case (-1 when not run); None for rk4.
    after_slip : str
        ``stop`` or ``continue`` (the runs went on past a slip of the friction joint: stick-slip).
    slip_events, slip_reversals : numpy.ndarray of int
        Stick -> slip transitions of each case, and its slips that reversed without sticking (0 for a
        run not continued, -1 when not run).
    slip_time_ms : numpy.ndarray
        Time each case slipped, ms.
    t_k : numpy.ndarray, optional
        The kinetic friction torque of each continued case, dyne*cm (None for runs not continued).
    """

    model: str
    mode: str
    x_mm: np.ndarray
    y_mm: np.ndarray
    T2: np.ndarray
    t_f: np.ndarray
    start_status: tuple[str, ...]
    reason: np.ndarray
    time_ms: np.ndarray
    xtravel_mm: np.ndarray
    ytravel_mm: np.ndarray
    steps: np.ndarray
    hold_torque_end: np.ndarray
    y_end: np.ndarray
    step_ms: np.ndarray
    converged: np.ndarray
    err_time_ms: np.ndarray
    err_xtravel_mm: np.ndarray
    err_ytravel_mm: np.ndarray
    torque_profiles: dict = field(default_factory=dict)
    grf_y_min_dyn: np.ndarray = field(default_factory=lambda: np.empty(0))
    friction_ratio_max: np.ndarray = field(default_factory=lambda: np.empty(0))
    integrator: str = "rk4"
    rtol: float | None = None
    atol: float | None = None
    rejected: np.ndarray | None = None
    after_slip: str = "stop"
    t_k: np.ndarray | None = None
    slip_events: np.ndarray | None = None
    slip_reversals: np.ndarray | None = None
    slip_time_ms: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.x_mm)

    @property
    def stop_reasons(self) -> tuple[str, ...]:
        """Stop reason names (``theta2_max``, ``joint3_slip`` ...); ``""`` for cases not run."""
        names = get_model(self.model).stop_reasons
        return tuple(names[r] if r >= 0 else "" for r in self.reason)

    @property
    def ran(self) -> np.ndarray:
        """Boolean mask of the cases that ran."""
        return self.reason >= 0

    def to_dataframe(self):
        """One row per case, the columns (and units) of the sweep's ``sweep.csv`` (:func:`beetleleg_gen.tidy.batch_frame`)."""
        from beetleleg_gen.tidy import batch_frame

        return batch_frame(self)

    def to_xarray(self):
        """The cases as a grid: dims ``model`` x ``x_mm`` x ``y_mm`` x ``T2`` (x ``t_f``) (:func:`beetleleg_gen.tidy.grid_dataset`)."""
        from beetleleg_gen.tidy import grid_dataset

        return grid_dataset(self.to_dataframe())


def run_batch(model: str | Model | None = None, x_mm=None, y_mm=None, T2=None, t_f=None, *, spec=None,
              frictionless: bool | None = None,
              step_ms: float | None = None, t_max_ms: float | None = None,
              params: dict | None = None, event_mode: str | None = None, limits_deg: dict | None = None,
              progress=None, settings: RunSettings | None = None, torque_profile: dict | None = None,
              excitation: dict | None = None, foot_contact: str | None = None, foot_mu: float | None = None,
              integrator: str | None = None, rtol: float | None = None, atol: float | None = None) -> BatchResult:
    """Run many cases of one model at once, in parallel.

    Parameters
    ----------
    model : str or Model
        ``two-link`` or ``three-link``, or a model loaded from a spec (give this or ``spec``).
    x_mm, y_mm : array_like
        Body centre of mass relative to the foot, mm.
    T2 : array_like, optional
        Constant knee torque, dyne*cm (g*cm^2/s^2), on every driven joint. Give it or
        ``torque_profile`` (or neither, for the spec's default profiles).
    t_f : array_like, optional
        Friction torque at the friction joint, dyne*cm (``inf``: never slips);
        default the model's (10 for the three-link model). Only for a model with
        a friction joint.
    frictionless : bool
        Let the friction joint turn freely instead (run mode ``free``).
    step_ms : float, optional
        Fixed RK4 step, ms; None (default): the run mode's start step, refined per case
        until converged (:mod:`beetleleg_gen.convergence`).
    t_max_ms : float
        Give-up time, ms.
    params : dict, optional
        Parameter overrides by name (cgs).
    event_mode : str
        Where a run ends (:meth:`~beetleleg_gen.kernels.Model.stop_settings`):
        ``located`` inside the last step (default), ``grid_before``, ``grid_after``.
    limits_deg : dict, optional
        Joint limit overrides, degrees: ``{"theta2": (40, 150)}``.
    progress : callable, optional
        Called as ``progress(done, total)`` after each chunk of cases of the first pass.
    settings : RunSettings, optional
        ``frictionless`` ... ``limits_deg`` (and ``threads``, ``check``) at once, instead of one by one.
    spec : str or os.PathLike, optional
        A spec file (any path) instead of ``model``: derived and cached on first use
        (:func:`beetleleg_gen.model_cache.load_model`).
    torque_profile : dict, optional
        Time-varying torques by driven joint, shared by every case: ``{"knee": [(0, 0), (20, 1400)]}``
        (time ms, dyne*cm; :meth:`~beetleleg_gen.kernels.Model.drive`). Not with ``T2``; a driven joint
        given no profile takes the spec's default profile.
    excitation : dict, optional
        A model with muscles: each muscle's excitation (0..1) by name, a constant or knots (time ms,
        excitation), shared by every case; default the spec's ``excitation_ms``, else 0.
    foot_contact, foot_mu : optional
        ``ignore`` (default) or ``check`` the ground's force on the foot, and the friction coefficient
        it is checked against (default 0.6, an assumption); see :class:`~beetleleg_gen.settings.RunSettings`.
    integrator, rtol, atol : optional
        ``rk4`` (default) or ``dopri5`` and its tolerances, as for :func:`~beetleleg_gen.simulate.simulate`.

    The inputs broadcast against each other (scalars repeat). Cases are run in chunks of
    about half a second each, so an interrupt is seen within that; results do not depend
    on the chunks or the thread count. Cases not converged are reported with a
    :class:`~beetleleg_gen.convergence.NotConvergedWarning`.

    Returns
    -------
    BatchResult

    Raises
    ------
    InputError
        A NaN or out-of-range input, naming it; positions without a starting pose
        are not errors (see :attr:`BatchResult.start_status`).
    """
    m = resolve_model(model, spec)
    require(x_mm=x_mm, y_mm=y_mm)
    mod = m.module
    s = settings_from(settings, frictionless=frictionless, step_ms=step_ms, t_max_ms=t_max_ms, params=params,
                      event_mode=event_mode, limits_deg=limits_deg, foot_contact=foot_contact, foot_mu=foot_mu,
                      integrator=integrator, rtol=rtol, atol=atol)
    rs = s.resolve(m)
    if T2 is not None and torque_profile:
        raise InputError("give T2 (constant torques) or torque_profile, not both")
    if T2 is None:
        drive = m.drive(None, torque_profile, excitation)
        (xs, ys), tfs = broadcast_cases(rs, t_f, x_mm=x_mm, y_mm=y_mm)
        T2s = np.full(len(xs), np.nan)
    else:
        drive = None
        (xs, ys, T2s), tfs = broadcast_cases(rs, t_f, x_mm=x_mm, y_mm=y_mm, T2=T2)
        if not m.driven and np.any(T2s != 0.0):         # a model with no driven joint refuses a torque
            m.torques(float(T2s[T2s != 0.0][0]))
    n = len(xs)
    with threads_of(s):
        y0s, status = initial_states(m, xs, ys, dict(s.params), rs.kernel_settings)
        idx = np.flatnonzero(np.array([st == "ok" for st in status], dtype=bool))
        if drive is None:         # constant torques; a model with muscles: its excitations shared by every case
            e_constants, e_profiles, _ = m.excitation_inputs(excitation)
            taus = m.interface.torque_tables(len(idx), {**{j: T2s[idx] for j in m.driven},
                                                        **{i: np.full(len(idx), v) for i, v in e_constants.items()}},
                                             e_profiles or None)
        else:
            taus = np.repeat(drive.table[None], len(idx), axis=0)
        r = refine(batch_runner(m, rs, np.ascontiguousarray(y0s[idx]), np.tile(rs.params, (len(idx), 1)), taus,
                                np.ascontiguousarray(tfs[idx]), progress),
                   len(idx), rs.h_s, s.t_max_s, auto=rs.auto, check=rs.check)
    if rs.adaptive:                     # no fixed step: dopri5 chose its own
        r["step_ms"][:] = np.nan
    warn_not_converged(f"run_batch {m.name}", r["converged"], r["step_ms"])

    def spread(values, fill=np.nan, dtype=float):
        full = np.full(n, fill, dtype=dtype)
        full[idx] = values
        return full

    y_end = np.full((n, mod.N_STATE), np.nan)
    y_end[idx] = r["y_end"]
    return BatchResult(
        model=m.name, mode=rs.mode, x_mm=xs.copy(), y_mm=ys.copy(), T2=T2s.copy(),
        t_f=tfs if rs.locked else np.full(n, np.nan), start_status=status,
        reason=spread(r["reason"], -1, np.int64),
        time_ms=spread(r["time_ms"]),
        xtravel_mm=spread(r["xtravel_mm"]),
        ytravel_mm=spread(r["ytravel_mm"]),
        steps=spread(r["steps"], -1, np.int64),
        hold_torque_end=spread(r["hold_torque_end"]) if rs.locked else np.full(n, np.nan),
        y_end=y_end, step_ms=spread(r["step_ms"]), converged=spread(r["converged"], None, object),
        **{f: spread(r[f]) for f in ERROR_FIELDS},
        torque_profiles={} if drive is None else dict(drive.profiles),
        grf_y_min_dyn=spread(r["grf_y_min_dyn"]), friction_ratio_max=spread(r["friction_ratio_max"]),
        integrator=rs.integrator, rtol=rs.rtol, atol=rs.atol,
        rejected=spread(r["rejected"], -1, np.int64) if rs.adaptive else None,
        after_slip="continue" if rs.continued else "stop",
        t_k=(tfs.copy() if s.friction_kinetic is None else np.full(n, s.friction_kinetic)) if rs.continued else None,
        slip_events=spread(r["slip_events"], -1, np.int64), slip_reversals=spread(r["slip_reversals"], -1, np.int64),
        slip_time_ms=spread(r["slip_time_ms"]),
    )


def batch_runner(m: Model, rs: ResolvedSettings, y0s, ps, taus, t_fs, progress=None):
    """``run_at(idx, h_s, t_max_s)``: the cases ``idx`` run by the batch kernel, decoded (for
    :func:`beetleleg_gen.convergence.refine`); progress is reported on the first call only."""
    ifc = m.interface
    kernel = m.kernel(rs.kernel_name("run_batch"))
    if (not rs.adaptive and hasattr(m.module, "run_batch_lanes") and taus.shape[1] == 1 and not rs.continued
            and len(y0s) >= LANES_MIN_CASES):
        # a lane kernel (CodegenConfig.lane_width > 0), constant torques (one-row tables) and enough cases to
        # fill the lanes: the same results as run_batch, bit for bit
        kernel = _lanes_kernel(m.kernel("run_batch_lanes"), m.module.LANE_WIDTH)
    calls = []

    def run_at(idx, h_s, t_max_s):
        y0, p, tau, tf = (np.ascontiguousarray(a[idx]) for a in (y0s, ps, taus, t_fs))
        y_ends = np.full((len(idx), m.module.N_STATE), np.nan)
        outs = ifc.out_buffer(len(idx))
        report = progress if not calls else None
        calls.append(len(idx))
        for sl in timed_chunks(len(idx)):
            kernel(rs.mode_code, y0[sl], p[sl], tau[sl], tf[sl], rs.kernel_settings, *rs.integration_args(h_s), t_max_s,
                   y_ends[sl], outs[sl])
            if report is not None:
                report(sl.stop, len(idx))
        d = ifc.decode_runs(outs)
        d["y_end"] = y_ends
        return d
    return run_at


def _lanes_kernel(lanes, width: int):
    """run_batch_lanes called as run_batch: all ``width`` lanes, one block of lanes per thread (the blocks
    take the cases from a shared counter)."""
    def kernel(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs):
        blocks = numba.get_num_threads()
        lanes(mode, y0s, ps, taus, t_fs, settings, h, t_max, y_ends, outs, width, blocks,
              np.zeros(blocks, dtype=np.int64))
    return kernel


def timed_chunks(total: int, seconds: float = 0.5, first: int = 32):
    """Slices covering ``range(total)``, each sized from the time the previous ones took to take about
    ``seconds``: a long batch returns to Python (and sees an interrupt) that often.

    A chunk is never smaller than the number of threads (a parallel kernel keeps every thread busy),
    and the time per case is read as a parallel kernel spends it: a chunk of k cases on T threads
    takes about ceil(k / T) case-times.

    Examples
    --------
    >>> [s.stop - s.start for s in timed_chunks(10, first=4)][0] >= min(4, 10)
    True
    """
    import time

    threads = max(1, int(numba.get_num_threads()))
    start = 0
    size = min(max(first, threads), total)
    while start < total:
        stop = min(total, start + max(1, size))
        k = stop - start
        t0 = time.perf_counter()
        yield slice(start, stop)
        dt = time.perf_counter() - t0
        per = dt / math.ceil(k / threads)               # one case's time on one thread
        size = int(seconds / per) * threads if per > 0 else 4 * size
        size = max(threads, min(size, 8 * k + 1))
        start = stop


def run_cases(cases, *, step_ms: float | None = None, t_max_ms: float | None = None,
              progress=None) -> list[dict]:
    """Run ``(model, x_mm, y_mm, T2, t_f)`` cases of any models: one batch call per model.

    Parameters
    ----------
    cases : iterable of tuple
        ``(model, x_mm, y_mm, T2, t_f)``; ``t_f`` None for the model's default
        (it must be None for a model without a friction joint).
    step_ms, t_max_ms, progress
        As for :func:`run_batch`.

    Returns
    -------
    list of dict
        In the order of ``cases``: ``model, x_mm, y_mm, T2, t_f, start_status,
        stop_reason, time_ms, xtravel_mm, ytravel_mm, steps`` (mm, ms, dyne*cm).

    Examples
    --------
    >>> out = run_cases([("two-link", 6, 8, 1450, None), ("three-link", 6, 8, 1400, 10.0)])
    >>> [(r["model"], r["stop_reason"], round(r["time_ms"], 2)) for r in out]
    [('two-link', 'theta2_max', 52.5), ('three-link', 'joint3_slip', 26.51)]
    """
    cases = list(cases)
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(cases):
        if len(c) != 5:
            raise InputError(f"case {i + 1} = {c!r}: give (model, x_mm, y_mm, T2, t_f)")
        groups.setdefault(c[0], []).append(i)
    out: list[dict | None] = [None] * len(cases)
    for name, idx in groups.items():
        m = get_model(name)
        tfs = [cases[i][4] for i in idx]
        if m.friction_joint >= 0:
            tf = [m.friction_default if t is None else t for t in tfs]
        else:
            if any(t is not None for t in tfs):
                raise InputError(f"friction applies to a joint held by friction; model {name} has none")
            tf = None
        res = run_batch(m, [cases[i][1] for i in idx], [cases[i][2] for i in idx], [cases[i][3] for i in idx], tf,
                        step_ms=step_ms, t_max_ms=t_max_ms, progress=progress)
        reasons = res.stop_reasons
        for k, i in enumerate(idx):
            out[i] = {"model": name, "x_mm": float(res.x_mm[k]), "y_mm": float(res.y_mm[k]), "T2": float(res.T2[k]),
                      "t_f": None if tf is None else float(res.t_f[k]), "start_status": res.start_status[k],
                      "stop_reason": reasons[k], "time_ms": float(res.time_ms[k]),
                      "xtravel_mm": float(res.xtravel_mm[k]), "ytravel_mm": float(res.ytravel_mm[k]),
                      "steps": int(res.steps[k]), "step_ms": float(res.step_ms[k]), "converged": res.converged[k]}
    return out

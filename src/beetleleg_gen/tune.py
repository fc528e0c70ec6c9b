"""Torque tuning: the knee torque T2 that gives a flat push-off (ytravel = 0).

The thesis varies T2 by hand "until the required trajectory, i.e. flat
trajectory with ytravel of 0 +- 0.2 mm, is obtained" (ch. 6 and 7).
:func:`tune` does it automatically, per body position, inside compiled code
(the generated ``tune_<mode>`` kernels, parallel over positions):

1. *bracket*: ytravel is computed on a T2 grid from ``T2_lo`` upward in steps of
   ``T2_step`` until it changes sign;
2. *refine*: Brent's method on that bracket until ``|ytravel| <= tol_mm``, or
   until the bracket is narrower than ``tol_T2`` (default: float resolution).

Every position gets a status (:data:`TUNE_STATUS`) instead of a made-up torque:

``ok``
    ``|ytravel| <= tol_mm`` at the returned T2 (re-running it singly gives the same).
``no_bracket``
    ytravel does not change sign on the grid (the leg collapses at every T2
    tried, or never comes down): no flat trajectory in that range. The closest
    approach (``T2_closest``, ``ytravel_closest_mm``) is reported, not a T2.
``jump``
    ytravel changes sign between two torques a few ulps apart with
    ``|ytravel| > tol_mm`` on both sides: a discontinuity (typically where the
    stop reason changes), not a zero. Its location, both sides' ytravel and stop
    reasons are reported, no T2.
``t2_tol``
    The bracket closed to the user's ``tol_T2`` before ``|ytravel| <= tol_mm``:
    T2 is given to within ``tol_T2``, its ytravel is the residual.
``maxiter``, ``nan``
    Refinement ran out of iterations; a run gave a non-finite ytravel. No T2
    (the closest approach is reported).

The tuner tunes a **constant** torque: every run it makes holds T2 on every
driven joint from t = 0 (a one-knot torque table). A spec's default torque
profile (``profile_ms_torque``) is not used here, and no profile shape is scaled
by T2: to study a profile, run it with :func:`~beetleleg_gen.simulate.simulate`
or :func:`~beetleleg_gen.batch.run_batch` (``torque_profile=``).

A run that stops at t = 0 (a constraint fails at the start, e.g. joint 3
slips at once under a large T2) ends the scan; that torque is reported as
``T2_stops_at_start``. Positions without a starting pose are reported with
the pose's status (``unreachable``, ``theta2_limit`` ...) and not tuned.

Examples
--------
>>> r = tune("two-link", [6, 40], [8, 8])
>>> r.status
('ok', 'unreachable')
>>> round(float(r.T2[0]), 1), bool(abs(r.ytravel_mm[0]) <= 1e-3)
(1412.1, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from beetleleg_gen.batch import (
    LANES_MIN_CASES, batch_runner, broadcast_cases, initial_states, reason_labels, threads_of, timed_chunks)
from beetleleg_gen.convergence import ERROR_FIELDS, MAX_HALVINGS, MAX_STEPS, error_estimate, warn_not_converged
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, check_finite, require, resolve_model
from beetleleg_gen.settings import DEFAULT_T_MAX_MS, RunSettings, settings_from
from beetleleg_gen.solvers.layout import SOLVED, TUNE_STATUS

__all__ = ["TuneSettings", "TuneResult", "TUNE_STATUS", "tune", "SOLVED"]


@dataclass(frozen=True)
class TuneSettings:
    """How :func:`tune` brackets and refines. Torques in dyne*cm (g*cm^2/s^2), lengths mm.

    Attributes
    ----------
    T2_lo, T2_hi : float
        Scan range of the bracketing grid, inclusive.
    T2_step : float
        Grid spacing. A double crossing inside one step is not seen.
    tol_mm : float
        Success: ``|ytravel| <= tol_mm`` (the thesis accepted 0.2 mm).
    tol_T2 : float
        Give up refining when the bracket is this narrow. 0 (the default): refine
        to float resolution, so that a sign change is either a zero within
        ``tol_mm`` or a jump.
    maxiter : int
        Cap on refinement runs per position (a jump takes about 60).
    """

    T2_lo: float = 100.0
    T2_hi: float = 4000.0
    T2_step: float = 50.0
    tol_mm: float = 1e-3
    tol_T2: float = 0.0
    maxiter: int = 200

    def __post_init__(self):
        lo = check_finite("tune T2_lo", self.T2_lo)
        hi = check_finite("tune T2_hi", self.T2_hi)
        if not hi > lo:
            raise InputError(f"tune range {lo:g}:{hi:g} is reversed or empty: give LO:HI with LO < HI (dyne*cm)")
        checked = {"T2_lo": lo, "T2_hi": hi, "T2_step": check_finite("tune T2_step", self.T2_step, positive=True),
                   "tol_mm": check_finite("tune tol_mm", self.tol_mm, positive=True),
                   "tol_T2": check_finite("tune tol_T2", self.tol_T2, nonnegative=True)}
        for k, v in checked.items():                 # the numbers, not the text they were given as
            object.__setattr__(self, k, v)
        if isinstance(self.maxiter, (bool, np.bool_)) or not isinstance(self.maxiter, (int, np.integer)) \
                or self.maxiter < 1:
            raise InputError(f"maxiter = {self.maxiter!r} must be an integer >= 1")
        object.__setattr__(self, "maxiter", int(self.maxiter))
        if (hi - lo) / self.T2_step > 100_000:
            raise InputError(f"tune grid {lo:g}:{hi:g} in steps of {self.T2_step:g} has more than 100000 points")

    def grid(self) -> np.ndarray:
        """The bracketing grid: ``T2_lo + k * T2_step`` up to ``T2_hi``, which is always included."""
        n = int(math.floor((self.T2_hi - self.T2_lo) / self.T2_step + 1e-9))
        g = self.T2_lo + self.T2_step * np.arange(n + 1, dtype=float)
        g = g[g < self.T2_hi]
        return np.append(g, self.T2_hi)


@dataclass(frozen=True)
class TuneResult:
    """Outcome of :func:`tune`, one entry per position. Lengths mm, times ms, torques dyne*cm.

    Attributes
    ----------
    status : tuple of str
        :data:`TUNE_STATUS`, or the starting pose's status when it has none.
    T2 : numpy.ndarray
        Tuned torque (NaN unless the status is in :data:`SOLVED`).
    time_ms, xtravel_mm, ytravel_mm, stop_reasons, hold_torque_end
        The run at ``T2`` (NaN / ``""`` when none).
    T2_lo, T2_hi, ytravel_lo_mm, ytravel_hi_mm, reason_lo, reason_hi
        The final bracket (for ``no_bracket``: the ends of the scanned grid); the
        reasons are :func:`~beetleleg_gen.batch.reason_labels` (``joint3_slip+`` /
        ``joint3_slip-`` tell the two slip directions apart).
    T2_closest, ytravel_closest_mm
        The run with the smallest ``|ytravel|`` seen.
    T2_stops_at_start : numpy.ndarray
        The first grid T2 whose run stopped at t = 0 (NaN if none).
    runs, iterations, scan_reason_changes : numpy.ndarray of int
        Runs made, refinement steps, and how often the stop reason changed
        between neighbouring grid points while scanning.
    step_ms : numpy.ndarray
        The RK4 step each position was tuned with, ms (refined when no step was given).
    converged, err_time_ms, err_xtravel_mm, err_ytravel_mm
        The tuned run's step-doubling error estimate (:mod:`beetleleg_gen.convergence`; None /
        NaN where there is no T2).
    """

    model: str
    mode: str
    settings: TuneSettings
    step_ms: np.ndarray
    x_mm: np.ndarray
    y_mm: np.ndarray
    t_f: np.ndarray
    status: tuple[str, ...]
    fields: dict = field(repr=False)

    def __len__(self) -> int:
        return len(self.x_mm)

    def __getattr__(self, name):
        fields = self.__dict__.get("fields", {})
        if name in fields:
            return fields[name]
        raise AttributeError(name)

    @property
    def solved(self) -> np.ndarray:
        """Mask of positions with a tuned T2."""
        return np.array([s in SOLVED for s in self.status], dtype=bool)

    def to_dataframe(self):
        """One row per position, the columns (and units) of the sweep's ``tuned.csv`` (:func:`beetleleg_gen.tidy.tune_frame`)."""
        from beetleleg_gen.tidy import tune_frame

        return tune_frame(self)

    def to_xarray(self):
        """The positions as a grid: dims ``model`` x ``x_mm`` x ``y_mm`` (x ``t_f``); the tuned ``T2`` a variable."""
        from beetleleg_gen.tidy import grid_dataset

        return grid_dataset(self.to_dataframe(), dims=("model", "x_mm", "y_mm", "t_f"))


def _reason_names(model: Model, codes, signed: bool = False) -> tuple[str, ...]:
    names = reason_labels(model) if signed else model.stop_reasons
    return tuple(names[int(c)] if np.isfinite(c) and c >= 0 else "" for c in codes)


def tune(model: str | Model | None = None, x_mm=None, y_mm=None, t_f=None, *, spec=None,
         settings: TuneSettings | None = None,
         frictionless: bool | None = None, step_ms: float | None = None, t_max_ms: float | None = None,
         params: dict | None = None, progress=None, run_settings: RunSettings | None = None,
         foot_contact: str | None = None, foot_mu: float | None = None,
         integrator: str | None = None, rtol: float | None = None, atol: float | None = None) -> TuneResult:
    """Tune T2 for ytravel = 0 at each body position, in parallel over positions.

    Parameters
    ----------
    model : str or Model
    x_mm, y_mm : array_like
        Body positions relative to the foot, mm (broadcast against each other and ``t_f``).
    t_f : array_like, optional
        Friction torque per position (dyne*cm); default the model's.
    settings : TuneSettings, optional
        Grid and tolerances.
    frictionless, step_ms, t_max_ms, params
        As for :func:`~beetleleg_gen.simulate.simulate`. Each position is tuned with one
        fixed step; the tuned run's error is estimated by step doubling, and with no step
        given a position whose tuned run is not converged is tuned again at half the step.
    progress : callable, optional
        ``progress(done, total)`` after each chunk of positions (first pass).
    run_settings : RunSettings, optional
        How each run integrates and stops (instead of ``frictionless`` ... ``atol``).
    integrator, rtol, atol : optional
        ``rk4`` (default) or ``dopri5`` and its tolerances, as for :func:`~beetleleg_gen.simulate.simulate`;
        with dopri5 every run of the scan and the refinement is adaptive, ``step_ms`` is NaN and there
        is no step-doubling estimate.
    spec : str or os.PathLike, optional
        A spec file (any path) instead of ``model``: derived and cached on first use
        (:func:`beetleleg_gen.model_cache.load_model`).
    foot_contact, foot_mu : optional
        ``ignore`` (default) or ``check`` the ground's force on the foot in every run (a run that
        stops with ``foot_lift`` / ``foot_slip`` ends there), and the friction coefficient (default
        0.6, an assumption); see :class:`~beetleleg_gen.settings.RunSettings`.

    Returns
    -------
    TuneResult
        Its fields include ``grf_y_min_dyn`` and ``friction_ratio_max`` of the run at the tuned T2
        (dyne; NaN where no T2 was found).
    """
    m = resolve_model(model, spec)
    require(x_mm=x_mm, y_mm=y_mm)
    if not m.driven:
        raise InputError(f"model {m.name} has no driven joint: there is no torque to tune")
    mod = m.module
    if isinstance(settings, RunSettings):
        raise InputError("tune's settings= is a TuneSettings (the T2 grid and tolerances); give how runs "
                         "integrate as run_settings=RunSettings(...)")
    if settings is not None and not isinstance(settings, TuneSettings):
        raise InputError(f"settings = {settings!r} must be a TuneSettings")
    s = settings or TuneSettings()
    rset = settings_from(run_settings, frictionless=frictionless, step_ms=step_ms, t_max_ms=t_max_ms, params=params,
                         foot_contact=foot_contact, foot_mu=foot_mu, integrator=integrator, rtol=rtol, atol=atol)
    rs = rset.resolve(m)
    (xs, ys), tfs = broadcast_cases(rs, t_f, x_mm=x_mm, y_mm=y_mm)
    n = len(xs)
    with threads_of(rset):
        y0s, start = initial_states(m, xs, ys, dict(rset.params), rs.kernel_settings)
        idx = np.array([i for i, st in enumerate(start) if st == "ok"], dtype=np.int64)
        y0 = np.ascontiguousarray(y0s[idx])
        ps = np.tile(rs.params, (len(idx), 1))
        tf_run = np.ascontiguousarray(tfs[idx])
        res, y_ends, check = _tune_converged(m, rs, s, y0, ps, tf_run, progress)
    full = m.interface.tune_buffer(n)
    full[idx] = res
    col = m.interface.decode_tunes(full)
    status = list(start)
    for i in idx:
        status[i] = TUNE_STATUS[int(col["status"][i])]
    solved = np.array([st in SOLVED for st in status], dtype=bool)

    def ints(a):
        return np.where(np.isfinite(a), a, -1).astype(np.int64)

    def spread(values, fill=np.nan, dtype=float):
        out = np.full(n, fill, dtype=dtype)
        out[idx] = values
        return out

    fields = {
        "T2": np.where(solved, col["T2"], np.nan),
        "time_ms": col["time_ms"],
        "xtravel_mm": col["xtravel_mm"],
        "ytravel_mm": col["ytravel_mm"],
        "stop_reasons": _reason_names(m, col["reason"]),
        "hold_torque_end": col["hold_torque_end"] if rs.locked else np.full(n, np.nan),
        "T2_lo": col["T2_lo"], "T2_hi": col["T2_hi"],
        "ytravel_lo_mm": col["ytravel_lo_mm"], "ytravel_hi_mm": col["ytravel_hi_mm"],
        "reason_lo": _reason_names(m, col["reason_lo"], True), "reason_hi": _reason_names(m, col["reason_hi"], True),
        "T2_closest": col["T2_closest"], "ytravel_closest_mm": col["ytravel_closest_mm"],
        "T2_stops_at_start": col["T2_stops_at_start"],
        "runs": ints(col["runs"]), "iterations": ints(col["iterations"]),
        "scan_reason_changes": ints(col["scan_reason_changes"]),
        "steps": col["steps"],
        "converged": spread(check["converged"], None, object),
        **{f: spread(check[f]) for f in ERROR_FIELDS},
    }
    fields["grf_y_min_dyn"] = col["grf_y_min_dyn"]
    fields["friction_ratio_max"] = col["friction_ratio_max"]
    for k in ("time_ms", "xtravel_mm", "ytravel_mm", "grf_y_min_dyn", "friction_ratio_max"):
        fields[k] = np.where(solved, fields[k], np.nan)
    y_end = np.full((n, mod.N_STATE), np.nan)
    y_end[idx] = y_ends
    fields["y_end"] = y_end
    step = spread(check["step_ms"])
    if rs.adaptive:                     # no fixed step: dopri5 chose its own
        step[:] = np.nan
    warn_not_converged(f"tune {m.name}", fields["converged"], step)
    return TuneResult(model=m.name, mode=rs.mode, settings=s, step_ms=step, x_mm=xs.copy(),
                      y_mm=ys.copy(), t_f=tfs if rs.locked else np.full(n, np.nan), status=tuple(status),
                      fields=fields)


def _tune_converged(m: Model, rs, s: TuneSettings, y0, ps, t_fs, progress):
    """Tune every position at the settings' step; estimate each tuned run's error at twice the step and,
    with no step given, tune again at half the step where it is not converged.

    Returns the TUNE_FIELDS rows, the final states and the check: ``step_ms``, ``converged`` (object:
    None where there is no T2) and the :data:`~beetleleg_gen.convergence.ERROR_FIELDS`.
    """
    n = len(y0)
    ifc = m.interface
    res, y_ends = _tune_at(m, rs, s, y0, ps, t_fs, rs.h_s, progress)
    check = {"step_ms": np.full(n, rs.h_s * 1e3), "converged": np.full(n, None, dtype=object),
             **{f: np.full(n, np.nan) for f in ERROR_FIELDS}}
    if not rs.check or n == 0:
        return res, y_ends, check
    t_max_s = rs.settings.t_max_s

    def estimate(rows, h_s, coarse_h_s):
        """Error of the tuned runs of ``rows`` (at ``h_s``) against the same T2 at ``coarse_h_s``."""
        tuned = ifc.decode_tunes(res[rows])
        coarse = _runs_at(m, rs, y0[rows], ps[rows], t_fs[rows], tuned["T2"], coarse_h_s, t_max_s)
        est = error_estimate(tuned, coarse)
        for f in ERROR_FIELDS:
            check[f][rows] = est[f]
        check["converged"][rows] = [bool(c) for c in est["converged"]]
        check["step_ms"][rows] = h_s * 1e3

    solved = np.flatnonzero(np.isin(ifc.decode_tunes(res)["status"], [TUNE_STATUS.index(x) for x in SOLVED]))
    estimate(solved, rs.h_s, 2.0 * rs.h_s)
    h = rs.h_s
    for _ in range(MAX_HALVINGS if rs.auto else 0):
        # every run of a tune (the scan's may reach t_max) must fit in MAX_STEPS at the halved step
        if t_max_s / (0.5 * h) > MAX_STEPS:
            break
        pending = np.array([i for i in solved if check["converged"][i] is False], dtype=np.int64)
        if not len(pending):
            break
        h *= 0.5
        r2, ye2 = _tune_at(m, rs, s, y0[pending], ps[pending], t_fs[pending], h, None)
        solved_now = np.isin(ifc.decode_tunes(r2)["status"], [TUNE_STATUS.index(x) for x in SOLVED])
        # a position the finer step no longer solves keeps its coarser result, marked not converged
        better = pending[solved_now]
        res[better], y_ends[better] = r2[solved_now], ye2[solved_now]
        solved = np.setdiff1d(solved, pending[~solved_now])
        estimate(better, h, 2.0 * h)
    return res, y_ends, check


def _tune_at(m: Model, rs, s: TuneSettings, y0, ps, t_fs, h_s: float, progress):
    """The tune kernel on every row at step ``h_s`` (s): TUNE_FIELDS rows and final states."""
    n = len(y0)
    res = m.interface.tune_buffer(n)
    y_ends = np.full((n, m.module.N_STATE), np.nan)
    kernel = m.kernel(rs.kernel_name("tune"))
    if not rs.adaptive and hasattr(m.module, "tune_lanes") and not rs.continued and n >= LANES_MIN_CASES:
        # a lane kernel (CodegenConfig.lane_width > 0) and enough positions to fill its lanes: the same
        # results as tune, bit for bit (every run run()'s, every decision solvers.tuning's)
        kernel = _lanes_tuner(m.kernel("tune_lanes"), m.module.LANE_WIDTH)
    grid = s.grid()
    old_chunk = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)  # positions differ in cost: hand them out one by one
    try:
        for sl in timed_chunks(n, first=4):
            kernel(rs.mode_code, y0[sl], ps[sl], t_fs[sl], rs.kernel_settings, *rs.integration_args(h_s),
                   rs.settings.t_max_s, grid, float(s.tol_mm), float(s.tol_T2), int(s.maxiter), y_ends[sl], res[sl])
            if progress is not None:
                progress(sl.stop, n)
    finally:
        numba.set_parallel_chunksize(old_chunk)
    return res, y_ends


def _lanes_tuner(lanes, width: int):
    """tune_lanes called as tune: all ``width`` lanes, one block of lanes per thread (the blocks take the
    positions from a shared counter; fewer blocks for a chunk too small to fill them: a block needs
    ``width`` positions)."""
    def kernel(mode, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results):
        blocks = max(1, min(numba.get_num_threads(), len(y0s) // width))
        lanes(mode, y0s, ps, t_fs, settings, h, t_max, grid, tol_mm, tol_T2, maxiter, y_ends, results, width, blocks,
              np.zeros(blocks, dtype=np.int64))
    return kernel


def _runs_at(m: Model, rs, y0, ps, t_fs, T2, h_s: float, t_max_s: float) -> dict:
    """One run per row with its T2 on the driven joints at step ``h_s`` (s), decoded."""
    taus = m.interface.torque_tables(len(y0), {j: np.broadcast_to(T2, (len(y0),)) for j in m.driven})
    return batch_runner(m, rs, y0, ps, taus, t_fs)(np.arange(len(y0)), h_s, t_max_s)

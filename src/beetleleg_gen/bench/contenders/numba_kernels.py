"""The generated numba kernels as a contender: one call per case, the batch kernel, and numba's threads.

Examples
--------
>>> from beetleleg_gen.bench.cases import bench_cases
>>> from beetleleg_gen.bench.config import BENCH_MODELS
>>> from beetleleg_gen.kernels import get_model
>>> bm = BENCH_MODELS[0]
>>> model = get_model(bm.name)
>>> runs, _ = bench_cases(model, bm, quick=True)
>>> nb = NumbaRuns(model, bm.mode)
>>> one = numba_results(nb, runs, 1e-4, one_at_a_time=True)
>>> bool(np.array_equal(one.xtravel_mm, numba_results(nb, runs, 1e-4, one_at_a_time=False).xtravel_mm))
True
"""

from __future__ import annotations

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.cases import Cases
from beetleleg_gen.bench.config import PRANGE_CHUNK, T_MAX_S
from beetleleg_gen.bench.gate import Results

__all__ = ["NumbaRuns", "numba_results", "set_numba_threads", "numba_threads", "threading_layer",
           "chunksize_context", "chunked", "on_threads"]


class NumbaRuns:
    """The generated ``run`` one call per case, and ``run_batch`` when generated, in one run mode.

    Attributes
    ----------
    batch
        The batch kernel, or None when the module has none.
    lanes
        The lock-step lane kernel (``run_batch_lanes``), or None when the module has none.
    stops : numpy.ndarray
        The kernels' stop settings with the stop located inside the step (what the C and the others do).
    """

    def __init__(self, model, mode: str):
        self.model = model
        self.mode = mode
        self.run = kc.run_kernel(model, mode)
        self.batch = kc.batch_kernel(model, mode)
        self.lanes = kc.lanes_kernel(model, mode)
        self.lane_width = kc.lane_width(model)
        self.stops = kc.located_stops(model)
        self.traj = kc.empty_traj(model)
        self.n_out = kc.n_out(model)
        self.layout = kc.out_layout(model)

    def single(self, cases: Cases, h_s: float):
        """A function doing every case one call at a time (inputs prepared), and its outputs."""
        return kc.single_calls(self.run, self.stops, self.traj, self.n_out, cases, h_s, T_MAX_S)

    def batched(self, cases: Cases, h_s: float):
        """A function doing every case in one batch call (numba prange), and its outputs."""
        return kc.batch_call(self.batch, self.stops, self.n_out, cases, h_s, T_MAX_S)

    def laned(self, cases: Cases, h_s: float, blocks: int):
        """A function doing every case in one lane-kernel call (``blocks`` blocks of ``lane_width`` lanes),
        its outputs and the blocks' vector steps."""
        return kc.lanes_call(self.lanes, self.stops, self.n_out, cases, h_s, T_MAX_S, self.lane_width, blocks)

    def decode(self, outs: np.ndarray) -> Results:
        """Results from the kernels' out rows."""
        return Results.from_outs(outs, self.layout)

    def results(self, cases: Cases, h_s: float) -> tuple[Results, np.ndarray]:
        """Run every case (in one batch call when there is a batch kernel): results and out rows."""
        go, y_ends, outs = self.batched(cases, h_s) if self.batch is not None else self.single(cases, h_s)
        go()
        return self.decode(outs), outs

    def rhs_loop(self):
        """``(loop, name)``: an njit loop of right-hand sides (:func:`beetleleg_gen.bench.kernel_calls.rhs_loop`)."""
        return kc.rhs_loop(self.model, self.mode)


def numba_results(nb: NumbaRuns, cases: Cases, h: float, one_at_a_time: bool) -> Results:
    """The results of every case, one call per case or (when there is one) in a batch call."""
    go, _, outs = nb.single(cases, h) if one_at_a_time or nb.batch is None else nb.batched(cases, h)
    go()
    return nb.decode(outs)


def set_numba_threads(n: int) -> None:
    """Threads the next parallel kernel call uses."""
    import numba

    numba.set_num_threads(int(n))


def numba_threads() -> int:
    """All threads numba may use (``NUMBA_NUM_THREADS``)."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def threading_layer() -> str:
    """numba's threading layer (``default`` before a parallel kernel ran)."""
    import numba

    try:
        return numba.threading_layer()
    except ValueError:          # no parallel kernel has run yet
        return "default"


def chunksize_context(k: int):
    """numba.parallel_chunksize(k) (numba >= 0.57), or None."""
    import numba

    f = getattr(numba, "parallel_chunksize", None)
    return f(k) if f is not None else None


def chunked(go):
    """``go`` run with prange handing out ``PRANGE_CHUNK`` cases at a time (dynamic scheduling)."""
    def f():
        with chunksize_context(PRANGE_CHUNK):
            go()
    return f


def on_threads(n: int, go):
    """``go`` run on ``n`` numba threads (set before each call: timings of several are interleaved)."""
    def f():
        set_numba_threads(n)
        go()
    return f

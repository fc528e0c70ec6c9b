"""The torque tuner on the lanes: ``tune`` (each thread tunes one position after another, every run on the
scalar kernel) against ``tune_lanes`` (lanes in lock-step, each tuning one position at a time), on the
sweep set's positions at the numba kernels' cheapest accurate step, timed interleaved on one thread and
on all; bit for bit the same results.

What a tuned map or the thesis study's tuning spends its time in is this loop (scan the T2 grid, refine
by Brent's method, run the tuned T2 once more), so these rows show what the lanes bring to them; the
sweep rows above show plain batches of runs.

Examples
--------
>>> positions(np.array([1.0, 2.0, 1.0]), np.array([5.0, 5.0, 5.0]))
array([0, 1])
"""

from __future__ import annotations

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.contenders.numba_kernels import on_threads, set_numba_threads
from beetleleg_gen.bench.timing import time_interleaved

__all__ = ["positions", "tuning_bench"]


def positions(x_mm, y_mm) -> np.ndarray:
    """Indices of the first case at each distinct body position (x, y), in their order of appearance."""
    _, first = np.unique(np.stack([x_mm, y_mm], axis=1), axis=0, return_index=True)
    return np.sort(first)


def tuning_bench(model, mode: str, cases, h_ms: float, threads: int, repeats: int, min_time: float) -> dict:
    """``tune`` and ``tune_lanes`` of ``model`` on the distinct positions of ``cases`` (a
    :class:`~beetleleg_gen.bench.cases.Cases`) at step ``h_ms`` (ms) with the default
    :class:`~beetleleg_gen.tune.TuneSettings`: runs/s of each on 1 thread and on ``threads``, the ratios,
    and whether every result (TUNE_FIELDS, final states) is the same bit for bit.

    Returns an empty dict when the model has no lane tuner.
    """
    from beetleleg_gen.settings import DEFAULT_T_MAX_MS
    from beetleleg_gen.tune import TuneSettings

    idx = positions(cases.x_mm, cases.y_mm)
    calls = kc.tune_calls(model, mode, cases.y0s[idx], cases.ps[idx], cases.t_fs[idx], h_ms / 1000.0,
                          DEFAULT_T_MAX_MS / 1000.0, TuneSettings())
    if calls is None:
        return {}
    scalar, lanes, count_runs = calls
    counts = sorted({1, threads})
    fns, got = {}, {}
    for t in counts:
        for key, make in ((f"tune_{t}thread", scalar), (f"tune_lanes_{t}thread", lanes)):
            go, res, ye = make()
            fns[key], got[key] = on_threads(t, go), (res, ye)
    timings = time_interleaved(fns, repeats, min_time)
    set_numba_threads(threads)
    ref_res, ref_ye = got["tune_1thread"]
    same = all(np.array_equal(r, ref_res, equal_nan=True) and np.array_equal(y, ref_ye, equal_nan=True)
               for r, y in got.values())
    runs = count_runs(ref_res)
    out = {"positions": len(idx), "runs": runs, "h_ms": h_ms, "bit_identical": bool(same), "threads": counts,
           "timings": {k: v.to_dict() for k, v in timings.items()},
           "runs_per_s": {k: runs / v.median for k, v in timings.items()}}
    for t in counts:
        out[f"lanes_vs_tune_{t}thread"] = timings[f"tune_{t}thread"].median / timings[f"tune_lanes_{t}thread"].median
    return out

"""The lock-step lane kernel (run_batch_lanes of the checked-in modules, CodegenConfig's default
trig="poly", lane_width=8) gives run()'s results bit for bit on every case -- whatever the lane width, the
blocks and the thread count, in every event mode, at t_max and for a run that diverges -- and its step and
check loops are vectorised. Slow: hundreds of runs per model and mode.
"""

from __future__ import annotations

import math
import re

import numba
import numpy as np
import pytest

from beetleleg_gen.bench.cases import make_cases
from beetleleg_gen.bench.config import BENCH_MODELS
from beetleleg_gen.bench.kernel_calls import lane_step_loop, torque_tables
from beetleleg_gen.kernels import get_model
from beetleleg_gen.solvers.layout import EVENT_MODES

pytestmark = pytest.mark.slow

WIDTH = 8


@pytest.fixture(scope="module")
def modules():
    mods = {bm.name: get_model(bm.name).module for bm in BENCH_MODELS}
    assert all(m.LANE_WIDTH == WIDTH for m in mods.values())
    return mods


def _cases(bm, torques=(700.0, 1400.0, 2600.0)):
    model = get_model(bm.name)
    return model, make_cases(model, bm, np.linspace(2.0, 10.0, 9), np.linspace(4.0, 14.0, 6), torques)


def _tables(mod, taus):
    """Constant torques (cases x joints) as the kernels' one-row torque tables."""
    from types import SimpleNamespace

    return torque_tables(SimpleNamespace(module=mod), taus)


def _both(mod, bm, cases, settings, h, t_max, width=WIDTH, blocks=2):
    mode = getattr(mod, "MODE_" + bm.mode.upper())
    n = len(cases)
    taus = _tables(mod, cases.taus)
    y1, o1 = np.full((n, mod.N_STATE), np.nan), np.zeros((n, mod.N_OUT))
    traj, ye, oo = np.empty((0, mod.N_TRAJ)), np.empty(mod.N_STATE), np.empty(mod.N_OUT)
    for i in range(n):        # run() itself, one case at a time
        mod.run(mode, cases.y0s[i], cases.ps[i], taus[i], cases.t_fs[i], settings, h, t_max, traj, ye, oo)
        y1[i], o1[i] = ye, oo
    y2, o2 = np.full((n, mod.N_STATE), np.nan), np.zeros((n, mod.N_OUT))
    vsteps = np.zeros(max(blocks, 1), dtype=np.int64)
    mod.run_batch_lanes(mode, cases.y0s, cases.ps, taus, cases.t_fs, settings, h, t_max, y2, o2,
                        width, blocks, vsteps)
    return (y1, o1), (y2, o2), vsteps


def _equal(a, b):
    return np.array_equal(a[0], b[0], equal_nan=True) and np.array_equal(a[1], b[1], equal_nan=True)


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
@pytest.mark.parametrize("width,blocks,threads", [(8, 1, 1), (8, 4, 2), (3, 5, 2), (1, 2, 1), (20, 7, 2)])
def test_lanes_equal_run_bit_for_bit(modules, bm, width, blocks, threads):
    mod = modules[bm.name]
    model, cases = _cases(bm)
    settings = model.interface.settings_array("located")
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        single, lanes, vsteps = _both(mod, bm, cases, settings, 0.2e-3, 2.0, width, blocks)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert _equal(single, lanes)
    steps = single[1][:, mod.OUT_STEPS].sum()
    assert steps > 10000 and vsteps.sum() * min(width, WIDTH) >= steps


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_lane_blocks_take_the_cases_from_one_shared_counter(modules, bm):
    """The blocks are not dealt their cases in advance: on one thread the first block runs them all (it
    takes each next case as a lane frees) and the blocks after it find none left -- the results are
    run()'s all the same."""
    mod = modules[bm.name]
    model, cases = _cases(bm)
    settings = model.interface.settings_array("located")
    numba.set_num_threads(1)
    try:
        single, lanes, vsteps = _both(mod, bm, cases, settings, 0.2e-3, 2.0, WIDTH, 3)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert _equal(single, lanes)
    assert vsteps[0] > 0 and vsteps[1:].tolist() == [0, 0]


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
@pytest.mark.parametrize("event_mode", EVENT_MODES)
def test_every_event_mode_and_t_max_equal_run(modules, bm, event_mode):
    mod = modules[bm.name]
    model, cases = _cases(bm)
    settings = model.interface.settings_array(event_mode)
    for t_max in (2.0, 0.0123, 0.0):          # stops, some runs cut at t_max, all at the start
        single, lanes, _ = _both(mod, bm, cases, settings, 0.1e-3, t_max)
        assert _equal(single, lanes), (event_mode, t_max)
        if t_max == 0.0123:
            assert (single[1][:, mod.OUT_REASON] == mod.REASON_MAX_TIME).sum() > 5


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_a_diverging_run_ends_non_finite_as_in_run(modules, bm):
    mod = modules[bm.name]
    model, cases = _cases(bm, torques=(1400.0, 1e200))
    cases.t_fs[:] = math.inf                   # joint 3 never slips: the state itself diverges
    single, lanes, _ = _both(mod, bm, cases, model.interface.settings_array("located"), 0.1e-3, 2.0)
    assert _equal(single, lanes)
    assert (single[1][:, mod.OUT_REASON] == mod.REASON_NON_FINITE).sum() > 5


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_the_step_and_check_loops_are_vectorised(modules, bm):
    mod = modules[bm.name]
    B = np.zeros(mod.LANE_ROWS * mod.LANE_WIDTH)
    limits = (0.0,) * len([f for f in mod.SETTINGS_FIELDS if f != "event_mode"])
    step, step_args = lane_step_loop(get_model(bm.name), bm.mode)       # fused (two-link) or a stage's loop
    for fn, args in ((step, step_args), (mod._lanes_check, (B, limits, 10, WIDTH))):
        name = fn.py_func.__name__
        fresh = numba.njit(error_model="numpy")(fn.py_func)     # not from numba's cache
        fresh(*args)
        ir = fresh.inspect_llvm(fresh.signatures[0])
        widths = {int(w) for w in re.findall(r"<(\d+) x double>", ir)}
        assert widths and max(widths) >= 4, (name, widths)


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_run_batch_takes_the_lanes_for_enough_cases_with_the_scalar_results(monkeypatch, bm):
    from beetleleg_gen import batch

    used = []
    real = batch._lanes_kernel
    monkeypatch.setattr(batch, "_lanes_kernel", lambda lanes, width: used.append(width) or real(lanes, width))
    x, y = (a.ravel() for a in np.meshgrid(np.linspace(3.0, 10.0, 9), np.linspace(6.0, 14.0, 8)))
    assert len(x) >= batch.LANES_MIN_CASES
    lanes = batch.run_batch(bm.name, x, y, 1400.0, step_ms=0.1)
    assert used == [WIDTH]
    scalar = [batch.run_batch(bm.name, x[i:i + 8], y[i:i + 8], 1400.0, step_ms=0.1) for i in range(0, len(x), 8)]
    assert used == [WIDTH]                                   # batches below LANES_MIN_CASES: run_batch
    for f in ("reason", "steps", "time_ms", "xtravel_mm", "ytravel_mm", "y_end"):
        assert np.array_equal(getattr(lanes, f), np.concatenate([getattr(s, f) for s in scalar]), equal_nan=True), f

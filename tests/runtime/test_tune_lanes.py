"""The lane tuner (tune_lanes of the checked-in modules) gives tune's results bit for bit -- every TUNE_FIELDS
value and the final state at T2, for every status the tuner can end in, whatever the lane width, the
blocks and the thread count -- and :func:`beetleleg_gen.tune.tune` takes it for enough positions. Slow:
thousands of runs per model.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from beetleleg_gen.bench.config import BENCH_MODELS
from beetleleg_gen.kernels import get_model
from beetleleg_gen.solvers.layout import TUNE_STATUS, TUNE_STATUS_CODE, TUNE_T2_STOPS_AT_START
from beetleleg_gen.tune import TuneSettings

pytestmark = pytest.mark.slow

#: the T2 grids (dyne*cm) and Brent budgets: the thesis-like default; a narrow grid (positions with no
#: bracket); a coarse grid refined with 2 iterations at most (maxiter); a grid reaching torques at which
#: the locked foot slips at once (a scan run that stops at t = 0)
SETTINGS = (TuneSettings(), TuneSettings(T2_lo=1300.0, T2_hi=1500.0, T2_step=100.0),
            TuneSettings(T2_lo=200.0, T2_hi=4000.0, T2_step=900.0, maxiter=2),
            TuneSettings(T2_lo=1000.0, T2_hi=40000.0, T2_step=3000.0))


def _positions(model):
    """Rest states of a grid of body positions (mm) the model can start from."""
    p = model.params()
    y0s = []
    for x in np.linspace(-2.0, 12.0, 8):
        for y in np.linspace(4.0, 13.0, 7):
            try:
                y0s.append(model.initial_state(x, y, p))
            except Exception:       # out of reach or outside the joint limits: no rest state
                continue
    y0s = np.array(y0s)
    return y0s, np.tile(p, (len(y0s), 1))


def _both(model, bm, s: TuneSettings, width: int, blocks: int, h_s: float = 2e-4):
    mod = model.module
    y0s, ps = _positions(model)
    n = len(y0s)
    t_fs = np.full(n, model.friction_default if bm.mode == "locked" else np.inf)
    args = (model.interface.mode_code(bm.mode), y0s, ps, t_fs, mod.DEFAULT_SETTINGS.copy(), h_s, 2.0, s.grid(),
            float(s.tol_mm), float(s.tol_T2), int(s.maxiter))
    r1, y1 = np.zeros((n, mod.N_TUNE)), np.zeros((n, mod.N_STATE))
    mod.tune(*args, y1, r1)
    r2, y2 = np.zeros((n, mod.N_TUNE)), np.zeros((n, mod.N_STATE))
    vsteps = np.zeros(blocks, dtype=np.int64)
    mod.tune_lanes(*args, y2, r2, width, blocks, vsteps)
    return (r1, y1), (r2, y2), vsteps


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
@pytest.mark.parametrize("width,blocks,threads", [(8, 1, 1), (8, 4, 2), (3, 5, 2), (1, 2, 1)])
def test_tune_lanes_equal_tune_bit_for_bit_for_every_status(bm, width, blocks, threads):
    model = get_model(bm.name)
    statuses, stopped_at_start = set(), False
    old = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        for s in SETTINGS:
            (r1, y1), (r2, y2), vsteps = _both(model, bm, s, width, blocks)
            assert np.array_equal(r1, r2, equal_nan=True)
            assert np.array_equal(y1, y2, equal_nan=True)
            assert vsteps.sum() > 0
            statuses |= {TUNE_STATUS[int(c)] for c in r1[:, TUNE_STATUS_CODE]}
            stopped_at_start |= bool(np.isfinite(r1[:, TUNE_T2_STOPS_AT_START]).any())
    finally:
        numba.set_num_threads(old)
    # the comparison covers a tuned T2, no bracket and a refinement cut short
    assert {"ok", "no_bracket", "maxiter"} <= statuses, statuses
    if bm.mode == "locked":                 # and a scan run that slipped at once
        assert stopped_at_start


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_tune_takes_the_lanes_for_enough_positions_with_the_scalar_results(monkeypatch, bm):
    from beetleleg_gen import batch, tune as tune_module

    used = []
    real = tune_module._lanes_tuner
    monkeypatch.setattr(tune_module, "_lanes_tuner", lambda lanes, width: used.append(width) or real(lanes, width))
    x, y = (a.ravel() for a in np.meshgrid(np.linspace(3.0, 10.0, 9), np.linspace(6.0, 14.0, 8)))
    assert len(x) >= batch.LANES_MIN_CASES
    how = dict(step_ms=0.2)
    lanes = tune_module.tune(bm.name, x, y, **how)
    assert used == [get_model(bm.name).module.LANE_WIDTH]
    scalar = [tune_module.tune(bm.name, x[i:i + 8], y[i:i + 8], **how) for i in range(0, len(x), 8)]
    assert len(used) == 1                                    # fewer positions than LANES_MIN_CASES: tune
    assert lanes.status == sum((s.status for s in scalar), ())
    for f, v in lanes.fields.items():
        got = np.concatenate([np.asarray(s.fields[f]) for s in scalar])
        v = np.asarray(v)
        assert np.array_equal(v, got, equal_nan=v.dtype.kind == "f"), f

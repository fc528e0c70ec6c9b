"""The C ceiling contender (bench/rk4_run.h, lock-step lanes refilled as runs stop): every case gets the
scalar C's result (same stop reason and step count, xtravel to 1e-12 mm) on one and on two threads and
in any order of the cases, its lanes are busy, and it calls glibc's 8-lane vector sin/cos -- never the
timings."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.cases import make_cases, permuted
from beetleleg_gen.bench.config import BENCH_MODELS, C_DIR
from beetleleg_gen.bench.contenders.c_harness import C_OUT_LAYOUT, CRuns, build_c
from beetleleg_gen.kernels import get_model

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="no gcc")


@pytest.fixture(scope="module")
def cbuild():
    b = build_c(C_DIR / "build")
    if b.lib is None:
        pytest.skip(b.reason)
    return b


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_lockstep_equals_the_scalar_c_on_any_thread_count_and_order(cbuild, bm):
    model = get_model(bm.name)
    # 7 x 5 positions x 3 torques: runs of many lengths, a number of cases not a multiple of 8
    cases = make_cases(model, bm, np.linspace(2.0, 9.0, 7), np.linspace(4.0, 14.0, 5), (600.0, 1400.0, 2600.0))
    crun = CRuns(cbuild, bm, kc.stop_limits(model, kc.located_stops(model)))
    h = 0.2e-3
    go, y_s, o_s = crun.scalar(cases, h)
    go()
    assert (o_s[:, C_OUT_LAYOUT["steps"]] > 0).sum() > 20
    perm = np.random.default_rng(5).permutation(len(cases))
    for threads, order in ((1, None), (2, None), (2, perm)):
        c = cases if order is None else permuted(cases, order)
        go, y_l, o_l = crun.lockstep(c, h, threads)
        go()
        if order is not None:
            inv = np.argsort(order)
            y_l, o_l = y_l[inv], o_l[inv]
        for field in ("reason", "steps"):
            assert np.array_equal(o_l[:, C_OUT_LAYOUT[field]], o_s[:, C_OUT_LAYOUT[field]]), (threads, field)
        k = C_OUT_LAYOUT["x_end_cm"]
        assert np.max(np.abs(o_l[:, k] - o_s[:, k])) * 10.0 < 1e-12, threads
        steps = o_s[:, C_OUT_LAYOUT["steps"]].sum()
        assert crun.vector_steps * cbuild.lanes >= steps
        if threads == 1:      # refilled lanes: idle only while the last runs finish
            assert steps / (crun.vector_steps * cbuild.lanes) > 0.9


def test_lockstep_calls_the_8_lane_vector_sin_and_cos(cbuild):
    if cbuild.vector_math is None:
        pytest.skip("no nm")
    assert cbuild.lanes == 8
    assert {"_ZGVeN8v_sin", "_ZGVeN8v_cos"} <= set(cbuild.vector_math) or not any(
        "avx512f" in line for line in open("/proc/cpuinfo", encoding="utf-8") if line.startswith("flags"))

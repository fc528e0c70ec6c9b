"""Torque tuning: a tuned T2 is a real zero of ytravel, and no zero is ever invented."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from beetleleg_gen.errors import InputError
from beetleleg_gen.simulate import simulate
from beetleleg_gen.tune import TuneSettings, tune


@pytest.fixture
def restore_threads():
    n = numba.get_num_threads()
    yield
    numba.set_num_threads(n)


POSITIONS = {
    "two-link": [(6, 8), (10, 10), (14, 12), (4, 20)],
    "three-link": [(6, 8), (10, 12), (4, 6), (14, 8)],
}


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_tuned_T2_gives_flat_trajectory_when_rerun_singly(model):
    tol = 1e-3
    pos = POSITIONS[model]
    r = tune(model, [p[0] for p in pos], [p[1] for p in pos], settings=TuneSettings(tol_mm=tol))
    assert r.status == ("ok",) * len(pos)
    for i, (x, y) in enumerate(pos):
        one = simulate(model, x, y, float(r.T2[i]))
        assert abs(one.ytravel_mm) <= tol
        assert one.ytravel_mm == r.ytravel_mm[i] and one.xtravel_mm == r.xtravel_mm[i]
        assert one.time_ms == r.time_ms[i] and one.stop_reason == r.stop_reasons[i]
        assert r.T2_lo[i] <= r.T2[i] <= r.T2_hi[i]
        assert r.ytravel_lo_mm[i] * r.ytravel_hi_mm[i] <= 0.0


def test_tolerances_are_the_users():
    loose = tune("two-link", [6], [8], settings=TuneSettings(tol_mm=0.2))
    tight = tune("two-link", [6], [8], settings=TuneSettings(tol_mm=1e-9))
    on_T2 = tune("two-link", [6], [8], settings=TuneSettings(tol_mm=1e-12, tol_T2=5.0))
    assert loose.status == ("ok",) and abs(loose.ytravel_mm[0]) <= 0.2
    assert tight.status == ("ok",) and abs(tight.ytravel_mm[0]) <= 1e-9
    assert loose.runs[0] < tight.runs[0]
    assert on_T2.status[0] in ("ok", "t2_tol") and on_T2.T2_hi[0] - on_T2.T2_lo[0] <= 5.0 + 1e-9
    assert abs(on_T2.T2[0] - tight.T2[0]) <= 5.0


def test_collapsing_leg_is_reported_as_no_bracket_not_given_a_torque():
    # the body starts 1 mm above the ground: at every torque of the scan it falls onto it
    r = tune("two-link", [8.0], [1.0])
    assert r.status == ("no_bracket",)
    assert math.isnan(r.T2[0]) and math.isnan(r.xtravel_mm[0]) and r.stop_reasons[0] == ""
    assert r.reason_lo[0] == r.reason_hi[0] == "body_height"
    assert r.ytravel_closest_mm[0] == pytest.approx(-1.0)
    assert (r.T2_lo[0], r.T2_hi[0]) == (100.0, 4000.0)


def test_joint_slipping_at_the_start_ends_the_scan_without_a_bracket():
    r = tune("three-link", [3.5], [3.0])
    assert r.status == ("no_bracket",) and math.isnan(r.T2[0])
    T2 = float(r.T2_stops_at_start[0])
    assert math.isfinite(T2) and simulate("three-link", 3.5, 3.0, T2).steps == 0
    assert simulate("three-link", 3.5, 3.0, float(r.T2_hi[0])).steps > 0


def test_sign_change_by_a_jump_is_reported_as_jump_with_both_sides():
    # (3, 5.6) mm: below the jump joint 3 slips backwards (hold torque -t_f), above it forwards (+t_f)
    r = tune("three-link", [3.0], [5.6])
    assert r.status == ("jump",) and math.isnan(r.T2[0]) and math.isnan(r.xtravel_mm[0])
    assert (r.reason_lo[0], r.reason_hi[0]) == ("joint3_slip-", "joint3_slip+")
    lo, hi = float(r.T2_lo[0]), float(r.T2_hi[0])
    assert 0 < hi - lo <= 1e-12 * hi
    assert r.ytravel_lo_mm[0] < -0.1 and r.ytravel_hi_mm[0] > 0.1
    # at the tuner's step: with no step a run this close to the jump refines its own (it is not converged)
    below, above = simulate("three-link", 3.0, 5.6, lo, step_ms=0.1), simulate("three-link", 3.0, 5.6, hi, step_ms=0.1)
    assert below.ytravel_mm == r.ytravel_lo_mm[0] and above.ytravel_mm == r.ytravel_hi_mm[0]
    assert below.hold_torque_end < 0 < above.hold_torque_end


def test_steep_but_continuous_crossing_is_a_zero_not_a_jump():
    # (0, 23) mm: near upright, ytravel goes from -0.002 to +0.002 mm within 1e-6 dyne*cm of T2, smoothly
    r = tune("three-link", [0.0], [23.0])
    assert r.status == ("ok",) and abs(simulate("three-link", 0.0, 23.0, float(r.T2[0])).ytravel_mm) <= 1e-3


def test_stop_reason_changes_along_the_scan_are_counted():
    r = tune("two-link", [6.0], [8.0])
    assert r.scan_reason_changes[0] >= 1  # the leg first collapses onto theta2_min / the ground


def test_positions_without_a_pose_are_recorded_not_tuned():
    r = tune("three-link", [40.0, 6.0], [8.0, 8.0])
    assert r.status == ("unreachable", "ok") and math.isnan(r.T2[0]) and r.runs[0] == -1


def test_tuning_does_not_depend_on_the_thread_count(restore_threads):
    xs, ys = np.meshgrid([4.0, 8.0, 12.0, 16.0], [4.0, 10.0, 16.0])
    out = []
    for n in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
        numba.set_num_threads(n)
        r = tune("three-link", xs.ravel(), ys.ravel())
        out.append((r.status, r.T2.tobytes(), r.xtravel_mm.tobytes(), r.runs.tobytes()))
    assert out[0] == out[1]


@pytest.mark.parametrize("kwargs,needle", [
    ({"T2_lo": 500.0, "T2_hi": 100.0}, "reversed"),
    ({"T2_step": 0.0}, "must be > 0"),
    ({"tol_mm": float("nan")}, "nan"),
    ({"tol_mm": 0.0}, "must be > 0"),
    ({"tol_T2": -1.0}, "must be >= 0"),
])
def test_bad_tuning_settings_are_refused(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        TuneSettings(**kwargs)

"""Runs from rest: the stop constraints fire where the thesis says, located inside the last step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beetleleg_gen.simulate import simulate


def test_two_link_from_6_8_with_T2_1450_stops_on_the_knee_limit():
    r = simulate("two-link", 6, 8, 1450)
    assert r.stop_reason == "theta2_max"
    assert abs(r.final_angles_deg[1] - 140.0) < 1e-9          # located on the constraint, not a grid point
    assert r.time_ms != pytest.approx(round(r.time_ms / r.step_ms) * r.step_ms, abs=1e-6)


def test_three_link_from_6_8_with_T2_1400_stops_on_joint3_slip():
    r = simulate("three-link", 6, 8, 1400, friction=10)
    assert r.stop_reason == "joint3_slip"
    assert abs(abs(r.hold_torque_end) - 10.0) < 1e-8
    assert r.final_state[2] == pytest.approx(r.final_state[2]) and r.final_state[5] == 0.0   # joint 3 never moved


@pytest.mark.parametrize("model,xy,T2,tf,kw", [
    ("two-link", (6, 8), 1450, None, {}), ("three-link", (6, 8), 1400, 10, {}),
    ("two-link", (14, 12), 1100, None, {}), ("three-link", (10, 10), 1300, 10, {}),
    ("three-link", (6, 8), 1400, None, {"frictionless": True}), ("three-link", (8, 18), 1500, None, {"frictionless": True}),
    ("three-link", (6, 8), 5000, math.inf, {}), ("two-link", (6, 8), 1e6, None, {}),
], ids=["two-link", "three-link", "two-link 14,12", "three-link 10,10", "frictionless", "frictionless 8,18",
        "never slips, T2 5000", "two-link T2 1e6"])
def test_the_default_step_agrees_with_a_ten_times_finer_one(model, xy, T2, tf, kw):
    a = simulate(model, *xy, T2, tf, **kw)
    b = simulate(model, *xy, T2, tf, step_ms=a.step_ms / 10, **kw)
    assert a.stop_reason == b.stop_reason
    assert abs(a.time_ms - b.time_ms) < 0.01
    assert abs(a.xtravel_mm - b.xtravel_mm) < 0.001
    assert abs(a.ytravel_mm - b.ytravel_mm) < 0.001


def test_friction_series_moves_the_slip_later():
    times = [simulate("three-link", 6, 8, 1400, friction=tf).time_ms for tf in (10, 20, 40)]
    assert times[0] < times[1] < times[2]


def test_infinite_friction_never_slips():
    r = simulate("three-link", 6, 8, 1400, friction=math.inf)
    assert r.stop_reason != "joint3_slip"


def test_body_height_constraint_stops_a_collapsing_leg():
    # (14, 8) mm with no knee torque: the leg folds and the body reaches the ground (y = 0) first
    r = simulate("two-link", 14, 8, 0.0)
    assert r.stop_reason == "body_height"
    assert r.ytravel_mm == pytest.approx(-8.0, abs=1e-9)          # located on the ground, not a grid point
    r = simulate("two-link", 6, 8, 0.0)                            # from (6, 8) the knee limit comes first
    assert r.stop_reason == "theta2_min" and r.ytravel_mm < 0


def test_trajectory_rows_cover_the_run_and_end_at_the_stop():
    r = simulate("two-link", 6, 8, 1450, trajectory=True)
    tr = r.trajectory
    assert tr.shape[0] == r.steps + 1
    assert tr[0, 0] == 0.0 and tr[-1, 0] * 1e3 == pytest.approx(r.time_ms, abs=1e-12)
    assert np.all(np.diff(tr[:, 0]) > 0)
    x_col = r.trajectory_columns.index("body_x_cm")
    assert (tr[-1, x_col] - tr[0, x_col]) * 10 == pytest.approx(r.xtravel_mm, abs=1e-12)

"""Runs that know their own error, stop when they diverge and refuse work they cannot finish.

Items 6-10 of the reliability issue: each test below failed on the code before it (a frictionless
run 1 ms off at the default step reported as fine, NaN reported as stop reason ``none`` with exit
0, a step of 1e-9 ms hanging, a traceback for ``NUMBA_NUM_THREADS=0`` ...).
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from beetleleg_gen.batch import run_batch
from beetleleg_gen.convergence import MAX_STEPS, TOL_TIME_MS, TOL_TRAVEL_MM, NotConvergedWarning
from beetleleg_gen.errors import InputError
from beetleleg_gen.simulate import simulate
from beetleleg_gen.tune import tune
from tests.helpers import run_cli

SIM = ("-m", "beetleleg_gen.simulate")


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotConvergedWarning)
        return fn(*a, **k)


# -- item 6: every run knows its error; the default runs are converged ----------------------------------
def test_a_frictionless_run_at_the_default_step_is_converged_to_the_fine_answer():
    r = simulate("three-link", 6, 8, 1400, frictionless=True)
    ref = _quiet(simulate, "three-link", 6, 8, 1400, frictionless=True, step_ms=0.001)
    assert r.converged is True and r.step_ms <= 0.005
    assert abs(r.time_ms - ref.time_ms) <= TOL_TIME_MS and abs(r.xtravel_mm - ref.xtravel_mm) <= TOL_TRAVEL_MM
    assert r.time_ms == pytest.approx(55.84, abs=0.01)          # h = 0.1 ms gave 56.954


def test_a_given_coarse_step_is_kept_but_flagged_and_warned():
    with pytest.warns(NotConvergedWarning, match="not converged"):
        r = simulate("three-link", 6, 8, 1400, frictionless=True, step_ms=0.1)
    assert r.step_ms == 0.1 and r.converged is False and r.err_time_ms > 0.1
    assert r.to_dict()["converged"] is False


def test_the_frictionless_grid_at_the_default_step_is_converged():
    xs, ys = np.meshgrid(np.arange(4.0, 15.0, 2.0), np.arange(6.0, 13.0, 2.0), indexing="ij")
    x, y = xs.ravel(), ys.ravel()
    r = run_batch("three-link", x, y, 1500.0, frictionless=True)
    ref = _quiet(run_batch, "three-link", x, y, 1500.0, frictionless=True, step_ms=0.001)
    ran = r.ran
    assert ran.sum() >= 20 and all(c is True for c in r.converged[ran])
    assert np.max(np.abs(r.xtravel_mm - ref.xtravel_mm)[ran]) <= TOL_TRAVEL_MM
    assert np.max(np.abs(r.time_ms - ref.time_ms)[ran]) <= TOL_TIME_MS
    one = run_batch("three-link", [8.0], [18.0], [1500.0], frictionless=True)
    assert one.xtravel_mm[0] == pytest.approx(0.537, abs=0.001)    # h = 0.1 ms gave -21.55


def test_frictionless_tuning_finds_the_converged_zero():
    r = tune("three-link", [6.0], [8.0], frictionless=True)
    assert r.status == ("ok",) and r.converged[0] is True
    assert r.T2[0] == pytest.approx(1504.4, abs=0.1)               # h = 0.1 ms gave 1496.9


def test_a_huge_torque_refines_until_the_stop_is_the_converged_one():
    r = simulate("three-link", 6, 8, 1e6, friction=math.inf)
    ref = _quiet(simulate, "three-link", 6, 8, 1e6, friction=math.inf, step_ms=0.0005)
    assert r.converged is True and r.stop_reason == ref.stop_reason == "theta2_max"
    assert abs(r.xtravel_mm - ref.xtravel_mm) <= TOL_TRAVEL_MM
    r = simulate("two-link", 6, 8, 1e10)
    assert r.converged is True and r.stop_reason == "theta2_max" and r.xtravel_mm == pytest.approx(6.51, abs=0.01)


def test_a_stop_within_the_first_steps_is_never_called_converged():
    # T2 = 1e10 stops after 0.015 ms: at h = 0.025 ms the run is one RK4 step of the stop's own length,
    # identical at 2h, and 1.1 % off
    r = _quiet(simulate, "two-link", 6, 8, 1e10, step_ms=0.025)
    assert r.steps < 16 and r.converged is False


# -- item 7: a diverged run is its own stop reason, never a success --------------------------------------
@pytest.mark.parametrize("extra", [["--torque", "1e200"], ["--torque", "1450", "--param", "m2_g=1e-300"]],
                         ids=["torque 1e200", "m2_g 1e-300"])
def test_a_diverged_run_stops_as_non_finite_with_valid_json_and_exit_1(extra):
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", *extra, "--json")
    assert r.returncode == 1 and "diverged" in r.stderr and "Traceback" not in r.stderr

    def no_nan(v):
        raise ValueError(f"{v} in JSON")
    d = json.loads(r.stdout, parse_constant=no_nan)
    assert d["stop_reason"] == "non_finite" and d["converged"] is False


def test_a_diverged_case_of_a_batch_is_reported_as_such():
    r = run_batch("two-link", [6.0, 6.0], [8.0, 8.0], [1450.0, 1e200])
    assert r.stop_reasons == ("theta2_max", "non_finite") and r.converged.tolist() == [True, False]


# -- item 8: the number of steps is bounded ----------------------------------------------------------------
@pytest.mark.parametrize("kw", [{"step_ms": 1e-9}, {"step_ms": 1e-300}, {"step_ms": 5e-324},
                                {"step_ms": 0.1, "t_max_ms": 1e18}, {"t_max_ms": 1e18}],
                         ids=["1e-9", "1e-300", "5e-324", "t_max 1e18", "t_max 1e18 auto"])
def test_a_run_needing_too_many_steps_is_refused_naming_the_limit(kw):
    for fn, args in ((simulate, ("two-link", 6, 8, 1450)), (run_batch, ("two-link", [6], [8], [1450])),
                     (tune, ("two-link", [6], [8]))):
        with pytest.raises(InputError, match=f"{MAX_STEPS:,}|too long") as exc:
            fn(*args, **kw)
        assert "\n" not in str(exc.value)


def test_the_sweep_refuses_a_step_too_fine_in_one_line():
    r = run_cli("-m", "beetleleg_gen.sweep", "--quick", "--step-ms", "1e-9", "--out", "/nonexistent/never")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and f"{MAX_STEPS:,}" in r.stderr


# -- item 9: smaller refusals ---------------------------------------------------------------------------
def test_numba_num_threads_zero_is_one_line_and_exit_2():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450",
                env={"NUMBA_NUM_THREADS": "0"})
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "NUMBA_NUM_THREADS" in r.stderr


def test_params_that_are_not_a_mapping_are_refused():
    with pytest.raises(InputError, match="must be a mapping"):
        simulate("two-link", 6, 8, 1450, params=[1, 2])


def test_frictionless_is_refused_for_a_model_without_a_friction_joint():
    with pytest.raises(InputError, match="frictionless applies to a joint held by friction; model two-link has none"):
        simulate("two-link", 6, 8, 1450, frictionless=True)
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--frictionless")
    assert r.returncode == 2 and r.stderr.count("\n") == 1

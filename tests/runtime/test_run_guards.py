"""Guards at run time: a run that diverges, meets a singular mass matrix or runs at too coarse a step says so.

* ``non_finite``: the state stopped being a number; the CLI says so on stderr (one line) and exits 1.
* ``singular_mass``: the mass matrix solved at a finite state of a step is not positive definite (an
  elimination pivot not above ``MASS_PIVOT_RTOL`` times its diagonal entry); the run ends at the last
  regular state, the CLI says so (one line) and exits 1. A two-link leg with next to no mass at the knee
  (``m1_g = 1e-15``) is singular when stretched (theta2 = 180 deg): its mass matrix's determinant is
  m1 m2 l1^2 l2^2 + m2^2 l1^2 l2^2 sin^2(theta2). (A run that only passes *near* such a pose meets
  accelerations of 1/sin^2(theta2), finite but huge: it diverges as ``non_finite``, or its step-doubling
  estimate says it is not converged.)
* a coarse step given by the user: kept, marked ``converged: false`` and warned about in one line.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from beetleleg_gen.batch import run_batch
from beetleleg_gen.convergence import NotConvergedWarning
from beetleleg_gen.kernels import get_model
from tests.helpers import run_cli

SIM = ("-m", "beetleleg_gen.simulate")
PROG = "python -m beetleleg_gen.simulate"
#: the two-link leg stretched straight up (theta1 = 90, theta2 = 180 deg) with next to no knee mass
STRETCHED = ("--model", "two-link", "--x-mm", "0", "--y-mm", "22.3", "--limit", "theta2=-inf:inf",
             "--param", "m1_g=1e-15")


def _no_nan(v):
    raise AssertionError(f"{v} in JSON output")


def _stderr_lines(r) -> list[str]:
    return [ln for ln in r.stderr.splitlines() if ln]


def test_a_coarse_given_step_warns_in_one_line_and_still_reports():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--step-ms", "2",
                "--json")
    lines = _stderr_lines(r)
    assert r.returncode == 0 and len(lines) == 1, r.stderr
    assert lines[0].startswith(f"{PROG}: warning: ") and "not converged" in lines[0] and "finest step 2 ms" in lines[0]
    d = json.loads(r.stdout, parse_constant=_no_nan)
    assert d["converged"] is False and d["step_ms"] == 2.0 and d["err_time_ms"] > 0.01


def test_a_fine_given_step_is_silent():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--step-ms", "0.05")
    assert r.returncode == 0 and r.stderr == ""


def test_a_diverged_run_is_one_line_on_stderr_and_exit_1():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1e200", "--json")
    lines = _stderr_lines(r)
    assert r.returncode == 1 and len(lines) == 1 and "diverged" in lines[0], r.stderr
    assert json.loads(r.stdout, parse_constant=_no_nan)["stop_reason"] == "non_finite"


def test_a_singular_mass_matrix_at_the_start_stops_the_run_with_its_own_reason():
    r = run_cli(*SIM, *STRETCHED, "--torque", "1450", "--json")
    lines = _stderr_lines(r)
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert lines[0].startswith(f"{PROG}: the run stopped at 0 ms: its mass matrix is singular"), lines[0]
    d = json.loads(r.stdout, parse_constant=_no_nan)
    assert d["stop_reason"] == "singular_mass" and d["converged"] is False and d["steps"] == 0
    assert d["final_angles_deg"] == pytest.approx([90.0, 180.0], abs=1e-5)


def _kernel_run(m, y0, p, settings, tau, t_max_s=0.2, h_s=1e-4):
    """One run kernel call with constant joint torques ``tau`` (a one-knot torque table)."""
    ifc = m.interface
    tau = ifc.torque_table(dict(enumerate(tau)))
    out, y_end = ifc.out_buffer(), np.empty(2 * m.n)
    m.kernel("run")(ifc.mode_code("free"), y0, p, tau, math.inf, settings, h_s, t_max_s,
                    ifc.trajectory_buffer(0), y_end, out)
    return ifc.decode_runs(out), y_end


def test_the_guard_is_not_a_limit_a_regular_leg_runs_through_the_stretched_pose():
    m = get_model("two-link")
    s = m.stop_settings(limits_deg={"theta1": (-math.inf, math.inf), "theta2": (-math.inf, math.inf)})
    y0 = np.array([math.radians(90.0), math.radians(170.0), 0.0, 0.0])
    d, y_end = _kernel_run(m, y0, m.params(), s, m.torques(1450.0))
    assert not d["failed"][0] and d["steps"][0] > 0 and y_end[1] > math.pi      # theta2 went past 180 deg
    d, _ = _kernel_run(m, np.array([math.radians(90.0), math.pi, 0.0, 0.0]), m.params(), s, m.torques(1450.0))
    assert not d["failed"][0] and d["steps"][0] > 0                            # and starts there


def test_the_guard_leaves_regular_runs_alone_and_flags_the_pose_in_aux():
    m = get_model("three-link")
    mod = m.module
    p = m.params()
    dy, aux = np.empty(mod.N_STATE), np.empty(mod.N_AUX)
    for mode in ("free", "locked"):
        m.kernel("eval_rhs")(m.interface.mode_code(mode), m.initial_state(6.0, 8.0, p), p, m.torques(1400.0), dy, aux)
        assert aux[mod.AUX_MASS_OK] == 1.0 and np.isfinite(dy).all()
    y = np.array([math.radians(90.0), math.pi, 0.0, 0.0, 0.0, 0.0])
    m.kernel("eval_rhs")(mod.MODE_FREE, y, m.params({"m1_g": 1e-15, "m2_g": 1e-15}), m.torques(1400.0), dy, aux)
    assert aux[mod.AUX_MASS_OK] == 0.0 and np.isnan(dy[mod.N_JOINTS:]).all()


def test_a_singular_case_of_a_batch_is_reported_as_such_and_not_converged():
    with pytest.warns(NotConvergedWarning, match="2 of 2 run"):
        r = run_batch("two-link", [6.0, 0.0], [8.0, 22.3], [1450.0, 1450.0], params={"m1_g": 1e-15},
                      limits_deg={"theta2": (-math.inf, math.inf)})
    assert r.stop_reasons[0] != "singular_mass" and r.stop_reasons[1] == "singular_mass"
    assert r.converged.tolist()[1] is False and r.time_ms[1] == 0.0

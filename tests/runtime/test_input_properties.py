"""Property: every numeric input to the command lines either runs to a finite result that knows its error,
or is refused with one line and exit 2 -- never a traceback, never a file outside ``--out`` touched.

Hypothesis draws the values (finite, huge, tiny, negative, zero, NaN, inf, and text that is no number)
for every numeric option of ``simulate`` and of a custom ``sweep``. Derandomized: the same examples on
every run, so a failure reproduces.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from beetleleg_gen.cli import run_cli

#: examples per property; BEETLELEG_PROPERTY_EXAMPLES=2000 for a deeper campaign (same derandomized start)
EXAMPLES = int(os.environ.get("BEETLELEG_PROPERTY_EXAMPLES", "60"))
PROFILE = settings(derandomize=True, database=None, deadline=None, max_examples=EXAMPLES,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

#: a number as a user might type it: ordinary, extreme, or not a number at all
number_text = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-30, max_value=30).map(lambda v: f"{v:g}"),
    st.integers(min_value=-5000, max_value=5000).map(str),
    st.sampled_from(["0", "-0", "1e-300", "5e-324", "1e308", "1e200", "nan", "inf", "-inf", "", "1,2", "abc",
                     "1e10", "1e-9", "0x10"]),
)


def _mostly(lo: float, hi: float):
    """Values a user would give (within [lo, hi]) three times in four, else anything of number_text."""
    good = st.floats(min_value=lo, max_value=hi).map(lambda v: f"{v:.6g}")
    return st.one_of(good, good, good, number_text)


def _call(prog: str, main, argv: list[str]):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = run_cli(prog, main, argv)
        except SystemExit as exc:          # argparse's own usage errors exit from inside
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _no_nan(v):
    raise AssertionError(f"{v} in JSON output")


def _check_refusal_or_result(prog: str, code: int, out: str, err: str, step_given: bool) -> dict | None:
    assert "Traceback" not in err and "Traceback" not in out
    lines = [ln for ln in err.splitlines() if ln]
    if code == 2:
        assert len(lines) == 1 and ": error:" in lines[0], err
        return None
    warnings_ = [ln for ln in lines if ln.startswith(f"{prog}: warning:")]
    others = [ln for ln in lines if ln not in warnings_]
    assert code in (0, 1), (code, err)
    if code == 1:
        assert len(others) == 1 and ("diverged" in others[0] or "mass matrix is singular" in others[0]), err
    else:
        assert others == [], err
    if warnings_:
        assert step_given and len(warnings_) == 1 and "not converged" in warnings_[0], err
    return {"warned": bool(warnings_)}


def _simulate_argv(model, x, y, torque, friction, step, t_max, param):
    argv = ["--model", model, f"--x-mm={x}", f"--y-mm={y}", f"--torque={torque}", "--json"]
    for flag, v in (("--friction", friction), ("--step-ms", step), ("--t-max-ms", t_max)):
        if v is not None:
            argv.append(f"{flag}={v}")
    if param is not None:
        argv.append(f"--param={param[0]}={param[1]}")
    return argv


def _check_simulate(argv, step_given: bool):
    from beetleleg_gen.simulate import main

    prog = "python -m beetleleg_gen.simulate"
    code, out, err = _call(prog, main, argv)
    seen = _check_refusal_or_result(prog, code, out, err, step_given)
    event(f"exit {code}")
    if seen is None:
        return code
    d = json.loads(out, parse_constant=_no_nan)
    if code == 1:
        assert d["stop_reason"] == "non_finite" and d["converged"] is False
        return code
    for k in ("time_ms", "xtravel_mm", "ytravel_mm"):
        assert isinstance(d[k], float) and math.isfinite(d[k]), (k, d[k])
    assert d["stop_reason"] not in ("none", "non_finite")
    assert d["converged"] is True or (step_given and d["converged"] is False and seen["warned"])
    return code


@PROFILE
@given(x=number_text, y=number_text, torque=number_text, friction=st.one_of(st.none(), number_text),
       step=st.one_of(st.none(), number_text), t_max=st.one_of(st.none(), number_text),
       param=st.one_of(st.none(), st.tuples(st.sampled_from(["l1_cm", "m1_g", "m3_g", "g_cm_s2", "nope"]),
                                            number_text)),
       model=st.sampled_from(["two-link", "three-link"]))
def test_any_numbers_given_to_simulate_run_or_are_refused_in_one_line(x, y, torque, friction, step, t_max, param,
                                                                     model):
    _check_simulate(_simulate_argv(model, x, y, torque, friction, step, t_max, param), step is not None)


@PROFILE
@given(x=st.floats(3, 15), y=st.floats(4, 14), torque=st.one_of(st.floats(0, 1e4), st.floats(1e4, 1e12)),
       friction=st.one_of(st.none(), st.floats(0, 300), st.just(math.inf)),
       frictionless=st.booleans(), step=st.one_of(st.none(), st.none(), st.none(), st.floats(0.001, 1.0)),
       t_max=st.one_of(st.none(), st.floats(1, 3000)),
       param=st.one_of(st.none(), st.tuples(st.sampled_from(["l1_cm", "l2_cm", "m1_g", "m2_g", "g_cm_s2"]),
                                            st.floats(1e-6, 1e6))),
       model=st.sampled_from(["two-link", "three-link"]))
def test_sensible_numbers_run_to_a_finite_result_that_knows_its_error(x, y, torque, friction, frictionless, step,
                                                                      t_max, param, model):
    if model == "two-link" or frictionless:
        friction = None
    argv = _simulate_argv(model, f"{x:.6g}", f"{y:.6g}", f"{torque:.6g}", None if friction is None else f"{friction:g}",
                          None if step is None else f"{step:.6g}", None if t_max is None else f"{t_max:.6g}",
                          None if param is None else (param[0], f"{param[1]:.6g}"))
    if frictionless and model == "three-link":
        argv.append("--frictionless")
    _check_simulate(argv, step is not None)


@settings(derandomize=True, database=None, deadline=None, max_examples=max(15, EXAMPLES // 4),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(xs=_mostly(4, 14), ys=_mostly(6, 12), torques=_mostly(800, 2500), step=st.one_of(st.none(), _mostly(0.05, 0.5)),
       tune=st.booleans())
def test_a_custom_sweep_writes_only_its_folder_or_refuses_in_one_line(tmp_path_factory, xs, ys, torques, step, tune):
    from beetleleg_gen import sweep

    root = tmp_path_factory.mktemp("sweep")
    argv = ["--model", "two-link", f"--x-mm={xs}", f"--y-mm={ys}", "--format", "csv", "--out", str(root / "out")]
    argv += [f"--torque={torques}"] + (["--tune", "--tune-range", "1000:2000", "--tune-step", "250"] if tune else [])
    if step is not None:
        argv.append(f"--step-ms={step}")
    code, out, err = _call(sweep.PROG, sweep.main, argv)
    event(f"exit {code}")
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln and ": warning:" not in ln]
    if code == 2:
        assert len(lines) == 1 and ": error:" in lines[0], err
        assert list(root.iterdir()) == []                     # nothing written, not even a hidden folder
        return
    assert code == 0, err
    assert [p.name for p in root.iterdir()] == ["out"]        # nothing beside --out
    assert (root / "out" / "manifest.json").is_file()

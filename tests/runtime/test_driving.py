"""Starting and driving any chain: initial angles and rates, torques by joint name, torque profiles.

* ``--initial theta1=..,theta2=..`` (deg, rates ``dtheta<i>`` deg/s) or ``initial={...}``: an alternative
  to the body position, exactly one of the two, checked against the limits and the ground.
* ``--torque knee=1400``: torques by joint name; a joint that is not driven refuses one.
* ``--torque-profile knee=0:0,20:1400`` or ``knee=FILE.csv`` / ``torque_profile={...}``: piecewise-linear in
  time, evaluated inside the kernel at the RK4 stage times; a constant torque is the one-knot profile, bit
  for bit; a spec may give a joint a default profile (``profile_ms_torque``).
* ``--json`` reports ``final_state`` by coordinate and the energy (kinetic + potential) at start and stop.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beetleleg_gen.batch import run_batch
from beetleleg_gen.derive.spec import SpecError, parse_spec, MODELS_DIR
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, get_model
from beetleleg_gen.simulate import simulate
from beetleleg_gen.torques import profile_value
from tests.helpers import run_cli

SIM = ("-m", "beetleleg_gen.simulate")
TWO = (MODELS_DIR / "two_link.toml").read_text()
RAMP = {"knee": [(0.0, 0.0), (10.0, 1450.0)]}


def _bits(r):
    return (r.stop_reason, r.steps, np.float64(r.time_ms).tobytes(), np.float64(r.xtravel_mm).tobytes(),
            np.array(r.final_state).tobytes())


def _json(r):
    assert "Traceback" not in r.stderr, r.stderr
    return json.loads(r.stdout)


def _one_line_error(r, *needles):
    lines = [ln for ln in r.stderr.splitlines() if ln]
    assert r.returncode == 2 and len(lines) == 1 and ": error: " in lines[0], r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


# -- torques: a constant is the one-knot profile, bit for bit ---------------------------------------------
@pytest.mark.parametrize("model,torque", [("two-link", 1450.0), ("three-link", 1400.0)])
def test_a_constant_torque_is_the_one_knot_and_the_flat_profile_bit_for_bit(model, torque):
    const = simulate(model, 6, 8, torque)
    named = simulate(model, 6, 8, {"knee": torque})
    one = simulate(model, 6, 8, torque_profile={"knee": [(0.0, torque)]})
    flat = simulate(model, 6, 8, torque_profile={"knee": [(0.0, torque), (30.0, torque), (90.0, torque)]})
    late = simulate(model, 6, 8, torque_profile={"knee": [(5.0, torque)]})       # held before its first knot
    assert _bits(const) == _bits(named) == _bits(one) == _bits(flat) == _bits(late)
    assert const.T2 == torque and math.isnan(one.T2) and one.torque_profiles == {"knee": ((0.0, torque),)}


def test_the_kernel_evaluates_the_table_linear_between_knots_and_held_outside():
    m = get_model("three-link")
    pts = ((2.0, -100.0), (10.0, 1500.0), (30.0, 1500.0), (40.0, 0.0))
    table = m.drive(profile={"knee": pts}).table
    for t_ms in (0.0, 2.0, 3.0, 6.5, 10.0, 17.0, 35.0, 39.999, 40.0, 1e3):
        got = m.interface.torques_of(table, t_ms / 1e3)
        assert got[0] == 0.0 and got[2] == 0.0
        assert got[1] == pytest.approx(float(profile_value(pts, t_ms)[0]), rel=1e-12, abs=1e-9)
    assert m.interface.torques_of(table, 0.0)[1] == -100.0 and m.interface.torques_of(table, 1.0)[1] == 0.0


def test_a_ramped_torque_agrees_with_an_adaptive_integrator_of_the_same_torque():
    m = get_model("two-link")
    r = simulate(m, 6, 8, torque_profile=RAMP)
    assert r.converged is True and r.stop_reason == "theta2_max"
    p = m.params()
    y0 = m.initial_state(6, 8, p)
    rhs = m.kernel("rhs")

    def f(t, y):
        return rhs(m.module.MODE_FREE, t, y, p, np.array([0.0, float(profile_value(RAMP["knee"], t * 1e3)[0])]))

    def hit(t, y):
        return m.interface.limit(m.stop_settings(), "theta2", "high") - y[1]
    hit.terminal, hit.direction = True, -1
    ref = solve_ivp(f, (0.0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, events=hit)
    t_ref = ref.t_events[0][0]
    x_ref = (m.kernel("body_position")(ref.y_events[0][0][:2], p)[0] - m.kernel("body_position")(y0[:2], p)[0]) * 10
    assert abs(r.time_ms - t_ref * 1e3) < 0.01 and abs(r.xtravel_mm - x_ref) < 0.001
    # and it is a different run from the constant torque: the ramp starts slower
    assert r.time_ms > simulate(m, 6, 8, 1450).time_ms + 1.0


def test_the_energy_gain_is_the_work_of_the_torque_and_the_json_names_the_final_state():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--json")
    d = _json(r)
    assert sorted(d["final_state"]) == ["dtheta1", "dtheta2", "theta1", "theta2"]
    one = simulate("two-link", 6, 8, 1450)
    assert [d["final_state"][k] for k in ("theta1", "theta2", "dtheta1", "dtheta2")] == list(one.final_state)
    work = 1450.0 * (one.final_state[1] - math.radians(one.initial_angles_deg[1]))     # dyne*cm * rad = erg
    assert d["energy_end_erg"] - d["energy_start_erg"] == pytest.approx(work, rel=1e-6)
    m = get_model("two-link")
    assert d["energy_start_erg"] == m.kernel("energy")(m.initial_state(6, 8), m.params())    # at rest: potential


def test_torques_by_joint_name_on_the_command_line():
    base = ("--model", "three-link", "--x-mm", "6", "--y-mm", "8", "--json")
    bare, named = (run_cli(*SIM, *base, "--torque", t) for t in ("1400", "knee=1400"))
    assert _json(bare) == _json(named) and _json(named)["torques_dyne_cm"] == {"knee": 1400.0}
    _one_line_error(run_cli(*SIM, *base, "--torque", "foot=5"), "'foot'", "free, not driven", "(knee)")
    _one_line_error(run_cli(*SIM, *base, "--torque", "hip=5"), "unknown joint 'hip'", "driven joints: knee")
    _one_line_error(run_cli(*SIM, *base, "--torque", "1400", "--torque", "knee=3"), "one number means every")
    _one_line_error(run_cli(*SIM, *base, "--torque", "knee=1,knee=2"), "knee is given twice")
    _one_line_error(run_cli(*SIM, *base, "--torque", "knee=lots"), "'lots' is not a number")
    _one_line_error(run_cli(*SIM, *base), "no torque for driven joint 'knee'")


def test_a_torque_profile_inline_or_from_a_csv_file(tmp_path):
    base = ("--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--json")
    inline = _json(run_cli(*SIM, *base, "--torque-profile", "knee=0:0,10:1450"))
    csv_file = tmp_path / "ramp.csv"
    csv_file.write_text("time_ms,torque_dyne_cm\n0,0\n\n10,1450\n")
    from_file = _json(run_cli(*SIM, *base, "--torque-profile", f"knee={csv_file}"))
    assert inline == from_file and inline["torque_profiles"] == {"knee": [[0.0, 0.0], [10.0, 1450.0]]}
    assert inline["T2"] is None and inline["time_ms"] == pytest.approx(simulate("two-link", 6, 8,
                                                                                torque_profile=RAMP).time_ms)
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", "knee=0:0,0:1450"), "knot 2 at 0 ms", "must increase")
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", "knee=0:0,5"), "'5' (knot 2) must be TIME_MS:TORQUE")
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", "foot=0:1"), "'foot'", "not driven")
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", "knee=0:1", "--torque", "1450"), "both a torque and")
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", f"knee={tmp_path / 'none.csv'}"), "cannot read")
    (tmp_path / "bad.csv").write_text("0,0\n1,2,3\n")
    _one_line_error(run_cli(*SIM, *base, "--torque-profile", f"knee={tmp_path / 'bad.csv'}"), "row 2",
                    "two columns")


def test_a_batch_follows_a_profile_as_single_runs_do():
    b = run_batch("two-link", [6.0, 10.0], [8.0, 8.0], torque_profile=RAMP)
    for i, x in enumerate((6.0, 10.0)):
        one = simulate("two-link", x, 8.0, torque_profile=RAMP)
        assert b.stop_reasons[i] == one.stop_reason and b.time_ms[i] == one.time_ms
        assert b.y_end[i].tobytes() == np.array(one.final_state).tobytes()
    assert np.isnan(b.T2).all() and b.torque_profiles == {"knee": ((0.0, 0.0), (10.0, 1450.0))}
    with pytest.raises(InputError, match="T2 .* or torque_profile, not both"):
        run_batch("two-link", [6.0], [8.0], [1450.0], torque_profile=RAMP)
    with pytest.raises(InputError, match="no torque for driven joint 'knee'"):
        run_batch("two-link", [6.0], [8.0])


# -- starting from joint angles -------------------------------------------------------------------------
def test_initial_angles_start_where_the_body_position_would():
    m = get_model("two-link")
    deg = m.initial_angles_deg(6.0, 8.0)
    r = simulate("two-link", initial={"theta1": deg[0], "theta2": deg[1]}, torque=1450)
    ref = simulate("two-link", 6.0, 8.0, 1450)
    assert r.x_mm == pytest.approx(6.0, abs=1e-9) and r.y_mm == pytest.approx(8.0, abs=1e-9)
    assert r.time_ms == pytest.approx(ref.time_ms, abs=1e-9) and r.stop_reason == ref.stop_reason
    moving = simulate("two-link", initial={"theta1": deg[0], "theta2": deg[1], "dtheta2": 500.0}, torque=1450)
    assert moving.energy_start_erg > ref.energy_start_erg and moving.time_ms < ref.time_ms


def test_initial_angles_on_the_command_line_and_their_refusals():
    base = ("--model", "three-link", "--torque", "1400", "--json")
    d = _json(run_cli(*SIM, *base, "--initial", "theta1=120,theta2=60", "--initial", "theta3=70"))
    assert d["initial_angles_deg"] == pytest.approx([120.0, 60.0, 70.0]) and d["stop_reason"] != ""
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=120,theta2=60"), "missing theta3")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=120,theta2=60,theta3=70,phi=1"), "unknown coordinate 'phi'")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=190,theta2=60,theta3=70"), "theta1 = 190 deg",
                    "outside its limits (0, 180)")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=120,theta2=60,theta3=70,dtheta3=5"),
                    "dtheta3 = 5 deg/s", "held by friction")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=10,theta2=20,theta3=70"), "above the ground")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=120,theta2=60,theta3=70", "--x-mm", "6"), "not both")
    _one_line_error(run_cli(*SIM, *base, "--x-mm", "6"), "--x-mm and --y-mm", "--initial")
    _one_line_error(run_cli(*SIM, *base, "--initial", "theta1=nan,theta2=60,theta3=70"), "theta1")
    # released, joint 3 may turn from the start
    d = _json(run_cli(*SIM, *base, "--frictionless", "--initial", "theta1=120,theta2=60,theta3=70,dtheta3=5"))
    assert d["frictionless"] is True


# -- a spec's default profile ---------------------------------------------------------------------------
PROFILED = TWO.replace('mode = "driven"            # constant torque T2, given per run',
                       'mode = "driven"\nprofile_ms_torque = [[0, 0], [10, 1450]]')


def test_a_spec_may_give_a_driven_joint_a_default_profile_and_checks_it():
    assert PROFILED != TWO
    assert parse_spec(PROFILED).joints[1].profile_ms_torque == ((0.0, 0.0), (10.0, 1450.0))
    for bad, needle in [("[[0, 0], [0, 1450]]", "times must increase"), ("[[-1, 0]]", "must be within"),
                        ("[[0, 0, 1]]", "must be a [time_ms, torque] pair"), ("[]", "list of 1 to 1000"),
                        ('[[0, "x"]]', "is not a number")]:
        with pytest.raises(SpecError) as err:
            parse_spec(PROFILED.replace("[[0, 0], [10, 1450]]", bad), "bad.toml")
        assert needle in str(err.value) and "\n" not in str(err.value) and str(err.value).startswith("bad.toml")
    with pytest.raises(SpecError, match="joint names 'foot' and 'Foot' differ only in case"):
        parse_spec(TWO.replace('name = "knee"', 'name = "Foot"'), "bad.toml")
    free = TWO.replace('mode = "free"              # no muscle at the foot', 'mode = "free"\nprofile_ms_torque = [[0, 1]]')
    with pytest.raises(SpecError, match="only allowed on a joint with mode = 'driven'"):
        parse_spec(free, "bad.toml")


def _module_with_defaults(defaults) -> Model:
    """The two-link kernels presented with a spec default profile (the constant a profiled spec renders)."""
    import types
    base = get_model("two-link").module
    module = types.ModuleType("profiled_two_link")
    module.__dict__.update(vars(base))
    module.DEFAULT_TORQUE_PROFILES = defaults
    return Model("profiled-two-link", module)


def test_a_run_given_no_torque_follows_the_spec_default_and_a_given_torque_overrides_it():
    from beetleleg_gen.derive.codegen import render_model
    src = render_model(parse_spec(PROFILED))
    assert "DEFAULT_TORQUE_PROFILES = (('knee', ((0.0, 0.0), (10.0, 1450.0), )), )" in src
    m = _module_with_defaults((("knee", ((0.0, 0.0), (10.0, 1450.0), )), ))
    assert _bits(simulate(m, 6, 8)) == _bits(simulate("two-link", 6, 8, torque_profile=RAMP))
    assert _bits(simulate(m, 6, 8, 1450)) == _bits(simulate("two-link", 6, 8, 1450))
    assert run_batch(m, [6.0], [8.0]).time_ms[0] == simulate("two-link", 6, 8, torque_profile=RAMP).time_ms


@pytest.mark.slow
def test_a_profiled_spec_derives_into_a_module_that_runs_its_default(tmp_path, monkeypatch):
    from beetleleg_gen.derive.codegen import render_model
    path = tmp_path / "profiled_two_link.py"
    path.write_text(render_model(parse_spec(PROFILED.replace('name = "two-link"', 'name = "profiled-two-link"'))))
    spec = importlib.util.spec_from_file_location("profiled_two_link", path)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "profiled_two_link", module)
    spec.loader.exec_module(module)
    r = simulate(Model("profiled-two-link", module), 6, 8)
    assert _bits(r) == _bits(simulate("two-link", 6, 8, torque_profile=RAMP))

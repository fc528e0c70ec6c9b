"""The simulate command line: JSON keys, trajectory file, and one-line errors for bad input."""

from __future__ import annotations

import csv
import json

import pytest

from tests.helpers import run_cli

SIM = ("-m", "beetleleg_gen.simulate")


def test_json_output_has_the_table_quantities():
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("time_ms", "xtravel_mm", "ytravel_mm", "stop_reason"):
        assert key in d
    assert d["stop_reason"] == "theta2_max"


def test_repeated_limit_merges_the_sides_given():
    r = run_cli(*SIM, *_RUN, "--limit", "theta2=53:", "--limit", "theta2=:160")
    assert r.returncode == 2 and "outside its limits [53, 160] deg" in r.stderr


def test_limit_moves_the_knee_stop():
    base = ("--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450", "--json")
    a = json.loads(run_cli(*SIM, *base).stdout)
    r = run_cli(*SIM, *base, "--limit", "theta2=:150")
    assert r.returncode == 0, r.stderr
    b = json.loads(r.stdout)
    assert b["stop_reason"] == "theta2_max" and b["final_angles_deg"][1] == pytest.approx(150.0, abs=1e-9)
    assert b["time_ms"] > a["time_ms"] and b["xtravel_mm"] > a["xtravel_mm"]


def test_trajectory_csv_is_written(tmp_path):
    out = tmp_path / "traj.csv"
    r = run_cli(*SIM, "--model", "three-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400",
                "--friction", "10", "--trajectory", str(out))
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    assert rows[0]["t_ms"] == "0.0" and float(rows[0]["body_x_mm"]) == pytest.approx(6.0)
    assert len(rows) > 100
    assert not [p for p in tmp_path.iterdir() if p.name != "traj.csv"]   # no temp file left behind


_RUN = ["--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400"]


@pytest.mark.parametrize("args,needle", [
    (["--model", "two-link", "--x-mm", "30", "--y-mm", "8", "--torque", "1400"], "out of reach"),
    (["--model", "two-link", "--x-mm", "nan", "--y-mm", "8", "--torque", "1400"], "x_mm = nan"),
    (["--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "inf"], "torque = inf"),
    (["--model", "four-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400"], "invalid choice: 'four-link'"),
    ([*_RUN, "--param", "l1_cm=-1"], "l1_cm = -1 must be > 0"),
    ([*_RUN, "--param", "m2_g=0"], "m2_g = 0 must be > 0"),
    ([*_RUN, "--param", "colour=1"], "unknown parameter 'colour'"),
    ([*_RUN, "--step-ms", "0"], "step_ms = 0 must be > 0"),
    (["--model", "three-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400", "--friction", "-5"],
     "friction = -5 must be >= 0"),
    ([*_RUN, "--friction", "10"], "has none"),
    (["--model", "two-link", "--x-mm", "6", "--y-mm", "-8", "--torque", "1400"], "y_mm"),
    (["--model", "two-link", "--x-mm", "6", "--y-mm", "8"], "--torque"),
    ([*_RUN, "--limit", "theta9=0:90"], "unknown coordinate 'theta9'"),
    ([*_RUN, "--limit", "theta2=150:100"], "low limit must be below"),
    ([*_RUN, "--limit", "theta2=150"], "NAME=LOW:HIGH"),
    ([*_RUN, "--limit", "theta2=:nan"], "NaN is not allowed"),
    ([*_RUN, "--limit", "theta2=:wide"], "'wide' is not a number"),
])
def test_bad_input_is_one_line_and_exit_2(args, needle, tmp_path):
    r = run_cli(*SIM, *args, "--trajectory", str(tmp_path / "t.csv"))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert not list(tmp_path.iterdir())


def test_unwritable_trajectory_path_is_an_error(tmp_path):
    r = run_cli(*SIM, "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400",
                "--trajectory", str(tmp_path / "missing" / "t.csv"))
    assert r.returncode == 2 and "does not exist" in r.stderr and "Traceback" not in r.stderr

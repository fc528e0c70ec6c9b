"""``make bench --quick``: bench.json's structure and the correctness gate -- never the timings.

The bench runs once (module fixture) with ``--quick`` into a temporary folder; the tests check the keys
per model, that every contender passed the accuracy gate (xtravel within 1e-5 mm of the converged
reference, same stop reasons), that the gate rejects a wrong answer, and that the C part is skipped
cleanly without a compiler.
"""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

pytest.importorskip("scipy")
pytest.importorskip("sympy")

from beetleleg_gen.bench.cli import main  # noqa: E402
from beetleleg_gen.bench.config import ACCURACY_MM, BENCH_MODELS  # noqa: E402
from beetleleg_gen.bench.contenders.c_harness import build_c  # noqa: E402
from beetleleg_gen.bench.gate import accuracy_gate  # noqa: E402

#: the bench runs every contender (seconds): left out of make test-fast
pytestmark = pytest.mark.slow

PER_MODEL_KEYS = ("c_steps_per_s", "numba_steps_per_s", "ratio_to_c", "numba_runs_per_s", "solve_ivp_runs_per_s",
                  "parallel_speedup")
C_KEYS = ("c_steps_per_s", "ratio_to_c")
HAVE_GCC = shutil.which("gcc") is not None


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    status = main(["--out", str(out), "--quick", "--repeats", "1", "--min-time", "0"])
    data = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    data["_status"] = status
    data["_text"] = (out / "bench.txt").read_text(encoding="utf-8")
    return data


def test_bench_json_has_the_keys_per_model(report):
    assert set(report["models"]) == {bm.name for bm in BENCH_MODELS}
    for name, r in report["models"].items():
        for key in PER_MODEL_KEYS:
            assert key in r, (name, key)
        assert r["numba_steps_per_s"] > 0 and r["numba_runs_per_s"] > 0
        assert r["solve_ivp_runs_per_s"] > 0
        for goal in ("numba_vs_c_steps", "numba_vs_solve_ivp_runs", "parallel_speedup"):
            assert goal in r["goals"]
    for key in ("cpu", "cores", "versions", "loadavg_start"):
        assert key in report["machine"]
    assert "warm_second_process_s" in report["goals"]
    assert "two-link" in report["_text"] and "goals" in report["_text"]


def test_every_contender_agrees_with_the_reference(report):
    assert report["_status"] == 0
    assert report["all_accurate"]
    for name, r in report["models"].items():
        assert r["reference"]["dop853_crosscheck"]["accurate"], name
        for key, e in r["contenders"].items():
            assert e["accurate"], (name, key)
            for set_name, gate in e["gate"].items():
                assert gate["max_xtravel_error_mm"] <= ACCURACY_MM, (name, key, set_name)
                assert gate["reason_mismatches"] == 0, (name, key, set_name)


def test_batch_results_do_not_depend_on_the_thread_count(report):
    for name, r in report["models"].items():
        if "batch_bit_identical" in r:
            assert r["batch_bit_identical"], name


def test_the_lane_tuner_gives_tunes_results_on_every_model(report):
    for name, r in report["models"].items():
        tu = r["tuning"]
        assert tu["bit_identical"], name
        assert tu["positions"] > 0 and tu["runs"] > tu["positions"], name
        assert set(tu["runs_per_s"]) == {f"{k}_{t}thread" for k in ("tune", "tune_lanes") for t in tu["threads"]}


def test_c_part_present_or_skipped_cleanly(report):
    if HAVE_GCC and report["c_build"]["available"]:
        for r in report["models"].values():
            for key in C_KEYS:
                assert r[key] is not None and r[key] > 0
            assert r["c_rhs_check"]["agrees"]
            assert "c_simd_1thread" in r["contenders"]
    else:
        assert report["c_build"]["skipped_because"]
        for r in report["models"].values():
            assert r["c_steps_per_s"] is None


def test_no_compiler_gives_a_reason_not_an_error(tmp_path):
    b = build_c(tmp_path, cc="no-such-compiler-xyz")
    assert b.lib is None and "no-such-compiler-xyz" in b.reason


@pytest.mark.parametrize("xtravel,reasons,ok", [
    ([1.0, 2.0 + 0.9e-5], [3, 4], True),
    ([1.0, 2.0 + 1.1e-5], [3, 4], False),      # just outside 1e-5 mm
    ([1.0, 2.0], [3, 5], False),               # a different stop reason
    ([1.0, math.nan], [3, 4], False),          # a run that failed
])
def test_the_gate_rejects_a_wrong_answer(xtravel, reasons, ok):
    g = accuracy_gate(np.array([1.0, 2.0]), np.array(xtravel), [3, 4], reasons)
    assert g["accurate"] is ok

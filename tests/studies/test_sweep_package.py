"""The sweep as a package: the names it re-exports, one idea per module, and one RunSettings for every run."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path

import numpy as np
import pytest

from beetleleg_gen import sweep
from beetleleg_gen.batch import run_batch
from beetleleg_gen.settings import RunSettings
from beetleleg_gen.tune import TuneSettings, tune

SWEEP_DIR = Path(sweep.__file__).parent
MODULES = [m.name for m in pkgutil.iter_modules([str(SWEEP_DIR)], "beetleleg_gen.sweep.")]
#: what tests and beetleleg_gen.warm use of the package
USED = ["main", "PROG", "build_parser", "warm_up", "parse_values", "FORMATS", "RUN_COLUMNS", "TUNED_COLUMNS"]
QUIET = sweep.Progress(False)


def test_the_package_re_exports_every_name_of_its_all_and_what_others_use():
    assert set(USED) <= set(sweep.__all__)
    for name in sweep.__all__:
        assert getattr(sweep, name) is not None, name
    assert sweep.report.render_sweep_report is importlib.import_module("beetleleg_gen.report").render_sweep_report


@pytest.mark.parametrize("name", [m for m in MODULES if not m.endswith("__main__")])
def test_every_module_defines_the_functions_of_its_all_and_stays_under_400_lines(name):
    mod = importlib.import_module(name)
    for public in mod.__all__:
        obj = getattr(mod, public)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert obj.__module__ == name, public
    assert len(Path(mod.__file__).read_text(encoding="utf-8").splitlines()) <= 400, name


def test_a_custom_sweep_runs_and_tunes_with_the_step_and_give_up_time_it_is_given():
    rs = RunSettings(step_ms=0.05, t_max_ms=40.0)
    ts = TuneSettings(T2_lo=1000.0, T2_hi=2000.0, T2_step=100.0)
    grid = sweep.CustomGrid(xs=np.array([6.0, 10.0]), ys=np.array([8.0]), torques=np.array([1300.0, 1500.0]),
                            tune=True)
    study = sweep.custom_sweep(["two-link"], grid, run_settings=rs, tune_settings=ts, progress=QUIET,
                               count=sweep.Counter())
    direct = run_batch("two-link", [6.0, 6.0, 10.0, 10.0], 8.0, [1300.0, 1500.0, 1300.0, 1500.0], step_ms=0.05,
                       t_max_ms=40.0)
    assert [r["time_ms"] for r in study["runs"]] == [float(t) for t in direct.time_ms]
    assert [r["stop_reason"] for r in study["runs"]] == list(direct.stop_reasons)
    tuned = tune("two-link", [6.0, 10.0], [8.0, 8.0], settings=ts, step_ms=0.05, t_max_ms=40.0)
    assert [r["status"] for r in study["tuned"]] == list(tuned.status)
    assert np.array_equal([r["T2"] for r in study["tuned"]], tuned.T2, equal_nan=True)


def test_the_thesis_tables_end_at_the_give_up_time_of_the_run_settings():
    rows = sweep.thesis_tables(["two-link"], RunSettings(t_max_ms=5.0), QUIET, sweep.Counter())["6.1"]
    assert rows and all(r["stop_reason"] == "max_time" for r in rows if r["start_status"] == "ok")
    assert all(r["time_ms"] == pytest.approx(5.0) for r in rows if r["start_status"] == "ok")


def test_a_trajectory_run_uses_the_run_settings_step():
    count = sweep.Counter()
    r, _ = sweep.trajectory_run("two-link", 6.0, 8.0, 1400.0, RunSettings(step_ms=0.2), count)
    assert r.step_ms == 0.2 and count.runs == 1

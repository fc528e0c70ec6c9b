"""Tidy results: DataFrames and Datasets in the CSVs' units, sweep --format parquet|netcdf, CSV floats."""

from __future__ import annotations

import csv
import hashlib
import math

import numba
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from beetleleg_gen import sweep, tidy
from beetleleg_gen.batch import run_batch
from beetleleg_gen.cli import run_cli as run_in_process
from beetleleg_gen.output import fmt
from beetleleg_gen.simulate import simulate, write_trajectory_csv
from beetleleg_gen.tune import tune

GRID = ["--model", "two-link", "--model", "three-link", "--x-mm", "6,10", "--y-mm", "8,10,12",
        "--torque", "1300,1400", "--friction", "10,20", "--tune"]


@pytest.fixture(scope="module")
def formats_out(tmp_path_factory):
    n = numba.get_num_threads()
    out = tmp_path_factory.mktemp("tidy") / "all"
    assert sweep.main(GRID + ["--format", "csv,parquet,netcdf", "--out", str(out)]) == 0
    numba.set_num_threads(n)
    return out


def test_batch_frame_is_the_sweep_csv():
    xs, ys, T2 = [6.0, 10.0, 6.0], [8.0, 8.0, 10.0], [1300.0, 1400.0, 1500.0]
    res = run_batch("three-link", xs, ys, T2, 20.0)
    df = res.to_dataframe()
    assert df["time_ms"].dtype == np.float64 and str(df["steps"].dtype) == "Int64"
    assert str(df["converged"].dtype) == "boolean"
    assert df["time_ms"].tolist() == res.time_ms.tolist()
    assert df["xtravel_mm"].tolist() == res.xtravel_mm.tolist()
    assert df["stop_reason"].tolist() == list(res.stop_reasons)
    assert (df["t_f"] == 20.0).all()
    assert [c for c in sweep.RUN_COLUMNS if c not in df.columns] == ["table", "set"]


def test_batch_xarray_is_a_grid_with_nan_where_no_case():
    res = run_batch("two-link", [6.0, 10.0, 6.0], [8.0, 8.0, 8.0], [1300.0, 1300.0, 1400.0])
    ds = res.to_xarray()
    assert dict(ds.sizes) == {"model": 1, "x_mm": 2, "y_mm": 1, "T2": 2}
    assert "t_f" not in ds.dims                                    # two-link has no friction joint
    assert float(ds.time_ms.sel(model="two-link", x_mm=10.0, y_mm=8.0, T2=1300.0)) == res.time_ms[1]
    assert math.isnan(float(ds.time_ms.sel(model="two-link", x_mm=10.0, y_mm=8.0, T2=1400.0)))


def test_repeated_case_is_not_a_grid():
    res = run_batch("two-link", [6.0, 6.0], [8.0, 8.0], [1300.0, 1300.0])
    with pytest.raises(tidy.InputError, match="not a grid over model, x_mm, y_mm, T2"):
        res.to_xarray()


def test_tune_frame_and_grid():
    res = tune("two-link", [6.0, 10.0], [8.0, 8.0])
    df = res.to_dataframe()
    assert df["T2"].tolist() == res.T2.tolist() and df["status"].tolist() == list(res.status)
    ds = res.to_xarray()
    assert dict(ds.sizes) == {"model": 1, "x_mm": 2, "y_mm": 1}
    assert float(ds.T2.sel(model="two-link", x_mm=10.0, y_mm=8.0)) == res.T2[1]


def test_run_frame_is_the_trajectory_csv(tmp_path):
    r = simulate("three-link", 6, 8, 1400, friction=10, trajectory=True)
    df = r.to_dataframe()
    write_trajectory_csv(r, tmp_path / "t.csv")
    csv_df = pd.read_csv(tmp_path / "t.csv")
    assert list(df.columns) == list(csv_df.columns)
    assert list(df.columns[:2]) == ["t_ms", "theta1_deg"] and "body_x_mm" in df.columns
    assert np.array_equal(df.to_numpy(), csv_df.to_numpy())         # same doubles: CSV floats round-trip
    assert df["t_ms"].iloc[-1] == pytest.approx(r.time_ms)
    assert df["body_x_mm"].iloc[-1] - df["body_x_mm"].iloc[0] == pytest.approx(r.xtravel_mm, abs=1e-12)
    assert "time_ms" in r.to_dict() and "trajectory" not in r.to_dict()


def test_run_frame_without_trajectory_is_one_line_error():
    with pytest.raises(tidy.InputError, match="no trajectory"):
        simulate("two-link", 6, 8, 1450).to_dataframe()


def test_parquet_and_netcdf_hold_the_csv_numbers(formats_out):
    for stem in ("sweep", "tuned"):
        c = pd.read_csv(formats_out / f"{stem}.csv")
        p = pd.read_parquet(formats_out / f"{stem}.parquet")
        assert list(p.columns) == list(c.columns) and len(p) == len(c)
        for col in ("x_mm", "T2", "time_ms", "xtravel_mm", "ytravel_mm"):
            assert np.array_equal(p[col].to_numpy(float), c[col].to_numpy(float), equal_nan=True), (stem, col)
    ds = xr.open_dataset(formats_out / "sweep.nc", engine="scipy")
    assert dict(ds.sizes) == {"model": 2, "x_mm": 2, "y_mm": 3, "T2": 2, "t_f": 3}   # t_f: 10, 20, none
    assert ds.model.values.tolist() == ["two-link", "three-link"]
    c = pd.read_csv(formats_out / "sweep.csv")
    row = c[(c.model == "three-link") & (c.x_mm == 10) & (c.y_mm == 12) & (c.T2 == 1400) & (c.t_f == 20)].iloc[0]
    assert float(ds.xtravel_mm.sel(model="three-link", x_mm=10.0, y_mm=12.0, T2=1400.0, t_f=20.0)) == row.xtravel_mm
    assert math.isnan(float(ds.xtravel_mm.sel(model="two-link", x_mm=10.0, y_mm=12.0, T2=1400.0, t_f=20.0)))
    assert str(ds.stop_reason.sel(model="three-link", x_mm=10.0, y_mm=12.0, T2=1400.0, t_f=20.0).values) \
        == row.stop_reason
    ds.close()
    t = xr.open_dataset(formats_out / "tuned.nc", engine="scipy")
    assert dict(t.sizes) == {"model": 2, "x_mm": 2, "y_mm": 3, "t_f": 3}
    t.close()


def test_formats_give_the_same_bytes_twice(formats_out, tmp_path):
    n = numba.get_num_threads()
    again = tmp_path / "again"
    assert sweep.main(GRID + ["--format", "csv,parquet,netcdf", "--out", str(again), "--threads", "1"]) == 0
    numba.set_num_threads(n)
    for name in ("sweep.parquet", "sweep.nc", "tuned.parquet", "tuned.nc", "sweep.csv"):
        assert hashlib.sha256((again / name).read_bytes()).digest() == \
            hashlib.sha256((formats_out / name).read_bytes()).digest(), name


def test_only_the_formats_asked_are_written(tmp_path):
    out = tmp_path / "pq"
    n = numba.get_num_threads()
    assert sweep.main(["--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400",
                       "--format", "parquet", "--out", str(out)]) == 0
    numba.set_num_threads(n)
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "sweep.parquet"]


def test_unknown_format_is_one_line(tmp_path, capsys):
    code = run_in_process(sweep.PROG, sweep.main, ["--format", "csv,hdf5", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "'hdf5' is not a format" in err and "parquet" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("x", [0.1 + 0.2, 1 / 3, 9.799999999999999, 6.0, 1e-300, 2.5e16, -0.0, 5e-324])
def test_csv_float_is_the_shortest_text_that_round_trips(x):
    text = fmt(x)
    assert float(text) == x and math.copysign(1, float(text)) == math.copysign(1, x)
    digits = len(text.lstrip("-").split("e")[0].replace(".", "").strip("0")) or 1
    for p in range(1, digits):                 # no fewer significant digits give the same double
        assert float(format(x, f".{p}g")) != x, (x, p)


def test_every_float_of_a_sweep_csv_round_trips(formats_out):
    res = pd.read_csv(formats_out / "sweep.csv")
    with open(formats_out / "sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    for col in ("time_ms", "xtravel_mm", "err_time_ms"):
        for text, v in zip((r[col] for r in rows), res[col]):
            assert text == "" or fmt(float(text)) == text and float(text) == v

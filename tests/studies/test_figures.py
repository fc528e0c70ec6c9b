"""Figures: plot functions return Figures (ax=), sweep --figure-format/--dpi, simulate --plot/--animate;
each written figure opened and checked as an image of the stated format and size."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numba
import pytest
from PIL import Image

from beetleleg_gen import plots, sweep
from beetleleg_gen.animation import frame_rows, write_animation
from beetleleg_gen.cli import run_cli as run_in_process
from beetleleg_gen.plots import figure
from beetleleg_gen.run_plots import plot_run, write_run_plot
from beetleleg_gen.simulate import simulate
from tests.helpers import run_cli

SIM = ("-m", "beetleleg_gen.simulate", "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1450")


@pytest.fixture(autouse=True)
def _threads():
    n = numba.get_num_threads()
    yield
    numba.set_num_threads(n)


def _png_size(data: bytes):
    im = Image.open(io.BytesIO(data))
    assert im.format == "PNG"
    im.verify()
    return im.size


def test_plot_functions_return_the_figure_and_draw_into_a_given_ax():
    fig = figure((8.0, 4.0))
    left, right = fig.subplots(1, 2)
    got = plots.plot_vs_T2(None, "t", "time_ms", [1300, 1400], [20.0, 19.0], [1350], [19.6], ax=left)
    assert got is fig and len(left.get_lines()) == 2 and len(right.get_lines()) == 0
    legend = [t.get_text() for t in left.get_legend().get_texts()]
    assert legend == ["this model (fine T2 grid)", "thesis (printed rows)"]     # which is which
    heat = plots.plot_heat_map(None, "h", [1.0, 2.0], [1.0, 2.0], [[1.0, 2.0], [3.0, 4.0]], "z")
    assert heat.get_size_inches().tolist() == [6.4, 5.2]


@pytest.mark.parametrize("fmt, dpi", [("png", 100), ("png", 50), ("svg", 100), ("pdf", 100)])
def test_sweep_figures_in_the_format_and_size_asked(fmt, dpi, tmp_path):
    out = tmp_path / "s"
    args = ["--model", "two-link", "--tune", "--x-mm", "4:10:2", "--y-mm", "6:10:2", "--trajectory", "6,8",
            "--format", "png", "--figure-format", fmt, "--dpi", str(dpi), "--out", str(out)]
    assert sweep.main(args) == 0
    names = sorted(p.name for p in out.iterdir() if p.name != "manifest.json")
    assert names and all(n.endswith("." + fmt) for n in names)
    assert "map_two-link_T2." + fmt in names and "trajectory_two-link." + fmt in names
    for n in names:
        data = (out / n).read_bytes()
        w_in, h_in = (6.4, 5.2)                               # heat maps and trajectories: 6.4 x 5.2 in
        if fmt == "png":
            assert _png_size(data) == (round(w_in * dpi), round(h_in * dpi)), n
        elif fmt == "svg":
            root = ET.fromstring(data)
            assert root.tag.endswith("svg") and root.get("width") == f"{w_in * 72:g}pt", n
            assert root.get("height") == f"{h_in * 72:g}pt"
        else:
            assert data.startswith(b"%PDF-") and b"/MediaBox [ 0 0 460.8 374.4 ]" in data, n
    again = tmp_path / "again"
    assert sweep.main(args[:-1] + [str(again)]) == 0
    assert all((again / n).read_bytes() == (out / n).read_bytes() for n in names)      # same bytes


def test_no_heat_maps_for_a_grid_of_one_row(tmp_path):
    out = tmp_path / "row"
    assert sweep.main(["--model", "two-link", "--tune", "--x-mm", "4:10:2", "--y-mm", "8", "--format", "png,csv",
                       "--out", str(out)]) == 0
    assert not [p for p in out.iterdir() if p.name.startswith("map_")]


@pytest.mark.parametrize("args, needle", [(["--figure-format", "jpg"], "'jpg' is not a figure format"),
                                          (["--dpi", "0"], "--dpi = 0 must be > 0"),
                                          (["--dpi", "5000"], "--dpi 5000 is not allowed")])
def test_bad_figure_options_are_one_line(args, needle, tmp_path, capsys):
    code = run_in_process(sweep.PROG, sweep.main, ["--quick"] + args + ["--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and needle in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_run_plot_has_angles_rates_and_body_against_time(tmp_path):
    r = simulate("three-link", 6, 8, 1400, friction=10, trajectory=True)
    fig = plot_run(r)
    assert [ax.get_xlabel() for ax in fig.axes] == ["", "", "time (ms)"]
    assert [len([ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]) for ax in fig.axes] == [3, 3, 2]
    x = fig.axes[2].get_lines()[0].get_xdata()
    assert x[0] == 0.0 and x[-1] == pytest.approx(r.time_ms)
    n = write_run_plot(r, tmp_path / "run.png", dpi=80)
    assert n == (tmp_path / "run.png").stat().st_size and _png_size((tmp_path / "run.png").read_bytes()) == (512, 576)


def test_gif_has_the_runs_frame_count(tmp_path):
    r = simulate("two-link", 6, 8, 1450, trajectory=True, step_ms=1.0)
    n = write_animation(r, tmp_path / "leg.gif", max_frames=12, dpi=40)
    im = Image.open(tmp_path / "leg.gif")
    assert im.format == "GIF" and n == len(frame_rows(len(r.trajectory), 12)) == im.n_frames
    assert im.size == (round(5.6 * 40), round(5.0 * 40))


@pytest.mark.slow
def test_simulate_plot_and_animate_options(tmp_path):
    r = run_cli(*SIM, "--plot", str(tmp_path / "run.svg"), "--animate", str(tmp_path / "run.gif"), "--json")
    assert r.returncode == 0, r.stderr
    assert ET.fromstring((tmp_path / "run.svg").read_bytes()).tag.endswith("svg")
    rows = len(simulate("two-link", 6, 8, 1450, trajectory=True).trajectory)
    assert Image.open(tmp_path / "run.gif").n_frames == len(frame_rows(rows))


@pytest.mark.parametrize("opt, name, needle", [("--plot", "run.bmp", "must end in .png, .svg, .pdf"),
                                               ("--animate", "run.avi", "must end in .gif or .mp4")])
def test_simulate_refuses_an_unknown_figure_suffix(opt, name, needle, tmp_path):
    r = run_cli(*SIM, opt, str(tmp_path / name))
    assert r.returncode == 2 and needle in r.stderr and r.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []

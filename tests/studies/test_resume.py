"""Chunks, checkpoints and --resume: the same bytes whatever the chunking, after a kill, and refusals."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numba
import numpy as np
import pytest

from beetleleg_gen import sweep
from beetleleg_gen.sweep import cli
from beetleleg_gen.checkpoint import Checkpoints, checkpoint_folder
from beetleleg_gen.cli import run_cli as run_in_process
from beetleleg_gen.execution import Executor, chunk_slices
from beetleleg_gen.settings import RunSettings
from beetleleg_gen.tune import TuneSettings
from tests.helpers import ROOT

SMALL = ["--model", "two-link", "--model", "three-link", "--x-mm", "2:12:2", "--y-mm", "4:10:2",
         "--torque", "1300,1500", "--friction", "10,30", "--tune", "--format", "csv,json"]


@pytest.fixture(autouse=True)
def _threads():
    n = numba.get_num_threads()
    yield
    numba.set_num_threads(n)


def _files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ref"
    n = numba.get_num_threads()
    assert sweep.main(SMALL + ["--out", str(out), "--chunk-size", "100000"]) == 0
    numba.set_num_threads(n)
    return _files(out)


@pytest.mark.parametrize("chunk", ["1", "7", "256"])
def test_same_bytes_whatever_the_chunk_size(chunk, reference, tmp_path):
    out = tmp_path / "c"
    assert sweep.main(SMALL + ["--out", str(out), "--chunk-size", chunk]) == 0
    assert _files(out) == reference
    assert not checkpoint_folder(out).exists()            # removed once the folder is in place


def test_executor_resumes_only_the_missing_chunks(tmp_path):
    xs, ys = np.repeat([4.0, 6.0, 8.0, 10.0], 3), np.tile([6.0, 8.0, 10.0], 4)
    rs, ts = RunSettings(), TuneSettings()
    whole = Executor(chunk_size=0).tune("two-link", xs, ys, settings=ts, run_settings=rs)
    cp = Checkpoints.open(tmp_path / "o", {"k": 1}, resume=False)
    calls = []

    def stop_after_two(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        Executor(chunk_size=5, checkpoints=cp).tune("two-link", xs, ys, settings=ts, run_settings=rs,
                                                    progress=stop_after_two)
    assert len(list(cp.folder.glob("chunk-*.pkl"))) == 2
    again = Executor(chunk_size=5, checkpoints=Checkpoints.open(tmp_path / "o", {"k": 1}, resume=True))
    res = again.tune("two-link", xs, ys, settings=ts, run_settings=rs)
    assert (again.chunks_loaded, again.chunks_run) == (2, len(chunk_slices(len(xs), 5)) - 2)
    assert res.T2.tobytes() == whole.T2.tobytes() and res.status == whole.status
    assert res.xtravel_mm.tobytes() == whole.xtravel_mm.tobytes()


def test_resume_of_other_inputs_is_refused_and_changes_nothing(tmp_path, capsys):
    out = tmp_path / "o"
    other = [v if v != "2:12:2" else "1,2" for v in SMALL]
    args = sweep.build_parser().parse_args(other)
    models = sweep.parse_models(args.model)
    meta = cli._meta(args, models, sweep.parse_formats(args.format), *cli._settings_of(args), True)
    cp = Checkpoints.open(out, cli._checkpoint_inputs(meta, args.chunk_size), resume=False)
    cp.save(1, 0, "d", None)
    before = {p.name: p.read_bytes() for p in cp.folder.iterdir()}
    code = run_in_process(sweep.PROG, sweep.main, SMALL + ["--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--resume" in err and "other inputs" in err
    assert "(x_mm: '1,2' there, '2:12:2' now)" in err
    assert {p.name: p.read_bytes() for p in cp.folder.iterdir()} == before
    assert not out.exists()


@pytest.mark.parametrize("args, needle", [(["--chunk-size", "0"], "--chunk-size 0 is not allowed"),
                                          (["--dask", "local:0"], "N must be a whole number"),
                                          (["--dask", "mpi://x"], "is not allowed: give local, local:N")])
def test_bad_chunk_or_dask_value_is_one_line(args, needle, tmp_path, capsys):
    code = run_in_process(sweep.PROG, sweep.main, SMALL + args + ["--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and needle in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


MAP = ["--tune", "--x-mm", "0:23:1", "--y-mm", "1:23:1", "--format", "csv", "--chunk-size", "16"]


@pytest.mark.slow
def test_sigkill_mid_sweep_then_resume_gives_the_uninterrupted_bytes(tmp_path):
    ref = tmp_path / "ref"
    assert sweep.main(MAP + ["--out", str(ref)]) == 0
    out = tmp_path / "map"
    chunks = checkpoint_folder(out)
    p = subprocess.Popen([sys.executable, "-m", "beetleleg_gen.sweep", *MAP, "--out", str(out)], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list(chunks.glob("chunk-*.pkl"))) < 6 and p.poll() is None:
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    done_at_kill = len(list(chunks.glob("chunk-*.pkl")))
    assert p.returncode == -signal.SIGKILL and 6 <= done_at_kill < 2 * 23 * 24 // 16
    assert not out.exists()                                  # nothing that looks complete
    r = subprocess.run([sys.executable, "-m", "beetleleg_gen.sweep", *MAP, "--out", str(out), "--resume"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    loaded = int(r.stdout.split(" loaded from checkpoints")[0].rsplit(", ", 1)[1])
    assert loaded >= done_at_kill
    assert _files(out) == _files(ref)
    assert not chunks.exists()
    assert [n for n in os.listdir(tmp_path) if n.startswith(".map")] == []    # temporary folder and lock gone


@pytest.mark.slow
def test_sigint_keeps_the_checkpoints_and_exits_130(tmp_path):
    out = tmp_path / "map"
    chunks = checkpoint_folder(out)
    p = subprocess.Popen([sys.executable, "-m", "beetleleg_gen.sweep", *MAP, "--out", str(out)], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list(chunks.glob("chunk-*.pkl"))) < 3 and p.poll() is None:
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and err.strip().splitlines() == ["python -m beetleleg_gen.sweep: interrupted (SIGINT)"]
    assert not out.exists() and len(list(chunks.glob("chunk-*.pkl"))) >= 3

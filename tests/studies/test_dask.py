"""Sweeps on a real Dask LocalCluster (worker processes): the bytes of a local run; no scheduler: one line."""

from __future__ import annotations

import socket

import numba
import pytest

from beetleleg_gen import sweep
from beetleleg_gen.cli import run_cli as run_in_process
from tests.helpers import run_cli

CASES = ["--model", "two-link", "--model", "three-link", "--x-mm", "4:12:2", "--y-mm", "6:10:2",
         "--torque", "1300,1500", "--friction", "10,40", "--tune", "--format", "csv,json"]


def _files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_local_cluster_of_processes_gives_the_local_bytes(tmp_path):
    n = numba.get_num_threads()
    local = tmp_path / "local"
    assert sweep.main(CASES + ["--out", str(local)]) == 0
    numba.set_num_threads(n)
    r = run_cli("-m", "beetleleg_gen.sweep", *CASES, "--out", str(tmp_path / "dask"), "--dask", "local:2",
                "--chunk-size", "5")
    assert r.returncode == 0, r.stderr
    assert "Dask local:2: 2 worker(s)" in r.stdout        # worker processes of a LocalCluster, not threads
    assert _files(tmp_path / "dask") == _files(local)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_address_with_no_scheduler_is_one_line_and_writes_nothing(tmp_path, capsys):
    addr = f"tcp://127.0.0.1:{_free_port()}"
    code = run_in_process(sweep.PROG, sweep.main, CASES + ["--out", str(tmp_path / "o"), "--dask", addr,
                                                           "--dask-timeout", "1"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and f"--dask '{addr}': no Dask scheduler answered" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_ctrl_c_to_the_process_group_is_one_line_and_exit_130(tmp_path):
    """A terminal's Ctrl-C reaches the workers too: they ignore it, the sweep prints its one line."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from beetleleg_gen.checkpoint import checkpoint_folder
    from tests.helpers import ROOT

    out = tmp_path / "map"
    p = subprocess.Popen([sys.executable, "-m", "beetleleg_gen.sweep", "--tune", "--x-mm", "0:23:0.5", "--y-mm",
                          "0.5:23:0.5", "--format", "csv", "--dask", "local:2", "--chunk-size", "32", "--out",
                          str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not list(checkpoint_folder(out).glob("chunk-*")) and p.poll() is None:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and err.splitlines() == ["python -m beetleleg_gen.sweep: interrupted (SIGINT)"]
    assert not out.exists()

"""``simulate --trajectory PATH`` in a real process: what it writes, follows and refuses."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest

from tests.helpers import ROOT, run_cli

RUN = ("-m", "beetleleg_gen.simulate", "--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400")


def _refused(r, needle):
    lines = r.stderr.splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr, r.stderr


def test_a_new_trajectory_file_gets_the_umasks_mode_and_an_old_one_keeps_its_own(tmp_path):
    def run(path):
        return subprocess.run([sys.executable, *RUN, "--trajectory", str(path)], capture_output=True, text=True,
                              cwd=ROOT, preexec_fn=lambda: os.umask(0o022), timeout=600)

    assert run(tmp_path / "new.csv").returncode == 0
    assert stat.S_IMODE((tmp_path / "new.csv").stat().st_mode) == 0o644
    old = tmp_path / "old.csv"
    old.write_text("before")
    old.chmod(0o640)
    assert run(old).returncode == 0
    assert stat.S_IMODE(old.stat().st_mode) == 0o640 and old.read_text().startswith("t_ms,")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.csv", "old.csv"]


def test_a_link_to_a_regular_file_is_written_through(tmp_path):
    (tmp_path / "real.csv").write_text("before")
    (tmp_path / "link.csv").symlink_to("real.csv")
    r = run_cli(*RUN, "--trajectory", str(tmp_path / "link.csv"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "link.csv").is_symlink() and (tmp_path / "real.csv").read_text().startswith("t_ms,")


def test_a_fifo_or_a_device_node_is_refused_and_left_in_place(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    (tmp_path / "to_fifo").symlink_to("fifo")
    nodes = [fifo, tmp_path / "to_fifo"]
    try:
        os.mknod(tmp_path / "null", 0o666 | stat.S_IFCHR, os.makedev(1, 3))     # like /dev/null
        nodes.append(tmp_path / "null")
    except OSError:                                                           # not root, or no CAP_MKNOD
        pass
    for node in nodes:
        _refused(run_cli(*RUN, "--trajectory", str(node)), f"argument --trajectory: {str(node)!r}")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and (tmp_path / "to_fifo").is_symlink()
    if len(nodes) == 3:
        assert stat.S_ISCHR(os.lstat(tmp_path / "null").st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(n.name for n in nodes)


@pytest.mark.parametrize("path,needle", [
    ("", "argument --trajectory: '' is empty: give a file path"),
    ("/proc/beetleleg_t.csv", "cannot write trajectory '/proc/beetleleg_t.csv': "),   # a folder we may not write in
], ids=["empty", "read-only folder"])
def test_an_empty_or_unwritable_trajectory_path_is_one_line_and_exit_2(path, needle):
    _refused(run_cli(*RUN, "--trajectory", path), needle)

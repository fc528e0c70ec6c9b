"""``--out`` folders of sweep, audit and forensics in real processes: whose they are, one writer at a
time, and SIGINT / SIGTERM at any moment of a sweep (exit 130 / 143, one line, nothing left behind)."""

from __future__ import annotations

import hashlib
import json
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.helpers import ROOT, run_cli

SWEEP = ("-m", "beetleleg_gen.sweep")
SMALL = ("--model", "two-link", "--x-mm", "6", "--y-mm", "8", "--torque", "1400", "--format", "csv")


def _snapshot(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _leftovers(target: Path) -> list[str]:
    """Hidden temporary folders and lock files of ``target`` beside it -- not its checkpoint folder
    ``.NAME.chunks``, kept after an interrupt for ``--resume`` (:func:`_checkpoints_whole` checks it)."""
    return sorted(p.name for p in target.parent.iterdir()
                  if p.name.startswith(f".{target.name}.") and p.name != f".{target.name}.chunks")


def _checkpoints_whole(target: Path) -> bool:
    """The checkpoint folder beside ``target``, if any, holds its inputs and whole chunks, nothing half-written."""
    cp = target.parent / f".{target.name}.chunks"
    return not cp.exists() or all(re.fullmatch(r"chunk-\d{4}-\d{5}\.pkl|inputs\.json", p.name) for p in cp.iterdir())


@pytest.fixture
def sweep_result(tmp_path):
    out = tmp_path / "result"
    r = run_cli(*SWEEP, *SMALL, "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize("tool,extra", [("audit", []), ("forensics", ["--budget", "1"])])
def test_another_tool_does_not_replace_a_sweep_result(sweep_result, tool, extra):
    before = _snapshot(sweep_result)
    r = run_cli("-m", f"beetleleg_gen.{tool}", *extra, "--out", str(sweep_result))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert f"holds the output of beetleleg_gen.sweep (its manifest.json), not of beetleleg_gen.{tool}" in r.stderr
    assert _snapshot(sweep_result) == before and _leftovers(sweep_result) == []


def test_a_users_file_in_a_previous_result_stops_the_next_run(sweep_result):
    (sweep_result / "notes.md").write_text("my notes\n")
    before = _snapshot(sweep_result)
    r = run_cli(*SWEEP, *SMALL, "--out", str(sweep_result))
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "holds 'notes.md', which beetleleg_gen.sweep did not write there" in r.stderr
    assert _snapshot(sweep_result) == before and _leftovers(sweep_result) == []
    (sweep_result / "notes.md").unlink()
    assert run_cli(*SWEEP, *SMALL, "--out", str(sweep_result)).returncode == 0     # its own output: replaced


HOLD = textwrap.dedent("""
    import sys
    from beetleleg_gen.output import OutputFolder
    with OutputFolder(sys.argv[1], tool="beetleleg_gen.sweep") as out:
        out.write_text("first.csv", "first\\n")
        print("writing", flush=True)
        sys.stdin.readline()
        out.commit({})
""")


def test_a_second_sweep_into_the_same_folder_is_refused_while_the_first_writes(tmp_path):
    out = tmp_path / "shared"
    first = subprocess.Popen([sys.executable, "-c", HOLD, str(out)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             text=True, cwd=ROOT)
    try:
        assert first.stdout.readline() == "writing\n"
        r = run_cli(*SWEEP, *SMALL, "--out", str(out))
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
        assert (f"--out {str(out)!r} is being written by another run (pid {first.pid}); wait or choose another "
                "folder") in r.stderr
    finally:
        first.communicate("\n", timeout=60)
    assert first.returncode == 0
    assert sorted(p.name for p in out.iterdir()) == ["first.csv", "manifest.json"] and _leftovers(out) == []


# -- signals -------------------------------------------------------------------------------------

def _handlers_ready(proc, timeout=2.0):
    """Wait until ``proc`` catches SIGTERM: our handlers are in place, Python's own start-up is over
    (a signal before that is Python's business). At most ``timeout`` seconds."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end and proc.poll() is None:
        try:
            status = Path(f"/proc/{proc.pid}/status").read_text()
        except OSError:
            return
        caught = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigCgt:")), 16)
        if caught >> (signal.SIGTERM - 1) & 1:
            return
        time.sleep(0.005)


def _writing(target: Path, timeout=60.0):
    """Wait until the sweep has begun to write files into its temporary folder."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if any(p.is_dir() and any(p.iterdir()) for p in target.parent.glob(f".{target.name}.tmp-*")):
            return
        time.sleep(0.005)


def _interrupt(target: Path, sig, delay):
    proc = subprocess.Popen([sys.executable, *SWEEP, "--quick", "--out", str(target)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _handlers_ready(proc)
    if delay == "writing":
        _writing(target)
    else:
        time.sleep(delay)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


DELAYS = [0.0, 0.05, 0.2, 0.5, 1.0, "writing"]


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_at_any_moment_of_a_sweep_leaves_nothing_and_exits_128_plus_its_number(tmp_path, sig):
    for delay in DELAYS:
        target = tmp_path / f"out_{delay}"
        code, err = _interrupt(target, sig, delay)
        assert (code, err) == (128 + sig, f"python -m beetleleg_gen.sweep: interrupted ({sig.name})\n"), delay
        assert not target.exists() and _leftovers(target) == [] and _checkpoints_whole(target), delay


@pytest.mark.slow
def test_an_interrupted_rerun_leaves_the_previous_result_as_it_was(tmp_path):
    target = tmp_path / "out"
    r = run_cli(*SWEEP, "--quick", "--out", str(target))
    assert r.returncode == 0, r.stderr
    before = _snapshot(target)
    assert json.loads((target / "manifest.json").read_text())["generator"] == "beetleleg_gen.sweep"
    for sig in (signal.SIGTERM, signal.SIGINT):
        code, err = _interrupt(target, sig, "writing")
        assert code == 128 + sig and err.count("\n") == 1 and "Traceback" not in err, err
        assert _snapshot(target) == before and _leftovers(target) == [] and _checkpoints_whole(target)

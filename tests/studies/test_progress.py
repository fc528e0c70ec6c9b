"""Progress bars (tqdm) on the long commands: on stderr only, quiet unless stderr is a terminal or --progress."""

from __future__ import annotations

import json
import re

import pytest

from tests.helpers import run_cli

SWEEP = ("-m", "beetleleg_gen.sweep", "--model", "two-link", "--x-mm", "4:10:1", "--y-mm", "6:9:1",
         "--tune", "--format", "csv")


def _bars(stderr: str) -> list[str]:
    return [part for part in stderr.replace("\r", "\n").splitlines() if "|" in part and "%" in part]


def test_sweep_progress_has_rate_and_eta_on_stderr(tmp_path):
    r = run_cli(*SWEEP, "--out", str(tmp_path / "p"), "--progress")
    assert r.returncode == 0, r.stderr
    bars = _bars(r.stderr)
    assert bars and bars[-1].startswith("tune two-link") and "100.0%" in bars[-1]
    m = re.search(r"\| (\d+)/(\d+) \[(\d\d:\d\d)<(\d\d:\d\d), +([\d.]+)(case/s|s/case)\]$", bars[-1])
    assert m and m.group(1) == m.group(2) and int(m.group(1)) > 20, bars[-1]     # count, elapsed<left, rate
    assert "|" not in r.stdout and "%" not in r.stdout


def test_sweep_is_quiet_when_stderr_is_not_a_terminal(tmp_path):
    r = run_cli(*SWEEP, "--out", str(tmp_path / "q"))
    assert r.returncode == 0, r.stderr
    assert _bars(r.stderr) == [] and r.stderr == ""


@pytest.mark.slow
def test_forensics_progress_never_enters_the_json_on_stdout():
    r = run_cli("-m", "beetleleg_gen.forensics", "--hypothesis", "best", "--budget", "8",
                "--case", "two-link,6,8,1450", "--progress")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)[0]["model"] == "two-link"
    bars = _bars(r.stderr)
    assert any(b.startswith("forensics: grid search") and "100.0%" in b for b in bars), bars
    assert any(b.startswith("forensics: refine, test, fit") and "6/6" in b for b in bars), bars

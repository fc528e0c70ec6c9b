"""The bench's package structure: what a fresh process imports, where the kernel interface is touched,
and that the first-run measurement is a real module -- never the timings.
"""

from __future__ import annotations

import json
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import beetleleg_gen.bench
from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.config import BENCH_MODELS
from beetleleg_gen.kernels import get_model

BENCH_DIR = Path(beetleleg_gen.bench.__file__).parent
SOURCES = sorted(BENCH_DIR.rglob("*.py"))
#: what only kernel_calls.py may say: a generated module's attributes, kernel names built from a mode,
#: numeric indices into out rows
INTERFACE = re.compile(r"\.module\b|\.kernel\(|\bSTOPS\b|\bOUT_FIELDS\b|\bTRAJ_COLUMNS\b|\bEVENT_MODE_INDEX\b"
                       r"|\bouts?\[[^\]]*\d|_deriv_\{|\"run_\{|\"run_batch_\{|eval_\{")


def _python(code: str) -> str:
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip().splitlines()[-1]


def test_no_module_of_the_bench_changes_sys_path():
    for path in SOURCES:
        assert "sys.path" not in path.read_text(encoding="utf-8"), path


def test_only_kernel_calls_touches_the_generated_kernel_interface():
    for path in SOURCES:
        if path.name == "kernel_calls.py":
            continue
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if not line.lstrip().startswith(">>>"):
                assert not INTERFACE.search(line), f"{path.name}:{i}: {line.strip()}"


def test_importing_the_package_imports_no_numpy_and_its_modules_no_sympy_or_scipy():
    names = [m.name for m in pkgutil.walk_packages([str(BENCH_DIR)], "beetleleg_gen.bench.")
             if not m.name.endswith("__main__")]
    loaded = json.loads(_python("import json, sys, beetleleg_gen.bench; "
                                "print(json.dumps('numpy' in sys.modules))"))
    assert loaded is False
    heavy = json.loads(_python(f"import importlib, json, sys\nfor n in {names!r}: importlib.import_module(n)\n"
                               "print(json.dumps([m for m in ('sympy', 'scipy') if m in sys.modules]))"))
    assert heavy == []


def test_first_run_is_a_module_run_with_python_m():
    bm = BENCH_MODELS[0]
    r = subprocess.run([sys.executable, "-m", "beetleleg_gen.bench.first_run", bm.name, bm.mode, "--batch"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(d) == {"t_start", "t_first_result", "import_s", "first_run_s", "first_batch_s", "llvm", "aot"}
    assert d["t_first_result"] >= d["t_start"] and d["first_batch_s"] is not None and d["llvm"] is None


def test_first_run_refuses_a_bad_command_line():
    r = subprocess.run([sys.executable, "-m", "beetleleg_gen.bench.first_run", "two-link"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "usage:" in r.stderr


@pytest.mark.parametrize("bm", BENCH_MODELS, ids=lambda bm: bm.name)
def test_kernel_calls_read_the_generated_layouts_by_name(bm):
    """What kernel_calls.py reads of the generated kernels, checked against their own declarations."""
    m = get_model(bm.name)
    mod = m.module
    assert all(mod.OUT_FIELDS[i] == name for name, i in kc.out_layout(m).items())
    s = kc.located_stops(m)
    assert m.interface.event_mode(s) == "located"
    cons = kc.stop_constraints(m, kc.stop_limits(m, s))
    names = kc.reason_names(m)
    expected = [f"{c}_{side}" for c in mod.COORDINATES for side in ("min", "max")] + ["body_height"]
    assert [names[c.reason] for c in cons][:len(expected)] == expected
    # after the constraints: max_time, then the two failures (non_finite, singular_mass), and for a model with
    # a friction joint the stick-slip guard (slip_chatter); the foot's contact rows are inactive in the
    # bench's settings (foot_contact ignore) and left out
    assert m.interface.foot_contact(s)[0] == "ignore"
    tail = 4 if "slip_chatter" in names else 3
    assert [names[c.reason] for c in cons] == [r for r in names[1:-tail] if not r.startswith("foot_")]
    assert list(names[-tail:][:3]) == ["max_time", "non_finite", "singular_mass"]
    assert names[kc.max_time_reason(m)] == "max_time" and kc.max_time_reason(m) == len(names) - tail
    assert names[len(names) - tail + 1:][:2] == ("non_finite", "singular_mass")
    assert kc.run_kernel(m, bm.mode).mode == m.interface.mode_code(bm.mode) and kc.spec_file(m).is_file()

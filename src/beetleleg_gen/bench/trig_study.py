"""What a sin/cos or a batch path changes in the thesis study's results.

``python -m beetleleg_gen.bench.trig_study [--out DIR] [--trig libm|poly] [--lanes W] [--against DIR]
[--modules DIR] [-- SWEEP ARGS]`` renders the shipped models with ``CodegenConfig(trig=..., lane_width=W)``
(default ``--trig libm --lanes 0``: the C library's sin/cos, every batch on the scalar kernel -- the kernels
before the vectorisable trig became the default) into a temporary folder (the checked-in ``generated/`` is
left alone), registers them under their own names for this process only, runs the thesis study
(``python -m beetleleg_gen.sweep``, CSVs) and compares every row with the study of the checked-in kernels
(``tests/golden/sweep/``, which they reproduce byte for byte): ``--trig libm`` shows what the trig moves;
``--trig poly --lanes 0`` runs every batch through the scalar ``run_batch`` instead of the lane kernel, and
gives the same bytes. After ``--``, any other sweep's arguments (a tuned map, say) in place of the thesis
study, compared with the CSVs of ``--against`` (the same sweep run with the checked-in kernels) instead of
the goldens. ``--modules DIR`` keeps the rendered modules there, so that a second run times the sweep with
numba's cache warm. Per CSV and model, the largest absolute difference of every numeric column
(``time_ms``, ``xtravel_mm``, ``T2`` of the tuned rows, ``value`` of the summary grids, the trajectories'
columns ...; those that differ), and the rows whose stop reason or step count changed. It prints JSON (the
sweep's own lines go to stderr). Needs the derivation stage (sympy, jinja2).

Examples
--------
>>> compare_rows([{"model": "m", "time_ms": "1.0", "x": "2", "steps": "3"}],
...              [{"model": "m", "time_ms": "1.5", "x": "2", "steps": "3"}])
{'m': {'rows': 1, 'max_abs_diff': {'time_ms': 0.5}, 'changed_stop_or_steps': 0}}
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import sys
import tempfile
from pathlib import Path

from beetleleg_gen.bench.config import REPO

__all__ = ["GOLDEN_SWEEP", "variant_models", "compare_rows", "trig_study"]

#: the thesis study of the checked-in kernels, byte for byte (tests/studies/test_golden_outputs.py)
GOLDEN_SWEEP = REPO / "tests" / "golden" / "sweep"


def variant_models(out_dir: Path, models=("two-link", "three-link"), trig: str = "libm",
                   lane_width: int = 0) -> dict:
    """Render ``models`` with ``CodegenConfig(trig=trig, lane_width=lane_width)`` into ``out_dir`` and
    register them for this process; returns ``{name: module path}``."""
    from beetleleg_gen.derive.codegen import CodegenConfig, render_model
    from beetleleg_gen.derive.spec import load_spec, model_paths
    from beetleleg_gen.kernels import Model, load_module_file, register_model

    specs = {s.name: s for s in (load_spec(p) for p in model_paths())}
    paths = {}
    for name in models:
        spec = specs[name]
        path = Path(out_dir) / f"{spec.module_name}_{trig}{lane_width or ''}.py"
        src = render_model(spec, CodegenConfig(trig=trig, lane_width=lane_width))
        if not path.is_file() or path.read_text(encoding="utf-8") != src:     # unchanged: numba's cache holds
            path.write_text(src, encoding="utf-8")
        mod_name = f"beetleleg_gen_trig_study.{path.stem}"
        register_model(Model(name, load_module_file(path, mod_name)))
        paths[name] = str(path)
    return paths


def _float(text: str) -> float | None:
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def compare_rows(ours: list[dict], theirs: list[dict]) -> dict:
    """Per model: rows, the largest absolute difference of each numeric column that differs, and the rows
    whose ``stop_reason`` or ``steps`` differ (rows matched by position: both come from the same study)."""
    if len(ours) != len(theirs):
        raise ValueError(f"{len(ours)} rows against {len(theirs)}")
    out: dict = {}
    for a, b in zip(ours, theirs):
        m = out.setdefault(a.get("model", ""), {"rows": 0, "max_abs_diff": {}, "changed_stop_or_steps": 0})
        m["rows"] += 1
        for col in a:
            x, y = _float(a.get(col)), _float(b.get(col))
            if x is None or y is None or (math.isnan(x) and math.isnan(y)) or x == y:
                continue
            d = abs(x - y)
            m["max_abs_diff"][col] = max(m["max_abs_diff"].get(col, 0.0), d)
        if a.get("stop_reason") != b.get("stop_reason") or a.get("steps") != b.get("steps"):
            m["changed_stop_or_steps"] += 1
    return out


def _read(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def trig_study(out: Path | None = None, trig: str = "libm", lane_width: int = 0, sweep_args=(),
               against: Path | None = None, modules: Path | None = None) -> dict:
    """Run the thesis study (or the sweep of ``sweep_args``) with the kernels of
    ``CodegenConfig(trig=trig, lane_width=lane_width)``; its differences to the checked-in kernels' study
    (:data:`GOLDEN_SWEEP`, or the CSVs in ``against``), per CSV, and the sweep's log (its wall time, the
    compile excluded: the sweep warms its kernels first, but kernels it does not warm compile inside the
    study's time). ``modules``: the folder the variant modules are rendered into (kept, so that a second run
    loads them from numba's cache and times the study warm); default a temporary one."""
    from beetleleg_gen.sweep import main

    reference = Path(against) if against else GOLDEN_SWEEP
    with tempfile.TemporaryDirectory() as tmp:
        if modules:
            Path(modules).mkdir(parents=True, exist_ok=True)
        variant_models(Path(modules or tmp), trig=trig, lane_width=lane_width)
        target = Path(out) if out else Path(tmp) / "sweep"
        log = io.StringIO()
        with contextlib.redirect_stdout(log):
            status = main(["--out", str(target), "--format", "csv", *sweep_args])
        sys.stderr.write(log.getvalue())
        if status != 0:
            raise RuntimeError(f"the thesis study failed with the trig={trig!r}, lane_width={lane_width} kernels")
        report: dict = {"sweep_log": log.getvalue().strip().splitlines()}
        for golden in sorted(reference.glob("*.csv")):
            ours = target / golden.name
            report[golden.name] = {"bytes_equal": ours.read_bytes() == golden.read_bytes(),
                                   **compare_rows(_read(ours), _read(golden))}
    return report


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(prog="python -m beetleleg_gen.bench.trig_study")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--trig", choices=("libm", "poly"), default="libm")
    ap.add_argument("--lanes", type=int, default=0)
    ap.add_argument("--against", type=Path, default=None)
    ap.add_argument("--modules", type=Path, default=None)
    argv = sys.argv[1:]
    rest = argv[argv.index("--") + 1:] if "--" in argv else []
    a = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    print(json.dumps(trig_study(a.out, a.trig, a.lanes, rest, a.against, a.modules), indent=1))

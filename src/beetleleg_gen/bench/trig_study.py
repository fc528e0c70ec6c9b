"""What the opt-in sin/cos (``CodegenConfig(trig="poly")``) changes in the thesis study's results.

``python -m beetleleg_gen.bench.trig_study [--out DIR] [--lanes W]`` renders the shipped models with
``trig="poly"`` (and with ``--lanes``, ``lane_width=W``: the batch runs then go through
``run_batch_lanes``) into a temporary folder (the checked-in ``generated/`` is left alone), registers them
under their own names for this process only, runs the thesis study (``python -m beetleleg_gen.sweep``,
CSVs) and compares every row with the study of the default kernels (``tests/golden/sweep/``, which the
default output reproduces byte for byte): per CSV and model, the largest absolute difference of every
numeric column (``time_ms``, ``xtravel_mm``, ``T2`` of the tuned rows, ``value`` of the summary grids, the
trajectories' columns ...; those that differ), and the rows whose stop reason or step count changed. It
prints JSON (the sweep's own lines go to stderr). Needs the derivation stage (sympy, jinja2).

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

__all__ = ["GOLDEN_SWEEP", "poly_models", "compare_rows", "trig_study"]

#: the thesis study of the default kernels, byte for byte (tests/studies/test_golden_outputs.py)
GOLDEN_SWEEP = REPO / "tests" / "golden" / "sweep"


def poly_models(out_dir: Path, models=("two-link", "three-link"), lane_width: int = 0) -> dict:
    """Render ``models`` with ``trig="poly"`` (and ``lane_width``) into ``out_dir`` and register them for
    this process; returns ``{name: module path}``."""
    from beetleleg_gen.derive.codegen import CodegenConfig, render_model
    from beetleleg_gen.derive.spec import load_spec, model_paths
    from beetleleg_gen.kernels import Model, load_module_file, register_model

    specs = {s.name: s for s in (load_spec(p) for p in model_paths())}
    paths = {}
    for name in models:
        spec = specs[name]
        path = Path(out_dir) / f"{spec.module_name}_poly{lane_width or ''}.py"
        path.write_text(render_model(spec, CodegenConfig(trig="poly", lane_width=lane_width)), encoding="utf-8")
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


def trig_study(out: Path | None = None, lane_width: int = 0) -> dict:
    """Run the thesis study with the poly kernels; its differences to the default study, per CSV, and
    the study's wall time (``sweep_s``, the compile excluded: the sweep warms its kernels first)."""
    from beetleleg_gen.sweep import main

    with tempfile.TemporaryDirectory() as tmp:
        poly_models(Path(tmp), lane_width=lane_width)
        target = Path(out) if out else Path(tmp) / "sweep"
        log = io.StringIO()
        with contextlib.redirect_stdout(log):
            status = main(["--out", str(target), "--format", "csv"])
        sys.stderr.write(log.getvalue())
        if status != 0:
            raise RuntimeError("the thesis study failed with the poly kernels")
        report: dict = {"sweep_log": log.getvalue().strip().splitlines()}
        for golden in sorted(GOLDEN_SWEEP.glob("*.csv")):
            ours = target / golden.name
            report[golden.name] = {"bytes_equal": ours.read_bytes() == golden.read_bytes(),
                                   **compare_rows(_read(ours), _read(golden))}
    return report


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(prog="python -m beetleleg_gen.bench.trig_study")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--lanes", type=int, default=0)
    a = ap.parse_args()
    print(json.dumps(trig_study(a.out, a.lanes), indent=1))

"""``python -m beetleleg_gen.bench.cold_start [--repeats N]``: the first run with an empty numba cache, per
model, for the checked-in kernels (``trig="poly"`` with 8 lanes) and for the variants ``trig="libm"`` (no lane
kernel: the kernels before the vectorisable trig became the default) and ``trig="poly"`` without lanes.

Each measurement is a fresh interpreter with an empty ``NUMBA_CACHE_DIR`` running
:func:`beetleleg_gen.bench.first_run.first_run` (imports, one run: numba compiles ``run``) -- what a user
waits for -- and then, for a variant with lanes, the first call of ``run_batch_lanes`` (its own compile, paid
by the first batch, never by a single run). The variants' modules are rendered into a temporary folder and
registered under the model's name in the child. The variants are measured alternately, repeat by repeat,
so that the machine's load hits them alike. Prints JSON: per variant and model the medians and all values
(s).

Examples
--------
>>> [v for v, _ in VARIANTS]
['default', 'libm', 'poly-nolanes']
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from beetleleg_gen.bench.config import BENCH_MODELS

__all__ = ["VARIANTS", "render_variants", "cold_first_run", "cold_start"]

#: (name, CodegenConfig keywords or None for the checked-in module)
VARIANTS = (("default", None), ("libm", {"trig": "libm"}), ("poly-nolanes", {"trig": "poly", "lane_width": 0}))

_CHILD = """
import sys, time, json
t_start = time.monotonic()
import importlib.util
path, name, mode, lanes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
from beetleleg_gen.bench.first_run import first_run
if path:
    from beetleleg_gen.kernels import Model, load_module_file, register_model
    register_model(Model(name, load_module_file(path, "beetleleg_gen_cold." + name.replace("-", "_"))))
r = first_run(name, mode, False, False, t_start)
lanes_s = None
if lanes:
    import numpy as np
    from beetleleg_gen.bench import kernel_calls as kc
    from beetleleg_gen.bench.first_run import _rows
    from beetleleg_gen.kernels import get_model
    m = get_model(name)
    t_f = m.friction_default if mode == "locked" else float("inf")
    p = m.params()
    rows = _rows(4, m.initial_state(6.0, 8.0, p), p, m.torques(1450.0), t_f)
    go, _, _, _ = kc.lanes_call(kc.lanes_kernel(m, mode), kc.default_stops(m), kc.n_out(m), rows, 1e-4, 2.0,
                                kc.lane_width(m), 2)
    t0 = time.monotonic(); go(); lanes_s = time.monotonic() - t0
print(json.dumps({"first_result_s": r["t_first_result"] - t_start, "import_s": r["import_s"],
                  "first_run_s": r["first_run_s"], "first_lanes_batch_s": lanes_s}))
"""


def render_variants(out_dir: Path) -> dict:
    """``{(variant, model): module path or ""}`` (``""``: the checked-in module)."""
    from beetleleg_gen.derive.codegen import CodegenConfig, render_model
    from beetleleg_gen.derive.spec import load_spec, model_paths

    specs = {s.name: s for s in (load_spec(p) for p in model_paths())}
    paths = {}
    for variant, kw in VARIANTS:
        for bm in BENCH_MODELS:
            if kw is None:
                paths[variant, bm.name] = ""
                continue
            path = Path(out_dir) / f"{specs[bm.name].module_name}_{variant.replace('+', '_')}.py"
            path.write_text(render_model(specs[bm.name], CodegenConfig(**kw)), encoding="utf-8")
            paths[variant, bm.name] = str(path)
    return paths


def cold_first_run(path: str, bm, lanes: bool) -> dict:
    """One fresh process with an empty numba cache: its timings (s)."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        r = subprocess.run([sys.executable, "-c", _CHILD, path, bm.name, bm.mode, "1" if lanes else "0"],
                           capture_output=True, text=True, timeout=900, env=env)
        if r.returncode != 0:
            raise RuntimeError(r.stderr[-2000:])
        return json.loads(r.stdout.strip().splitlines()[-1])


def cold_start(repeats: int = 3) -> dict:
    """Every variant and model, ``repeats`` times alternately; medians and values."""
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        paths = render_variants(Path(tmp))
        got: dict = {}
        for _ in range(repeats):
            for bm in BENCH_MODELS:
                for variant, kw in VARIANTS:
                    lanes = kw is None or bool(kw.get("lane_width"))
                    r = cold_first_run(paths[variant, bm.name], bm, lanes)
                    for k, v in r.items():
                        if v is not None:
                            got.setdefault(variant, {}).setdefault(bm.name, {}).setdefault(k, []).append(v)
    out = {v: {m: {k: {"median": statistics.median(xs), "values": xs} for k, xs in d.items()}
               for m, d in per.items()} for v, per in got.items()}
    out["loadavg"] = os.getloadavg()
    out["wall_s"] = time.monotonic() - t0
    return out


if __name__ == "__main__":
    n = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 3
    print(json.dumps(cold_start(n), indent=1))

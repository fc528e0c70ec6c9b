"""The whole bench: the machine, the C build, every model's bench, the one-time costs, then the files.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from beetleleg_gen.bench.config import ATOL_PER_RTOL, ACCURACY_MM, BENCH_MODELS, H_REF_MS, T_MAX_S, Settings
from beetleleg_gen.bench.machine import loadavg, machine_info
from beetleleg_gen.bench.timing import CpuMeter, log

__all__ = ["run_bench"]


def _c_build(s: Settings, report: dict):
    """The C library (None with ``--no-c``); its build in the report, a note where it is missing."""
    from beetleleg_gen.bench.contenders.c_harness import build_c

    if not s.c:
        report["c_build"] = {"available": False, "skipped_because": "--no-c"}
        return None
    log("bench: compiling bench/leg_rk4.c")
    cbuild = build_c(s.build_dir, s.cc)
    report["c_build"] = cbuild.to_dict()
    if cbuild.lib is None:
        report["notes"].append(f"C rows skipped: {cbuild.reason}")
    return cbuild


def run_bench(out_dir: Path, s: Settings, progress=None) -> dict:
    """Run the whole bench; write ``bench.json`` and ``bench.txt`` in ``out_dir``; return the report.

    ``progress`` (a :class:`beetleleg_gen.progress.Progress`) draws a bar over the models benched.
    """
    from beetleleg_gen.progress import Progress

    from beetleleg_gen.bench.contenders.numba_kernels import numba_threads, set_numba_threads
    from beetleleg_gen.bench.model_bench import bench_model
    from beetleleg_gen.bench.one_time import explain_llvm, global_goals, one_time_costs
    from beetleleg_gen.bench.report import write_report

    t_start = time.monotonic()
    meter = CpuMeter()
    machine = machine_info(s.cc)
    report: dict = {"settings": {"quick": s.quick, "repeats": s.repeats, "min_time_s": s.min_time,
                                 "accuracy_mm": ACCURACY_MM, "h_list_ms": list(s.h_list_ms),
                                 "h_ref_ms": H_REF_MS, "rtol_list": list(s.rtol_list),
                                 "atol_per_rtol": ATOL_PER_RTOL, "t_max_s": T_MAX_S},
                    "machine": machine, "models": {}, "notes": []}
    cbuild = _c_build(s, report)
    with tempfile.TemporaryDirectory() as tmp:
        if s.lanes:
            from beetleleg_gen.bench.trig_study import variant_models

            log(f"bench: rendering the models with trig='poly', lane_width={s.lanes}")
            report["kernels"] = {"trig": "poly", "lane_width": s.lanes,
                                 "modules": variant_models(Path(tmp), [bm.name for bm in BENCH_MODELS], "poly",
                                                           s.lanes)}
        for bm in (progress or Progress(False)).iterate("bench: models", BENCH_MODELS):
            report["models"][bm.name] = bench_model(bm, s, cbuild)
    set_numba_threads(numba_threads())
    from beetleleg_gen.bench.trig import trig_report

    log("bench: the vectorisable sin/cos against mpmath")
    report["trig"] = trig_report(quick=s.quick)
    if s.one_time:
        log("bench: one-time costs (subprocesses)")
        report["one_time"] = one_time_costs(s.quick)
        global_goals(report)
        explain_llvm(report)
    machine["loadavg_end"] = loadavg()
    report["bench_wall_s"] = time.monotonic() - t_start
    machine["other_processes_cores_busy"] = meter.other_cores()
    report["all_accurate"] = all(r["all_accurate"] for r in report["models"].values())
    text = write_report(out_dir, report)
    print(text, end="")
    return report

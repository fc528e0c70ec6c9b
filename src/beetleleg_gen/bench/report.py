"""The bench's files: ``bench.json`` (every number, JSON-safe) and ``bench.txt`` (the table: machine, one
block per model, one-time costs, goals, notes).

Examples
--------
>>> fmt(None), fmt(float("nan")), fmt(1234.5, ".4g")
('-', '-', '1234')
>>> jsonable({"a": np.float64(1.5), "b": (np.int64(2), float("inf")), "c": float("nan")})
{'a': 1.5, 'b': [2, 'inf'], 'c': None}
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import textwrap
from pathlib import Path

import numpy as np

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.config import ACCURACY_MM, H_REF_MS, PRANGE_CHUNK
from beetleleg_gen.bench.summary import get_field, ratio

__all__ = ["fmt", "table", "jsonable", "write_report"]

#: the table's rows: (key, label); the runs set first, then the sweep set
_ROWS = {
    "runs": [("c", "C scalar (gcc -O3 -march=native)"), ("numba", "numba run, one call per case"),
             ("numba_batch_1thread_runs", "numba run_batch, 1 thread"),
             ("c_h0.1", "C scalar, h = 0.1 ms"), ("numba_h0.1", "numba run, h = 0.1 ms"),
             ("solve_ivp_RK45", "lambdify + solve_ivp RK45"), ("solve_ivp_DOP853", "lambdify + solve_ivp DOP853"),
             ("numpy_rk4", "numpy RK4 loop (Python)"), ("dopri5", "numba run_dopri5, one call per case")],
    "sweep": [("c_sweep", "C scalar"), ("numba_batch_1thread", "numba run_batch, 1 thread"),
              ("c_simd_1thread", "C lock-step SIMD, 1 thread"), ("c_simd_2thread", "C lock-step SIMD, 2 threads")],
}
_HEADER = (f"  {'contender':<34} {'cases':>5} {'h|rtol':>6} {'err mm':>7} {'us/run':>9} {'runs/s':>9} "
           f"{'steps/s':>9} {'xC steps':>8} {'xC runs':>8} {'spread':>6}")


def fmt(v, spec=".3g"):
    """A number for the table; ``-`` for a missing one."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return format(v, spec)


def table(report: dict) -> str:
    """The bench as text: machine, one block per model, one-time costs, goals, notes."""
    lines = _machine_lines(report)
    for name, r in report["models"].items():
        lines += _model_lines(name, r)
    lines += _one_time_lines(report.get("one_time") or {})
    lines += _goal_lines(report)
    allnotes = [(n, t) for n, r in report["models"].items() for t in r["notes"]] + \
        [("all", t) for t in report.get("notes", [])]
    if allnotes:
        lines += ["", "notes"]
        for n, t in allnotes:
            lines += textwrap.wrap(f"{n}: {t}", 112, initial_indent="  ", subsequent_indent="    ")
    lines.append(f"\nbench wall time {report.get('bench_wall_s', math.nan):.0f} s")
    return "\n".join(lines) + "\n"


def _machine_lines(report: dict) -> list[str]:
    m = report["machine"]
    v = m["versions"]
    return [f"machine: {m['cpu']} ({', '.join(m['simd'])}), {m['cores']} cores ({m['cores_usable']} usable), "
            f"load average {m['loadavg_start']} at start, {m.get('loadavg_end')} at end; other processes kept "
            f"{fmt(m.get('other_processes_cores_busy'), '.2f')} cores busy on average during the bench",
            f"         python {v['python']}, numba {v['numba']} (llvmlite {v['llvmlite']}), numpy {v['numpy']}, "
            f"scipy {v['scipy']}, sympy {v['sympy']}, {v['gcc']}",
            f"gate: every case's xtravel within {ACCURACY_MM:g} mm of the reference (RK4 at {H_REF_MS} ms) and "
            f"the "
            f"same stop reason; each contender at its cheapest accurate step h (ms) or rtol; "
            f"median of {report['settings']['repeats']} repeats (compiled contenders interleaved); "
            f"xC = ratio to scalar C on the same cases (the h = 0.1 ms rows: to C at 0.1 ms), paired by repeat; "
            f"spread = (max - min) / median"]


def _sweep_rows(con: dict) -> list[tuple[str, str]]:
    """The sweep set's rows: the fixed ones with the batch rows on more threads after the first two."""
    rows = _ROWS["sweep"]
    more = [(k, f"numba run_batch, {k.split('_')[2][:-6]} threads") for k in con
            if k.startswith("numba_batch_") and k.endswith("thread") and k != "numba_batch_1thread"]
    more += [(k, f"  same, parallel_chunksize({con[k]['chunksize']})") for k in con
             if k.startswith("numba_batch_") and "_chunk" in k]
    more += [(k, "  same, cases shuffled") for k in con
             if k.startswith("numba_batch_") and k.endswith("_shuffled")]
    more += [(k, f"numba run_batch_lanes, {k.split('_')[2][:-6]} thread(s)") for k in con
             if k.startswith("numba_lanes_") and not k.endswith("_h0.1")]
    at01 = [(k, label) for k, label in (("c_sweep_h0.1", "C scalar, h = 0.1 ms"),
                                        ("numba_batch_1thread_h0.1", "numba run_batch, 1 thread, h = 0.1 ms"),
                                        ("numba_lanes_1thread_h0.1", "numba run_batch_lanes, 1 thread, h = 0.1"),
                                        ("c_simd_1thread_h0.1", "C lock-step SIMD, 1 thread, h = 0.1 ms"))
            if k in con]
    dp = [(k, f"numba run_batch_dopri5, {k.split('_')[2][:-6]} thread(s)") for k in con
          if k.startswith("dopri5_batch_")]
    return rows[:2] + more + rows[2:] + at01 + dp


def _contender_row(key: str, label: str, e: dict, n_set: int) -> str:
    gate = e.get("gate") or {}
    err = max((gg["max_xtravel_error_mm"] for gg in gate.values()), default=None)
    adaptive = key.startswith(("solve_ivp", "dopri5"))
    setting = fmt(e.get("rtol"), ".0e") if adaptive else fmt(e.get("h_ms"), "g")
    tm = e.get("timing") or {}
    nc = e.get("cases") or (e.get("runs") if "runs" in e else n_set)
    steps = None if adaptive else e.get("steps_per_s")
    ok = "" if e.get("accurate") else "  INACCURATE"
    return (f"  {label:<34} {nc:>5} {setting:>6} {fmt(err, '.0e'):>7} "
            f"{fmt(e.get('us_per_run'), '.4g'):>9} {fmt(e.get('runs_per_s'), '.4g'):>9} "
            f"{fmt(steps, '.3g'):>9} {fmt(e.get('steps_ratio_to_c'), '.3f'):>8} "
            f"{fmt(e.get('runs_ratio_to_c'), '.3g'):>8} "
            f"{fmt(100 * tm['spread'] if tm else None, '.0f'):>5}%{ok}")


def _model_lines(name: str, r: dict) -> list[str]:
    """One model's block: what runs, a row per contender, the model's other measurements."""
    con = r["contenders"]
    lines = ["", f"{name}: {kc.run_name(r['mode'])} from rest until a stop fires; 'runs' set {r['cases']['runs']} "
                 f"cases "
                 f"one at a time, 'sweep' set {r['cases']['sweep']} cases in one call", _HEADER]
    for set_name in ("runs", "sweep"):
        rows = _ROWS["runs"]
        if set_name == "sweep":
            rows = _sweep_rows(con)
            lines.append(f"  -- sweep set ({r['cases']['sweep']} cases): batches")
        lines += [_contender_row(key, label, con[key], r["cases"][set_name]) for key, label in rows if con.get(key)]
    return lines + ["  " + e for e in _model_extra_lines(r)]


def _model_extra_lines(r: dict) -> list[str]:
    con = r["contenders"]
    extra = []
    busy = r.get("other_processes_cores_busy") or {}
    if busy:
        extra.append("other processes kept busy (cores, while timing): "
                     + ", ".join(f"{k} set {fmt(v, '.2f')}" for k, v in busy.items()))
    if r.get("parallel_speedup") is not None:
        extra.append(f"numba batch on {r['parallel_threads']} threads: {r['parallel_speedup']:.2f}x one thread "
                     f"(the cases taken from a shared counter; split in advance, in contiguous parts, they "
                     f"would allow at most "
                     f"{fmt(r.get('static_split_speedup_bound'), '.2f')}x; with parallel_chunksize("
                     f"{PRANGE_CHUNK}): {fmt(r.get('parallel_speedup_chunked'), '.2f')}x; cases shuffled: "
                     f"{fmt(r.get('parallel_speedup_shuffled'), '.2f')}x); "
                     f"bit-identical to one thread and to one call per case: {r.get('batch_bit_identical')}")
    if r.get("c_simd_parallel_speedup") is not None:
        extra.append(f"C lock-step on 2 threads: {r['c_simd_parallel_speedup']:.2f}x one thread; lane "
                     f"utilisation "
                     f"{get_field(con, 'c_simd_1thread', 'lane_utilisation'):.3f}")
    if r.get("c_simd_ratio_to_c") is not None:
        extra.append(f"C lock-step (the ceiling) on 1 thread: {r['c_simd_ratio_to_c']:.2f}x scalar C steps/s, "
                     f"on 2: {fmt(ratio(get_field(con, 'c_simd_2thread', 'steps_per_s'), get_field(con, 'c_sweep', 'steps_per_s')), '.2f')}x")
    if r.get("batch_ratio_to_c_simd_1thread") is not None:
        extra.append(f"numba batch / C lock-step SIMD: {r['batch_ratio_to_c_simd_1thread']:.2f} on 1 thread, "
                     f"{fmt(r.get('batch_ratio_to_c_simd_2thread'), '.2f')} on all")
    if r.get("lanes_1thread_ratio_to_c") is not None:
        code = r.get("lanes_stage_code") or {}
        extra.append(f"numba lanes: {r['lanes_1thread_ratio_to_c']:.2f}x scalar C on 1 thread, "
                     f"{fmt(r.get('lanes_all_threads_ratio_to_c'), '.2f')}x on all; "
                     f"{fmt(r.get('lanes_ratio_to_c_simd_1thread'), '.2f')} / "
                     f"{fmt(r.get('lanes_ratio_to_c_simd_2thread'), '.2f')} of the C lock-step; "
                     f"{fmt(r.get('lanes_ratio_to_batch_1thread'), '.2f')}x run_batch on 1 thread; "
                     f"at h = 0.1 ms (steps dominate) {fmt(r.get('lanes_1thread_ratio_to_c_at_0.1ms'), '.2f')}x "
                     f"scalar C, {fmt(r.get('lanes_ratio_to_c_simd_1thread_at_0.1ms'), '.2f')} of the C lock-step "
                     f"({fmt(r.get('c_simd_1thread_ratio_to_c_at_0.1ms'), '.2f')}x scalar C); "
                     f"bit-identical to run: {r.get('lanes_bit_identical')}; stage loop compiled to "
                     f"<{code.get('ir_vector_widths')} x double> ({code.get('packed_pd_zmm')} zmm, "
                     f"{code.get('packed_pd_ymm')} ymm packed-double instructions)")
    if r.get("tuning"):
        tu = r["tuning"]
        per = "; ".join(f"{t} thread{'s' if t > 1 else ''}: tune {tu['runs_per_s'][f'tune_{t}thread']:.3g}, tune_lanes "
                        f"{tu['runs_per_s'][f'tune_lanes_{t}thread']:.3g} runs/s ({tu[f'lanes_vs_tune_{t}thread']:.2f}x)"
                        for t in tu["threads"])
        extra.append(f"the tuner on the sweep set's {tu['positions']} positions ({tu['runs']} runs, h = {tu['h_ms']:g} "
                     f"ms, default TuneSettings): {per}; bit-identical: {tu['bit_identical']}")
    if r.get("dopri5_rtol") is not None:
        h_rk4 = fmt((r.get("h_ms") or {}).get("numba"), "g")
        extra.append(f"dopri5 at rtol {r['dopri5_rtol']:.0e} (atol {get_field(con, 'dopri5', 'atol'):.0e}; its loosest "
                     f"accurate) against RK4 at its cheapest accurate h = {h_rk4} ms, runs/s: {fmt(r.get('dopri5_vs_rk4_runs'), '.2f')}x one call per case, "
                     f"{fmt(r.get('dopri5_vs_rk4_sweep_1thread'), '.2f')}x on the sweep set (1 thread), "
                     f"{fmt(r.get('dopri5_vs_rk4_sweep_all_threads'), '.2f')}x (all threads); "
                     f"{fmt(r.get('dopri5_vs_solve_ivp_runs'), '.0f')}x lambdify + solve_ivp")
    if r.get("rhs_eval_ns"):
        rh = r["rhs_eval_ns"]
        extra.append(f"one right-hand side: numba {rh.get('numba_function')} {rh['numba']:.0f} ns, "
                     f"C {rh['c']:.0f} ns (paired ratio {rh['numba_over_c']:.2f})")
    ref = r["reference"]
    if "dop853_crosscheck" in ref:
        extra.append(f"reference: error estimate {ref['runs']['error_estimate_max_mm']:.0e} mm (runs), "
                     f"{ref['sweep']['error_estimate_max_mm']:.0e} mm (sweep); vs DOP853 rtol 1e-12 "
                     f"{ref['dop853_crosscheck']['max_xtravel_error_mm']:.0e} mm")
    return extra


def _one_time_lines(ot: dict) -> list[str]:
    if not ot:
        return []
    lines = ["", "one-time costs"]
    d = ot.get("derive") or {}
    lines.append("  python -m beetleleg_gen.derive --check (derive + render every model): "
                 + (f"{d['wall_s']:.1f} s (exit status {d['status']})" if "wall_s" in d else
                    f"skipped ({d.get('skipped_because')})"))
    lines.append(f"  python interpreter start alone: {fmt(ot.get('python_startup_s'), '.2f')} s")
    for name, dm in ot.get("models", {}).items():
        for kind in ("cold", "warm", "cold_aot"):
            e = dm.get(kind) or {}
            label = {"cold_aot": "cold numba cache, ahead-of-time run"}.get(kind, f"{kind} numba cache")
            if kind == "cold_aot" and "wait_before_first_result_s" in e and not e.get("aot"):
                label += " (not taken: JIT)"
            if "wait_before_first_result_s" in e:
                lines.append(f"  {name:<10} {label}: first result "
                             f"{e['wait_before_first_result_s']:.2f} s "
                             f"after launch (imports {e['import_s']:.2f} s, first run {e['first_run_s']:.2f} s"
                             + (f"; then first batch call {e['first_batch_s']:.2f} s" if e.get("first_batch_s")
                                is not None else "") + ")")
            elif e:
                lines.append(f"  {name:<10} {label}: {e.get('skipped_because') or e.get('error')}")
    return lines


def _goal_line(who: str, gname: str, gv: dict) -> str:
    state = ("met" if gv["met"] else ("not measured" if gv["met"] is None else f"MISSED ({gv['by']})"))
    return f"  {who:<10} {gname:<26} target {gv['target']!s:<5} value {fmt(gv['value'])}  {state}"


def _goal_lines(report: dict) -> list[str]:
    lines = ["", "goals (reported, never asserted)"]
    for name, r in report["models"].items():
        for gname, gv in r["goals"].items():
            if gname == "batch_vs_c_simd":
                lines.append(f"  {name:<10} {'numba batch / C SIMD':<26} stated: "
                             f"{fmt(gv['value_1thread'], '.2f')} (1 thread), "
                             f"{fmt(gv['value_all_threads'], '.2f')} (all)")
            else:
                lines.append(_goal_line(name, gname, gv))
    for gname, gv in (report.get("goals") or {}).items():
        lines.append(_goal_line("both", gname, gv))
    return lines


def jsonable(v):
    """``v`` with numpy scalars made Python ones, tuples lists, paths strings; NaN None, +-inf a string."""
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else (None if math.isnan(f) else str(f))
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.bool_,)):
        return bool(v)
    if isinstance(v, Path):
        return str(v)
    return v


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_report(out_dir: Path, report: dict) -> str:
    """Write ``bench.json`` and ``bench.txt`` into ``out_dir`` (created), each atomically; return the text."""
    text = table(report)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_atomic(out_dir / "bench.json", json.dumps(jsonable(report), indent=1, sort_keys=True,
                                                     allow_nan=False) + "\n")
    _write_atomic(out_dir / "bench.txt", text)
    return text

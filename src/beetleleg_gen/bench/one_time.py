"""One-time costs, measured in subprocesses: the derivation stage's render of every model, numba's first
compile (an empty cache: cold) and the wait of a second process before its first run (warm); the goals on
them and what the LLVM IR of the cold compile says.

Examples
--------
>>> median_process([{"wait_before_first_result_s": w} for w in (3.0, 1.0, 2.0)])["waits_s"]
[1.0, 2.0, 3.0]
>>> median_process([{"error": "boom"}])
{'error': 'boom'}
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

from beetleleg_gen.bench import kernel_calls as kc
from beetleleg_gen.bench.config import BENCH_MODELS, GOALS, REPO

__all__ = ["FIRST_RUN_MODULE", "first_run_process", "median_process", "one_time_costs", "global_goals",
           "explain_llvm"]

#: the module a fresh process runs for its first result (python -m)
FIRST_RUN_MODULE = "beetleleg_gen.bench.first_run"


def first_run_process(model: str, mode: str, cache_dir: str | None, batch: bool, llvm: bool = False,
                      aot: bool = False) -> dict:
    """Start ``python -m beetleleg_gen.bench.first_run`` (numba's cache in ``cache_dir``, None: the default;
    ``aot``: on the kernel single runs take) and time it from here: the wait before its first result and its
    parts."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = ([sys.executable, "-m", FIRST_RUN_MODULE, model, mode] + (["--batch"] if batch else [])
           + (["--llvm"] if llvm else []) + (["--aot"] if aot else []))
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        return {"error": " ".join(r.stderr.split())[-300:]}
    d = json.loads(r.stdout.strip().splitlines()[-1])
    return {"wait_before_first_result_s": d["t_first_result"] - t0, "interpreter_start_s": d["t_start"] - t0,
            "import_s": d["import_s"], "first_run_s": d["first_run_s"], "first_batch_s": d["first_batch_s"],
            "process_wall_s": wall, "aot": d.get("aot", False),
            **({"llvm_of_run_kernel": d["llvm"]} if d.get("llvm") else {})}


def median_process(runs: list[dict]) -> dict:
    """The median of several warm processes by their wait, with every wait listed."""
    ok = [r for r in runs if "wait_before_first_result_s" in r]
    if not ok:
        return runs[0]
    ok.sort(key=lambda r: r["wait_before_first_result_s"])
    return {**ok[(len(ok) - 1) // 2], "processes": len(runs),
            "waits_s": [r["wait_before_first_result_s"] for r in ok]}


def _derive_check(quick: bool) -> dict:
    """``python -m beetleleg_gen.derive --check``: every model rendered from its spec, timed."""
    if quick:
        return {"skipped_because": "--quick"}
    if not (REPO / "derive" / "__main__.py").is_file():
        return {"skipped_because": f"no derive/ in {REPO}"}
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "beetleleg_gen.derive", "--check"], capture_output=True, text=True,
                       cwd=REPO, timeout=900)
    return {"command": "python -m beetleleg_gen.derive --check", "wall_s": time.monotonic() - t0,
            "status": r.returncode, "output": (r.stdout + r.stderr).strip()[-300:],
            "note": "renders every model from its spec (sympy derivation, printing, jinja2) and "
                    "compares with generated/; make derive is this plus writing the files"}


def _first_runs(bm, quick: bool) -> dict:
    """A model's cold and warm first runs (``--quick``: one warm process on the default cache)."""
    d: dict = {}
    if quick:
        d["cold"] = {"skipped_because": "--quick"}
        d["warm"] = median_process([first_run_process(bm.name, bm.mode, None, batch=False)])
        d["warm"]["cache"] = "the default (generated/__pycache__)"
        return d
    with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as cache:
        d["cold"] = first_run_process(bm.name, bm.mode, cache, batch=True, llvm=True)
        d["warm"] = median_process([first_run_process(bm.name, bm.mode, cache, batch=True) for _ in range(3)])
        d["warm"]["cache"] = "the one the cold process filled"
    from beetleleg_gen.aot import aot_path
    from beetleleg_gen.kernels import get_model

    if aot_path(get_model(bm.name)).exists():
        with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as cache:
            d["cold_aot"] = first_run_process(bm.name, bm.mode, cache, batch=False, aot=True)
    else:
        d["cold_aot"] = {"skipped_because": "no ahead-of-time run kernel built (python -m beetleleg_gen.warm)"}
    return d


def one_time_costs(quick: bool) -> dict:
    """``make derive`` render time, numba's cold compile and a second process's warm start."""
    out: dict = {"python_startup_s": None, "derive": None, "models": {}}
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-c", "pass"], capture_output=True, timeout=60)
    out["python_startup_s"] = time.monotonic() - t0
    out["derive"] = _derive_check(quick)
    for bm in BENCH_MODELS:
        out["models"][bm.name] = _first_runs(bm, quick)
    return out


def global_goals(report: dict) -> None:
    """The goals on the one-time costs (the slowest model counts), and a note where one is missed."""
    ot = report.get("one_time") or {}
    goals = {}
    for name, kind in (("warm_second_process_s", "warm"), ("cold_first_run_s", "cold"),
                       ("cold_first_run_aot_s", "cold_aot")):
        vals = [e[kind]["wait_before_first_result_s"] for e in ot.get("models", {}).values()
                if "wait_before_first_result_s" in (e.get(kind) or {})]
        target = GOALS[name]
        if not vals:
            goals[name] = {"target": target, "value": None, "met": None}
            continue
        v = max(vals)
        met = v < target
        goals[name] = {"target": target, "value": v, "met": met,
                       "by": None if met else f"{100 * (v / target - 1):.0f}% over {target:g}"}
    report["goals"] = goals
    notes = report.setdefault("notes", [])
    for name, gv in goals.items():
        if gv["met"] is not False:
            continue
        notes.append(_missed_note(report, name, gv))


def _missed_note(report: dict, name: str, gv: dict) -> str:
    """Where the wait of the slowest model went: interpreter, imports, first run (and for a cold compile
    the copies of the right-hand side the LLVM IR holds)."""
    from beetleleg_gen.kernels import get_model

    ot = report["one_time"]
    kind = "warm" if name.startswith("warm") else "cold"
    model, e = max(((k, m.get(kind) or {}) for k, m in ot["models"].items()),
                   key=lambda kv: kv[1].get("wait_before_first_result_s", 0))
    text = (f"goal {name} < {gv['target']:g} s missed by {gv['by']} ({model}): interpreter start "
            f"{e['interpreter_start_s']:.2f} s, imports (numpy, numba, the generated module) "
            f"{e['import_s']:.2f} s, first run {e['first_run_s']:.2f} s ")
    if kind == "warm":
        return text + "(loading the cached machine code of run from numba's cache)"
    text += "(numba type inference, lowering and LLVM optimisation of run and what it calls)"
    llvm = e.get("llvm_of_run_kernel") or {}
    r = report["models"].get(model) or {}
    n_trig = 2 * get_model(model).n      # one sin and one cos per joint angle in a right-hand side
    copies = {fn: v["sin_cos_calls"] / n_trig for fn, v in llvm.items() if v.get("sin_cos_calls")}
    if copies:
        text += ("; the compiled code holds about " + ", ".join(f"{c:.0f} copies of the right-hand "
                                                                f"side in {fn}" for fn, c in copies.items())
                 + f" (sin/cos calls / {n_trig}): each copy inlined at numba's IR level "
                   f"(inline='always') is type-inferred and lowered on its own")
    if r.get("mode") and e.get("first_batch_s") is not None:
        text += (f"; the first batch call then compiles {kc.batch_name(r['mode'])} in another "
                 f"{e['first_batch_s']:.2f} s")
    return text


def explain_llvm(report: dict) -> None:
    """What the LLVM IR of the cold compile says about run (calls left, allocations, reference counts)."""
    for name, dm in ((report.get("one_time") or {}).get("models") or {}).items():
        r = report["models"].get(name)
        llvm = (dm.get("cold") or {}).get("llvm_of_run_kernel")
        if r is None:
            continue
        run = kc.run_name(r["mode"])
        if not llvm:
            r["notes"].append(f"(run without --quick to read calls, allocations and reference counting of "
                              f"{run} "
                              f"from the LLVM IR of its cold compile)")
            continue
        parts = []
        fname = kc.RUN_FUNCTION
        for fn in [fname] + list((llvm.get(fname) or {}).get("calls_not_inlined", [])):
            e = llvm.get(fn) or {}
            parts.append(f"{fn}: calls {', '.join(e.get('calls_not_inlined') or []) or 'nothing of ours'}, "
                         f"{e.get('NRT_alloc')} array allocations, {e.get('NRT_incref')} reference-count "
                         f"increments and {e.get('NRT_decref')} decrements in its code, "
                         f"{e.get('sin_cos_calls')} sin/cos")
        r["notes"].append(f"LLVM IR of {run} (numba {report['machine']['versions']['numba']}, cold compile; "
                          f"the kernels listed as called are compiled out of line, the rest inlined): "
                          + "; ".join(parts))

"""``make bench``: the generated kernels against hand-written C and against what a user would write.

README: ``make bench`` (about a minute on 2 cores; ``--quick`` about 10 s) prints a table and writes
``out/bench/bench.json`` and ``bench.txt``: RK4 steps per second and runs per second of the generated
numba kernels, each as a ratio to a hand-written scalar C implementation of the same runs (``bench/``,
compiled with the machine's gcc at ``-O3 -march=native`` when the bench runs), to a lock-step SIMD +
OpenMP C variant, to sympy ``lambdify`` + ``scipy.integrate.solve_ivp`` and to a plain numpy RK4 loop;
the parallel speed-up of the batch kernels; and the one-time costs (``make derive``, numba's first
compile, the wait of a second process before its first run).

Equal work at equal accuracy
----------------------------
Every contender runs the same cases -- same model, initial positions, torques and stop constraints
-- and must first reproduce a converged reference: each case's xtravel within ``ACCURACY_MM``
(1e-5 mm) and the same stop reason. The reference is the generated RK4 kernel at h = 0.01 ms, whose
own error is estimated against h = 0.02 ms and cross-checked with ``solve_ivp`` DOP853 at rtol 1e-12
on the lambdified equations (a derivation path that does not go through our code generator). Each
contender then uses the cheapest setting meeting the accuracy: the largest fixed step of
``H_LIST_MS`` for the RK4 contenders, the loosest rtol of ``RTOL_LIST`` for ``solve_ivp`` (RK45 and
DOP853; the faster is the one compared). Rows at h = 0.1 ms (simulate's default) show the cost per
step where the steps, not the event location, dominate a run.

Two sets of cases per model:

``runs``
    12 thesis-like cases (body 4 and 8 mm forward, 8 and 12 mm up, three knee torques), run one at a
    time by every contender;
``sweep``
    a 12 x 12 position grid x 8 torques (about 1100 cases with a starting pose), run as a batch by the
    compiled contenders: the numba batch kernel on one thread and on all cores (also with
    ``numba.parallel_chunksize``), the scalar C run loop, the lock-step C on one thread and on two.

Timings are repeated (``--repeats``, default 5; each repeat at least ``--min-time`` seconds of work),
the compiled contenders of a set interleaved repeat by repeat so that a change of the machine's load
hits them alike; ratios to C are the median of the per-repeat ratios. The output gives medians,
spreads ((max - min) / median) and how busy other processes kept the cores. Goals are reported, never
asserted: where one is missed the output says by how much and what limits it (``notes``).

Examples
--------
>>> ACCURACY_MM, H_LIST_MS[0] > H_LIST_MS[-1]
(1e-05, True)
>>> accuracy_gate(np.array([1.0, 2.0]), np.array([1.0, 2.000004]), [1, 2], [1, 2])["accurate"]
True
>>> accuracy_gate(np.array([1.0, 2.0]), np.array([1.0, 2.00002]), [1, 2], [1, 2])["accurate"]
False
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, get_model

__all__ = ["ACCURACY_MM", "H_LIST_MS", "RTOL_LIST", "BENCH_MODELS", "Cases", "accuracy_gate", "build_c",
           "run_bench", "main"]

#: every contender must give each case's xtravel within this of the reference (mm)
ACCURACY_MM = 1e-5
#: fixed RK4 steps tried, largest first (ms): each RK4 contender uses the largest that is accurate
H_LIST_MS = (10.0, 5.0, 2.0, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02)
#: the reference step and the step its error is estimated from (ms)
H_REF_MS = 0.01
H_REF_CHECK_MS = 0.02
#: solve_ivp tolerances tried, loosest first; atol = ATOL_PER_RTOL * rtol
RTOL_LIST = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)
ATOL_PER_RTOL = 1e-3
SOLVE_IVP_METHODS = ("RK45", "DOP853")
#: a run that has not stopped by then ends with max_time (s), as simulate's default
T_MAX_S = 2.0
#: goals (reported, never asserted)
GOALS = {
    "numba_vs_c_steps": 0.85,          # generated kernel steps/s >= 0.85 x scalar C
    "numba_vs_solve_ivp_runs": 30.0,   # runs/s >= 30 x lambdify + solve_ivp
    "parallel_speedup": 1.6,           # batch on 2 cores >= 1.6 x one thread (and bit-identical)
    "warm_second_process_s": 1.0,      # a second process waits < 1 s before its first run
    "cold_first_run_s": 3.0,           # first run with an empty numba cache < 3 s
}

REPO = Path(__file__).resolve().parents[2]
C_DIR = REPO / "bench"
C_SOURCES = ("leg_rk4.c", "rk4_run.h", "two_link_rhs.h", "three_link_locked_rhs.h")
#: spec hashes the frozen C right-hand sides were transcribed from (a change is noted, not fatal:
#: the C is checked against the generated kernel numerically)
C_FROZEN_SPEC_SHA256 = {
    "two-link": "b9f0c4bc4a7d99f278c26d858fc5f3e97c80406db038f8dffcf3069e6f47466c",
    "three-link": "b5e253c076173faa31ad8f85c7db6b74a44e4062877358c640375d85087c080e",
}


@dataclass(frozen=True)
class BenchModel:
    """One benchmarked model and run mode (the thesis's: two-link free, three-link locked)."""

    name: str
    mode: str
    c_prefix: str
    torques_runs: tuple[float, ...]


BENCH_MODELS = (
    BenchModel("two-link", "free", "two_link", (1000.0, 1450.0, 2000.0)),
    BenchModel("three-link", "locked", "three_link_locked", (1000.0, 1400.0, 2000.0)),
)


# ---------------------------------------------------------------------------------------------------
# machine and timing
# ---------------------------------------------------------------------------------------------------

def _cmd_first_line(cmd) -> str | None:
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout or r.stderr).splitlines()[0].strip() if r.returncode == 0 and (r.stdout or r.stderr) else None


def machine_info(cc: str = "gcc") -> dict:
    """CPU model, cores, load and the versions that matter for the timings."""
    import numba
    import llvmlite

    cpu = None
    flags = set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and cpu is None:
                cpu = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    try:
        load = [float(v) for v in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        load = None
    versions = {"python": platform.python_version(), "numba": numba.__version__,
                "llvmlite": llvmlite.__version__, "numpy": np.__version__}
    for mod in ("scipy", "sympy"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    versions["gcc"] = _cmd_first_line([cc, "--version"])
    return {
        "cpu": cpu or platform.processor() or "unknown",
        "simd": sorted(f for f in flags if f in ("avx", "avx2", "fma", "avx512f")),
        "cores": os.cpu_count(),
        "cores_usable": affinity,
        "numba_threads": int(numba.config.NUMBA_NUM_THREADS),
        "loadavg_start": load,
        "platform": platform.platform(),
        "versions": versions,
    }


class CpuMeter:
    """How many cores other processes kept busy while we measured: the machine's busy CPU time
    (/proc/stat) minus this process's and its children's, over the wall time. ``None`` off Linux."""

    def __init__(self):
        self.start = self._sample()

    @staticmethod
    def _sample():
        try:
            f = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
        except (OSError, ValueError, IndexError):
            return None
        busy = (sum(f[:8]) - f[3] - f[4]) / os.sysconf("SC_CLK_TCK")   # all but idle and iowait
        t = os.times()
        return time.monotonic(), busy, t.user + t.system + t.children_user + t.children_system

    def other_cores(self) -> float | None:
        end = self._sample()
        if self.start is None or end is None or end[0] - self.start[0] <= 0:
            return None
        wall = end[0] - self.start[0]
        return max(0.0, ((end[1] - self.start[1]) - (end[2] - self.start[2])) / wall)


@dataclass
class Timing:
    """Seconds per call of a timed function: median and spread over repeats."""

    per_call_s: list[float]
    calls_per_repeat: int

    @property
    def median(self) -> float:
        return statistics.median(self.per_call_s)

    @property
    def spread(self) -> float:
        """(max - min) / median over the repeats."""
        return (max(self.per_call_s) - min(self.per_call_s)) / self.median if self.median > 0 else math.nan

    def to_dict(self) -> dict:
        return {"median_s": self.median, "min_s": min(self.per_call_s), "max_s": max(self.per_call_s),
                "spread": self.spread, "repeats": len(self.per_call_s), "calls_per_repeat": self.calls_per_repeat}


def time_call(fn, repeats: int, min_time: float) -> Timing:
    """Time ``fn()``: calibrate calls per repeat so that one repeat takes >= min_time, then repeat."""
    t0 = time.perf_counter()
    fn()
    once = time.perf_counter() - t0
    calls = max(1, int(math.ceil(min_time / max(once, 1e-9))))
    per = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        per.append((time.perf_counter() - t0) / calls)
    return Timing(per, calls)


# ---------------------------------------------------------------------------------------------------
# cases, reference and the accuracy gate
# ---------------------------------------------------------------------------------------------------

@dataclass
class Cases:
    """Kernel inputs of many runs of one model, one row per run (cgs)."""

    x_mm: np.ndarray
    y_mm: np.ndarray
    T2: np.ndarray
    y0s: np.ndarray
    ps: np.ndarray
    taus: np.ndarray
    t_fs: np.ndarray

    def __len__(self) -> int:
        return len(self.T2)

    def label(self, i: int) -> str:
        return f"({self.x_mm[i]:g}, {self.y_mm[i]:g}) mm, T2 {self.T2[i]:g}"


def make_cases(model: Model, bm: BenchModel, xs, ys, torques) -> Cases:
    """Cases at every (x, y) with a starting pose, for every torque; torque outermost."""
    rows = []
    p = model.params()
    for T2 in torques:
        for x in xs:
            for y in ys:
                try:
                    y0 = model.initial_state(float(x), float(y), p)
                except InputError:
                    continue
                rows.append((float(x), float(y), float(T2), y0))
    t_f = model.friction_default if bm.mode == "locked" else math.inf
    return Cases(
        x_mm=np.array([r[0] for r in rows]), y_mm=np.array([r[1] for r in rows]),
        T2=np.array([r[2] for r in rows]),
        y0s=np.ascontiguousarray([r[3] for r in rows], dtype=float),
        ps=np.ascontiguousarray(np.tile(p, (len(rows), 1))),
        taus=np.ascontiguousarray([model.torques(r[2]) for r in rows], dtype=float),
        t_fs=np.full(len(rows), t_f))


def bench_cases(model: Model, bm: BenchModel, quick: bool) -> tuple[Cases, Cases]:
    """The ``runs`` cases (one at a time, every contender) and the ``sweep`` cases (batches)."""
    if quick:
        runs = make_cases(model, bm, [6.0], [8.0], bm.torques_runs[1:2])
        runs2 = make_cases(model, bm, [4.0], [12.0], bm.torques_runs[:1])
        runs = _concat(runs, runs2)
        sweep = make_cases(model, bm, np.linspace(3, 10, 6), np.linspace(6, 14, 6), [1100.0, 1800.0])
    else:
        runs = make_cases(model, bm, [4.0, 8.0], [8.0, 12.0], bm.torques_runs)
        sweep = make_cases(model, bm, np.linspace(2, 10, 12), np.linspace(6, 14, 12), np.linspace(1000, 2000, 8))
    return runs, sweep


def _concat(a: Cases, b: Cases) -> Cases:
    return Cases(*[np.concatenate([getattr(a, f), getattr(b, f)]) for f in
                   ("x_mm", "y_mm", "T2", "y0s", "ps", "taus", "t_fs")])


@dataclass
class Results:
    """What the gate compares: xtravel (mm), stop reason index and RK4 steps of each case."""

    xtravel_mm: np.ndarray
    reasons: np.ndarray
    steps: np.ndarray

    @classmethod
    def from_outs(cls, outs: np.ndarray) -> "Results":
        return cls((outs[:, 4] - outs[:, 2]) * 10.0, outs[:, 0].astype(int), outs[:, 6].astype(np.int64))


def accuracy_gate(ref_xtravel_mm, xtravel_mm, ref_reasons, reasons, tol_mm: float = ACCURACY_MM) -> dict:
    """Does a contender reproduce the reference? Every case's xtravel within ``tol_mm`` and the same
    stop reason.

    Returns
    -------
    dict
        ``accurate`` (bool), ``max_xtravel_error_mm``, ``worst_case`` (index), ``reason_mismatches``.
    """
    ref = np.asarray(ref_xtravel_mm, dtype=float)
    x = np.asarray(xtravel_mm, dtype=float)
    err = np.abs(x - ref)
    err = np.where(np.isfinite(err), err, np.inf)
    mism = int(np.sum(np.asarray(ref_reasons) != np.asarray(reasons)))
    worst = int(np.argmax(err)) if len(err) else -1
    emax = float(err.max()) if len(err) else 0.0
    return {"accurate": bool(emax <= tol_mm and mism == 0), "max_xtravel_error_mm": emax,
            "worst_case": worst, "reason_mismatches": mism}


# ---------------------------------------------------------------------------------------------------
# contender: the generated numba kernels
# ---------------------------------------------------------------------------------------------------

class NumbaRuns:
    """The generated ``run_<mode>`` one call per case, and ``run_batch_<mode>`` when generated."""

    def __init__(self, model: Model, mode: str):
        self.model = model
        self.mode = mode
        self.run = model.kernel(f"run_{mode}")
        self.batch = getattr(model.module, f"run_batch_{mode}", None)
        self.stops = np.array(model.module.STOPS, dtype=float)
        idx = getattr(model.module, "EVENT_MODE_INDEX", None)
        if idx is not None:
            self.stops[idx] = 0.0      # the stop located inside the step (what the C and the others do)
        self.traj = np.empty((0, len(model.module.TRAJ_COLUMNS)))
        self.n_out = len(model.module.OUT_FIELDS)

    def single(self, cases: Cases, h_s: float):
        """A function doing every case one call at a time (inputs prepared), and its outputs."""
        n = len(cases)
        y_ends = np.empty_like(cases.y0s)
        outs = np.empty((n, self.n_out))
        args = [(cases.y0s[i], cases.ps[i], cases.taus[i], float(cases.t_fs[i]), y_ends[i], outs[i])
                for i in range(n)]
        run, stops, traj = self.run, self.stops, self.traj

        def go():
            for y0, p, tau, t_f, y_end, out in args:
                run(y0, p, tau, t_f, stops, h_s, T_MAX_S, traj, y_end, out)
        return go, y_ends, outs

    def batched(self, cases: Cases, h_s: float):
        """A function doing every case in one batch call (numba prange), and its outputs."""
        y_ends = np.empty_like(cases.y0s)
        outs = np.empty((len(cases), self.n_out))
        batch, stops = self.batch, self.stops

        def go():
            batch(cases.y0s, cases.ps, cases.taus, cases.t_fs, stops, h_s, T_MAX_S, y_ends, outs)
        return go, y_ends, outs

    def results(self, cases: Cases, h_s: float) -> tuple[Results, np.ndarray]:
        go, y_ends, outs = self.batched(cases, h_s) if self.batch is not None else self.single(cases, h_s)
        go()
        return Results.from_outs(outs), outs

    def rhs_loop(self):
        """An njit loop of n right-hand sides (per-evaluation cost), each result feeding the next state.

        Uses the generated scalar core ``_deriv_<mode>`` (what the run loop inlines) when there is one,
        else the array form ``eval_<mode>``. Returns ``(loop, name)``; ``loop(n, y0, p, tau)``."""
        import numba

        deriv = getattr(self.model.module, f"_deriv_{self.mode}", None)
        if deriv is None:
            ev = self.model.kernel(f"eval_{self.mode}")

            @numba.njit
            def loop(n, y0, p, tau):
                y = y0.copy()
                dy = np.empty_like(y)
                aux = np.empty(3)
                acc = 0.0
                for _ in range(n):
                    ev(y, p, tau, dy, aux)
                    for i in range(y.shape[0]):
                        y[i] += 1e-9 * dy[i]
                    acc += aux[2]
                return acc
            return loop, f"eval_{self.mode}"
        ns, npar, nt = 2 * self.model.n, len(self.model.param_names), self.model.n
        u = ", ".join(f"u{i}" for i in range(ns))
        src = (f"def loop(n, y0, p, tau):\n"
               f"    P = ({''.join(f'p[{i}], ' for i in range(npar))})\n"
               f"    T = ({''.join(f'tau[{i}], ' for i in range(nt))})\n"
               f"    {u} = {', '.join(f'y0[{i}]' for i in range(ns))}\n"
               f"    acc = 0.0\n"
               f"    for _ in range(n):\n"
               f"        d, x = deriv({u}, P, T)\n"
               f"        {u} = {', '.join(f'u{i} + 1e-9 * d[{i}]' for i in range(ns))}\n"
               f"        acc += x[2]\n"
               f"    return acc\n")
        scope = {"deriv": deriv}
        exec(compile(src, f"<bench rhs loop {self.model.name}>", "exec"), scope)
        return numba.njit(scope["loop"]), f"_deriv_{self.mode}"


def set_numba_threads(n: int) -> None:
    import numba

    numba.set_num_threads(int(n))


# ---------------------------------------------------------------------------------------------------
# contender: hand-written C (bench/), scalar and lock-step SIMD
# ---------------------------------------------------------------------------------------------------

@dataclass
class CBuild:
    """The compiled C library, or why there is none."""

    lib: ctypes.CDLL | None
    path: str | None
    flags: dict
    compiled_now: bool = False
    compile_s: float = 0.0
    openmp: bool = False
    lanes: int = 0
    reason: str | None = None

    def to_dict(self) -> dict:
        return {"available": self.lib is not None, "library": self.path, "flags": self.flags,
                "compiled_now": self.compiled_now, "compile_s": self.compile_s, "openmp": self.openmp,
                "lanes": self.lanes, "skipped_because": self.reason}


BASE_FLAGS = ["-O3", "-march=native", "-fPIC", "-std=gnu11"]
LOCKSTEP_FLAGS = ["-fno-math-errno", "-fno-builtin-sin", "-fno-builtin-cos"]


def build_c(build_dir: Path, cc: str = "gcc", sources: Path = C_DIR) -> CBuild:
    """Compile bench/leg_rk4.c into ``build_dir`` (reused when sources, flags and compiler are unchanged).

    Never raises for a missing compiler or a failed build: the returned build has ``lib = None`` and
    ``reason`` says why, and the bench skips the C rows.
    """
    flags = {"scalar": BASE_FLAGS + ["-DLEG_PART_SCALAR"], "lockstep": BASE_FLAGS + ["-DLEG_PART_LOCKSTEP"]
             + LOCKSTEP_FLAGS, "link": ["-shared", "-lmvec", "-lm"]}
    if shutil.which(cc) is None:
        return CBuild(None, None, flags, reason=f"no C compiler {cc!r} on PATH")
    missing = [s for s in C_SOURCES if not (sources / s).is_file()]
    if missing:
        return CBuild(None, None, flags, reason=f"C sources missing in {sources}: {', '.join(missing)}")
    version = _cmd_first_line([cc, "--version"]) or cc

    def with_openmp(on: bool) -> tuple[dict, Path]:
        f = {k: list(v) for k, v in flags.items()}
        if on:
            f["lockstep"].append("-fopenmp")
            f["link"].insert(1, "-fopenmp")
        else:
            f["lockstep"].append("-fopenmp-simd")
        h = hashlib.sha256(json.dumps([version, f]).encode())
        for src in C_SOURCES:
            h.update((sources / src).read_bytes())
        return f, build_dir / f"libleg_rk4-{h.hexdigest()[:16]}.so"
    flags, lib_path = with_openmp(True)
    if not lib_path.is_file() and not _compiles(cc, ["-fopenmp"], build_dir):
        flags, lib_path = with_openmp(False)
    compiled_now = False
    t0 = time.perf_counter()
    if not lib_path.is_file():
        try:
            build_dir.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=build_dir) as tmp:
                # the two parts compile at the same time (two cores)
                objs = {part: Path(tmp) / f"{part}.o" for part in ("scalar", "lockstep")}
                src = str(sources / "leg_rk4.c")
                procs = {part: subprocess.Popen([cc, *flags[part], "-c", src, "-o", str(obj)],
                                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                         for part, obj in objs.items()}
                errs = {part: proc.communicate(timeout=300)[1] for part, proc in procs.items()}
                for part, proc in procs.items():
                    if proc.returncode != 0:
                        return CBuild(None, None, flags, reason=f"{cc} failed on leg_rk4.c ({part}): "
                                      + " ".join(errs[part].split())[:300])
                objs = [str(o) for o in objs.values()]
                so = Path(tmp) / "lib.so"
                r = subprocess.run([cc, *objs, "-o", str(so), *flags["link"]], capture_output=True, text=True,
                                   timeout=300)
                if r.returncode != 0:
                    return CBuild(None, None, flags,
                                  reason=f"{cc} failed to link: " + " ".join(r.stderr.split())[:300])
                os.replace(so, lib_path)
            for old in build_dir.glob("libleg_rk4-*.so"):     # builds of older sources or flags
                if old != lib_path:
                    old.unlink(missing_ok=True)
            compiled_now = True
        except (OSError, subprocess.SubprocessError) as exc:
            return CBuild(None, None, flags, reason=f"building the C failed: {exc}")
    compile_s = time.perf_counter() - t0
    try:
        lib = ctypes.CDLL(str(lib_path))
    except OSError as exc:
        return CBuild(None, None, flags, reason=f"cannot load {lib_path}: {exc}")
    _declare(lib)
    return CBuild(lib, str(lib_path), flags, compiled_now, compile_s, bool(lib.leg_openmp()), int(lib.leg_lanes()))


def _compiles(cc: str, extra: list[str], build_dir: Path) -> bool:
    try:
        build_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=build_dir) as tmp:
            src = Path(tmp) / "t.c"
            src.write_text("#include <omp.h>\nint main(void){return omp_get_max_threads() > 0 ? 0 : 1;}\n")
            r = subprocess.run([cc, *extra, str(src), "-o", str(Path(tmp) / "t")], capture_output=True, timeout=60)
            return r.returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


_D = ctypes.POINTER(ctypes.c_double)


def _declare(lib) -> None:
    lib.leg_lanes.restype = ctypes.c_int
    lib.leg_openmp.restype = ctypes.c_int
    for bm in BENCH_MODELS:
        m = bm.c_prefix
        getattr(lib, f"{m}_rhs").argtypes = [_D] * 5
        getattr(lib, f"{m}_rhs").restype = None
        getattr(lib, f"{m}_rhs_loop").argtypes = [ctypes.c_long, _D, _D, _D]
        getattr(lib, f"{m}_rhs_loop").restype = ctypes.c_double
        run = [ctypes.c_long, _D, _D, _D, _D, _D, ctypes.c_double, ctypes.c_double, _D, _D]
        getattr(lib, f"{m}_run_many").argtypes = run
        getattr(lib, f"{m}_run_many").restype = None
        getattr(lib, f"{m}_run_lockstep").argtypes = run + [ctypes.c_int]
        getattr(lib, f"{m}_run_lockstep").restype = None


def _ptr(a: np.ndarray):
    assert a.dtype == np.float64 and a.flags.c_contiguous
    return a.ctypes.data_as(_D)


class CRuns:
    """The C run loops of one model through ctypes."""

    def __init__(self, build: CBuild, bm: BenchModel, stops: np.ndarray):
        self.lib = build.lib
        self.prefix = bm.c_prefix
        self.stops = np.ascontiguousarray(stops, dtype=float)

    def _fn(self, cases: Cases, h_s: float, kind: str, threads: int = 1):
        n = len(cases)
        y_ends = np.empty_like(cases.y0s)
        outs = np.zeros((n, 9))
        f = getattr(self.lib, f"{self.prefix}_{kind}")
        args = [n, _ptr(cases.y0s), _ptr(cases.ps), _ptr(cases.taus), _ptr(cases.t_fs), _ptr(self.stops),
                h_s, T_MAX_S, _ptr(y_ends), _ptr(outs)]
        if kind == "run_lockstep":
            args.append(int(threads))

        def go():
            f(*args)
        return go, y_ends, outs

    def scalar(self, cases: Cases, h_s: float):
        return self._fn(cases, h_s, "run_many")

    def lockstep(self, cases: Cases, h_s: float, threads: int):
        return self._fn(cases, h_s, "run_lockstep", threads)

    def rhs(self, y, p, tau):
        n = len(y)
        dy, aux = np.empty(n), np.empty(3)
        y, p, tau = (np.ascontiguousarray(a, dtype=float) for a in (y, p, tau))
        getattr(self.lib, f"{self.prefix}_rhs")(_ptr(y), _ptr(p), _ptr(tau), _ptr(dy), _ptr(aux))
        return dy, aux

    def rhs_loop(self, n, y0, p, tau) -> float:
        y0, p, tau = (np.ascontiguousarray(a, dtype=float) for a in (y0, p, tau))
        return getattr(self.lib, f"{self.prefix}_rhs_loop")(int(n), _ptr(y0), _ptr(p), _ptr(tau))


# ---------------------------------------------------------------------------------------------------
# contender: what a user would write -- sympy lambdify + numpy / scipy
# ---------------------------------------------------------------------------------------------------

class Lambdified:
    """The model's equations from sympy (derive/), lambdified to numpy, as a user would write them.

    ``rhs(y, p, tau)`` solves ``M qddot = tau - C - G`` with ``numpy.linalg.solve`` (joint 3's rate and
    acceleration zero when locked) and returns ``dy/dt`` and ``[hold torque, body x, body y]``.
    """

    def __init__(self, model: Model, mode: str):
        import sympy as sp

        if str(REPO) not in sys.path:
            sys.path.insert(0, str(REPO))
        from beetleleg_gen.derive.equations import EquationsOfMotion
        from beetleleg_gen.derive.spec import load_spec

        eom = EquationsOfMotion.from_spec(load_spec(REPO / model.module.SPEC_PATH))
        ch = eom.chain
        self.n = n = ch.n
        self.mode = mode
        args = [*ch.q, *ch.qd, *[prm.symbol for prm in ch.params], *eom.tau]
        bx, by = ch.body_position
        self._body = sp.lambdify(args, [bx, by], modules="numpy", cse=True)
        if mode == "free":
            self.free = list(range(n))
            self._M = sp.lambdify(args, eom.M, modules="numpy", cse=True)
            self._b = sp.lambdify(args, eom.forcing(), modules="numpy", cse=True)
            self._hold = None
        else:
            free, M_rr, b_r, M_jr, h_j = eom.locked_system()
            self.free = free
            self._M = sp.lambdify(args, M_rr, modules="numpy", cse=True)
            self._b = sp.lambdify(args, b_r, modules="numpy", cse=True)
            self._hold = sp.lambdify(args, [*M_jr, h_j], modules="numpy", cse=True)
        self.rate_idx = np.array([n + i for i in self.free])
        self.free_idx = np.array(self.free)

    def rhs(self, y, p, tau):
        a = (*y, *p, *tau)
        qdd = np.linalg.solve(self._M(*a), self._b(*a).ravel())
        dy = np.zeros(2 * self.n)
        dy[self.free_idx] = y[self.rate_idx]
        dy[self.rate_idx] = qdd
        bx, by = self._body(*a)
        hold = 0.0
        if self._hold is not None:
            c = self._hold(*a)
            hold = float(np.dot(c[:-1], qdd) + c[-1])
        return dy, np.array([hold, bx, by])

    def constraints(self, y, aux, stops, t_f):
        """Stop-constraint values in STOP_REASONS[1:] order (a run stops when one is <= 0)."""
        n = self.n
        g = [y[j] - stops[2 * j] if k == 0 else stops[2 * j + 1] - y[j] for j in range(n) for k in (0, 1)]
        g.append(aux[2] - stops[2 * n])
        if self._hold is not None:
            g += [t_f - aux[0], t_f + aux[0]]
        return np.array(g)

    # -- solve_ivp with events -------------------------------------------------------------------
    def solve_ivp_run(self, y0, p, tau, t_f, stops, method, rtol, atol, t_max=T_MAX_S):
        """One run with scipy's solve_ivp, a terminal event per finite stop constraint.

        Returns ``(xtravel_mm, reason, steps, nfev)``.
        """
        from scipy.integrate import solve_ivp

        n = self.n
        events, ids = [], []

        def terminal(ev, k):
            ev.terminal = True
            ev.direction = -1
            events.append(ev)
            ids.append(k)
        for j in range(n):
            if math.isfinite(stops[2 * j]):
                terminal(lambda t, y, j=j: y[j] - stops[2 * j], 2 * j)
            if math.isfinite(stops[2 * j + 1]):
                terminal(lambda t, y, j=j: stops[2 * j + 1] - y[j], 2 * j + 1)
        terminal(lambda t, y: self._body(*y, *p, *tau)[1] - stops[2 * n], 2 * n)
        if self._hold is not None:
            terminal(lambda t, y: t_f - self.rhs(y, p, tau)[1][0], 2 * n + 1)
            terminal(lambda t, y: t_f + self.rhs(y, p, tau)[1][0], 2 * n + 2)
        ncon = 2 * n + (3 if self._hold is not None else 1)

        def fun(t, y):
            return self.rhs(y, p, tau)[0]
        sol = solve_ivp(fun, (0.0, t_max), np.asarray(y0, dtype=float), method=method, rtol=rtol, atol=atol,
                        events=events)
        x0 = self._body(*y0, *p, *tau)[0]
        reason, t_end, y_end = ncon + 1, sol.t[-1], sol.y[:, -1]
        for e, k in enumerate(ids):
            if len(sol.t_events[e]) and sol.t_events[e][0] <= t_end:
                reason, t_end, y_end = k + 1, sol.t_events[e][0], sol.y_events[e][0]
        x1 = self._body(*y_end, *p, *tau)[0]
        return (x1 - x0) * 10.0, reason, len(sol.t) - 1, sol.nfev

    # -- a plain numpy RK4 loop -------------------------------------------------------------------
    def rk4_run(self, y0, p, tau, t_f, stops, h, t_max=T_MAX_S):
        """The generated run loop written in Python (RK4, k1 reuse, Illinois event location).

        Returns ``(xtravel_mm, reason, steps)``.
        """
        f, con = self.rhs, self.constraints

        def step(y, k1, hs):
            k2 = f(y + 0.5 * hs * k1, p, tau)[0]
            k3 = f(y + 0.5 * hs * k2, p, tau)[0]
            k4 = f(y + hs * k3, p, tau)[0]
            return y + hs / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

        def locate(k, y, k1, ga, gb):
            a, b, fa, fb, side = 0.0, h, ga, gb, 0
            for _ in range(200):
                if b - a <= 1e-14:
                    break
                c = (a * fb - b * fa) / (fb - fa)
                if not a < c < b:
                    c = 0.5 * (a + b)
                yc = step(y, k1, c)
                fc = con(yc, f(yc, p, tau)[1], stops, t_f)[k]
                if fc <= 0.0:
                    b, fb = c, fc
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = c, fc
                    if side == 1:
                        fb *= 0.5
                    side = 1
            return b

        y = np.array(y0, dtype=float)
        k1, aux = f(y, p, tau)
        g = con(y, aux, stops, t_f)
        x_start = aux[1]
        hit0 = np.flatnonzero(g <= 0.0)
        if len(hit0):
            return 0.0, int(hit0[0]) + 1, 0
        reason, steps = len(g) + 1, 0
        for s in range(int(math.ceil(t_max / h))):
            yn = step(y, k1, h)
            k1n, auxn = f(yn, p, tau)
            gn = con(yn, auxn, stops, t_f)
            fired = np.flatnonzero(gn <= 0.0)
            steps = s + 1
            if len(fired):
                best, hit = h, -1
                for c in fired:
                    tc = locate(int(c), y, k1, g[c], gn[c])
                    if hit < 0 or tc < best:
                        best, hit = tc, int(c)
                if best < h:
                    yn = step(y, k1, best)
                    auxn = f(yn, p, tau)[1]
                aux, reason = auxn, hit + 1
                break
            y, k1, g, aux = yn, k1n, gn, auxn
        return (aux[1] - x_start) * 10.0, reason, steps


# ---------------------------------------------------------------------------------------------------
# one-time costs (subprocesses)
# ---------------------------------------------------------------------------------------------------

_FIRST_RUN = r"""
import json, sys, time
t_start = time.monotonic()
import numpy as np
from beetleleg_gen.kernels import get_model
m = get_model(sys.argv[1])
mode = sys.argv[2]
run = m.kernel("run_" + mode)
t_f = m.friction_default if mode == "locked" else float("inf")
p = m.params()
y0 = m.initial_state(6.0, 8.0, p)
tau = m.torques(1450.0)
traj = np.empty((0, len(m.module.TRAJ_COLUMNS)))
y_end = np.empty(len(y0))
out = np.empty(len(m.module.OUT_FIELDS))
t_import = time.monotonic()
run(y0, p, tau, t_f, m.module.STOPS, 1e-4, 2.0, traj, y_end, out)
t_run = time.monotonic()
batch_s = None
b = getattr(m.module, "run_batch_" + mode, None)
if b is not None and sys.argv[3] == "batch":
    k = 4
    t0 = time.monotonic()
    b(np.tile(y0, (k, 1)), np.tile(p, (k, 1)), np.tile(tau, (k, 1)), np.full(k, t_f), m.module.STOPS, 1e-4, 2.0,
      np.empty((k, len(y0))), np.empty((k, len(out))))
    batch_s = time.monotonic() - t0
llvm = None
if len(sys.argv) > 4:
    import re

    def short(mangled):
        # _ZN13beetleleg_gen9generated8two_link12_locate_freeB3v13...: length-prefixed components
        if not mangled.startswith("_ZN13beetleleg_gen"):
            return None
        i, parts = 3, []
        while i < len(mangled) and mangled[i].isdigit():
            j = i
            while mangled[j].isdigit():
                j += 1
            n = int(mangled[i:j])
            parts.append(mangled[j:j + n])
            i = j + n
        return parts[-1] if len(parts) >= 4 else None
    ir = run.inspect_llvm(run.signatures[0])
    llvm = {}
    for block in ir.split("\ndefine ")[1:]:
        fn = short(re.match(r'[^@]*@"?([^"(\s]+)', block).group(1))
        if fn is None:
            continue
        calls = re.findall(r"call [^@]*@\"?([A-Za-z_][A-Za-z0-9_.]*)", block)
        llvm[fn] = {"NRT_incref": sum(c == "NRT_incref" for c in calls),
                    "NRT_decref": sum(c == "NRT_decref" for c in calls),
                    "NRT_alloc": sum(c.startswith("NRT_MemInfo_alloc") for c in calls),
                    "calls_not_inlined": sorted({short(c) for c in calls if short(c)}),
                    "sin_cos_calls": sum(c in ("llvm.sin.f64", "llvm.cos.f64") for c in calls)}
print(json.dumps({"t_start": t_start, "t_first_result": t_run, "import_s": t_import - t_start,
                  "first_run_s": t_run - t_import, "first_batch_s": batch_s, "llvm": llvm}))
"""


def _first_run_process(model: str, mode: str, cache_dir: str | None, batch: bool, llvm: bool = False) -> dict:
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    cmd = [sys.executable, "-c", _FIRST_RUN, model, mode, "batch" if batch else "-"] + (["llvm"] if llvm else [])
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        return {"error": " ".join(r.stderr.split())[-300:]}
    d = json.loads(r.stdout.strip().splitlines()[-1])
    return {"wait_before_first_result_s": d["t_first_result"] - t0, "interpreter_start_s": d["t_start"] - t0,
            "import_s": d["import_s"], "first_run_s": d["first_run_s"], "first_batch_s": d["first_batch_s"],
            "process_wall_s": wall, **({"llvm_of_run_kernel": d["llvm"]} if d.get("llvm") else {})}


def _median_process(runs: list[dict]) -> dict:
    """The median of several warm processes by their wait, with every wait listed."""
    ok = [r for r in runs if "wait_before_first_result_s" in r]
    if not ok:
        return runs[0]
    ok.sort(key=lambda r: r["wait_before_first_result_s"])
    return {**ok[(len(ok) - 1) // 2], "processes": len(runs),
            "waits_s": [r["wait_before_first_result_s"] for r in ok]}


def one_time_costs(quick: bool) -> dict:
    """``make derive`` render time, numba's cold compile and a second process's warm start."""
    out: dict = {"python_startup_s": None, "derive": None, "models": {}}
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-c", "pass"], capture_output=True, timeout=60)
    out["python_startup_s"] = time.monotonic() - t0
    if quick:
        out["derive"] = {"skipped_because": "--quick"}
    elif not (REPO / "derive" / "__main__.py").is_file():
        out["derive"] = {"skipped_because": f"no derive/ in {REPO}"}
    else:
        t0 = time.monotonic()
        r = subprocess.run([sys.executable, "-m", "beetleleg_gen.derive", "--check"], capture_output=True, text=True, cwd=REPO,
                           timeout=900)
        out["derive"] = {"command": "python -m beetleleg_gen.derive --check", "wall_s": time.monotonic() - t0,
                         "status": r.returncode, "output": (r.stdout + r.stderr).strip()[-300:],
                         "note": "renders every model from its spec (sympy derivation, printing, jinja2) and "
                                 "compares with generated/; make derive is this plus writing the files"}
    for bm in BENCH_MODELS:
        d: dict = {}
        if quick:
            d["cold"] = {"skipped_because": "--quick"}
            d["warm"] = _median_process([_first_run_process(bm.name, bm.mode, None, batch=False)])
            d["warm"]["cache"] = "the default (generated/__pycache__)"
        else:
            with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as cache:
                d["cold"] = _first_run_process(bm.name, bm.mode, cache, batch=True, llvm=True)
                d["warm"] = _median_process([_first_run_process(bm.name, bm.mode, cache, batch=True)
                                             for _ in range(3)])
                d["warm"]["cache"] = "the one the cold process filled"
        out["models"][bm.name] = d
    return out


# ---------------------------------------------------------------------------------------------------
# the bench of one model
# ---------------------------------------------------------------------------------------------------

@dataclass
class Settings:
    quick: bool = False
    repeats: int = 5
    min_time: float = 0.2
    threads: int = 0                  # 0: all numba threads
    c: bool = True
    cc: str = "gcc"
    build_dir: Path = field(default_factory=lambda: C_DIR / "build")
    h_list_ms: tuple = H_LIST_MS
    rtol_list: tuple = RTOL_LIST
    solve_ivp_methods: tuple = SOLVE_IVP_METHODS
    one_time: bool = True


_T0 = time.monotonic()


def _log(msg: str) -> None:
    print(f"[{time.monotonic() - _T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


def _choose_h(name: str, results_at, ref: dict, h_list_ms) -> dict:
    """The largest h (ms) of ``h_list_ms`` whose results pass the gate on every set of ``ref``.

    ``results_at(h_s, set_name)`` -> Results. Returns the choice, its gate per set, every try and the
    results at the chosen h."""
    tries, gates, keep = [], {}, {}
    for h_ms in h_list_ms:
        ok, gates, keep = True, {}, {}
        for set_name, r in ref.items():
            res = results_at(h_ms / 1000.0, set_name)
            gate = accuracy_gate(r.xtravel_mm, res.xtravel_mm, r.reasons, res.reasons)
            gates[set_name], keep[set_name] = gate, res
            ok &= gate["accurate"]
        tries.append({"h_ms": h_ms, "accurate": ok,
                      "max_xtravel_error_mm": {k: v["max_xtravel_error_mm"] for k, v in gates.items()}})
        if ok:
            return {"h_ms": h_ms, "gate": gates, "tries": tries, "results": keep}
    _log(f"bench: {name}: no step of {list(h_list_ms)} ms meets {ACCURACY_MM} mm")
    return {"h_ms": None, "gate": gates, "tries": tries, "results": keep}


def _entry(ch: dict, set_name: str, **extra) -> dict:
    """A fixed-step contender's part of bench.json before timing."""
    return {"set": set_name, "h_ms": ch["h_ms"], "accurate": ch["h_ms"] is not None, "gate": ch["gate"],
            "h_tries": ch["tries"], **extra}


def _rate(timing: Timing, runs: int, steps: int) -> dict:
    t = timing.median
    return {"runs_per_s": runs / t, "steps_per_s": steps / t, "us_per_run": 1e6 * t / runs,
            "ns_per_step": 1e9 * t / steps if steps else math.nan, "runs": runs, "steps": steps,
            "timing": timing.to_dict()}


def _paired(ta: Timing, tb: Timing, work_a: float = 1.0, work_b: float = 1.0) -> dict:
    """Throughput of a over b, repeat by repeat (the repeats were interleaved): median, min, max."""
    r = [(work_a / a) / (work_b / b) for a, b in zip(ta.per_call_s, tb.per_call_s)]
    return {"median": statistics.median(r), "min": min(r), "max": max(r)}


def _reference(model: Model, nb: NumbaRuns, lam, cases: dict, notes: list) -> tuple[dict, dict]:
    """Converged xtravel of every case: RK4 at H_REF_MS, its error estimated against H_REF_CHECK_MS
    (RK4 error ~ h^4, so err(h) ~ |x(2h) - x(h)| / 15) and cross-checked with DOP853 on the runs set."""
    ref, info = {}, {}
    for k, cs in cases.items():
        r_ref, _ = nb.results(cs, H_REF_MS / 1000.0)
        r_chk, _ = nb.results(cs, H_REF_CHECK_MS / 1000.0)
        ref[k] = r_ref
        est = np.abs(r_chk.xtravel_mm - r_ref.xtravel_mm) / 15.0
        info[k] = {"h_ms": H_REF_MS, "error_estimate_max_mm": float(est.max()),
                   "reason_mismatches_vs_check": int(np.sum(r_chk.reasons != r_ref.reasons)),
                   "stop_reasons": _count_reasons(model, r_ref.reasons),
                   "steps_at_h_ref_mean": float(r_ref.steps.mean())}
        if est.max() > ACCURACY_MM / 100:
            notes.append(f"the reference's error estimate on the {k} set is {est.max():.1e} mm, not far below "
                         f"the {ACCURACY_MM:g} mm gate")
    if lam is not None:
        rc = cases["runs"]
        d = [lam.solve_ivp_run(rc.y0s[i], rc.ps[i], rc.taus[i], rc.t_fs[i], nb.stops, "DOP853", 1e-12, 1e-14)
             for i in range(len(rc))]
        g = accuracy_gate(ref["runs"].xtravel_mm, [v[0] for v in d], ref["runs"].reasons, [v[1] for v in d],
                          tol_mm=ACCURACY_MM / 10)
        info["dop853_crosscheck"] = {"set": "runs", "rtol": 1e-12, "atol": 1e-14, **g}
        if not g["accurate"]:
            notes.append(f"reference and DOP853 (rtol 1e-12) differ by {g['max_xtravel_error_mm']:.2e} mm "
                         f"(> {ACCURACY_MM / 10:g}): the reference may not be converged")
    return ref, info


def bench_model(bm: BenchModel, s: Settings, cbuild: CBuild | None) -> dict:
    """Every contender on one model: gate, then time. Returns the model's part of bench.json."""
    model = get_model(bm.name)
    runs_c, sweep_c = bench_cases(model, bm, s.quick)
    cases = {"runs": runs_c, "sweep": sweep_c}
    nb = NumbaRuns(model, bm.mode)
    th = s.threads or _numba_threads()
    notes: list[str] = []
    con: dict = {}
    res: dict = {"mode": bm.mode, "run_kernel": f"run_{bm.mode}", "batch_kernel": f"run_batch_{bm.mode}",
                 "cases": {k: len(v) for k, v in cases.items()},
                 "runs_cases": [runs_c.label(i) for i in range(len(runs_c))],
                 "sweep_grid": {k: sorted(set(getattr(sweep_c, k).tolist())) for k in ("x_mm", "y_mm", "T2")},
                 "parallel_threads": th, "contenders": con, "notes": notes}
    if nb.batch is None:
        notes.append(f"run_batch_{bm.mode} is not in generated/{model.module.__name__.rsplit('.', 1)[-1]}.py yet: "
                     "the batch rows (numba batch, parallel speed-up) are skipped")
    lam = None
    try:
        lam = Lambdified(model, bm.mode)
    except ImportError as exc:
        notes.append(f"sympy, scipy or derive/ not importable ({exc}): the lambdify rows are skipped")

    _log(f"bench: {bm.name}: reference (RK4 h = {H_REF_MS} ms, checked at {H_REF_CHECK_MS} ms and with DOP853)")
    set_numba_threads(th)
    ref, res["reference"] = _reference(model, nb, lam, cases, notes)

    # -- gates: the cheapest accurate step of each fixed-step contender ------------------------------
    _log(f"bench: {bm.name}: gates")
    chn = _choose_h("numba", lambda h, k: _numba_results(nb, cases[k], h, one_at_a_time=k == "runs"), ref,
                    s.h_list_ms)
    con["numba"] = _entry(chn, "runs", how=f"run_{bm.mode} called once per case from Python")
    hn = chn["h_ms"]
    crun = chc = chs = None
    if cbuild is not None and cbuild.lib is not None:
        crun = CRuns(cbuild, bm, nb.stops)
        res["c_rhs_check"] = _check_c_rhs(crun, model, bm)
        if model.module.SPEC_SHA256 != C_FROZEN_SPEC_SHA256[bm.name]:
            notes.append(f"the spec of {bm.name} changed since the C was transcribed (SPEC_SHA256 differs); the C "
                         f"right-hand side agrees to {res['c_rhs_check']['max_rel_diff']:.1e} (relative)")
        if not res["c_rhs_check"]["agrees"]:
            notes.append("the frozen C right-hand side no longer agrees with the generated kernel: "
                         "re-transcribe bench/*_rhs.h (the C rows are still gated on xtravel)")

        def c_results(h, k):
            go, _, outs = crun.scalar(cases[k], h)
            go()
            return Results.from_outs(outs)

        def simd_results(h, k):
            go, _, outs = crun.lockstep(cases[k], h, 1)
            go()
            return Results.from_outs(outs)
        chc = _choose_h("c", c_results, ref, s.h_list_ms)
        con["c"] = _entry(chc, "runs", how="bench/leg_rk4.c run loop, all cases in one call")
        con["c_sweep"] = _entry(chc, "sweep", how="the same, on the sweep set")
        chs = _choose_h("c_simd", simd_results, {"sweep": ref["sweep"]}, s.h_list_ms)
    elif cbuild is not None:
        notes.append(f"C rows skipped: {cbuild.reason}")

    # -- timings of the compiled contenders, interleaved repeat by repeat ----------------------------
    _log(f"bench: {bm.name}: timing the compiled contenders")
    runs_fns, sweep_fns, work = {}, {}, {}
    if hn is not None:
        h = hn / 1000.0
        runs_fns["numba"] = nb.single(runs_c, h)[0]
        work["numba"] = (len(runs_c), int(chn["results"]["runs"].steps.sum()))
        if nb.batch is not None:
            con["numba_batch_1thread_runs"] = _entry(chn, "runs", threads=1,
                                                     how=f"run_batch_{bm.mode}, all cases in one call, 1 thread")
            runs_fns["numba_batch_1thread_runs"] = _threads(1, nb.batched(runs_c, h)[0])
            work["numba_batch_1thread_runs"] = work["numba"]
    if chc is not None and chc["h_ms"] is not None:
        hc = chc["h_ms"] / 1000.0
        runs_fns["c"] = crun.scalar(runs_c, hc)[0]
        work["c"] = (len(runs_c), int(chc["results"]["runs"].steps.sum()))
        sweep_fns["c_sweep"] = crun.scalar(sweep_c, hc)[0]
        work["c_sweep"] = (len(sweep_c), int(chc["results"]["sweep"].steps.sum()))
    # the simulate default step, where the steps dominate a run's cost (accurate: finer than the chosen h)
    h_def = 0.1
    if hn is not None and hn > h_def and crun is not None:
        out_n = nb.single(runs_c, h_def / 1000.0)
        out_n[0]()
        out_c = crun.scalar(runs_c, h_def / 1000.0)
        out_c[0]()
        for key, (go, _, outs), how in (("numba_h0.1", out_n, f"run_{bm.mode} at h = 0.1 ms (simulate's default)"),
                                        ("c_h0.1", out_c, "C at h = 0.1 ms")):
            r = Results.from_outs(outs)
            g = accuracy_gate(ref["runs"].xtravel_mm, r.xtravel_mm, ref["runs"].reasons, r.reasons)
            con[key] = {"set": "runs", "base": "c_h0.1", "h_ms": h_def, "accurate": g["accurate"],
                        "gate": {"runs": g}, "how": how}
            runs_fns[key] = go
            work[key] = (len(runs_c), int(r.steps.sum()))
    if nb.batch is not None and hn is not None:
        h = hn / 1000.0
        steps = int(chn["results"]["sweep"].steps.sum())
        for t_ in sorted({1, th}):
            key = f"numba_batch_{t_}thread"
            con[key] = _entry(chn, "sweep", threads=t_,
                              how=f"run_batch_{bm.mode}, prange over cases, {t_} thread(s)")
            sweep_fns[key] = _threads(t_, nb.batched(sweep_c, h)[0])
            work[key] = (len(sweep_c), steps)
        # numba splits a prange into one contiguous chunk per thread: the speed-up that split allows,
        # from the runs' step counts, and the batch with small chunks handed out dynamically instead
        if th > 1:
            st = chn["results"]["sweep"].steps
            res["static_split_speedup_bound"] = float(st.sum() / max(c.sum() for c in np.array_split(st, th)))
            # the same cases in a shuffled order: one contiguous chunk per thread is then balanced
            perm = np.random.default_rng(1992).permutation(len(sweep_c))
            res["shuffled_split_speedup_bound"] = float(st[perm].sum() / max(c.sum() for c in
                                                                             np.array_split(st[perm], th)))
            shuffled = _permuted(sweep_c, perm)
            key = f"numba_batch_{th}thread_shuffled"
            con[key] = _entry(chn, "sweep", threads=th, how=f"run_batch_{bm.mode}, {th} threads, the sweep's cases "
                                                           f"in a shuffled order")
            sweep_fns[key] = _threads(th, nb.batched(shuffled, h)[0])
            work[key] = (len(sweep_c), steps)
            if _chunksize_context(1) is not None:
                key = f"numba_batch_{th}thread_chunk{PRANGE_CHUNK}"
                con[key] = _entry(chn, "sweep", threads=th, chunksize=PRANGE_CHUNK,
                                  how=f"run_batch_{bm.mode}, {th} threads, "
                                      f"numba.parallel_chunksize({PRANGE_CHUNK})")
                sweep_fns[key] = _threads(th, _chunked(nb.batched(sweep_c, h)[0]))
                work[key] = (len(sweep_c), steps)
    if chs is not None and chs["h_ms"] is not None:
        h = chs["h_ms"] / 1000.0
        steps = int(chs["results"]["sweep"].steps.sum())
        for t_ in sorted({1, 2 if cbuild.openmp else 1}):
            key = f"c_simd_{t_}thread"
            go, _, outs = crun.lockstep(sweep_c, h, t_)
            go()
            r = Results.from_outs(outs)
            con[key] = _entry(chs, "sweep", threads=t_, lanes=cbuild.lanes,
                              lane_utilisation=_lane_utilisation(chs["results"]["sweep"].steps, cbuild.lanes),
                              gate_at_this_thread_count=accuracy_gate(ref["sweep"].xtravel_mm, r.xtravel_mm,
                                                                      ref["sweep"].reasons, r.reasons),
                              how=f"bench/leg_rk4.c lock-step groups of {cbuild.lanes} runs (SIMD), {t_} thread(s)")
            sweep_fns[key] = go
            work[key] = (len(sweep_c), steps)
    elif chs is not None:
        con["c_simd_1thread"] = _entry(chs, "sweep", threads=1)
    rhs_n = 0
    if crun is not None:
        # one right-hand side alone, in a compiled loop (each evaluation feeds the next, as RK4's stages do)
        y0, p0, tau0 = runs_c.y0s[0], runs_c.ps[0], runs_c.taus[0]
        loop, rhs_name = nb.rhs_loop()
        loop(10, y0, p0, tau0)
        rhs_n = 20000 if s.quick else 100000
        runs_fns["rhs_numba"] = lambda: loop(rhs_n, y0, p0, tau0)
        runs_fns["rhs_c"] = lambda: crun.rhs_loop(rhs_n, y0, p0, tau0)
    timings = {}
    res["other_processes_cores_busy"] = {}
    for set_name, fns in (("runs", runs_fns), ("sweep", sweep_fns)):
        if fns:
            meter = CpuMeter()
            timings.update(time_interleaved(fns, s.repeats, s.min_time))
            res["other_processes_cores_busy"][set_name] = meter.other_cores()
    set_numba_threads(th)
    rhs_t = {k: timings.pop(k) for k in ("rhs_numba", "rhs_c") if k in timings}
    if rhs_t:
        res["rhs_eval_ns"] = {"numba": 1e9 * rhs_t["rhs_numba"].median / rhs_n,
                              "c": 1e9 * rhs_t["rhs_c"].median / rhs_n,
                              "numba_over_c": 1.0 / _paired(rhs_t["rhs_numba"], rhs_t["rhs_c"])["median"],
                              "evaluations_per_call": rhs_n,
                              "numba_function": rhs_name,
                              "how": f"{rhs_name} in an njit loop and the C right-hand side in a C loop, "
                                     f"each evaluation's result feeding the next state"}
    for key, t in timings.items():
        con[key].update(_rate(t, *work[key]))
    # bit-identical batch results whatever the thread count, and equal to one call per case
    if nb.batch is not None and hn is not None:
        h = hn / 1000.0
        got = []
        for t_ in sorted({1, th}):
            set_numba_threads(t_)
            go, y_ends, outs = nb.batched(sweep_c, h)
            go()
            got.append((y_ends, outs))
            if t_ > 1 and _chunksize_context(1) is not None:
                go, y_ends, outs = nb.batched(sweep_c, h)
                _chunked(go)()
                got.append((y_ends, outs))
            if t_ > 1:
                perm = np.random.default_rng(1992).permutation(len(sweep_c))
                go, y_ends, outs = nb.batched(_permuted(sweep_c, perm), h)
                go()
                inv = np.argsort(perm)
                got.append((y_ends[inv], outs[inv]))
        set_numba_threads(th)
        go, y1, o1 = nb.single(sweep_c, h)
        go()
        res["batch_bit_identical"] = bool(all(np.array_equal(o, o1, equal_nan=True) and
                                              np.array_equal(y, y1, equal_nan=True) for y, o in got))
        res["batch_bit_identical_compares"] = (f"run_batch_{bm.mode} on {sorted({1, th})} thread(s) (and with "
                                               f"parallel_chunksize({PRANGE_CHUNK}), and on the shuffled cases) "
                                               f"against run_{bm.mode} once per case, all {len(sweep_c)} sweep "
                                               f"cases")

    # -- what a user would write: lambdify + solve_ivp, and a numpy RK4 loop ------------------------------
    if lam is not None:
        _log(f"bench: {bm.name}: lambdify + solve_ivp")
        best = None
        for method in s.solve_ivp_methods:
            key = f"solve_ivp_{method}"
            con[key] = _bench_solve_ivp(lam, method, runs_c, ref["runs"], nb.stops, s)
            if con[key]["accurate"] and (best is None or con[key]["runs_per_s"] > con[best]["runs_per_s"]):
                best = key
        res["solve_ivp_best"] = best
        _log(f"bench: {bm.name}: numpy RK4 loop")
        con["numpy_rk4"] = _bench_numpy_rk4(lam, runs_c, ref["runs"], nb.stops, s, hn)
    _summarise(res, timings, work)
    return res


def time_interleaved(fns: dict, repeats: int, min_time: float) -> dict:
    """Time several functions with their repeats interleaved (a, b, c, a, b, c, ...), so that a change
    of the machine's load hits every contender alike; calls per repeat calibrated per function."""
    calls = {}
    for k, fn in fns.items():
        t0 = time.perf_counter()
        fn()
        once = time.perf_counter() - t0
        calls[k] = max(1, int(math.ceil(min_time / max(once, 1e-9))))
    per: dict = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            n = calls[k]
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            per[k].append((time.perf_counter() - t0) / n)
    return {k: Timing(per[k], calls[k]) for k in fns}


#: cases per chunk for the dynamically scheduled batch row
PRANGE_CHUNK = 4


def _chunksize_context(k: int):
    """numba.parallel_chunksize(k) (numba >= 0.57), or None."""
    import numba

    f = getattr(numba, "parallel_chunksize", None)
    return f(k) if f is not None else None


def _chunked(go):
    def f():
        with _chunksize_context(PRANGE_CHUNK):
            go()
    return f


def _threads(n: int, go):
    def f():
        set_numba_threads(n)
        go()
    return f


def _bench_solve_ivp(lam: Lambdified, method: str, rc: Cases, ref: Results, stops, s: Settings) -> dict:
    """The loosest rtol of s.rtol_list meeting the gate on the runs set, then timed there."""
    entry: dict = {"set": "runs", "method": method, "atol_per_rtol": ATOL_PER_RTOL, "tries": [], "accurate": False,
                   "how": "sympy lambdify (cse) of M and tau - C - G, numpy.linalg.solve, scipy solve_ivp with a "
                          "terminal event per stop constraint"}

    def all_runs(rtol, atol):
        return [lam.solve_ivp_run(rc.y0s[i], rc.ps[i], rc.taus[i], rc.t_fs[i], stops, method, rtol, atol)
                for i in range(len(rc))]
    for rtol in s.rtol_list:
        atol = rtol * ATOL_PER_RTOL
        out = all_runs(rtol, atol)
        g = accuracy_gate(ref.xtravel_mm, [o[0] for o in out], ref.reasons, [o[1] for o in out])
        entry["tries"].append({"rtol": rtol, "max_xtravel_error_mm": g["max_xtravel_error_mm"],
                               "accurate": g["accurate"]})
        if g["accurate"]:
            steps, nfev = int(sum(o[2] for o in out)), int(sum(o[3] for o in out))
            t = time_call(lambda: all_runs(rtol, atol), s.repeats, 0.0)
            entry.update(rtol=rtol, atol=atol, gate={"runs": g}, accurate=True, nfev=nfev,
                         steps_note="adaptive steps, not comparable with fixed RK4 steps",
                         **_rate(t, len(rc), steps))
            break
    return entry


def _bench_numpy_rk4(lam: Lambdified, rc: Cases, ref: Results, stops, s: Settings, h_numba_ms) -> dict:
    """The generated run loop written in Python over numpy arrays, timed on the runs set (its first case
    only with --quick). Being the kernel's algorithm, it starts from the kernel's step (equal work per
    step) and goes finer only if that step is not accurate on its cases."""
    k = 1 if s.quick else len(rc)
    sub = _subset(rc, k)
    ref_sub = {"runs": Results(ref.xtravel_mm[:k], ref.reasons[:k], ref.steps[:k])}

    def results_at(h, _set):
        out = [lam.rk4_run(sub.y0s[i], sub.ps[i], sub.taus[i], sub.t_fs[i], stops, h) for i in range(k)]
        return Results(np.array([o[0] for o in out]), np.array([o[1] for o in out]), np.array([o[2] for o in out]))
    h_list = [h for h in s.h_list_ms if h_numba_ms is None or h <= h_numba_ms]
    ch = _choose_h("numpy_rk4", results_at, ref_sub, h_list)
    entry = _entry(ch, "runs", cases=k,
                   how="RK4 + Illinois event location in Python, the lambdified right-hand side")
    if ch["h_ms"] is not None:
        h = ch["h_ms"] / 1000.0
        t = time_call(lambda: results_at(h, "runs"), max(2, min(3, s.repeats)), 0.0)
        entry.update(_rate(t, k, int(ch["results"]["runs"].steps.sum())))
    return entry


def _threading_layer() -> str:
    import numba

    try:
        return numba.threading_layer()
    except ValueError:          # no parallel kernel has run yet
        return "default"


def _numba_threads() -> int:
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def _numba_results(nb: NumbaRuns, cases: Cases, h: float, one_at_a_time: bool) -> Results:
    go, _, outs = nb.single(cases, h) if one_at_a_time or nb.batch is None else nb.batched(cases, h)
    go()
    return Results.from_outs(outs)


def _permuted(c: Cases, perm: np.ndarray) -> Cases:
    return Cases(*[np.ascontiguousarray(getattr(c, f)[perm]) for f in
                   ("x_mm", "y_mm", "T2", "y0s", "ps", "taus", "t_fs")])


def _subset(c: Cases, k: int) -> Cases:
    return Cases(*[getattr(c, f)[:k] for f in ("x_mm", "y_mm", "T2", "y0s", "ps", "taus", "t_fs")])


def _count_reasons(model: Model, reasons) -> dict:
    names = model.stop_reasons
    out: dict = {}
    for r in reasons:
        out[names[int(r)]] = out.get(names[int(r)], 0) + 1
    return out


def _lane_utilisation(steps: np.ndarray, lanes: int) -> float:
    """Useful lane-steps over lane-steps computed, in groups of ``lanes`` consecutive runs."""
    steps = np.asarray(steps, dtype=float)
    done = sum(steps[i: i + lanes].max() * lanes for i in range(0, len(steps), lanes))
    return float(steps.sum() / done) if done else math.nan


def _check_c_rhs(crun: CRuns, model: Model, bm: BenchModel) -> dict:
    """The frozen C right-hand side against the generated eval_<mode> at random states."""
    rng = np.random.default_rng(1992)
    ev = model.kernel(f"eval_{bm.mode}")
    p = model.params()
    n = model.n
    worst = 0.0
    for _ in range(200):
        y = np.concatenate([rng.uniform(0.2, 2.9, n), rng.uniform(-50, 50, n)])
        if bm.mode == "locked":
            y[2 * n - 1] = 0.0
        tau = model.torques(rng.uniform(500, 2500))
        dy_c, aux_c = crun.rhs(y, p, tau)
        dy, aux = np.empty(2 * n), np.empty(3)
        ev(y, p, tau, dy, aux)
        a, b = np.concatenate([dy, aux]), np.concatenate([dy_c, aux_c])
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a)))))
    return {"states": 200, "max_rel_diff": worst, "agrees": worst < 1e-10}


# ---------------------------------------------------------------------------------------------------
# summary: flat keys, goals, notes
# ---------------------------------------------------------------------------------------------------

def _get(d: dict, key: str, field_: str):
    return (d.get(key) or {}).get(field_)


def _ratio(a, b):
    if a is None or b is None or b == 0 or (isinstance(b, float) and math.isnan(b)):
        return None
    return a / b


def _summarise(res: dict, timings: dict, work: dict) -> None:
    """Ratios to scalar C (paired repeat by repeat where the timings were interleaved), flat keys, goals."""
    con = res["contenders"]
    th = res["parallel_threads"]

    def paired(a, b, what="steps"):
        if a in timings and b in timings:
            i = 1 if what == "steps" else 0
            return _paired(timings[a], timings[b], work[a][i], work[b][i])
        return None
    for key, e in con.items():
        base = e.get("base") or ("c" if e.get("set") == "runs" else "c_sweep")
        if "runs_per_s" not in e or base not in con or "runs_per_s" not in con[base]:
            continue
        ps, pr = paired(key, base, "steps"), paired(key, base, "runs")
        e["steps_ratio_to_c"] = ps["median"] if ps else (None if key.startswith("solve_ivp") else
                                                         _ratio(e["steps_per_s"], con[base]["steps_per_s"]))
        e["runs_ratio_to_c"] = pr["median"] if pr else _ratio(e["runs_per_s"], con[base]["runs_per_s"])
        if ps:
            e["steps_ratio_to_c_range"] = [ps["min"], ps["max"]]
    best = res.get("solve_ivp_best")
    bn, b1 = f"numba_batch_{th}thread", "numba_batch_1thread"
    speed = paired(bn, b1) if th > 1 else None
    simd_speed = paired("c_simd_2thread", "c_simd_1thread")
    flat = {
        "c_steps_per_s": _get(con, "c", "steps_per_s"),
        "c_runs_per_s": _get(con, "c", "runs_per_s"),
        "numba_steps_per_s": _get(con, "numba", "steps_per_s"),
        "numba_runs_per_s": _get(con, "numba", "runs_per_s"),
        "ratio_to_c": _get(con, "numba", "steps_ratio_to_c"),
        "runs_ratio_to_c": _get(con, "numba", "runs_ratio_to_c"),
        "ratio_to_c_at_0.1ms": (paired("numba_h0.1", "c_h0.1") or {}).get("median"),
        "numba_batch_1thread_ratio_to_c_runs_set": _get(con, "numba_batch_1thread_runs", "steps_ratio_to_c"),
        "solve_ivp_runs_per_s": _get(con, best, "runs_per_s") if best else None,
        "solve_ivp_method": best,
        "numpy_rk4_runs_per_s": _get(con, "numpy_rk4", "runs_per_s"),
        "numpy_rk4_steps_per_s": _get(con, "numpy_rk4", "steps_per_s"),
        "numba_vs_solve_ivp_runs": _ratio(_get(con, "numba", "runs_per_s"),
                                          _get(con, best, "runs_per_s") if best else None),
        "numba_vs_numpy_rk4_runs": _ratio(_get(con, "numba", "runs_per_s"), _get(con, "numpy_rk4", "runs_per_s")),
        "numba_batch_1thread_steps_per_s": _get(con, b1, "steps_per_s"),
        "numba_batch_all_threads_steps_per_s": _get(con, bn, "steps_per_s"),
        "c_sweep_steps_per_s": _get(con, "c_sweep", "steps_per_s"),
        "c_simd_1thread_steps_per_s": _get(con, "c_simd_1thread", "steps_per_s"),
        "c_simd_2thread_steps_per_s": _get(con, "c_simd_2thread", "steps_per_s"),
        "parallel_speedup": speed["median"] if speed else None,
        "parallel_speedup_range": [speed["min"], speed["max"]] if speed else None,
        "c_simd_parallel_speedup": simd_speed["median"] if simd_speed else None,
        "parallel_speedup_chunked": (paired(f"{bn}_chunk{PRANGE_CHUNK}", b1) or {}).get("median"),
        "parallel_speedup_shuffled": (paired(f"{bn}_shuffled", b1) or {}).get("median"),
        "shuffled_split_speedup_bound": res.get("shuffled_split_speedup_bound"),
        "static_split_speedup_bound": res.get("static_split_speedup_bound"),
        "batch_1thread_ratio_to_c": _get(con, b1, "steps_ratio_to_c"),
        "c_simd_ratio_to_c": _get(con, "c_simd_1thread", "steps_ratio_to_c"),
        "batch_ratio_to_c_simd_1thread": (paired(b1, "c_simd_1thread") or {}).get("median"),
        "batch_ratio_to_c_simd_2thread": (paired(bn, "c_simd_2thread") or {}).get("median"),
        "h_ms": {k: v.get("h_ms") for k, v in con.items() if "h_ms" in v},
        "all_accurate": all(v.get("accurate", True) for v in con.values()),
    }
    res.update(flat)
    goals: dict = {}

    def goal(name, value, target, why_none="not measured"):
        if value is None:
            goals[name] = {"target": target, "value": None, "met": None, "why": why_none}
            return
        met = value >= target
        goals[name] = {"target": target, "value": value, "met": bool(met),
                       "by": None if met else f"{100 * (1 - value / target):.1f}% short of {target:g}"}
    goal("numba_vs_c_steps", flat["ratio_to_c"], GOALS["numba_vs_c_steps"])
    goal("numba_vs_solve_ivp_runs", flat["numba_vs_solve_ivp_runs"], GOALS["numba_vs_solve_ivp_runs"])
    goal("parallel_speedup", flat["parallel_speedup"], GOALS["parallel_speedup"],
         "one thread only: no parallel speed-up to measure" if th == 1 else "no batch kernel")
    if res.get("batch_bit_identical") is not None:
        goals["parallel_speedup"]["bit_identical"] = res["batch_bit_identical"]
        if not res["batch_bit_identical"]:
            goals["parallel_speedup"]["met"] = False
    goals["batch_vs_c_simd"] = {"target": "stated", "met": None,
                                "value_1thread": flat["batch_ratio_to_c_simd_1thread"],
                                "value_all_threads": flat["batch_ratio_to_c_simd_2thread"]}
    res["goals"] = goals
    _explain(res)


def _explain(res: dict) -> None:
    """Notes: where a goal is missed, by how much and what the measurements say limits it."""
    notes, con, goals = res["notes"], res["contenders"], res["goals"]
    rhs = res.get("rhs_eval_ns")
    n, c = con.get("numba") or {}, con.get("c") or {}
    n01, c01 = con.get("numba_h0.1") or {}, con.get("c_h0.1") or {}
    b1r = con.get("numba_batch_1thread_runs") or {}
    mode = res["mode"]
    g = goals["numba_vs_c_steps"]
    if g["value"] is not None:
        parts = [f"at its cheapest accurate step (h = {n.get('h_ms')} ms, {n['steps'] / n['runs']:.0f} steps a "
                 f"run) "
                 f"a numba run costs {n['us_per_run']:.1f} us, a C run {c['us_per_run']:.1f} us"]
        if n01 and c01 and "ns_per_step" in n01 and "ns_per_step" in c01:
            parts.append(f"at h = 0.1 ms, where the steps dominate, {n01['ns_per_step']:.0f} vs "
                         f"{c01['ns_per_step']:.0f} "
                         f"ns per step ({res.get('ratio_to_c_at_0.1ms') or math.nan:.2f}x C)")
        if rhs:
            step_cost = 1.0 / (res.get("ratio_to_c_at_0.1ms") or g["value"])
            parts.append(f"one right-hand side alone ({rhs['numba_function']} in an njit loop vs the C in a C "
                         f"loop) costs {rhs['numba']:.0f} vs {rhs['c']:.0f} ns (paired ratio "
                         f"{rhs['numba_over_c']:.2f}; a whole step costs {step_cost:.2f}x C)"
                         + ("; the gap is the arithmetic of the right-hand side more than the loop around it "
                            "(the C contracts a*b + c into fused multiply-adds, gcc's default; numba without "
                            "fastmath does not)" if rhs["numba_over_c"] >= step_cost else
                            "; the right-hand side itself runs at C's speed, so the rest of the gap is in the "
                            "step and run loop around it"))
        if b1r.get("us_per_run") and n.get("us_per_run"):
            d = n["us_per_run"] - b1r["us_per_run"]
            spread = max((n.get("timing") or {}).get("spread", 0), (b1r.get("timing") or {}).get("spread", 0))
            if d > 0 and d / n["us_per_run"] > spread / 2:
                parts.append(f"calling run_{mode} once per case from Python (argument checks and unboxing of "
                             f"the arrays) costs {d:.2f} us per run against run_batch_{mode} on one thread "
                             f"({100 * d / n['us_per_run']:.0f}% of a run)")
            else:
                parts.append(f"calling run_{mode} once per case from Python costs no measurable time against "
                             f"run_batch_{mode} on one thread ({d:+.2f} us per run, within the timings' spread)")
        head = (f"goal numba >= {GOALS['numba_vs_c_steps']:g}x C steps/s missed ({g['value']:.2f}x, {g['by']}): "
                if g["met"] is False else f"numba {g['value']:.2f}x C steps/s: ")
        notes.append(head + "; ".join(parts))
    g = goals["numba_vs_solve_ivp_runs"]
    if g["met"] is False:
        notes.append(f"goal numba >= {GOALS['numba_vs_solve_ivp_runs']:g}x the runs/s of lambdify + solve_ivp "
                     f"missed "
                     f"({g['value']:.1f}x, {g['by']})")
    g = goals["parallel_speedup"]
    if g["met"] is False:
        why = []
        if g.get("bit_identical") is False:
            why.append("the batch results depend on the thread count")
        if g["value"] is not None and g["value"] < GOALS["parallel_speedup"]:
            simd = res.get("c_simd_parallel_speedup")
            rng = res.get("parallel_speedup_range")
            other = (res.get("other_processes_cores_busy") or {}).get("sweep")
            txt = f"{g['value']:.2f}x on {res['parallel_threads']} threads (repeats {rng[0]:.2f}..{rng[1]:.2f})"
            if other is not None:
                txt += f"; other processes kept {other:.1f} of the {os.cpu_count()} cores busy meanwhile"
            if simd is not None:
                txt += f"; the C lock-step variant got {simd:.2f}x on the same cores, interleaved with it"
                txt += (", so the cores were available and the limit is in the batch kernel"
                        if simd >= GOALS["parallel_speedup"] else
                        ", so the cores were not free: the measured speed-up is the machine's as much as the "
                        "kernel's")
            bound = res.get("static_split_speedup_bound")
            if bound is not None:
                txt += (f"; prange hands each thread one contiguous chunk of the cases, and the sweep's run "
                        f"lengths (torque outermost: long runs first) allow at most {bound:.2f}x with that split")
                shuf = res.get("parallel_speedup_shuffled")
                if shuf is not None:
                    txt += (f"; the same cases in a shuffled order (a balanced split, at most "
                            f"{res.get('shuffled_split_speedup_bound'):.2f}x) gave {shuf:.2f}x")
                ch = res.get("parallel_speedup_chunked")
                if ch is not None:
                    txt += (f"; numba.parallel_chunksize({PRANGE_CHUNK}) gave {ch:.2f}x (with numba's "
                            f"{_threading_layer()} threading layer)")
            why.append(txt)
        notes.append(f"goal parallel speed-up >= {GOALS['parallel_speedup']:g} missed ({g.get('by')}): "
                     + "; ".join(why))


# ---------------------------------------------------------------------------------------------------
# table, files, command line
# ---------------------------------------------------------------------------------------------------

def _fmt(v, spec=".3g"):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return format(v, spec)


#: the table's rows: (key, label); the runs set first, then the sweep set
_ROWS = {
    "runs": [("c", "C scalar (gcc -O3 -march=native)"), ("numba", "numba run_*, one call per case"),
             ("numba_batch_1thread_runs", "numba run_batch_*, 1 thread"),
             ("c_h0.1", "C scalar, h = 0.1 ms"), ("numba_h0.1", "numba run_*, h = 0.1 ms"),
             ("solve_ivp_RK45", "lambdify + solve_ivp RK45"), ("solve_ivp_DOP853", "lambdify + solve_ivp DOP853"),
             ("numpy_rk4", "numpy RK4 loop (Python)")],
    "sweep": [("c_sweep", "C scalar"), ("numba_batch_1thread", "numba run_batch_*, 1 thread"),
              ("c_simd_1thread", "C lock-step SIMD, 1 thread"), ("c_simd_2thread", "C lock-step SIMD, 2 threads")],
}


def table(report: dict) -> str:
    """The bench as text: machine, one block per model, one-time costs, goals, notes."""
    m = report["machine"]
    v = m["versions"]
    lines = [f"machine: {m['cpu']} ({', '.join(m['simd'])}), {m['cores']} cores ({m['cores_usable']} usable), "
             f"load average {m['loadavg_start']} at start, {m.get('loadavg_end')} at end; other processes kept "
             f"{_fmt(m.get('other_processes_cores_busy'), '.2f')} cores busy on average during the bench",
             f"         python {v['python']}, numba {v['numba']} (llvmlite {v['llvmlite']}), numpy {v['numpy']}, "
             f"scipy {v['scipy']}, sympy {v['sympy']}, {v['gcc']}",
             f"gate: every case's xtravel within {ACCURACY_MM:g} mm of the reference (RK4 at {H_REF_MS} ms) and "
             f"the "
             f"same stop reason; each contender at its cheapest accurate step h (ms) or rtol; "
             f"median of {report['settings']['repeats']} repeats (compiled contenders interleaved); "
             f"xC = ratio to scalar C on the same cases (the h = 0.1 ms rows: to C at 0.1 ms), paired by repeat; "
             f"spread = (max - min) / median"]
    hdr = (f"  {'contender':<34} {'cases':>5} {'h|rtol':>6} {'err mm':>7} {'us/run':>9} {'runs/s':>9} "
           f"{'steps/s':>9} {'xC steps':>8} {'xC runs':>8} {'spread':>6}")
    for name, r in report["models"].items():
        con = r["contenders"]
        lines += ["", f"{name}: run_{r['mode']} from rest until a stop fires; 'runs' set {r['cases']['runs']} "
                      f"cases "
                      f"one at a time, 'sweep' set {r['cases']['sweep']} cases in one call", hdr]
        for set_name, rows in _ROWS.items():
            if set_name == "sweep":
                more = [(k, f"numba run_batch_*, {k.split('_')[2][:-6]} threads") for k in con
                        if k.startswith("numba_batch_") and k.endswith("thread") and k != "numba_batch_1thread"]
                more += [(k, f"  same, parallel_chunksize({con[k]['chunksize']})") for k in con
                         if k.startswith("numba_batch_") and "_chunk" in k]
                more += [(k, "  same, cases shuffled") for k in con
                         if k.startswith("numba_batch_") and k.endswith("_shuffled")]
                rows = rows[:2] + more + rows[2:]
                lines.append(f"  -- sweep set ({r['cases']['sweep']} cases): batches")
            for key, label in rows:
                e = con.get(key)
                if not e:
                    continue
                gate = e.get("gate") or {}
                err = max((gg["max_xtravel_error_mm"] for gg in gate.values()), default=None)
                setting = _fmt(e.get("rtol"), ".0e") if key.startswith("solve_ivp") else _fmt(e.get("h_ms"), "g")
                tm = e.get("timing") or {}
                nc = e.get("cases") or (e.get("runs") if "runs" in e else r["cases"][set_name])
                steps = None if key.startswith("solve_ivp") else e.get("steps_per_s")
                ok = "" if e.get("accurate") else "  INACCURATE"
                lines.append(f"  {label:<34} {nc:>5} {setting:>6} {_fmt(err, '.0e'):>7} "
                             f"{_fmt(e.get('us_per_run'), '.4g'):>9} {_fmt(e.get('runs_per_s'), '.4g'):>9} "
                             f"{_fmt(steps, '.3g'):>9} {_fmt(e.get('steps_ratio_to_c'), '.3f'):>8} "
                             f"{_fmt(e.get('runs_ratio_to_c'), '.3g'):>8} "
                             f"{_fmt(100 * tm['spread'] if tm else None, '.0f'):>5}%{ok}")
        extra = []
        busy = r.get("other_processes_cores_busy") or {}
        if busy:
            extra.append("other processes kept busy (cores, while timing): "
                         + ", ".join(f"{k} set {_fmt(v, '.2f')}" for k, v in busy.items()))
        if r.get("parallel_speedup") is not None:
            extra.append(f"numba batch on {r['parallel_threads']} threads: {r['parallel_speedup']:.2f}x one thread "
                         f"(static split of the cases allows at most "
                         f"{_fmt(r.get('static_split_speedup_bound'), '.2f')}x; with parallel_chunksize("
                         f"{PRANGE_CHUNK}): {_fmt(r.get('parallel_speedup_chunked'), '.2f')}x; cases shuffled: "
                         f"{_fmt(r.get('parallel_speedup_shuffled'), '.2f')}x); "
                         f"bit-identical to one thread and to one call per case: {r.get('batch_bit_identical')}")
        if r.get("c_simd_parallel_speedup") is not None:
            extra.append(f"C lock-step on 2 threads: {r['c_simd_parallel_speedup']:.2f}x one thread; lane "
                         f"utilisation "
                         f"{_get(con, 'c_simd_1thread', 'lane_utilisation'):.2f}")
        if r.get("batch_ratio_to_c_simd_1thread") is not None:
            extra.append(f"numba batch / C lock-step SIMD: {r['batch_ratio_to_c_simd_1thread']:.2f} on 1 thread, "
                         f"{_fmt(r.get('batch_ratio_to_c_simd_2thread'), '.2f')} on all")
        if r.get("rhs_eval_ns"):
            rh = r["rhs_eval_ns"]
            extra.append(f"one right-hand side: numba {rh.get('numba_function')} {rh['numba']:.0f} ns, "
                         f"C {rh['c']:.0f} ns (paired ratio {rh['numba_over_c']:.2f})")
        ref = r["reference"]
        if "dop853_crosscheck" in ref:
            extra.append(f"reference: error estimate {ref['runs']['error_estimate_max_mm']:.0e} mm (runs), "
                         f"{ref['sweep']['error_estimate_max_mm']:.0e} mm (sweep); vs DOP853 rtol 1e-12 "
                         f"{ref['dop853_crosscheck']['max_xtravel_error_mm']:.0e} mm")
        lines += ["  " + e for e in extra]
    ot = report.get("one_time") or {}
    if ot:
        lines += ["", "one-time costs"]
        d = ot.get("derive") or {}
        lines.append("  python -m beetleleg_gen.derive --check (derive + render every model): "
                     + (f"{d['wall_s']:.1f} s (exit status {d['status']})" if "wall_s" in d else
                        f"skipped ({d.get('skipped_because')})"))
        lines.append(f"  python interpreter start alone: {_fmt(ot.get('python_startup_s'), '.2f')} s")
        for name, dm in ot.get("models", {}).items():
            for kind in ("cold", "warm"):
                e = dm.get(kind) or {}
                if "wait_before_first_result_s" in e:
                    lines.append(f"  {name:<10} {kind} numba cache: first result "
                                 f"{e['wait_before_first_result_s']:.2f} s "
                                 f"after launch (imports {e['import_s']:.2f} s, first run {e['first_run_s']:.2f} s"
                                 + (f"; then first batch call {e['first_batch_s']:.2f} s" if e.get("first_batch_s")
                                    is not None else "") + ")")
                elif e:
                    lines.append(f"  {name:<10} {kind} numba cache: {e.get('skipped_because') or e.get('error')}")
    lines += ["", "goals (reported, never asserted)"]

    def goal_line(who, gname, gv):
        state = ("met" if gv["met"] else ("not measured" if gv["met"] is None else f"MISSED ({gv['by']})"))
        return f"  {who:<10} {gname:<26} target {gv['target']!s:<5} value {_fmt(gv['value'])}  {state}"
    for name, r in report["models"].items():
        for gname, gv in r["goals"].items():
            if gname == "batch_vs_c_simd":
                lines.append(f"  {name:<10} {'numba batch / C SIMD':<26} stated: "
                             f"{_fmt(gv['value_1thread'], '.2f')} (1 thread), "
                             f"{_fmt(gv['value_all_threads'], '.2f')} (all)")
            else:
                lines.append(goal_line(name, gname, gv))
    for gname, gv in (report.get("goals") or {}).items():
        lines.append(goal_line("both", gname, gv))
    allnotes = [(n, t) for n, r in report["models"].items() for t in r["notes"]] + \
        [("all", t) for t in report.get("notes", [])]
    if allnotes:
        lines += ["", "notes"]
        for n, t in allnotes:
            lines += textwrap.wrap(f"{n}: {t}", 112, initial_indent="  ", subsequent_indent="    ")
    lines.append(f"\nbench wall time {report.get('bench_wall_s', math.nan):.0f} s")
    return "\n".join(lines) + "\n"


def _global_goals(report: dict) -> None:
    ot = report.get("one_time") or {}
    warm = [e["warm"]["wait_before_first_result_s"] for e in ot.get("models", {}).values()
            if "wait_before_first_result_s" in (e.get("warm") or {})]
    cold = [e["cold"]["wait_before_first_result_s"] for e in ot.get("models", {}).values()
            if "wait_before_first_result_s" in (e.get("cold") or {})]
    goals = {}
    for name, vals in (("warm_second_process_s", warm), ("cold_first_run_s", cold)):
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
        kind = "warm" if name.startswith("warm") else "cold"
        model, e = max(((k, m.get(kind) or {}) for k, m in ot["models"].items()),
                       key=lambda kv: kv[1].get("wait_before_first_result_s", 0))
        text = (f"goal {name} < {gv['target']:g} s missed by {gv['by']} ({model}): interpreter start "
                f"{e['interpreter_start_s']:.2f} s, imports (numpy, numba, the generated module) "
                f"{e['import_s']:.2f} s, first run {e['first_run_s']:.2f} s ")
        if kind == "warm":
            text += "(loading the cached machine code of run_* from numba's cache)"
        else:
            text += "(numba type inference, lowering and LLVM optimisation of run_* and what it calls)"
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
                text += (f"; the first batch call then compiles run_batch_{r['mode']} in another "
                         f"{e['first_batch_s']:.2f} s")
        notes.append(text)


def _explain_llvm(report: dict) -> None:
    """What the LLVM IR of the cold compile says about run_* (calls left, allocations, reference counts)."""
    for name, dm in ((report.get("one_time") or {}).get("models") or {}).items():
        r = report["models"].get(name)
        llvm = (dm.get("cold") or {}).get("llvm_of_run_kernel")
        if r is None:
            continue
        mode = r["mode"]
        if not llvm:
            r["notes"].append(f"(run without --quick to read calls, allocations and reference counting of "
                              f"run_{mode} "
                              f"from the LLVM IR of its cold compile)")
            continue
        run = llvm.get(f"run_{mode}") or {}
        parts = []
        for fn in [f"run_{mode}"] + list(run.get("calls_not_inlined", [])):
            e = llvm.get(fn) or {}
            parts.append(f"{fn}: calls {', '.join(e.get('calls_not_inlined') or []) or 'nothing of ours'}, "
                         f"{e.get('NRT_alloc')} array allocations, {e.get('NRT_incref')} reference-count "
                         f"increments and {e.get('NRT_decref')} decrements in its code, "
                         f"{e.get('sin_cos_calls')} sin/cos")
        r["notes"].append(f"LLVM IR of run_{mode} (numba {report['machine']['versions']['numba']}, cold compile; "
                          f"the kernels listed as called are compiled out of line, the rest inlined): "
                          + "; ".join(parts))


def run_bench(out_dir: Path, s: Settings) -> dict:
    """Run the whole bench; write ``bench.json`` and ``bench.txt`` in ``out_dir``; return the report."""
    t_start = time.monotonic()
    meter = CpuMeter()
    machine = machine_info(s.cc)
    report: dict = {"settings": {"quick": s.quick, "repeats": s.repeats, "min_time_s": s.min_time,
                                 "accuracy_mm": ACCURACY_MM, "h_list_ms": list(s.h_list_ms),
                                 "h_ref_ms": H_REF_MS, "rtol_list": list(s.rtol_list),
                                 "atol_per_rtol": ATOL_PER_RTOL, "t_max_s": T_MAX_S},
                    "machine": machine, "models": {}, "notes": []}
    cbuild = None
    if s.c:
        _log("bench: compiling bench/leg_rk4.c")
        cbuild = build_c(s.build_dir, s.cc)
        report["c_build"] = cbuild.to_dict()
        if cbuild.lib is None:
            report["notes"].append(f"C rows skipped: {cbuild.reason}")
    else:
        report["c_build"] = {"available": False, "skipped_because": "--no-c"}
    for bm in BENCH_MODELS:
        report["models"][bm.name] = bench_model(bm, s, cbuild)
    set_numba_threads(_numba_threads())
    if s.one_time:
        _log("bench: one-time costs (subprocesses)")
        report["one_time"] = one_time_costs(s.quick)
        _global_goals(report)
        _explain_llvm(report)
    try:
        machine["loadavg_end"] = [float(v) for v in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        machine["loadavg_end"] = None
    report["bench_wall_s"] = time.monotonic() - t_start
    machine["other_processes_cores_busy"] = meter.other_cores()
    report["all_accurate"] = all(r["all_accurate"] for r in report["models"].values())
    text = table(report)
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_atomic(out_dir / "bench.json", json.dumps(_jsonable(report), indent=1, sort_keys=True,
                                                     allow_nan=False) + "\n")
    _write_atomic(out_dir / "bench.txt", text)
    print(text, end="")
    return report


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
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


def build_parser() -> ArgumentParser:
    ap = ArgumentParser(prog="python -m beetleleg_gen.bench",
                        description="Benchmark the generated kernels against hand-written C, lambdify + solve_ivp "
                                    "and a numpy RK4 loop, at equal accuracy; write bench.json.")
    ap.add_argument("--out", required=True, help="folder for bench.json and bench.txt (created)")
    ap.add_argument("--quick", action="store_true",
                    help="a fast smoke run: few cases, short timings, no cold compile")
    ap.add_argument("--repeats", type=int, default=None, help="timing repeats (default 5; --quick 3)")
    ap.add_argument("--min-time", type=float, default=None,
                    help="seconds of work per repeat for the compiled contenders (default 0.2; --quick 0.02)")
    ap.add_argument("--threads", type=int, default=0, help="threads for the 'all cores' rows (default: all)")
    ap.add_argument("--no-c", action="store_true", help="skip the C contenders")
    ap.add_argument("--cc", default="gcc", help="C compiler (default gcc)")
    ap.add_argument("--build-dir", default=None, help="where the C is compiled (default bench/build)")
    ap.add_argument("--no-one-time", action="store_true", help="skip the subprocess timings (derive, compile)")
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    repeats = args.repeats if args.repeats is not None else (3 if args.quick else 5)
    min_time = args.min_time if args.min_time is not None else (0.02 if args.quick else 0.2)
    if repeats < 1:
        raise InputError(f"--repeats {repeats} must be >= 1")
    if not min_time >= 0:
        raise InputError(f"--min-time {min_time} must be >= 0")
    top = _numba_threads()
    if not 0 <= args.threads <= top:
        raise InputError(f"--threads {args.threads} is not allowed: give 1..{top} (0: all)")
    s = Settings(quick=args.quick, repeats=repeats, min_time=min_time, threads=args.threads, c=not args.no_c,
                 cc=args.cc, build_dir=Path(args.build_dir) if args.build_dir else C_DIR / "build",
                 one_time=not args.no_one_time)
    report = run_bench(Path(args.out), s)
    if not report["all_accurate"]:
        print("bench: a contender did not reach the accuracy at any step/tolerance tried (see bench.json)",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("python -m beetleleg_gen.bench", main))

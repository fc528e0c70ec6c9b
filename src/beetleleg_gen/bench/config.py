"""What the bench measures and how strictly: the accuracy gate, the steps and tolerances tried, the goals,
the benchmarked models and the settings of one bench.

Examples
--------
>>> ACCURACY_MM, H_LIST_MS[0] > H_LIST_MS[-1], [bm.name for bm in BENCH_MODELS]
(1e-05, True, ['two-link', 'three-link'])
>>> Settings().repeats, Settings().build_dir == C_DIR / "build", (C_DIR / "leg_rk4.c").is_file()
(5, True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["ACCURACY_MM", "H_LIST_MS", "H_REF_MS", "H_REF_CHECK_MS", "H_DEFAULT_MS", "RTOL_LIST", "ATOL_PER_RTOL",
           "SOLVE_IVP_METHODS", "DOPRI5_RTOL_LIST", "T_MAX_S", "GOALS", "PRANGE_CHUNK", "REPO", "C_DIR", "BenchModel",
           "BENCH_MODELS", "Settings"]

#: every contender must give each case's xtravel within this of the reference (mm)
ACCURACY_MM = 1e-5
#: fixed RK4 steps tried, largest first (ms): each RK4 contender uses the largest that is accurate
H_LIST_MS = (10.0, 5.0, 2.0, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02)
#: the reference step and the step its error is estimated from (ms)
H_REF_MS = 0.01
H_REF_CHECK_MS = 0.02
#: simulate's default step (ms): the rows where the steps, not the event location, dominate a run
H_DEFAULT_MS = 0.1
#: solve_ivp tolerances tried, loosest first; atol = ATOL_PER_RTOL * rtol
RTOL_LIST = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)
ATOL_PER_RTOL = 1e-3
SOLVE_IVP_METHODS = ("RK45", "DOP853")
#: the generated dopri5 kernels' tolerances tried, loosest first; atol = ATOL_PER_RTOL * rtol
DOPRI5_RTOL_LIST = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)
#: a run that has not stopped by then ends with max_time (s), as simulate's default
T_MAX_S = 2.0
#: goals (reported, never asserted)
GOALS = {
    "numba_vs_c_steps": 0.85,          # generated kernel steps/s >= 0.85 x scalar C
    "numba_vs_solve_ivp_runs": 30.0,   # runs/s >= 30 x lambdify + solve_ivp
    "parallel_speedup": 1.6,           # batch on 2 cores >= 1.6 x one thread (and bit-identical)
    "warm_second_process_s": 1.0,      # a second process waits < 1 s before its first run
    "cold_first_run_s": 3.0,           # first run with an empty numba cache < 3 s
    "cold_first_run_aot_s": 3.0,       # the same with the ahead-of-time run kernel (beetleleg_gen.aot)
    "c_simd_vs_c_steps": 4.0,          # the C ceiling (lock-step lanes, libmvec) >= 4 x scalar C, 1 thread
    "lanes_vs_c_steps_1thread": 3.0,   # the lane kernel (--lanes) >= 3 x scalar C steps/s on one thread
    "lanes_vs_c_steps_all_threads": 5.5,   # ... and >= 5.5 x on two
    "lanes_vs_c_simd": 0.65,           # ... and >= 0.65 x the C ceiling (1 and 2 threads)
    "dopri5_vs_rk4_sweep": 1.0,        # run_batch_dopri5 runs/s > RK4 run_batch at its cheapest accurate step
    "dopri5_vs_solve_ivp_runs": 300.0,  # run_dopri5 runs/s >= 300 x lambdify + solve_ivp (issue 13)
}
#: cases per chunk for the dynamically scheduled batch row
PRANGE_CHUNK = 4

#: the checkout: its top-level bench/ holds the frozen C, derive/ the derivation stage's files
REPO = Path(__file__).resolve().parents[3]
C_DIR = REPO / "bench"


@dataclass(frozen=True)
class BenchModel:
    """One benchmarked model and run mode (the thesis's: two-link free, three-link locked).

    Attributes
    ----------
    name : str
        Model name (``two-link``).
    mode : str
        Run mode of its kernels (``free``, ``locked``).
    c_prefix : str
        Prefix of its functions in the C library (``two_link``).
    torques_runs : tuple of float
        Knee torques of the ``runs`` cases (dyne*cm).
    """

    name: str
    mode: str
    c_prefix: str
    torques_runs: tuple[float, ...]


BENCH_MODELS = (
    BenchModel("two-link", "free", "two_link", (1000.0, 1450.0, 2000.0)),
    BenchModel("three-link", "locked", "three_link_locked", (1000.0, 1400.0, 2000.0)),
)


@dataclass
class Settings:
    """How one bench runs (the command line's flags).

    ``threads`` 0 means all numba threads; ``c`` False skips the C contenders; ``one_time`` False skips the
    subprocess timings (derive, cold and warm first runs); ``lanes`` W > 0 benches kernels rendered with
    ``CodegenConfig(trig="poly", lane_width=W)`` (in a temporary folder) instead of the checked-in ones (which
    have W = 8).
    """

    quick: bool = False
    repeats: int = 5
    min_time: float = 0.2
    threads: int = 0
    c: bool = True
    cc: str = "gcc"
    build_dir: Path = field(default_factory=lambda: C_DIR / "build")
    h_list_ms: tuple = H_LIST_MS
    rtol_list: tuple = RTOL_LIST
    solve_ivp_methods: tuple = SOLVE_IVP_METHODS
    one_time: bool = True
    lanes: int = 0

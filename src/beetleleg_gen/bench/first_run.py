"""``python -m beetleleg_gen.bench.first_run MODEL MODE [--batch] [--llvm] [--aot]``: a fresh process's first run.

The bench starts this module in a new interpreter to measure what a user waits for before the first result:
the interpreter's start, the imports (numpy, numba, the generated module) and the first call of the run
kernel -- a load from numba's cache when it is warm, a compile when it is cold (``NUMBA_CACHE_DIR`` set by
the parent). With ``--batch`` it then calls the batch kernel once; with ``--llvm`` it reads the LLVM IR of
the run kernel (:mod:`~beetleleg_gen.bench.llvm_ir`); with ``--aot`` the run kernel is the one single runs take
(:meth:`beetleleg_gen.kernels.Model.single_run_kernel`: compiled ahead of time when built, :mod:`beetleleg_gen.aot`).

It prints one JSON line: ``t_start`` (when this module began, on the monotonic clock the parent shares),
``t_first_result``, ``import_s``, ``first_run_s``, ``first_batch_s`` (None without ``--batch``) and
``llvm`` (None without ``--llvm``) and ``aot`` (whether the ahead-of-time kernel ran). Nothing but the
standard library is imported before ``t_start``.

Examples
--------
>>> parse_args(["two-link", "free", "--batch"])
('two-link', 'free', True, False, False)
"""

from __future__ import annotations

import time

T_START = time.monotonic()   # first: what comes after counts as this process's imports

import json  # noqa: E402
import sys  # noqa: E402

__all__ = ["T_START", "parse_args", "first_run", "main"]

#: the case of the first run: body (mm) and knee torque (dyne*cm), step (s) and t_max (s)
_X_MM, _Y_MM, _TORQUE, _H_S, _T_MAX_S = 6.0, 8.0, 1450.0, 1e-4, 2.0
#: runs in the first batch call
_BATCH_RUNS = 4

USAGE = "usage: python -m beetleleg_gen.bench.first_run MODEL MODE [--batch] [--llvm] [--aot]"


def parse_args(argv: list[str]) -> tuple[str, str, bool, bool, bool]:
    """``(model, mode, batch, llvm, aot)`` from the command line."""
    if len(argv) < 2 or not set(argv[2:]) <= {"--batch", "--llvm", "--aot"}:
        raise SystemExit(USAGE)
    return argv[0], argv[1], "--batch" in argv[2:], "--llvm" in argv[2:], "--aot" in argv[2:]


def _rows(k: int, y0, p, tau, t_f):
    """``k`` copies of one case, as the kernel calls take cases."""
    from types import SimpleNamespace

    import numpy as np

    return SimpleNamespace(y0s=np.tile(y0, (k, 1)), ps=np.tile(p, (k, 1)), taus=np.tile(tau, (k, 1)),
                           t_fs=np.full(k, t_f))


def first_run(model_name: str, mode: str, batch: bool, llvm: bool, t_start: float = T_START, aot: bool = False) -> dict:
    """Import, prepare one case, run it (timed), then the batch call and the LLVM IR when asked; ``aot``: on
    the kernel single runs take (:meth:`beetleleg_gen.kernels.Model.single_run_kernel`)."""
    from beetleleg_gen.bench import kernel_calls as kc
    from beetleleg_gen.kernels import get_model

    m = get_model(model_name)
    run = kc.run_kernel(m, mode)
    if aot:
        run = run._replace(fn=m.single_run_kernel("run"))
    t_f = m.friction_default if mode == "locked" else float("inf")
    p = m.params()
    y0 = m.initial_state(_X_MM, _Y_MM, p)
    tau = m.torques(_TORQUE)
    stops = kc.default_stops(m)
    go, _, _ = kc.single_calls(run, stops, kc.empty_traj(m), kc.n_out(m), _rows(1, y0, p, tau, t_f), _H_S,
                               _T_MAX_S)
    t_import = time.monotonic()
    go()
    t_run = time.monotonic()
    batch_s = None
    b = kc.batch_kernel(m, mode)
    if b is not None and batch:
        go_b, _, _ = kc.batch_call(b, stops, kc.n_out(m), _rows(_BATCH_RUNS, y0, p, tau, t_f), _H_S, _T_MAX_S)
        t0 = time.monotonic()
        go_b()
        batch_s = time.monotonic() - t0
    llvm_info = None
    if llvm:
        from beetleleg_gen.bench.llvm_ir import calls_per_function

        llvm_info = calls_per_function(run.fn)
    return {"t_start": t_start, "t_first_result": t_run, "import_s": t_import - t_start,
            "first_run_s": t_run - t_import, "first_batch_s": batch_s, "llvm": llvm_info,
            "aot": hasattr(run.fn, "aot")}


def main(argv=None) -> int:
    """Run :func:`first_run` for the command line; print its JSON line."""
    model_name, mode, batch, llvm, aot = parse_args(sys.argv[1:] if argv is None else list(argv))
    print(json.dumps(first_run(model_name, mode, batch, llvm, aot=aot)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

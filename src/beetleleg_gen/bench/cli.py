"""The command line of ``make bench``: ``python -m beetleleg_gen.bench [--quick] --out DIR`` and its flags.

Examples
--------
>>> a = build_parser().parse_args(["--out", "o", "--quick"])
>>> settings_from_args(a).repeats, settings_from_args(a).min_time
(3, 0.02)
"""

from __future__ import annotations

import sys
from pathlib import Path

from beetleleg_gen.bench.config import C_DIR, Settings
from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.errors import InputError

__all__ = ["build_parser", "settings_from_args", "main", "run"]

PROG = "python -m beetleleg_gen.bench"


def build_parser() -> ArgumentParser:
    """The bench's flags."""
    ap = ArgumentParser(prog=PROG,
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
    ap.add_argument("--lanes", type=int, default=0, metavar="W",
                    help="bench kernels rendered with trig='poly' and W lock-step lanes (run_batch_lanes; "
                         "compiled first, in a temporary folder) instead of the checked-in ones (W = 8)")
    ap.add_argument("--progress", action="store_true",
                    help="show a progress bar (rate, time left) even when stderr is not a terminal")
    return ap


def settings_from_args(args) -> Settings:
    """The :class:`~beetleleg_gen.bench.config.Settings` of parsed flags.

    Raises
    ------
    InputError
        For repeats < 1, a negative --min-time or a thread count numba does not have.
    """
    from beetleleg_gen.bench.contenders.numba_kernels import numba_threads

    repeats = args.repeats if args.repeats is not None else (3 if args.quick else 5)
    min_time = args.min_time if args.min_time is not None else (0.02 if args.quick else 0.2)
    if repeats < 1:
        raise InputError(f"--repeats {repeats} must be >= 1")
    if not min_time >= 0:
        raise InputError(f"--min-time {min_time} must be >= 0")
    top = numba_threads()
    if not 0 <= args.threads <= top:
        raise InputError(f"--threads {args.threads} is not allowed: give 1..{top} (0: all)")
    if not 0 <= args.lanes <= 64:
        raise InputError(f"--lanes {args.lanes} is not allowed: give 1..64 (0: the checked-in kernels)")
    return Settings(quick=args.quick, repeats=repeats, min_time=min_time, threads=args.threads, c=not args.no_c,
                    cc=args.cc, build_dir=Path(args.build_dir) if args.build_dir else C_DIR / "build",
                    one_time=not args.no_one_time, lanes=args.lanes)


def main(argv=None) -> int:
    """Run the bench for a command line; 1 when a contender met the accuracy at no setting tried."""
    from beetleleg_gen.bench.run import run_bench

    args = build_parser().parse_args(argv)
    from beetleleg_gen.progress import Progress, wanted

    report = run_bench(Path(args.out), settings_from_args(args), Progress(wanted(args.progress), unit="model"))
    if not report["all_accurate"]:
        print("bench: a contender did not reach the accuracy at any step/tolerance tried (see bench.json)",
              file=sys.stderr)
        return 1
    return 0


def run(argv=None) -> int:
    """:func:`main` with one-line errors and exit status 2 for bad input (``python -m``)."""
    return run_cli(PROG, main, argv)

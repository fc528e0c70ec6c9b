"""``python -m beetleleg_gen.warm``: fill numba's on-disk cache for every generated kernel.

The generated kernels are ``@njit(cache=True)``: the first process that calls
one compiles it (several seconds for a run kernel, whose right-hand side is
inlined into the step loop) and later processes load it from the cache in
well under a second. ``make`` runs this once after installing, so a user's
first run -- and CI's first test -- does not pay the compile. Prints the time
each model took. ``--jobs N`` (default: the cores this process may use) warms
that many models at once, each in a process of its own (numba compiles one
function at a time per process; its cache files are per function, written
whole).
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.errors import InputError

__all__ = ["warm", "warm_parallel", "main"]

#: the closed loop's model (beetleleg_gen.loop): its own kernels
LOOP = "hind-middle-loop"


def warm(models=None, *, verbose: bool = True, aot: bool = True) -> dict[str, float]:
    """Compile (or load) the single-run, batch and tuning kernels of ``models`` (RK4 and dopri5; the lane
    kernels of a model that has them), and their kinematics; with ``aot``, build the ahead-of-time ``run``
    (:mod:`beetleleg_gen.aot`) of each that has none yet.

    Returns
    -------
    dict
        Seconds per model.
    """
    from beetleleg_gen.kernels import get_model, model_names
    from beetleleg_gen.simulate import simulate
    from beetleleg_gen.sweep import warm_up

    loop = models is None or LOOP in models
    models = [m for m in models if m != LOOP] if models is not None else model_names(include_variants=True)
    took = {}
    for name in models:
        t0 = time.perf_counter()
        m = get_model(name)
        simulate(name, 6.0, 8.0, 1400.0, trajectory=True)
        simulate(name, 6.0, 8.0, 1400.0, trajectory=True, integrator="dopri5")
        if m.friction_joint >= 0:
            simulate(name, 6.0, 8.0, 0.0, frictionless=True)
        warm_up([name])
        warm_up([name], "dopri5")
        if hasattr(m.module, "run_batch_lanes") and m.driven:
            _warm_lanes(name)
        m.kernel("energy")(m.initial_state(6.0, 8.0), m.params())
        m.interface.torques_of(m.drive(1400.0 if m.driven else None).table, 0.0)
        for kinematics in ("body_position", "joint_positions"):       # body_velocity: in simulate
            m.kernel(kinematics)(m.initial_angles(6.0, 8.0), m.params())
        if aot:
            _build_aot(m)
        took[name] = time.perf_counter() - t0
        if verbose:
            print(f"warm: {name} kernels ready in {took[name]:.1f} s", flush=True)
    if loop:                                                   # the closed loop's kernels (beetleleg_gen.loop)
        from beetleleg_gen.loop import simulate_loop

        t0 = time.perf_counter()
        simulate_loop("hind-middle-loop", t_max_ms=1.0, trajectory=True)      # 100 steps: no warning
        took["hind-middle-loop"] = time.perf_counter() - t0
        if verbose:
            print(f"warm: hind-middle-loop kernels ready in {took['hind-middle-loop']:.1f} s", flush=True)
    return took


def _build_aot(m) -> None:
    """The ahead-of-time ``run`` of model ``m`` unless it is there; when it cannot be built (numba.pycc
    needs a C compiler), one line says so and the JIT kernel stays the only one."""
    from beetleleg_gen import aot

    if aot.aot_path(m).exists():
        return
    try:
        aot.build(m)
    except Exception as exc:         # noqa: BLE001 -- pycc fails in many ways (compiler, headers); none is fatal
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        print(f"warm: {m.name}: no ahead-of-time run kernel ({type(exc).__name__}: {first}); first runs compile "
              f"it", file=sys.stderr, flush=True)


def _warm_lanes(name: str) -> None:
    """The lane kernels (run_batch_lanes, tune_lanes): what batches and tunes of LANES_MIN_CASES or more
    cases or positions take (not sweep.warm_up: a sweep of a few cases of a spec's model would compile
    them for nothing)."""
    import numpy as np

    from beetleleg_gen.batch import LANES_MIN_CASES, run_batch
    from beetleleg_gen.tune import TuneSettings, tune

    x = np.full(LANES_MIN_CASES, 6.0)
    run_batch(name, x, 8.0, 1400.0)
    tune(name, x, 8.0, settings=TuneSettings(T2_lo=1000.0, T2_hi=2000.0, T2_step=500.0))


def warm_parallel(jobs: int, *, verbose: bool = True, aot: bool = True) -> dict[str, float]:
    """:func:`warm` of every model (the closed loop's too), ``jobs`` models at a time, each in a fresh
    process (spawned: no numba state is inherited), the slowest first; returns seconds per model."""
    from beetleleg_gen.kernels import get_model, model_names

    names = sorted(model_names(include_variants=True), key=lambda n: -get_model(n).n) + [LOOP]
    took = {}
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as ex:
        futures = [(name, ex.submit(warm, [name], verbose=False, aot=aot)) for name in names]
        for name, f in futures:
            took[name] = f.result()[name]
            if verbose:
                print(f"warm: {name} kernels ready in {took[name]:.1f} s", flush=True)
    return took


def main(argv=None) -> int:
    ap = ArgumentParser(prog="python -m beetleleg_gen.warm", description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)),
                    help="models warmed at once, each in its own process (default: the usable cores)")
    ap.add_argument("--no-aot", action="store_true",
                    help="do not build the ahead-of-time run kernels (beetleleg_gen.aot)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        raise InputError(f"--jobs {args.jobs} is not allowed: give a whole number >= 1")
    if args.jobs == 1:
        warm(aot=not args.no_aot)
    else:
        t0 = time.perf_counter()
        warm_parallel(args.jobs, aot=not args.no_aot)
        print(f"warm: every model ready in {time.perf_counter() - t0:.1f} s ({args.jobs} at a time)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("python -m beetleleg_gen.warm", main))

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

The modules, in the order a bench uses them
-------------------------------------------
:mod:`~beetleleg_gen.bench.cli` (and ``__main__``)
    the command line; :mod:`~beetleleg_gen.bench.run` the whole bench;
:mod:`~beetleleg_gen.bench.config`
    constants (accuracy, steps, tolerances, goals), the benchmarked models, the settings;
:mod:`~beetleleg_gen.bench.machine`, :mod:`~beetleleg_gen.bench.timing`
    the machine; repeats, medians, spreads, load;
:mod:`~beetleleg_gen.bench.cases`, :mod:`~beetleleg_gen.bench.reference`, :mod:`~beetleleg_gen.bench.gate`
    the cases, the converged reference, the accuracy gate;
:mod:`~beetleleg_gen.bench.kernel_calls`
    every touch of the generated kernels' interface (names, argument order, array layouts);
:mod:`~beetleleg_gen.bench.contenders`
    numba kernels, the C harness, lambdify + solve_ivp, numpy RK4;
:mod:`~beetleleg_gen.bench.model_bench`, :mod:`~beetleleg_gen.bench.summary`
    one model's bench step by step; its ratios, flat keys, goals and notes;
:mod:`~beetleleg_gen.bench.tuning`
    the torque tuner one position after another (``tune``) against the lanes (``tune_lanes``);
:mod:`~beetleleg_gen.bench.one_time`, :mod:`~beetleleg_gen.bench.first_run`, :mod:`~beetleleg_gen.bench.llvm_ir`
    the one-time costs measured in fresh processes (``python -m beetleleg_gen.bench.first_run``);
:mod:`~beetleleg_gen.bench.report`
    ``bench.json`` and ``bench.txt``;
:mod:`~beetleleg_gen.bench.trig`, :mod:`~beetleleg_gen.bench.trig_study`, :mod:`~beetleleg_gen.bench.cold_start`
    the vectorisable sin/cos (error in ulp against mpmath, how a loop over it compiled), what it and the
    lane kernel change in a sweep against the libm kernels and the scalar path, and the cold first run of
    the kernels and their variants (each ``python -m``).

Importing this package imports none of them: ``python -m beetleleg_gen.bench.first_run`` measures a fresh
process's imports, which start after this package's.
"""

__all__: list[str] = []

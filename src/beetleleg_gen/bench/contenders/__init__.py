"""The contenders the generated kernels are measured against, one module each.

:mod:`~beetleleg_gen.bench.contenders.numba_kernels`
    the generated numba kernels themselves (one call per case, the batch kernel, thread control);
:mod:`~beetleleg_gen.bench.contenders.c_harness`
    the hand-written C of ``bench/`` (build, ctypes calls: scalar and lock-step SIMD);
:mod:`~beetleleg_gen.bench.contenders.lambdified`
    the model's equations from sympy, lambdified to numpy, as a user would write them;
:mod:`~beetleleg_gen.bench.contenders.solve_ivp`
    those equations with ``scipy.integrate.solve_ivp`` and terminal events;
:mod:`~beetleleg_gen.bench.contenders.numpy_rk4`
    those equations in the kernels' RK4 run loop written in Python.

Importing this package imports none of them (sympy and scipy are imported where they are used).
"""

__all__: list[str] = []

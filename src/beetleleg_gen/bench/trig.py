"""The vectorisable sin/cos of :mod:`beetleleg_gen.solvers.trig`: its error in ulp against ``mpmath`` and
how a loop over it compiled (packed ymm/zmm instructions, vector width in the LLVM IR).

``python -m beetleleg_gen.bench.trig [--quick]`` prints both as JSON; ``make bench`` puts them in
``bench.json`` (``trig``).

The error of a result ``v`` for the exact value ``e`` (mpmath at 200 bits) is ``|v - e| / ulp(e)``,
``ulp(e)`` the spacing of doubles at ``e``: below 0.5 is correctly rounded, below 1 is one of the two
doubles around ``e``.

Examples
--------
>>> import math
>>> ulp_error([0.5], [math.sin(0.5)], "sin") < 0.5, ulp_error([0.5], [0.4794255386], "sin") > 1e4
(True, True)
>>> [name for name, _ in samples(quick=True)]
['reduced |x| <= pi/4', '|x| <= 100 grid', '|x| <= 100 uniform', 'near k pi/2, |x| <= 100']
"""

from __future__ import annotations

import json
import math
import re
import sys

import numpy as np

__all__ = ["ulp_error", "samples", "accuracy", "vectorisation", "trig_report"]


def ulp_error(xs, values, fn: str) -> float:
    """Largest ``|value - fn(x)| / ulp(fn(x))`` over the points, ``fn`` ``"sin"`` or ``"cos"`` (mpmath)."""
    import mpmath

    f = {"sin": mpmath.sin, "cos": mpmath.cos}[fn]
    worst = 0.0
    with mpmath.workprec(200):
        for x, v in zip(xs, values):
            e = f(mpmath.mpf(float(x)))
            fe = float(e)
            if fe == 0.0:
                continue
            worst = max(worst, float(abs(mpmath.mpf(float(v)) - e) / math.ulp(fe)))
    return worst


def samples(quick: bool = False):
    """``[(name, xs)]``: the deterministic points measured (``quick``: ten times fewer)."""
    import mpmath

    k = 10 if quick else 1
    near = []
    with mpmath.workprec(200):
        for j in range(-63, 64):
            x = float(j * mpmath.pi / 2)
            near += [x, math.nextafter(x, math.inf), math.nextafter(x, -math.inf)]
    rng = np.random.default_rng(14)
    return [("reduced |x| <= pi/4", np.linspace(-math.pi / 4, math.pi / 4, 20001 // k)),
            ("|x| <= 100 grid", np.linspace(-100.0, 100.0, 40001 // k)),
            ("|x| <= 100 uniform", rng.uniform(-100.0, 100.0, 20000 // k)),
            ("near k pi/2, |x| <= 100", np.array(near))]


def _evaluate(xs):
    from beetleleg_gen.solvers.trig import cos_array, sin_array

    xs = np.ascontiguousarray(xs, dtype=np.float64)
    s, c = np.empty_like(xs), np.empty_like(xs)
    sin_array(xs, s)
    cos_array(xs, c)
    return s, c


def accuracy(quick: bool = False) -> dict:
    """Per sample: points, the largest error of vsin and vcos (ulp), and how many differ from libm's."""
    out = {}
    for name, xs in samples(quick):
        s, c = _evaluate(xs)
        out[name] = {"points": int(len(xs)), "sin_max_ulp": ulp_error(xs, s, "sin"),
                     "cos_max_ulp": ulp_error(xs, c, "cos"),
                     "differ_from_libm": int(np.sum(s != np.sin(xs)) + np.sum(c != np.cos(xs)))}
    out["max_ulp"] = max(max(v["sin_max_ulp"], v["cos_max_ulp"]) for v in out.values())
    return out


def vectorisation() -> dict:
    """How ``for i: out[i] = vsin(xs[i])`` compiled: packed double instructions on zmm/ymm/xmm registers,
    scalar double instructions, calls, and the vector widths of doubles in the LLVM IR."""
    from beetleleg_gen.solvers.trig import sin_array

    import numba

    from beetleleg_gen.bench.llvm_ir import vector_code

    fresh = numba.njit(sin_array.py_func)           # compiled here: numba shows no cached code
    xs = np.linspace(0.0, 1.0, 16)
    fresh(xs, np.empty_like(xs))
    v = vector_code(fresh)
    v["calls"] = len(re.findall(r"\bcall", fresh.inspect_asm(fresh.signatures[0])))
    return v


def trig_report(quick: bool = False) -> dict:
    """:func:`accuracy` and :func:`vectorisation` together, with the function's valid range."""
    from beetleleg_gen.solvers.trig import X_MAX

    return {"x_max_rad": X_MAX, "accuracy": accuracy(quick), "vectorisation": vectorisation()}


if __name__ == "__main__":
    print(json.dumps(trig_report("--quick" in sys.argv[1:]), indent=1))

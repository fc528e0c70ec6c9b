"""The fused multiply-add ``fma(a, b, c) = a*b + c`` rounded once, for numba code.

numba without ``fastmath`` never contracts ``a*b + c`` into one instruction (contraction would
change results between machines and between a scalar and a vectorised copy of the same line),
and it has no ``math.fma``. :func:`fma` is the LLVM intrinsic ``llvm.fma.f64``, whose result is
defined by IEEE 754 as the exact ``a*b + c`` correctly rounded: the same bits on every machine,
in a scalar loop and in a vectorised one (LLVM widens it to ``llvm.fma.v4f64``/``v8f64``, one
``vfmadd`` instruction on a CPU with FMA). On a CPU without FMA LLVM calls the C library's
``fma``, which is correctly rounded too: slower, same bits.

Only code written for it calls it (the vectorisable sin/cos, :mod:`.trig`); the generated
models' own arithmetic stays plain multiplies and adds.

Examples
--------
>>> from numba import njit
>>> @njit
... def residual(a, b):
...     return fma(a, b, -(a * b))      # the rounding error of the product a*b, exactly
>>> residual(0.1, 10.0), 0.1 * 10.0 - 1.0
(5.551115123125783e-17, 0.0)
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic

__all__ = ["fma"]


@intrinsic
def fma(typingctx, a, b, c):
    """``a*b + c`` with one rounding (float64 arguments; callable from numba code only)."""
    if not all(isinstance(t, types.Float) for t in (a, b, c)):
        return None
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)
    return sig, codegen

"""sin and cos that LLVM can vectorise: branch-free range reduction plus minimax polynomials.

numba's ``math.sin``/``math.cos`` become calls of ``llvm.sin.f64``, i.e. of the C library's
scalar ``sin``: on a machine without SVML (the pip llvmlite) a loop over them never vectorises,
and their last bit depends on the glibc. The functions here are plain IEEE arithmetic -- no call,
no branch, no table -- so inlined into a loop LLVM turns them into packed (ymm/zmm) instructions,
and every machine computes the same bits: the scalar and the lane kernels that use them are
bit-identical to each other.

The method (fdlibm's kernels, with a branch-free reduction that uses fused multiply-adds,
:func:`beetleleg_gen.solvers.fused.fma`: one rounding each, so the same bits everywhere):

1. **Reduction.** ``k = rint(x * 2/pi)`` (``fma(x, 2/pi, 1.5 * 2**52) - 1.5 * 2**52``: round to
   nearest even, no call) and ``r = x - k*pi/2`` with pi/2 = :data:`PIO2_HI` + :data:`PIO2_MID` +
   :data:`PIO2_LO` (each the double nearest the rest of pi/2). ``fma(-k, PIO2_HI, x)`` is exact
   (the exact difference is a multiple of 2**-53 below 1 in magnitude), the product ``k*PIO2_MID``
   is split exactly into ``m + me`` by one more fma, and Knuth's TwoSum carries the rounding error
   of the subtraction into a tail: ``r + rt`` is a double-double to about 2**-140 relative to
   pi/2 -- enough for every double below :data:`X_MAX` (the worst case there, the double nearest
   a multiple of pi/2, cancels 61 bits).
2. **Kernels** on ``|r| <= pi/4``: sin by a degree-13 odd polynomial, cos by a degree-14 even
   one, fdlibm's minimax coefficients (error of the polynomials below 2**-57 relative) in
   Horner's form with fused multiply-adds, the tail ``rt`` added in first order; cos's
   ``1 - r*r/2`` formed exactly (``w = 1 - hz`` plus the rounding error ``(1 - w) - hz``), which
   is what keeps it within an ulp without fdlibm's branch.
3. **Quadrant.** ``k mod 4`` picks sin or cos of ``r`` and the sign, by selects (``a if c else b``
   on floats compiles to a ``select``, vectorisable), never by a branch.

Beyond :data:`X_MAX` (about 1.6e6 rad: a diverged run, never a joint angle) the reduction is not
exact and the result is NaN, as for an infinite or NaN argument: a run reaching it ends
``non_finite``.

Accuracy, measured against ``mpmath`` (``python -m beetleleg_gen.bench.trig``): at most 1 ulp
(the correctly rounded result or its neighbour) on the reduced range and over ``|x| <= 100``;
the test ``tests/runtime/test_trig.py`` pins it on a dense deterministic sample.

Examples
--------
>>> import math
>>> vsin(0.5) == math.sin(0.5), vcos(0.0), vsin(-0.0)
(True, 1.0, -0.0)
>>> abs(vsin(100.0) - math.sin(100.0)) <= math.ulp(math.sin(100.0))
True
>>> math.isnan(vcos(math.inf)), math.isnan(vsin(2.0 * X_MAX))
(True, True)
"""

from __future__ import annotations

import math

from numba import njit

from beetleleg_gen.solvers.fused import fma

__all__ = ["vsincos", "vsin", "vcos", "ssincos", "ssin", "scos", "X_MAX", "INV_PIO2", "PIO2_HI", "PIO2_MID", "PIO2_LO",
           "SIN_COEFFS", "COS_COEFFS", "sin_array", "cos_array"]

#: 2/pi rounded to double
INV_PIO2 = float.fromhex("0x1.45f306dc9c883p-1")
#: pi/2 ~ PIO2_HI + PIO2_MID + PIO2_LO, each the double nearest what the ones before leave of pi/2
PIO2_HI = float.fromhex("0x1.921fb54442d18p+0")
PIO2_MID = float.fromhex("0x1.1a62633145c07p-54")
PIO2_LO = float.fromhex("-0x1.f1976b7ed8fbcp-110")
#: the reduction is exact for |x| below this: 2**20 * pi/2 (rad)
X_MAX = 1647099.3291652855
#: rint(t) = (t + ROUND) - ROUND for |t| < 2**51 in round-to-nearest
_ROUND = 6755399441055744.0

#: sin(r) ~ r + S1 r^3 + ... + S6 r^13 on |r| <= pi/4 (fdlibm's minimax coefficients)
SIN_COEFFS = tuple(float.fromhex(h) for h in (
    "-0x1.5555555555549p-3", "0x1.111111110f8a6p-7", "-0x1.a01a019c161d5p-13",
    "0x1.71de357b1fe7dp-19", "-0x1.ae5e68a2b9cebp-26", "0x1.5d93a5acfd57cp-33"))
#: cos(r) ~ 1 - r^2/2 + C1 r^4 + ... + C6 r^14 on |r| <= pi/4 (fdlibm's minimax coefficients)
COS_COEFFS = tuple(float.fromhex(h) for h in (
    "0x1.555555555554cp-5", "-0x1.6c16c16c15177p-10", "0x1.a01a019cb1590p-16",
    "-0x1.27e4f809c52adp-22", "0x1.1ee9ebdb4b1c4p-29", "-0x1.8fae9be8838d4p-37"))
_S1, _S2, _S3, _S4, _S5, _S6 = SIN_COEFFS
_C1, _C2, _C3, _C4, _C5, _C6 = COS_COEFFS


@njit(cache=False, inline='always')
def vsincos(x):
    """``(sin(x), cos(x))``, each within 1 ulp for ``|x| < X_MAX`` (NaN beyond, as for inf and NaN).

    One flat body (reduction, both kernels, quadrant) and one inlined copy per angle: numba inlines
    ``inline='always'`` functions in its own IR and types every copy again, so nested helpers or one
    call for the sine and another for the cosine multiply the compile time of a kernel.

    Parameters
    ----------
    x : float
        Angle (rad).

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> vsincos(1.0) == (0.8414709848078965, 0.5403023058681398)
    True
    """
    # reduction: x = k pi/2 + r + rt, |r| <= ~pi/4
    k = fma(x, INV_PIO2, _ROUND) - _ROUND
    k = k if abs(x) < X_MAX else math.nan    # beyond, as for inf and NaN: every result NaN
    r1 = fma(-k, PIO2_HI, x)               # exact: a multiple of 2**-53 below 1
    m = k * PIO2_MID
    me = fma(k, PIO2_MID, -m)              # k * PIO2_MID = m + me exactly
    a = r1 - m                             # r1 - m = a + e exactly (Knuth's TwoSum, any order)
    bb = r1 - a
    e = (r1 - (a + bb)) + (bb - m)
    tail = (e - me) - k * PIO2_LO
    r = a + tail
    rt = (a - r) + tail
    # kernels on |r| <= pi/4 (Horner, fused), the tail rt in first order
    z = r * r
    v = z * r
    ps = fma(z, fma(z, fma(z, fma(z, _S6, _S5), _S4), _S3), _S2)
    s = r - fma(-v, _S1, fma(z, fma(-v, ps, 0.5 * rt), -rt))
    pc = z * fma(z, fma(z, fma(z, fma(z, fma(z, _C6, _C5), _C4), _C3), _C2), _C1)
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + fma(z, pc, -(r * rt)))
    # quadrant k mod 4 by selects (bitwise | of comparisons: a short-circuit `or` is a branch, which can
    # keep a large loop around this from vectorising)
    j = fma(-4.0, fma(k, 0.25, _ROUND) - _ROUND, k)   # k - 4 rint(k/4), exactly: -2, -1, 0, 1 or 2
    aj = abs(j)
    swap = aj == 1.0                                  # k odd: sine and cosine trade places
    two = aj == 2.0
    sv = c if swap else s
    cv = s if swap else c
    sv = -sv if (j < 0.0) | two else sv               # k mod 4 in {2, 3}
    cv = -cv if (j > 0.0) | two else cv               # k mod 4 in {1, 2}
    return (x if x == 0.0 else sv), cv                # x == 0.0: keeps the sign of zero


@njit(cache=False, inline='always')
def vsin(x):
    """sin(x): :func:`vsincos`'s first value.

    Examples
    --------
    >>> vsin(1.0) == 0.8414709848078965
    True
    """
    return vsincos(x)[0]


@njit(cache=False, inline='always')
def vcos(x):
    """cos(x): :func:`vsincos`'s second value.

    Examples
    --------
    >>> vcos(1.0) == 0.5403023058681398
    True
    """
    return vsincos(x)[1]


#: the same functions not inlined into numba's IR: for scalar kernels, where an inlined copy per angle and
#: right-hand side would multiply the compile time (numba types each copy again); same arithmetic, same bits
ssincos = njit(cache=False)(vsincos.py_func)
ssin = njit(cache=False)(vsin.py_func)
scos = njit(cache=False)(vcos.py_func)


@njit(cache=False)
def sin_array(xs, out):
    """``out[i] = vsin(xs[i])``: a loop LLVM vectorises (see ``python -m beetleleg_gen.bench.trig``).

    Examples
    --------
    >>> import numpy as np
    >>> xs = np.array([0.0, 1.0, -2.5]); out = np.empty(3)
    >>> sin_array(xs, out); bool(np.all(np.abs(out - np.sin(xs)) <= np.spacing(np.abs(np.sin(xs)))))
    True
    """
    for i in range(xs.shape[0]):
        out[i] = vsin(xs[i])


@njit(cache=False)
def cos_array(xs, out):
    """``out[i] = vcos(xs[i])``, as :func:`sin_array`.

    Examples
    --------
    >>> import numpy as np
    >>> xs = np.array([0.0, 1.0, -2.5]); out = np.empty(3)
    >>> cos_array(xs, out); float(out[0])
    1.0
    """
    for i in range(xs.shape[0]):
        out[i] = vcos(xs[i])

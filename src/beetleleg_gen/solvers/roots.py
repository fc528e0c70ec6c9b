"""Root finding inside one step: where a stop constraint reaches zero.

Model-independent numba code in *reverse communication*: the generated kernels
own the loop and evaluate their constraint where :func:`illinois_next` asks,
then report the value with :func:`illinois_told` (no function is passed into
compiled code, so every kernel that uses this stays cacheable by numba). The
state is a tuple ``(a, b, fa, fb, side)``: the bracket with ``g(a) > 0 >= g(b)``.

Examples
--------
>>> st = illinois_start(1.0, 0.25, -0.75)          # g(t) = 0.25 - t^2 on (0, 1]
>>> for _ in range(200):
...     if illinois_width(st) <= 1e-14:
...         break
...     t = illinois_next(st)
...     st = illinois_told(st, t, 0.25 - t * t)
>>> round(illinois_root(st), 12)
0.5
"""

from __future__ import annotations

from numba import njit

__all__ = ["illinois_start", "illinois_width", "illinois_next", "illinois_told", "illinois_root"]


@njit(cache=False, inline='always')
def illinois_start(h, ga, gb):
    """The bracket ``(0, h]`` with ``g(0) = ga > 0`` and ``g(h) = gb <= 0``."""
    return (0.0, h, ga, gb, 0.0)


@njit(cache=False, inline='always')
def illinois_width(st):
    """Width of the bracket."""
    return st[1] - st[0]


@njit(cache=False, inline='always')
def illinois_next(st):
    """Where to evaluate g next: the regula falsi point, or the midpoint when it falls outside."""
    a, b, fa, fb, _ = st
    c = (a * fb - b * fa) / (fb - fa)
    if not (c > a and c < b):
        c = 0.5 * (a + b)
    return c


@njit(cache=False, inline='always')
def illinois_told(st, c, fc):
    """The bracket after ``g(c) = fc``; the end kept twice in a row has its value halved (Illinois)."""
    a, b, fa, fb, side = st
    if fc <= 0.0:
        b = c
        fb = fc
        if side == -1.0:
            fa *= 0.5
        side = -1.0
    else:
        a = c
        fa = fc
        if side == 1.0:
            fb *= 0.5
        side = 1.0
    return (a, b, fa, fb, side)


@njit(cache=False, inline='always')
def illinois_root(st):
    """The smallest time found with ``g <= 0``: a stop is never reported before its constraint fired."""
    return st[1]

"""The vectorisable sin/cos (beetleleg_gen.solvers.trig): within 1 ulp of mpmath on dense deterministic
samples, its constants what their definitions say, its special values, and a loop over it vectorised."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from beetleleg_gen import solvers
from beetleleg_gen.bench.trig import samples, ulp_error, vectorisation
from beetleleg_gen.solvers import trig


def _both(xs):
    xs = np.ascontiguousarray(xs, dtype=np.float64)
    s, c = np.empty_like(xs), np.empty_like(xs)
    trig.sin_array(xs, s)
    trig.cos_array(xs, c)
    return s, c


@pytest.mark.parametrize("quick", [pytest.param(True, id="quick"),
                                   pytest.param(False, id="dense", marks=pytest.mark.slow)])
def test_within_one_ulp_of_mpmath(quick):
    for name, xs in samples(quick):
        s, c = _both(xs)
        assert ulp_error(xs, s, "sin") <= 1.0, name
        assert ulp_error(xs, c, "cos") <= 1.0, name


def test_ulp_error_sees_a_one_ulp_miss():
    x = np.array([1.0])
    assert ulp_error(x, [math.nextafter(math.sin(1.0), 2.0) + math.ulp(math.sin(1.0))], "sin") > 1.0


def test_reduction_constants_are_pi_over_2_in_three_nearest_doubles():
    with mpmath.workprec(300):
        rest = mpmath.pi / 2
        for part in (trig.PIO2_HI, trig.PIO2_MID, trig.PIO2_LO):
            assert part == float(rest)                                   # the double nearest the rest
            rest -= mpmath.mpf(part)
        assert abs(rest) < mpmath.ldexp(1, -160)
        assert trig.INV_PIO2 == float(2 / mpmath.pi)
        assert trig.X_MAX == float(2**20 * mpmath.pi / 2)


def test_fma_rounds_once():
    from numba import njit

    from beetleleg_gen.solvers.fused import fma

    f = njit(lambda a, b, c: fma(a, b, c))
    with mpmath.workprec(200):
        assert f(0.1, 10.0, -1.0) == float(mpmath.mpf(0.1) * 10 - 1) == 2.0**-54   # lost by a*b + c
    assert 0.1 * 10.0 - 1.0 == 0.0
    a = 1.0 + 2.0**-30
    assert f(a, a, -1.0) == 2.0**-29 + 2.0**-60                          # exact here: a*a rounds off 2**-60


def test_same_bits_on_a_cpu_without_fma():
    """A generic x86-64 target has no FMA instruction: LLVM calls the C library's fma, also correctly
    rounded, so every result is the same (checked in a child process compiled for that target)."""
    import subprocess
    import sys

    xs = np.linspace(-100.0, 100.0, 1001)
    s, c = _both(xs)
    code = ("import numpy as np, sys; from beetleleg_gen.solvers import trig\n"
            "xs = np.linspace(-100.0, 100.0, 1001); s = np.empty_like(xs); c = np.empty_like(xs)\n"
            "trig.sin_array(xs, s); trig.cos_array(xs, c); sys.stdout.write((s.tobytes() + c.tobytes()).hex())")
    env = {**__import__("os").environ, "NUMBA_CPU_NAME": "x86-64", "NUMBA_CPU_FEATURES": ""}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert bytes.fromhex(out.stdout) == s.tobytes() + c.tobytes()


def test_polynomials_approximate_sin_and_cos_to_below_2_to_minus_57_relative():
    rs = np.linspace(1e-3, math.pi / 4, 400)
    with mpmath.workprec(200):
        for r in rs:
            R = mpmath.mpf(float(r))
            ps = R + sum(mpmath.mpf(c) * R ** (2 * i + 3) for i, c in enumerate(trig.SIN_COEFFS))
            pc = 1 - R * R / 2 + sum(mpmath.mpf(c) * R ** (2 * i + 4) for i, c in enumerate(trig.COS_COEFFS))
            assert abs(ps / mpmath.sin(R) - 1) < 2.0**-57
            assert abs(pc / mpmath.cos(R) - 1) < 2.0**-57


def test_special_values():
    xs = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, trig.X_MAX, -2 * trig.X_MAX, 1e300])
    s, c = _both(xs)
    assert s[0] == 0.0 and math.copysign(1.0, s[0]) == 1.0
    assert s[1] == 0.0 and math.copysign(1.0, s[1]) == -1.0
    assert c[0] == 1.0 and c[1] == 1.0
    assert np.all(np.isnan(s[2:])) and np.all(np.isnan(c[2:]))
    below = math.nextafter(trig.X_MAX, 0.0)
    s, c = _both([below])
    assert abs(s[0] - math.sin(below)) <= math.ulp(s[0]) and abs(c[0] - math.cos(below)) <= math.ulp(c[0])


def test_scalar_calls_equal_the_vectorised_loop_bit_for_bit():
    xs = np.linspace(-100.0, 100.0, 1003)             # not a multiple of the vector width: a scalar tail
    s, c = _both(xs)
    assert [trig.vsin(float(x)) for x in xs] == s.tolist()
    assert [trig.vcos(float(x)) for x in xs] == c.tolist()


def test_a_loop_over_it_vectorises():
    v = vectorisation()
    assert v["vectorised"], v
    assert v["packed_pd_ymm"] + v["packed_pd_zmm"] > 20, v


def test_solver_hash_covers_the_trig_module():
    assert "trig.py" in solvers.SOURCES

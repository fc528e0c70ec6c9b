"""Exact evaluation of a chain's trigonometric expressions at rational points.

The equations of motion of a planar chain are polynomials in the parameters
(lengths, masses, ``g``), the rates, the torques and the sines and cosines of
integer combinations of the joint angles (plus constant offsets). Two such
expressions are compared here by evaluating both **exactly**, in rational
arithmetic (:class:`fractions.Fraction`), at random points where every sine and
cosine is rational:

* each joint's *offset angle* ``psi_i = theta_i + offset_i`` is put on the
  rational parametrisation of the circle, ``cos psi = (1 - t^2)/(1 + t^2)``,
  ``sin psi = 2 t/(1 + t^2)`` with ``t`` a random rational, so ``e^{i psi_i}``
  is a Gaussian rational ``z_i``;
* ``sin``/``cos`` of ``sum_i k_i theta_i + c`` (integer ``k_i``) is then the
  imaginary/real part of ``prod_i z_i^k_i * e^{i (c - sum_i k_i offset_i)}``;
  the remaining constant is a multiple of pi/2 (sympy peels such multiples
  off a trigonometric argument), whose exponential is ``1, i, -1`` or ``-i``;
* every other symbol (length, mass, rate, torque ...) is a random rational.

No rounding happens anywhere, so a difference that is not zero at a point
proves the two expressions differ. Agreement at random points is the standard
randomized identity test (Schwartz--Zippel): a non-zero polynomial of degree
``d`` vanishes at a point drawn from a set of ``S`` values per variable with
probability at most ``d/S``. Here ``S`` is about ``10^12`` (``a/b`` with ``a, b``
up to :data:`DRAW`), and ``d`` -- after the substitution ``t`` for each angle and
clearing the denominators ``1 + t^2`` -- is about ``4n`` plus the degree in the
parameters and rates, below 100 for chains up to about 20 links; agreement at a
few points means identity with a false-pass probability far below ``10^-9``.

Examples
--------
>>> import sympy as sp
>>> th, l = sp.Symbol("theta", real=True), sp.Symbol("l", positive=True)
>>> pt = RationalPoint.random([th], [sp.pi], [l], seed=3)
>>> lhs = l * sp.sin(2 * th)
>>> rhs = 2 * l * sp.sin(th) * sp.cos(th)
>>> pt.value(lhs) == pt.value(rhs)
True
>>> pt.value(lhs) == pt.value(l * sp.sin(th))
False
"""

from __future__ import annotations

import random
from fractions import Fraction

import sympy as sp

__all__ = ["RationalPoint", "Unsupported"]

#: numerators and denominators of the random rationals are drawn from [1, DRAW]
DRAW = 10**6


class Unsupported(ValueError):
    """An expression the exact evaluator cannot evaluate (a node it does not know)."""


def _gmul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def _gpow(z, k: int):
    """``z**k`` for a Gaussian rational on the unit circle (a negative power is the conjugate's)."""
    if k < 0:
        z, k = (z[0], -z[1]), -k
    out = (Fraction(1), Fraction(0))
    while k:
        if k & 1:
            out = _gmul(out, z)
        z = _gmul(z, z)
        k >>= 1
    return out


_QUARTER = ((1, 0), (0, 1), (-1, 0), (0, -1))  # e^{i m pi/2}


class RationalPoint:
    """A point where a chain's expressions evaluate exactly (see the module docstring).

    Parameters
    ----------
    angles : list of sympy.Symbol
        The joint angles ``theta_i``.
    offsets : list of sympy.Expr
        Each joint's constant offset, a rational multiple of pi.
    circle : list of (Fraction, Fraction)
        ``(cos psi_i, sin psi_i)`` of each offset angle ``psi_i = theta_i + offset_i``.
    values : dict
        A rational value for every other symbol.
    """

    def __init__(self, angles, offsets, circle, values):
        self.angles = list(angles)
        self.index = {a: i for i, a in enumerate(self.angles)}
        self.offsets = [sp.nsimplify(o / sp.pi) for o in offsets]
        if any(not o.is_Rational for o in self.offsets):
            raise ValueError(f"offsets must be rational multiples of pi: {offsets}")
        self.circle = [(Fraction(c), Fraction(s)) for c, s in circle]
        self.values = {k: Fraction(v) for k, v in values.items()}
        self._memo: dict = {}
        self._exp: dict = {}

    @classmethod
    def random(cls, angles, offsets, symbols, seed: int) -> "RationalPoint":
        """A point drawn from ``random.Random(seed)``: deterministic for a seed.

        ``symbols`` (lengths, masses, rates ...) get positive rationals ``a/b``;
        each angle gets ``t = a/b`` with a random sign.
        """
        rng = random.Random(seed)
        circle = []
        for _ in angles:
            t = Fraction(rng.randint(1, DRAW), rng.randint(1, DRAW)) * rng.choice((-1, 1))
            d = 1 + t * t
            circle.append(((1 - t * t) / d, 2 * t / d))
        values = {s: Fraction(rng.randint(1, DRAW), rng.randint(1, DRAW)) for s in symbols}
        return cls(angles, offsets, circle, values)

    def angle_values(self) -> list[float]:
        """The joint angles of the point, in rad (floats: for messages and numeric use)."""
        import math

        return [math.atan2(s, c) - float(o) * math.pi for (c, s), o in zip(self.circle, self.offsets)]

    def _exponential(self, arg):
        """``e^{i arg}`` as a Gaussian rational."""
        hit = self._exp.get(arg)
        if hit is not None:
            return hit
        ks = [0] * len(self.angles)
        const = sp.Integer(0)
        for term in sp.Add.make_args(sp.expand(arg)):
            coeff, rest = term.as_coeff_Mul()
            if rest in self.index:
                if not coeff.is_Integer:
                    raise Unsupported(f"non-integer multiple of an angle in {arg}")
                ks[self.index[rest]] += int(coeff)
            elif rest == sp.pi:
                const += coeff
            else:
                raise Unsupported(f"cannot evaluate sin/cos of {arg} exactly")
        r = const - sum((k * o for k, o in zip(ks, self.offsets)), sp.Integer(0))
        if not (2 * r).is_Integer:
            raise Unsupported(f"constant {r}*pi in sin/cos({arg}) is not a multiple of pi/2")
        z = _QUARTER[int(2 * r) % 4]
        z = (Fraction(z[0]), Fraction(z[1]))
        for zi, k in zip(self.circle, ks):
            if k:
                z = _gmul(z, _gpow(zi, k))
        self._exp[arg] = z
        return z

    def value(self, expr) -> Fraction:
        """The exact value of ``expr`` at this point.

        Raises
        ------
        Unsupported
            For a node other than numbers, symbols, sums, products, integer
            powers, ``sin`` and ``cos`` (a bare joint angle, say).
        ZeroDivisionError
            When a denominator vanishes at the point.
        """
        memo = self._memo
        hit = memo.get(expr)
        if hit is not None:
            return hit
        if expr.is_Rational:
            out = Fraction(int(expr.p), int(expr.q))
        elif expr.is_Symbol:
            if expr not in self.values:
                raise Unsupported(f"no value for symbol {expr} (a bare joint angle outside sin/cos?)")
            out = self.values[expr]
        elif expr.is_Add:
            out = sum((self.value(a) for a in expr.args), Fraction(0))
        elif expr.is_Mul:
            out = Fraction(1)
            for a in expr.args:
                out *= self.value(a)
        elif expr.is_Pow and expr.exp.is_Integer:
            out = self.value(expr.base) ** int(expr.exp)
        elif isinstance(expr, (sp.sin, sp.cos)):
            z = self._exponential(expr.args[0])
            out = z[1] if isinstance(expr, sp.sin) else z[0]
        else:
            raise Unsupported(f"cannot evaluate {type(expr).__name__} node {expr} exactly")
        memo[expr] = out
        return out

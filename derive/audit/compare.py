"""Printed against derived: one expression (or matrix) compared exactly and numerically.

:func:`compare` evaluates both sides at seeded random points (30 digits; the
coefficient symbols of a solved item may be replaced by their derived values
first) and, when they agree, proves the difference zero: expansion, then
``cancel``, then reduction by ``sin^2 + cos^2 = 1``, then ``simplify``. A
mismatch lists the terms only one side has.

Examples
--------
>>> import sympy as sp
>>> x, y = sp.symbols("x y")
>>> compare(sp.sin(x + y), sp.sin(x) * sp.cos(y) + sp.cos(x) * sp.sin(y))["match"]
True
>>> r = compare(x + 2 * y, x + 3 * y)
>>> r["match"], r["printed_only"], r["derived_only"]
(False, ['2*y'], ['3*y'])
>>> numeric_equal(sp.Symbol("k") * x, 2 * x, {sp.Symbol("k"): sp.Integer(2)})
True
"""

from __future__ import annotations

import random

import sympy as sp

__all__ = ["as_list", "compare", "exact_equal", "numeric_equal", "terms"]


def as_list(e) -> list:
    """The entries of a matrix, or ``[e]`` for one expression."""
    if isinstance(e, sp.MatrixBase):
        return list(e)
    return [sp.sympify(e)]


def terms(e) -> set:
    """The terms of ``e`` after expanding products and trigonometric sums."""
    return set(sp.Add.make_args(sp.expand(sp.expand_trig(sp.expand(e)))))


def _random_points(symbols, n=3, seed=1992):
    rng = random.Random(seed + len(symbols))
    pts = []
    for _ in range(n):
        pts.append({s: sp.Float(rng.uniform(0.3, 1.7), 30) for s in sorted(symbols, key=str)})
    return pts


def numeric_equal(a, b, subs_real=None) -> bool:
    """Equal at random points (after substituting ``subs_real`` for generic symbols)."""
    pairs = [(x, y) for x, y in zip(as_list(a), as_list(b)) if x - y != 0]
    if not pairs:
        return True
    syms = set()
    for x, y in pairs:
        syms |= x.free_symbols | y.free_symbols
    if subs_real:
        used = [k for k in subs_real if k in syms]
        for k in used:
            syms |= subs_real[k].free_symbols
        syms -= set(used)
    else:
        used = []
    for pt in _random_points(syms):
        at = dict(pt)
        for k in used:
            at[k] = subs_real[k].xreplace(pt).evalf(30)
        for x, y in pairs:
            xv = complex(x.xreplace(at).evalf(30))
            yv = complex(y.xreplace(at).evalf(30))
            if abs(xv - yv) > 1e-12 * (1 + abs(xv) + abs(yv)):
                return False
    return True


def _zero_mod_pythagoras(d) -> bool:
    """Exact zero test: numerator as a polynomial in sin/cos of the angles, reduced by sin^2 + cos^2 = 1."""
    num = sp.numer(sp.together(sp.expand_trig(d)))
    angles = sorted({a for f in num.atoms(sp.sin, sp.cos) for a in [f.args[0]]}, key=str)
    if any(not a.is_Symbol for a in angles):
        return False
    rep, rels = {}, []
    for a in angles:
        sa, ca = sp.Dummy(f"s_{a}"), sp.Dummy(f"c_{a}")
        rep[sp.sin(a)], rep[sp.cos(a)] = sa, ca
        rels.append((sa, sa ** 2 + ca ** 2 - 1))
    num = sp.expand(num.xreplace(rep))
    if num.atoms(sp.sin, sp.cos):
        return False
    for sa, rel in rels:
        if num == 0:
            break
        num = sp.expand(sp.rem(num, rel, sa))
    return num == 0


def exact_equal(a, b) -> bool:
    """Entry by entry, is ``a - b`` provably zero?"""
    for x, y in zip(as_list(a), as_list(b)):
        d = x - y
        if d == 0:
            continue
        d = sp.expand(sp.expand_trig(sp.expand(d)))
        if d == 0:
            continue
        if sp.cancel(sp.together(d)) == 0 or _zero_mod_pythagoras(d):
            continue
        if sp.simplify(d) != 0:
            return False
    return True


def _differing_terms(pl, dl, subs_real) -> tuple[list, list]:
    p_only, d_only = [], []
    for idx, (x, y) in enumerate(zip(pl, dl)):
        if numeric_equal(x, y, subs_real):
            continue
        if x.count_ops() + y.count_ops() > 400:
            p_only.append(f"[{idx}] (too large to list terms)")
            continue
        tp, td = terms(x), terms(y)
        pre = f"[{idx}] " if len(pl) > 1 else ""
        p_only += [pre + str(t) for t in sorted(tp - td, key=str)]
        d_only += [pre + str(t) for t in sorted(td - tp, key=str)]
    return p_only, d_only


def compare(printed, derived, subs_real=None) -> dict:
    """Compare two expressions (or matrices).

    Parameters
    ----------
    printed, derived : sympy expression or Matrix
    subs_real : dict, optional
        Generic coefficient symbol -> derived value, for the numeric check.

    Returns
    -------
    dict
        ``match`` (exact and numeric), ``exact``, ``numeric``,
        ``printed_only`` / ``derived_only`` (terms one side has, as strings).
    """
    pl, dl = as_list(printed), as_list(derived)
    if len(pl) != len(dl):
        return {"match": False, "exact": False, "numeric": False,
                "printed_only": [f"shape {len(pl)}"], "derived_only": [f"shape {len(dl)}"]}
    numeric = numeric_equal(printed, derived, subs_real)
    exact = exact_equal(printed, derived) if numeric else False
    p_only, d_only = [], []
    if not (numeric and exact):
        p_only, d_only = _differing_terms(pl, dl, subs_real)
    return {"match": bool(numeric and exact), "exact": bool(exact), "numeric": bool(numeric),
            "printed_only": p_only, "derived_only": d_only}

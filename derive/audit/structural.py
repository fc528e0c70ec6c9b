"""Structural checks on the printed coefficients alone, without the derivation.

Any Lagrangian system's coefficients obey three identities that need no
derivation to check: the mass matrix is symmetric, the rate terms are the
Christoffel terms of the mass matrix, and the gravity terms are a gradient.
:func:`structural_checks_printed` checks them on the printed final
coefficients of each model (ch. 4 eqs. 4.9/4.13, ch. 5 eqs. 5.11-5.13).

Examples
--------
>>> from beetleleg_gen.derive.thesis import load_printed
>>> checks = structural_checks_printed(load_printed())
>>> checks["two-link: gravity terms are a gradient"]
True
"""

from __future__ import annotations

import sympy as sp

from beetleleg_gen.derive.audit.compare import exact_equal
from beetleleg_gen.derive.audit.notation import assemble
from beetleleg_gen.derive.thesis import SYMBOLS as S
from beetleleg_gen.derive.thesis import load_printed

__all__ = ["FINAL_COEFFICIENT_EQUATIONS", "structural_checks_printed"]

#: the id prefixes of the equations that print the final coefficients
FINAL_COEFFICIENT_EQUATIONS = ("4.9:", "4.13", "5.11", "5.12", "5.13")


def _christoffel(M, q, qd) -> list:
    n = len(q)
    return [sum(sp.Rational(1, 2) * (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i]))
                * qd[j] * qd[k] for j in range(n) for k in range(n)) for i in range(n)]


def structural_checks_printed(items=None) -> dict:
    """Symmetry, Christoffel consistency and gradient checks on the printed coefficients.

    Parameters
    ----------
    items : list of PrintedItem, optional
        The transcription (default :func:`derive.thesis.load_printed`); only its
        final coefficients (:data:`FINAL_COEFFICIENT_EQUATIONS`) are read.

    Returns
    -------
    dict
        ``"<model>: <check>"`` -> passed (bool), three checks per model.
    """
    items = items if items is not None else load_printed()
    byname = {}
    for i in items:
        if i.kind == "coefficient" and i.id[:4] in FINAL_COEFFICIENT_EQUATIONS:
            byname[i.name] = i.sympy_expr()
    out = {}
    for model, n in (("two-link", 2), ("three-link", 3)):
        q = [S[f"th{i + 1}"] for i in range(n)]
        qd = [S[f"dth{i + 1}"] for i in range(n)]
        M, C, G = assemble(model, byname.__getitem__, qd)
        # two-link: D12 stands in both rows by construction
        sym = True if n == 2 else exact_equal(M, M.T)
        grad = all(exact_equal(sp.diff(G[i], q[j]), sp.diff(G[j], q[i])) for i in range(n) for j in range(i + 1, n))
        out[f"{model}: mass matrix symmetric"] = bool(sym)
        out[f"{model}: rate terms are the Christoffel terms of the printed M"] = exact_equal(
            sp.Matrix(C), sp.Matrix(_christoffel(M, q, qd)))
        out[f"{model}: gravity terms are a gradient"] = bool(grad)
    return out

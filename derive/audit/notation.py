"""The thesis's coefficient notation: which printed names make up M, C and G.

Chapter 4 writes the two-link equations of motion with ``D11, D12, D22``
(mass matrix), ``D122, D112, D211`` (rate products) and ``D1, D2`` (gravity).
Chapter 5 writes the three-link ones row by row (``a`` for T1, ``b`` for T2,
``c`` for T3) with ten coefficients each: 1-3 the mass-matrix row, 4-9 the
coefficients of the rate products in :data:`RATE_PAIRS`, 10 gravity.

Examples
--------
>>> from beetleleg_gen.derive.thesis import SYMBOLS as S
>>> M, C, G = assemble("two-link", S.__getitem__, [S["dth1"], S["dth2"]])
>>> M
Matrix([
[D11, D12],
[D12, D22]])
>>> C, G
([D112*dth1*dth2 + D122*dth2**2, D211*dth1**2], [D1, D2])
>>> COEFFICIENTS["three-link"][:4], RATE_PAIRS[3]
(('a1', 'a2', 'a3', 'a4'), (0, 1))
"""

from __future__ import annotations

from typing import Callable

import sympy as sp

__all__ = ["COEFFICIENTS", "RATE_PAIRS", "TWO_LINK_RATES", "assemble", "coefficient_values"]

#: the rate product (j, k) -- qdot_j qdot_k, 0-based -- of three-link coefficient 4..9
RATE_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))

#: two-link rate coefficients: name -> (row, j, k) of qdot_j qdot_k in C_row
TWO_LINK_RATES = {"D122": (0, 1, 1), "D112": (0, 0, 1), "D211": (1, 0, 0)}

#: the printed coefficient names of each model, in the thesis's order
COEFFICIENTS = {
    "two-link": ("D11", "D12", "D22", "D122", "D112", "D211", "D1", "D2"),
    "three-link": tuple(f"{row}{i}" for row in "abc" for i in range(1, 11)),
}


def assemble(model: str, coefficient: Callable[[str], sp.Expr], qd) -> tuple:
    """M, C and G of a model from its printed coefficients.

    Parameters
    ----------
    model : {"two-link", "three-link"}
    coefficient : callable
        Printed name (``"D11"``, ``"a4"``, ...) -> its value (a symbol, the
        printed expression, ...).
    qd : sequence of sympy expressions
        The joint rates.

    Returns
    -------
    tuple
        ``(M, C, G)``: the mass matrix (``Matrix``), the rate terms and the
        gravity terms (lists, one entry per row).
    """
    c = coefficient
    if model == "two-link":
        M = sp.Matrix([[c("D11"), c("D12")], [c("D12"), c("D22")]])
        C = [sum(c(name) * qd[j] * qd[k] for name, (row, j, k) in TWO_LINK_RATES.items() if row == i)
             for i in (0, 1)]
        return M, C, [c("D1"), c("D2")]
    M = sp.Matrix(3, 3, lambda r, col: c(f"{'abc'[r]}{col + 1}"))
    C = [sum(c(f"{row}{k + 4}") * qd[a] * qd[b] for k, (a, b) in enumerate(RATE_PAIRS)) for row in "abc"]
    return M, C, [c(f"{row}10") for row in "abc"]


def coefficient_values(M, rate: Callable[[int, int, int], sp.Expr], G) -> dict:
    """Printed coefficient name -> value, from a derived M, rate coefficients and G.

    Parameters
    ----------
    M : Matrix
        The mass matrix (2x2 or 3x3: the model follows from its size).
    rate : callable
        ``rate(i, j, k)``: the coefficient of ``qdot_j qdot_k`` in ``C_i`` (0-based).
    G : sequence
        The gravity terms.

    Returns
    -------
    dict
        In the order of :data:`COEFFICIENTS`.

    Examples
    --------
    >>> import sympy as sp
    >>> values = coefficient_values(sp.eye(2), lambda i, j, k: 10 * i + j + k, [7, 8])
    >>> values["D22"], values["D211"], values["D2"]
    (1, 10, 8)
    """
    if M.shape == (2, 2):
        out = {"D11": M[0, 0], "D12": M[0, 1], "D22": M[1, 1]}
        out.update({name: rate(*ijk) for name, ijk in TWO_LINK_RATES.items()})
        out.update(D1=G[0], D2=G[1])
        return out
    out = {}
    for r, row in enumerate("abc"):
        for col in range(3):
            out[f"{row}{col + 1}"] = M[r, col]
        for k, (j1, j2) in enumerate(RATE_PAIRS):
            out[f"{row}{k + 4}"] = rate(r, j1, j2)
        out[f"{row}10"] = G[r]
    return out

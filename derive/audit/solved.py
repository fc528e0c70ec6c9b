"""The correct solution of M qdd + C + G = T with the coefficients kept as symbols.

The thesis solves its equations of motion by hand: ch. 4 names the two-link
solution's parts C, C1..C5, E, E1..E5; appendix A.3 (free joint 3) and A.4
(joint 3 held) name the three-link determinant, inverse entries A_ij and the
A_i, B_i, C_i, G_i. :func:`solved_system` builds those from the coefficient
*symbols* (D11.., a1..c10, :mod:`~beetleleg_gen.derive.audit.notation`), so a
printed solved item can be checked exactly against the correct solution
whatever the coefficients' values.

Examples
--------
>>> two = solved_system("two-link")
>>> two.values["4.x:C"]
D11*D22 - D12**2
>>> two.value("4.x:E")
-D11*D22 + D12**2
>>> solved_system("three-link").value("A.4:A")
Matrix([
[a1, a2],
[b1, b2]])
"""

from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from beetleleg_gen.derive.audit.notation import assemble
from beetleleg_gen.derive.thesis import SYMBOLS as S

__all__ = ["SolvedSystem", "solved_system"]


@dataclasses.dataclass(frozen=True)
class SolvedSystem:
    """A model's equations of motion in the coefficient symbols, and their solution.

    Attributes
    ----------
    values : dict
        Item id -> correct value of a solved coefficient (``4.x:C1``, ``A.3:A12`` ...).
    rows : list
        ``M qdd + C + G`` row by row: what the torque symbols T_i stand for.
    qdd : list
        The solution for the joint accelerations.
    locked_qdd : list or None
        Three-link, A.4: rows 1-2 solved for ddth1, ddth2 with ddth3 given.
    inverse, locked_inverse : Matrix or None
        Three-link: the inverse of the mass matrix (A.3) and of its upper 2x2 block (A.4).
    """

    values: dict
    rows: list
    qdd: list
    locked_qdd: list | None = None
    inverse: sp.MatrixBase | None = None
    locked_inverse: sp.MatrixBase | None = None

    def value(self, item_id: str):
        """Correct value of a solved item (a coefficient, an inverse, a mass matrix), or None."""
        if item_id in self.values:
            return self.values[item_id]
        if item_id == "A.3:Ainv":
            return self.inverse
        if item_id == "A.4:Ainv":
            return self.locked_inverse
        if item_id in ("A.3:A", "A.4:A"):
            k = 3 if item_id == "A.3:A" else 2
            return sp.Matrix(k, k, lambda r, c: S[f"{'abc'[r]}{c + 1}"])
        return None


def _rates(n: int) -> tuple[list, list]:
    return [S[f"dth{i + 1}"] for i in range(n)], [S[f"ddth{i + 1}"] for i in range(n)]


def _two_link() -> SolvedSystem:
    qd, qdd = _rates(2)
    A, C, G = assemble("two-link", S.__getitem__, qd)
    C, G = sp.Matrix(C), sp.Matrix(G)
    det = A.det()
    adj = A.adjugate()
    T = sp.Matrix([S["T1"], S["T2"]])

    def part(v, row):
        return (adj * sp.Matrix(v))[row] / det

    vals = {"4.x:C": det, "4.x:E": -det}
    for row, letter in ((0, "C"), (1, "E")):
        vals[f"4.x:{letter}1"] = part(T, row)
        vals[f"4.x:{letter}2"] = part([0, -S["D211"]], row)
        vals[f"4.x:{letter}3"] = part([-S["D122"], 0], row)
        vals[f"4.x:{letter}4"] = part([-S["D112"], 0], row)
        vals[f"4.x:{letter}5"] = part(-G, row)
    solution = adj * (T - C - G) / det
    return SolvedSystem(values=vals, rows=list(A * sp.Matrix(qdd) + C + G), qdd=list(solution))


def _three_link_values(A, grav, T) -> dict:
    det = A.det()
    adj = A.adjugate()
    inv = adj / det
    vals = {"A.3:det": det}
    for r in range(3):
        for c in range(3):
            vals[f"A.3:A{r + 1}{c + 1}"] = inv[r, c]
    for r in range(3):
        vals[f"A.3:G{r + 1}"] = (adj * (T - grav))[r] / det
        for k in range(4, 10):
            col = sp.Matrix([S[f"a{k}"], S[f"b{k}"], S[f"c{k}"]])
            vals[f"A.3:{'ABC'[r]}{k}"] = (adj * col)[r] / det
    A2 = A[:2, :2]
    det2 = A2.det()
    adj2 = A2.adjugate()
    for r in range(2):
        for c in range(2):
            vals[f"A.4:A{r + 1}{c + 1}"] = adj2[r, c] / det2
        vals[f"A.4:G{r + 1}"] = (adj2 * (T[:2, :] - grav[:2, :]))[r] / det2
        for k in range(3, 10):
            col = sp.Matrix([S[f"a{k}"], S[f"b{k}"]])
            vals[f"A.4:{'AB'[r]}{k}"] = (adj2 * col)[r] / det2
    return vals


def _three_link() -> SolvedSystem:
    qd, qdd = _rates(3)
    A, C, G = assemble("three-link", S.__getitem__, qd)
    C, G = sp.Matrix(C), sp.Matrix(G)
    T = sp.Matrix([S["T1"], S["T2"], S["T3"]])
    inv = A.adjugate() / A.det()
    inv2 = A[:2, :2].adjugate() / A[:2, :2].det()
    locked_rhs = sp.Matrix([T[r] - A[r, 2] * qdd[2] - C[r] - G[r] for r in range(2)])
    return SolvedSystem(values=_three_link_values(A, G, T), rows=list(A * sp.Matrix(qdd) + C + G),
                        qdd=list(inv * (T - C - G)), locked_qdd=list(inv2 * locked_rhs) + [qdd[2]],
                        inverse=inv, locked_inverse=inv2)


@functools.lru_cache(maxsize=None)
def solved_system(model: str) -> SolvedSystem:
    """The (cached) :class:`SolvedSystem` of ``model``."""
    return _two_link() if model == "two-link" else _three_link()

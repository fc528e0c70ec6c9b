"""The project's derivation of a model under a mass placement, in the thesis's symbols.

:class:`Derivation` runs :class:`derive.equations.EquationsOfMotion` on a
model's spec with m1 and m2 moved to a :class:`Placement` (centre or end of
their link, separately in the kinetic and the potential energy) and renames
everything into :data:`derive.thesis.SYMBOLS` (``th1``, ``dth1``, ``l1``,
``m1``, ``T1`` ...), so that it can be compared with the printed items.

Examples
--------
>>> STATED["three-link"].describe()
'm1 K: centre, m1 P: centre, m2 K: centre, m2 P: centre'
>>> len(ALL_PLACEMENTS)
16
>>> der = derivation("two-link", STATED["two-link"])
>>> der.coefficients["D22"]
l2**2*m2
"""

from __future__ import annotations

import dataclasses
import functools
import itertools

import sympy as sp

from beetleleg_gen.derive.audit.notation import coefficient_values
from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.spec import MODELS_DIR, load_spec
from beetleleg_gen.derive.thesis import SYMBOLS as S

__all__ = ["ALL_PLACEMENTS", "STATED", "Derivation", "Placement", "derivation"]

_MODEL_FILE = {"two-link": "two_link.toml", "three-link": "three_link.toml"}


@dataclasses.dataclass(frozen=True)
class Placement:
    """Where m1 and m2 sit on their links (fraction of the link length).

    Parameters
    ----------
    m1_k, m1_p, m2_k, m2_p : float
        m1 in the kinetic / potential energy, m2 likewise (0.5 centre, 1.0 end).

    Examples
    --------
    >>> Placement(1.0, 0.5, 0.5, 0.5).describe()
    'm1 K: end, m1 P: centre, m2 K: centre, m2 P: centre'
    """

    m1_k: float
    m1_p: float
    m2_k: float
    m2_p: float

    def describe(self) -> str:
        """Human-readable placement, e.g. ``m1 K: end, m1 P: centre, ...``."""
        w = {0.5: "centre", 1.0: "end"}
        return (f"m1 K: {w[self.m1_k]}, m1 P: {w[self.m1_p]}, "
                f"m2 K: {w[self.m2_k]}, m2 P: {w[self.m2_p]}")


#: the geometry the text states, per model
STATED = {"two-link": Placement(1.0, 1.0, 1.0, 1.0),
          "three-link": Placement(0.5, 0.5, 0.5, 0.5)}

#: every placement searched
ALL_PLACEMENTS = tuple(Placement(*p) for p in itertools.product((0.5, 1.0), repeat=4))


def _symbol_map(ch) -> dict:
    m = {}
    for i in range(len(ch.q)):
        m[ch.q[i]] = S[f"th{i + 1}"]
        m[ch.qd[i]] = S[f"dth{i + 1}"]
        m[ch.qdd[i]] = S[f"ddth{i + 1}"]
        m[ch.lengths[i]] = S[f"l{i + 1}"]
    for i, ms in enumerate(ch.mass_symbols):
        m[ms] = S[f"m{i + 1}"]
    m[ch.g] = S["g"]
    return m


class Derivation:
    """The project's derivation of one model and placement, in the loader's symbols.

    Parameters
    ----------
    model : {"two-link", "three-link"}
    placement : Placement, optional
        Defaults to the stated geometry.
    """

    def __init__(self, model: str, placement: Placement | None = None):
        self.model = model
        self.placement = placement or STATED[model]
        spec = load_spec(MODELS_DIR / _MODEL_FILE[model])
        masses = list(spec.masses)
        p = self.placement
        masses[0] = dataclasses.replace(masses[0], at_kinetic=p.m1_k, at_potential=p.m1_p)
        masses[1] = dataclasses.replace(masses[1], at_kinetic=p.m2_k, at_potential=p.m2_p)
        spec = dataclasses.replace(spec, masses=tuple(masses))
        self.eom = EquationsOfMotion.from_spec(spec)
        ch = self.chain = self.eom.chain
        self.n = len(ch.q)
        sm = _symbol_map(ch)
        for i, t in enumerate(self.eom.tau):
            sm[t] = S[f"T{i + 1}"]
        self._map = sm
        self.q = [S[f"th{i + 1}"] for i in range(self.n)]
        self.qd = [S[f"dth{i + 1}"] for i in range(self.n)]
        self.qdd = [S[f"ddth{i + 1}"] for i in range(self.n)]
        self.T = [S[f"T{i + 1}"] for i in range(self.n)]
        self.M = self.conv(self.eom.M)
        self.C = self.conv(self.eom.C)
        self.G = self.conv(self.eom.G)
        self.vc = [{k: self.conv(v) for k, v in row.items()} for row in self.eom.velocity_coefficients]
        self.K = self.conv(ch.K)
        self.P = self.conv(ch.P)
        self.L = self.K - self.P
        self.pos_k = [tuple(self.conv(c) for c in p_) for p_ in ch.mass_positions_kinetic]
        self.pos_p = [tuple(self.conv(c) for c in p_) for p_ in ch.mass_positions_potential]
        qdd = sp.Matrix(self.qdd)
        self.rows = list(self.M * qdd + self.C + self.G)

    def conv(self, expr):
        """Our symbols (theta1, ...) -> the loader's (th1, ...)."""
        return sp.sympify(expr).xreplace(self._map)

    def ddt(self, expr):
        """Total time derivative in the loader's symbols."""
        return sum((sp.diff(expr, q) * qd + sp.diff(expr, qd) * qdd
                    for q, qd, qdd in zip(self.q, self.qd, self.qdd)), sp.Integer(0))

    def vel(self, k: int):
        """Velocity (x, y) of mass ``k`` (kinetic placement)."""
        return tuple(self.ddt(c) for c in self.pos_k[k])

    def kinetic(self, k: int):
        """K_k = m_k |v_k|^2 / 2."""
        vx, vy = self.vel(k)
        return S[f"m{k + 1}"] * (vx ** 2 + vy ** 2) / 2

    def potential(self, k: int):
        """P_k = m_k g y_k (potential placement)."""
        return S[f"m{k + 1}"] * S["g"] * self.pos_p[k][1]

    def vcoef(self, i: int, j: int, k: int):
        """Coefficient of qdot_j qdot_k (0-based, any order) in C_i."""
        return self.vc[i].get((min(j, k), max(j, k)), sp.Integer(0))

    @functools.cached_property
    def coefficients(self) -> dict:
        """Printed coefficient name -> derived value (D11.., a1..c10)."""
        return coefficient_values(self.M, self.vcoef, self.G)


@functools.lru_cache(maxsize=None)
def derivation(model: str, placement: Placement) -> Derivation:
    """The (cached) :class:`Derivation` of ``model`` under ``placement``."""
    return Derivation(model, placement)

"""Audit the thesis's printed algebra against the project's own derivation.

For every item of :func:`derive.thesis.load_printed` this module builds the
DERIVED counterpart from :class:`derive.chain.Chain` and
:class:`derive.equations.EquationsOfMotion` of the item's model (stated
geometry), compares the two exactly (sympy) and numerically (random points),
and classifies a mismatch:

``correct``
    printed == derived.
``assumption``
    mismatch, but it matches the derivation under another mass placement
    (m1, m2 each at the centre or the end of its link, separately in the
    kinetic and the potential energy); the placement is named.
``undecidable`` / ``ocr``
    mismatch on an item whose OCR is damaged or ambiguous and whose note
    offers an alternative reading (``undecidable``) or says the text is lost
    while every printed term is a derived term (``ocr``).
``propagates`` / ``slip``
    author error; ``propagates`` when a later item that ``depends`` on it is
    wrong with the printed value and right with the derived one.
``not_compared``
    no derived counterpart is built for the item (the reason is given).

Levels of comparison
--------------------
Direct items (positions ... coefficients) are compared as expressions in the
angles and rates. Items built from coefficients by symbol (``T_i = ...``
rows) are evaluated with the derived coefficients substituted. Items built
from *solved* coefficients (ch. 4 C, C_i, E, E_i; A.3/A.4 det, A_ij, A_i,
B_i, C_i, G_i and the theta-ddot equations) are compared exactly with the
coefficients a1..c10 (D11..D2) kept as symbols -- the printed formula with
the correct values of the solved coefficients it depends on, against the
correct solution of M qdd + C + G = T -- and numerically with the derived
coefficient values substituted.

Examples
--------
>>> from beetleleg_gen.derive.audit import run_audit
>>> result = run_audit()                                   # doctest: +SKIP
>>> result["counts"]["correct"] > 150                      # doctest: +SKIP
True
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import random

import sympy as sp

from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.spec import MODELS_DIR, load_spec
from beetleleg_gen.derive.thesis import SYMBOLS, PrintedItem, load_printed

__all__ = [
    "ENGINE_VERDICTS",
    "Placement",
    "STATED",
    "Derivation",
    "compare",
    "audit_items",
    "placement_forensics",
    "structural_checks_printed",
    "run_audit",
]

#: verdicts the engine can give
ENGINE_VERDICTS = ("correct", "slip", "propagates", "assumption", "ocr",
                   "undecidable", "not_compared")

S = SYMBOLS
_MODEL_FILE = {"two-link": "two_link.toml", "three-link": "three_link.toml"}


@dataclasses.dataclass(frozen=True)
class Placement:
    """Where m1 and m2 sit on their links (fraction of the link length).

    Parameters
    ----------
    m1_k, m1_p, m2_k, m2_p : float
        m1 in the kinetic / potential energy, m2 likewise (0.5 centre, 1.0 end).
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
        out = {}
        if self.n == 2:
            out.update(D11=self.M[0, 0], D12=self.M[0, 1], D22=self.M[1, 1],
                       D122=self.vcoef(0, 1, 1), D112=self.vcoef(0, 0, 1),
                       D211=self.vcoef(1, 0, 0), D1=self.G[0], D2=self.G[1])
        else:
            pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)]
            for r, letter in enumerate("abc"):
                for c in range(3):
                    out[f"{letter}{c + 1}"] = self.M[r, c]
                for k, (j1, j2) in enumerate(pairs):
                    out[f"{letter}{k + 4}"] = self.vcoef(r, j1, j2)
                out[f"{letter}10"] = self.G[r]
        return out


@functools.lru_cache(maxsize=None)
def _derivation(model: str, placement: Placement) -> Derivation:
    return Derivation(model, placement)


# ----------------------------------------------------------------------
# generic (coefficient-symbol) level: the correct solved values
# ----------------------------------------------------------------------

def _generic_two():
    D = {n: S[n] for n in ("D11", "D12", "D22", "D122", "D112", "D211", "D1", "D2")}
    A = sp.Matrix([[D["D11"], D["D12"]], [D["D12"], D["D22"]]])
    det = A.det()
    adj = A.adjugate()
    dth1, dth2 = S["dth1"], S["dth2"]
    C = sp.Matrix([D["D122"] * dth2 ** 2 + D["D112"] * dth1 * dth2, D["D211"] * dth1 ** 2])
    G = sp.Matrix([D["D1"], D["D2"]])
    T = sp.Matrix([S["T1"], S["T2"]])

    def part(v, row):
        return (adj * sp.Matrix(v))[row] / det

    vals = {"4.x:C": det, "4.x:E": -det}
    for row, letter in ((0, "C"), (1, "E")):
        vals[f"4.x:{letter}1"] = part(T, row)
        vals[f"4.x:{letter}2"] = part([0, -D["D211"]], row)
        vals[f"4.x:{letter}3"] = part([-D["D122"], 0], row)
        vals[f"4.x:{letter}4"] = part([-D["D112"], 0], row)
        vals[f"4.x:{letter}5"] = part(-G, row)
    qdd = adj * (T - C - G) / det
    return vals, {"ddth1": qdd[0], "ddth2": qdd[1]}, {"T1": (A * sp.Matrix([S["ddth1"], S["ddth2"]]) + C + G)[0],
                                                         "T2": (A * sp.Matrix([S["ddth1"], S["ddth2"]]) + C + G)[1]}


def _generic_three():
    co = {f"{l}{i}": S[f"{l}{i}"] for l in "abc" for i in range(1, 11)}
    A = sp.Matrix(3, 3, lambda r, c: co[f"{'abc'[r]}{c + 1}"])
    det = A.det()
    adj = A.adjugate()
    inv = adj / det
    T = sp.Matrix([S["T1"], S["T2"], S["T3"]])
    grav = sp.Matrix([co["a10"], co["b10"], co["c10"]])
    vals = {"A.3:det": det}
    for r in range(3):
        for c in range(3):
            vals[f"A.3:A{r + 1}{c + 1}"] = inv[r, c]
    for r in range(3):
        vals[f"A.3:G{r + 1}"] = (adj * (T - grav))[r] / det
        for k in range(4, 10):
            col = sp.Matrix([co[f"a{k}"], co[f"b{k}"], co[f"c{k}"]])
            vals[f"A.3:{'ABC'[r]}{k}"] = (adj * col)[r] / det
    A2 = A[:2, :2]
    det2 = A2.det()
    adj2 = A2.adjugate()
    for r in range(2):
        for c in range(2):
            vals[f"A.4:A{r + 1}{c + 1}"] = adj2[r, c] / det2
        vals[f"A.4:G{r + 1}"] = (adj2 * (T[:2, :] - grav[:2, :]))[r] / det2
        for k in range(3, 10):
            col = sp.Matrix([co[f"a{k}"], co[f"b{k}"]])
            vals[f"A.4:{'AB'[r]}{k}"] = (adj2 * col)[r] / det2
    return vals, inv, adj2 / det2


@functools.lru_cache(maxsize=None)
def _generic(model: str):
    return _generic_two() if model == "two-link" else _generic_three()


# ----------------------------------------------------------------------
# comparison
# ----------------------------------------------------------------------

def _as_list(e):
    if isinstance(e, sp.MatrixBase):
        return list(e)
    return [sp.sympify(e)]


def _terms(e) -> set:
    return set(sp.Add.make_args(sp.expand(sp.expand_trig(sp.expand(e)))))


def _random_points(symbols, n=3, seed=1992):
    rng = random.Random(seed + len(symbols))
    pts = []
    for _ in range(n):
        pts.append({s: sp.Float(rng.uniform(0.3, 1.7), 30) for s in sorted(symbols, key=str)})
    return pts


def _numeric_equal(a, b, subs_real=None) -> bool:
    """Equal at random points (after substituting ``subs_real`` for generic symbols)."""
    pairs = [(x, y) for x, y in zip(_as_list(a), _as_list(b)) if x - y != 0]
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


def _exact_equal(a, b) -> bool:
    for x, y in zip(_as_list(a), _as_list(b)):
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
    pl, dl = _as_list(printed), _as_list(derived)
    if len(pl) != len(dl):
        return {"match": False, "exact": False, "numeric": False,
                "printed_only": [f"shape {len(pl)}"], "derived_only": [f"shape {len(dl)}"]}
    numeric = _numeric_equal(printed, derived, subs_real)
    exact = _exact_equal(printed, derived) if numeric else False
    p_only, d_only = [], []
    if not (numeric and exact):
        for idx, (x, y) in enumerate(zip(pl, dl)):
            if _numeric_equal(x, y, subs_real):
                continue
            if x.count_ops() + y.count_ops() > 400:
                p_only.append(f"[{idx}] (too large to list terms)")
                continue
            tp, td = _terms(x), _terms(y)
            pre = f"[{idx}] " if len(pl) > 1 else ""
            p_only += [pre + str(t) for t in sorted(tp - td, key=str)]
            d_only += [pre + str(t) for t in sorted(td - tp, key=str)]
    return {"match": bool(numeric and exact), "exact": bool(exact), "numeric": bool(numeric),
            "printed_only": p_only, "derived_only": d_only}


# ----------------------------------------------------------------------
# the derived counterpart of an item
# ----------------------------------------------------------------------

_COEFF_NAME_CH4 = ("D11", "D12", "D22", "D122", "D112", "D211", "D1", "D2")


def _index(name: str) -> int:
    return int(name.replace("^2", "")[-1]) - 1


def _mass_of_point(name: str, n: int) -> int | None:
    base = name.replace("dot", "").replace("^2", "")
    if base[1:] == "c":
        return n - 1
    try:
        return int(base[1:]) - 1
    except ValueError:
        return None


def direct_counterpart(item: PrintedItem, der: Derivation):
    """Derived value of a direct item (positions .. coefficients), or ``None``.

    Returns
    -------
    tuple
        ``(value, reason)``; ``value`` is None when there is no counterpart.
    """
    k, name = item.kind, item.name
    if item.id.startswith("A.5"):
        return _kane_counterpart(item, der)
    if item.chapter in ("A",) and k in ("position", "velocity"):
        return None, "appendix A geometry is not mapped"
    if k == "position":
        m = _mass_of_point(name, der.n)
        if m is None or name[0] not in "xy":
            return None, f"no mapping for position {name!r}"
        return der.pos_k[m]["xy".index(name[0])], ""
    if k == "velocity":
        m = _mass_of_point(name, der.n)
        if m is None or name[0] not in "xy":
            return None, f"no mapping for velocity {name!r}"
        return der.vel(m)["xy".index(name[0])], ""
    if k == "speed_squared":
        return der.conv(der.chain.speed_squared(_mass_of_point(name, der.n))), ""
    if k == "kinetic":
        i = _index(name)
        return S[f"m{i + 1}"] * der.conv(der.chain.speed_squared(i)) / 2, ""
    if k == "potential":
        return der.potential(_index(name)), ""
    if k == "lagrangian":
        return der.L, ""
    if k == "dL_dqdot":
        return sp.diff(der.L, der.qd[_index(name)]), ""
    if k == "ddt_dL_dqdot":
        return der.ddt(sp.diff(der.L, der.qd[_index(name)])), ""
    if k == "dL_dq":
        return sp.diff(der.L, der.q[_index(name)]), ""
    if k == "coefficient" and name in der.coefficients:
        return der.coefficients[name], ""
    return None, f"kind {k!r} / name {name!r} not mapped"


def _u_to_dth(expr):
    """A.5's generalized speeds u_i are the joint rates dth_i."""
    rep = {S[f"u{i}"]: S[f"dth{i}"] for i in (1, 2, 3)}
    return expr.xreplace(rep) if isinstance(expr, sp.Basic) else expr.subs(rep)


def _kane_counterpart(item, der):
    """A.5 (Kane's method): frame unit vectors, angular velocities, point velocities."""
    name = item.name
    jp = [tuple(der.conv(c) for c in p) for p in der.chain.joint_positions]
    if len(jp) < 4:
        return None, "A.5 needs the three-link joint positions"

    def unit(k):
        (x0, y0), (x1, y1) = jp[k], jp[k + 1]
        return sp.Matrix([x1 - x0, y1 - y0]) / S[f"l{k + 1}"]

    def perp(v):                       # x2 = x3 cross x1
        return sp.Matrix([-v[1], v[0]])

    if item.kind == "velocity" and name.startswith("N_omega_"):
        k = "ABC".index(name[-1])
        return sum(der.qd[: k + 1], sp.Integer(0)), ""
    if item.kind == "unit_vector" and len(name) == 2 and name[0] in "abc" and name[1] in "12":
        k = "abc".index(name[0])
        v = unit(k)
        return (v if name[1] == "1" else perp(v)), ""
    if item.kind == "body_velocity":
        if name.startswith("N_V_P"):
            k = int(name[-1])
            return sp.Matrix([der.ddt(jp[k][0]), der.ddt(jp[k][1])]), ""
        if name in ("v1", "v2"):
            return der.ddt(jp[3]["v1v2".index(name) // 2]), ""
    return None, f"A.5 item {name!r} not mapped"


# ----------------------------------------------------------------------
# the audit
# ----------------------------------------------------------------------

def _item_id_of_symbol(items_by_id, item, sym_name):
    for dep in item.depends:
        d = items_by_id.get(dep)
        if d is not None and d.name == sym_name:
            return dep
    return None


class _Auditor:
    def __init__(self, items):
        self.items = items
        self.by_id = {i.id: i for i in items}
        self.der = {m: _derivation(m, STATED[m]) for m in STATED}
        self.real = {}          # generic symbol -> derived value, per model
        for m, d in self.der.items():
            self.real[m] = {S[n]: v for n, v in d.coefficients.items()}

    def alt(self, model, placement):
        return _derivation(model, placement)

    # value of a dependency, at generic or real level
    def _dep_value(self, dep_id, model, override=None):
        if override and dep_id in override:
            return override[dep_id]
        dep = self.by_id[dep_id]
        if dep.kind == "coefficient" and dep.name in self.der[model].coefficients:
            return S[dep.name]                     # generic symbol (real values by subs_real)
        gen = _generic(model)[0]
        if dep_id in gen:
            return gen[dep_id]
        return None

    def level_two(self, item, override=None):
        """Printed (deps substituted) and derived for items built from symbols."""
        model = item.model
        subs = {}
        for dep in item.depends:
            if dep not in self.by_id:
                return None, None, f"depends on {dep!r}, which is not an item"
            v = self._dep_value(dep, model, override)
            if v is None:
                return None, None, f"dependency {dep} has no derived value"
            subs[S[self.by_id[dep].name]] = v
        # symbols named in `where` (A.3:Ainv) are already mapped by the loader
        printed = item.sympy_expr()
        printed = printed.xreplace(subs) if isinstance(printed, sp.Basic) else printed.subs(subs)
        der = self.der[model]
        n = der.n
        if model == "two-link":
            _, qdd_sol, t_rows = _generic(model)
            gen_rows = [t_rows["T1"], t_rows["T2"]]
            solved = [qdd_sol["ddth1"], qdd_sol["ddth2"]]
        else:
            _, inv, inv2 = _generic(model)
            co = {f"{l}{i}": S[f"{l}{i}"] for l in "abc" for i in range(1, 11)}
            A = sp.Matrix(3, 3, lambda r, c: co[f"{'abc'[r]}{c + 1}"])
            pr = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)]
            Cg = sp.Matrix([sum(co[f"{l}{k + 4}"] * der.qd[a] * der.qd[b] for k, (a, b) in enumerate(pr))
                            for l in "abc"])
            Gg = sp.Matrix([co["a10"], co["b10"], co["c10"]])
            gen_rows = list(A * sp.Matrix(der.qdd) + Cg + Gg)
            solved = list(inv * (sp.Matrix(der.T) - Cg - Gg))
            if item.id.startswith("A.4"):
                rhs = sp.Matrix([der.T[r] - A[r, 2] * der.qdd[2] - Cg[r] - Gg[r] for r in range(2)])
                solved = list(inv2 * rhs) + [der.qdd[2]]
        # the torque symbols stand for the rows of M qdd + C + G
        t_subs = {der.T[i]: gen_rows[i] for i in range(n)}
        name = item.name
        if item.lhs is not None or item.kind == "equation" and name.startswith("rearranged"):
            derived = sp.zeros(*printed.shape) if isinstance(printed, sp.MatrixBase) else sp.Integer(0)
            printed = printed.xreplace(t_subs) if isinstance(printed, sp.Basic) else printed.subs(t_subs)
        elif item.kind == "equation" and name in ("T1", "T2", "T3"):
            derived = gen_rows[int(name[1]) - 1]
        elif item.kind == "equation" and name.startswith("ddth"):
            derived = solved[int(name[-1]) - 1]
        elif item.kind in ("solved_coefficient", "inverse") or item.kind == "coefficient":
            derived = self._solved_value(item)
            if derived is None:
                return None, None, f"no solved value for {item.id}"
        else:
            return None, None, f"equation {name!r} not mapped"
        return printed, derived, ""

    def _solved_value(self, item):
        gen = _generic(item.model)
        if item.id in gen[0]:
            return gen[0][item.id]
        if item.id == "A.3:Ainv":
            return gen[1]
        if item.id in ("A.4:Ainv",):
            return gen[2]
        if item.id in ("A.3:A", "A.4:A"):
            co = {f"{l}{i}": S[f"{l}{i}"] for l in "abc" for i in range(1, 4)}
            k = 3 if item.id == "A.3:A" else 2
            return sp.Matrix(k, k, lambda r, c: co[f"{'abc'[r]}{c + 1}"])
        return None

    def counterpart(self, item, der=None, override=None):
        """(printed, derived, subs_real, reason)."""
        der = der or self.der[item.model]
        if item.id.startswith(("A.1:", "A.2:")):
            return None, None, None, "initial pose: compared numerically by _initial_pose_check"
        if item.id in ("A.5:vmag", "A.5:vdir"):
            return self._kane_derived(item, override)
        if item.kind == "equation" and item.name == "T3" and not item.depends:
            return None, None, None, "friction law, not a derived equation"
        direct = item.kind in ("position", "velocity", "speed_squared", "kinetic", "potential",
                               "lagrangian", "dL_dqdot", "ddt_dL_dqdot", "dL_dq") or (
            item.kind == "coefficient" and item.name in der.coefficients) or item.id.startswith("A.5")
        if direct:
            value, reason = direct_counterpart(item, der)
            if value is None:
                return None, None, None, reason
            printed = _u_to_dth(item.sympy_expr())
            if override and item.id in override:
                printed = override[item.id]
            return printed, value, None, ""
        printed, derived, reason = self.level_two(item, override)
        if printed is None:
            return None, None, None, reason
        return printed, derived, self.real[item.model], ""

    def audit(self):
        results = {}
        for item in self.items:
            printed, derived, subs_real, reason = self.counterpart(item)
            r = {"id": item.id, "label": item.label, "name": item.name, "model": item.model,
                 "line": item.line, "kind": item.kind, "ocr": item.ocr,
                 "printed": item.expr, "derived": None, "printed_only": [], "derived_only": [],
                 "verdict": None, "propagation": [], "placement": None, "reason": reason,
                 "expected_verdict": item.expected_verdict, "exact": None, "numeric": None}
            if printed is None and item.id.startswith(("A.1:", "A.2:")):
                ok, derived_text, reason = _initial_pose_check(item, self.der[item.model])
                if ok is None:
                    r["verdict"], r["reason"] = "not_compared", reason
                else:
                    r["derived"] = derived_text
                    r["verdict"] = "correct" if ok else "slip"
                    r["reason"] = reason
                    if not ok:
                        self._classify_pose(item, r)
                results[item.id] = r
                continue
            if printed is None:
                r["verdict"] = "not_compared"
                results[item.id] = r
                continue
            r["derived"] = _fmt(derived, subs_real is not None)
            cmp = compare(printed, derived, subs_real)
            r["printed_only"], r["derived_only"] = cmp["printed_only"], cmp["derived_only"]
            r["exact"], r["numeric"] = cmp["exact"], cmp["numeric"]
            if cmp["match"]:
                r["verdict"] = "correct"
                r["reason"] = ("matches the derivation" + (" (with the correct values of the "
                               "coefficients it depends on)" if subs_real is not None else ""))
            else:
                self._classify(item, r)
            results[item.id] = r
        self._propagation(results)
        return results

    def _classify(self, item, r):
        # (1) another mass placement?
        if subs_free(item):
            matches = []
            for pl in ALL_PLACEMENTS:
                if pl == STATED[item.model]:
                    continue
                alt = self.alt(item.model, pl)
                value, _ = direct_counterpart(item, alt)
                if value is not None and compare(item.sympy_expr(), value)["match"]:
                    matches.append(pl.describe())
            if matches:
                r["verdict"] = "assumption"
                r["placement"] = matches
                r["reason"] = "matches the derivation with " + " | ".join(matches)
                return
        # (2) OCR state
        note = item.note or ""
        if item.ocr in ("damaged", "ambiguous") and item.alternatives:
            for k, alt in enumerate(item.alternatives):
                printed, derived, subs_real, _ = self.counterpart(dataclasses.replace(item, expr=alt))
                if printed is not None and compare(printed, derived, subs_real)["match"]:
                    r["verdict"] = "undecidable"
                    r["reason"] = (f"the alternative reading {k + 1} of the damaged text matches the derivation: "
                                   "OCR damage and an author error cannot be told apart")
                    return
            r["verdict"] = "slip"
            r["reason"] = (f"author error: neither the printed reading nor any of the {len(item.alternatives)} "
                           "alternative readings of the damaged text matches the derivation")
            return
        if item.ocr in ("damaged", "ambiguous"):
            if ("lternative" in note and "dots" in note and item.kind in _DIRECT_KINDS
                    and not self._dots_explain(item)):
                r["verdict"] = "slip"
                r["reason"] = ("author error: the note's alternative reading (dots lost by the OCR) "
                               "does not remove the mismatch, under any mass placement")
                return
            if "Alternative" in note or "alternative" in note:
                r["verdict"] = "undecidable"
                r["reason"] = "mismatch on an item whose note gives an alternative (OCR) reading"
                return
            if not r["printed_only"] and any(w in note for w in ("lost", "cannot be transcribed", "incomplete")):
                r["verdict"] = "ocr"
                r["reason"] = "every printed term is a derived term; the rest was lost by the OCR (note)"
                return
        r["verdict"] = "slip"
        r["reason"] = "author error: the printed expression follows from no placement"

    def _kane_derived(self, item, override=None):
        """|v| and direction of the body velocity from the derived v1, v2."""
        der = self.der[item.model]
        vals = {}
        for dep in item.depends:
            if override and dep in override:
                vals[self.by_id[dep].name] = override[dep]
            else:
                vals[self.by_id[dep].name] = _kane_counterpart(self.by_id[dep], der)[0]
        printed = item.sympy_expr().xreplace({S["v1"]: vals["v1"], S["v2"]: vals["v2"]})
        vx, vy = (_kane_counterpart(self.by_id[i], der)[0] for i in ("A.5:v1", "A.5:v2"))
        derived = sp.sqrt(vx ** 2 + vy ** 2) if item.id == "A.5:vmag" else sp.atan(vy / vx)
        return printed, derived, None, ""

    def _dots_explain(self, item) -> bool:
        """Is the mismatch only OCR-lost dots (dth for ddth), under some placement?"""
        rep = {S[f"dth{i}"]: S[f"ddth{i}"] for i in (1, 2, 3)}
        tp = _terms(item.sympy_expr())
        for pl in ALL_PLACEMENTS:
            value, _ = direct_counterpart(item, self.alt(item.model, pl))
            if value is None:
                continue
            td = _terms(value)
            p_only, d_only = tp - td, td - tp
            if p_only and {t.xreplace(rep) for t in p_only} == d_only:
                return True
        return False

    def _classify_pose(self, item, r):
        note = item.note or ""
        if item.ocr in ("damaged", "ambiguous") and "lternative" in note:
            r["verdict"] = "undecidable"
            r["reason"] += "; the note gives an alternative (OCR) reading"

    def _propagation(self, results):
        for item in self.items:
            r = results[item.id]
            if r["verdict"] != "slip":
                continue
            for later in self.items:
                if item.id not in later.depends or results[later.id]["verdict"] == "not_compared":
                    continue
                override = {item.id: _u_to_dth(item.sympy_expr())}
                printed, derived, subs_real, _ = self.counterpart(later)
                if printed is None:
                    continue
                # evaluate the later item with the printed (not derived) value of `item`
                real = dict(subs_real or {})
                if item.kind == "coefficient":
                    real[S[item.name]] = item.sympy_expr()
                    wrong = not _numeric_equal(printed, derived, real)
                else:
                    p2, d2, s2, _ = self.counterpart(later, override=override)
                    wrong = not _numeric_equal(p2, d2, s2)
                if wrong and results[later.id]["verdict"] == "correct":
                    r["propagation"].append(later.id)
            if r["propagation"]:
                r["verdict"] = "propagates"
                r["reason"] += "; inherited by " + ", ".join(r["propagation"])


#: body positions relative to the foot (cm) at which the initial-pose formulas
#: are checked: x > 0, reachable, knee above the foot-body line (Fig. A.1.1)
POSE_POINTS = ((0.8, 0.9), (1.2, 0.6), (1.0, 1.2), (1.4, 0.35))
#: link lengths (cm) for the pose check (ch. 2: 10.4, 11.9, 2.2 mm)
POSE_LENGTHS = (1.04, 1.19, 0.22)


def _initial_pose_check(item, der):
    """Compare an A.1/A.2 item with ``initial_pose`` (numerically, on the thesis's domain).

    The printed formula is evaluated with the derived values of what it uses
    (d, x_o, y_o, alpha, beta, gamma, theta1, theta2); angles are compared by
    their cosine and sine (the pose's angles are not wrapped).

    Returns
    -------
    tuple
        ``(ok or None, derived text, reason)``.
    """
    pose = der.eom.initial_pose
    ch = der.chain
    name = item.name
    lens = {S[f"l{i + 1}"]: POSE_LENGTHS[i] for i in range(der.n)}
    our_lens = {ch.lengths[i]: POSE_LENGTHS[i] for i in range(der.n)}
    two = der.n == 2
    angle_names = {"theta1": 0, "theta2": 1, "theta3": 2}
    ok = True
    derived_text = ""
    for xb, yb in POSE_POINTS:
        at = dict(our_lens)
        at.update({pose.x: xb, pose.y: yb})
        ev = lambda e: complex(sp.sympify(e).xreplace(at).evalf(30)).real  # noqa: E731
        d, beta = ev(pose.d), ev(pose.beta)
        angles = [ev(a) for a in pose.angles]
        env = dict(lens)
        env.update({S["d"]: d, S["alpha"]: ev(pose.alpha), S["beta"]: beta, S["gamma"]: beta,
                    S["th1"]: angles[0], S["th2"]: angles[1]})
        if two:
            env.update({S["x0"]: xb, S["y0"]: yb})
        else:
            env.update({S["xc"]: xb, S["yc"]: yb, S["x0"]: d * sp.cos(beta), S["y0"]: d * sp.sin(beta),
                        S["th3"]: angles[2]})
        printed = item.sympy_expr().xreplace(env)
        if name in angle_names or name in ("alpha", "beta", "gamma"):
            if name in angle_names:
                want = angles[angle_names[name]]
                derived_text = f"initial_pose.angles[{angle_names[name]}]"
            elif name == "alpha":
                want, derived_text = ev(pose.alpha), "initial_pose.alpha"
            elif item.id == "A.2:gamma_def":
                want, derived_text = beta, "initial_pose.beta (link 3 along the foot-body line)"
            else:
                want, derived_text = beta, "initial_pose.beta = atan2(y, x)"
            pv = complex(printed.evalf(30))
            if abs(pv.imag) > 1e-12:
                ok = False
                continue
            pv = pv.real
            ok &= abs(math.cos(pv) - math.cos(want)) < 1e-9 and abs(math.sin(pv) - math.sin(want)) < 1e-9
        elif name == "d^2":
            if item.id == "A.1:dsq_cos":
                hx, hy = ch.joint_positions[2]
                at_th = dict(our_lens)
                at_th.update({ch.q[0]: angles[0], ch.q[1]: angles[1]})
                want = float((hx ** 2 + hy ** 2).xreplace(at_th).evalf(30))
                derived_text = "|hip|^2 from the joint positions at the initial pose"
            else:
                want, derived_text = d ** 2, "initial_pose.d**2"
            ok &= abs(float(printed.evalf(30)) - want) < 1e-9
        elif name in ("x_o", "y_o"):
            want = d * (math.cos(beta) if name == "x_o" else math.sin(beta))
            derived_text = "initial_pose.d * (cos, sin)(initial_pose.beta): the hip"
            ok &= abs(float(printed.evalf(30)) - want) < 1e-9
        else:
            return None, "", f"initial-pose item {name!r} not mapped"
    pts = ", ".join(f"({x}, {y})" for x, y in POSE_POINTS)
    reason = (f"numerically {'equal' if ok else 'different'} at body positions {pts} cm "
              f"(l = {POSE_LENGTHS[:der.n]} cm); no exact check for inverse-trig formulas")
    return bool(ok), derived_text, reason


_DIRECT_KINDS = ("kinetic", "potential", "lagrangian", "dL_dqdot", "ddt_dL_dqdot", "dL_dq",
                 "coefficient", "position", "velocity", "speed_squared")


def subs_free(item) -> bool:
    """True for items compared directly (where a mass placement can matter)."""
    return item.kind in ("kinetic", "potential", "lagrangian", "dL_dqdot", "ddt_dL_dqdot",
                         "dL_dq", "coefficient", "position", "velocity", "speed_squared")


def _fmt(e, generic: bool) -> str:
    if isinstance(e, sp.MatrixBase):
        return str(e.tolist()) if sum(x.count_ops() for x in e) < 300 else "(matrix, see solution of M qdd + C + G = T)"
    if e.count_ops() > 300:
        return "(large expression: the solution of M qdd + C + G = T in the coefficients)"
    return str(e)


def audit_items(items=None) -> dict:
    """Audit every printed item.

    Parameters
    ----------
    items : list of PrintedItem, optional
        Defaults to :func:`derive.thesis.load_printed`.

    Returns
    -------
    dict
        id -> result dict (printed, derived, printed_only, derived_only,
        verdict, propagation, placement, reason, expected_verdict, ...).
    """
    items = items if items is not None else load_printed()
    return _Auditor(items).audit()


def placement_forensics(items=None) -> dict:
    """Which placement(s) of m1, m2 the printed final coefficients follow.

    Returns
    -------
    dict
        model -> {"all": [placements matching every coefficient],
        "mass_matrix": [...], "gravity": [...], "rates": [...]}.
    """
    items = items if items is not None else load_printed()
    byid = {i.id: i for i in items}
    out = {}
    groups = {
        "two-link": {"mass_matrix": ["4.9:D11", "4.9:D12", "4.13:D22"],
                     "rates": ["4.9:D122", "4.9:D112", "4.13:D211"],
                     "gravity": ["4.9:D1", "4.13:D2"]},
        "three-link": {"mass_matrix": [f"{e}:{l}{i}" for e, l in (("5.11", "a"), ("5.12", "b"), ("5.13", "c"))
                                       for i in (1, 2, 3)],
                       "rates": [f"{e}:{l}{i}" for e, l in (("5.11", "a"), ("5.12", "b"), ("5.13", "c"))
                                 for i in range(4, 10)],
                       "gravity": ["5.11:a10", "5.12:b10", "5.13:c10"]},
    }
    for model, gr in groups.items():
        res = {g: [] for g in gr}
        res["all"] = []
        for pl in ALL_PLACEMENTS:
            d = _derivation(model, pl)
            ok_all = True
            for g, ids in gr.items():
                ok = all(_numeric_equal(byid[i].sympy_expr(), d.coefficients[byid[i].name]) for i in ids)
                if ok:
                    res[g].append(pl.describe())
                ok_all &= ok
            if ok_all:
                res["all"].append(pl.describe())
        out[model] = res
    return out


def structural_checks_printed(items=None) -> dict:
    """Symmetry, Christoffel consistency and gradient checks on the printed coefficients.

    Returns
    -------
    dict
        check name -> bool.
    """
    items = items if items is not None else load_printed()
    byname = {}
    for i in items:
        if i.kind == "coefficient" and i.id[:4] in ("4.9:", "4.13", "5.11", "5.12", "5.13"):
            byname[i.name] = i.sympy_expr()
    out = {}
    for model in ("two-link", "three-link"):
        n = 2 if model == "two-link" else 3
        q = [S[f"th{i + 1}"] for i in range(n)]
        qd = [S[f"dth{i + 1}"] for i in range(n)]
        if n == 2:
            M = sp.Matrix([[byname["D11"], byname["D12"]], [byname["D12"], byname["D22"]]])
            C = [byname["D122"] * qd[1] ** 2 + byname["D112"] * qd[0] * qd[1], byname["D211"] * qd[0] ** 2]
            G = [byname["D1"], byname["D2"]]
            sym = True   # D12 is used in both rows by construction
        else:
            M = sp.Matrix(3, 3, lambda r, c: byname[f"{'abc'[r]}{c + 1}"])
            pr = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)]
            C = [sum(byname[f"{l}{k + 4}"] * qd[a] * qd[b] for k, (a, b) in enumerate(pr)) for l in "abc"]
            G = [byname[f"{l}10"] for l in "abc"]
            sym = _exact_equal(M, M.T)
        chris = [sum(sp.Rational(1, 2) * (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i]))
                     * qd[j] * qd[k] for j in range(n) for k in range(n)) for i in range(n)]
        grad = all(_exact_equal(sp.diff(G[i], q[j]), sp.diff(G[j], q[i])) for i in range(n) for j in range(i + 1, n))
        out[f"{model}: mass matrix symmetric"] = bool(sym)
        out[f"{model}: rate terms are the Christoffel terms of the printed M"] = _exact_equal(
            sp.Matrix(C), sp.Matrix(chris))
        out[f"{model}: gravity terms are a gradient"] = bool(grad)
    return out


def run_audit(items=None) -> dict:
    """Everything: per-item results, counts, the placement finding, structural checks."""
    items = items if items is not None else load_printed()
    results = audit_items(items)
    counts = {v: 0 for v in ENGINE_VERDICTS}
    for r in results.values():
        counts[r["verdict"]] += 1
    expected = {}
    for r in results.values():
        expected[r["expected_verdict"]] = expected.get(r["expected_verdict"], 0) + 1
    disagreements = [rid for rid, r in results.items()
                     if r["verdict"] != "not_compared" and r["verdict"] != r["expected_verdict"]]
    return {"items": results, "order": [i.id for i in items], "counts": counts,
            "expected_counts": expected, "disagreements": disagreements,
            "placement": placement_forensics(items), "structural": structural_checks_printed(items)}

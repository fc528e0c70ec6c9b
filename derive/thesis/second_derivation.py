#!/usr/bin/env python
"""Second, independent derivation of the thesis's algebra, item by item.

Derives the two-link and three-link Lagrangian dynamics from the geometry
the thesis states, with sympy and nothing else from this project, and
compares every item of ``printed.toml`` (next to this file) with it.

Geometry (x forward, y up, foot at the origin)::

    knee  = l1 (cos th1, sin th1)
    coxa  = knee - l2 (cos(th1+th2), sin(th1+th2))
    body  = coxa - l3 (cos(th1+th2+th3), sin(th1+th2+th3))      (three-link)

Two-link: m1 at the knee, m2 at the coxa (= body). Three-link, as stated in
5.1: m1 at the centre of link 1, m2 at the centre of link 2, m3 at the body.
T_i = d/dt dL/dqdot_i - dL/dq_i.

Run::

    python derive/thesis/second_derivation.py            # one line per item
    python derive/thesis/second_derivation.py --verbose  # plus differences

Each line shows the verdict recorded in printed.toml and what the
comparison found: ``match`` (equal to the derivation), ``DIFF`` (not equal),
and where relevant which other mass placements, restored OCR readings or
corrected readings would match. The run ends with structural checks (mass
matrix symmetry, Christoffel symbols, gravity as a gradient, which mass
placement the printed equations of motion correspond to) and exits with
status 1 if any comparison contradicts a recorded verdict.
"""

from __future__ import annotations

import functools
import itertools
import random
import sys
import tomllib
from pathlib import Path

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

HERE = Path(__file__).resolve().parent
TOML = HERE / "printed.toml"
HALF = sp.Rational(1, 2)

# ----------------------------------------------------------------- symbols
NAMES = """th1 th2 th3 dth1 dth2 dth3 ddth1 ddth2 ddth3 l1 l2 l3 m1 m2 m3 g
T1 T2 T3 t3 tf x0 y0 xc yc d alpha beta gamma u1 u2 u3 v1 v2 det
D11 D12 D122 D112 D1 D22 D211 D2 C E""".split()
NAMES += [f"C{i}" for i in range(1, 10)] + [f"E{i}" for i in range(1, 6)]
NAMES += [f"{x}{i}" for x in "abc" for i in range(1, 11)]
NAMES += [f"A{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
NAMES += ["B11", "B12", "B13", "C11", "C12", "C13", "G1", "G2", "G3"]
NAMES += [f"A{i}" for i in range(3, 10)] + [f"B{i}" for i in range(3, 10)]
S = {n: sp.Symbol(n, real=True) for n in NAMES}
globals().update({n: s for n, s in S.items() if n not in ("E", "C", "det", "gamma", "beta")})
E_, C_, DET = S["E"], S["C"], S["det"]
th = [S["th1"], S["th2"], S["th3"]]
dth = [S["dth1"], S["dth2"], S["dth3"]]
ddth = [S["ddth1"], S["ddth2"], S["ddth3"]]
GLOB = {"Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational,
        "Symbol": sp.Symbol, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan,
        "acos": sp.acos, "atan": sp.atan, "sqrt": sp.sqrt, "Abs": sp.Abs,
        "pi": sp.pi, "Matrix": sp.ImmutableMatrix}


def parse(text, where=None):
    """Parse a transcription (own minimal parser, same conventions)."""
    local = dict(S)
    for k, v in (where or {}).items():
        local[k] = parse_expr(v, local_dict=dict(S), global_dict=dict(GLOB),
                              transformations=standard_transformations)
    return parse_expr(text, local_dict=local, global_dict=dict(GLOB),
                      transformations=standard_transformations)


# --------------------------------------------------------------- comparing
RNG = random.Random(1992)


def _points(syms, n=4):
    pts = []
    for _ in range(n):
        pt = {}
        for s in syms:
            if s.name.startswith("th"):
                pt[s] = sp.Float(RNG.uniform(0.2, 2.9), 30)
            elif s.name == "t3":
                pt[s] = sp.Float(RNG.choice((-1, 1)) * RNG.uniform(0.5, 2.0), 30)
            else:
                pt[s] = sp.Float(RNG.uniform(0.3, 1.9), 30)
        pts.append(pt)
    return pts


def _flat(x):
    if isinstance(x, sp.MatrixBase):
        return list(x)
    return [x]


def same(a, b):
    """True if a == b identically (numerically at random points, 30 digits)."""
    fa, fb = _flat(sp.sympify(a)), _flat(sp.sympify(b))
    if len(fa) != len(fb):
        return False
    syms = set()
    for x in fa + fb:
        syms |= sp.sympify(x).free_symbols
    for pt in _points(sorted(syms, key=str)):
        for x, y in zip(fa, fb):
            vx = complex(sp.N(sp.sympify(x).xreplace(pt), 30))
            vy = complex(sp.N(sp.sympify(y).xreplace(pt), 30))
            if abs(vx - vy) > 1e-15 * (1 + abs(vx) + abs(vy)):
                return False
    return True


# ------------------------------------------------------------ derivations
t = sp.Symbol("t", real=True)
qf = [sp.Function(f"q{i}")(t) for i in (1, 2, 3)]
TO_SYM = {}
for i in range(3):
    TO_SYM[qf[i].diff(t, 2)] = ddth[i]
    TO_SYM[qf[i].diff(t)] = dth[i]
    TO_SYM[qf[i]] = th[i]


def sym(x):
    """Replace q(t) and derivatives by th, dth, ddth (second derivatives first)."""
    # xreplace matches a Derivative node before it descends into it
    return sp.expand(sp.sympify(x).xreplace(TO_SYM))


def e(a):
    return sp.Matrix([sp.cos(a), sp.sin(a)])


def lagrange(L, n):
    """dL/dqdot, d/dt dL/dqdot, dL/dq and T for each coordinate."""
    out = {}
    for i in range(n):
        p = sp.diff(L, qf[i].diff(t))
        out[f"dL_ddth{i + 1}"] = sym(p)
        out[f"ddt_dL_ddth{i + 1}"] = sym(sp.diff(p, t))
        out[f"dL_dth{i + 1}"] = sym(sp.diff(L, qf[i]))
        out[f"T{i + 1}"] = sp.expand(out[f"ddt_dL_ddth{i + 1}"] - out[f"dL_dth{i + 1}"])
    return out


def split(Ti, n):
    """Coefficients of T_i: accelerations, squared rates, rate products, rest."""
    zero = {v: 0 for v in dth[:n] + ddth[:n]}
    c = {}
    for j in range(n):
        c[("dd", j)] = sp.expand(sp.diff(Ti, ddth[j]))
    vel = sp.expand(Ti - sum(c[("dd", j)] * ddth[j] for j in range(n)))
    for j in range(n):
        c[("sq", j)] = sp.expand(sp.diff(vel, dth[j], 2) / 2)
    for j, k in itertools.combinations(range(n), 2):
        c[("x", j, k)] = sp.expand(sp.diff(vel, dth[j], dth[k]))
    c["g"] = sp.expand(Ti.xreplace(zero))
    return c


def two_link():
    knee = l1 * e(qf[0])
    body = knee - l2 * e(qf[0] + qf[1])
    vk, vb = knee.diff(t), body.diff(t)
    K1 = m1 * vk.dot(vk) / 2
    K2 = m2 * vb.dot(vb) / 2
    P1, P2 = m1 * g * knee[1], m2 * g * body[1]
    L = K1 + K2 - P1 - P2
    r = {"x2": sym(body[0]), "y2": sym(body[1]), "x2dot": sym(vb[0]),
         "y2dot": sym(vb[1]), "v2sq": sym(vb.dot(vb)), "K1": sym(K1),
         "P1": sym(P1), "K2": sym(K2), "P2": sym(P2), "L": sym(L)}
    r.update(lagrange(L, 2))
    c1, c2 = split(r["T1"], 2), split(r["T2"], 2)
    r.update(D11=c1[("dd", 0)], D12=c1[("dd", 1)], D122=c1[("sq", 1)],
             D112=c1[("x", 0, 1)], D1=c1["g"], D22=c2[("dd", 1)],
             D211=c2[("sq", 0)], D2=c2["g"])
    r["_extra_zero"] = [c1[("sq", 0)], c2[("sq", 1)], c2[("x", 0, 1)],
                        sp.expand(c2[("dd", 0)] - c1[("dd", 1)])]
    return r


STATED = (HALF, HALF, HALF, HALF)        # r1K, r1P, r2K, r2P (fraction of the link)


@functools.lru_cache(maxsize=None)
def three_link(place=STATED):
    r1K, r1P, r2K, r2P = place
    knee = l1 * e(qf[0])
    p1K, p1P = r1K * knee, r1P * knee
    p2K = knee - r2K * l2 * e(qf[0] + qf[1])
    p2P = knee - r2P * l2 * e(qf[0] + qf[1])
    body = knee - l2 * e(qf[0] + qf[1]) - l3 * e(qf[0] + qf[1] + qf[2])
    v1_, v2_, v3_ = p1K.diff(t), p2K.diff(t), body.diff(t)
    K1, K2, K3 = m1 * v1_.dot(v1_) / 2, m2 * v2_.dot(v2_) / 2, m3 * v3_.dot(v3_) / 2
    P1, P2, P3 = m1 * g * p1P[1], m2 * g * p2P[1], m3 * g * body[1]
    L = K1 + K2 + K3 - P1 - P2 - P3
    r = {"xc": sym(body[0]), "yc": sym(body[1]), "xcdot": sym(v3_[0]),
         "ycdot": sym(v3_[1]), "K1": sym(K1), "P1": sym(P1), "x2": sym(p2K[0]),
         "y2": sym(p2K[1]), "x2dot": sym(v2_[0]), "y2dot": sym(v2_[1]),
         "v2sq": sym(v2_.dot(v2_)), "K2": sym(K2), "P2": sym(P2),
         "v3sq": sym(v3_.dot(v3_)), "K3": sym(K3), "P3": sym(P3), "L": sym(L)}
    r.update(lagrange(L, 3))
    for letter, i in (("a", 1), ("b", 2), ("c", 3)):
        c = split(r[f"T{i}"], 3)
        vals = [c[("dd", 0)], c[("dd", 1)], c[("dd", 2)], c[("sq", 0)], c[("sq", 1)],
                c[("sq", 2)], c[("x", 0, 1)], c[("x", 1, 2)], c[("x", 0, 2)], c["g"]]
        for k, v in enumerate(vals, start=1):
            r[f"{letter}{k}"] = v
    return r


def placement_name(p):
    f = {HALF: "centre", sp.Integer(1): "end"}
    return f"m1 K:{f[p[0]]} P:{f[p[1]]}, m2 K:{f[p[2]]} P:{f[p[3]]}"


def placement_summary(hits):
    """Describe a set of matching placements by the parameters it fixes."""
    f = {HALF: "centre", sp.Integer(1): "end"}
    labels = ("m1 in K", "m1 in P", "m2 in K", "m2 in P")
    fixed = [(labels[k], f[hits[0][k]]) for k in range(4)
             if len({h[k] for h in hits}) == 1]
    free = 4 - len(fixed)
    if len(hits) == 2 ** free:
        return "iff " + ", ".join(f"{a} at the {b}" for a, b in fixed)
    return "; ".join(placement_name(h) for h in hits)


PLACEMENTS = list(itertools.product((HALF, sp.Integer(1)), repeat=4))

# ------------------------------------------------- symbolic-level truths
# chapter 4: solve the printed 2x2 system with the D's as symbols
Dsys = sp.Matrix([[D11, D12], [D12, D22]])
Drhs = sp.Matrix([T1 - D122 * dth2**2 - D112 * dth1 * dth2 - D1, T2 - D211 * dth1**2 - D2])
DSOL = Dsys.LUsolve(Drhs).applyfunc(sp.simplify)
DET2 = D11 * D22 - D12**2


def _pieces(x):
    x = sp.expand(sp.together(x) * DET2)
    zero = {dth1: 0, dth2: 0}
    tpart = x.xreplace(zero).xreplace({D1: 0, D2: 0})
    gpart = x.xreplace(zero).xreplace({T1: 0, T2: 0})
    return [tpart / DET2, sp.diff(x, dth1, 2) / 2 / DET2, sp.diff(x, dth2, 2) / 2 / DET2,
            sp.diff(x, dth1, dth2) / DET2, gpart / DET2]


CH4SOLVED = {"C": DET2, "E": -DET2, "ddth1": DSOL[0], "ddth2": DSOL[1]}
for k, v in enumerate(_pieces(DSOL[0]), start=1):
    CH4SOLVED[f"C{k}"] = v
for k, v in enumerate(_pieces(DSOL[1]), start=1):
    CH4SOLVED[f"E{k}"] = v
T1STRUCT = D11 * ddth1 + D12 * ddth2 + D122 * dth2**2 + D112 * dth1 * dth2 + D1
T2STRUCT = D12 * ddth1 + D22 * ddth2 + D211 * dth1**2 + D2

# appendix A.3: generic 3x3 system in the symbols a1..c10
AM = sp.Matrix([[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]])
ADET = AM.det()
AINV = AM.adjugate() / ADET
N46 = sp.Matrix([[a4, a5, a6], [b4, b5, b6], [c4, c5, c6]])
N79 = sp.Matrix([[a7, a8, a9], [b7, b8, b9], [c7, c8, c9]])
SQ = sp.Matrix([dth1**2, dth2**2, dth3**2])
CR = sp.Matrix([dth1 * dth2, dth2 * dth3, dth3 * dth1])
TAU = sp.Matrix([T1 - a10, T2 - b10, T3 - c10])
A3SOL = AINV * (TAU - N46 * SQ - N79 * CR)
NCOL = sp.Matrix.hstack(N46, N79)          # columns i = 4..9
A3T = {"det": ADET, "A": AM, "Ainv": AINV}
for i in range(3):
    for j in range(3):
        A3T[f"A{i + 1}{j + 1}"] = AINV[i, j]
    A3T[f"G{i + 1}"] = (AINV * TAU)[i]
for k in range(6):
    col = AINV * NCOL[:, k]
    for row, L in enumerate("ABC"):
        A3T[f"{L}{k + 4}"] = col[row]
for i in range(3):
    A3T[f"ddth{i + 1}"] = A3SOL[i]
STRUCT5 = [sum(sp.Symbol(f"{L}{k}", real=True) * m for k, m in zip(
    range(1, 10), [ddth1, ddth2, ddth3, dth1**2, dth2**2, dth3**2, dth1 * dth2,
                   dth2 * dth3, dth3 * dth1])) + sp.Symbol(f"{L}10", real=True)
           for L in "abc"]

# appendix A.4: joint 3 kept as an input, first two rows
AM2 = sp.Matrix([[a1, a2], [b1, b2]])
AINV2 = AM2.adjugate() / AM2.det()
RHS2 = sp.Matrix([T1 - a10 - a3 * ddth3 - a4 * dth1**2 - a5 * dth2**2 - a6 * dth3**2
                  - a7 * dth1 * dth2 - a8 * dth2 * dth3 - a9 * dth3 * dth1,
                  T2 - b10 - b3 * ddth3 - b4 * dth1**2 - b5 * dth2**2 - b6 * dth3**2
                  - b7 * dth1 * dth2 - b8 * dth2 * dth3 - b9 * dth3 * dth1])
A4SOL = AINV2 * RHS2
A4T = {"A": AM2, "Ainv": AINV2, "ddth1": A4SOL[0], "ddth2": A4SOL[1]}
for i in range(2):
    for j in range(2):
        A4T[f"A{i + 1}{j + 1}"] = AINV2[i, j]
    A4T[f"G{i + 1}"] = (AINV2 * sp.Matrix([T1 - a10, T2 - b10]))[i]
for k in range(3, 10):
    col = AINV2 * sp.Matrix([sp.Symbol(f"a{k}", real=True), sp.Symbol(f"b{k}", real=True)])
    A4T[f"A{k}"], A4T[f"B{k}"] = col[0], col[1]

# appendix A.5: frames and velocities (u_i = generalized speeds)
u = [u1, u2, u3]
FR = {"a1": sp.Matrix([sp.cos(th1), sp.sin(th1)]), "a2": sp.Matrix([-sp.sin(th1), sp.cos(th1)]),
      "b1": -e(th1 + th2), "b2": sp.Matrix([sp.sin(th1 + th2), -sp.cos(th1 + th2)]),
      "c1": -e(th1 + th2 + th3),
      "c2": sp.Matrix([sp.sin(th1 + th2 + th3), -sp.cos(th1 + th2 + th3)])}
_speed = {dth1: u1, dth2: u2, dth3: u3}
_tl = three_link()
A5T = {"wA": u1, "wB": u1 + u2, "wC": u1 + u2 + u3, "wB_rel": u1 + u2, "wC_rel": u1 + u2 + u3,
       "VP1": sp.Matrix([-l1 * u1 * sp.sin(th1), l1 * u1 * sp.cos(th1)]),
       "VP2": sp.Matrix([sym((l1 * e(qf[0]) - l2 * e(qf[0] + qf[1])).diff(t)[k]).xreplace(_speed)
                         for k in (0, 1)]),
       "VP3": sp.Matrix([_tl["xcdot"].xreplace(_speed), _tl["ycdot"].xreplace(_speed)]),
       "v1": _tl["xcdot"].xreplace(_speed), "v2": _tl["ycdot"].xreplace(_speed)}
A5T.update(FR)
A5T["vmag"] = sp.sqrt(v1**2 + v2**2)
A5T["vdir"] = sp.atan(v2 / v1)


# ------------------------------------------------------ numeric (A.1/A.2)
def two_link_config(q1, q2, L1=10.4, L2=11.9):
    k = (L1 * sp.cos(q1), L1 * sp.sin(q1))
    return (k[0] - L2 * sp.cos(q1 + q2), k[1] - L2 * sp.sin(q1 + q2))


CONFIGS = [(1.75, 1.40), (1.60, 1.10), (2.00, 1.90), (1.45, 0.95)]


def check_initial(key, value_fn, printed):
    """Evaluate a printed A.1/A.2 formula on known configurations."""
    for q1, q2 in CONFIGS:
        q1, q2 = sp.Float(q1, 30), sp.Float(q2, 30)
        L1, L2, L3 = sp.Float(10.4, 30), sp.Float(11.9, 30), sp.Float(2.2, 30)
        X0, Y0 = two_link_config(q1, q2, L1, L2)
        gam = sp.atan2(Y0, X0)                       # link 3 along foot-body line
        q3 = gam + sp.pi - q1 - q2
        XC, YC = X0 + L3 * sp.cos(gam), Y0 + L3 * sp.sin(gam)
        env = {l1: L1, l2: L2, l3: L3, th1: q1, th2: q2, th3: q3, x0: X0, y0: Y0,
               xc: XC, yc: YC, S["d"]: sp.sqrt(X0**2 + Y0**2),
               S["alpha"]: q1 - sp.atan2(Y0, X0), S["beta"]: sp.atan2(Y0, X0),
               S["gamma"]: gam}
        want = value_fn(env, q1, q2, q3)
        got = sp.sympify(printed).xreplace(env)
        if abs(complex(sp.N(got - want, 30))) > 1e-20:
            return False
    return True


INITIAL = {
    "A.1:dsq": lambda v, *q: v[x0]**2 + v[y0]**2,
    "A.1:dsq_cos": lambda v, *q: v[x0]**2 + v[y0]**2,
    "A.1:th2": lambda v, q1, q2, q3: q2,
    "A.1:alpha": lambda v, q1, q2, q3: q1 - sp.atan2(v[y0], v[x0]),
    "A.1:beta": lambda v, *q: sp.atan2(v[y0], v[x0]),
    "A.1:th1_ab": lambda v, q1, q2, q3: q1,
    "A.1:th1": lambda v, q1, q2, q3: q1,
    "A.2:gamma_def": lambda v, q1, q2, q3: sp.atan2(v[yc] - v[y0], v[xc] - v[x0]),
    "A.2:x0": lambda v, *q: v[x0],
    "A.2:y0": lambda v, *q: v[y0],
    "A.2:gamma": lambda v, *q: sp.atan2(v[yc], v[xc]),
    "A.2:dsq": lambda v, *q: v[x0]**2 + v[y0]**2,
    "A.2:th1": lambda v, q1, q2, q3: q1,
    "A.2:th2": lambda v, q1, q2, q3: q2,
    "A.2:th3": lambda v, q1, q2, q3: q3,
}

# ------------------------------------------------- alternative readings
# id -> list of (description, expression) tried when the printed one differs
ALT = {
    "4.6:dL_ddth1": [("without the extra dth1 factor",
                      "(m1 + m2)*l1**2*dth1 + m2*l2**2*(dth1 + dth2) - m2*l1*l2*(2*dth1 + dth2)*cos(th2)")],
    "5.x:ycdot": [("with -l3 (sign corrected)",
                   "l1*dth1*cos(th1) - l2*(dth1 + dth2)*cos(th1 + th2) - l3*(dth1 + dth2 + dth3)*cos(th1 + th2 + th3)")],
    "5.5:K2": [("with 1/8*m2*l2**2",
                "1/2*m2*l1**2*dth1**2 + 1/8*m2*l2**2*(dth1 + dth2)**2 - 1/2*m2*l1*l2*dth1*(dth1 + dth2)*cos(th2)")],
    "5.9:L": [("with 1/2*(1/4*m2 + m3) and (1/2*m2 + m3)*g*l2",
               "1/2*(m1 + m2 + m3)*l1**2*dth1**2 + 1/2*(1/4*m2 + m3)*l2**2*(dth1 + dth2)**2 + 1/2*m3*l3**2*(dth1 + dth2 + dth3)**2"
               " - (1/2*m2 + m3)*l1*l2*dth1*(dth1 + dth2)*cos(th2) + m3*l2*l3*(dth1 + dth2)*(dth1 + dth2 + dth3)*cos(th3)"
               " - m3*l1*l3*dth1*(dth1 + dth2 + dth3)*cos(th2 + th3)"
               " - (1/2*m1 + m2 + m3)*g*l1*sin(th1) + (1/2*m2 + m3)*g*l2*sin(th1 + th2) + m3*g*l3*sin(th1 + th2 + th3)")],
    "5.x:ddt_dL_ddth1": [("with (2*ddth1 + ddth2) and double dots on the m3*l3**2 term",
                          "(m1 + m2 + m3)*l1**2*ddth1 + (1/4*m2 + m3)*l2**2*(ddth1 + ddth2) + m3*l3**2*(ddth1 + ddth2 + ddth3)"
                          " - (1/2*m2 + m3)*l1*l2*(2*ddth1 + ddth2)*cos(th2) + (1/2*m2 + m3)*l1*l2*dth2*(2*dth1 + dth2)*sin(th2)"
                          " + m3*l2*l3*(2*ddth1 + 2*ddth2 + ddth3)*cos(th3) - m3*l2*l3*dth3*(2*dth1 + 2*dth2 + dth3)*sin(th3)"
                          " - m3*l1*l3*(2*ddth1 + ddth2 + ddth3)*cos(th2 + th3) + m3*l1*l3*(dth2 + dth3)*(2*dth1 + dth2 + dth3)*sin(th2 + th3)"),
                         ("with double dots only (first slip kept)",
                          "(m1 + m2 + m3)*l1**2*ddth1 + (1/4*m2 + m3)*l2**2*(ddth1 + ddth2) + m3*l3**2*(ddth1 + ddth2 + ddth3)"
                          " - (1/2*m2 + m3)*l1*l2*(ddth1 + ddth2)*cos(th2) + (1/2*m2 + m3)*l1*l2*dth2*(2*dth1 + dth2)*sin(th2)"
                          " + m3*l2*l3*(2*ddth1 + 2*ddth2 + ddth3)*cos(th3) - m3*l2*l3*dth3*(2*dth1 + 2*dth2 + dth3)*sin(th3)"
                          " - m3*l1*l3*(2*ddth1 + ddth2 + ddth3)*cos(th2 + th3) + m3*l1*l3*(dth2 + dth3)*(2*dth1 + dth2 + dth3)*sin(th2 + th3)")],
    "5.x:ddt_dL_ddth2": [("with cos(th3) and sin(th2 + th3) restored",
                          "(1/4*m2 + m3)*l2**2*(ddth1 + ddth2) + m3*l3**2*(ddth1 + ddth2 + ddth3) - (1/2*m2 + m3)*l1*l2*ddth1*cos(th2)"
                          " + (1/2*m2 + m3)*l1*l2*dth1*dth2*sin(th2) + m3*l2*l3*(2*ddth1 + 2*ddth2 + ddth3)*cos(th3)"
                          " - m3*l2*l3*dth3*(2*dth1 + 2*dth2 + dth3)*sin(th3) - m3*l1*l3*ddth1*cos(th2 + th3) + m3*l1*l3*dth1*(dth2 + dth3)*sin(th2 + th3)")],
    "5.x:ddt_dL_ddth3": [("with +m3*l2*l3*(ddth1 + ddth2)*cos(th3)",
                          "m3*l3**2*(ddth1 + ddth2 + ddth3) + m3*l2*l3*(ddth1 + ddth2)*cos(th3) - m3*l2*l3*dth3*(dth1 + dth2)*sin(th3)"
                          " - m3*l1*l3*ddth1*cos(th2 + th3) + m3*l1*l3*dth1*(dth2 + dth3)*sin(th2 + th3)")],
    "A.3:row1": [("with a8, a9 on the 2nd and 3rd products",
                  "a1*ddth1 + a2*ddth2 + a3*ddth3 - (T1 - a4*dth1**2 - a5*dth2**2 - a6*dth3**2 - a7*dth1*dth2 - a8*dth2*dth3 - a9*dth3*dth1 - a10)")],
    "A.4:ddth2": [("with G2",
                   "G2 - B3*ddth3 - B4*dth1**2 - B5*dth2**2 - B6*dth3**2 - B7*dth1*dth2 - B8*dth2*dth3 - B9*dth3*dth1")],
    "A.5:b2": [("with S1*C2 + C1*S2", "Matrix([S1*C2 + C1*S2, S1*S2 - C1*C2])")],
    "A.5:c1": [("with the lost term - S3*(S1*S2 - C1*C2) restored",
                "Matrix([C3*(S1*S2 - C1*C2) + S3*(S1*C2 + C1*S2), -(C3*(S1*C2 + C1*S2) - S3*(S1*S2 - C1*C2))])")],
    "A.5:c2": [("n2 read -(S3(..) - C3(..))",
                "Matrix([-S3*(S1*S2 - C1*C2) + C3*(S1*C2 + C1*S2), -(S3*(S1*C2 + C1*S2) - C3*(S1*S2 - C1*C2))])"),
               ("n2 read -(S3(..)) only",
                "Matrix([-S3*(S1*S2 - C1*C2) + C3*(S1*C2 + C1*S2), -(S3*(S1*C2 + C1*S2))])"),
               ("n2 without the leading minus",
                "Matrix([-S3*(S1*S2 - C1*C2) + C3*(S1*C2 + C1*S2), S3*(S1*C2 + C1*S2) + C3*(S1*S2 - C1*C2)])")],
    "A.5:v2": [("with +u1*l1*C1",
                "u1*l1*C1 + l2*(u1 + u2)*(S1*S2 - C1*C2) + l3*(u1 + u2 + u3)*(S1*C2*S3 + C1*S2*S3 + S1*S2*C3 - C1*C2*C3)")],
    "A.5:wB_rel": [("read as A_omega_B (relative, = u2)", None)],
    "A.5:wC_rel": [("read as B_omega_C (relative, = u3)", None)],
}
RELATIVE = {"A.5:wB_rel": u2, "A.5:wC_rel": u3}


# ---------------------------------------------------------------- checker
def load():
    return tomllib.loads(TOML.read_text())["item"]


def truth_for(it, tw, tl):
    """Return (printed value with coefficient symbols replaced, truth)."""
    iid, key = it["id"], it["id"].split(":", 1)[1]
    p = parse(it["expr"], it.get("where"))
    if iid.startswith("4."):
        if key in ("rearranged1", "rearranged2"):
            return p.xreplace({T1: T1STRUCT, T2: T2STRUCT}), 0
        if key in CH4SOLVED:
            sub = {C_: CH4SOLVED["C"], E_: CH4SOLVED["E"]}
            sub.update({S[f"C{k}"]: CH4SOLVED[f"C{k}"] for k in range(1, 6)})
            sub.update({S[f"E{k}"]: CH4SOLVED[f"E{k}"] for k in range(1, 6)})
            return p.xreplace(sub), CH4SOLVED[key]
        sub = {S[k]: tw[k] for k in ("D11", "D12", "D122", "D112", "D1", "D22", "D211", "D2")}
        return p.xreplace(sub), tw[key]
    if iid.startswith("5."):
        if key == "T3slip":
            return p, sp.sign(t3) * (sp.Abs(t3) - tf)
        sub = {S[f"{x}{k}"]: tl[f"{x}{k}"] for x in "abc" for k in range(1, 11)}
        return p.xreplace(sub), tl[key]
    if iid.startswith("A.3"):
        if key.startswith("row") or key in ("matrix",):
            s = {T1: STRUCT5[0], T2: STRUCT5[1], T3: STRUCT5[2]}
            return p.xreplace(s), (sp.zeros(3, 1) if key == "matrix" else 0)
        sub = {S[n]: A3T[n] for n in A3T if n in S and n != "A"}
        if key in ("premult", "G"):
            sub.update({ddth[i]: A3SOL[i] for i in range(3)})
            return p.xreplace(sub), sp.zeros(3, 1)
        return p.xreplace(sub), A3T[key]
    if iid.startswith("A.4"):
        if key == "T3hold":
            return p, STRUCT5[2]
        sub = {S[n]: A4T[n] for n in A4T if n in S and n != "A"}
        if key == "premult":
            sub.update({ddth1: A4SOL[0], ddth2: A4SOL[1]})
            return p.xreplace(sub), sp.zeros(2, 1)
        return p.xreplace(sub), A4T[key]
    if iid.startswith("A.5"):
        return p, A5T[key]
    raise KeyError(iid)


def main(argv):
    verbose = "--verbose" in argv
    items = load()
    byid = {it["id"]: it for it in items}
    tw, tl = two_link(), three_link()
    alt_tl = {pl: three_link(pl) for pl in PLACEMENTS if pl != STATED}
    problems = []
    results = {}
    print(f"{'id':24s} {'recorded':12s} result")
    print("-" * 100)
    for it in items:
        iid, verdict = it["id"], it.get("expected_verdict", "?")
        key = iid.split(":", 1)[1]
        extra = []
        if iid in INITIAL:
            ok = check_initial(key, INITIAL[iid], parse(it["expr"], it.get("where")))
            got = None
        else:
            got, want = truth_for(it, tw, tl)
            ok = same(got, want)
        if iid == "4.7:ddt_dL_ddth1":
            rate_part = tw[key].xreplace({ddth1: 0, ddth2: 0})
            extra.append("rate-dependent part " + ("matches" if same(got, rate_part) else "DIFFERS"))
        if not ok and iid.startswith("5.") and key in tl:
            sub = {}
            hits = []
            for pl, alt in alt_tl.items():
                sub = {S[f"{x}{k}"]: alt[f"{x}{k}"] for x in "abc" for k in range(1, 11)}
                if same(parse(it["expr"], it.get("where")).xreplace(sub), alt[key]):
                    hits.append(pl)
            if hits:
                extra.append("matches placement " + placement_summary(hits))
        alt_ok = False
        if not ok and iid in ALT:
            for desc, text in ALT[iid]:
                if text is None:
                    hit = same(parse(it["expr"]), RELATIVE[iid])
                else:
                    alt_item = dict(it, expr=text)
                    a, w = truth_for(alt_item, tw, tl)
                    hit = same(a, w)
                    if not hit and iid.startswith("5."):
                        for pl, alt in alt_tl.items():
                            sub = {S[f"{x}{k}"]: alt[f"{x}{k}"] for x in "abc" for k in range(1, 11)}
                            if same(parse(text).xreplace(sub), alt[key]):
                                hit = True
                                desc += f" [under {placement_name(pl)}]"
                                break
                alt_ok |= hit
                extra.append(f"{desc}: {'matches' if hit else 'differs'}")
        status = "match" if ok else "DIFF"
        results[iid] = ok
        consistent = (verdict == "correct") == ok
        if verdict == "assumption":
            consistent = consistent and any(x.startswith("matches placement") for x in extra)
        if verdict == "ocr" and iid == "4.7:ddt_dL_ddth1":
            consistent = consistent and extra[0].endswith("matches")
        if verdict in ("slip", "propagates", "undecidable", "ocr") and iid in ALT:
            consistent = consistent and alt_ok
        if not consistent:
            problems.append(iid)
        flag = "" if consistent else "   <-- CONTRADICTS RECORDED VERDICT"
        print(f"{iid:24s} {verdict:12s} {status}" + (" | " + " | ".join(extra) if extra else "") + flag)
        if verbose and not ok and got is not None:
            diff = (got - want)
            diff = diff.applyfunc(sp.simplify) if isinstance(diff, sp.MatrixBase) else sp.simplify(sp.expand_trig(diff))
            print(f"{'':37s}printed - derived = {diff}")

    # ------------------------------------------------- inheritance (depends)
    print("\nInheritance through `depends` (who refers, transitively, to a non-correct item):")
    bad = [i for i, it in byid.items() if it.get("expected_verdict") != "correct"]
    for b in bad:
        users = [i for i in byid if b in closure(byid, i)]
        if users:
            by_sec = {}
            for i in users:
                by_sec.setdefault(i.split(":")[0], []).append(i)
            desc = "; ".join(f"{sec}: {len(v)} item(s)" if len(v) > 3 else ", ".join(v)
                             for sec, v in by_sec.items())
            print(f"  {b} ({byid[b]['expected_verdict']}) -> {desc}")

    # ------------------------------------------------- expanded checks
    print("\nExpanded checks (printed dependencies substituted, numerically):")
    expanded_checks(byid, tw, tl)

    # ------------------------------------------------- structural checks
    print("\nStructural checks:")
    structural(byid, tw)

    print()
    if problems:
        print("CONTRADICTIONS with recorded verdicts:", ", ".join(problems))
        return 1
    counts = {}
    for it in items:
        counts[it.get("expected_verdict")] = counts.get(it.get("expected_verdict"), 0) + 1
    print(f"{len(items)} items; every comparison agrees with the recorded verdict. Verdicts: {counts}")
    return 0


def closure(byid, i, seen=None):
    """Ids item `i` depends on, transitively."""
    seen = set() if seen is None else seen
    for dep in byid[i].get("depends", []):
        if dep not in seen:
            seen.add(dep)
            closure(byid, dep, seen)
    return seen


def _printed_value(byid, iid, env, memo):
    """Numeric value of a printed item with its printed dependencies."""
    if iid in memo:
        return memo[iid]
    it = byid[iid]
    p = parse(it["expr"], it.get("where"))
    sub = dict(env)
    for dep in it.get("depends", []):
        name = dep.split(":", 1)[1]
        val = _printed_value(byid, dep, env, memo)
        if name == "dsq":
            sub[S["d"]] = sp.sqrt(val)
        else:
            sub[S[name]] = val
    val = sp.N(p.xreplace(sub), 30)
    memo[iid] = val
    return val


def expanded_checks(byid, tw, tl):
    env = {s: v for s, v in _points([th1, th2, th3, dth1, dth2, dth3, ddth1, ddth2, ddth3,
                                      l1, l2, l3, m1, m2, m3, g, T1, T2, T3, u1, u2, u3],
                                     n=1)[0].items()}
    thesis_eom = three_link((sp.Integer(1), HALF, HALF, HALF))
    # true accelerations of the three-link model for given torques
    def accel(tlx):
        M = sp.Matrix(3, 3, lambda i, j: tlx["abc"[i] + str(j + 1)])
        rest = sp.Matrix([sp.expand(tlx[f"T{i + 1}"] - sum(M[i, j] * ddth[j] for j in range(3)))
                          for i in range(3)])
        M = M.xreplace(env).evalf(30)
        rest = rest.xreplace(env).evalf(30)
        return M.LUsolve(sp.Matrix([T1, T2, T3]).xreplace(env) - rest)
    def accel2(twx):
        M = sp.Matrix([[twx["D11"], twx["D12"]], [twx["D12"], twx["D22"]]]).xreplace(env).evalf(30)
        rest = sp.Matrix([twx["T1"] - twx["D11"] * ddth1 - twx["D12"] * ddth2,
                          twx["T2"] - twx["D12"] * ddth1 - twx["D22"] * ddth2]).xreplace(env).evalf(30)
        return M.LUsolve(sp.Matrix([T1, T2]).xreplace(env) - rest)
    acc2 = accel2(tw)
    acc_stated, acc_thesis = accel(tl), accel(thesis_eom)
    targets = [
        ("4.9:T1", tw["T1"], None), ("4.13:T2", tw["T2"], None),
        ("4.x:ddth1", acc2[0], None), ("4.x:ddth2", acc2[1], None),
        ("5.11:T1", tl["T1"], thesis_eom["T1"]), ("5.12:T2", tl["T2"], thesis_eom["T2"]),
        ("5.13:T3", tl["T3"], thesis_eom["T3"]),
        ("A.3.3:ddth1", acc_stated[0], acc_thesis[0]), ("A.3.4:ddth2", acc_stated[1], acc_thesis[1]),
        ("A.3.5:ddth3", acc_stated[2], acc_thesis[2]),
        ("A.5:vmag", sp.sqrt(A5T["v1"]**2 + A5T["v2"]**2), None),
        ("A.5:vdir", sp.atan(A5T["v2"] / A5T["v1"]), None),
    ]
    for iid, want, want_thesis in targets:
        memo = {}
        got = _printed_value(byid, iid, env, memo)
        w = sp.N(sp.sympify(want).xreplace(env), 30)
        ok = abs(complex(got - w)) < 1e-15 * (1 + abs(complex(w)))
        line = f"  {iid:14s} vs stated geometry: {'match' if ok else 'DIFF'}"
        if not ok:
            via = sorted(d for d in closure(byid, iid) if byid[d].get("expected_verdict") != "correct")
            line += f" (via {', '.join(via)})"
        if want_thesis is not None and not ok:
            w2 = sp.N(sp.sympify(want_thesis).xreplace(env), 30)
            ok2 = abs(complex(got - w2)) < 1e-15 * (1 + abs(complex(w2)))
            line += f"; vs m1 at the knee in K / centre in P: {'match' if ok2 else 'DIFF'}"
        print(line)


def christoffel(M, q, i, j, k):
    return (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i])) / 2


def structural(byid, tw):
    P = {i: parse(it["expr"], it.get("where")) for i, it in byid.items()}
    # two-link
    M = sp.Matrix([[P["4.9:D11"], P["4.9:D12"]], [P["4.9:D12"], P["4.13:D22"]]])
    printed_rates = {(0, 0, 0): 0, (0, 1, 1): P["4.9:D122"], (0, 0, 1): P["4.9:D112"],
                     (1, 0, 0): P["4.13:D211"], (1, 1, 1): 0, (1, 0, 1): 0}
    ok = True
    for (i, j, k), val in printed_rates.items():
        cs = christoffel(M, th, i, j, k) * (1 if j == k else 2)
        ok &= same(cs, val)
    print(f"  two-link: printed D122, D112, D211 (and the absent terms) = Christoffel terms of the printed mass matrix: {ok}")
    print(f"  two-link: gravity D1, D2 is a gradient (dD1/dth2 = dD2/dth1): "
          f"{same(sp.diff(P['4.9:D1'], th2), sp.diff(P['4.13:D2'], th1))}")
    # three-link
    A = sp.Matrix(3, 3, lambda i, j: P[f"5.1{i + 1}:{'abc'[i]}{j + 1}"])
    sym_ok = same(A, A.T)
    print(f"  three-link: printed mass matrix [a1 a2 a3; b1 b2 b3; c1 c2 c3] symmetric: {sym_ok}")
    ok = True
    slots = {(0, 0): 4, (1, 1): 5, (2, 2): 6, (0, 1): 7, (1, 2): 8, (0, 2): 9}
    bad = []
    for i in range(3):
        for (j, k), n in slots.items():
            cs = christoffel(A, th, i, j, k) * (1 if j == k else 2)
            val = P[f"5.1{i + 1}:{'abc'[i]}{n}"]
            if not same(cs, val):
                ok = False
                bad.append(f"{'abc'[i]}{n}")
    print(f"  three-link: printed a4..a9, b4..b9, c4..c9 = Christoffel terms of the printed mass matrix: {ok}"
          + (f" (differ: {bad})" if bad else ""))
    G = [P["5.11:a10"], P["5.12:b10"], P["5.13:c10"]]
    grad = all(same(sp.diff(G[i], th[j]), sp.diff(G[j], th[i])) for i, j in ((0, 1), (0, 2), (1, 2)))
    print(f"  three-link: printed a10, b10, c10 form a gradient: {grad}")
    kin, pot = [], []
    for pl in PLACEMENTS:
        tlx = three_link(pl)
        Mx = sp.Matrix(3, 3, lambda i, j: tlx[f"{'abc'[i]}{j + 1}"])
        if same(Mx, A):
            kin.append(pl)
        if same(sp.Matrix(G), sp.Matrix([tlx["a10"], tlx["b10"], tlx["c10"]])):
            pot.append(pl)
    f = {HALF: "centre", sp.Integer(1): "end"}
    print("  three-link: printed mass matrix corresponds to m1 at the "
          + ", ".join(sorted({f[p[0]] for p in kin})) + " and m2 at the "
          + ", ".join(sorted({f[p[2]] for p in kin})) + " of its link (kinetic energy)")
    print("  three-link: printed gravity terms correspond to m1 at the "
          + ", ".join(sorted({f[p[1]] for p in pot})) + " and m2 at the "
          + ", ".join(sorted({f[p[3]] for p in pot})) + " of its link (potential energy)")
    print(f"  two-link: derived T1 has no dth1^2 term and T2 no dth2^2, dth1*dth2 terms; D12 appears in both: "
          f"{all(same(z, 0) for z in tw['_extra_zero'])}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

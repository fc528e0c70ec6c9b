"""Derive-time checks of a model's mechanics: equations that cannot be integrated are a spec error.

A spec can be well formed and still describe a leg whose equations of motion
have no solution: a link that carries no mass, or a joint with nothing beyond
it, leaves a joint motion that moves no mass, so the mass matrix M(q) is
singular and the generated right-hand side, which solves ``M qddot = b``,
divides by zero at run time. :func:`check_mass_matrix` finds that when the
model is derived, and names the links, masses and joints at fault.

M(q) is evaluated numerically with the spec's own parameters (cgs) at

* the initial poses the spec implies: the body at a grid of positions above
  the ground, from just beyond the closest to just short of the farthest reach
  of the first two links (thesis A.1/A.2), where the pose lies within the
  joint limits, and
* a deterministic grid of joint angles, :data:`GRID_POINTS` points at most,
  spanning each joint's limits (both ends included: a run evaluates its
  equations at the limit where it stops) or a full turn when it has none.

M must be symmetric (exactly: entry by entry, symbolically), and at each of
them positive definite with a condition number (largest over smallest
eigenvalue) below :data:`MAX_CONDITION`.

Examples
--------
>>> from beetleleg_gen.derive.equations import EquationsOfMotion
>>> from beetleleg_gen.derive.spec import MODELS_DIR, load_spec, parse_spec
>>> spec = load_spec(MODELS_DIR / "two_link.toml")
>>> check_mass_matrix(spec, EquationsOfMotion.from_spec(spec)) is None
True
>>> three = (MODELS_DIR / "three_link.toml").read_text()
>>> light = parse_spec(three.replace("mass_g = 0.01", "mass_g = 1e-30"), "light.toml")
>>> check_mass_matrix(light, EquationsOfMotion.from_spec(light))
Traceback (most recent call last):
...
beetleleg_gen.derive.spec_checks.SpecError: light.toml: mass matrix M(q) is singular at ...: links 'tibia' ... and 'femur' ...
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.spec import Spec, SpecError

__all__ = ["MAX_CONDITION", "GRID_POINTS", "LIGHT_FRACTION", "check_mass_matrix", "mass_matrix_samples"]

#: the largest condition number of M(q) allowed
MAX_CONDITION = 1e12
#: how many joint-angle grid points at most (spread evenly over the joints)
GRID_POINTS = 4096
#: seed of the grid's random choice of points for a long chain (deterministic)
GRID_SEED = 12
#: body positions per axis (hip distance, direction) of the initial-pose sample
POSE_GRID = 9
#: a link whose mass is below this fraction of the leg's total carries "almost no mass"
LIGHT_FRACTION = 1e-6
#: components of a null motion smaller than this fraction of the largest are not part of it
_MOTION_TOL = 1e-3


def _limits(spec: Spec) -> list[tuple[float, float]]:
    """Each joint's angle range in rad: its limits, or a full turn."""
    return [(-math.pi, math.pi) if j.limits_deg is None else tuple(math.radians(a) for a in j.limits_deg)
            for j in spec.joints]


def _grid(spec: Spec) -> np.ndarray:
    """Joint angles on an even grid within the limits, ``(points, n)``.

    ``k`` points per joint, ``k^n`` about :data:`GRID_POINTS` but at least 3 per
    joint; when ``3^n`` exceeds ``2 GRID_POINTS`` (9 joints or more) a
    deterministic random choice of ``2 GRID_POINTS`` of its points (every corner
    of the joint ranges stays possible, ends included).
    """
    n = spec.n
    k = max(3, int(round(GRID_POINTS ** (1.0 / n))))
    axes = []
    for j, (lo, hi) in zip(spec.joints, _limits(spec)):
        axes.append(np.linspace(lo, hi, k) if j.limits_deg is not None
                    else np.linspace(lo, hi, k, endpoint=False))
    if k ** n > 2 * GRID_POINTS:
        rng = np.random.default_rng(GRID_SEED)
        idx = rng.integers(0, k, size=(2 * GRID_POINTS, n))
        idx[0], idx[1] = 0, k - 1                 # both ends of every range
        return np.stack([axes[i][idx[:, i]] for i in range(n)], axis=-1)
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=-1)


def _initial_poses(spec: Spec, eom: EquationsOfMotion, values: dict) -> np.ndarray:
    """Joint angles of the initial poses over a grid of body positions, ``(points, n)``."""
    ch = eom.chain
    pose = eom.initial_pose
    l1, l2 = values[ch.lengths[0]], values[ch.lengths[1]]
    extra = sum(values[ch.lengths[k]] for k in spec.aligned_links)
    d = np.linspace(abs(l1 - l2), l1 + l2, POSE_GRID + 2)[1:-1]
    beta = np.linspace(0.0, math.pi, POSE_GRID + 2)[1:-1]
    D, B = np.meshgrid(d, beta, indexing="ij")
    x, y = ((D + extra) * np.cos(B)).ravel(), ((D + extra) * np.sin(B)).ravel()
    above = y > spec.min_height_mm / 10.0
    x, y = x[above], y[above]
    symbols = list(values)
    f = sp.lambdify([pose.x, pose.y] + symbols, [sp.sympify(a) for a in pose.angles], "numpy")
    with np.errstate(invalid="ignore"):
        raw = np.stack([np.broadcast_to(np.asarray(a, dtype=float), x.shape)
                        for a in f(x, y, *(values[s] for s in symbols))], axis=-1)
    q = np.arctan2(np.sin(raw), np.cos(raw))  # wrapped to (-pi, pi] as the kernel's initial_angles
    ok = np.isfinite(q).all(axis=1)
    for i, (lo, hi) in enumerate(_limits(spec)):
        if spec.joints[i].limits_deg is not None:
            ok &= (q[:, i] > lo) & (q[:, i] < hi)
    return q[ok]


def mass_matrix_samples(spec: Spec, eom: EquationsOfMotion) -> tuple[np.ndarray, np.ndarray]:
    """M(q) at the sample poses of :func:`check_mass_matrix`.

    Returns
    -------
    q : numpy.ndarray
        ``(points, n)`` joint angles, rad: the initial poses first, then the grid.
    M : numpy.ndarray
        ``(points, n, n)`` mass matrices, g*cm^2, with the spec's parameters (the
        upper triangle evaluated, mirrored: :func:`check_mass_matrix` checks the
        symmetry symbolically).
    """
    n = spec.n
    values = eom.chain.param_values()
    q = np.concatenate([_initial_poses(spec, eom, values), _grid(spec)])
    # the parameters are arguments, not substituted: substituting into a long chain's M takes minutes
    symbols = list(values)
    upper = [(i, j) for i in range(n) for j in range(i, n)]
    f = sp.lambdify(list(eom.chain.q) + symbols, [sp.sympify(eom.M[i, j]) for i, j in upper], "numpy")
    cols = f(*q.T, *(values[s] for s in symbols))
    M = np.empty((len(q), n, n))
    for (i, j), c in zip(upper, cols):
        M[:, i, j] = M[:, j, i] = np.broadcast_to(np.asarray(c, dtype=float), (len(q),))
    return q, M


def _pose_text(spec: Spec, q: np.ndarray) -> str:
    return ", ".join(f"{j.coordinate} = {math.degrees(a):.4g} deg" for j, a in zip(spec.joints, q))


def _join(parts: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def _link_loads(spec: Spec) -> list[list]:
    """The point masses that move with each link (a mass at ``at = 0`` sits on the previous link's end)."""
    loads: list[list] = [[] for _ in spec.links]
    for m in spec.masses:
        if m.at_kinetic > 0:
            loads[m.link].append(m)
        elif m.link > 0:
            loads[m.link - 1].append(m)
    return loads


def _diagnosis(spec: Spec, v: np.ndarray) -> str:
    """Which links, masses and joints leave the joint motion ``v`` moving no mass."""
    v = v / np.abs(v).max()
    if v[np.abs(v).argmax()] < 0:
        v = -v
    moving = [i for i in range(spec.n) if abs(v[i]) > _MOTION_TOL]
    if len(moving) == 1:
        j = spec.joints[moving[0]]
        motion = f"joint '{j.name}' ({j.coordinate})"
    else:
        motion = "the joint motion (" + ", ".join(f"{spec.joints[i].name} {v[i]:+.2f}" for i in moving) + ")"
    loads = _link_loads(spec)
    total = sum(m.mass_g for m in spec.masses)
    light = [k for k in range(moving[0], spec.n) if sum(m.mass_g for m in loads[k]) <= LIGHT_FRACTION * total]
    if light:
        parts = [f"'{spec.links[k].name}' ("
                 + (", ".join(f"mass '{m.name}' {m.mass_g:g} g" for m in loads[k]) or "no mass") + ")"
                 for k in light]
        almost = any(loads[k] for k in light)
        carry = "link " + parts[0] + " carries" if len(parts) == 1 else "links " + _join(parts) + " carry"
        amount = f"almost no mass (below {LIGHT_FRACTION:g} of the total {total:g} g)" if almost else "no mass"
        return f"{carry} {amount}, so {motion} moves no mass; give each link a [[mass]] with mass_g > 0 and at > 0"
    placed = ", ".join(f"'{m.name}' (link '{spec.links[m.link].name}', at {m.at_kinetic:g})" for m in spec.masses)
    return (f"{motion} moves no mass at this pose: masses {placed} do not fix every joint; "
            "move a mass off a joint (at > 0), give a link a mass, or limit the joints away from this pose")


def check_mass_matrix(spec: Spec, eom: EquationsOfMotion, samples=None) -> None:
    """Refuse a model whose mass matrix is singular or ill-conditioned somewhere it may run.

    Parameters
    ----------
    spec : Spec
    eom : EquationsOfMotion
        The equations derived from ``spec``.
    samples : tuple of numpy.ndarray, optional
        ``(q, M)`` from :func:`mass_matrix_samples`, when already computed.

    Raises
    ------
    SpecError
        One line naming the spec, the pose, the condition number and the links,
        masses or joints at fault.
    """
    where = f"{spec.path}: mass matrix M(q)"
    Ms = eom.M
    for i in range(spec.n):
        for j in range(i + 1, spec.n):
            if Ms[i, j] != Ms[j, i] and sp.expand(Ms[i, j] - Ms[j, i]) != 0:
                raise SpecError(f"{where} is not symmetric (M[{i}, {j}] != M[{j}, {i}]): "
                                "the derivation is wrong, not the spec")
    q, M = mass_matrix_samples(spec, eom) if samples is None else samples
    if not np.isfinite(M).all():
        k = int(np.argwhere(~np.isfinite(M).reshape(len(q), -1).all(axis=1))[0, 0])
        raise SpecError(f"{where} is not finite at {_pose_text(spec, q[k])}: check lengths and masses")
    lam = np.linalg.eigvalsh(M)
    lo, hi = lam[:, 0], lam[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(lo > 0, hi / np.where(lo > 0, lo, 1.0), np.inf)
    k = int(np.argmax(cond))
    if cond[k] < MAX_CONDITION:
        return
    kind = "singular" if cond[k] > 1e15 else "ill-conditioned"
    _, vecs = np.linalg.eigh(M[k])
    raise SpecError(f"{where} is {kind} at {_pose_text(spec, q[k])} (condition number {cond[k]:.3g}, allowed "
                    f"below {MAX_CONDITION:g}): {_diagnosis(spec, vecs[:, 0])}")

"""As a new user would: the wheel installed into a fresh virtual environment outside the checkout,
a new spec written there, derived and run -- and its result against solve_ivp on a
``sympy.physics.mechanics`` model of the same chain built here."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from tests.helpers import ROOT

pytestmark = pytest.mark.slow

#: a three-link chain with its masses anywhere along the links, every joint free, no limits: it swings
SPEC = """\
# A swinging three-link chain, written from scratch: lengths in mm, masses in g.
[model]
name = "swing-three"
title = "Three free links swinging from a pinned foot, masses along the links"
source = "test_installed_wheel.py (illustrative)"
gravity_cm_s2 = 981.0

[[joint]]
name = "foot"
coordinate = "theta1"
offset_deg = 0.0
mode = "free"

[[joint]]
name = "knee"
coordinate = "theta2"
offset_deg = 180.0
mode = "free"

[[joint]]
name = "hip"
coordinate = "theta3"
offset_deg = 0.0
mode = "free"

[[link]]
name = "shank"
length_mm = 10.0

[[link]]
name = "thigh"
length_mm = 8.0

[[link]]
name = "trunk"
length_mm = 3.0

[[mass]]
name = "calf"
link = "shank"
mass_g = 0.05
at = 0.3

[[mass]]
name = "ankle"
link = "shank"
mass_g = 0.02
at = 0.8

[[mass]]
name = "thigh"
link = "thigh"
mass_g = 0.04
at = 0.6

[[mass]]
name = "body"
link = "trunk"
mass_g = 0.1
at = 1.0

[body]
point = "body"
min_height_mm = -1000.0     # far below: the run ends by time

[initial]
knee = "above"
aligned_links = ["trunk"]
"""

#: the start: degrees and deg/s, as --initial takes them
START_DEG = {"theta1": 60.0, "theta2": 120.0, "theta3": -30.0, "dtheta1": 50.0}
T_MAX_MS = 200.0


def _mechanics_reference(t_end_s: float) -> np.ndarray:
    """Final [q, u] of the same chain from ``sympy.physics.mechanics`` (KanesMethod) and DOP853."""
    import sympy as sp
    from scipy.integrate import solve_ivp
    from sympy.physics import mechanics as me

    q = me.dynamicsymbols("q1:4")
    u = me.dynamicsymbols("u1:4")
    lengths = [1.0, 0.8, 0.3]                                  # cm
    offsets = [0, sp.pi, 0]
    masses = [(0, 0.05, sp.Rational(3, 10)), (0, 0.02, sp.Rational(4, 5)), (1, 0.04, sp.Rational(3, 5)),
              (2, 0.1, 1)]
    g = 981.0
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frames, joints, parent, base = [], [O], N, O
    for i in range(3):
        A = parent.orientnew(f"A{i}", "Axis", (q[i] + offsets[i], N.z))
        A.set_ang_vel(parent, u[i] * N.z)
        frames.append(A)
        nxt = base.locatenew(f"P{i}", lengths[i] * A.x)
        nxt.v2pt_theory(base, N, A)
        joints.append(nxt)
        parent, base = A, nxt
    particles, forces = [], []
    for k, (link, m, at) in enumerate(masses):
        P = joints[link].locatenew(f"M{k}", at * lengths[link] * frames[link].x)
        P.v2pt_theory(joints[link], N, frames[link])
        particles.append(me.Particle(f"m{k}", P, m))
        forces.append((P, -m * g * N.y))
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
    kane.kanes_equations(particles, forces)
    mm = sp.lambdify([q + u], kane.mass_matrix_full, "numpy")
    ff = sp.lambdify([q + u], kane.forcing_full, "numpy")

    def f(t, y):
        return np.linalg.solve(mm(y), ff(y).ravel())

    y0 = [math.radians(START_DEG.get(f"theta{i}", 0.0)) for i in (1, 2, 3)]
    y0 += [math.radians(START_DEG.get(f"dtheta{i}", 0.0)) for i in (1, 2, 3)]
    sol = solve_ivp(f, (0.0, t_end_s), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success
    return sol.y[:, -1]


def _run(args, **kw):
    r = subprocess.run(args, capture_output=True, text=True, timeout=1200, **kw)
    assert r.returncode == 0, f"{args}: {r.stdout}\n{r.stderr}"
    return r


def test_a_new_spec_derived_and_run_from_an_installed_wheel_matches_solve_ivp(tmp_path):
    dist, venv, work = tmp_path / "dist", tmp_path / "venv", tmp_path / "work"
    work.mkdir()
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(dist), str(ROOT)])
    wheel = next(dist.glob("beetleleg_gen-*.whl"))
    _run([sys.executable, "-m", "venv", str(venv)])
    py = str(venv / "bin" / "python")
    _run([py, "-m", "pip", "install", "--quiet", f"{wheel}[derive]"])
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(BEETLELEG_CACHE_DIR=str(tmp_path / "cache"), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    (work / "swing.toml").write_text(SPEC, encoding="utf-8")

    where = _run([py, "-c", "import beetleleg_gen; print(beetleleg_gen.__file__)"], cwd=work, env=env).stdout
    assert where.startswith(str(venv)), where                 # the installed package, not the checkout
    derived = _run([py, "-m", "beetleleg_gen.derive", "swing.toml"], cwd=work, env=env)
    assert "derived and checked" in derived.stdout

    initial = ",".join(f"{k}={v:g}" for k, v in START_DEG.items())
    run = _run([py, "-m", "beetleleg_gen.simulate", "--spec", "swing.toml", "--initial", initial,
                "--t-max-ms", f"{T_MAX_MS:g}", "--step-ms", "0.0025", "--json"], cwd=work, env=env)
    got = json.loads(run.stdout)
    assert got["model"] == "swing-three" and got["stop_reason"] == "max_time"
    assert got["time_ms"] == pytest.approx(T_MAX_MS, abs=1e-9)
    ref = _mechanics_reference(T_MAX_MS / 1e3)
    final = got["final_state"]
    for i in range(3):
        assert abs(final[f"theta{i + 1}"] - ref[i]) < 1e-8, (i, final, ref)
        assert abs(final[f"dtheta{i + 1}"] - ref[3 + i]) < 1e-6, (i, final, ref)
    # energy: no torque, no friction -- conserved by the run to RK4's accuracy (seen: 1e-12 relative)
    assert got["energy_end_erg"] == pytest.approx(got["energy_start_erg"], rel=1e-9, abs=1e-12)

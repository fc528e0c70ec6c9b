"""Long chains: the closed-form equations equal the Lagrangian's, and the checks pass on long chains."""

from __future__ import annotations

from pathlib import Path

import pytest
import sympy as sp

from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.pipeline import ENERGY_TOLERANCE, derive_checked
from beetleleg_gen.derive.scaling import chain_spec, main
from beetleleg_gen.derive.spec import load_spec, model_paths
from tests.helpers import ROOT

SPECS = ([pytest.param(load_spec(p), id=p.stem) for p in model_paths()] + [pytest.param(chain_spec(4), id="chain-4")]
         + [pytest.param(load_spec(p), id=p.stem, marks=pytest.mark.slow)
            for p in sorted(Path(ROOT / "examples" / "specs").glob("*.toml"))])


def _lagrangian_terms(eom):
    """M, C and the velocity coefficients by differentiating K (the derivation before the closed forms)."""
    ch = eom.chain
    q, qd, n, K = ch.q, ch.qd, ch.n, ch.K
    M = sp.Matrix(n, n, lambda i, j: sp.expand(sp.diff(K, qd[i], qd[j])))
    momenta = [sp.diff(K, v) for v in qd]
    C = sp.Matrix([sp.expand(sum((sp.diff(momenta[i], q[k]) * qd[k] for k in range(n)), sp.Integer(0))
                             - sp.diff(K, q[i])) for i in range(n)])
    coeffs = []
    for i in range(n):
        row = {}
        for j in range(n):
            for k in range(j, n):
                c = sp.expand(sp.diff(C[i], qd[j], qd[k]) / (2 if j == k else 1))
                if c != 0:
                    row[(j, k)] = c
        coeffs.append(row)
    return M, C, coeffs


@pytest.mark.parametrize("spec", SPECS)
def test_closed_form_mass_matrix_and_velocity_terms_are_the_lagrangians_expression_for_expression(spec):
    """Structural equality (not just mathematical): the thesis's generated modules print the same."""
    eom = EquationsOfMotion.from_spec(spec)
    M, C, coeffs = _lagrangian_terms(eom)
    assert eom.M == M
    assert eom.C == C
    assert eom.velocity_coefficients == coeffs


@pytest.mark.slow
def test_an_eight_link_chain_derives_passes_every_check_and_renders():
    spec = chain_spec(8)
    source, report = derive_checked(spec)
    assert report.crosscheck["mass_matrix"] and report.crosscheck["forcing"]
    assert report.mass_matrix_points >= 4096 and report.energy["drift"] < ENERGY_TOLERANCE
    assert "def _deriv_free(" + ", ".join(f"u{i}" for i in range(16)) + ", P, T)" in source


@pytest.mark.slow
def test_six_link_chain_derives_and_passes_every_check():
    source, report = derive_checked(chain_spec(6))
    assert report.crosscheck["forcing"] and report.energy["drift"] < ENERGY_TOLERANCE


def test_scaling_script_prints_one_row_per_link_count(capsys):
    assert main(["3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:2] == ["n", "derive"] and out[1].split()[0] == "3" and len(out) == 2


@pytest.mark.parametrize("n", [3, 9, 10, 12, 20])
def test_trig_basis_names_are_distinct_however_long_the_chain(n):
    """At 12 joints, cos(theta1 + theta2) and cos(theta12) were both named c12: the 12-link module's
    right-hand side was wrong (found by the energy check: K + P changed by 41 %)."""
    from beetleleg_gen.derive.printer import TrigBasis

    basis = TrigBasis(sp.symbols(f"theta1:{n + 1}"))
    names = [basis.symbol(k, a, b).name for k in "sc" for a in range(n) for b in range(a, n)]
    assert len(set(names)) == len(names)
    assert basis.symbol("c", 0, 1).name == ("c12" if n < 10 else "c0102")

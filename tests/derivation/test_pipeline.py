"""The checked derivation: every derivation is cross-checked, mass-matrix checked and energy checked."""

from __future__ import annotations

import tempfile

import pytest
import sympy as sp

from beetleleg_gen.derive import pipeline
from beetleleg_gen.derive.crosscheck import compare_exactly
from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.pipeline import ENERGY_TOLERANCE, derive_checked, energy_check
from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, load_spec, model_paths
from tests.helpers import ROOT


@pytest.mark.parametrize("path", model_paths(), ids=lambda p: p.stem)
def test_thesis_specs_pass_every_check_and_render_the_checked_in_module(path):
    spec = load_spec(path)
    source, report = derive_checked(spec)
    assert source == (ROOT / "generated" / f"{spec.module_name}.py").read_text(encoding="utf-8")
    assert report.crosscheck["mass_matrix"] and report.crosscheck["forcing"] and report.crosscheck["points"] >= 3
    assert report.mass_matrix_points > 1000
    assert 0 <= report.energy["drift"] < ENERGY_TOLERANCE and report.energy["kinetic_max_erg"] > 0
    assert set(report.seconds) == {"derive", "check", "render", "energy"}


def test_exact_crosscheck_catches_a_wrong_mass_matrix_entry_and_a_wrong_velocity_term(eoms):
    good = eoms["three-link"]
    ch = good.chain
    assert compare_exactly(good)["mass_matrix"] and compare_exactly(good)["forcing"]
    bad = EquationsOfMotion(ch)
    bad.M = good.M.copy()
    bad.M[1, 2] += ch.mass_symbols[2] * ch.lengths[1] * ch.lengths[2] * sp.cos(ch.q[2]) / 1000
    r = compare_exactly(bad)
    assert r["mass_matrix"] is False and r["difference"].startswith("M[1, 2]")
    bad = EquationsOfMotion(ch)
    bad.C = good.C.copy()
    bad.C[2] += ch.mass_symbols[0] * ch.lengths[0] ** 2 * sp.sin(ch.q[1]) * ch.qd[1] ** 2 / 1000
    r = compare_exactly(bad)
    assert r["mass_matrix"] is True and r["forcing"] is False and r["difference"].startswith("forcing[2]")


def test_a_wrong_velocity_term_is_a_one_line_spec_error_of_derive_checked(monkeypatch):
    spec = load_spec(MODELS_DIR / "two_link.toml")
    original = EquationsOfMotion.__init__

    def corrupted(self, chain):
        original(self, chain)
        self.C = self.C.copy()
        self.C[0] += chain.mass_symbols[1] * chain.lengths[0] * chain.lengths[1] * sp.sin(chain.q[1]) * chain.qd[1] ** 2

    monkeypatch.setattr(EquationsOfMotion, "__init__", corrupted)
    with pytest.raises(SpecError) as err:
        derive_checked(spec)
    msg = str(err.value)
    assert "\n" not in msg and "sympy.physics.mechanics" in msg and "forcing[0]" in msg


def test_energy_check_catches_a_right_hand_side_that_does_not_conserve_energy():
    spec = load_spec(MODELS_DIR / "two_link.toml")
    source, _ = derive_checked(spec)
    assert energy_check(spec, source)["drift"] < ENERGY_TOLERANCE
    # gravity 0.1 % stronger in the right-hand side than in the energy: energy is no longer conserved
    marker = "    g = P[4]\n"
    head, tail = source.split("def _deriv_free", 1)
    assert marker in tail
    bad = head + "def _deriv_free" + tail.replace(marker, "    g = 1.001*P[4]\n", 1)
    with pytest.raises(SpecError, match="not conservative") as err:
        energy_check(spec, bad)
    assert "\n" not in str(err.value)


def test_derive_checked_leaves_nothing_behind(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    generated = {p.name: p.read_bytes() for p in (ROOT / "generated").glob("*.py")}
    derive_checked(load_spec(MODELS_DIR / "two_link.toml"))
    assert list(tmp_path.iterdir()) == []
    assert {p.name: p.read_bytes() for p in (ROOT / "generated").glob("*.py")} == generated


def test_render_all_checked_gives_the_files_derive_writes():
    from beetleleg_gen.derive.codegen import render_all

    specs = [load_spec(p) for p in model_paths()]
    files, reports = pipeline.render_all_checked(specs)
    assert files == render_all(specs)
    assert [r.model for r in reports] == [s.name for s in specs]


@pytest.mark.parametrize("offset", ["37.5", "0.3", "-90.0"])
def test_a_knee_offset_that_is_not_a_multiple_of_180_degrees_derives_and_passes_every_check(offset):
    """0.3 deg gives cos(pi/600), which has no closed form: the code printer writes it as a number; at 37.5 deg
    the free motion passes close to a fold of the light links and the energy drift converges as h^4 instead of
    being within tolerance at the first step size."""
    from beetleleg_gen.derive.spec import parse_spec

    text = (MODELS_DIR / "three_link.toml").read_text(encoding="utf-8")
    text = text.replace("offset_deg = 180.0", f"offset_deg = {offset}").replace(
        "limits_deg = [0.0, 180.0]", "limits_deg = [-179.0, 179.0]")
    source, report = derive_checked(parse_spec(text, "offset.toml"))
    assert report.crosscheck["mass_matrix"] and report.crosscheck["forcing"]
    drifts = report.energy["drifts"]
    assert drifts[-1] <= ENERGY_TOLERANCE or all(a >= 8 * b for a, b in zip(drifts[-3:-1], drifts[-2:]))
    compile(source, "offset.py", "exec")

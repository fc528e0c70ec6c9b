"""Degenerate mechanics are spec errors found at derive time; a passive model is legal and says so."""

from __future__ import annotations

import re

import numpy as np
import pytest

from beetleleg_gen.derive.checks import MAX_CONDITION, check_mass_matrix, mass_matrix_samples
from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, load_spec, model_paths, parse_spec

TWO = (MODELS_DIR / "two_link.toml").read_text()
THREE = (MODELS_DIR / "three_link.toml").read_text()


def without_mass(text: str, name: str) -> str:
    """The spec text with its ``[[mass]]`` entry ``name`` removed."""
    out, n = re.subn(r'\[\[mass\]\]\nname = "%s"\n.*?\n\n' % re.escape(name), "", text, flags=re.S)
    assert n == 1, name
    return out


def _refusal(tmp_path, text: str, name: str = "bad.toml") -> str:
    path = tmp_path / name
    path.write_text(text)
    spec = load_spec(path)
    with pytest.raises(SpecError) as err:
        check_mass_matrix(spec, EquationsOfMotion.from_spec(spec))
    msg = str(err.value)
    assert msg.startswith(str(path)) and "\n" not in msg
    return msg


@pytest.mark.parametrize("path", model_paths(), ids=lambda p: p.stem)
def test_shipped_specs_have_a_well_conditioned_mass_matrix_everywhere_they_may_run(path, eoms):
    spec = load_spec(path)
    eom = eoms[spec.name]
    check_mass_matrix(spec, eom)
    q, M = mass_matrix_samples(spec, eom)
    lam = np.linalg.eigvalsh(M)
    assert len(q) > 1000 and (lam[:, 0] > 0).all() and (lam[:, -1] / lam[:, 0]).max() < 1e6 < MAX_CONDITION
    for i, j in enumerate(spec.joints):
        if j.limits_deg is not None:
            lo, hi = np.radians(j.limits_deg)
            assert q[:, i].min() == pytest.approx(lo) and q[:, i].max() == pytest.approx(hi)


def test_samples_include_the_initial_poses_the_spec_implies(eoms):
    spec = load_spec(MODELS_DIR / "three_link.toml")
    q, _ = mass_matrix_samples(spec, eoms["three-link"])
    # A.2: an initial pose lays link 3 along the line from the foot to the body, above the ground
    lengths = [lk.length_mm for lk in spec.links]
    phi = np.cumsum(q + np.radians([j.offset_deg for j in spec.joints]), axis=1)
    x = (lengths * np.cos(phi)).sum(axis=1)
    y = (lengths * np.sin(phi)).sum(axis=1)
    off_line = np.angle(np.exp(1j * (phi[:, 2] - np.arctan2(y, x))))
    poses = (np.abs(off_line) < 1e-9) & (y > 0)
    assert poses.sum() >= 20


def test_massless_tibia_and_femur_are_refused_naming_them(tmp_path):
    msg = _refusal(tmp_path, without_mass(without_mass(THREE, "tibia"), "femur"))
    assert "mass matrix M(q) is singular" in msg
    assert "links 'tibia' (no mass) and 'femur' (no mass) carry no mass" in msg
    assert "allowed below 1e+12" in msg


def test_nearly_massless_tibia_and_femur_are_refused_naming_them_and_their_masses(tmp_path):
    msg = _refusal(tmp_path, THREE.replace("mass_g = 0.01", "mass_g = 1e-30"))
    assert "links 'tibia' (mass 'tibia' 1e-30 g) and 'femur' (mass 'femur' 1e-30 g) carry almost no mass" in msg


def test_a_nearly_massless_body_leaves_the_last_joint_moving_no_mass(tmp_path):
    msg = _refusal(tmp_path, THREE.replace("mass_g = 1.1", "mass_g = 1e-30"))
    assert "link 'body' (mass 'body' 1e-30 g) carries almost no mass" in msg
    assert "joint 'coxa' (theta3) moves no mass" in msg


def test_a_massless_tibia_is_refused_only_where_the_knee_may_straighten(tmp_path):
    light = without_mass(TWO, "tibia")
    spec = parse_spec(light)
    check_mass_matrix(spec, EquationsOfMotion.from_spec(spec))  # knee limited to [40, 140] deg: fine
    msg = _refusal(tmp_path, light.replace("limits_deg = [40.0, 140.0]", "limits_deg = [0.0, 180.0]"))
    assert "theta2 = 0 deg" in msg and "link 'tibia' (no mass) carries no mass" in msg


def test_the_spec_exposes_its_driven_joints():
    specs = {load_spec(p).name: load_spec(p) for p in model_paths()}
    assert {name: s.driven_joints for name, s in specs.items()} == {
        "two-link": (1,), "three-link": (1,), "three-link-printed": (1,)}


def test_a_spec_with_no_driven_joint_is_a_legal_passive_model():
    spec = parse_spec(TWO.replace('mode = "driven"', 'mode = "free"'), "pendulum.toml")
    assert spec.driven_joints == ()
    check_mass_matrix(spec, EquationsOfMotion.from_spec(spec))

"""Geometry specs: the shipped ones load; malformed ones fail with one line naming the problem."""

from __future__ import annotations

import pytest

from beetleleg_gen.derive.spec import SpecError, load_spec, model_paths, parse_spec, MODELS_DIR
from tests.helpers import run_cli

TWO = (MODELS_DIR / "two_link.toml").read_text()


def test_shipped_specs_carry_the_thesis_parameters():
    specs = {load_spec(p).name: load_spec(p) for p in model_paths()}
    two, three = specs["two-link"], specs["three-link"]
    assert [lk.length_mm for lk in two.links] == [10.4, 11.9]
    assert [(m.mass_g, m.at_kinetic) for m in two.masses] == [(0.01, 1.0), (1.1, 1.0)]
    assert two.joints[1].limits_deg == (40.0, 140.0) and two.joints[1].mode == "driven"
    assert [lk.length_mm for lk in three.links] == [10.4, 11.9, 2.2]
    assert [(m.mass_g, m.at_kinetic) for m in three.masses] == [(0.01, 0.5), (0.01, 0.5), (1.1, 1.0)]
    assert three.joints[2].mode == "friction" and three.joints[2].friction_default == 10.0


def test_spec_can_place_a_mass_differently_in_kinetic_and_potential_energy():
    text = TWO.replace('at = 1.0                   # ch. 4.1', 'at_kinetic = 1.0\nat_potential = 0.5 #')
    spec = parse_spec(text)
    assert (spec.masses[0].at_kinetic, spec.masses[0].at_potential) == (1.0, 0.5)


@pytest.mark.parametrize("old,new,needle", [
    ("length_mm = 10.4", "length_mm = -10.4", "length_mm = -10.4 must be > 0"),
    ("length_mm = 10.4", "length_mm = 0", "length_mm = 0 must be > 0"),
    ("mass_g = 1.1", "mass_g = 0.0", "mass_g = 0.0 must be > 0"),
    ("mass_g = 1.1", 'mass_g = "heavy"', "is not a number"),
    ("mass_g = 1.1", "mass_g = nan", "must be finite"),
    ('mode = "driven"', 'mode = "motor"', "allowed: free, driven, friction"),
    ("limits_deg = [40.0, 140.0]", "limits_deg = [140.0, 40.0]", "low < high"),
    ('link = "femur"', 'link = "coxa"', "is not a link of this spec"),
    ("length_mm = 11.9", "length_mm = 11.9\ncolour = 3", "unknown field 'colour'"),
    ("[body]", "[bodyy]", "unknown table 'bodyy'"),
    ("at = 1.0                   # ch. 4.1", "at = 1.5 #", "must be within [0.0, 1.0]"),
    ("gravity_cm_s2 = 981.0", "gravity_cm_s2 = 981.0 =", "not valid TOML"),
])
def test_malformed_spec_is_one_clear_line(old, new, needle):
    assert old in TWO
    with pytest.raises(SpecError) as err:
        parse_spec(TWO.replace(old, new, 1), "bad.toml")
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and msg.startswith("bad.toml")


def test_joint_and_link_counts_must_match():
    text = TWO.replace('[[link]]\nname = "femur"\nlength_mm = 11.9\n', "")
    with pytest.raises(SpecError, match="2 joints but 1 links"):
        parse_spec(text)


def test_derive_cli_rejects_a_malformed_spec_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TWO.replace("length_mm = 10.4", "length_mm = -1"))
    r = run_cli("-m", "beetleleg_gen.derive", "--check", str(bad))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "length_mm = -1" in r.stderr


@pytest.mark.parametrize("old,new", [('link = "tibia"', "link = []"), ('point = "body"', "point = [1]"),
                                     ('knee = "above"', "knee = []"), ("aligned_links = []", "aligned_links = [[]]")],
                         ids=["mass link", "body point", "initial knee", "aligned links"])
def test_a_list_where_a_name_belongs_is_refused_in_one_line(old, new):
    """Found by the spec property test's deeper campaign: a list here was a TypeError traceback."""
    from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, parse_spec

    text = (MODELS_DIR / "two_link.toml").read_text(encoding="utf-8")
    assert old in text
    with pytest.raises(SpecError) as exc:
        parse_spec(text.replace(old, new, 1), "leg.toml")
    assert "\n" not in str(exc.value) and "leg.toml" in str(exc.value)

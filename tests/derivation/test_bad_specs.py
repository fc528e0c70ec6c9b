"""Issue 12's list of bad specs: each is refused in one line naming the field and what is allowed.

Spec-level problems are refused when the spec is read (:func:`parse_spec`, :func:`load_spec`);
mechanical ones (a massless link that leaves M singular) when it is derived (:func:`derive_checked`).
"""

from __future__ import annotations

import re

import pytest

from beetleleg_gen.derive.pipeline import derive_checked
from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, load_spec, parse_spec
from tests.helpers import ROOT, run_cli

THREE = (MODELS_DIR / "three_link.toml").read_text(encoding="utf-8")
FOUR = (ROOT / "examples" / "specs" / "four_link.toml").read_text(encoding="utf-8")


def _refused(text: str, name: str = "bad.toml") -> str:
    with pytest.raises(SpecError) as err:
        parse_spec(text, name)
    msg = str(err.value)
    assert msg.startswith(name) and "\n" not in msg
    return msg


def without_mass(text: str, name: str) -> str:
    out, n = re.subn(r'\[\[mass\]\]\nname = "%s"\n.*?\n\n' % re.escape(name), "", text, flags=re.S)
    assert n == 1, name
    return out


@pytest.mark.parametrize("old,new,needles", [
    # missing or mistyped keys: the near miss is suggested (difflib)
    ("length_mm = 11.9\n", "", ["link 2", "missing field 'length_mm'", "required: length_mm, name"]),
    ("length_mm = 10.4", "lenght_mm = 10.4", ["link 1", "unknown field 'lenght_mm'", "did you mean 'length_mm'?",
                                              "allowed: length_mm, name"]),
    ("mass_g = 1.1", "mas_g = 1.1", ["mass 3", "did you mean 'mass_g'?"]),
    ('offset_deg = 180.0', 'ofset_deg = 180.0', ["joint 2", "did you mean 'offset_deg'?"]),
    ("[initial]", "[inital]", ["unknown table 'inital'", "did you mean 'initial'?", "allowed: body, initial"]),
    ("min_height_mm = 0.0", "min_hieght_mm = 0.0", ["[body]", "did you mean 'min_height_mm'?"]),
    # wrong types
    ("length_mm = 10.4", 'length_mm = "10.4"', ["link 1", "length_mm = '10.4' is not a number"]),
    ("mass_g = 1.1", "mass_g = true", ["mass 3", "mass_g = True is not a number"]),
    ('mode = "driven"', "mode = 2", ["joint 2", "mode = 2; allowed: free, driven, friction"]),
    ("limits_deg = [0.0, 180.0]", 'limits_deg = "0..180"', ["joint 1", "must be [low, high]"]),
    ("min_height_mm = 0.0", 'min_height_mm = "ground"', ["[body]", "min_height_mm = 'ground' is not a number"]),
    ("[model]", "[[model]]", ["[model]", "expected a table, got list"]),
    # non-positive lengths and masses
    ("length_mm = 2.2", "length_mm = 0.0", ["link 3", "length_mm = 0.0 must be > 0"]),
    ("mass_g = 1.1", "mass_g = -1.1", ["mass 3", "mass_g = -1.1 must be > 0"]),
    # duplicate names
    ('name = "femur"\nlength_mm', 'name = "tibia"\nlength_mm', ["link name 'tibia' is used twice"]),
    ('name = "femur"\nlink', 'name = "tibia"\nlink', ["mass name 'tibia' is used twice"]),
    # limits low > high
    ("limits_deg = [0.0, 180.0]", "limits_deg = [180.0, 0.0]", ["joint 1", "limits_deg = [180.0, 0.0] must have "
                                                                 "low < high"]),
    # not a chain
    ('[[link]]\nname = "body"\nlength_mm = 2.2\n', "", ["3 joints but 2 links", "one joint per link"]),
    ('link = "body"\nmass_g = 1.1', 'link = "thorax"\nmass_g = 1.1',
     ["mass 3", "link = 'thorax' is not a link of this spec; links: tibia, femur, body"]),
    ('point = "body"', 'point = "head"', ["[body]", "point = 'head' is not a mass of this spec; masses: tibia, "
                                                    "femur, body"]),
    ('point = "body"', 'point = "femur"', ["[body]", "must sit at the end (at = 1) of the last link"]),
], ids=["missing key", "lenght_mm", "mas_g", "ofset_deg", "inital table", "min_hieght_mm", "length as text",
        "mass as bool", "mode as number", "limits as text", "height as text", "model as array", "zero length",
        "negative mass", "duplicate link", "duplicate mass", "limits low > high", "link count", "mass on no link",
        "body point names nothing", "body point mid-chain"])
def test_a_bad_spec_is_refused_in_one_line_naming_the_field_and_what_is_allowed(old, new, needles):
    assert old in THREE
    msg = _refused(THREE.replace(old, new, 1))
    for needle in needles:
        assert needle in msg, (needle, msg)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"], ids=["empty", "blank lines", "comment only"])
def test_an_empty_spec_is_refused_listing_the_tables_it_needs(text):
    msg = _refused(text)
    assert "the spec is empty" in msg and "[model], [[joint]], [[link]], [[mass]], [body] and [initial]" in msg


def test_an_empty_or_non_utf8_file_is_refused_naming_the_file(tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_bytes(b"")
    with pytest.raises(SpecError, match="empty.toml: the spec is empty"):
        load_spec(empty)
    latin = tmp_path / "latin.toml"
    latin.write_bytes(THREE.replace("Three-link", "Dreigliedriges B\xe4in").encode("latin-1"))
    with pytest.raises(SpecError, match=r"latin.toml: cannot read spec: not UTF-8 text \(byte 0xe4"):
        load_spec(latin)


def test_a_massless_trochanter_is_refused_at_derivation_naming_it():
    """Issue 12: a four-link leg with a massless trochanter ran --frictionless to final angles near 1e77 deg
    and exit status 0. Its M(q) is singular where the trochanter lies along the coxa link -- as the
    initial pose lays it -- and that is now a spec error when the model is derived."""
    spec = parse_spec(without_mass(FOUR, "trochanter"), "four.toml")
    with pytest.raises(SpecError) as err:
        derive_checked(spec)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("four.toml: mass matrix M(q) is singular")
    assert "link 'trochanter'" in msg and "give each link a [[mass]]" in msg


def test_the_derive_cli_refuses_a_massless_trochanter_in_one_line_with_exit_2(tmp_path):
    bad = tmp_path / "four.toml"
    bad.write_text(without_mass(FOUR, "trochanter"), encoding="utf-8")
    r = run_cli("-m", "beetleleg_gen.derive", "--check", str(bad))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "link 'trochanter'" in r.stderr

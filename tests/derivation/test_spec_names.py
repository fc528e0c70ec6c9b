"""Spec names follow stated patterns, free text is one printable line, and unreadable files are named.

Every name in a spec reaches generated code (module and file names, identifiers, keys), so a
name outside its pattern is a one-line SpecError naming the value and what is allowed.
"""

from __future__ import annotations

import ast
import json

import pytest

from beetleleg_gen.derive.codegen import GENERATED_DIR
from beetleleg_gen.derive.spec import (MODEL_NAME_PATTERN, MODELS_DIR, NAME_PATTERN, SpecError,
                                       check_unique_modules, identifier_problem, load_spec, model_name_problem,
                                       model_paths, parse_spec)

TWO = (MODELS_DIR / "two_link.toml").read_text()


def _refused(text: str) -> str:
    with pytest.raises(SpecError) as err:
        parse_spec(text, "bad.toml")
    msg = str(err.value)
    assert msg.startswith("bad.toml") and "\n" not in msg
    return msg


@pytest.mark.parametrize("name", ["../evil", "two_link", "__init__", "Two-Link", "two--link", "-two", "two-",
                                  "4-link", "two link", "", "x" * 65, "class", "def"])
def test_model_name_outside_its_pattern_is_refused_naming_it_and_the_pattern(name):
    msg = _refused(TWO.replace('name = "two-link"', f"name = {json.dumps(name)}", 1))
    if name:
        assert f"model name {name!r} is not allowed" in msg
        assert "e.g. 'four-link'" in msg
    if name not in ("class", "def", ""):
        assert "use lower-case words joined by '-'" in msg and MODEL_NAME_PATTERN in msg


@pytest.mark.parametrize("name", ["two-link", "three-link-printed", "leg-2", "a"])
def test_model_names_of_lower_case_words_joined_by_dashes_are_allowed(name):
    assert model_name_problem(name) is None
    spec = parse_spec(TWO.replace('name = "two-link"', f'name = "{name}"', 1))
    assert spec.module_name == name.replace("-", "_") and spec.module_name.isidentifier()


def test_variant_of_names_a_model_by_the_same_pattern():
    text = TWO.replace('gravity_cm_s2 = 981.0', 'gravity_cm_s2 = 981.0\nvariant_of = "../two"', 1)
    assert "variant_of (a model name) '../two' is not allowed" in _refused(text)


@pytest.mark.parametrize("old,new,label,value,reason", [
    ('coordinate = "theta2"', 'coordinate = "the ta"', "coordinate", "the ta", "not a Python identifier"),
    ('coordinate = "theta2"', 'coordinate = "th\\"2"', "coordinate", 'th"2', "not a Python identifier"),
    ('coordinate = "theta2"', f'coordinate = "{"t" * 65}"', "coordinate", "t" * 65, "longer than 64"),
    ('coordinate = "theta2"', 'coordinate = "lambda"', "coordinate", "lambda", "Python keyword"),
    ('coordinate = "theta2"', 'coordinate = "__init__"', "coordinate", "__init__", "dunder"),
    ('coordinate = "theta2"', 'coordinate = "p"', "coordinate", "p", "local variable of the generated kernels"),
    ('coordinate = "theta2"', 'coordinate = "l1"', "coordinate", "l1", "local variable of the generated kernels"),
    ('coordinate = "theta2"', 'coordinate = "x0"', "coordinate", "x0", "local variable of the generated kernels"),
    ('coordinate = "theta2"', 'coordinate = "s12"', "coordinate", "s12", "local variable of the generated kernels"),
    ('coordinate = "theta2"', 'coordinate = "math"', "coordinate", "math", "the generated module defines"),
    ('coordinate = "theta2"', 'coordinate = "abs"', "coordinate", "abs", "Python builtin"),
    ('coordinate = "theta2"', 'coordinate = "y"', "coordinate", "y", "local variable of the generated kernels"),
    ('coordinate = "theta2"', 'coordinate = "ir"', "coordinate", "ir", "its rate 'dir' is a Python builtin"),
    ('name = "knee"', 'name = "mass_matrix"', "joint name", "mass_matrix", "the generated module defines"),
    ('name = "knee"', 'name = "run_free"', "joint name", "run_free", "the generated module defines"),
    ('name = "knee"', 'name = "kn-ee"', "joint name", "kn-ee", "not a Python identifier"),
    ('name = "femur"', 'name = "fe mur"', "link name", "fe mur", "not a Python identifier"),
    ('name = "tibia"\nlink = "tibia"', 'name = "ti\'bia"\nlink = "tibia"', "mass name", "ti'bia",
     "not a Python identifier"),
    ('name = "body"\nlink', 'name = "MODEL"\nlink', "mass name", "MODEL", "the generated module defines"),
])
def test_a_name_outside_the_identifier_pattern_is_refused_naming_it(old, new, label, value, reason):
    assert old in TWO
    msg = _refused(TWO.replace(old, new, 1))
    assert f"{label} {value!r} is not allowed" in msg and reason in msg and NAME_PATTERN in msg


def test_a_coordinate_may_not_be_another_coordinates_rate():
    text = TWO.replace('coordinate = "theta1"', 'coordinate = "a"', 1).replace('coordinate = "theta2"',
                                                                              'coordinate = "da"', 1)
    assert "its rate 'da' is another joint's coordinate" in _refused(text)


@pytest.mark.parametrize("old,new,needle", [
    ('name = "knee"', 'name = "foot"', "joint name 'foot' is used twice"),
    ('coordinate = "theta2"', 'coordinate = "theta1"', "coordinate 'theta1' is used twice"),
    ('name = "femur"', 'name = "tibia"', "link name 'tibia' is used twice"),
])
def test_duplicate_names_are_refused_naming_the_name(old, new, needle):
    assert needle in _refused(TWO.replace(old, new, 1))


@pytest.mark.parametrize("key", ["title", "source"])
@pytest.mark.parametrize("bad", ["line one\nline two", "tab\there", "bell\x07", "nul\x00"])
def test_free_text_with_a_control_character_is_refused(key, bad):
    line = next(ln for ln in TWO.splitlines() if ln.startswith(f"{key} = "))
    msg = _refused(TWO.replace(line, f"{key} = {json.dumps(bad)}", 1))
    assert f"{key} = {bad!r} is not allowed" in msg and "printable text on one line" in msg


TRICKY_TITLE = 'Leg """ at C:\\Users\\new, \'single\' and "double" quotes \\x00 {{ }} ü'


def _tricky_spec():
    line = next(ln for ln in TWO.splitlines() if ln.startswith("title = "))
    text = TWO.replace(line, f"title = {json.dumps(TRICKY_TITLE)}", 1)
    src = next(ln for ln in TWO.splitlines() if ln.startswith("source = "))
    return parse_spec(text.replace(src, f"source = {json.dumps(TRICKY_TITLE)}", 1), "tricky.toml")


def test_free_text_with_quotes_and_backslashes_is_accepted():
    spec = _tricky_spec()
    assert spec.title == spec.source == TRICKY_TITLE


def test_a_title_with_quotes_and_backslashes_survives_into_a_module_that_compiles():
    from beetleleg_gen.derive.codegen import render_model

    src = render_model(_tricky_spec())
    compile(src, "tricky.py", "exec")
    titles = [ast.literal_eval(node.value) for node in ast.parse(src).body
              if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == ["TITLE"]]
    assert titles == [TRICKY_TITLE]


def _generated_names():
    """Module-level names of the checked-in kernel modules, and the names beside each coordinate."""
    for path in sorted(GENERATED_DIR.glob("*.py")):
        if path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        spec = load_spec(MODELS_DIR / f"{path.stem}.toml")
        own = {j.coordinate for j in spec.joints} | {"d" + j.coordinate for j in spec.joints}
        top = set()
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                top.add(node.name)
            elif isinstance(node, ast.Assign):
                top |= {t.id for t in node.targets if isinstance(t, ast.Name)}
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                top |= {(a.asname or a.name).split(".")[0] for a in node.names}
        beside = set()
        for fn in (n for n in tree.body if isinstance(n, ast.FunctionDef)):
            names = {a.arg for a in fn.args.args} | {n.id for n in ast.walk(fn) if isinstance(n, ast.Name)}
            if names & own:
                beside |= names - own
        yield path.name, top, beside


def test_the_reserved_names_cover_every_name_a_generated_module_defines():
    for file, top, beside in _generated_names():
        assert not [n for n in sorted(top) if identifier_problem(n) is None], file
        assert not [n for n in sorted(beside) if identifier_problem(n, coordinate=True) is None], file


def test_two_specs_whose_module_names_collide_are_refused_naming_both_files(tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text(TWO)
    b.write_text(TWO.replace("length_mm = 10.4", "length_mm = 10.5"))
    with pytest.raises(SpecError) as err:
        check_unique_modules([load_spec(a), load_spec(b)])
    msg = str(err.value)
    assert str(a) in msg and str(b) in msg and "'two_link'" in msg and "\n" not in msg


def test_the_shipped_specs_have_distinct_module_names():
    check_unique_modules([load_spec(p) for p in model_paths()])


def test_a_spec_that_is_not_utf8_is_refused_naming_the_file(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(TWO.replace("Two-link hind leg", "Zwei-Glieder-Bein f\u00fcr K\u00e4fer").encode("latin-1"))
    with pytest.raises(SpecError) as err:
        load_spec(path)
    msg = str(err.value)
    assert msg.startswith(str(path)) and "not UTF-8" in msg and "\n" not in msg


@pytest.mark.parametrize("make,needle", [
    (lambda p: p / "missing.toml", "No such file"),
    (lambda p: p, "it is a folder"),
])
def test_a_missing_spec_or_a_folder_is_refused_naming_it(tmp_path, make, needle):
    path = make(tmp_path)
    with pytest.raises(SpecError) as err:
        load_spec(path)
    msg = str(err.value)
    assert msg.startswith(str(path)) and needle in msg and "\n" not in msg


def test_a_leg_needs_two_links():
    text = TWO.replace('[[link]]\nname = "femur"\nlength_mm = 11.9\n', "")
    text = text[:text.index('[[joint]]\nname = "knee"')] + text[text.index("[[link]]"):]
    text = text.replace('link = "femur"', 'link = "tibia"')
    assert "a leg needs at least 2" in _refused(text)

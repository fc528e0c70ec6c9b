"""``python -m beetleleg_gen.derive`` refuses a bad spec with one line and exit 2, and writes nothing."""

from __future__ import annotations

import json

import pytest

import beetleleg_gen.derive.__main__ as derive_cli
from beetleleg_gen.derive.codegen import GENERATED_DIR
from beetleleg_gen.derive.spec import MODELS_DIR
from tests.derivation.test_mass_matrix_check import without_mass
from tests.helpers import ROOT, run_cli

#: each test starts a derive process (sympy, about a second): make test only; the same refusals are
#: pinned in-process by test_spec_names.py
pytestmark = pytest.mark.slow

TWO = (MODELS_DIR / "two_link.toml").read_text()
THREE = (MODELS_DIR / "three_link.toml").read_text()


def _named(name: str, text: str = TWO) -> str:
    return text.replace('name = "two-link"', f"name = {json.dumps(name)}", 1)


#: file name -> (spec text, what the error line must say)
BAD = {
    "evil.toml": (_named("../evil"), "model name '../evil' is not allowed: use lower-case words joined by '-'"),
    "two_link.toml": (_named("two_link"), "model name 'two_link' is not allowed"),
    "init.toml": (_named("__init__"), "model name '__init__' is not allowed"),
    "quote.toml": (TWO.replace('coordinate = "theta2"', 'coordinate = "th\\"2"'),
                   "coordinate 'th\"2' is not allowed: it is not a Python identifier"),
    "space.toml": (TWO.replace('coordinate = "theta2"', 'coordinate = "theta 2"'),
                   "coordinate 'theta 2' is not allowed"),
    "newline.toml": (TWO.replace('title = "Two-link', 'title = "Two\\nlink'),
                     "title = \"Two\\nlink hind leg: tibia + femur, body mass at the femur's end\" is not allowed"),
    "massless.toml": (without_mass(without_mass(THREE, "tibia"), "femur"),
                      "links 'tibia' (no mass) and 'femur' (no mass) carry no mass"),
}


def _snapshot(folder):
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(folder.iterdir()) if p.is_file()}


def _assert_one_line_refusal(r, *needles):
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr and not r.stdout, r.stderr
    assert lines[0].startswith("derive: error: ")
    for needle in needles:
        assert needle in lines[0]


@pytest.mark.parametrize("file", sorted(BAD))
def test_check_mode_refuses_a_bad_spec_in_one_line_with_exit_2(tmp_path, file):
    text, needle = BAD[file]
    path = tmp_path / file
    path.write_text(text)
    before, root_before = _snapshot(GENERATED_DIR), _snapshot(ROOT)
    r = run_cli("-m", "beetleleg_gen.derive", "--check", str(path))
    _assert_one_line_refusal(r, str(path), needle)
    assert _snapshot(GENERATED_DIR) == before and _snapshot(ROOT) == root_before


@pytest.mark.parametrize("file", ["evil.toml", "massless.toml"])
def test_write_mode_refuses_a_bad_spec_file_in_one_line_with_exit_2(tmp_path, file):
    text, needle = BAD[file]
    path = tmp_path / file
    path.write_text(text)
    before, root_before = _snapshot(GENERATED_DIR), _snapshot(ROOT)
    r = run_cli("-m", "beetleleg_gen.derive", str(path))
    _assert_one_line_refusal(r, "derive: error: ")
    assert _snapshot(GENERATED_DIR) == before and _snapshot(ROOT) == root_before


@pytest.mark.parametrize("make,needle", [
    (lambda d: (d / "latin1.toml", TWO.replace("Two-link", "Zwei-Glieder f\u00fcr K\u00e4fer").encode("latin-1")),
     "not UTF-8"),
    (lambda d: (d / "missing.toml", None), "No such file"),
    (lambda d: (d, None), "it is a folder"),
])
def test_an_unreadable_spec_is_refused_in_one_line_naming_it(tmp_path, make, needle):
    path, data = make(tmp_path)
    if data is not None:
        path.write_bytes(data)
    r = run_cli("-m", "beetleleg_gen.derive", "--check", str(path))
    _assert_one_line_refusal(r, str(path), needle)


def test_two_specs_with_one_module_name_are_refused_naming_both_files(tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text(TWO)
    b.write_text(TWO.replace("length_mm = 10.4", "length_mm = 10.5"))
    r = run_cli("-m", "beetleleg_gen.derive", "--check", str(a), str(b))
    _assert_one_line_refusal(r, str(a), str(b), "'two_link'")


@pytest.mark.parametrize("files", [["evil.toml"], ["init.toml"], ["massless.toml"], ["two_link.toml"]])
def test_regenerating_with_a_bad_spec_among_the_models_writes_nothing(tmp_path, monkeypatch, capsys, files):
    models, out = tmp_path / "models", tmp_path / "gen" / "generated"
    models.mkdir()
    out.mkdir(parents=True)
    (out / "keep.txt").write_text("untouched")
    (models / "good.toml").write_text(TWO)
    for file in files:
        (models / file).write_text(BAD[file][0])
    monkeypatch.setattr(derive_cli, "model_paths", lambda: sorted(models.glob("*.toml")))
    monkeypatch.setattr(derive_cli, "GENERATED_DIR", out)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert derive_cli.main([]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and BAD[files[0]][1] in err[0]
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert (out / "keep.txt").read_text() == "untouched"

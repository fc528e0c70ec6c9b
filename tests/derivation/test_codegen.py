"""Code generation: checked-in kernels are fresh, deterministic, self-describing and lean."""

from __future__ import annotations

import ast
import re
import shutil

import pytest

from beetleleg_gen.derive.codegen import GENERATED_DIR, render_all
from tests.helpers import run_cli


@pytest.fixture(scope="module")
def rendered():
    return render_all()


def test_checked_in_generated_files_are_not_stale(rendered):
    on_disk = {p.name: p.read_text(encoding="utf-8") for p in GENERATED_DIR.glob("*.py")}
    assert set(on_disk) == set(rendered), "run `make derive`"
    for name, text in rendered.items():
        assert on_disk[name] == text, f"generated/{name} is stale: run `make derive`"


@pytest.mark.slow
def test_generation_is_identical_under_another_hash_seed():
    for seed in ("0", "12345"):
        r = run_cli("-m", "beetleleg_gen.derive", "--check", env={"PYTHONHASHSEED": seed})
        assert r.returncode == 0, r.stderr


def test_each_file_says_it_is_generated_from_which_spec_and_template(rendered):
    for name, text in rendered.items():
        head = "\n".join(text.splitlines()[:8])
        assert "GENERATED FILE -- DO NOT EDIT" in head
        assert re.search(r"Templates?:", head)
        if name != "__init__.py":
            assert re.search(r"Spec:\s+derive/models/\w+\.toml", head)
            assert re.search(r"sha256 [0-9a-f]{64}", head)


def test_every_kernel_carries_an_op_count_and_parses(rendered):
    for name, text in rendered.items():
        tree = ast.parse(text)
        if name == "__init__.py":
            continue
        for fn in (n for n in tree.body if isinstance(n, ast.FunctionDef)):
            if fn.name in ("mass_matrix", "_deriv_free", "_deriv_locked", "energy"):
                seg = ast.get_source_segment(text, fn)
                assert "# ops:" in seg and " mul" in seg


def _function_source(text, name):
    tree = ast.parse(text)
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name)
    return ast.get_source_segment(text, fn)


@pytest.mark.parametrize("module,n,rhs", [("two_link.py", 2, "_deriv_free"), ("three_link.py", 3, "_deriv_free"),
                                           ("three_link.py", 3, "_deriv_locked")])
def test_rhs_computes_each_joint_sine_and_cosine_once(rendered, module, n, rhs):
    src = _function_source(rendered[module], rhs)
    assert src.count("math.sin(") <= n and src.count("math.cos(") <= n
    assert "math.sin(y[0] + " not in src  # angle sums come from the addition identities
    assert "**" not in src


def test_changing_a_template_changes_the_inputs_hash(tmp_path, monkeypatch):
    import beetleleg_gen.derive.codegen as cg
    import beetleleg_gen.derive.fingerprint as fp
    from beetleleg_gen.derive.spec import load_spec, MODELS_DIR

    spec = load_spec(MODELS_DIR / "two_link.toml")
    before = cg.inputs_hash(spec)
    fake = tmp_path / "templates"
    shutil.copytree(fp.TEMPLATE_DIR, fake)
    monkeypatch.setattr(fp, "TEMPLATE_DIR", fake)
    assert cg.inputs_hash(spec) == before                 # a copy hashes the same
    run = fake / "solver" / "run.jinja"
    run.write_text(run.read_text() + "\n")
    assert cg.inputs_hash(spec) != before


def test_changing_the_runtime_solver_sources_changes_the_inputs_hash(monkeypatch):
    import beetleleg_gen.derive.codegen as cg
    from beetleleg_gen import solvers
    from beetleleg_gen.derive.spec import load_spec, MODELS_DIR

    spec = load_spec(MODELS_DIR / "two_link.toml")
    before = cg.inputs_hash(spec)
    monkeypatch.setattr(solvers, "source_hash", lambda: "0" * 64)
    assert cg.inputs_hash(spec) != before

"""Specs from anywhere: derived once into the per-user model cache, found there afterwards."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from beetleleg_gen.derive.spec import MODELS_DIR
from beetleleg_gen.errors import InputError
from beetleleg_gen.model_cache import CACHE_ENV, cache_dir, cached_module_path, derive_to_cache, load_model
from beetleleg_gen.simulate import simulate
from tests.helpers import run_cli

TWO = (MODELS_DIR / "two_link.toml").read_text()


def _spec(folder, name="my-two-link", text=TWO, file=None):
    path = folder / (file or f"{name.replace('-', '_')}.toml")
    path.write_text(text.replace('name = "two-link"', f'name = "{name}"', 1), encoding="utf-8")
    return path


def _tree(folder):
    """The files under ``folder`` (Python's and numba's __pycache__ aside: compiled code, not entries)."""
    if not folder.exists():
        return []
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if "__pycache__" not in p.parts)


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(folder))
    return folder


def test_the_cache_folder_is_the_environment_variables_when_set(cache):
    assert cache_dir() == cache


def test_a_renamed_copy_of_a_shipped_spec_runs_bit_for_bit_like_the_shipped_model(tmp_path, cache):
    m = load_model(_spec(tmp_path))
    assert m.name == "my-two-link" and m.module.__file__.startswith(str(cache))
    mine, shipped = simulate(m, 6, 8, 1450), simulate("two-link", 6, 8, 1450)
    assert mine.model == "my-two-link"
    assert (mine.time_ms, mine.xtravel_mm, mine.ytravel_mm, mine.final_state) == \
           (shipped.time_ms, shipped.xtravel_mm, shipped.ytravel_mm, shipped.final_state)


def test_a_derived_spec_leaves_one_complete_entry_with_its_manifest(tmp_path, cache):
    path = _spec(tmp_path)
    module, derived = derive_to_cache(path)
    assert derived and module == cached_module_path(path)
    entry = module.parent
    manifest = json.loads((entry / "manifest.json").read_text())
    assert manifest["model"] == "my-two-link" and manifest["spec_file"] == path.name
    assert (entry / path.name).read_text() == path.read_text()
    assert [p.name for p in (cache / "models").iterdir()] == [entry.name]     # no temporary folder left
    assert derive_to_cache(path) == (module, False)


def test_an_edited_spec_gets_a_new_entry_and_the_old_one_stays(tmp_path, cache):
    path = _spec(tmp_path)
    first, _ = derive_to_cache(path)
    path.write_text(path.read_text().replace("length_mm = 10.4", "length_mm = 10.0"))
    second, derived = derive_to_cache(path)
    assert derived and second != first and first.exists()
    assert load_model(path).params()[0] == pytest.approx(1.0)


def test_a_cache_hit_in_a_new_process_imports_no_sympy_and_derives_nothing(tmp_path, cache):
    path = _spec(tmp_path)
    derive_to_cache(path)
    before = _tree(cache)
    code = ("import sys; from beetleleg_gen.model_cache import load_model; "
            f"m = load_model({str(path)!r}); print(m.name, 'sympy' in sys.modules, 'jinja2' in sys.modules)")
    r = run_cli("-c", code, env={CACHE_ENV: str(cache)})
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["my-two-link", "False", "False"]
    assert _tree(cache) == before


def test_a_spec_under_a_shipped_models_name_is_refused_unless_it_is_that_spec(tmp_path, cache):
    assert load_model(MODELS_DIR / "two_link.toml").module.__name__ == "beetleleg_gen.generated.two_link"
    changed = tmp_path / "two_link.toml"
    changed.write_text(TWO.replace("length_mm = 10.4", "length_mm = 10.0"))
    with pytest.raises(InputError, match="model name 'two-link' is a shipped model's"):
        load_model(changed)
    with pytest.raises(InputError, match="model name 'two-link' is a shipped model's"):
        derive_to_cache(changed)
    assert derive_to_cache(MODELS_DIR / "two_link.toml") == (
        Path(load_model(MODELS_DIR / "two_link.toml").module.__file__), False)
    assert _tree(cache) == []


@pytest.mark.parametrize("text,needle", [
    ("", "the spec is empty"),
    (TWO.replace("length_mm = 10.4", "lenght_mm = 10.4"), "lenght_mm"),
    (TWO.replace("length_mm = 10.4", "length_mm = -1.0"), "length_mm"),
    (TWO.replace("mass_g = 0.01", 'mass_g = "heavy"'), "mass_g"),
])
def test_a_bad_spec_is_one_line_and_leaves_the_cache_untouched(tmp_path, cache, text, needle):
    path = _spec(tmp_path, text=text)
    with pytest.raises(InputError) as err:
        load_model(path)
    assert needle in str(err.value) and "\n" not in str(err.value) and str(path) in str(err.value)
    assert _tree(cache) == []


def test_a_cache_folder_that_cannot_be_written_is_a_one_line_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(CACHE_ENV, str(blocker / "cache"))
    with pytest.raises(InputError, match=f"cannot write the model cache .*set {CACHE_ENV}"):
        load_model(_spec(tmp_path))


def test_results_of_a_loaded_model_decode_by_its_name(tmp_path, cache):
    from beetleleg_gen.batch import run_batch
    from beetleleg_gen.tune import tune

    path = _spec(tmp_path)
    b = run_batch(spec=path, x_mm=[6.0, 30.0], y_mm=8.0, T2=1450.0)
    assert b.model == "my-two-link" and b.stop_reasons[0] == "theta2_max" and b.start_status[1] == "unreachable"
    ref = run_batch("two-link", [6.0], [8.0], 1450.0)
    assert b.time_ms[0] == ref.time_ms[0]
    t = tune(spec=path, x_mm=[6.0], y_mm=[8.0])
    assert t.T2[0] == tune("two-link", [6.0], [8.0]).T2[0]


def test_model_and_spec_together_are_refused(tmp_path, cache):
    with pytest.raises(InputError, match="not both"):
        simulate("two-link", 6, 8, 1400, spec=_spec(tmp_path))
    with pytest.raises(InputError, match="give a model"):
        simulate(x_mm=6, y_mm=8, torque=1400)


@pytest.mark.slow
def test_derive_and_simulate_a_spec_from_its_own_folder(tmp_path):
    cache = tmp_path / "cache"
    env = {CACHE_ENV: str(cache)}
    path = _spec(tmp_path)
    r = run_cli("-m", "beetleleg_gen.derive", "--progress", path.name, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "derived and checked" in r.stdout and str(cache) in r.stdout and len(r.stdout.splitlines()) == 1
    assert "5/5" in r.stderr and "stage/s" in r.stderr          # the stages' progress, on stderr only
    again = run_cli("-m", "beetleleg_gen.derive", path.name, env=env, cwd=tmp_path)
    assert "already in the cache" in again.stdout
    run = run_cli("-m", "beetleleg_gen.simulate", "--spec", path.name, "--x-mm", "6", "--y-mm", "8",
                  "--torque", "1450", "--json", env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    ref = simulate("two-link", 6, 8, 1450)
    assert got["model"] == "my-two-link" and got["time_ms"] == ref.time_ms
    bad = run_cli("-m", "beetleleg_gen.simulate", "--spec", "nowhere.toml", "--x-mm", "6", "--y-mm", "8",
                  "--torque", "1450", env=env, cwd=tmp_path)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "nowhere.toml" in bad.stderr


@pytest.mark.slow
def test_sweep_runs_a_spec_beside_a_shipped_model(tmp_path):
    env = {CACHE_ENV: str(tmp_path / "cache")}
    path = _spec(tmp_path)
    out = tmp_path / "out"
    r = run_cli("-m", "beetleleg_gen.sweep", "--spec", str(path), "--model", "two-link", "--x-mm", "6,8",
                "--y-mm", "8", "--torque", "1450", "--out", str(out), "--format", "csv,json", env=env)
    assert r.returncode == 0, r.stderr
    rows = (out / "sweep.csv").read_text().splitlines()[1:]
    mine = [row.split(",", 3)[3] for row in rows if ",my-two-link," in row]
    shipped = [row.split(",", 3)[3] for row in rows if ",two-link," in row]
    assert len(mine) == 2 and mine == shipped
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["spec_files"] == {"my-two-link": str(path)}
    thesis = run_cli("-m", "beetleleg_gen.sweep", "--spec", str(path), "--out", str(tmp_path / "o2"), env=env)
    assert thesis.returncode == 2 and "--spec runs a custom sweep" in thesis.stderr
    assert not (tmp_path / "o2").exists()


def test_the_session_cache_is_not_the_users(model_cache_dir):
    assert os.environ[CACHE_ENV] == str(model_cache_dir)


@pytest.mark.slow
def test_a_spec_sweep_on_dask_workers_gives_the_local_bytes(tmp_path):
    pytest.importorskip("distributed")
    env = {CACHE_ENV: str(tmp_path / "cache")}
    path = _spec(tmp_path)
    common = ["-m", "beetleleg_gen.sweep", "--spec", str(path), "--x-mm", "6,8", "--y-mm", "8", "--tune",
              "--format", "csv", "--chunk-size", "1"]
    local = run_cli(*common, "--out", str(tmp_path / "local"), env=env)
    assert local.returncode == 0, local.stderr
    worker_cache = tmp_path / "worker-cache"       # the workers have never seen the spec: they get its text
    dask = run_cli(*common, "--out", str(tmp_path / "dask"), "--dask", "local:2",
                   env={CACHE_ENV: str(worker_cache)})
    assert dask.returncode == 0, dask.stderr
    for name in ("sweep.csv", "tuned.csv"):
        if (tmp_path / "local" / name).exists():
            assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "local" / name).read_bytes()
    assert (tmp_path / "local" / "tuned.csv").exists()
    assert any((worker_cache / "specs").iterdir())

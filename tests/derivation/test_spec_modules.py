"""The spec is read by four modules, and every name stays importable from ``derive.spec``.

``spec.py`` keeps the dataclasses of the chain and the reading of a file; its value checks
(``spec_checks``), name rules (``spec_names``) and muscle entries (``spec_muscles``) live
beside it, and the generated files' inputs hash covers all four.
"""

from __future__ import annotations

import importlib

import pytest

from beetleleg_gen.derive import fingerprint, spec
from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, parse_spec

PARTS = ["spec_checks", "spec_names", "spec_muscles"]


@pytest.mark.parametrize("part", PARTS)
def test_every_public_name_of_a_part_is_the_same_object_in_spec(part):
    mod = importlib.import_module(f"beetleleg_gen.derive.{part}")
    assert mod.__all__
    for name in mod.__all__:
        assert getattr(spec, name) is getattr(mod, name), name


def test_spec_all_is_what_it_was_before_the_split():
    assert spec.__all__ == [
        "MODELS_DIR", "JOINT_MODES", "MODEL_NAME_PATTERN", "NAME_PATTERN", "MAX_NAME_LENGTH",
        "GENERATED_MODULE_NAMES", "KERNEL_LOCAL_NAMES", "SpecError", "Joint", "Link", "PointMass", "Attachment",
        "Muscle", "MUSCLE_PARAMETERS", "Spec", "load_spec", "parse_spec", "model_paths", "model_name_problem",
        "identifier_problem", "check_unique_modules"]
    for name in spec.__all__:
        assert hasattr(spec, name), name


def test_a_bad_muscle_and_a_bad_name_raise_the_one_spec_error():
    from beetleleg_gen.derive import spec_checks

    text = (MODELS_DIR / "two_link.toml").read_text()
    muscle = text + '\n[[muscle]]\nname = "flexor"\n'
    with pytest.raises(SpecError) as err:
        parse_spec(muscle, "bad.toml")
    assert type(err.value) is spec_checks.SpecError and "muscle 1" in str(err.value)
    renamed = text.replace('name = "two-link"', 'name = "two_link"')
    assert renamed != text
    with pytest.raises(spec_checks.SpecError, match="model name 'two_link' is not allowed"):
        parse_spec(renamed, "bad.toml")


@pytest.mark.parametrize("module", ["spec.py", *(f"{part}.py" for part in PARTS)])
def test_the_inputs_hash_covers_every_spec_module(module):
    assert module in fingerprint.GENERATOR_SOURCES
    assert (fingerprint.HERE / module).is_file()

"""Shared fixtures: the repository root and the derived equations (derived once per session).

Tiers: ``tests/derivation`` (spec -> sympy -> generated code), ``tests/runtime`` (kernels, runs,
batch, tuning, CLIs), ``tests/studies`` (sweep, audit, forensics, bench, thesis data). Tests that
take more than a few seconds are marked ``slow``; ``make test-fast`` leaves them out.
Plain helpers (no fixtures) are in ``tests/helpers.py``.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.helpers import ROOT


@pytest.fixture(scope="session", autouse=True)
def model_cache_dir(tmp_path_factory) -> Path:
    """A model cache of the test session's own (``$BEETLELEG_CACHE_DIR``, inherited by subprocesses):
    the tests never write the user's cache."""
    from beetleleg_gen.model_cache import CACHE_ENV

    folder = tmp_path_factory.mktemp("model-cache")
    old = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(folder)
    yield folder
    if old is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = old


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def eoms():
    """``{model name: EquationsOfMotion}`` for the shipped specs."""
    from beetleleg_gen.derive.equations import EquationsOfMotion
    from beetleleg_gen.derive.spec import load_spec, model_paths

    out = {}
    for path in model_paths():
        spec = load_spec(path)
        out[spec.name] = EquationsOfMotion.from_spec(spec)
    return out

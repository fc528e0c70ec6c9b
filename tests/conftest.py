"""Shared fixtures: the repository root and the derived equations (derived once per session).

Tiers: ``tests/derivation`` (spec -> sympy -> generated code), ``tests/runtime`` (kernels, runs,
batch, tuning, CLIs), ``tests/studies`` (sweep, audit, forensics, bench, thesis data). Tests that
take more than a few seconds are marked ``slow``; ``make test-fast`` leaves them out.
Plain helpers (no fixtures) are in ``tests/helpers.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.helpers import ROOT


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

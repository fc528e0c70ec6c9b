"""Shared fixtures: the repository root and the derived equations (derived once per session)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def eoms():
    """``{model name: EquationsOfMotion}`` for the shipped specs."""
    from derive.equations import EquationsOfMotion
    from derive.spec import load_spec, model_paths

    out = {}
    for path in model_paths():
        spec = load_spec(path)
        out[spec.name] = EquationsOfMotion.from_spec(spec)
    return out


def run_cli(*args, env=None, cwd=None):
    """Run ``python *args`` in a subprocess; return the CompletedProcess (text)."""
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=e,
                          cwd=cwd or ROOT, timeout=600)

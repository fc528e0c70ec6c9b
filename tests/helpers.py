"""Helpers shared by the test tiers (imported as ``tests.helpers``; fixtures live in ``conftest.py``)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

__all__ = ["ROOT", "THESIS_ENV", "thesis_path", "require_thesis", "run_cli"]

#: the repository's root folder
ROOT = Path(__file__).resolve().parents[1]
#: environment variable naming the thesis text when it is not beside the checkout
THESIS_ENV = "BEETLELEG_THESIS_TXT"


def thesis_path() -> Path | None:
    """The thesis's OCR text: ``$BEETLELEG_THESIS_TXT``, else ``shared/thesis/thesis.txt`` beside the checkout."""
    for p in [os.environ.get(THESIS_ENV), ROOT.parent / "shared" / "thesis" / "thesis.txt"]:
        if p and Path(p).is_file():
            return Path(p)
    return None


def require_thesis() -> Path:
    """The thesis text's path, or skip the calling test saying where it was looked for."""
    path = thesis_path()
    if path is None:
        pytest.skip(f"thesis text not found: set {THESIS_ENV} or put shared/thesis/thesis.txt beside the "
                    f"checkout ({ROOT.parent / 'shared' / 'thesis' / 'thesis.txt'})")
    return path


def run_cli(*args, env=None, cwd=None):
    """Run ``python *args`` in a subprocess; return the CompletedProcess (text)."""
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=e,
                          cwd=cwd or ROOT, timeout=600)

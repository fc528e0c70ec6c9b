"""Every thesis number stays what it was: golden outputs of the sweep, the audit and the forensic search.

``tests/golden/`` holds, committed before a refactor, the thesis study's CSVs (``make sweep``), the
audit's verdict per printed item (``make audit``) and the forensic ranking, predictions and held-out
validation (``make forensics``). A refactor must reproduce them byte for byte. A change that is
*meant* to change a result refreshes them on purpose, in its own commit, with
``UPDATE_GOLDEN=1 python -m pytest tests/studies/test_golden_outputs.py`` and says why.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from tests.helpers import ROOT

#: the golden outputs run the whole thesis study, audit and forensic search: make test only
pytestmark = pytest.mark.slow

GOLDEN = ROOT / "tests" / "golden"
UPDATE = os.environ.get("UPDATE_GOLDEN") == "1"


def _check(name: str, data: bytes) -> None:
    path = GOLDEN / name
    if UPDATE:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        return
    assert path.is_file(), f"no golden file {path}; create it with UPDATE_GOLDEN=1"
    assert data == path.read_bytes(), f"{name} differs from its golden copy {path}"


def _canonical(obj) -> bytes:
    return (json.dumps(obj, sort_keys=True, indent=1, ensure_ascii=False) + "\n").encode()


def test_thesis_study_csvs_are_unchanged(tmp_path):
    from beetleleg_gen.sweep import main

    assert main(["--out", str(tmp_path / "s"), "--format", "csv"]) == 0
    names = sorted(p.name for p in (tmp_path / "s").glob("*.csv"))
    assert names == sorted(p.name for p in (GOLDEN / "sweep").glob("*.csv")) or UPDATE
    for name in names:
        _check(f"sweep/{name}", (tmp_path / "s" / name).read_bytes())


def test_audit_verdicts_are_unchanged(tmp_path):
    from beetleleg_gen.derive.audit import main

    assert main(["--out", str(tmp_path / "a")]) == 0
    data = json.loads((tmp_path / "a" / "audit.json").read_text(encoding="utf-8"))
    verdicts = {k: {f: it[f] for f in ("verdict", "exact", "numeric", "propagation", "placement", "reason")}
                for k, it in data["items"].items()}
    _check("audit_verdicts.json", _canonical({"counts": data["counts"], "order": data["order"],
                                               "disagreements": data["disagreements"], "items": verdicts}))


@pytest.mark.slow
def test_forensic_ranking_predictions_and_validation_are_unchanged(tmp_path):
    from beetleleg_gen.forensics import main

    assert main(["--out", str(tmp_path / "f")]) == 0
    data = json.loads((tmp_path / "f" / "forensics.json").read_text(encoding="utf-8"))
    ranking = [{k: s[k] for k in ("name", "matches", "cells", "tables")} for s in data["ranked"]]
    _check("forensics.json", _canonical({"best": data["best"]["name"], "ranking": ranking,
                                         "predictions": data["predictions"], "validation": data["validation"],
                                         "prediction_spread": data["prediction_spread"]}))

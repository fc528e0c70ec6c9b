"""The blind predictions as committed before Tables 7.2/7.3 were printed: provenance, score, unchanged since."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from beetleleg_gen.forensics.blind import blind_validation, load_blind
from beetleleg_gen.forensics.hypotheses import Hypothesis
from beetleleg_gen.forensics.matching import COLUMNS, held_out_rows, row_key
from beetleleg_gen.forensics.search import predictions, validation
from tests.helpers import ROOT


def _git(*args) -> str | None:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        return None
    r = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return r.stdout if r.returncode == 0 else None


def test_one_stored_prediction_per_held_out_row():
    stored = {(p["table"], p["set"], float(p["T2"]), p["t_f"]) for p in load_blind()["predictions"]}
    assert stored == {row_key(r) for r in held_out_rows()}


def test_the_commit_they_came_from_did_not_have_the_printed_values():
    blind = load_blind()
    if _git("cat-file", "-e", blind["commit"] + "^{commit}") is None:
        pytest.skip("no git history here (or a shallow clone without the commit)")
    data = _git("show", f"{blind['commit']}:src/beetleleg_gen/data/thesis_tables.toml")
    assert data is not None and "held_out" not in data and "withheld = true" in data
    date = _git("log", "-1", "--format=%cI", blind["commit"]).strip()
    assert date == blind["commit_date"]
    assert _git("merge-base", "--is-ancestor", blind["commit"], "HEAD") is not None


def test_stored_predictions_scored_like_todays_validation():
    blind = load_blind()
    hyp = Hypothesis.parse(blind["hypothesis"])
    now = validation(hyp)["best"]
    b = blind_validation(predictions(hyp))
    assert (b["matches"], b["cells"]) == (now["matches"], now["cells"])
    assert {t: {c: d["matches"] for c, d in cols.items()} for t, cols in b["tables"].items()} == \
        {t: {c: d["matches"] for c, d in cols.items()} for t, cols in now["tables"].items()}
    assert b["same_as_now"] and b["changed"] == []
    assert len(b["misses"]) == b["cells"] - b["matches"] and all(m["column"] in COLUMNS for m in b["misses"])


def test_a_changed_prediction_is_reported():
    hyp = Hypothesis.parse(load_blind()["hypothesis"])
    now = predictions(hyp)
    k = next(i for i, p in enumerate(now) if p["withheld"])
    now[k] = dict(now[k], time_ms=now[k]["time_ms"] + 1.0)
    b = blind_validation(now)
    assert not b["same_as_now"] and [c["column"] for c in b["changed"]] == ["time_ms"]

"""The audit (derive/audit/) pinned against the independent auditor's verdicts, and its command."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
import sympy as sp

from beetleleg_gen.derive.audit import audit_items, main, render_markdown, run_audit
from beetleleg_gen.derive.audit.derivation import STATED, derivation
from beetleleg_gen.derive.audit.notation import COEFFICIENTS, assemble
from beetleleg_gen.derive.audit.solved import solved_system
from beetleleg_gen.derive.thesis import SYMBOLS as S
from beetleleg_gen.derive.thesis import load_printed

ERRORS = {"slip", "propagates"}

#: where the engine and the independent auditor differ, and why (see the report)
KNOWN_DISAGREEMENTS = {
    # G1 for G2: the note offers "an OCR misreading of G_2" as an alternative,
    # so the engine will not call it the author's; the auditor does (the OCR is
    # clean elsewhere on the line). The conservative verdict is kept on purpose.
    "A.4:ddth2": ("undecidable", "slip"),
}


@pytest.fixture(scope="module")
def result():
    return run_audit()


@pytest.fixture(scope="module")
def items():
    return load_printed()


@pytest.mark.slow
def test_every_item_has_a_verdict(result, items):
    assert set(result["items"]) == {i.id for i in items}
    for r in result["items"].values():
        assert r["verdict"]
        if r["verdict"] == "not_compared":
            assert r["reason"], r["id"]


@pytest.mark.slow
def test_author_errors_are_flagged(result, items):
    for it in items:
        r = result["items"][it.id]
        if it.expected_verdict in ERRORS and r["verdict"] != "not_compared":
            if it.id in KNOWN_DISAGREEMENTS:
                assert r["verdict"] == KNOWN_DISAGREEMENTS[it.id][0]
                continue
            assert r["verdict"] in ERRORS, (it.id, r["verdict"], r["reason"])


@pytest.mark.slow
def test_correct_items_pass(result, items):
    for it in items:
        r = result["items"][it.id]
        if it.expected_verdict == "correct" and r["verdict"] != "not_compared":
            assert r["verdict"] == "correct", (it.id, r["verdict"], r["printed_only"], r["derived_only"])


@pytest.mark.slow
def test_assumption_items(result, items):
    exp = [i.id for i in items if i.expected_verdict == "assumption"]
    assert len(exp) == 4
    for rid in exp:
        assert result["items"][rid]["verdict"] == "assumption", rid
    a1 = result["items"]["5.11:a1"]
    assert any("m1 K: end" in p for p in a1["placement"])


@pytest.mark.slow
def test_ocr_and_undecidable_are_not_author_errors(result, items):
    for it in items:
        if it.expected_verdict in ("ocr", "undecidable"):
            assert result["items"][it.id]["verdict"] not in ERRORS, it.id


@pytest.mark.slow
def test_no_unexplained_disagreement(result):
    assert set(result["disagreements"]) == set(KNOWN_DISAGREEMENTS)


def test_corrupted_coefficient_is_caught(items):
    a1 = next(i for i in items if i.id == "5.11:a1")
    bad = dataclasses.replace(a1, id="5.11:a1-corrupt",
                              expr=a1.expr.replace("(m1 + m2 + m3)*l1**2", "(m1 + m2 + 2*m3)*l1**2"))
    assert bad.expr != a1.expr
    res = audit_items([bad])["5.11:a1-corrupt"]
    assert res["verdict"] == "slip"
    assert any("m3" in t for t in res["printed_only"] + res["derived_only"])


def test_corrupted_equation_is_caught(items):
    t1 = next(i for i in items if i.id == "5.11:T1")
    deps = [i for i in items if i.id in t1.depends]
    bad = dataclasses.replace(t1, expr=t1.expr.replace("a8*dth2*dth3", "a9*dth2*dth3"))
    assert audit_items([bad] + deps)["5.11:T1"]["verdict"] == "slip"


@pytest.mark.slow
def test_mass_placement_finding(result):
    three = result["placement"]["three-link"]
    assert three["all"] == ["m1 K: end, m1 P: centre, m2 K: centre, m2 P: centre"]
    assert result["placement"]["two-link"]["all"] == ["m1 K: end, m1 P: end, m2 K: end, m2 P: end"]


@pytest.mark.slow
def test_printed_coefficients_pass_the_structural_checks(result):
    assert result["structural"] and all(result["structural"].values())


@pytest.mark.slow
def test_json_round_trips_to_the_same_text(result):
    from beetleleg_gen.output import json_text
    text = json_text(result)
    assert json.loads(text)["counts"] == result["counts"]
    assert json_text(json.loads(text)) == text


def test_cli_refuses_an_out_that_is_a_file_in_one_line(tmp_path, capsys):
    from beetleleg_gen.cli import run_cli
    f = tmp_path / "file"
    f.write_text("x")
    assert run_cli("beetleleg_gen.audit", main, ["--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err


@pytest.mark.slow
def test_markdown_has_a_section_per_item_and_the_placement_finding(result):
    md = render_markdown(result)
    assert "### `5.11:a1`" in md and "mass-placement" in md


def test_corrupted_initial_angle_is_caught(items):
    th1 = next(i for i in items if i.id == "A.1:th1")
    bad = dataclasses.replace(th1, expr=th1.expr.replace("+ atan(y0/x0)", "- atan(y0/x0)"))
    assert bad.expr != th1.expr
    assert audit_items([bad])["A.1:th1"]["verdict"] != "correct"


@pytest.mark.slow
def test_propagation_is_named(result):
    v2 = result["items"]["A.5:v2"]
    assert v2["verdict"] == "propagates"
    assert set(v2["propagation"]) == {"A.5:vmag", "A.5:vdir"}


def test_dots_only_defect_stays_undecidable(items):
    """A mismatch that restoring OCR-lost dots removes is not an author error."""
    it = next(i for i in items if i.id == "5.x:ddt_dL_ddth3")
    expr = it.expr.replace("- m3*l2*l3*(ddth1 + ddth2)*cos(th3)", "+ m3*l2*l3*(ddth1 + ddth2)*cos(th3)")
    assert audit_items([dataclasses.replace(it, expr=expr)])[it.id]["verdict"] == "correct"
    dotless = expr.replace("m3*l3**2*(ddth1 + ddth2 + ddth3)", "m3*l3**2*(dth1 + dth2 + dth3)")
    assert dotless != expr
    bad = dataclasses.replace(it, expr=dotless, ocr="ambiguous",
                              note="Alternative reading: the OCR dropped the dots.")
    assert audit_items([bad])[it.id]["verdict"] == "undecidable"


def test_alternative_readings_decide_between_ocr_and_author(items):
    """A.5:c2: the OCR lost a sign; no reading of it matches, so the error is the author's."""
    c2 = next(i for i in items if i.id == "A.5:c2")
    assert len(c2.alternatives) == 2
    assert audit_items([c2])["A.5:c2"]["verdict"] == "slip"
    # give it the correct n2 component as an alternative reading: now OCR damage cannot be ruled out
    right = c2.alternatives[0].replace("-(S3*(S1*C2 + C1*S2) - C3*(S1*S2 - C1*C2))",
                                       "S3*(S1*C2 + C1*S2) + C3*(S1*S2 - C1*C2)")
    assert right != c2.alternatives[0]
    fixed = dataclasses.replace(c2, alternatives=(right,))
    assert audit_items([fixed])["A.5:c2"]["verdict"] == "undecidable"


def test_audit_command_is_an_alias_of_the_package_command():
    import beetleleg_gen.audit as alias
    from beetleleg_gen.derive import audit

    assert alias.main is audit.main and alias.consequences is audit.consequences
    helps = [subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True, check=True).stdout
             for module in ("beetleleg_gen.audit", "beetleleg_gen.derive.audit")]
    assert helps[0] == helps[1] and "--out" in helps[0]


@pytest.mark.parametrize("model", ["two-link", "three-link"])
def test_printed_notation_assembles_the_derived_equations(model):
    """The derived coefficients, put into the thesis's notation, give back the derived M, C and G."""
    der = derivation(model, STATED[model])
    assert tuple(der.coefficients) == COEFFICIENTS[model]
    M, C, G = assemble(model, der.coefficients.__getitem__, der.qd)
    assert (M - der.M).applyfunc(sp.expand) == sp.zeros(der.n, der.n)
    assert all(sp.expand(c - d) == 0 for c, d in zip(C, der.C))
    assert all(sp.expand(g - d) == 0 for g, d in zip(G, der.G))


@pytest.mark.parametrize("model,locked", [("two-link", False), ("three-link", False), ("three-link", True)])
def test_solved_system_solves_the_rows_it_names(model, locked):
    """M qdd + C + G at the solution for qdd gives back the torques (A.4: rows 1-2, ddth3 given)."""
    system = solved_system(model)
    qdd = system.locked_qdd if locked else system.qdd
    solution = {S[f"ddth{i + 1}"]: q for i, q in enumerate(qdd) if q != S[f"ddth{i + 1}"]}
    symbols = set().union(*(q.free_symbols for q in qdd), *(r.free_symbols for r in system.rows))
    at = {s: sp.Rational(k + 2, k + 5) for k, s in enumerate(sorted(symbols, key=str))}
    for i, row in enumerate(system.rows[:2] if locked else system.rows):
        assert sp.simplify(row.xreplace(solution).xreplace(at) - S[f"T{i + 1}"].xreplace(at)) == 0

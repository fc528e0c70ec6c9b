"""Forensic reproduction (beetleleg_gen.forensics): hypotheses, matching rule, ranking, predictions, CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from beetleleg_gen import forensics as F
from beetleleg_gen.batch import run_batch
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import get_model
from beetleleg_gen.thesis_data import load_rows

#: the best-ranked hypothesis of the full search (python -m beetleleg_gen.forensics)
BEST = F.BASELINE.with_(three_link_model="three-link-printed", femur_g=0.02, deg_to_rad=0.0175, stop="grid_after",
                        record_ms=1.0, record_stop="at", two_link_output="unit")

_DEFAULT_CASES = [("two-link", 6.0, 8.0, 1450.0, None), ("three-link", 6.0, 8.0, 1400.0, 10.0)]
_CHILD = """
import json, sys
from beetleleg_gen.batch import run_batch
out = []
for model, x, y, T2, tf in json.loads(sys.argv[1]):
    r = run_batch(model, [x], [y], [T2], None if tf is None else [tf])
    out.append([float(r.time_ms[0]).hex(), float(r.xtravel_mm[0]).hex(), float(r.ytravel_mm[0]).hex()])
assert "beetleleg_gen.forensics" not in sys.modules
print(json.dumps(out))
"""


# -- the matching rule -------------------------------------------------------------------
@pytest.mark.parametrize("value, printed, decimals, ok", [
    (52.55, 52.6, 1, True), (52.6049, 52.6, 1, True), (52.649999, 52.6, 1, True),
    (52.65, 52.6, 1, False), (52.5499, 52.6, 1, False), (52.65000000000001, 52.6, 1, False),
    (-0.25, -0.2, 1, True), (-0.1500001, -0.2, 1, True), (-0.15, -0.2, 1, False),
    (17.5, 18.0, 0, True), (18.49, 18.0, 0, True), (18.5, 18.0, 0, False),
    (1.295, 1.30, 2, True), (1.305, 1.30, 2, False), (float("nan"), 1.0, 1, False), (None, 1.0, 1, False),
])
def test_rounds_to_printed_digits(value, printed, decimals, ok):
    assert F.rounds_to(value, printed, decimals) is ok


def test_printed_decimals_come_from_the_data_file_text():
    dec = F.printed_decimals()
    assert dec[("6.1", 4, 1500.0, None)]["xtravel_mm"] == 1          # printed "9.0"
    assert dec[("7.1", 6, 1300.0, 10.0)]["time_ms"] == 0             # printed "18"
    assert dec[("7.1", 5, 1500.0, 10.0)]["xtravel_mm"] == 2          # printed "1.30"
    assert dec[("7.1", 4, 1700.0, 10.0)]["ytravel_mm"] == 3          # printed "-0.001"
    assert "ytravel_mm" not in dec[("6.1", 7, 1900.0, None)]         # no value printed
    assert dec[("7.3", 1, 1400.0, 40.0)]["xtravel_mm"] == 2         # OCR "6027", printed 6.27
    for r in load_rows():
        assert set(dec[F.row_key(r)]) == {c for c in F.COLUMNS if getattr(r, c) is not None}


# -- hypotheses --------------------------------------------------------------------------
def test_every_option_is_documented_and_maps_onto_run_options():
    for prop, options in F.PROPERTIES.items():
        assert sum(o.text for o in options) == 1 and options[0].text, prop
        assert len({o.value for o in options}) == len(options), prop
        for o in options:
            assert o.rationale and o.label and o.prop == prop
            if prop in F.RECORD_ONLY:       # acts only with recorded outputs: idle (and unnamed) without them
                assert F.BASELINE.with_(**{prop: o.value}).name == "text"
                h = F.BASELINE.with_(record_ms=1.0, **{prop: o.value})
                assert h.name == ("record_ms=1" if o.text else f"record_ms=1 {prop}={o.label}")
            else:
                h = F.BASELINE.with_(**{prop: o.value})
                assert h.name == ("text" if o.text else f"{prop}={o.label}")
            for base in ("two-link", "three-link"):
                opts = h.run_options(base)
                get_model(h.model_name(base)).params(opts["params"])      # valid parameter names
                assert opts["event_mode"] in get_model(base).module.EVENT_MODES
    assert F.BASELINE.name == "text" and F.BASELINE.rationale == "the text-faithful models"
    with pytest.raises(InputError):
        F.BASELINE.with_(step_ms=0.3)
    with pytest.raises(InputError):
        F.BASELINE.with_(h=0.1)


def test_baseline_hypothesis_is_the_default_run():
    rows = [r for r in load_rows("7.1")][:4] + load_rows("6.1")[:3]
    got = F.evaluate(F.BASELINE, rows)
    for r, g in zip(rows, got):
        ref = run_batch(r.model, [r.x_mm], [r.y_mm], [r.T2], None if r.t_f is None else [r.t_f])
        assert g["time_ms"] == ref.time_ms[0] and g["xtravel_mm"] == ref.xtravel_mm[0]


def test_hip_equals_body_for_the_two_link_model():
    rows = load_rows("6.1")[:5]
    a = F.evaluate(F.BASELINE, rows)
    b = F.evaluate(F.BASELINE.with_(point="hip"), rows)
    for x, y in zip(a, b):
        assert x["xtravel_mm"] == pytest.approx(y["xtravel_mm"], abs=1e-9)
        assert x["ytravel_mm"] == pytest.approx(y["ytravel_mm"], abs=1e-9)


def test_best_hypothesis_meets_the_issue_bar():
    s = F.score(BEST)
    t61, t71 = s["tables"]["6.1"], s["tables"]["7.1"]
    assert t71["time_ms"]["matches"] >= 29 and t71["time_ms"]["n"] == 30
    assert t61["time_ms"]["worst_abs"] <= 0.2 + 1e-9
    assert t61["xtravel_mm"]["median_rel_pct"] < 0.5 and t71["xtravel_mm"]["median_rel_pct"] < 0.5
    text = F.score(F.BASELINE)
    assert text["tables"]["7.1"]["time_ms"]["matches"] == 0 and s["matches"] > text["matches"]


# -- ranking -----------------------------------------------------------------------------
def test_grid_respects_the_budget():
    hyps, k = F.grid(1)
    assert [h.name for h in hyps] == ["text"] and k == 0
    hyps, k = F.grid(20)
    assert k == 1 and all(len(h.changed) <= 1 for h in hyps)
    assert len(hyps) == 1 + sum(len(F.PROPERTIES[p]) - 1 for p in F.GRID_PROPERTIES)
    full, k = F.grid(10 ** 6)
    assert k == -1 and len(full) == int(np.prod([len(F.PROPERTIES[p]) for p in F.GRID_PROPERTIES]))
    with pytest.raises(InputError):
        F.grid(0)


def test_ranking_is_deterministic_and_sorted():
    a = F.search(20)["ranked"]
    b = F.search(20)["ranked"]
    assert [s["name"] for s in a] == [s["name"] for s in b]
    assert [s["matches"] for s in a] == sorted((s["matches"] for s in a), reverse=True)
    assert a[0]["name"] == "stop=grid_after"


# -- predictions ---------------------------------------------------------------------------
def test_predictions_cover_every_row_of_the_tables():
    preds = F.predictions(F.BASELINE.with_(stop="grid_after"))
    keys = {"table", "set", "x_mm", "y_mm", "T2", "t_f", "time_ms", "xtravel_mm", "ytravel_mm"}
    for p in preds:
        assert keys <= set(p)
    for table in F.PREDICTED_TABLES:
        rows = load_rows(table)
        mine = [p for p in preds if p["table"] == table]
        assert [(p["set"], p["T2"], p["t_f"]) for p in mine] == [(r.set, r.T2, r.t_f) for r in rows]
    withheld = [p for p in preds if p["withheld"]]
    assert {p["table"] for p in withheld} == {"7.2", "7.3"}
    assert len(withheld) == sum(r.held_out for r in load_rows())
    assert all(isinstance(p[c], float) for p in withheld for c in F.COLUMNS)


def test_the_search_never_scores_the_held_out_rows():
    scored = F.published_rows()
    assert scored and not any(r.held_out for r in scored)
    assert {F.row_key(r) for r in F.held_out_rows()} == {F.row_key(r) for r in load_rows() if r.held_out}


def test_validation_scores_the_blind_predictions_cell_by_cell():
    hyp = F.BASELINE.with_(stop="grid_after")
    v = F.validation(hyp)
    preds = {(p["table"], p["set"], p["T2"], p["t_f"]): p for p in F.predictions(hyp) if p["withheld"]}
    dec = F.printed_decimals()
    assert len(v["rows"]) == len(preds) == 33
    for d in v["rows"]:
        p = preds[(d["table"], d["set"], d["T2"], d["t_f"])]
        for c in F.COLUMNS:
            assert d[c] == p[c]
            key = (d["table"], d["set"], d["T2"], d["t_f"])
            assert d[c + "_match"] == F.rounds_to(d[c], d["thesis_" + c], dec[key][c])
    assert v["best"]["matches"] == sum(d[c + "_match"] for d in v["rows"] for c in F.COLUMNS)
    assert v["best"]["cells"] == 99 and v["text"]["cells"] == 99


# -- the default model stays the default -----------------------------------------------------
def test_forensics_does_not_change_the_default_models():
    before = {n: (get_model(n).module.DEFAULT_SETTINGS.copy(), get_model(n).module.DEFAULT_PARAMS.copy())
              for n in ("two-link", "three-link", "three-link-printed")}
    F.score(BEST)
    F.evaluate(BEST.with_(record_ms=None, point="hip", g_cm_s2=980.0, step_ms=0.5), load_rows("7.3"))
    for n, (stops, params) in before.items():
        assert np.array_equal(get_model(n).module.DEFAULT_SETTINGS, stops)
        assert np.array_equal(get_model(n).module.DEFAULT_PARAMS, params)
    child = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(_DEFAULT_CASES)],
                           capture_output=True, text=True, check=True)
    fresh = json.loads(child.stdout)
    for (model, x, y, T2, tf), ref in zip(_DEFAULT_CASES, fresh):
        r = run_batch(model, [x], [y], [T2], None if tf is None else [tf])
        assert [float(r.time_ms[0]).hex(), float(r.xtravel_mm[0]).hex(), float(r.ytravel_mm[0]).hex()] == ref


@pytest.mark.slow
# -- command line ---------------------------------------------------------------------------
def test_cli_writes_deterministic_report(tmp_path, capsys):
    outs = []
    for name in ("a", "b"):
        assert F.main(["--out", str(tmp_path / name), "--budget", "20"]) == 0
        outs.append({f: (tmp_path / name / f).read_bytes() for f in ("forensics.md", "forensics.json")})
    assert outs[0] == outs[1]
    data = json.loads(outs[0]["forensics.json"])
    assert data["searched"] == len(F.grid(20)[0])
    assert {p["table"] for p in data["predictions"]} == set(F.PREDICTED_TABLES)
    md = outs[0]["forensics.md"].decode()
    assert "## Ranking (top 10)" in md and "## Identification" in md and "## Validation" in md
    spread = data["prediction_spread"]
    assert len(spread["rows"]) == sum(r.held_out for r in load_rows()) and spread["hypotheses"][0] == data["best"]["name"]
    best = {(p["table"], p["set"], p["T2"], p["t_f"]): p for p in data["predictions"]}
    for d in spread["rows"]:
        p = best[(d["table"], d["set"], d["T2"], d["t_f"])]
        for c in F.COLUMNS:
            assert d[c + "_min"] <= p[c] <= d[c + "_max"]


@pytest.mark.parametrize("argv", [["--budget", "0"], ["--budget", "-3"]])
def test_cli_bad_budget_is_one_line_exit_2(argv, tmp_path, capsys):
    from beetleleg_gen.cli import run_cli

    assert run_cli("beetleleg_gen.forensics", F.main, argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "budget" in err


def test_cli_unparsable_and_bad_out(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        F.main(["--budget", "lots"])
    assert exc.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1
    blocker = tmp_path / "file"
    blocker.write_text("x")
    from beetleleg_gen.cli import run_cli

    capsys.readouterr()
    assert run_cli("beetleleg_gen.forensics", F.main, ["--out", str(blocker), "--budget", "1"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


# -- the two-link output options (Table 6.1) ---------------------------------------------------
def test_two_link_output_changes_only_two_link_rows():
    rows = load_rows("6.1")[:3] + load_rows("7.1")[:3]
    base = F.evaluate(BEST.with_(two_link_output="state"), rows)
    for o in F.PROPERTIES["two_link_output"]:
        got = F.evaluate(BEST.with_(two_link_output=o.value), rows)
        for r, g, b in zip(rows, got, base):
            assert g["time_ms"] == b["time_ms"]
            if r.model != "two-link" or o.text:
                assert g == b


def test_y_l1_uses_l1_for_both_links_in_y_only():
    from beetleleg_gen.batch import initial_states

    r = load_rows("6.1")[0]
    h = F.BASELINE.with_(stop="grid_after", two_link_output="y_l1")
    got = F.evaluate(h, [r])[0]
    ref = F.evaluate(h.with_(two_link_output="state"), [r])[0]
    assert got["xtravel_mm"] == pytest.approx(ref["xtravel_mm"], abs=1e-9)
    m = get_model("two-link")
    res = run_batch(m, [r.x_mm], [r.y_mm], [r.T2], event_mode="grid_after")
    (a0, b0), (a1, b1) = initial_states(m, [r.x_mm], [r.y_mm])[0][0, :2], res.y_end[0, :2]
    l1 = m.params()[0]
    y = lambda a, b: l1 * (np.sin(a) - np.sin(a + b)) * 10.0
    assert got["ytravel_mm"] == pytest.approx(y(a1, b1) - y(a0, b0), abs=1e-9)
    assert abs(got["ytravel_mm"] - ref["ytravel_mm"]) > 0.05


def test_velocity_sum_approaches_the_state_travel_on_every_step():
    # summed every step (no record_ms) the Euler sum of the A.5 velocity is the travel to O(h)
    rows = load_rows("6.1")[:4]
    h = F.BASELINE.with_(stop="grid_after")
    got = F.evaluate(h.with_(two_link_output="vsum"), rows)
    ref = F.evaluate(h, rows)
    for g, b in zip(got, ref):
        assert g["xtravel_mm"] == pytest.approx(b["xtravel_mm"], abs=0.05)
        assert g["ytravel_mm"] == pytest.approx(b["ytravel_mm"], abs=0.05)


def test_unit_output_writes_both_links_as_one_centimetre():
    r = load_rows("6.1")[0]
    h = F.BASELINE.with_(stop="grid_after", two_link_output="unit")
    got = F.evaluate(h, [r])[0]
    m = get_model("two-link")
    res = run_batch(m, [r.x_mm], [r.y_mm], [r.T2], event_mode="grid_after")
    from beetleleg_gen.batch import initial_states

    (a0, b0), (a1, b1) = initial_states(m, [r.x_mm], [r.y_mm])[0][0, :2], res.y_end[0, :2]
    x = lambda a, b: (np.cos(a) - np.cos(a + b)) * 10.0
    y = lambda a, b: (np.sin(a) - np.sin(a + b)) * 10.0
    assert got["xtravel_mm"] == pytest.approx(x(a1, b1) - x(a0, b0), abs=1e-9)
    assert got["ytravel_mm"] == pytest.approx(y(a1, b1) - y(a0, b0), abs=1e-9)
    assert got["time_ms"] == res.time_ms[0]


def test_best_two_link_output_beats_the_state_on_table_6_1():
    best = F.score(BEST)["tables"]["6.1"]
    state = F.score(BEST.with_(two_link_output="state"))["tables"]["6.1"]
    assert best["time_ms"]["matches"] == state["time_ms"]["matches"]
    assert best["xtravel_mm"]["matches"] >= 25 and state["xtravel_mm"]["matches"] <= 2
    assert best["ytravel_mm"]["matches"] >= 22 and state["ytravel_mm"]["matches"] <= 3
    # set 7's printed xtravel falls, rises at T2 = 1800, then falls again: reproduced
    rows = [r for r in load_rows("6.1") if r.set == 7]
    xs = [g["xtravel_mm"] for g in F.evaluate(BEST, rows)]
    assert list(np.sign(np.diff(xs))) == list(np.sign(np.diff([r.xtravel_mm for r in rows])))


def test_record_stop_writes_the_stopping_step_only_on_a_record():
    assert F.record_index(531, 10, "before") == 520 and F.record_index(531, 10, "at") == 530
    assert F.record_index(535, 10, "before") == F.record_index(535, 10, "at") == 530
    assert F.record_index(1, 10, "at") == 0 and F.record_index(7, None, "at") == 6
    with pytest.raises(InputError):
        F.record_index(100, 10, "after")
    rows = load_rows("6.1")
    a = F.evaluate(BEST.with_(record_stop="before"), rows)
    b = F.evaluate(BEST, rows)
    assert [g["time_ms"] for g in a] == [g["time_ms"] for g in b]
    on_record = [abs(g["time_ms"] - round(g["time_ms"])) < 1e-6 for g in b]   # the stop falls on a 1 ms record
    assert any(on_record)
    for g1, g2, same in zip(a, b, on_record):
        assert (g1 == g2) != same


def test_deg_to_rad_moves_only_the_limits():
    lim = F.limits_as_converted(get_model("two-link"), 0.0175)
    assert lim["theta2"] == pytest.approx((np.degrees(40 * 0.0175), np.degrees(140 * 0.0175)))
    assert lim["theta1"] == pytest.approx((0.0, np.degrees(180 * 0.0175)))
    assert F.limits_as_converted(get_model("two-link"), np.pi / 180) is None
    r = load_rows("6.1")[0]
    a = F.evaluate(F.BASELINE, [r])[0]                        # stop located inside the step
    b = F.evaluate(F.BASELINE.with_(deg_to_rad=0.0175), [r])[0]
    assert 0 < b["time_ms"] - a["time_ms"] < 0.2               # the knee limit acts at 140.37 deg, a little later
    from beetleleg_gen.simulate import simulate

    ref = simulate("two-link", r.x_mm, r.y_mm, r.T2, limits_deg=lim)
    assert ref.time_ms == b["time_ms"] and ref.final_angles_deg[1] == pytest.approx(140 * 0.0175 * 180 / np.pi)


def test_fitted_evidence_picks_the_discrete_hypotheses():
    ol = F.output_length_profile(BEST, [9.8, 9.9, 10.0, 10.1, 10.4])
    by = {e["L_mm"]: e["x_matches"] for e in ol["profile"]}
    assert by[10.0] == max(by.values()) and by[10.0] >= by[9.9] + 10 and by[10.0] >= by[10.1] + 10
    fx = ol["fit"]["x"]
    assert abs(fx["L_mm"] - 10.0) < 3 * fx["se_mm"] < 0.1 and abs(fx["L_mm"] - 10.4) > 10 * fx["se_mm"]
    tl = F.theta2_limit_profile(BEST, [140.0, 140.2, 140.3, 140.35, 140.4, 140.5])
    lo, hi = tl["best_interval_deg"]
    acting = {o["deg_to_rad"]: o for o in tl["options"]}
    assert lo <= acting["0.0175"]["theta2_max_acting_deg"] <= hi + 0.05
    assert acting["0.0175"]["time_matches"] == tl["best_matches"] > acting["pi/180"]["time_matches"]


def test_each_half_of_the_rows_picks_the_same_program():
    a, b = F.split_halves()
    rows = F.published_rows()
    assert sorted(map(F.row_key, a + b)) == sorted(map(F.row_key, rows)) and abs(len(a) - len(b)) <= 3
    assert not set(map(F.row_key, a)) & set(map(F.row_key, b))
    checked = {e["prop"]: e for e in F.split_half_check(BEST)}
    assert set(checked) == set(F.PROPERTIES)
    for prop in ("three_link_model", "femur_g", "deg_to_rad", "stop", "record_ms", "two_link_output"):
        e = checked[prop]
        assert e["half_a"] == e["half_b"] == e["chosen"], e
        assert e["half_a_matches"] > e["half_a_runner_up"] and e["half_b_matches"] > e["half_b_runner_up"], e


# -- the generated kinematics ------------------------------------------------------------------
def test_hip_travel_is_the_generated_end_of_link_2():
    from beetleleg_gen.batch import initial_states

    rows = load_rows("7.1")[:3]
    got = F.evaluate(F.BASELINE.with_(point="hip", stop="grid_after"), rows)
    m = get_model("three-link")
    xs, ys = [r.x_mm for r in rows], [r.y_mm for r in rows]
    res = run_batch(m, xs, ys, [r.T2 for r in rows], [r.t_f for r in rows], event_mode="grid_after")
    q0 = initial_states(m, xs, ys)[0][:, :m.n]
    p = m.params()
    for k, g in enumerate(got):
        start = m.module.joint_positions(q0[k].copy(), p)[2] * 10.0
        end = m.module.joint_positions(res.y_end[k, :m.n].copy(), p)[2] * 10.0
        assert (g["xtravel_mm"], g["ytravel_mm"]) == (end[0] - start[0], end[1] - start[1])


def test_unit_output_is_the_generated_body_position_with_one_centimetre_links():
    from beetleleg_gen.simulate import simulate

    r = load_rows("6.1")[0]
    got = F.evaluate(F.BASELINE.with_(stop="grid_after", two_link_output="unit"), [r])[0]
    m = get_model("two-link")
    run = simulate(m, r.x_mm, r.y_mm, r.T2, trajectory=True, event_mode="grid_after")
    angles = run.trajectory[:, [run.trajectory_columns.index(c) for c in ("theta1", "theta2")]]
    p = m.params({"l1_cm": 1.0, "l2_cm": 1.0})
    start, end = (m.module.body_position(angles[i].copy(), p) * 10.0 for i in (0, -1))
    assert (got["xtravel_mm"], got["ytravel_mm"]) == (end[0] - start[0], end[1] - start[1])


def test_forensics_reaches_the_runtime_only_through_its_runtime_module():
    import ast
    from pathlib import Path

    runtime_modules = ("beetleleg_gen.kernels", "beetleleg_gen.batch", "beetleleg_gen.simulate",
                       "beetleleg_gen.generated", "numba")
    for path in Path(F.__file__).parent.glob("*.py"):
        if path.name == "runtime.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [node.module] if isinstance(node, ast.ImportFrom) else \
                [a.name for a in node.names] if isinstance(node, ast.Import) else []
            assert not any(n and n.startswith(runtime_modules) for n in names), (path.name, names)


# -- any case under a named hypothesis -------------------------------------------------------
def test_best_is_a_local_optimum_of_every_property():
    # the search's best (as the report names it): no single property changed ranks higher
    nb = F.neighbourhood(BEST)
    for prop, entries in nb.items():
        top = min(entries, key=F.rank_key)
        assert top["chosen"], (prop, top["value"])


def test_records_never_take_a_row_off_the_step_grid():
    from beetleleg_gen.simulate import simulate

    for mode in ("located", "grid_before", "grid_after"):
        r = simulate("two-link", 6, 8, 1450, trajectory=True, event_mode=mode)
        t_ms = r.trajectory[:, 0] * 1e3
        for stop in ("before", "at"):
            i = F.record_index(len(t_ms), 10, stop, mode)
            assert abs(t_ms[i] - round(t_ms[i])) < 1e-9 and i % 10 == 0          # a 1 ms record
            assert t_ms[i] <= r.time_ms and r.time_ms - t_ms[i] < 1.0 + 1e-9
            if mode != "grid_after" or stop == "at":
                assert F.record_index(len(t_ms), 10, stop, mode) == max(
                    k for k in range(0, len(t_ms), 10) if abs(t_ms[k] - k * 0.1) < 1e-9)
    assert F.steps_per_record(1.0, 0.1) == 10 and F.steps_per_record(None, 0.1) is None
    with pytest.raises(InputError, match="whole number of steps"):
        F.steps_per_record(0.5, 0.2)


def test_hypothesis_names_parse_back():
    for h in [F.BASELINE, BEST] + F.grid(40)[0]:
        assert F.Hypothesis.parse(h.name) == h
    for bad, needle in [("", "empty"), ("stop", "prop=label"), ("colour=red", "prop=label"),
                        ("stop=late", "allowed: located"), ("stop=grid_after stop=located", "twice"),
                        ("record_stop=at", "give record_ms too"), ("step_ms=0.2 record_ms=0.5", "whole number")]:
        with pytest.raises(InputError, match=needle):
            F.Hypothesis.parse(bad)


def test_case_runs_like_the_table_row(capsys):
    assert F.main(["--hypothesis", BEST.name, "--case", "two-link,6,8,1450", "--case", "three-link,6,8,1400,20"]) == 0
    got = json.loads(capsys.readouterr().out)
    rows = [r for r in load_rows("6.1") if r.set == 1 and r.T2 == 1450] + \
        [r for r in load_rows("7.3") if r.t_f == 20]
    ref = F.evaluate(BEST, rows)
    for g, r, e in zip(got, rows, ref):
        assert (g["model"], g["x_mm"], g["y_mm"], g["T2"], g["t_f"]) == (r.model, r.x_mm, r.y_mm, r.T2, r.t_f)
        for c in F.COLUMNS:
            assert g[c] == pytest.approx(e[c], abs=1e-6)
        assert g["hypothesis"] == BEST.name


@pytest.mark.parametrize("argv, needle", [
    (["--case", "two-link,6,8,1450"], "go together"),
    (["--hypothesis", "text"], "go together"),
    (["--hypothesis", "text", "--case", "two-link,6,8"], "MODEL,X_MM,Y_MM,T2"),
    (["--hypothesis", "text", "--case", "two-link,6,8,1450,10"], "no friction joint"),
    (["--hypothesis", "text", "--case", "three-link,6,8,1400,-1"], "t_f = -1 must be >= 0"),
    (["--hypothesis", "text", "--case", "two-link,40,8,1450"], "out of reach"),
    (["--hypothesis", "text", "--case", "two-link,nan,8,1450"], "x_mm = nan"),
    (["--hypothesis", "stop=late", "--case", "two-link,6,8,1450"], "not an option"),
])
def test_bad_case_or_hypothesis_is_one_line_exit_2(argv, needle, capsys):
    from beetleleg_gen.cli import run_cli

    assert run_cli("beetleleg_gen.forensics", F.main, argv) == 2
    cap = capsys.readouterr()
    assert cap.err.count("\n") == 1 and needle in cap.err and not cap.out

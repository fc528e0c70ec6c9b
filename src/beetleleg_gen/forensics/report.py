"""The forensic report: ``forensics.md`` for a reader of the thesis, ``forensics.json`` for programs.

:func:`render_markdown` writes one section per idea (the search, the ranking, the best hypothesis, how
sharply each property is identified, the fitted evidence, row by row, the held-out validation);
:func:`findings` states what the numbers say (no hand-written claims about values); :func:`json_result`
is the JSON content. All take the result dict of :func:`beetleleg_gen.forensics.study.run`.
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.forensics.hypotheses import GRID_PROPERTIES, PROPERTIES
from beetleleg_gen.forensics.matching import COLUMNS, rounded

__all__ = ["render_markdown", "findings", "json_result"]


def _cell(s: dict, table: str, col: str) -> str:
    d = s["tables"].get(table, {}).get(col)
    return "-" if d is None else f"{d['matches']}/{d['n']}"


def _ranking_table(ranked: list[dict], top: int) -> list[str]:
    head = ("| rank | hypothesis | matched | 6.1 time | 6.1 x | 6.1 y | 7.1 time | 7.1 x | 7.1 y | 7.3 (t/x/y) | "
            "6.1 x med % / worst mm | 7.1 x med % / worst mm | 6.1 time worst ms |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for i, s in enumerate(ranked[:top], 1):
        t = s["tables"]
        x61, x71 = t["6.1"]["xtravel_mm"], t["7.1"]["xtravel_mm"]
        w61 = x61["worst_abs"]
        lines.append(
            f"| {i} | `{s['name']}` | {s['matches']}/{s['cells']} | {_cell(s, '6.1', 'time_ms')} | "
            f"{_cell(s, '6.1', 'xtravel_mm')} | {_cell(s, '6.1', 'ytravel_mm')} | {_cell(s, '7.1', 'time_ms')} | "
            f"{_cell(s, '7.1', 'xtravel_mm')} | {_cell(s, '7.1', 'ytravel_mm')} | "
            f"{'/'.join(_cell(s, '7.3', c).split('/')[0] for c in COLUMNS)} of {_cell(s, '7.3', 'time_ms').split('/')[-1]} | "
            f"{x61['median_rel_pct']:.2f} / {w61:.2f} mm | "
            f"{x71['median_rel_pct']:.2f} / {x71['worst_abs']:.3f} mm | {t['6.1']['time_ms']['worst_abs']:.3f} |")
    return lines


def _intro(result: dict) -> list[str]:
    """The title, what was searched and how a cell matches."""
    L = ["# Forensics: which program produced the thesis's tables?", "",
         "Mallysetty (1992), Tables 6.1 (two-link), 7.1 and 7.3 (three-link): every published cell against "
         "discrete, documented alternatives to the text (`beetleleg_gen/forensics/hypotheses.py`, `PROPERTIES`). A model "
         "value *matches* a printed cell when it rounds to the printed digits (52.6 matches [52.55, 52.65); "
         "'9.0' has one decimal, '18' none). No hypothesis has a continuous parameter; the two fits under "
         "Identification are evidence only.", "",
         f"Searched: {result['searched']} hypotheses (the full product of {', '.join(GRID_PROPERTIES)}"
         + ("" if result["max_changed"] < 0 else f", at most {result['max_changed']} properties changed from the "
            "text, to fit the budget") + f") x {result['rows']} published rows. The measurement options "
         "(`record_ms`: outputs written every k ms; `record_stop`: whether the stopping step is written when it "
         "falls on a record; `time_from`; `two_link_output`: how the two-link program wrote the body's position, "
         "Table 6.1 only) need one trajectory per run: they are evaluated from `simulate(..., trajectory=True)` "
         "rows, around the grid's best hypothesis (one property at a time, repeated until none helps), and "
         "`record_ms` x `record_stop` x `two_link_output` in every combination on the grid's top 10. The runs "
         "of the grid use the batch kernel; hip travel is computed from the start and end angles.", "",
         "## Ranking (top 10)", "",
         "Counts are matched cells / published cells; x columns: median relative error and worst absolute "
         "error of xtravel.", ""]
    return L


def _ranking_section(result: dict) -> list[str]:
    """The top 10, where the text ranks, and the best hypotheses of each table on its own."""
    ranked = result["ranked"]
    L = _ranking_table(ranked, 10)
    L += ["", f"Ranked: the {result['searched']} grid hypotheses plus the top 10 of them with every combination "
          f"of `record_ms`, `record_stop` and `two_link_output` ({result['searched_extra']} more). "
          f"The text-faithful models (`text`) rank {result['text_rank']} of {len(ranked)} "
          f"({result['text_score']['matches']}/{result['text_score']['cells']} cells).", "",
          "### Best per table", "", "Each table on its own (ties broken as in the overall ranking; for Table 6.1 only the properties a "
          "two-link run sees are named):", "",
          "| table | rank | hypothesis | matched | time | xtravel | ytravel |", "|---|---|---|---|---|---|---|"]
    for t, entries in result["best_per_table"].items():
        for i, e in enumerate(entries, 1):
            L.append(f"| {t} | {i} | `{e['name']}` | {e['matches']}/{e['cells']} | "
                     + " | ".join(e["columns"].get(c, "-") for c in COLUMNS) + " |")
    return L


def _best_section(result: dict) -> list[str]:
    """The best hypothesis and the rationale of each of its options."""
    best = result["best"]
    L = ["", "## Best hypothesis", "", f"`{best['name']}`", ""]
    for o in result["best_options"]:
        L.append(f"* **{o['prop']} = {o['label']}** — {o['rationale']}")
    return L


def _identification_section(result: dict) -> list[str]:
    """Each property of the best hypothesis against its alternatives, on all rows and on each half."""
    L = ["", "## Identification: each property of the best hypothesis against its alternatives", "",
         "Each row is the best hypothesis with one property changed (all else kept).", ""]
    for prop, entries in result["neighbourhood"].items():
        L += [f"### {prop}", "", "| value | matched | 6.1 time | 6.1 x | 6.1 y | 7.1 time | 7.1 x | 7.1 y | "
              "x median rel. err. (all) |", "|---|---|---|---|---|---|---|---|---|"]
        for e in entries:
            mark = " (chosen)" if e["chosen"] else ""
            L.append(f"| {e['value']}{mark} | {e['matches']}/{e['cells']} | {_cell(e, '6.1', 'time_ms')} | "
                     f"{_cell(e, '6.1', 'xtravel_mm')} | {_cell(e, '6.1', 'ytravel_mm')} | "
                     f"{_cell(e, '7.1', 'time_ms')} | {_cell(e, '7.1', 'xtravel_mm')} | "
                     f"{_cell(e, '7.1', 'ytravel_mm')} | {e['median_rel_x_pct']:.2f} % |")
        L.append("")
    L += ["### Split-half check", "",
          "Each property chosen again on half of the published rows alone (alternate rows of each table; all "
          "other properties as in the best hypothesis): an identified property is picked by both halves, each "
          "without the other's rows. Cells: matched with the chosen option / best alternative / published.", "",
          "| property | chosen (all rows) | half A picks | half A cells | half B picks | half B cells |",
          "|---|---|---|---|---|---|"]
    for e in result["split_half"]:
        L.append(f"| {e['prop']} | {e['chosen']} | {e['half_a']} | {e['half_a_matches']} / "
                 f"{e['half_a_runner_up']} / {e['half_a_cells']} | {e['half_b']} | {e['half_b_matches']} / "
                 f"{e['half_b_runner_up']} / {e['half_b_cells']} |")
    L.append("")
    return L


def _fit_sections(result: dict) -> list[str]:
    """The two fitted-evidence sections (output length, knee limit) of the report."""
    ol, tl = result["output_length"], result["theta2_limit"]
    f = ol["fit"]
    L = ["### Two-link output length (a fit, shown as evidence only)", "",
         "Table 6.1's rows run under the best hypothesis, their travel written with one trial length L for both "
         "links (`x = L (cos th1 - cos(th1 + th2))`, the same for y). The hypothesis is the discrete `unit` "
         "(L = 10 mm, the printed `1.`); the least-squares L is fitted to the printed cells to show how sharply "
         "the data pick it:", "",
         f"* from xtravel ({f['x']['n']} cells): L = {f['x']['L_mm']:.3f} ± {f['x']['se_mm']:.3f} mm; "
         f"from ytravel ({f['y']['n']}): {f['y']['L_mm']:.2f} ± {f['y']['se_mm']:.2f} mm; both: "
         f"{f['both']['L_mm']:.3f} ± {f['both']['se_mm']:.3f} mm (the true links: 10.4 and 11.9 mm).", "",
         "| L (mm) | " + " | ".join(f"{e['L_mm']:g}" for e in ol["profile"]) + " |",
         "|---|" + "---|" * len(ol["profile"]),
         "| 6.1 x matched | " + " | ".join(str(e["x_matches"]) for e in ol["profile"]) + " |",
         "| 6.1 y matched | " + " | ".join(str(e["y_matches"]) for e in ol["profile"]) + " |", "",
         "### Knee limit (a fitted interval, shown as evidence only)", "",
         f"Table 6.1's times under the best hypothesis with the upper theta2 limit set to each trial value: the "
         f"most matched, {tl['best_matches']} of {tl['n']}, for limits in [{tl['best_interval_deg'][0]:.2f}, "
         f"{tl['best_interval_deg'][1]:.2f}] deg" + (" (one contiguous run)." if tl["contiguous"] else
                                                     " (not one contiguous run)."), "",
         "| deg_to_rad | 140 deg acts as | 6.1 times matched |", "|---|---|---|"]
    for o in tl["options"]:
        L.append(f"| {o['deg_to_rad']} | {o['theta2_max_acting_deg']:.3f} deg | {o['time_matches']}/{tl['n']} |")
    prof = [e for e in tl["profile"] if round(e["theta2_max_deg"] * 100) % 5 == 0]
    L += ["", "| theta2 limit (deg) | " + " | ".join(f"{e['theta2_max_deg']:.2f}" for e in prof) + " |",
          "|---|" + "---|" * len(prof),
          "| 6.1 times matched | " + " | ".join(str(e["time_matches"]) for e in prof) + " |", ""]
    return L


def _rows_section(result: dict) -> list[str]:
    """The issue's bar and the best hypothesis row by row on the published rows."""
    L = ["## The issue's bar", ""]
    for k, v in result["bar"].items():
        L.append(f"* {k}: {v}")
    L += ["", "## Row by row (best hypothesis, published rows)", "",
          "| table | set | x, y | T2 | time (thesis → best) | xtravel | ytravel |", "|---|---|---|---|---|---|---|"]
    for p in result["rows_detail"]:
        def c(col):
            ok = "" if p[col + "_match"] else " ✗"
            th = "-" if p["thesis_" + col] is None else f"{p['thesis_' + col]:g}"
            return f"{th} → {p[col]:.3f}{ok}" if p[col] is not None else f"{th} → -"
        L.append(f"| {p['table']} | {p['set']} | ({p['x_mm']:g}, {p['y_mm']:g}) | {p['T2']:g} | {c('time_ms')} | "
                 f"{c('xtravel_mm')} | {c('ytravel_mm')} |")
    return L


def _validation_section(result: dict) -> list[str]:
    """The blind predictions against the held-out rows, with their spread over the best-ranked."""
    spread = result["prediction_spread"]
    val = result["validation"]
    L = ["", "## Validation: the blind predictions against the held-out rows", "",
         "The results of Table 7.2 (sets 10-17) and of Table 7.3 for t_f = 20-100 were withheld from the thesis "
         "text until 2026-12-15; the search above never scores them. Each cell: the printed value, then the best "
         "hypothesis's prediction (✗: it does not round to the printed digits) and in brackets the range over the "
         f"{len(spread['hypotheses'])} best-ranked hypotheses that differ in something a three-link run sees "
         "(`prediction_spread`).", ""]
    for tag, label in (("best", "best hypothesis"), ("text", "text-faithful models")):
        v = val[tag]
        per = "; ".join(f"Table {t}: " + ", ".join(f"{c.split('_')[0]} {d['matches']}/{d['n']} (median |err| "
                                                    f"{d['median_abs']:.3g})" for c, d in cols.items())
                        for t, cols in v["tables"].items())
        L.append(f"* {label}: **{v['matches']} of {v['cells']}** held-out cells to the printed digit -- {per}")
    if "blind" in result:
        b = result["blind"]
        per = "; ".join(f"Table {t}: " + ", ".join(f"{c.split('_')[0]} {d['matches']}/{d['n']}" for c, d in cols.items())
                        for t, cols in b["tables"].items())
        same = ("" if "same_as_now" not in b else
                " Today's predictions of the same hypothesis are the same numbers." if b["same_as_now"] else
                f" Today's predictions differ in {len(b['changed'])} cells (the stored ones are scored).")
        L.append(f"* as committed before the rows were printed (`data/blind_predictions.json`, commit "
                 f"{b['commit'][:7]} of {b['commit_date'][:10]}, hypothesis as it was then): **{b['matches']} of "
                 f"{b['cells']}** -- {per}.{same}")
    L += ["", "| table | set | x, y | T2 | t_f | time_ms | xtravel_mm | ytravel_mm |", "|---|---|---|---|---|---|---|---|"]
    rng = {(d["table"], d["set"], d["T2"], d["t_f"]): d for d in spread["rows"]}
    for p in val["rows"]:
        d = rng[(p["table"], p["set"], p["T2"], p["t_f"])]

        def vc(c, p=p, d=d):
            mark = "" if p[c + "_match"] else " ✗"
            return (f"{p['printed_' + c]} → {p[c]:.3f}{mark} [{d[c + '_min']:.3f}, {d[c + '_max']:.3f}]"
                    if p[c] is not None else "-")
        L.append(f"| {p['table']} | {p['set']} | ({p['x_mm']:g}, {p['y_mm']:g}) | {p['T2']:g} | {p['t_f']:g} | "
                 + " | ".join(vc(c) for c in COLUMNS) + " |")
    return L


def render_markdown(result: dict) -> str:
    """``forensics.md`` from the result of :func:`~beetleleg_gen.forensics.study.run` (a reader of the thesis
    can follow it)."""
    L = (_intro(result) + _ranking_section(result) + _best_section(result) + _identification_section(result)
         + _fit_sections(result) + _rows_section(result) + _validation_section(result))
    L += ["", "## Findings and what they do not explain", ""] + [f"* {f}" for f in result["findings"]] + [""]
    return "\n".join(L)


def _property_findings(result: dict) -> list[str]:
    """For each property: how many more cells the chosen option matches than the next one."""
    best = result["best_hyp"]
    nb = result["neighbourhood"]
    out = []
    for prop in PROPERTIES:
        entries = nb[prop]
        chosen = next(e for e in entries if e["chosen"])
        others = [e for e in entries if not e["chosen"]]
        if not others:
            continue
        runner = max(others, key=lambda e: e["matches"])
        gap = chosen["matches"] - runner["matches"]
        verdict = ("identified" if gap >= 5 else "weakly preferred" if gap > 0 else "not identified (tie)"
                   if gap == 0 else "not the best single change")
        out.append(f"{prop} = {best.option(prop).label}: {chosen['matches']} matched cells vs "
                   f"{runner['matches']} for the next option ({runner['value']}): {verdict}.")
    return out


def _monotonic_findings(result: dict) -> list[str]:
    """The sets whose printed time or xtravel is not monotonic in T2, and whether the best reproduces it."""
    out = []
    by_set: dict = {}
    for d in result["rows_detail"]:
        by_set.setdefault((d["table"], d["set"]), []).append(d)
    for (table, st), ds in sorted(by_set.items()):
        for col in ("time_ms", "xtravel_mm"):
            pub = [d["thesis_" + col] for d in ds]
            if len(pub) < 3 or any(v is None for v in pub):
                continue
            sp = np.sign(np.diff(pub))
            if len(set(sp[sp != 0])) > 1:
                got = [d[col] for d in ds]
                same = bool(np.array_equal(sp, np.sign(np.diff(got))))
                out.append(f"Table {table} set {st} {col} is not monotonic in T2 as printed "
                           f"({' '.join(f'{v:g}' for v in pub)}); the best hypothesis gives "
                           f"{' '.join(f'{v:.3f}' for v in got)}: the pattern of rises and falls is "
                           + ("reproduced." if same else "not reproduced."))
    return out


def _evidence_findings(result: dict) -> list[str]:
    """The split-half verdict and what the two fits say (evidence only)."""
    out = []
    if "split_half" in result:
        sh = result["split_half"]
        both = [e["prop"] for e in sh if e["half_a"] == e["half_b"] == e["chosen"]]
        tied = [e["prop"] for e in sh if e["prop"] in both and any(
            e[h + "_matches"] == e[h + "_runner_up"] for h in ("half_a", "half_b"))]
        other = [f"{e['prop']} (A: {e['half_a']}, B: {e['half_b']})" for e in sh if e["prop"] not in both]
        out.append(f"Split halves: {len(both)} of {len(sh)} properties are picked by each half of the rows on its own"
                   + (f" ({', '.join(tied)} only by the tie-break toward the text)" if tied else "")
                   + (f"; not by both: {', '.join(other)}" if other else "") + ".")
    if "output_length" in result:
        fx = result["output_length"]["fit"]["x"]
        z = abs(fx["L_mm"] - 10.0) / fx["se_mm"] if fx["se_mm"] > 0 else math.inf
        out.append(f"Fitted as evidence (not used): the length Table 6.1's xtravel implies for both links is "
                   f"{fx['L_mm']:.3f} ± {fx['se_mm']:.3f} mm, {z:.1f} standard errors from the printed `1.` "
                   f"(10 mm) and {abs(fx['L_mm'] - 10.4) / fx['se_mm']:.0f} from the tibia's 10.4 mm.")
        fy = result["output_length"]["fit"]["y"]
        zy = abs(fy["L_mm"] - 10.0) / fy["se_mm"] if fy["se_mm"] > 0 else math.inf
        out.append(f"Fitted as evidence (not used): from ytravel alone (small values, crossing zero) the length "
                   f"is {fy['L_mm']:.2f} ± {fy['se_mm']:.2f} mm, {zy:.1f} standard errors from 10 mm: y's "
                   f"evidence for `unit` is weaker than x's (the thesis prints y_2 with l_1, l_2).")
    if "theta2_limit" in result:
        tl = result["theta2_limit"]
        lo, hi = tl["best_interval_deg"]
        inside = [o["deg_to_rad"] for o in tl["options"] if lo - 0.005 <= o["theta2_max_acting_deg"] <= hi + 0.005]
        out.append(f"Fitted as evidence (not used): Table 6.1's times put the knee limit in [{lo:.2f}, {hi:.2f}] deg "
                   f"({tl['best_matches']}/{tl['n']} times); of the deg_to_rad options "
                   + (", ".join(inside) if inside else "none") + " lands there.")
    return out


def _miss_findings(result: dict) -> list[str]:
    """The published cells still unmatched, and the held-out validation with its misses."""
    out = []
    missed = {}
    for d in result["rows_detail"]:
        for c in COLUMNS:
            if d["thesis_" + c] is not None and not d[c + "_match"]:
                missed.setdefault((d["table"], c), []).append(
                    f"set {d['set']} T2 {d['T2']:g}: {d['thesis_' + c]:g} vs {d[c]:.3f}")
    for (table, c), items in sorted(missed.items()):
        out.append(f"Still unmatched, Table {table} {c} ({len(items)}): " + "; ".join(items) + ".")
    if "validation" in result:
        v = result["validation"]
        miss = [f"{d['table']} set {d['set']} T2 {d['T2']:g} t_f {d['t_f']:g} {c.split('_')[0]}: printed "
                f"{d['printed_' + c]}, predicted {d[c]:.3f}" for d in v["rows"] for c in COLUMNS
                if d["thesis_" + c] is not None and not d[c + "_match"]]
        out.append(f"Held-out validation: the best hypothesis, chosen without Tables 7.2 and 7.3 (t_f > 10), "
                   f"predicted {v['best']['matches']} of their {v['best']['cells']} cells to the printed digit "
                   f"(the text-faithful models: {v['text']['matches']}). Missed: " + ("; ".join(miss) or "none") + ".")
    return out


def findings(result: dict) -> list[str]:
    """Plain statements derived from the numbers (no hand-written claims about values)."""
    return (_property_findings(result) + _monotonic_findings(result) + _evidence_findings(result)
            + _miss_findings(result))


def json_result(result: dict, top: int = 50) -> dict:
    """The ``forensics.json`` content: floats rounded to 6 decimals, the top ``top`` of the ranking."""
    keep = {k: v for k, v in result.items() if k != "best_hyp"}
    keep["ranked"] = keep["ranked"][:top]
    return rounded(keep)

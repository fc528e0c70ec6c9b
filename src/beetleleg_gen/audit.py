"""``python -m beetleleg_gen.audit``: the thesis's printed algebra against our derivation.

Writes ``audit.md`` (for a reader holding the thesis: counts by verdict, the
mass-placement finding, the structural checks, then one section per printed
item) and ``audit.json`` (the same content; sorted keys, no timestamps) into
``--out`` (default ``out/audit``), atomically (:class:`~beetleleg_gen.output.OutputFolder`).
The engine is :mod:`beetleleg_gen.derive.audit`.

Examples
--------
>>> from beetleleg_gen.audit import render_markdown
>>> "# Audit" in render_markdown({"items": {}, "order": [], "counts": {}, "expected_counts": {},
...     "disagreements": [], "placement": {}, "structural": {}})
True
"""

from __future__ import annotations

import sys
import time

from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.output import OutputFolder, json_text

__all__ = ["consequences", "main", "render_markdown"]

#: the tables whose rows the printed-coefficient variant is run on, and the variant of each model
_CONSEQUENCE_MODELS = {"three-link": "three-link-printed"}
_QUANTITIES = ("time_ms", "xtravel_mm", "ytravel_mm")


def consequences(step_ms: float = 0.1) -> dict:
    """What the printed coefficients, taken literally, do to the thesis's table quantities.

    The audit finds the printed three-link coefficients a1..c10 equal to the
    derivation with the tibia's mass at the end of link 1 in K and at its
    centre in P (spec ``three-link-printed``), while the two-link printed
    coefficients equal the stated model. Every row of Tables 7.1-7.3 (held-out
    rows included: only our two models are compared) is run with both.

    Returns
    -------
    dict
        ``rows``: per row the derived and printed-coefficient results and their
        differences; ``summary``: median and worst absolute difference per
        quantity; ``two_link``: why no two-link variant is needed.
    """
    from statistics import median

    from beetleleg_gen.batch import run_cases
    from beetleleg_gen.thesis_data import load_rows

    rows = [r for r in load_rows() if r.model in _CONSEQUENCE_MODELS]
    cases = [(r.model, r.x_mm, r.y_mm, r.T2, r.t_f) for r in rows]
    variant_cases = [(_CONSEQUENCE_MODELS[m], x, y, T2, tf) for m, x, y, T2, tf in cases]
    ours = run_cases(cases, step_ms=step_ms)
    printed = run_cases(variant_cases, step_ms=step_ms)
    out_rows = []
    for r, a, b in zip(rows, ours, printed):
        row = {"table": r.table, "set": r.set, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f,
               "stop_reason": a["stop_reason"], "stop_reason_printed": b["stop_reason"]}
        for q in _QUANTITIES:
            row[q] = a[q]
            row[q + "_printed"] = b[q]
            row["d_" + q] = b[q] - a[q]
        out_rows.append(row)
    summary = {}
    for q in _QUANTITIES:
        d = [abs(r["d_" + q]) for r in out_rows]
        rel = [abs(r["d_" + q]) / abs(r[q]) for r in out_rows if q != "ytravel_mm" and r[q]]
        summary[q] = {"median_abs": median(d), "worst_abs": max(d)}
        if rel:
            summary[q].update({"median_rel": median(rel), "worst_rel": max(rel)})
    return {"step_ms": step_ms, "rows": out_rows, "summary": summary,
            "two_link": "the printed two-link coefficients (D's, C1..C5, E1..E5) equal the derived ones: "
                        "taken literally they change nothing"}


def _consequences_markdown(cons: dict) -> list[str]:
    s = cons["summary"]
    out = ["## Consequences in numbers", "",
           "The printed three-link coefficients a1..c10, taken literally, are the derivation with the "
           "tibia's mass at the end of link 1 in K and at its centre in P (spec "
           "`derive/models/three_link_printed.toml`). Every row of Tables 7.1-7.3 run with the "
           f"derived (text) model and with the printed coefficients, RK4 h = {cons['step_ms']} ms; "
           "differences are printed minus derived. Two-link: " + cons["two_link"] + ".", "",
           "| quantity | median abs. difference | worst abs. difference | median rel. | worst rel. |",
           "|---|---:|---:|---:|---:|"]
    for q, v in s.items():
        rel = (f"{100 * v['median_rel']:.2f} % | {100 * v['worst_rel']:.2f} %" if "median_rel" in v else "- | -")
        out.append(f"| {q} | {v['median_abs']:.4g} | {v['worst_abs']:.4g} | {rel} |")
    out += ["", "| table | set | x, y (mm) | T2 | time_ms (text → printed) | xtravel_mm | ytravel_mm |",
            "|---|---:|---|---:|---|---|---|"]
    for r in cons["rows"]:
        cells = [f"{r[q]:.3f} → {r[q + '_printed']:.3f}" for q in _QUANTITIES]
        out.append(f"| {r['table']} | {r['set']} | ({r['x_mm']:g}, {r['y_mm']:g}) | {r['T2']:g}"
                   + (f", t_f {r['t_f']:g}" if r['table'] == '7.3' else "") + " | " + " | ".join(cells) + " |")
    return out + [""]

_VERDICT_TEXT = {
    "correct": "follows from the stated geometry",
    "slip": "author error, not inherited by a later printed item",
    "propagates": "author error inherited by a later item",
    "assumption": "follows from a different mass placement",
    "ocr": "the defect is the OCR's",
    "undecidable": "cannot tell OCR damage from an author error",
    "not_compared": "no derived counterpart built (reason given)",
}


def _code(text: str) -> str:
    return f"`{text}`" if text else "-"


def render_markdown(result: dict) -> str:
    """The audit as Markdown.

    Parameters
    ----------
    result : dict
        As returned by :func:`derive.audit.run_audit`.

    Returns
    -------
    str
    """
    out = ["# Audit of the thesis's printed algebra", "",
           "Mallysetty (1992), chapters 4, 5 and appendix A, as transcribed in "
           "`derive/thesis/printed.toml`, against the project's derivation "
           "(`derive.chain`, `derive.equations`). `line` is the line in "
           "`shared/thesis/thesis.txt`. Engine: `derive/audit.py`.", "",
           "## Counts by verdict", "",
           "| verdict | engine | independent auditor | meaning |", "|---|---:|---:|---|"]
    for v, text in _VERDICT_TEXT.items():
        out.append(f"| {v} | {result['counts'].get(v, 0)} | {result['expected_counts'].get(v, 0)} | {text} |")
    out += ["", "Items where the engine (when it compared) and the independent auditor differ: "
            + (", ".join(f"`{d}`" for d in result["disagreements"]) or "none") + ".", ""]
    out += ["## The mass-placement finding", "",
            "Placements of m1, m2 (centre or end of their link, separately in the kinetic "
            "energy K and the potential energy P) under which the printed final coefficients "
            "follow from the derivation:", ""]
    for model, res in sorted(result["placement"].items()):
        out.append(f"* **{model}**: all coefficients: "
                   + ("; ".join(res["all"]) or "no single placement"))
        for g in ("mass_matrix", "rates", "gravity"):
            out.append(f"  * {g.replace('_', ' ')}: " + ("; ".join(res[g]) or "none"))
    if "consequences" in result:
        out += [""] + _consequences_markdown(result["consequences"])
    out += ["", "## Structural checks on the printed coefficients", ""]
    for name, ok in sorted(result["structural"].items()):
        out.append(f"* {name}: {'pass' if ok else 'FAIL'}")
    out += ["", "## Items", ""]
    for rid in result["order"]:
        r = result["items"][rid]
        where = f"eq. {r['label']}" if r["label"] else "unnumbered"
        out += [f"### `{rid}` ({where}, {r['name']}, line {r['line']})", "",
                f"* model: {r['model']}, kind: {r['kind']}, OCR: {r['ocr']}",
                f"* printed: {_code(r['printed'])}",
                f"* derived: {_code(r['derived'] or '')}"]
        if r["printed_only"] or r["derived_only"]:
            out.append("* difference (terms only one side has): printed only "
                       + (", ".join(_code(t) for t in r["printed_only"]) or "-")
                       + "; derived only " + (", ".join(_code(t) for t in r["derived_only"]) or "-"))
        out.append(f"* **verdict: {r['verdict']}** (independent auditor: {r['expected_verdict']})")
        if r["placement"]:
            out.append("* placement: " + "; ".join(r["placement"]))
        if r["propagation"]:
            out.append("* propagation: inherited by " + ", ".join(f"`{p}`" for p in r["propagation"]))
        out += [f"* note: {r['reason']}", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    """Command-line entry point."""
    parser = ArgumentParser(prog="beetleleg_gen.audit", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="out/audit", help="output folder (default out/audit)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    folder = OutputFolder(args.out, tool="beetleleg_gen.audit")   # checks --out before the (slow) audit
    with folder:
        from beetleleg_gen.derive.audit import run_audit
        result = run_audit()
        result["consequences"] = consequences()
        folder.write_text("audit.md", render_markdown(result))
        folder.write_text("audit.json", json_text(result))
        target = folder.commit({"tool": "beetleleg_gen.audit"})
    dt = time.perf_counter() - t0
    print(f"audit: wrote {target}/ (audit.md, audit.json) in {dt:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("beetleleg_gen.audit", main))

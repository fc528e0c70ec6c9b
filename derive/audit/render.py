"""The audit as files: ``audit.md`` for a reader holding the thesis, ``audit.json`` for programs.

``audit.md``: counts by verdict, the mass-placement finding, the consequences
in numbers (when computed), the structural checks, then one section per
printed item. ``audit.json``: the same content (sorted keys, no timestamps).
:data:`OUTPUTS` names each file and the function that renders it.

Examples
--------
>>> md = render_markdown({"items": {}, "order": [], "counts": {}, "expected_counts": {},
...     "disagreements": [], "placement": {}, "structural": {}})
>>> md.startswith("# Audit of the thesis"), "| slip | 0 | 0 |" in md
(True, True)
>>> sorted(OUTPUTS)
['audit.json', 'audit.md']
"""

from __future__ import annotations

from beetleleg_gen.derive.audit.consequences import QUANTITIES
from beetleleg_gen.derive.audit.verdicts import VERDICTS
from beetleleg_gen.output import json_text

__all__ = ["OUTPUTS", "render_consequences", "render_markdown"]


def _code(text: str) -> str:
    return f"`{text}`" if text else "-"


def render_consequences(cons: dict) -> list[str]:
    """The "Consequences in numbers" section (lines) of :func:`~.consequences.consequences`."""
    out = ["## Consequences in numbers", "",
           "The printed three-link coefficients a1..c10, taken literally, are the derivation with the "
           "tibia's mass at the end of link 1 in K and at its centre in P (spec "
           "`derive/models/three_link_printed.toml`). Every row of Tables 7.1-7.3 run with the "
           f"derived (text) model and with the printed coefficients, RK4 h = {cons['step_ms']} ms; "
           "differences are printed minus derived. Two-link: " + cons["two_link"] + ".", "",
           "| quantity | median abs. difference | worst abs. difference | median rel. | worst rel. |",
           "|---|---:|---:|---:|---:|"]
    for q, v in cons["summary"].items():
        rel = (f"{100 * v['median_rel']:.2f} % | {100 * v['worst_rel']:.2f} %" if "median_rel" in v else "- | -")
        out.append(f"| {q} | {v['median_abs']:.4g} | {v['worst_abs']:.4g} | {rel} |")
    out += ["", "| table | set | x, y (mm) | T2 | time_ms (text → printed) | xtravel_mm | ytravel_mm |",
            "|---|---:|---|---:|---|---|---|"]
    for r in cons["rows"]:
        cells = [f"{r[q]:.3f} → {r[q + '_printed']:.3f}" for q in QUANTITIES]
        out.append(f"| {r['table']} | {r['set']} | ({r['x_mm']:g}, {r['y_mm']:g}) | {r['T2']:g}"
                   + (f", t_f {r['t_f']:g}" if r['table'] == '7.3' else "") + " | " + " | ".join(cells) + " |")
    return out + [""]


def _summary_sections(result: dict) -> list[str]:
    """Title, counts by verdict, disagreements and the mass-placement finding."""
    out = ["# Audit of the thesis's printed algebra", "",
           "Mallysetty (1992), chapters 4, 5 and appendix A, as transcribed in "
           "`derive/thesis/printed.toml`, against the project's derivation "
           "(`derive.chain`, `derive.equations`). `line` is the line in "
           "`shared/thesis/thesis.txt`. Engine: `derive/audit/`.", "",
           "## Counts by verdict", "",
           "| verdict | engine | independent auditor | meaning |", "|---|---:|---:|---|"]
    for v, text in VERDICTS.items():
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
    return out


def _item_section(rid: str, r: dict) -> list[str]:
    where = f"eq. {r['label']}" if r["label"] else "unnumbered"
    out = [f"### `{rid}` ({where}, {r['name']}, line {r['line']})", "",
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
    return out + [f"* note: {r['reason']}", ""]


def render_markdown(result: dict) -> str:
    """The audit as Markdown.

    Parameters
    ----------
    result : dict
        As returned by :func:`~.engine.run_audit`, optionally with
        ``consequences`` (:func:`~.consequences.consequences`).

    Returns
    -------
    str
    """
    out = _summary_sections(result)
    if "consequences" in result:
        out += [""] + render_consequences(result["consequences"])
    out += ["", "## Structural checks on the printed coefficients", ""]
    for name, ok in sorted(result["structural"].items()):
        out.append(f"* {name}: {'pass' if ok else 'FAIL'}")
    out += ["", "## Items", ""]
    for rid in result["order"]:
        out += _item_section(rid, result["items"][rid])
    return "\n".join(out)


#: file name -> renderer of the full result, in the order written
OUTPUTS = {"audit.md": render_markdown, "audit.json": json_text}

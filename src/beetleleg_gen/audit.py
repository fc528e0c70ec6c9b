"""``python -m beetleleg_gen.audit``: the thesis's printed algebra against our derivation.

Writes ``audit.md`` (for a reader holding the thesis: counts by verdict, the
mass-placement finding, the structural checks, then one section per printed
item) and ``audit.json`` (the same content; sorted keys, no timestamps) into
``--out`` (default ``out/audit``), atomically (:class:`~beetleleg_gen.output.OutputFolder`).
The engine is :mod:`derive.audit`.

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

__all__ = ["main", "render_markdown"]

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
    folder = OutputFolder(args.out)          # checks --out before the (slow) audit
    with folder:
        from derive.audit import run_audit
        result = run_audit()
        folder.write_text("audit.md", render_markdown(result))
        folder.write_text("audit.json", json_text(result))
        target = folder.commit({"tool": "beetleleg_gen.audit"})
    dt = time.perf_counter() - t0
    print(f"audit: wrote {target}/ (audit.md, audit.json) in {dt:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli("beetleleg_gen.audit", main))

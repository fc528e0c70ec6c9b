"""``python -m beetleleg_gen.forensics``: the search and its report, or any case under a named hypothesis.

``--out DIR [--budget N]`` writes ``DIR/forensics.md`` and ``DIR/forensics.json`` (default
``out/forensics``); ``--hypothesis NAME --case MODEL,X_MM,Y_MM,T2[,T_F]`` (repeatable) prints what that
hypothesis gives for each case, as JSON, without the search (``NAME`` as the report prints it, ``text``,
or ``best``: the search's best, found first).
"""

from __future__ import annotations

import math
import time

from beetleleg_gen.cli import ArgumentParser
from beetleleg_gen.errors import InputError
from beetleleg_gen.forensics import runtime
from beetleleg_gen.forensics.emulation import evaluate
from beetleleg_gen.forensics.hypotheses import Hypothesis
from beetleleg_gen.forensics.matching import COLUMNS, rounded
from beetleleg_gen.forensics.report import json_result, render_markdown
from beetleleg_gen.forensics.search import DEFAULT_BUDGET
from beetleleg_gen.forensics.study import run
from beetleleg_gen.output import OutputFolder, json_text
from beetleleg_gen.progress import Progress, wanted
from beetleleg_gen.thesis_data import ThesisRow

__all__ = ["parse_case", "run_cases", "main"]

#: the command's one-line description (``--help``)
DESCRIPTION = "Forensic reproduction: which implementation choices produced the thesis's tables?"
def parse_case(text: str) -> ThesisRow:
    """The case ``text`` as a row: ``two-link,6,8,1450`` or ``three-link,6,8,1400,40``.

    Model, x and y (mm), T2 and, for the three-link model, t_f (dyne*cm; default the spec's).

    Raises
    ------
    InputError
        For a malformed case, a value that is not a number, or t_f given to the two-link model.
    """
    parts = [p.strip() for p in text.split(",")]
    if not parts or parts[0] not in ("two-link", "three-link") or len(parts) not in (4, 5):
        raise InputError(f"--case {text!r} must be MODEL,X_MM,Y_MM,T2[,T_F] with MODEL two-link or three-link")
    model = parts[0]
    if model == "two-link" and len(parts) == 5:
        raise InputError(f"--case {text!r}: the two-link model has no friction joint (give no T_F)")
    try:
        vals = [float(v) for v in parts[1:]]
    except ValueError:
        raise InputError(f"--case {text!r}: X_MM, Y_MM, T2 and T_F must be numbers") from None
    x, y, T2 = (runtime.check_finite(n, v) for n, v in zip(("x_mm", "y_mm", "T2"), vals[:3]))
    tf = None
    if model == "three-link":
        tf = runtime.check_finite("t_f", vals[3], nonnegative=True, allow_inf=True) if len(vals) == 4 else \
            runtime.friction_default("three-link")
    return ThesisRow(table="case", set=0, model=model, x_mm=x, y_mm=y, T2=T2, t_f=tf, time_ms=None,
                     xtravel_mm=None, ytravel_mm=None, held_out=False, doubtful=False, line=0, note=None)


def run_cases(hyp: Hypothesis, cases) -> list[dict]:
    """``hyp`` on ad-hoc cases (:func:`parse_case` rows): one dict per case, in order.

    Raises
    ------
    InputError
        For a case whose body position has no starting pose.
    """
    cases = list(cases)
    if hyp.problem():
        raise InputError(hyp.problem())
    for r in cases:                      # a clear error for a start with no pose, before any run
        opts = hyp.run_options(r.model)
        runtime.check_start(hyp.model_name(r.model), r.x_mm, r.y_mm, opts["params"], opts["event_mode"],
                            opts["limits_deg"])
    res = evaluate(hyp, cases)
    for r, g in zip(cases, res):
        if not all(math.isfinite(g[c]) for c in COLUMNS):
            raise InputError(f"case {r.model} ({r.x_mm:g}, {r.y_mm:g}) mm, T2 = {r.T2:g} gave no result under "
                             f"{hyp.name}")
    return [{"model": r.model, "x_mm": r.x_mm, "y_mm": r.y_mm, "T2": r.T2, "t_f": r.t_f, "hypothesis": hyp.name,
             **{c: rounded(g[c]) for c in COLUMNS}} for r, g in zip(cases, res)]


def main(argv=None) -> int:
    """Command-line entry point: the search and its report, or ``--case`` runs under ``--hypothesis``."""
    parser = ArgumentParser(prog="beetleleg_gen.forensics", description=DESCRIPTION)
    parser.add_argument("--out", default="out/forensics", help="output folder (default out/forensics)")
    parser.add_argument("--budget", type=int, default=DEFAULT_BUDGET,
                        help=f"most hypotheses searched (default {DEFAULT_BUDGET})")
    parser.add_argument("--case", action="append", default=[], metavar="MODEL,X_MM,Y_MM,T2[,T_F]",
                        help="run this case under --hypothesis and print JSON instead of searching "
                             "(e.g. three-link,8,8,1500,40); repeatable")
    parser.add_argument("--hypothesis", metavar="NAME",
                        help="for --case: a hypothesis as the report names it (quoted), 'text', or 'best' "
                             "(run the search first)")
    parser.add_argument("--progress", action="store_true",
                        help="show progress bars (rate, time left) even when stderr is not a terminal")
    args = parser.parse_args(argv)
    progress = Progress(wanted(args.progress), unit="hypothesis")
    if args.budget < 1:
        raise InputError(f"--budget = {args.budget} must be >= 1")
    if args.case or args.hypothesis is not None:
        if not args.case or args.hypothesis is None:
            raise InputError("--case and --hypothesis go together: give both, e.g. --hypothesis best "
                             "--case two-link,6,8,1450")
        cases = [parse_case(c) for c in args.case]
        hyp = run(args.budget, progress)["best_hyp"] if args.hypothesis.strip() == "best" else Hypothesis.parse(args.hypothesis)
        print(json_text(run_cases(hyp, cases)), end="")
        return 0
    t0 = time.perf_counter()
    folder = OutputFolder(args.out, tool="beetleleg_gen.forensics")
    with folder:
        result = run(args.budget, progress)
        folder.write_text("forensics.md", render_markdown(result))
        folder.write_text("forensics.json", json_text(json_result(result)))
        target = folder.commit({"tool": "beetleleg_gen.forensics"})
    dt = time.perf_counter() - t0
    print(f"forensics: wrote {target}/ (forensics.md, forensics.json), {result['searched']} hypotheses, "
          f"best: {result['best']['name']} in {dt:.1f} s")
    return 0

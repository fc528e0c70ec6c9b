"""The whole forensic study, step by step: search, refine, test, fit, state the findings.

:func:`run` returns the JSON-ready result the report renders (:mod:`beetleleg_gen.forensics.report`):
the grid search; the measurement options tried around its best and on its top 10; the best
hypothesis's neighbourhood, rows and predictions; the held-out validation; the split-half check; the
two fits; the findings.
"""

from __future__ import annotations

from beetleleg_gen.forensics.blind import blind_validation
from beetleleg_gen.forensics.emulation import evaluate
from beetleleg_gen.forensics.fits import output_length_profile, theta2_limit_profile
from beetleleg_gen.forensics.hypotheses import BASELINE, Hypothesis
from beetleleg_gen.forensics.matching import published_rows
from beetleleg_gen.forensics.report import findings
from beetleleg_gen.progress import Progress
from beetleleg_gen.forensics.search import (DEFAULT_BUDGET, ascend, best_per_table, compared_rows,
                                            measurement_variants, neighbourhood, prediction_spread, predictions,
                                            rank_key, score, search, split_half_check, validation)

__all__ = ["run"]


def _with_measurements(ranked: list[dict]) -> tuple[list[dict], int, Hypothesis, dict]:
    """The grid's ranking joined by the measurement options outside the grid.

    Coordinate ascent from the grid's best (:func:`ascend`) and every measurement combination on the
    grid's top 10 (:func:`measurement_variants`) join the ranking, each hypothesis once. Returns the
    ranking, how many joined, the best hypothesis and its neighbourhood.
    """
    best_hyp, nb = ascend(ranked[0]["hypothesis"])
    extra = measurement_variants(ranked) + [score(best_hyp) | {"hypothesis": best_hyp}]   # the ascent's result too
    seen_names = {s["name"] for s in ranked}
    extra = [e for e in extra if e["name"] not in seen_names and not seen_names.add(e["name"])]
    ranked = sorted(ranked + extra, key=rank_key)
    if ranked[0]["hypothesis"] != best_hyp:                            # a combination beat the ascent
        best_hyp = ranked[0]["hypothesis"]
        nb = neighbourhood(best_hyp)
    return ranked, len(extra), best_hyp, nb


def _bar(best: dict, detail: list[dict]) -> dict:
    """The issue's bar for the best hypothesis: ``{criterion: "what it gives -> met / not met"}``."""
    t61 = [d for d in detail if d["table"] == "6.1"]
    t71 = [d for d in detail if d["table"] == "7.1"]
    worst61 = max(abs(d["time_ms"] - d["thesis_time_ms"]) for d in t61)
    return {
        "Table 7.1 time to the printed digit (>= 29 of 30)":
            f"{sum(d['time_ms_match'] for d in t71)} of {len(t71)} -> "
            + ("met" if sum(d["time_ms_match"] for d in t71) >= 29 else "not met"),
        "Table 6.1 time within 0.2 ms in every row":
            f"worst {worst61:.3f} ms -> " + ("met" if worst61 <= 0.2 + 1e-9 else "not met"),
        "xtravel median error < 0.5 % in both tables":
            f"6.1 {best['tables']['6.1']['xtravel_mm']['median_rel_pct']:.2f} %, 7.1 "
            f"{best['tables']['7.1']['xtravel_mm']['median_rel_pct']:.2f} % -> "
            + ("met" if max(best["tables"][t]["xtravel_mm"]["median_rel_pct"] for t in ("6.1", "7.1")) < 0.5
               else "not met"),
    }


def _ranking_json(ranked: list[dict]) -> list[dict]:
    """The ranking without the Hypothesis objects, each with its rationale and choices."""
    return [{k: v for k, v in s.items() if k != "hypothesis"} | {"rationale": s["hypothesis"].rationale,
            "choices": {k: v for k, v in s["hypothesis"].choices}} for s in ranked]


def run(budget: int = DEFAULT_BUDGET, progress=None) -> dict:
    """The whole forensic search; a JSON-ready dict (plus ``best_hyp``, the best :class:`Hypothesis`).

    Parameters
    ----------
    budget : int
        Most hypotheses the grid searches (:func:`~beetleleg_gen.forensics.search.grid`).
    progress : Progress, optional
        Bars on stderr (:class:`beetleleg_gen.progress.Progress`): the grid search, then the steps after it.
    """
    progress = progress or Progress(False)
    found = search(budget, progress=progress.task("forensics: grid search"))
    step = progress.task("forensics: refine, test, fit", unit="step")
    steps = 6

    def done(k):
        if step is not None:
            step(k, steps)
    ranked, n_extra, best_hyp, nb = _with_measurements(found["ranked"])
    done(1)
    best = score(best_hyp)
    rows = published_rows()
    detail = compared_rows(rows, evaluate(best_hyp, rows))
    result = {
        "searched": found["searched"], "searched_extra": n_extra, "max_changed": found["max_changed"],
        "budget": budget, "rows": len(rows), "ranked": _ranking_json(ranked),
        "best": best | {"rationale": best_hyp.rationale, "choices": dict(best_hyp.choices)},
        "best_options": [{"prop": o.prop, "label": o.label, "rationale": o.rationale} for o in best_hyp.changed],
        "neighbourhood": nb, "text_score": score(BASELINE), "text_rank": [s["name"] for s in ranked].index("text") + 1,
        "best_per_table": best_per_table(ranked), "bar": _bar(best, detail), "rows_detail": detail,
        "predictions": predictions(best_hyp), "prediction_spread": prediction_spread(ranked),
        "validation": validation(best_hyp), "best_hyp": best_hyp,
    }
    result["blind"] = blind_validation(result["predictions"])
    done(3)
    result["split_half"] = split_half_check(best_hyp)
    done(4)
    result["output_length"] = output_length_profile(best_hyp)
    done(5)
    result["theta2_limit"] = theta2_limit_profile(best_hyp)
    result["findings"] = findings(result)
    done(6)
    return result

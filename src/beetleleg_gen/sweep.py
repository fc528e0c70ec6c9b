"""``python -m beetleleg_gen.sweep``: sweeps, torque tuning and the thesis's tables and figures.

Two ways to run it:

*The thesis study* (no grid options): both models; every row of the thesis's
Tables 6.1, 7.1, 7.2 and 7.3 (the 9 positions of ch. 2, the 8 extra positions
of Table 7.2 for the three-link model, the torques the tables list, the
friction series of Table 7.3); the zero-ytravel torque tuned at every
position; fine T2 curves for Figures 6.1-6.6 and 7.2-7.7; the summary grids
of Tables 6.2-6.4 and 7.4-7.6; a Markdown report putting every thesis row
beside ours with the differences.

*A custom sweep*: ``--x-mm`` and ``--y-mm`` grids with ``--torque`` values
and/or ``--tune``, for any models and friction torques; with ``--tune`` over a
fine grid, heat maps of xtravel, tuned T2 and unit-T2.

All runs go through the compiled batch and tuning kernels (parallel over
cores); results do not depend on the thread count. The output folder is
written atomically, ``manifest.json`` last; the same inputs give the same
bytes. Wall time and runs per second are printed, not written to files.

Examples
--------
>>> parse_values("--x-mm", "4:14:2")
array([ 4.,  6.,  8., 10., 12., 14.])
>>> parse_values("--torque", "1400,1300")
array([1300., 1400.])
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
import time
from dataclasses import dataclass

import numpy as np

from beetleleg_gen import plots, report
from beetleleg_gen.batch import max_threads, run_batch, set_threads
from beetleleg_gen.cli import ArgumentParser, run_cli
from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import check_finite, get_model, model_names
from beetleleg_gen.output import OutputFolder, csv_text, json_text
from beetleleg_gen.settings import DEFAULT_STEP_MS, DEFAULT_T_MAX_MS, RunSettings
from beetleleg_gen.simulate import simulate, write_trajectory_csv
from beetleleg_gen.thesis_data import load_rows
from beetleleg_gen.tune import SOLVED, TuneSettings, tune

__all__ = ["parse_values", "parse_models", "thesis_study", "custom_sweep", "warm_up", "build_parser", "main",
           "FORMATS", "RUN_COLUMNS", "TUNED_COLUMNS"]

PROG = "python -m beetleleg_gen.sweep"
DEFAULT_OUT = "out/sweep"
FORMATS = ("csv", "md", "png", "json")
#: most values one grid option may expand to, and most cases per sweep
MAX_VALUES = 100_000
MAX_CASES = 2_000_000

#: columns of every per-run CSV (a thesis table or a torque sweep)
RUN_COLUMNS = ["table", "set", "model", "x_mm", "y_mm", "T2", "t_f", "time_ms", "xtravel_mm", "ytravel_mm",
               "stop_reason", "start_status", "steps", "hold_torque_end"]
THESIS_COLUMNS = ["thesis_time_ms", "thesis_xtravel_mm", "thesis_ytravel_mm", "diff_time_ms", "diff_xtravel_mm",
                  "diff_ytravel_mm", "rel_diff_time_pct", "rel_diff_xtravel_pct", "held_out", "doubtful",
                  "thesis_line", "thesis_note"]
#: columns of the tuned-torque CSV
TUNED_COLUMNS = ["table", "set", "model", "x_mm", "y_mm", "T2", "t_f", "time_ms", "xtravel_mm", "ytravel_mm",
                 "stop_reason", "status", "unit_T2", "T2_lo", "T2_hi", "ytravel_lo_mm", "ytravel_hi_mm",
                 "reason_lo", "reason_hi", "T2_closest", "ytravel_closest_mm", "T2_stops_at_start", "runs",
                 "iterations", "scan_reason_changes", "hold_torque_end"]
BRACKET_COLUMNS = ["thesis_table", "thesis_T2_lo", "thesis_ytravel_lo_mm", "thesis_T2_hi", "thesis_ytravel_hi_mm",
                   "thesis_T2_interp", "diff_T2_vs_thesis_interp", "in_thesis_bracket", "thesis_closest_T2",
                   "thesis_closest_ytravel_mm", "thesis_held_out", "thesis_doubtful"]
CURVE_COLUMNS = ["table", "set", "model", "x_mm", "y_mm", "T2", "t_f", "time_ms", "xtravel_mm", "ytravel_mm",
                 "stop_reason", "figures"]
#: the thesis's figures: (model, (x, y) mm) -> {quantity: figure number}
FIGURES = {
    ("two-link", (6.0, 8.0)): {"time_ms": "6.1", "xtravel_mm": "6.3", "ytravel_mm": "6.5"},
    ("two-link", (10.0, 8.0)): {"time_ms": "6.2", "xtravel_mm": "6.4", "ytravel_mm": "6.6"},
    ("three-link", (6.0, 8.0)): {"time_ms": "7.2", "xtravel_mm": "7.4", "ytravel_mm": "7.6"},
    ("three-link", (10.0, 8.0)): {"time_ms": "7.3", "xtravel_mm": "7.5", "ytravel_mm": "7.7"},
}
FIGURE_TITLES = {"time_ms": "Time of travel vs T2", "xtravel_mm": "Xtravel vs T2", "ytravel_mm": "Ytravel vs T2"}
TABLES_OF_MODEL = {"two-link": ("6.1",), "three-link": ("7.1", "7.2", "7.3")}
TUNE_TABLES = {"two-link": ("6.1",), "three-link": ("7.1", "7.2")}


# -- command-line values ---------------------------------------------------------

def _number(name: str, text: str, whole: str) -> float:
    t = text.strip()
    if not t:
        raise InputError(f"{name} = {whole!r} has an empty item: give numbers like 6,10,14 or START:STOP:STEP")
    try:
        return float(t)
    except ValueError:
        raise InputError(f"{name} = {whole!r}: {t!r} is not a number") from None


def parse_values(name: str, text: str, *, nonnegative: bool = False, allow_inf: bool = False) -> np.ndarray:
    """Values of a grid option: a list ``6,10,14`` or an inclusive range ``START:STOP:STEP``.

    Returns the values sorted, each once.

    Raises
    ------
    InputError
        Empty, reversed range, step <= 0, NaN or inf (unless ``allow_inf``), negative
        (with ``nonnegative``) or more than :data:`MAX_VALUES` values; the message
        names the option, the value and what is allowed.
    """
    whole = text
    if not text.strip():
        raise InputError(f"{name} is empty: give a list like 6,10,14 or an inclusive range START:STOP:STEP")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(f"{name} = {whole!r}: a range is START:STOP:STEP (inclusive), e.g. 4:14:1")
        start, stop, step = (_number(name, p, whole) for p in parts)
        for v in (start, stop, step):
            if not math.isfinite(v):
                raise InputError(f"{name} = {whole!r}: range bounds and step must be finite numbers")
        if not step > 0:
            raise InputError(f"{name} = {whole!r}: step {step:g} must be > 0")
        if stop < start:
            raise InputError(f"{name} = {whole!r} is reversed: START {start:g} must be <= STOP {stop:g}")
        n = int(math.floor((stop - start) / step + 1e-9))
        if n + 1 > MAX_VALUES:
            raise InputError(f"{name} = {whole!r} gives {n + 1} values; at most {MAX_VALUES} allowed")
        vals = np.round(start + step * np.arange(n + 1, dtype=float), 12)
    else:
        vals = np.array([_number(name, p, whole) for p in text.split(",")], dtype=float)
    for v in vals:
        if math.isnan(v):
            raise InputError(f"{name} = {whole!r}: nan is not allowed, give finite numbers")
        if math.isinf(v) and not (allow_inf and v > 0):
            raise InputError(f"{name} = {whole!r}: {v} is not allowed, give finite numbers")
        if nonnegative and v < 0:
            raise InputError(f"{name} = {whole!r}: {v:g} is negative; allowed: values >= 0")
    vals = np.unique(vals + 0.0)  # + 0.0: -0.0 -> 0.0
    if len(vals) > MAX_VALUES:
        raise InputError(f"{name} = {whole!r} gives {len(vals)} values; at most {MAX_VALUES} allowed")
    return vals


def parse_models(values: list[str] | None) -> list[str]:
    """Model names from repeated/comma-separated ``--model`` values (default: all), in a fixed order."""
    names = model_names(include_variants=True)
    if not values:
        return sorted(model_names(), key=_model_order)
    chosen = []
    for v in values:
        for name in v.split(","):
            name = name.strip()
            if name not in names:
                raise InputError(f"--model {name!r} is not a model; allowed: {', '.join(names)}")
            if name not in chosen:
                chosen.append(name)
    return sorted(chosen, key=_model_order)


def _model_order(name: str):
    return (get_model(name).n, name)


def parse_formats(text: str) -> tuple[str, ...]:
    """``--format`` value: a comma list of csv, md, png, json."""
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise InputError(f"--format is empty; allowed: {','.join(FORMATS)}")
    for t in items:
        if t not in FORMATS:
            raise InputError(f"--format {t!r} is not a format; allowed: {', '.join(FORMATS)}")
    return tuple(f for f in FORMATS if f in items)


def parse_range(name: str, text: str) -> tuple[float, float]:
    """``LO:HI`` (dyne*cm), LO < HI, both finite."""
    parts = text.split(":")
    if len(parts) != 2:
        raise InputError(f"{name} = {text!r}: give LO:HI, e.g. 100:4000 (dyne*cm)")
    lo, hi = (_number(name, p, text) for p in parts)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"{name} = {text!r}: LO and HI must be finite numbers")
    if not hi > lo:
        raise InputError(f"{name} = {text!r} is reversed or empty: LO must be < HI")
    return lo, hi


# -- progress ----------------------------------------------------------------------

class Progress:
    """A one-line progress bar on stderr (only when enabled)."""

    def __init__(self, enabled: bool, stream=None):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self._last = -1

    def task(self, label: str):
        """A ``progress(done, total)`` callback for one task, or None when disabled."""
        if not self.enabled:
            return None

        def update(done: int, total: int):
            frac = 1.0 if total == 0 else done / total
            width = 30
            fill = int(round(frac * width))
            self.stream.write(f"\r{label:<28s} [{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}% "
                              f"{done}/{total}")
            if done >= total:
                self.stream.write("\n")
            self.stream.flush()
        return update


@dataclass
class Counter:
    """Runs made, for the runs-per-second line."""

    runs: int = 0


# -- pieces of a study -------------------------------------------------------------

def _run_rows(res, table: str, sets, extra=None) -> list[dict]:
    rows = []
    reasons = res.stop_reasons
    locked = res.mode == "locked"
    for i in range(len(res)):
        row = {"table": table, "set": sets[i], "model": res.model, "x_mm": float(res.x_mm[i]),
               "y_mm": float(res.y_mm[i]), "T2": float(res.T2[i]),
               "t_f": float(res.t_f[i]) if locked else None,
               "time_ms": float(res.time_ms[i]), "xtravel_mm": float(res.xtravel_mm[i]),
               "ytravel_mm": float(res.ytravel_mm[i]), "stop_reason": reasons[i],
               "start_status": res.start_status[i], "steps": int(res.steps[i]) if res.steps[i] >= 0 else None,
               "hold_torque_end": float(res.hold_torque_end[i]) if locked else None}
        if extra:
            row.update(extra[i])
        rows.append(row)
    return rows


def _tuned_rows(res, table: str, sets) -> list[dict]:
    rows = []
    locked = res.mode == "locked"
    for i in range(len(res)):
        st = res.status[i]
        T2 = float(res.T2[i])
        xt = float(res.xtravel_mm[i])
        row = {"table": table, "set": sets[i], "model": res.model, "x_mm": float(res.x_mm[i]),
               "y_mm": float(res.y_mm[i]), "T2": T2, "t_f": float(res.t_f[i]) if locked else None,
               "time_ms": float(res.time_ms[i]), "xtravel_mm": xt, "ytravel_mm": float(res.ytravel_mm[i]),
               "stop_reason": res.stop_reasons[i], "status": st,
               "unit_T2": T2 / xt if st in SOLVED and xt > 0 else math.nan,
               "hold_torque_end": float(res.hold_torque_end[i]) if locked and st in SOLVED else None}
        for k in ("T2_lo", "T2_hi", "ytravel_lo_mm", "ytravel_hi_mm", "T2_closest", "ytravel_closest_mm",
                  "T2_stops_at_start"):
            row[k] = float(getattr(res, k)[i])
        for k in ("reason_lo", "reason_hi"):
            row[k] = getattr(res, k)[i]
        for k in ("runs", "iterations", "scan_reason_changes"):
            v = int(getattr(res, k)[i])
            row[k] = v if v >= 0 else None
        rows.append(row)
    return rows


def _tune_runs(res) -> int:
    return int(res.runs[res.runs > 0].sum())


def thesis_tables(models, step_ms, t_max_ms, progress: Progress, count: Counter) -> dict:
    """Every row of the thesis's tables of ``models``, run: ``{table: [row dicts]}`` with comparisons."""
    out = {}
    for model in models:
        for table in TABLES_OF_MODEL[model]:
            trows = load_rows(table)
            res = run_batch(model, [r.x_mm for r in trows], [r.y_mm for r in trows], [r.T2 for r in trows],
                            [r.t_f for r in trows] if get_model(model).friction_joint >= 0 else None,
                            step_ms=step_ms, t_max_ms=t_max_ms, progress=progress.task(f"Table {table} runs"))
            count.runs += int(res.ran.sum())
            ours = _run_rows(res, table, [r.set for r in trows])
            out[table] = [report.compare_row(tr, {k: v for k, v in o.items() if k not in (
                "table", "set", "model", "x_mm", "y_mm", "T2", "t_f")}) for tr, o in zip(trows, ours)]
    return out


def thesis_tuned(models, settings, step_ms, t_max_ms, progress: Progress, count: Counter) -> list[dict]:
    """Zero-ytravel torque at every thesis position, with the thesis's bracketing rows beside it."""
    rows = []
    for model in models:
        pos = []
        for table in TUNE_TABLES[model]:
            seen = set()
            for r in load_rows(table):
                if (r.x_mm, r.y_mm) not in seen:
                    seen.add((r.x_mm, r.y_mm))
                    pos.append((table, r.set, r.x_mm, r.y_mm))
        res = tune(model, [p[2] for p in pos], [p[3] for p in pos], settings=settings, step_ms=step_ms,
                   t_max_ms=t_max_ms, progress=progress.task(f"tune {model}"))
        count.runs += _tune_runs(res)
        trs = _tuned_rows(res, "tuned", [p[1] for p in pos])
        for (table, set_, x, y), row in zip(pos, trs):
            b = report.thesis_bracket([r for r in load_rows(table) if r.set == set_])
            held_out = all(r.held_out for r in load_rows(table) if r.set == set_)
            doubtful = any(r.doubtful for r in load_rows(table) if r.set == set_)
            row.update({
                "thesis_table": table,
                "thesis_T2_lo": b["T2_lo"], "thesis_ytravel_lo_mm": b["ytravel_lo"],
                "thesis_T2_hi": b["T2_hi"], "thesis_ytravel_hi_mm": b["ytravel_hi"],
                "thesis_T2_interp": b["T2_interp"],
                "diff_T2_vs_thesis_interp": (row["T2"] - b["T2_interp"]) if b["T2_interp"] is not None
                and row["status"] in SOLVED else None,
                "in_thesis_bracket": (b["T2_lo"] <= row["T2"] <= b["T2_hi"]) if b["T2_lo"] is not None
                and row["status"] in SOLVED else None,
                "thesis_closest_T2": b["closest_T2"], "thesis_closest_ytravel_mm": b["closest_ytravel"],
                "thesis_held_out": held_out, "thesis_doubtful": doubtful,
            })
            rows.append(row)
    return rows


def thesis_curves(models, tuned, step_ms, t_max_ms, n_points, count: Counter) -> list[dict]:
    """Fine T2 curves at the figures' positions; one dict per (model, position)."""
    curves = []
    for (model, (x, y)), figs in FIGURES.items():
        if model not in models:
            continue
        table = TABLES_OF_MODEL[model][0]
        trows = [r for r in load_rows(table) if (r.x_mm, r.y_mm) == (x, y)]
        lo = max(0.0, min(r.T2 for r in trows) - 200.0)
        hi = max(r.T2 for r in trows) + 200.0
        T2 = np.round(np.linspace(lo, hi, n_points), 9)
        res = run_batch(model, x, y, T2, None, step_ms=step_ms, t_max_ms=t_max_ms)
        count.runs += int(res.ran.sum())
        tuned_T2 = next((r["T2"] for r in tuned if r["model"] == model and (r["x_mm"], r["y_mm"]) == (x, y)),
                        math.nan)
        rows = _run_rows(res, "curve", [trows[0].set] * len(T2),
                         [{"figures": ",".join(figs.values())}] * len(T2))
        curves.append({"model": model, "x_mm": x, "y_mm": y, "set": trows[0].set, "figures": figs, "rows": rows,
                       "thesis": trows, "tuned_T2": tuned_T2})
    return curves


def friction_series(step_ms, t_max_ms, n_points, count: Counter) -> dict:
    """Table 7.3 as a curve: (6, 8) mm, T2 = 1400, t_f from 0 to 100 (and inf: never slips)."""
    rows7 = load_rows("7.3")
    x, y, T2 = rows7[0].x_mm, rows7[0].y_mm, rows7[0].T2
    tf = np.append(np.round(np.linspace(0.0, 100.0, n_points), 9), math.inf)
    res = run_batch("three-link", x, y, T2, tf, step_ms=step_ms, t_max_ms=t_max_ms)
    count.runs += int(res.ran.sum())
    return {"x_mm": x, "y_mm": y, "T2": T2, "rows": _run_rows(res, "friction_series", [1] * len(tf)),
            "thesis": rows7}


def trajectory_run(model, x, y, T2, step_ms, t_max_ms, count: Counter):
    """One run with its trajectory, and the leg's joint positions (mm) at start and end."""
    r = simulate(model, x, y, T2, step_ms=step_ms, t_max_ms=t_max_ms, trajectory=True)
    count.runs += 1
    m = get_model(model)
    p = m.params()
    jp = m.kernel("joint_positions")
    q0 = np.array([math.radians(a) for a in r.initial_angles_deg])
    q1 = np.array(r.final_state[: m.n])
    legs = [("at 0 ms", jp(q0, p) * 10.0), (f"at {r.time_ms:.1f} ms ({r.stop_reason})", jp(q1, p) * 10.0)]
    return r, legs


# -- the two kinds of study --------------------------------------------------------

def thesis_study(models, *, step_ms, t_max_ms, settings, quick, progress: Progress, count: Counter) -> dict:
    """Everything the thesis shows, reproduced: tables, tuned torques, grids, curves, friction series."""
    tables = thesis_tables(models, step_ms, t_max_ms, progress, count)
    tuned = thesis_tuned(models, settings, step_ms, t_max_ms, progress, count)
    curves = thesis_curves(models, tuned, step_ms, t_max_ms, 17 if quick else 161, count)
    fseries = friction_series(step_ms, t_max_ms, 11 if quick else 101, count) if "three-link" in models else None
    trajs = []
    for model in models:
        r0 = next(r for r in tuned if r["model"] == model and (r["x_mm"], r["y_mm"]) == (6.0, 8.0))
        T2 = r0["T2"] if r0["status"] in SOLVED else r0["T2_closest"]
        trajs.append((model, trajectory_run(model, 6.0, 8.0, T2, step_ms, t_max_ms, count)))
    table_rows = [r for t in tables.values() for r in t]
    return {"kind": "thesis", "models": models, "tables": tables, "tuned": tuned, "curves": curves,
            "friction": fseries, "trajectories": trajs,
            "agreement": report.agreement(table_rows),
            "agreement_no_doubtful": report.agreement(table_rows, skip_doubtful=True)}


def custom_sweep(models, xs, ys, torques, frictions, *, do_tune, settings, step_ms, t_max_ms, trajectory,
                 progress: Progress, count: Counter) -> dict:
    """Runs over positions x torques x frictions, and/or tuned T2 over positions x frictions."""
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    runs, tuned, maps = [], [], []
    for model in models:
        has_f = get_model(model).friction_joint >= 0
        fl = list(frictions) if (has_f and frictions is not None) else [None]
        if torques is not None:
            PX = np.repeat(X, len(torques) * len(fl))
            PY = np.repeat(Y, len(torques) * len(fl))
            PT = np.tile(np.repeat(torques, len(fl)), len(X))
            PF = np.tile(np.array(fl, dtype=float), len(X) * len(torques)) if fl != [None] else None
            res = run_batch(model, PX, PY, PT, PF, step_ms=step_ms, t_max_ms=t_max_ms,
                            progress=progress.task(f"runs {model}"))
            count.runs += int(res.ran.sum())
            sets = np.repeat(np.arange(1, len(X) + 1), len(torques) * len(fl))
            runs += _run_rows(res, "sweep", [int(s) for s in sets])
        if do_tune:
            PX = np.repeat(X, len(fl))
            PY = np.repeat(Y, len(fl))
            PF = np.tile(np.array(fl, dtype=float), len(X)) if fl != [None] else None
            res = tune(model, PX, PY, PF, settings=settings, step_ms=step_ms, t_max_ms=t_max_ms,
                       progress=progress.task(f"tune {model}"))
            count.runs += _tune_runs(res)
            rows = _tuned_rows(res, "tuned", [int(s) for s in np.repeat(np.arange(1, len(X) + 1), len(fl))])
            tuned += rows
            for f in fl:
                sel = [r for r in rows if (r["t_f"] == f if f is not None else True)]
                maps.append({"model": model, "t_f": f, "xs": list(xs), "ys": list(ys), "rows": sel})
    trajs = []
    if trajectory is not None:
        tx, ty, tT2 = trajectory
        for model in models:
            T2 = tT2
            if T2 is None:
                cand = [r for r in tuned if r["model"] == model and (r["x_mm"], r["y_mm"]) == (tx, ty)
                        and r["status"] in SOLVED]
                cand = cand or [r for r in runs if r["model"] == model and (r["x_mm"], r["y_mm"]) == (tx, ty)]
                if not cand:
                    raise InputError(f"--trajectory {tx:g},{ty:g}: no tuned or swept run of {model} there; "
                                     "give X,Y,T2")
                T2 = cand[0]["T2"]
            trajs.append((model, trajectory_run(model, tx, ty, T2, step_ms, t_max_ms, count)))
    return {"kind": "custom", "models": models, "xs": list(xs), "ys": list(ys),
            "torques": None if torques is None else list(torques),
            "frictions": None if frictions is None else list(frictions), "runs": runs, "tuned": tuned,
            "maps": maps, "trajectories": trajs}


# -- writing -------------------------------------------------------------------------

def _fig_name(num: str) -> str:
    return "fig_" + num.replace(".", "_") + ".png"


def _tf_tag(t_f) -> str:
    if t_f is None:
        return ""
    return "_tf" + ("inf" if math.isinf(t_f) else format(t_f, "g").replace(".", "p"))


def write_thesis(out: OutputFolder, study: dict, formats, settings: TuneSettings, meta: dict) -> None:
    """Write the thesis study's CSVs, figures, report and JSON into ``out``."""
    figs = []
    if "csv" in formats:
        for table, rows in study["tables"].items():
            out.write_text(f"table_{table.replace('.', '_')}.csv", csv_text(rows, RUN_COLUMNS + THESIS_COLUMNS))
        out.write_text("tuned.csv", csv_text(study["tuned"], TUNED_COLUMNS + BRACKET_COLUMNS))
        grid_rows = []
        for table, model, col, title, unit in report.GRID_TABLES:
            for r in study["tuned"]:
                if r["model"] == model:
                    grid_rows.append({"table": table, "quantity": col, "unit": unit, "model": model,
                                      "x_mm": r["x_mm"], "y_mm": r["y_mm"], "value": r[col], "status": r["status"]})
        out.write_text("summary_grids.csv", csv_text(grid_rows, ["table", "quantity", "unit", "model", "x_mm",
                                                                  "y_mm", "value", "status"]))
        out.write_text("curves.csv", csv_text([r for c in study["curves"] for r in c["rows"]], CURVE_COLUMNS))
        if study["friction"] is not None:
            out.write_text("friction_series.csv", csv_text(study["friction"]["rows"], RUN_COLUMNS))
        for model, (r, _) in study["trajectories"]:
            write_trajectory_csv(r, out.path(f"trajectory_{model}.csv"))
            out.adopt(f"trajectory_{model}.csv")
    if "png" in formats:
        for c in study["curves"]:
            T2 = [r["T2"] for r in c["rows"]]
            reasons = [r["stop_reason"] for r in c["rows"]]
            for q, num in c["figures"].items():
                name = _fig_name(num)
                pts = [(t.T2, getattr(t, q)) for t in c["thesis"] if getattr(t, q) is not None]
                plots.plot_vs_T2(out.path(name),
                                 f"Fig {num}: {FIGURE_TITLES[q]} for initial position ({c['x_mm']:g},{c['y_mm']:g}), "
                                 f"{c['model']}", q, T2, [r[q] for r in c["rows"]], [p[0] for p in pts],
                                 [p[1] for p in pts], c["tuned_T2"], reasons)
                out.adopt(name)
                figs.append((num, name, f"{FIGURE_TITLES[q]}, ({c['x_mm']:g},{c['y_mm']:g}), {c['model']}"))
        if study["friction"] is not None:
            fr = study["friction"]
            fin = [r for r in fr["rows"] if math.isfinite(r["t_f"])]
            pub = [(t.t_f, t.xtravel_mm, t.time_ms, t.ytravel_mm) for t in fr["thesis"] if t.xtravel_mm is not None]
            plots.plot_friction_series(out.path("fig_table_7_3_friction.png"),
                                       f"Table 7.3 as curves: ({fr['x_mm']:g},{fr['y_mm']:g}), T2 = {fr['T2']:g}, "
                                       "three-link", [r["t_f"] for r in fin], [r["xtravel_mm"] for r in fin],
                                       [r["time_ms"] for r in fin], [r["ytravel_mm"] for r in fin], pub)
            out.adopt("fig_table_7_3_friction.png")
            figs.append(("7.3 (table)", "fig_table_7_3_friction.png", "xtravel, time, ytravel vs t_f"))
        _write_trajectory_pngs(out, study["trajectories"], figs)
    if "md" in formats:
        out.write_text("report.md", report.render_thesis_report(study, settings, meta, figs, formats))
    if "json" in formats:
        out.write_text("results.json", json_text(_json_study(study), compact=True))


def _write_trajectory_pngs(out, trajs, figs):
    for model, (r, legs) in trajs:
        name = f"trajectory_{model}.png"
        tc = get_model(model).interface.trajectory_columns(r.trajectory)
        plots.plot_trajectory(out.path(name),
                              f"Body trajectory, {model}: ({r.x_mm:g},{r.y_mm:g}) mm, T2 = {r.T2:.6g}, "
                              f"ytravel = {r.ytravel_mm:+.4f} mm", tc["body_x_cm"] * 10.0, tc["body_y_cm"] * 10.0,
                              legs, tc["t_s"] * 1e3)
        out.adopt(name)
        figs.append(("trajectory", name, f"body trajectory, {model}, ({r.x_mm:g},{r.y_mm:g}), T2 = {r.T2:.6g}"))


def _json_study(study: dict) -> dict:
    d = {k: v for k, v in study.items() if k not in ("trajectories", "curves", "friction", "maps")}
    d["curves"] = [{k: v for k, v in c.items() if k != "thesis"} for c in study.get("curves", [])]
    if study.get("friction") is not None:
        d["friction"] = {k: v for k, v in study["friction"].items() if k != "thesis"}
    d["trajectories"] = [{"model": m, "run": r.to_dict()} for m, (r, _) in study["trajectories"]]
    return d


def map_grid(m: dict, column: str):
    """``len(ys) x len(xs)`` array of a tuned column (NaN where absent) and the status grid."""
    xs, ys = m["xs"], m["ys"]
    ix = {x: k for k, x in enumerate(xs)}
    iy = {y: k for k, y in enumerate(ys)}
    z = np.full((len(ys), len(xs)), np.nan)
    st = [["" for _ in xs] for _ in ys]
    for r in m["rows"]:
        v = r[column]
        z[iy[r["y_mm"]], ix[r["x_mm"]]] = math.nan if v is None else v
        st[iy[r["y_mm"]]][ix[r["x_mm"]]] = r["status"]
    return z, st


def write_custom(out: OutputFolder, study: dict, formats, settings: TuneSettings, meta: dict) -> None:
    """Write a custom sweep's CSVs, heat maps, report and JSON into ``out``."""
    figs = []
    if "csv" in formats:
        if study["torques"] is not None:
            out.write_text("sweep.csv", csv_text(study["runs"], RUN_COLUMNS))
        if study["tuned"]:
            out.write_text("tuned.csv", csv_text(study["tuned"], TUNED_COLUMNS))
        for model, (r, _) in study["trajectories"]:
            write_trajectory_csv(r, out.path(f"trajectory_{model}.csv"))
            out.adopt(f"trajectory_{model}.csv")
    if "png" in formats:
        status_names = ["ok", "t2_tol", "maxiter", "jump", "no_bracket", "nan", "unreachable", "theta1_limit",
                        "theta2_limit", "theta3_limit", "below_ground"]
        for m in study["maps"]:
            tag = f"{m['model']}{_tf_tag(m['t_f'])}"
            where = f"{m['model']}" + ("" if m["t_f"] is None else f", t_f = {m['t_f']:g}")
            for col, label, title in (("xtravel_mm", "xtravel (mm)", "xtravel at zero ytravel"),
                                      ("T2", "tuned T2 (dyne*cm)", "T2 for zero ytravel"),
                                      ("unit_T2", "T2 per mm of xtravel (dyne*cm/mm)", "unit-T2")):
                z, _ = map_grid(m, col)
                name = f"map_{tag}_{col}.png"
                plots.plot_heat_map(out.path(name), f"{title}, {where}", m["xs"], m["ys"], z, label)
                out.adopt(name)
                figs.append(("map", name, f"{title}, {where}"))
            _, st = map_grid(m, "T2")
            name = f"map_{tag}_status.png"
            plots.plot_status_map(out.path(name), f"tuning status, {where}", m["xs"], m["ys"], st, status_names)
            out.adopt(name)
            figs.append(("map", name, f"tuning status, {where}"))
        _write_trajectory_pngs(out, study["trajectories"], figs)
    if "md" in formats:
        out.write_text("report.md", report.render_sweep_report(study, settings, meta, figs, formats))
    if "json" in formats:
        out.write_text("results.json", json_text(_json_study(study), compact=True))


def warm_up(models) -> float:
    """Compile (or load from numba's cache) every kernel a sweep uses; returns the seconds it took."""
    t0 = time.perf_counter()
    for model in models:
        run_batch(model, 6.0, 8.0, 1400.0)
        tune(model, [6.0], [8.0], settings=TuneSettings(T2_lo=1000.0, T2_hi=2000.0, T2_step=500.0))
    return time.perf_counter() - t0


# -- command line --------------------------------------------------------------------

EPILOG = f"""\
examples:
  {PROG}
      the thesis's own study (both models, Tables 6.1-7.3, tuned torques, Figures
      6.1-6.6 and 7.2-7.7, summary grids 6.2-6.4 / 7.4-7.6) into out/sweep
  {PROG} --quick --out /tmp/study
      the same with coarser curves (for a quick look)
  {PROG} --model three-link --x-mm 6,10,14 --y-mm 8:12:2 --torque 1200:1800:100
      a torque sweep: every position x every torque
  {PROG} --tune --x-mm 2:24.5:0.5 --y-mm 2:24:0.5 --out out/map
      tuned zero-ytravel maps (heat maps of xtravel, T2 and unit-T2; unreachable
      positions are recorded as such)
  {PROG} --model three-link --tune --x-mm 6 --y-mm 8 --friction 10:100:10
      tuned T2 against the friction torque at joint 3

values: a list 6,10,14 or an inclusive range START:STOP:STEP; write a value
starting with '-' as --x-mm=-2:4:1. Units: positions mm (body centre of mass
relative to the foot), torques dyne*cm (= g*cm^2/s^2), times ms.
outputs (in --out): table_*.csv / sweep.csv / tuned.csv (one row per run or
position), report.md, PNG figures, results.json, manifest.json (written last;
the folder appears only when complete). Exit status 2 on bad input.
"""


def build_parser() -> ArgumentParser:
    ap = ArgumentParser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
        description=textwrap.fill(
            "Run many cases of the leg models at once, in parallel: by default the thesis's own study "
            "(its Tables 6.1-7.3 and Figures 6.1-6.6, 7.2-7.7 reproduced side by side with ours); or, with "
            "--x-mm/--y-mm, a sweep over body positions, knee torques (--torque) and friction torques, "
            "with the knee torque for a flat push-off (ytravel = 0) tuned automatically (--tune).", 79))
    g = ap.add_argument_group("what to run")
    g.add_argument("--model", action="append", metavar="NAME[,NAME]",
                   help=f"model(s), repeatable or comma-separated: {', '.join(model_names())} (default: all)")
    g.add_argument("--x-mm", metavar="VALUES", help="initial body x, mm forward of the foot (list or range)")
    g.add_argument("--y-mm", metavar="VALUES", help="initial body y, mm above the foot (list or range)")
    g.add_argument("--torque", metavar="VALUES", help="knee torques T2 to run, dyne*cm (list or range)")
    g.add_argument("--friction", metavar="VALUES",
                   help="friction torques t_f at joint 3, dyne*cm, >= 0, 'inf' never slips "
                        "(three-link only; default 10)")
    g.add_argument("--quick", action="store_true", help="thesis study with coarser curves (for tests and a look)")
    g.add_argument("--trajectory", metavar="X,Y[,T2]",
                   help="also plot the body trajectory of this run (mm, mm, dyne*cm; T2 defaults to the tuned "
                        "one); the thesis study plots (6,8) at the tuned T2")
    t = ap.add_argument_group("torque tuning (T2 for ytravel = 0)")
    t.add_argument("--tune", action="store_true", help="tune T2 at every position of the grid")
    t.add_argument("--tune-tol-mm", type=float, default=TuneSettings.tol_mm, metavar="MM",
                   help=f"success when |ytravel| <= this, mm (default {TuneSettings.tol_mm:g}; the thesis used 0.2)")
    t.add_argument("--tune-tol-T2", type=float, default=TuneSettings.tol_T2, metavar="DYNE_CM",
                   help="stop refining when the T2 bracket is this narrow, dyne*cm (default 0: to float "
                        "resolution, so a sign change is either a zero or reported as a jump)")
    t.add_argument("--tune-range", default=f"{TuneSettings.T2_lo:g}:{TuneSettings.T2_hi:g}", metavar="LO:HI",
                   help="T2 scanned upward for a sign change of ytravel, dyne*cm (default %(default)s)")
    t.add_argument("--tune-step", type=float, default=TuneSettings.T2_step, metavar="DYNE_CM",
                   help=f"spacing of that scan (default {TuneSettings.T2_step:g})")
    n = ap.add_argument_group("integration")
    n.add_argument("--step-ms", type=float, default=DEFAULT_STEP_MS, help="fixed RK4 step, ms (default %(default)s)")
    n.add_argument("--t-max-ms", type=float, default=DEFAULT_T_MAX_MS,
                   help="a run not stopped by then ends as max_time, ms (default %(default)s)")
    o = ap.add_argument_group("output")
    o.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help="output folder (default %(default)s)")
    o.add_argument("--format", default=",".join(FORMATS), metavar="LIST",
                   help="comma list of csv, md, png, json (default all)")
    o.add_argument("--threads", type=int, default=None,
                   help=f"threads for the batch kernels, 1..{max_threads()} (default all; results do not change)")
    o.add_argument("--progress", action="store_true", help="show a progress bar even when stderr is not a terminal")
    return ap


def _parse_trajectory(text):
    if text is None:
        return None
    parts = text.split(",")
    if len(parts) not in (2, 3):
        raise InputError(f"--trajectory {text!r}: give X,Y or X,Y,T2 (mm, mm, dyne*cm)")
    vals = [_number("--trajectory", p, text) for p in parts]
    for v in vals:
        if not math.isfinite(v):
            raise InputError(f"--trajectory {text!r}: values must be finite numbers")
    return vals[0], vals[1], (vals[2] if len(vals) == 3 else None)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    models = parse_models(args.model)
    formats = parse_formats(args.format)
    RunSettings(step_ms=args.step_ms, t_max_ms=args.t_max_ms, threads=args.threads)   # validated once, here
    check_finite("--tune-tol-mm", args.tune_tol_mm, positive=True)
    check_finite("--tune-tol-T2", args.tune_tol_T2, nonnegative=True)
    check_finite("--tune-step", args.tune_step, positive=True)
    lo, hi = parse_range("--tune-range", args.tune_range)
    settings = TuneSettings(T2_lo=lo, T2_hi=hi, T2_step=args.tune_step, tol_mm=args.tune_tol_mm,
                            tol_T2=args.tune_tol_T2)
    threads = set_threads(args.threads)
    custom = any(v is not None for v in (args.x_mm, args.y_mm, args.torque, args.friction)) or args.tune
    traj = _parse_trajectory(args.trajectory)
    if custom:
        if args.quick:
            raise InputError("--quick applies to the thesis study only (give no --x-mm/--y-mm/--torque/--tune)")
        if args.x_mm is None or args.y_mm is None:
            raise InputError("a custom sweep needs both --x-mm and --y-mm (or give none of --x-mm, --y-mm, "
                             "--torque, --tune, --friction for the thesis study)")
        if args.torque is None and not args.tune:
            raise InputError("a custom sweep needs --torque VALUES and/or --tune")
        if traj is not None:
            for m in models:
                try:
                    get_model(m).initial_state(traj[0], traj[1])
                except InputError as exc:
                    raise InputError(f"--trajectory {args.trajectory}: {exc}") from None
        xs = parse_values("--x-mm", args.x_mm)
        ys = parse_values("--y-mm", args.y_mm)
        torques = parse_values("--torque", args.torque) if args.torque is not None else None
        frictions = parse_values("--friction", args.friction, nonnegative=True, allow_inf=True) \
            if args.friction is not None else None
        if frictions is not None and not any(get_model(m).friction_joint >= 0 for m in models):
            raise InputError(f"--friction applies to a model with a friction joint (three-link); "
                             f"chosen: {', '.join(models)}")
        nf = len(frictions) if frictions is not None else 1
        ncase = len(xs) * len(ys) * nf * ((len(torques) if torques is not None else 0) + (1 if args.tune else 0))
        if ncase * len(models) > MAX_CASES:
            raise InputError(f"the sweep has {ncase * len(models)} cases; at most {MAX_CASES} allowed "
                             "(use coarser grids)")
    elif traj is not None:
        raise InputError("--trajectory applies to a custom sweep; the thesis study plots (6,8) at the tuned T2")
    out = OutputFolder(args.out, tool="beetleleg_gen.sweep")
    t_ready = warm_up(models)
    t0 = time.perf_counter()
    count = Counter()
    progress = Progress(args.progress or sys.stderr.isatty())
    with out:
        meta = {"kind": "custom" if custom else "thesis", "models": models, "step_ms": args.step_ms,
                "t_max_ms": args.t_max_ms, "formats": list(formats),
                "tune": {"T2_lo": lo, "T2_hi": hi, "T2_step": settings.T2_step, "tol_mm": settings.tol_mm,
                         "tol_T2": settings.tol_T2, "maxiter": settings.maxiter},
                "model_inputs_sha256": {m: get_model(m).module.INPUTS_SHA256 for m in models}}
        if custom:
            meta.update({"x_mm": args.x_mm, "y_mm": args.y_mm, "torque": args.torque, "friction": args.friction,
                         "tuned": bool(args.tune), "trajectory": args.trajectory})
            study = custom_sweep(models, xs, ys, torques, frictions, do_tune=args.tune, settings=settings,
                                 step_ms=args.step_ms, t_max_ms=args.t_max_ms, trajectory=traj, progress=progress,
                                 count=count)
            t_run = time.perf_counter() - t0
            write_custom(out, study, formats, settings, meta)
            what = (f"{len(xs) * len(ys)} positions x {len(models)} model(s)"
                    + (f" x {len(torques)} torques" if torques is not None else "")
                    + (f" x {nf} friction values" if frictions is not None else "")
                    + (", tuned" if args.tune else ""))
        else:
            meta["quick"] = bool(args.quick)
            study = thesis_study(models, step_ms=args.step_ms, t_max_ms=args.t_max_ms, settings=settings,
                                 quick=args.quick, progress=progress, count=count)
            t_run = time.perf_counter() - t0
            write_thesis(out, study, formats, settings, meta)
            what = f"thesis study, {', '.join(models)}" + (" (quick)" if args.quick else "")
        nfiles = len(out.files) + 1
        final = out.commit(meta)
    dt = time.perf_counter() - t0
    print(f"sweep: kernels ready in {t_ready:.2f} s (numba compile, or load from its cache)")
    print(f"sweep: {what}: {count.runs} runs in {t_run:.2f} s ({count.runs / max(t_run, 1e-9):,.0f} runs/s, "
          f"{threads} thread{'s' if threads > 1 else ''}); {dt:.2f} s with writing the output")
    print(f"sweep: wrote {nfiles} files to {final}")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(PROG, main))

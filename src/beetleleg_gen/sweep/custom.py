"""A custom sweep: runs over positions x torques x friction torques, and/or tuned T2 over positions x frictions.

:class:`CustomGrid` says what to run (the command line's ``--x-mm``, ``--y-mm``,
``--torque``, ``--friction``, ``--tune`` and ``--trajectory``);
:func:`custom_sweep` runs it for each model, through the compiled batch and
tuning kernels, and returns the rows, the per-(model, friction) maps of tuned
positions and the trajectory runs.

Examples
--------
>>> import numpy as np
>>> g = CustomGrid(xs=np.array([6.0, 10.0]), ys=np.array([8.0]), torques=np.array([1300.0, 1400.0]), tune=True)
>>> g.cases(), g.describe(["two-link"])
(6, '2 positions x 1 model(s) x 2 torques, tuned')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.execution import Executor
from beetleleg_gen.kernels import get_model
from beetleleg_gen.settings import RunSettings
from beetleleg_gen.sweep.progress import Counter, Progress
from beetleleg_gen.sweep.rows import run_rows, tune_runs, tuned_rows
from beetleleg_gen.sweep.trajectory import trajectory_run
from beetleleg_gen.tune import SOLVED, TuneSettings

__all__ = ["CustomGrid", "custom_sweep"]


@dataclass(frozen=True, eq=False)
class CustomGrid:
    """What a custom sweep runs.

    Attributes
    ----------
    xs, ys : numpy.ndarray
        Body positions relative to the foot, mm; every x with every y.
    torques : numpy.ndarray, optional
        Knee torques T2 run at every position (dyne*cm); None: no torque sweep.
    frictions : numpy.ndarray, optional
        Friction torques t_f (dyne*cm, ``inf`` never slips), for the models with a
        friction joint; None: the model's default.
    tune : bool
        Also tune T2 for ytravel = 0 at every position (and friction torque).
    trajectory : tuple, optional
        ``(x_mm, y_mm, T2 or None)`` of a run whose trajectory is plotted per model.
    """

    xs: np.ndarray
    ys: np.ndarray
    torques: np.ndarray | None = None
    frictions: np.ndarray | None = None
    tune: bool = False
    trajectory: tuple | None = None

    @property
    def positions(self) -> int:
        """Number of (x, y) positions."""
        return len(self.xs) * len(self.ys)

    def cases(self) -> int:
        """Runs and tunings of one model: positions x frictions x (torques + 1 if tuned)."""
        nf = len(self.frictions) if self.frictions is not None else 1
        return self.positions * nf * ((len(self.torques) if self.torques is not None else 0) + int(self.tune))

    def describe(self, models) -> str:
        """What is run, in words, for the summary line."""
        return (f"{self.positions} positions x {len(models)} model(s)"
                + (f" x {len(self.torques)} torques" if self.torques is not None else "")
                + (f" x {len(self.frictions)} friction values" if self.frictions is not None else "")
                + (", tuned" if self.tune else ""))


def _swept(model, X, Y, torques, fl, run_settings, progress, count, executor) -> list[dict]:
    """Every position x torque x friction torque ``fl`` of ``model``, run: one row each."""
    PX = np.repeat(X, len(torques) * len(fl))
    PY = np.repeat(Y, len(torques) * len(fl))
    PT = np.tile(np.repeat(torques, len(fl)), len(X))
    PF = np.tile(np.array(fl, dtype=float), len(X) * len(torques)) if fl != [None] else None
    res = executor.run_batch(model, PX, PY, PT, PF, settings=run_settings, progress=progress.task(f"runs {model}"))
    count.runs += int(res.ran.sum())
    sets = np.repeat(np.arange(1, len(X) + 1), len(torques) * len(fl))
    return run_rows(res, "sweep", [int(s) for s in sets])


def _tuned(model, X, Y, fl, tune_settings, run_settings, progress, count, executor) -> list[dict]:
    """T2 for ytravel = 0 at every position x friction torque ``fl`` of ``model``: one row each."""
    PX = np.repeat(X, len(fl))
    PY = np.repeat(Y, len(fl))
    PF = np.tile(np.array(fl, dtype=float), len(X)) if fl != [None] else None
    res = executor.tune(model, PX, PY, PF, settings=tune_settings, run_settings=run_settings,
                        progress=progress.task(f"tune {model}"))
    count.runs += tune_runs(res)
    return tuned_rows(res, "tuned", [int(s) for s in np.repeat(np.arange(1, len(X) + 1), len(fl))])


def _trajectories(models, trajectory, runs, tuned, run_settings, count) -> list[tuple]:
    """``(model, (run, legs))`` per model at ``trajectory``; T2 left out: the tuned (else a swept) one."""
    tx, ty, tT2 = trajectory
    trajs = []
    for model in models:
        T2 = tT2
        if T2 is None:
            cand = [r for r in tuned if r["model"] == model and (r["x_mm"], r["y_mm"]) == (tx, ty)
                    and r["status"] in SOLVED]
            cand = cand or [r for r in runs if r["model"] == model and (r["x_mm"], r["y_mm"]) == (tx, ty)]
            if not cand:
                raise InputError(f"--trajectory {tx:g},{ty:g}: no tuned or swept run of {model} there; give X,Y,T2")
            T2 = cand[0]["T2"]
        trajs.append((model, trajectory_run(model, tx, ty, T2, run_settings, count)))
    return trajs


def custom_sweep(models, grid: CustomGrid, *, run_settings: RunSettings, tune_settings: TuneSettings,
                 progress: Progress, count: Counter, executor: Executor | None = None) -> dict:
    """Run ``grid`` for each of ``models``.

    Parameters
    ----------
    models : list of str
    grid : CustomGrid
    run_settings, tune_settings, progress, count, executor
        As for :func:`~beetleleg_gen.sweep.thesis.thesis_study` (``tune_settings`` only with
        ``grid.tune``).

    Returns
    -------
    dict
        ``kind, models, xs, ys, torques, frictions, runs, tuned, maps, trajectories``: what
        :func:`~beetleleg_gen.sweep.writing.write_custom` writes. ``maps`` holds one
        ``{model, t_f, xs, ys, rows}`` per model and friction torque tuned.

    Raises
    ------
    InputError
        A trajectory without T2 where neither a tuned nor a swept run stands.
    """
    executor = executor if executor is not None else Executor(chunk_size=0)
    X, Y = (a.ravel() for a in np.meshgrid(grid.xs, grid.ys, indexing="ij"))
    runs, tuned, maps = [], [], []
    for model in models:
        has_f = get_model(model).friction_joint >= 0
        fl = list(grid.frictions) if (has_f and grid.frictions is not None) else [None]
        if grid.torques is not None:
            runs += _swept(model, X, Y, grid.torques, fl, run_settings, progress, count, executor)
        if grid.tune:
            rows = _tuned(model, X, Y, fl, tune_settings, run_settings, progress, count, executor)
            tuned += rows
            for f in fl:
                sel = [r for r in rows if (r["t_f"] == f if f is not None else True)]
                maps.append({"model": model, "t_f": f, "xs": list(grid.xs), "ys": list(grid.ys), "rows": sel})
    trajs = [] if grid.trajectory is None else _trajectories(models, grid.trajectory, runs, tuned, run_settings,
                                                              count)
    return {"kind": "custom", "models": models, "xs": list(grid.xs), "ys": list(grid.ys),
            "torques": None if grid.torques is None else list(grid.torques),
            "frictions": None if grid.frictions is None else list(grid.frictions), "runs": runs, "tuned": tuned,
            "maps": maps, "trajectories": trajs}

"""The benchmark cases: kernel inputs of many runs of one model, the same for every contender.

Two sets per model: ``runs``, thesis-like cases run one at a time by every contender (body 4 and 8 mm
forward, 8 and 12 mm up, three knee torques), and ``sweep``, a 12 x 12 position grid x 8 torques run as a
batch by the compiled contenders (``--quick``: a few of each).

Examples
--------
>>> from beetleleg_gen.bench.config import BENCH_MODELS
>>> from beetleleg_gen.kernels import get_model
>>> bm = BENCH_MODELS[0]
>>> runs, sweep = bench_cases(get_model(bm.name), bm, quick=True)
>>> len(runs), runs.label(0), runs.y0s.shape
(2, '(6, 8) mm, T2 1450', (2, 4))
>>> c = subset(concat(runs, runs), 3)
>>> len(c), permuted(c, np.array([2, 1, 0])).label(0)
(3, '(6, 8) mm, T2 1450')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from beetleleg_gen.errors import InputError

__all__ = ["Cases", "make_cases", "bench_cases", "concat", "permuted", "subset"]


@dataclass
class Cases:
    """Kernel inputs of many runs of one model, one row per run (cgs)."""

    x_mm: np.ndarray
    y_mm: np.ndarray
    T2: np.ndarray
    y0s: np.ndarray
    ps: np.ndarray
    taus: np.ndarray
    t_fs: np.ndarray

    def __len__(self) -> int:
        return len(self.T2)

    def label(self, i: int) -> str:
        return f"({self.x_mm[i]:g}, {self.y_mm[i]:g}) mm, T2 {self.T2[i]:g}"


def make_cases(model, bm, xs, ys, torques) -> Cases:
    """Cases at every (x, y) with a starting pose, for every torque; torque outermost."""
    rows = []
    p = model.params()
    for T2 in torques:
        for x in xs:
            for y in ys:
                try:
                    y0 = model.initial_state(float(x), float(y), p)
                except InputError:
                    continue
                rows.append((float(x), float(y), float(T2), y0))
    t_f = model.friction_default if bm.mode == "locked" else math.inf
    return Cases(
        x_mm=np.array([r[0] for r in rows]), y_mm=np.array([r[1] for r in rows]),
        T2=np.array([r[2] for r in rows]),
        y0s=np.ascontiguousarray([r[3] for r in rows], dtype=float),
        ps=np.ascontiguousarray(np.tile(p, (len(rows), 1))),
        taus=np.ascontiguousarray([model.torques(r[2]) for r in rows], dtype=float),
        t_fs=np.full(len(rows), t_f))


def bench_cases(model, bm, quick: bool) -> tuple[Cases, Cases]:
    """The ``runs`` cases (one at a time, every contender) and the ``sweep`` cases (batches)."""
    if quick:
        runs = make_cases(model, bm, [6.0], [8.0], bm.torques_runs[1:2])
        runs2 = make_cases(model, bm, [4.0], [12.0], bm.torques_runs[:1])
        runs = concat(runs, runs2)
        sweep = make_cases(model, bm, np.linspace(3, 10, 6), np.linspace(6, 14, 6), [1100.0, 1800.0])
    else:
        runs = make_cases(model, bm, [4.0, 8.0], [8.0, 12.0], bm.torques_runs)
        sweep = make_cases(model, bm, np.linspace(2, 10, 12), np.linspace(6, 14, 12), np.linspace(1000, 2000, 8))
    return runs, sweep


def concat(a: Cases, b: Cases) -> Cases:
    """The cases of ``a`` then those of ``b``."""
    return Cases(*[np.concatenate([getattr(a, f.name), getattr(b, f.name)]) for f in fields(Cases)])


def permuted(c: Cases, perm: np.ndarray) -> Cases:
    """The cases in the order ``perm`` (each field a contiguous array)."""
    return Cases(*[np.ascontiguousarray(getattr(c, f.name)[perm]) for f in fields(Cases)])


def subset(c: Cases, k: int) -> Cases:
    """The first ``k`` cases."""
    return Cases(*[getattr(c, f.name)[:k] for f in fields(Cases)])

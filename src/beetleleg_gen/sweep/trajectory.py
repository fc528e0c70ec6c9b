"""One run with its body trajectory and the leg's pose at start and end, for a sweep's trajectory figure.

Examples
--------
>>> from beetleleg_gen.settings import RunSettings
>>> c = Counter()
>>> r, legs = trajectory_run("two-link", 6.0, 8.0, 1400.0, RunSettings(), c)
>>> r.trajectory.shape[0] > 1, [label for label, _ in legs], c.runs
(True, ['at 0 ms', 'at 53.8 ms (theta2_max)'], 1)
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.kernels import get_model
from beetleleg_gen.settings import RunSettings
from beetleleg_gen.simulate import RunResult, simulate
from beetleleg_gen.sweep.progress import Counter

__all__ = ["trajectory_run"]


def trajectory_run(model: str, x: float, y: float, T2: float, run_settings: RunSettings,
                   count: Counter) -> tuple[RunResult, list]:
    """One run with its trajectory, and the leg's joint positions (mm) at start and end.

    Parameters
    ----------
    model : str
    x, y : float
        Body position relative to the foot, mm.
    T2 : float
        Knee torque, dyne*cm.
    run_settings : RunSettings
        How the run integrates and stops.
    count : Counter
        Counts the run.

    Returns
    -------
    RunResult
        The run, with ``trajectory``.
    list of (str, numpy.ndarray)
        ``(label, joint positions in mm)`` at 0 ms and at the stop.
    """
    r = simulate(model, x, y, T2, trajectory=True, settings=run_settings)
    count.runs += 1
    m = get_model(model)
    p = m.params()
    jp = m.kernel("joint_positions")
    q0 = np.array([math.radians(a) for a in r.initial_angles_deg])
    q1 = np.array(r.final_state[: m.n])
    legs = [("at 0 ms", jp(q0, p) * 10.0), (f"at {r.time_ms:.1f} ms ({r.stop_reason})", jp(q1, p) * 10.0)]
    return r, legs

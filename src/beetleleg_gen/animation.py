"""The leg moving: an animation of one run (``simulate --animate run.gif|run.mp4``).

Each frame draws the leg -- the foot at the origin, the joints, the links --,
the body's centre of mass and the trace of its path so far, over the ground
line, with the time. Frames are the trajectory's rows (every row when there
are at most ``max_frames``, else evenly spaced ones, always with the first and
the last: :func:`frame_rows`). GIF through matplotlib's pillow writer (the
default); MP4 needs ``ffmpeg`` on the PATH.

Examples
--------
>>> frame_rows(5, 10).tolist(), frame_rows(11, 4).tolist()
([0, 1, 2, 3, 4], [0, 3, 7, 10])
"""

from __future__ import annotations

import math
import shutil

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.plots import figure

__all__ = ["animate_run", "frame_rows", "leg_positions", "ANIMATION_FORMATS", "MAX_FRAMES", "FPS"]

#: what ``simulate --animate`` writes, by the file's suffix, and the matplotlib writer of each
ANIMATION_FORMATS = {"gif": "pillow", "mp4": "ffmpeg"}
#: most frames of one animation
MAX_FRAMES = 100
#: frames per second
FPS = 25


def frame_rows(n_rows: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """The trajectory rows drawn as frames: all of them, or ``max_frames`` evenly spaced (first and last kept)."""
    if n_rows <= max_frames:
        return np.arange(n_rows)
    return np.unique(np.round(np.linspace(0, n_rows - 1, max_frames)).astype(int))


def leg_positions(result, rows) -> np.ndarray:
    """Joint positions (mm) of the leg at trajectory ``rows``: ``(len(rows), joints + 1, 2)``, foot first."""
    from beetleleg_gen.kernels import get_model

    m = get_model(result.model)
    jp = m.kernel("joint_positions")
    p = m.params()
    cols = m.interface.trajectory_columns(result.trajectory)
    q = np.column_stack([cols[c] for c in m.interface.coordinates])
    return np.array([jp(np.ascontiguousarray(q[k]), p) * 10.0 for k in rows])


def check_target(path) -> str:
    """The animation format of ``path`` by its suffix, checked (one-line :class:`InputError` otherwise)."""
    suffix = str(path).rsplit(".", 1)[-1].lower() if "." in str(path) else ""
    if suffix not in ANIMATION_FORMATS:
        raise InputError(f"--animate {str(path)!r}: the file must end in "
                         f"{' or '.join('.' + s for s in ANIMATION_FORMATS)}")
    if ANIMATION_FORMATS[suffix] == "ffmpeg" and shutil.which("ffmpeg") is None:
        raise InputError(f"--animate {str(path)!r}: .mp4 needs ffmpeg on the PATH (not found); write a .gif")
    return suffix


def animate_run(result, path, *, fps: int = FPS, max_frames: int = MAX_FRAMES, dpi: float = 72):
    """Write an animation of ``result`` (a run with its trajectory) to ``path`` (``.gif`` or ``.mp4``).

    Returns
    -------
    int
        The number of frames written.

    Raises
    ------
    InputError
        No trajectory, an unknown suffix, or ``.mp4`` without ffmpeg.
    """
    from matplotlib.animation import FuncAnimation

    fmt = check_target(path)
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise InputError(f"fps = {fps!r} must be > 0")
    if result.trajectory is None:
        raise InputError("this result has no trajectory: run with trajectory=True")
    df = result.to_dataframe()
    rows = frame_rows(len(df), max_frames)
    legs = leg_positions(result, rows)
    bx, by, t = df["body_x_mm"].to_numpy(), df["body_y_mm"].to_numpy(), df["t_ms"].to_numpy()
    pts = np.concatenate([legs.reshape(-1, 2), np.column_stack([bx, by])])
    lo, hi = pts.min(axis=0) - 1.0, pts.max(axis=0) + 1.0
    fig = figure((5.6, 5.0), dpi=dpi)
    ax = fig.add_subplot()
    ax.set_xlim(min(lo[0], -1.0), hi[0])
    ax.set_ylim(min(lo[1], -0.5), hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_xlabel("x (mm, forward of the foot)")
    ax.set_ylabel("y (mm, above the foot)")
    ax.set_title(f"{result.model}: ({result.x_mm:g}, {result.y_mm:g}) mm, T2 = {result.T2:g}", fontsize=10)
    ax.grid(True, lw=0.3)
    leg, = ax.plot([], [], "-o", color="C1", lw=2.5, ms=5, label="leg (foot, joints)")
    trace, = ax.plot([], [], "-", color="C0", lw=1.2, label="body path")
    body, = ax.plot([], [], "s", color="C0", ms=8, label="body centre of mass")
    clock = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()

    def draw(i):
        k = rows[i]
        leg.set_data(legs[i][:, 0], legs[i][:, 1])
        trace.set_data(bx[:k + 1], by[:k + 1])
        body.set_data([bx[k]], [by[k]])
        end = f"  {result.stop_reason}" if k == len(df) - 1 else ""
        clock.set_text(f"t = {t[k]:.2f} ms{end}")
        return leg, trace, body, clock

    anim = FuncAnimation(fig, draw, frames=len(rows), interval=1000.0 / fps, blit=False, repeat=False)
    anim.save(str(path), writer=ANIMATION_FORMATS[fmt], fps=fps, dpi=dpi)
    return len(rows)


def animation_file(text: str) -> str:
    """``type=`` of ``simulate --animate FILE``: a file that may be written, ``.gif`` (or ``.mp4`` with ffmpeg),
    checked when the arguments are read (one-line usage error, status 2)."""
    import argparse

    from beetleleg_gen.cli import output_file

    try:
        check_target(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return output_file(text)


def write_animation(result, path, **options) -> int:
    """:func:`animate_run` into a temporary folder, then moved to ``path`` atomically; the frames written."""
    import tempfile
    from pathlib import Path

    from beetleleg_gen.output import write_file

    fmt = check_target(path)
    with tempfile.TemporaryDirectory(prefix="beetleleg-anim-") as tmp:
        part = Path(tmp) / f"run.{fmt}"
        n = animate_run(result, part, **options)
        write_file(path, part.read_bytes(), what="animation")
    return n

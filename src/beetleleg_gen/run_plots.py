"""One run against time: joint angles, joint rates and the body's position (``simulate --plot FILE``).

Examples
--------
>>> from beetleleg_gen.simulate import simulate
>>> r = simulate("two-link", 6, 8, 1450, trajectory=True)
>>> fig = plot_run(r)
>>> [ax.get_ylabel() for ax in fig.axes]
['joint angle (deg)', 'joint rate (rad/s)', 'body position (mm)']
>>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
['theta1', 'theta2']
"""

from __future__ import annotations

from beetleleg_gen.errors import InputError
from beetleleg_gen.plots import DPI, figure, save

__all__ = ["plot_run", "PLOT_FORMATS"]

#: what ``simulate --plot`` writes, by the file's suffix
PLOT_FORMATS = ("png", "svg", "pdf")


def plot_run(result, path=None, *, title: str | None = None, fmt: str = "png", dpi: float = DPI, axes=None):
    """Joint angles (deg), joint rates (rad/s) and the body's x, y (mm) against time (ms), one panel each.

    The stop is marked on every panel with its reason.

    Parameters
    ----------
    result : RunResult
        A run with its trajectory (``simulate(..., trajectory=True)``).
    path : str, Path or file, optional
        Save the figure there as ``fmt`` (png, svg, pdf) at ``dpi``.
    title : str, optional
        Default: the model, the start, T2 and the stop.
    axes : sequence of three Axes, optional
        Draw into these instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        The result has no trajectory.
    """
    df = result.to_dataframe()                      # t_ms, <q>_deg, d<q>_rad_s, body_x_mm, body_y_mm
    if axes is None:
        fig = figure((6.4, 7.2))
        axes = fig.subplots(3, 1, sharex=True)
        own = True
    else:
        fig, own = axes[0].figure, False
    t = df["t_ms"].to_numpy()
    angles = [c for c in df.columns if c.endswith("_deg")]
    rates = [c for c in df.columns if c.startswith("d") and c.endswith("_rad_s")]
    for c in angles:
        axes[0].plot(t, df[c], lw=1.4, label=c[:-len("_deg")])
    for c in rates:
        axes[1].plot(t, df[c], lw=1.4, label=c[1:-len("_rad_s")] + " rate")
    axes[2].plot(t, df["body_x_mm"], lw=1.4, label="body x")
    axes[2].plot(t, df["body_y_mm"], lw=1.4, label="body y")
    for ax, label in zip(axes, ("joint angle (deg)", "joint rate (rad/s)", "body position (mm)")):
        ax.axvline(result.time_ms, color="0.4", lw=0.8, ls="--")
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time (ms)")
    axes[0].set_title(title or (f"{result.model} from ({result.x_mm:g}, {result.y_mm:g}) mm, T2 = {result.T2:g}: "
                                f"{result.stop_reason} at {result.time_ms:.2f} ms"), fontsize=10)
    if own:
        fig.tight_layout()
    if path is not None:
        if fmt not in PLOT_FORMATS:
            raise InputError(f"plot format {fmt!r}: give one of {', '.join(PLOT_FORMATS)}")
        save(fig, path, fmt, dpi)
    return fig


def plot_format(path) -> str:
    """The figure format of ``path`` by its suffix (png, svg, pdf), or a one-line :class:`InputError`."""
    suffix = str(path).rsplit(".", 1)[-1].lower() if "." in str(path) else ""
    if suffix not in PLOT_FORMATS:
        raise InputError(f"--plot {str(path)!r}: the file must end in {', '.join('.' + f for f in PLOT_FORMATS)}")
    return suffix


def plot_file(text: str) -> str:
    """``type=`` of ``simulate --plot FILE``: a file that may be written, with a figure suffix (checked when the
    arguments are read: one-line usage error, status 2)."""
    import argparse

    from beetleleg_gen.cli import output_file

    try:
        plot_format(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return output_file(text)


def write_run_plot(result, path, dpi: float = DPI) -> int:
    """:func:`plot_run` of ``result`` written atomically to ``path`` in its suffix's format; the bytes written."""
    import io

    from beetleleg_gen.output import write_file

    buf = io.BytesIO()
    plot_run(result, buf, fmt=plot_format(path), dpi=dpi)
    write_file(path, buf.getvalue(), what="plot")
    return len(buf.getvalue())

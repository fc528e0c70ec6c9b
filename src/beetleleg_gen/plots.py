"""Figures: the thesis's curves against T2, body trajectories, heat maps of tuned maps.

matplotlib's object API on the Agg canvas (no pyplot, no global state, no
display needed). Each ``plot_*`` function draws into ``ax=`` (a matplotlib
Axes) when given, else into a new figure, returns the
:class:`~matplotlib.figure.Figure`, and saves it at ``path`` when one is given
(``path=None``: not saved). :func:`save` writes PNG, SVG or PDF
(:data:`FIGURE_FORMATS`) at a fixed dpi with fixed metadata (no software
version, no date; SVG ids from a fixed salt), so the same data gives the same
bytes.

Examples
--------
>>> fig = plot_vs_T2(None, "time", "time_ms", [1300, 1400], [20.0, 19.0], [1350], [19.6])
>>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
['this model (fine T2 grid)', 'thesis (printed rows)']
>>> import io; buf = io.BytesIO(); save(fig, buf, "svg"); buf.getvalue()[:5]
b'<?xml'
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["save", "figure", "plot_vs_T2", "plot_trajectory", "plot_heat_map", "plot_status_map",
           "plot_friction_series", "DPI", "FIGURE_FORMATS"]

DPI = 100
METADATA = {"Software": None}
#: the formats :func:`save` writes, each with the metadata that keeps its bytes fixed
FIGURE_FORMATS = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None},
                  "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}
_LABELS = {
    "time_ms": "time of travel (ms)",
    "xtravel_mm": "xtravel (mm)",
    "ytravel_mm": "ytravel (mm)",
}


def figure(size=(6.4, 4.4), dpi: float = DPI):
    """A new :class:`~matplotlib.figure.Figure` on the Agg canvas (``size`` in inches)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


_figure = figure


def _axes(ax, size=(6.4, 4.4)):
    """``(figure, axes)``: ``ax`` and its figure, or a new figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig = figure(size)
    return fig, fig.add_subplot()


def save(fig, path, fmt: str = "png", dpi: float = DPI) -> None:
    """Write ``fig`` at ``path`` (a path or a binary file) as ``fmt`` (png, svg, pdf) at ``dpi``.

    Fixed metadata and, for SVG, a fixed id salt: the same figure gives the same bytes.
    """
    import matplotlib

    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"figure format {fmt!r}: give one of {', '.join(FIGURE_FORMATS)}")
    with matplotlib.rc_context({"svg.hashsalt": "beetleleg_gen", "pdf.compression": 6}):
        fig.savefig(path, format=fmt, dpi=dpi, metadata=FIGURE_FORMATS[fmt])


def _done(fig, path, own: bool):
    """Lay out a figure made here, save it if ``path`` is given; return it."""
    if own:
        fig.tight_layout()
    if path is not None:
        save(fig, path)
    return fig


def plot_vs_T2(path, title: str, quantity: str, T2, ours, thesis_T2=(), thesis_values=(),
               tuned_T2: float | None = None, reasons=None, *, ax=None):
    """One thesis figure: ``quantity`` against T2, ours as a line, the thesis's printed points as markers.

    The legend says which is which. Returns the Figure (saved at ``path`` unless None).

    Parameters
    ----------
    T2, ours : array_like
        Our fine T2 grid (dyne*cm) and the quantity there.
    thesis_T2, thesis_values : array_like
        The thesis's printed rows (markers).
    tuned_T2 : float, optional
        Our zero-ytravel torque, drawn as a dotted vertical line.
    reasons : sequence of str, optional
        Stop reason of each of our points: a change is marked by a thin line.
    """
    fig, ax = _axes(ax0 := ax)
    ax.plot(T2, ours, "-", color="C0", lw=1.5, label="this model (fine T2 grid)")
    if len(thesis_T2):
        ax.plot(thesis_T2, thesis_values, "o", color="C3", ms=6, mfc="none", mew=1.5, label="thesis (printed rows)")
    if reasons is not None:
        T2a = np.asarray(T2)
        for k in range(1, len(reasons)):
            if reasons[k] != reasons[k - 1]:
                x = 0.5 * (T2a[k] + T2a[k - 1])
                ax.axvline(x, color="0.6", lw=0.8, ls="--")
                ax.annotate(f"stop: {reasons[k - 1]} | {reasons[k]}", (x, 0.02), xycoords=("data", "axes fraction"),
                            fontsize=7, color="0.4", rotation=90, va="bottom", ha="right")
    if tuned_T2 is not None and math.isfinite(tuned_T2):
        ax.axvline(tuned_T2, color="C2", lw=1, ls=":", label=f"our zero-ytravel T2 = {tuned_T2:.0f}")
    if quantity == "ytravel_mm":
        ax.axhline(0.0, color="0.3", lw=0.6)
    ax.set_xlabel("T2 (dyne*cm = g*cm^2/s^2)")
    ax.set_ylabel(_LABELS.get(quantity, quantity))
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return _done(fig, path, ax0 is None)


def plot_trajectory(path, title: str, body_x_mm, body_y_mm, legs=(), t_ms=None, *, ax=None):
    """The body's path (mm, foot at the origin) with the leg drawn at given instants.

    Parameters
    ----------
    body_x_mm, body_y_mm : array_like
        The body's centre of mass at each recorded step.
    legs : sequence of (label, points)
        ``points``: (joints + 1, 2) array of the foot and each link's end, mm.
    t_ms : array_like, optional
        Times of the rows (ms), used for the legend.
    """
    fig, ax = _axes(ax0 := ax, (6.4, 5.2))
    for k, (label, pts) in enumerate(legs):
        pts = np.asarray(pts)
        ax.plot(pts[:, 0], pts[:, 1], "-o", color=f"C{k + 1}", lw=2, ms=4, label=f"leg {label}")
    lab = "body centre of mass"
    if t_ms is not None and len(t_ms):
        lab += f" (0 to {t_ms[-1]:.1f} ms)"
    ax.plot(body_x_mm, body_y_mm, "-", color="C0", lw=1.5, label=lab)
    ax.plot([body_x_mm[0]], [body_y_mm[0]], "s", color="C0")
    ax.plot([body_x_mm[-1]], [body_y_mm[-1]], "D", color="C0")
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm, forward of the foot)")
    ax.set_ylabel("y (mm, above the foot)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="best")
    return _done(fig, path, ax0 is None)


def _edges(v):
    v = np.asarray(v, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def plot_heat_map(path, title: str, xs, ys, values, label: str, *, ax=None):
    """A heat map of ``values`` (len(ys) x len(xs), NaN blank) over x (mm) and y (mm); the Figure."""
    fig, ax = _axes(ax0 := ax, (6.4, 5.2))
    z = np.ma.masked_invalid(np.asarray(values, dtype=float))
    mesh = ax.pcolormesh(_edges(xs), _edges(ys), z, shading="flat", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=label)
    ax.set_xlabel("initial x of the body (mm, forward of the foot)")
    ax.set_ylabel("initial y of the body (mm)")
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal", adjustable="box")
    return _done(fig, path, ax0 is None)


def plot_status_map(path, title: str, xs, ys, status_grid, names, *, ax=None):
    """A categorical map of status names (len(ys) x len(xs)); ``names`` fixes the colour order; the Figure."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = _axes(ax0 := ax, (6.4, 5.2))
    index = {n: k for k, n in enumerate(names)}
    z = np.array([[index.get(s, np.nan) for s in row] for row in status_grid], dtype=float)
    colours = [f"C{k % 10}" for k in range(len(names))]
    ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(z), shading="flat",
                  cmap=ListedColormap(colours), vmin=-0.5, vmax=len(names) - 0.5)
    present = [n for n in names if any(n in row for row in status_grid)]
    ax.legend(handles=[Patch(color=colours[index[n]], label=n) for n in present], fontsize=7, loc="upper left",
              bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    ax.set_xlabel("initial x of the body (mm, forward of the foot)")
    ax.set_ylabel("initial y of the body (mm)")
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal", adjustable="box")
    return _done(fig, path, ax0 is None)


def plot_friction_series(path, title: str, t_f, xtravel, time_ms, ytravel, thesis_points=()):
    """Table 7.3 as curves: xtravel, time of travel and ytravel against the friction torque t_f; the Figure.

    ``thesis_points``: (t_f, xtravel, time, ytravel) tuples of the published rows. (Three panels: no ``ax=``.)
    """
    fig = _figure((6.4, 6.4))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, vals, q, k in zip(axes, (xtravel, time_ms, ytravel), ("xtravel_mm", "time_ms", "ytravel_mm"), (1, 2, 3)):
        ax.plot(t_f, vals, "-", color="C0", lw=1.5, label="this model")
        if thesis_points:
            ax.plot([p[0] for p in thesis_points], [p[k] for p in thesis_points], "o", color="C3", mfc="none",
                    mew=1.5, label="thesis (published row)")
        ax.set_ylabel(_LABELS[q], fontsize=8)
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("friction torque t_f at joint 3 (dyne*cm)")
    return _done(fig, path, True)

"""The sweep's command-line values: grids, models, formats, a torque range and the --trajectory run.

Each parser takes the text a user typed and returns numbers or names, or raises a
one-line :class:`~beetleleg_gen.errors.InputError` naming the option, the value and
what is allowed.

Examples
--------
>>> parse_values("--x-mm", "4:14:2")
array([ 4.,  6.,  8., 10., 12., 14.])
>>> parse_values("--torque", "1400,1300")
array([1300., 1400.])
"""

from __future__ import annotations

import math

import numpy as np

from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import get_model, model_names

__all__ = ["parse_values", "parse_models", "parse_formats", "parse_range", "parse_trajectory", "FORMATS",
           "DEFAULT_FORMATS", "MAX_VALUES"]

#: what ``--format`` may list, in the order files are written: tables as csv, parquet and/or netcdf
#: (beetleleg_gen.tidy), the report, the figures, results.json
FORMATS = ("csv", "parquet", "netcdf", "md", "png", "json")
#: what is written when ``--format`` is not given
DEFAULT_FORMATS = ("csv", "md", "png", "json")
#: most values one grid option may expand to
MAX_VALUES = 100_000


def _number(name: str, text: str, whole: str) -> float:
    """One item of option ``name``'s value ``whole``, as a float."""
    t = text.strip()
    if not t:
        raise InputError(f"{name} = {whole!r} has an empty item: give numbers like 6,10,14 or START:STOP:STEP")
    try:
        return float(t)
    except ValueError:
        raise InputError(f"{name} = {whole!r}: {t!r} is not a number") from None


def _range_values(name: str, text: str) -> np.ndarray:
    """The values of an inclusive range ``START:STOP:STEP``."""
    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(f"{name} = {text!r}: a range is START:STOP:STEP (inclusive), e.g. 4:14:1")
    start, stop, step = (_number(name, p, text) for p in parts)
    for v in (start, stop, step):
        if not math.isfinite(v):
            raise InputError(f"{name} = {text!r}: range bounds and step must be finite numbers")
    if not step > 0:
        raise InputError(f"{name} = {text!r}: step {step:g} must be > 0")
    if stop < start:
        raise InputError(f"{name} = {text!r} is reversed: START {start:g} must be <= STOP {stop:g}")
    n = int(math.floor((stop - start) / step + 1e-9))
    if n + 1 > MAX_VALUES:
        raise InputError(f"{name} = {text!r} gives {n + 1} values; at most {MAX_VALUES} allowed")
    return np.round(start + step * np.arange(n + 1, dtype=float), 12)


def parse_values(name: str, text: str, *, nonnegative: bool = False, allow_inf: bool = False) -> np.ndarray:
    """Values of a grid option: a list ``6,10,14`` or an inclusive range ``START:STOP:STEP``.

    Parameters
    ----------
    name : str
        The option, for messages (``--x-mm``).
    text : str
        What the user gave.
    nonnegative : bool
        Refuse values below 0.
    allow_inf : bool
        Accept ``inf`` (positive only), e.g. a friction torque that never slips.

    Returns
    -------
    numpy.ndarray
        The values sorted, each once (``-0.0`` as ``0.0``).

    Raises
    ------
    InputError
        Empty, reversed range, step <= 0, NaN or inf (unless ``allow_inf``), negative
        (with ``nonnegative``) or more than :data:`MAX_VALUES` values; the message
        names the option, the value and what is allowed.

    Examples
    --------
    >>> parse_values("--friction", "inf,10,10", nonnegative=True, allow_inf=True)
    array([10., inf])
    >>> parse_values("--y-mm", "12:8:2")
    Traceback (most recent call last):
    ...
    beetleleg_gen.errors.InputError: --y-mm = '12:8:2' is reversed: START 12 must be <= STOP 8
    """
    if not text.strip():
        raise InputError(f"{name} is empty: give a list like 6,10,14 or an inclusive range START:STOP:STEP")
    if ":" in text:
        vals = _range_values(name, text)
    else:
        vals = np.array([_number(name, p, text) for p in text.split(",")], dtype=float)
    for v in vals:
        if math.isnan(v):
            raise InputError(f"{name} = {text!r}: nan is not allowed, give finite numbers")
        if math.isinf(v) and not (allow_inf and v > 0):
            raise InputError(f"{name} = {text!r}: {v} is not allowed, give finite numbers")
        if nonnegative and v < 0:
            raise InputError(f"{name} = {text!r}: {v:g} is negative; allowed: values >= 0")
    vals = np.unique(vals + 0.0)  # + 0.0: -0.0 -> 0.0
    if len(vals) > MAX_VALUES:
        raise InputError(f"{name} = {text!r} gives {len(vals)} values; at most {MAX_VALUES} allowed")
    return vals


def _model_order(name: str):
    """Sort key: fewer links first, then by name."""
    return (get_model(name).n, name)


def parse_models(values: list[str] | None) -> list[str]:
    """Model names from repeated or comma-separated ``--model`` values, in a fixed order.

    Parameters
    ----------
    values : list of str or None
        The ``--model`` values as given; None or empty: every model (not the variants).

    Returns
    -------
    list of str
        Each model once, fewer links first.

    Examples
    --------
    >>> parse_models(None)
    ['two-link', 'three-link']
    >>> parse_models(["three-link,two-link", "two-link"])
    ['two-link', 'three-link']
    """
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


def parse_formats(text: str) -> tuple[str, ...]:
    """The ``--format`` value: a comma list of csv, parquet, netcdf, md, png, json.

    Returns
    -------
    tuple of str
        The formats chosen, in the order of :data:`FORMATS`.

    Examples
    --------
    >>> parse_formats("json, csv")
    ('csv', 'json')
    """
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise InputError(f"--format is empty; allowed: {','.join(FORMATS)}")
    for t in items:
        if t not in FORMATS:
            raise InputError(f"--format {t!r} is not a format; allowed: {', '.join(FORMATS)}")
    return tuple(f for f in FORMATS if f in items)


def parse_range(name: str, text: str) -> tuple[float, float]:
    """A torque range ``LO:HI`` (dyne*cm): LO < HI, both finite.

    Examples
    --------
    >>> parse_range("--tune-range", "100:4000")
    (100.0, 4000.0)
    """
    parts = text.split(":")
    if len(parts) != 2:
        raise InputError(f"{name} = {text!r}: give LO:HI, e.g. 100:4000 (dyne*cm)")
    lo, hi = (_number(name, p, text) for p in parts)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"{name} = {text!r}: LO and HI must be finite numbers")
    if not hi > lo:
        raise InputError(f"{name} = {text!r} is reversed or empty: LO must be < HI")
    return lo, hi


def parse_trajectory(text: str | None) -> tuple[float, float, float | None] | None:
    """The ``--trajectory`` value ``X,Y[,T2]`` (mm, mm, dyne*cm); None when not given.

    Returns
    -------
    tuple or None
        ``(x_mm, y_mm, T2)``, T2 None when left out (the tuned one is used).

    Examples
    --------
    >>> parse_trajectory("6,8")
    (6.0, 8.0, None)
    >>> parse_trajectory("6,8,1400")
    (6.0, 8.0, 1400.0)
    """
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

"""The checks a spec's values pass, and the error they raise.

Every field of a spec (:mod:`beetleleg_gen.derive.spec`) is read through one of
these: a table's keys (:func:`_check_keys`, with a near miss suggested by
:func:`_did_you_mean`), a finite number within bounds, a non-empty string, free
text on one line, a time profile of knots, names unique within their kind. Each
refuses a bad value with a :class:`SpecError` whose message is one line naming
the file, the field and the value (:func:`_fail`).

Examples
--------
>>> try:
...     _number("two_link.toml: link 1", "length_mm", -3, positive=True)
... except SpecError as exc:
...     print(exc)
two_link.toml: link 1: length_mm = -3 must be > 0
"""

from __future__ import annotations

import difflib
import math

__all__ = ["SpecError", "MAX_PROFILE_KNOTS"]


#: most knots a spec's default torque profile may have
MAX_PROFILE_KNOTS = 1000


class SpecError(ValueError):
    """A malformed geometry spec; the message is one line naming file, field and value."""


def _fail(where: str, msg: str) -> SpecError:
    return SpecError(f"{where}: {msg}")


def _did_you_mean(name: str, allowed) -> str:
    """`` (did you mean 'length_mm'?)`` for a near miss among ``allowed`` (difflib), else empty."""
    close = difflib.get_close_matches(name, sorted(allowed), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _check_keys(where: str, table: object, allowed: set[str], required: set[str]) -> dict:
    if not isinstance(table, dict):
        raise _fail(where, f"expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(where, f"unknown field {unknown[0]!r}{_did_you_mean(unknown[0], allowed - set(table))}; "
                           f"allowed: {', '.join(sorted(allowed))}")
    missing = sorted(required - set(table))
    if missing:
        raise _fail(where, f"missing field {missing[0]!r}; required: {', '.join(sorted(required))}")
    return table


def _number(where: str, key: str, value: object, *, positive: bool = False,
            lo: float | None = None, hi: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(where, f"{key} = {value!r} is not a number")
    x = float(value)
    if not math.isfinite(x):
        raise _fail(where, f"{key} = {value!r} must be finite")
    if positive and x <= 0:
        raise _fail(where, f"{key} = {value!r} must be > 0")
    if lo is not None and x < lo or hi is not None and x > hi:
        raise _fail(where, f"{key} = {value!r} must be within [{lo}, {hi}]")
    return x


def _string(where: str, key: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise _fail(where, f"{key} = {value!r} must be a non-empty string")
    return value


def _text(where: str, key: str, value: object) -> str:
    """Free text (title, source, note): printable, one line."""
    text = _string(where, key, value)
    bad = next((ch for ch in text if not ch.isprintable()), None)
    if bad is not None:
        raise _fail(where, f"{key} = {text!r} is not allowed: it contains {bad!r} (U+{ord(bad):04X}); "
                           "use printable text on one line (no newlines, tabs or other control characters)")
    return text


def _unique(path: str, label: str, names) -> None:
    seen = set()
    for name in names:
        if name in seen:
            raise _fail(path, f"{label} {name!r} is used twice: {label}s must be unique")
        seen.add(name)


def _profile(where: str, value: object, key: str = "profile_ms_torque",
             what: str = "torque") -> tuple[tuple[float, float], ...]:
    """A joint's ``profile_ms_torque`` (or a muscle's ``excitation_ms``): [[t_ms, value], ...], 1 to
    MAX_PROFILE_KNOTS knots, times >= 0 increasing."""
    if not isinstance(value, list) or not 1 <= len(value) <= MAX_PROFILE_KNOTS:
        raise _fail(where, f"{key} = {value!r} must be a list of 1 to {MAX_PROFILE_KNOTS} "
                           f"[time_ms, {what}] pairs, e.g. [[0, 0], [20, 1]]")
    knots: list[tuple[float, float]] = []
    for k, pt in enumerate(value):
        if not isinstance(pt, list) or len(pt) != 2:
            raise _fail(where, f"{key}[{k}] = {pt!r} must be a [time_ms, {what}] pair")
        t = _number(where, f"{key}[{k}][0]", pt[0], lo=0.0)
        v = _number(where, f"{key}[{k}][1]", pt[1])
        if knots and not t > knots[-1][0]:
            raise _fail(where, f"{key}[{k}] at {t:g} ms: times must increase "
                               f"(the knot before is at {knots[-1][0]:g} ms)")
        knots.append((t, v))
    return tuple(knots)

"""Progress of long commands on stderr, through ``tqdm``: a bar per task with its rate and time left.

Every long command (``sweep``, the tuning inside it, ``forensics``, ``bench``,
``derive``) draws its progress through one :class:`Progress`: enabled when
stderr is a terminal or ``--progress`` is given (:func:`wanted`), silent
otherwise, and never on stdout, so a command's JSON there stays clean.

A task is either a callback ``update(done, total)`` (:meth:`Progress.task`:
what :func:`~beetleleg_gen.batch.run_batch` and :func:`~beetleleg_gen.tune.tune`
take as ``progress=``) or an iteration (:meth:`Progress.iterate`).

Examples
--------
>>> import io
>>> buf = io.StringIO()
>>> update = Progress(True, buf).task("tune two-link")
>>> update(1, 2); update(2, 2)
>>> last = buf.getvalue().split("\\r")[-1]
>>> last.startswith("tune two-link") and "100.0%" in last and "2/2" in last and "/s]" in last
True
>>> Progress(False).task("tune two-link") is None
True
>>> list(Progress(False).iterate("specs", [1, 2]))
[1, 2]
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

__all__ = ["Progress", "Counter", "wanted", "BAR_FORMAT"]

#: one line: what, how far, the bar, count, elapsed < remaining, rate
BAR_FORMAT = "{desc:<28.28s} {percentage:5.1f}% |{bar:24}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}, {rate_fmt}]"


def wanted(flag: bool, stream=None) -> bool:
    """Draw progress: ``flag`` (``--progress``) or ``stream`` (default stderr) is a terminal."""
    stream = stream or sys.stderr
    return bool(flag) or bool(getattr(stream, "isatty", lambda: False)())


class Progress:
    """Progress bars on a stream (stderr by default), drawn only when enabled.

    Parameters
    ----------
    enabled : bool
        Draw at all (a command line: :func:`wanted`).
    stream : file, optional
        Where to draw; default ``sys.stderr``.
    unit : str
        What is counted (``runs``, ``hypotheses`` ...), in the rate.
    """

    def __init__(self, enabled: bool, stream=None, unit: str = "case"):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.unit = unit

    def _bar(self, label: str, total: int | None, unit: str | None = None):
        from tqdm import tqdm

        return tqdm(total=total, desc=label, file=self.stream, unit=unit or self.unit, bar_format=BAR_FORMAT,
                    dynamic_ncols=False, ncols=120, ascii=" #", leave=True, mininterval=0.2)

    def task(self, label: str, unit: str | None = None):
        """A ``progress(done, total)`` callback for one task, or None when disabled.

        ``unit`` names what is counted (default the :class:`Progress`'s).

        The batch and tuning functions take it as ``progress=``; the bar is
        closed (its line ended) when ``done`` reaches ``total``.
        """
        if not self.enabled:
            return None
        state = {"bar": None}

        def update(done: int, total: int):
            """Move the bar to ``done`` of ``total``."""
            bar = state["bar"]
            if bar is None or bar.total != total:
                if bar is not None:
                    bar.close()
                bar = state["bar"] = self._bar(label, total, unit)
            bar.update(max(0, done - bar.n))
            if done >= total:
                bar.close()
                state["bar"] = None
        return update

    def iterate(self, label: str, items, total: int | None = None, unit: str | None = None):
        """``items``, drawing a bar as they are consumed (just ``items`` when disabled)."""
        if not self.enabled:
            yield from items
            return
        total = total if total is not None else (len(items) if hasattr(items, "__len__") else None)
        bar = self._bar(label, total, unit)
        try:
            for item in items:
                yield item
                bar.update(1)
        finally:
            bar.close()


@dataclass
class Counter:
    """Runs made, for the runs-per-second line.

    Examples
    --------
    >>> c = Counter()
    >>> c.runs += 3
    >>> c
    Counter(runs=3)
    """

    runs: int = 0

"""What a sweep tells the user while it runs: a progress bar per task and the count of runs made.

Examples
--------
>>> import io
>>> buf = io.StringIO()
>>> update = Progress(True, buf).task("tune two-link")
>>> update(1, 2); update(2, 2)
>>> buf.getvalue().splitlines()[-1].split("\\r")[-1]
'tune two-link                [##############################] 100.0% 2/2'
>>> Progress(False).task("tune two-link") is None
True
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

__all__ = ["Progress", "Counter"]


class Progress:
    """A one-line progress bar on a stream (stderr by default), drawn only when enabled.

    Parameters
    ----------
    enabled : bool
        Draw at all (the CLI: ``--progress`` or stderr is a terminal).
    stream : file, optional
        Where to draw; default ``sys.stderr``.
    """

    def __init__(self, enabled: bool, stream=None):
        self.enabled = enabled
        self.stream = stream or sys.stderr

    def task(self, label: str):
        """A ``progress(done, total)`` callback for one task, or None when disabled.

        The batch and tuning functions take it as ``progress=``; the bar ends
        with a newline when ``done`` reaches ``total``.
        """
        if not self.enabled:
            return None

        def update(done: int, total: int):
            """Redraw the bar at ``done`` of ``total``."""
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
    """Runs made, for the runs-per-second line.

    Examples
    --------
    >>> c = Counter()
    >>> c.runs += 3
    >>> c
    Counter(runs=3)
    """

    runs: int = 0

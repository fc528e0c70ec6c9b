"""Clocks: calls per repeat, repeats interleaved across contenders, medians and spreads, rates and
paired ratios, how busy other processes kept the cores, and the bench's progress log.

Examples
--------
>>> t = Timing([2.0, 1.0, 3.0], calls_per_repeat=10)
>>> t.median, round(t.spread, 3)
(2.0, 1.0)
>>> rate(t, runs=4, steps=400)["us_per_run"]
500000.0
>>> paired(Timing([1.0, 2.0], 1), Timing([2.0, 2.0], 1))
{'median': 1.5, 'min': 1.0, 'max': 2.0}
>>> sorted(time_interleaved({"a": lambda: None, "b": lambda: None}, repeats=2, min_time=0.0))
['a', 'b']
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["CpuMeter", "Timing", "time_call", "time_interleaved", "rate", "paired", "log"]

_T0 = time.monotonic()


def log(msg: str) -> None:
    """One progress line on stderr, with the seconds since the bench was imported."""
    print(f"[{time.monotonic() - _T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


class CpuMeter:
    """How many cores other processes kept busy while we measured: the machine's busy CPU time
    (/proc/stat) minus this process's and its children's, over the wall time. ``None`` off Linux."""

    def __init__(self):
        self.start = self._sample()

    @staticmethod
    def _sample():
        try:
            f = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
        except (OSError, ValueError, IndexError):
            return None
        busy = (sum(f[:8]) - f[3] - f[4]) / os.sysconf("SC_CLK_TCK")   # all but idle and iowait
        t = os.times()
        return time.monotonic(), busy, t.user + t.system + t.children_user + t.children_system

    def other_cores(self) -> float | None:
        """Cores kept busy by other processes since this meter was made (average)."""
        end = self._sample()
        if self.start is None or end is None or end[0] - self.start[0] <= 0:
            return None
        wall = end[0] - self.start[0]
        return max(0.0, ((end[1] - self.start[1]) - (end[2] - self.start[2])) / wall)


@dataclass
class Timing:
    """Seconds per call of a timed function: median and spread over repeats."""

    per_call_s: list[float]
    calls_per_repeat: int

    @property
    def median(self) -> float:
        return statistics.median(self.per_call_s)

    @property
    def spread(self) -> float:
        """(max - min) / median over the repeats."""
        return (max(self.per_call_s) - min(self.per_call_s)) / self.median if self.median > 0 else math.nan

    def to_dict(self) -> dict:
        return {"median_s": self.median, "min_s": min(self.per_call_s), "max_s": max(self.per_call_s),
                "spread": self.spread, "repeats": len(self.per_call_s), "calls_per_repeat": self.calls_per_repeat}


def time_interleaved(fns: dict, repeats: int, min_time: float) -> dict:
    """Time several functions with their repeats interleaved (a, b, c, a, b, c, ...), so that a change
    of the machine's load hits every contender alike; calls per repeat calibrated per function (one
    repeat takes at least ``min_time`` seconds).

    Returns
    -------
    dict
        The keys of ``fns``, each with its :class:`Timing`.
    """
    calls = {}
    for k, fn in fns.items():
        t0 = time.perf_counter()
        fn()
        once = time.perf_counter() - t0
        calls[k] = max(1, int(math.ceil(min_time / max(once, 1e-9))))
    per: dict = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            n = calls[k]
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            per[k].append((time.perf_counter() - t0) / n)
    return {k: Timing(per[k], calls[k]) for k in fns}


def time_call(fn, repeats: int, min_time: float) -> Timing:
    """Time ``fn()`` alone: calibrate calls per repeat so that one repeat takes >= min_time, then repeat."""
    return time_interleaved({"fn": fn}, repeats, min_time)["fn"]


def rate(timing: Timing, runs: int, steps: int) -> dict:
    """Runs and steps per second, microseconds per run and nanoseconds per step at the median time."""
    t = timing.median
    return {"runs_per_s": runs / t, "steps_per_s": steps / t, "us_per_run": 1e6 * t / runs,
            "ns_per_step": 1e9 * t / steps if steps else math.nan, "runs": runs, "steps": steps,
            "timing": timing.to_dict()}


def paired(ta: Timing, tb: Timing, work_a: float = 1.0, work_b: float = 1.0) -> dict:
    """Throughput of a over b, repeat by repeat (the repeats were interleaved): median, min, max."""
    r = [(work_a / a) / (work_b / b) for a, b in zip(ta.per_call_s, tb.per_call_s)]
    return {"median": statistics.median(r), "min": min(r), "max": max(r)}

"""The machine a bench ran on: CPU and its SIMD flags, cores, load average, and the versions that matter
for the timings.

Examples
--------
>>> load = loadavg()
>>> load is None or len(load) == 3
True
>>> first_line(["no-such-command-xyz"]) is None
True
"""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path

__all__ = ["first_line", "loadavg", "machine_info"]


def first_line(cmd) -> str | None:
    """The first line a command prints (``gcc --version``), or None when it cannot run or fails."""
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout or r.stderr).splitlines()[0].strip() if r.returncode == 0 and (r.stdout or r.stderr) else None


def loadavg() -> list[float] | None:
    """The 1, 5 and 15 minute load averages (None off Linux)."""
    try:
        return [float(v) for v in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return None


def _cpu() -> tuple[str | None, set]:
    cpu = None
    flags = set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and cpu is None:
                cpu = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return cpu, flags


def _versions(cc: str) -> dict:
    import llvmlite
    import numba
    import numpy as np

    versions = {"python": platform.python_version(), "numba": numba.__version__,
                "llvmlite": llvmlite.__version__, "numpy": np.__version__}
    for mod in ("scipy", "sympy"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    versions["gcc"] = first_line([cc, "--version"])
    return versions


def machine_info(cc: str = "gcc") -> dict:
    """CPU model, cores, load and the versions that matter for the timings."""
    import numba

    cpu, flags = _cpu()
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    return {
        "cpu": cpu or platform.processor() or "unknown",
        "simd": sorted(f for f in flags if f in ("avx", "avx2", "fma", "avx512f")),
        "cores": os.cpu_count(),
        "cores_usable": affinity,
        "numba_threads": int(numba.config.NUMBA_NUM_THREADS),
        "loadavg_start": loadavg(),
        "platform": platform.platform(),
        "versions": _versions(cc),
    }

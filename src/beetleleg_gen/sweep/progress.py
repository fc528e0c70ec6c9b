"""What a sweep tells the user while it runs: :class:`~beetleleg_gen.progress.Progress` (tqdm bars with
rate and time left, on stderr) and the count of runs made -- shared with the other long commands.

Examples
--------
>>> Progress(False).task("tune two-link") is None
True
"""

from __future__ import annotations

from beetleleg_gen.progress import Counter, Progress

__all__: list[str] = []      # Progress and Counter are beetleleg_gen.progress's, imported here as before

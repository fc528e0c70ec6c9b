"""``python -m beetleleg_gen.sweep``: see :mod:`beetleleg_gen.sweep.cli`."""

import sys

from beetleleg_gen.cli import run_cli
from beetleleg_gen.sweep.cli import PROG, main

__all__: list[str] = []

if __name__ == "__main__":
    sys.exit(run_cli(PROG, main))

"""``python -m beetleleg_gen.bench``: see :mod:`beetleleg_gen.bench.cli`."""

import sys

from beetleleg_gen.bench.cli import run

__all__: list[str] = []

if __name__ == "__main__":
    sys.exit(run())

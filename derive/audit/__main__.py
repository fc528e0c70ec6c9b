"""``python -m beetleleg_gen.derive.audit``: the same command as ``python -m beetleleg_gen.audit``."""

import sys

from beetleleg_gen.cli import run_cli
from beetleleg_gen.derive.audit.cli import PROG, main

if __name__ == "__main__":
    sys.exit(run_cli(PROG, main))

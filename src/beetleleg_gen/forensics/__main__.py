"""``python -m beetleleg_gen.forensics`` (see :mod:`beetleleg_gen.forensics.cli`)."""

import sys

from beetleleg_gen.cli import run_cli
from beetleleg_gen.forensics.cli import main

if __name__ == "__main__":
    sys.exit(run_cli("beetleleg_gen.forensics", main))

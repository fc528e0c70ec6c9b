"""``python -m beetleleg_gen``: the command ``beetleleg`` (see :mod:`beetleleg_gen.commands`)."""

import sys

from beetleleg_gen.commands import main

if __name__ == "__main__":
    sys.exit(main())

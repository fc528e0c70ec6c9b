"""``python -m beetleleg_gen.audit``: the command name of :mod:`beetleleg_gen.derive.audit`.

The audit -- engine, consequences, rendering and command line -- lives in that
package (``derive/audit/``); this module keeps the short command of
``make audit`` and re-exports its entry points.

Examples
--------
>>> from beetleleg_gen.derive import audit
>>> main is audit.main and render_markdown is audit.render_markdown
True
"""

from __future__ import annotations

import sys

from beetleleg_gen.cli import run_cli
from beetleleg_gen.derive.audit import consequences, main, render_markdown
from beetleleg_gen.derive.audit.cli import PROG

__all__ = ["consequences", "main", "render_markdown"]

if __name__ == "__main__":
    sys.exit(run_cli(PROG, main))

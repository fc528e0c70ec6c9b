"""``python -m beetleleg_gen.audit`` (or ``python -m beetleleg_gen.derive.audit``): the command.

Runs the audit and its consequences and writes :data:`~.render.OUTPUTS`
(``audit.md``, ``audit.json``) into ``--out`` (default ``out/audit``),
atomically (:class:`~beetleleg_gen.output.OutputFolder`, with its
``manifest.json``). An unusable ``--out`` is refused in one line, exit
status 2, before the (slow) audit starts.

Examples
--------
>>> _parser().parse_args([]).out
'out/audit'
"""

from __future__ import annotations

import time

from beetleleg_gen.cli import ArgumentParser
from beetleleg_gen.derive.audit.consequences import consequences
from beetleleg_gen.derive.audit.engine import run_audit
from beetleleg_gen.derive.audit.render import OUTPUTS
from beetleleg_gen.output import OutputFolder

__all__ = ["DESCRIPTION", "PROG", "main"]

#: the command's name (in usage and error lines, and the ``tool`` of manifest.json)
PROG = "beetleleg_gen.audit"
#: the first line of ``--help``
DESCRIPTION = "``python -m beetleleg_gen.audit``: the thesis's printed algebra against our derivation."


def _parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROG, description=DESCRIPTION)
    parser.add_argument("--out", default="out/audit", help="output folder (default out/audit)")
    return parser


def main(argv=None) -> int:
    """Command-line entry point.

    Parameters
    ----------
    argv : list of str, optional
        Defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status (0).
    """
    args = _parser().parse_args(argv)
    t0 = time.perf_counter()
    folder = OutputFolder(args.out, tool="beetleleg_gen.audit")   # checks --out before the (slow) audit
    with folder:
        result = run_audit()
        result["consequences"] = consequences()
        for name, render in OUTPUTS.items():
            folder.write_text(name, render(result))
        target = folder.commit({"tool": PROG})
    dt = time.perf_counter() - t0
    print(f"audit: wrote {target}/ ({', '.join(OUTPUTS)}) in {dt:.1f} s")
    return 0

"""Shared command-line plumbing: one-line errors and exit codes."""

from __future__ import annotations

import argparse
import sys

__all__ = ["ArgumentParser", "run_cli"]


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse`` parser whose usage errors are one line and exit with status 2."""

    def error(self, message):  # noqa: D102 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def run_cli(prog: str, main, argv=None) -> int:
    """Run ``main(argv)``; turn an :class:`~beetleleg_gen.errors.InputError` into one line and status 2."""
    from beetleleg_gen.errors import InputError

    try:
        return int(main(argv) or 0)
    except InputError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130

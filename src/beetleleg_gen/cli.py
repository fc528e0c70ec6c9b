"""Shared command-line plumbing: one-line errors and exit codes."""

from __future__ import annotations

import argparse
import sys

__all__ = ["ArgumentParser", "run_cli", "output_file"]


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse`` parser whose usage errors are one line and exit with status 2."""

    def error(self, message):  # noqa: D102 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def output_file(text: str) -> str:
    """``type=`` of an option naming a file to write, checked when the arguments are parsed.

    Empty, a missing folder, a folder, a FIFO or a device: a one-line usage
    error (status 2) before anything runs -- see
    :func:`beetleleg_gen.output.file_target`.
    """
    from beetleleg_gen.errors import InputError
    from beetleleg_gen.output import file_target

    try:
        file_target(text, what="")
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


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

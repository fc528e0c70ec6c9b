"""The error a user's mistake raises: a one-line message, no traceback at the CLI."""

__all__ = ["InputError"]


class InputError(ValueError):
    """Bad input (a value out of range, an unknown name, an unreachable pose).

    The message is one line naming the value and what is allowed; the command
    line tools print it and exit with status 2.
    """

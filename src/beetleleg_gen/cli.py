"""Shared command-line plumbing: one-line errors, exit codes, SIGINT and SIGTERM.

:func:`run_cli` runs a tool's ``main``. An :class:`~beetleleg_gen.errors.InputError`
becomes one line and status 2. SIGINT and SIGTERM become one line
``PROG: interrupted (SIGINT)`` and status 128 + the signal number (130, 143),
after the tool's ``with OutputFolder(...)`` blocks have removed what they had
begun to write:

* While ``run_cli`` runs, both signals raise :class:`Interrupted` (a
  ``KeyboardInterrupt``) in the main thread, and the first one is also recorded
  for the whole process. A signal that arrives while a ``KeyboardInterrupt`` is
  already being handled (inside an ``except`` clause or a ``with`` block's
  exit, i.e. during the clean-up) is recorded but raises nothing more.
* Code that must not be cut in half -- taking the lock, renaming a finished
  folder into place, removing a temporary one -- runs under
  :func:`signals_deferred`: a signal there is recorded, and acted on after.
* An interrupt can be swallowed on the way: raised inside a weakref callback
  or a ``__del__`` (the garbage collector runs them anywhere), Python ignores
  it -- a sweep was seen to print "Exception ignored in ... WeakKeyDictionary"
  and exit 0 that way. The record still counts: the unraisable hook keeps Python's "Exception ignored"
  traceback off stderr, :class:`~beetleleg_gen.output.OutputFolder` stops at
  the next file written and refuses to commit (:func:`raise_if_interrupted`),
  and ``run_cli`` returns 130/143 even if ``main`` returned normally. (The
  computation in between still runs; a second signal stops it at once.)
* Before ``run_cli`` starts -- while ``python -m beetleleg_gen.sweep`` is still
  importing numpy and numba -- the package's ``__init__`` calls
  :func:`install_early_handlers` (only when one of :data:`CLI_MODULES` is being
  started with ``-m``): a signal then gives the same line and status at once,
  without a traceback (nothing has been written yet).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading

__all__ = ["ArgumentParser", "run_cli", "output_file", "Interrupted", "raise_if_interrupted",
           "signals_deferred", "install_early_handlers", "CLI_MODULES"]

#: the signals :func:`run_cli` turns into a clean exit
HANDLED = (signal.SIGINT, signal.SIGTERM)
#: modules run as ``python -m beetleleg_gen.NAME`` whose ``main`` goes through :func:`run_cli`
CLI_MODULES = ("simulate", "sweep", "optimize", "audit", "forensics", "bench", "warm")

_received: int | None = None     # the first handled signal (reset when run_cli returns)
_deferred = 0                    # depth of signals_deferred() blocks
_running = 0                     # depth of run_cli() calls
_early_prog: str | None = None   # set by install_early_handlers()
_early_said = False               # the early handler printed its line (its exit may have been swallowed)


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


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived while :func:`run_cli` ran; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def raise_if_interrupted() -> None:
    """Raise :class:`Interrupted` if a signal has been received (even if it was swallowed since)."""
    if _received is not None:
        raise Interrupted(_received)


@contextlib.contextmanager
def signals_deferred():
    """A block that SIGINT/SIGTERM do not cut: a signal inside is only recorded.

    Nothing is raised when the block ends; call :func:`raise_if_interrupted`
    after it where the run should stop.
    """
    global _deferred
    _deferred += 1
    try:
        yield
    finally:
        _deferred -= 1


def _message(prog: str, signum: int) -> str:
    return f"{prog}: interrupted ({signal.Signals(signum).name})"


class _EarlyExit(SystemExit):
    """A signal before :func:`run_cli` started: exit at once with 128 + its number."""

    def __init__(self, signum: int):
        super().__init__(128 + signum)
        self.signum = int(signum)


def _on_signal(signum, frame):
    global _received
    if _received is None:
        _received = signum
    if _deferred or isinstance(sys.exception(), (KeyboardInterrupt, _EarlyExit)):
        return                            # recorded; the interrupt being handled already stops the run
    if not _running:                      # `python -m beetleleg_gen.X` still importing: nothing written
        global _early_said
        if not _early_said:
            print(_message(_early_prog or "beetleleg_gen", signum), file=sys.stderr)
            _early_said = True
        raise _EarlyExit(signum)
    raise Interrupted(signum)


_next_unraisablehook = None


def _unraisable(unraisable):
    """Ours, raised where Python ignores exceptions (a weakref callback, a ``__del__``): not printed
    (it is recorded; the run stops at its next output file or at the commit). Once a signal has arrived,
    whatever else goes unraisable is its consequence too -- an object our interrupt left half-made (say
    llvmlite's, interrupted in its constructor) failing in its ``__del__`` -- and is not printed either:
    the run ends with its one line. Others: the previous hook."""
    if isinstance(unraisable.exc_value, (Interrupted, _EarlyExit)) or _received is not None:
        return
    (_next_unraisablehook or sys.__unraisablehook__)(unraisable)


def _install():
    """Our handlers for :data:`HANDLED` and our unraisable hook; returns what to restore (None off the
    main thread, where signal handlers cannot be set)."""
    global _next_unraisablehook
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = ({s: signal.signal(s, _on_signal) for s in HANDLED}, sys.unraisablehook)
    if sys.unraisablehook is not _unraisable:
        _next_unraisablehook, sys.unraisablehook = sys.unraisablehook, _unraisable
    return previous


def _restore(previous) -> None:
    if previous is not None:
        handlers, sys.unraisablehook = previous
        for s, handler in handlers.items():
            signal.signal(s, handler)


def install_early_handlers(prog: str | None = None) -> None:
    """Handle SIGINT/SIGTERM from now on if this process is ``python -m beetleleg_gen.NAME`` of a CLI.

    Called by ``beetleleg_gen/__init__.py`` while ``-m`` locates the module
    (``sys.argv[0] == "-m"``); does nothing in any other process. With
    ``prog`` (the ``beetleleg`` command, once it knows its subcommand): handle
    them from now on, naming ``prog``.
    """
    global _early_prog
    if prog is not None:
        _early_prog = prog
        _install()
        sys.excepthook = _early_excepthook
        return
    argv = list(getattr(sys, "orig_argv", []))
    module = None
    for i, a in enumerate(argv[1:], 1):
        if a == "-m" and i + 1 < len(argv):
            module = argv[i + 1]
            break
        if a.startswith("-m") and len(a) > 2:
            module = a[2:]
            break
    pkg, _, name = (module or "").partition(".")
    if pkg == "beetleleg_gen" and (name in CLI_MODULES or not name):   # not name: python -m beetleleg_gen
        _early_prog = f"python -m {module}"
        _install()
        sys.excepthook = _early_excepthook


def _early_excepthook(exc_type, exc, tb) -> None:
    """An error that ends the process after a signal arrived while the tool was still importing is that
    signal's doing -- an extension module turns the interrupt raised inside its import into another error
    (numpy's, interrupted while importing datetime, an ImportError) -- so the process ends as the early
    handler would: its one line (already said), status 128 + the signal's number, no traceback. Nothing
    has been written while importing. Any other error: Python's own report."""
    if _received is not None and not _running:
        if not _early_said:
            print(_message(_early_prog or "beetleleg_gen", _received), file=sys.stderr)
        sys.stderr.flush()
        os._exit(128 + _received)
    sys.__excepthook__(exc_type, exc, tb)


#: environment variables the kernels read, and what each allows
ENVIRONMENT = {"NUMBA_NUM_THREADS": "a whole number >= 1 (threads for the batch kernels)"}


def check_environment(environ=None) -> None:
    """Refuse a bad value of an environment variable the kernels read (one line naming it).

    numba would otherwise raise a traceback when the first parallel kernel loads.

    Examples
    --------
    >>> check_environment({"NUMBA_NUM_THREADS": "0"})
    Traceback (most recent call last):
    ...
    beetleleg_gen.errors.InputError: NUMBA_NUM_THREADS = '0' is not allowed: give a whole number >= 1 (threads for the batch kernels)
    """
    import os

    from beetleleg_gen.errors import InputError

    env = os.environ if environ is None else environ
    value = env.get("NUMBA_NUM_THREADS")
    if value is not None:
        try:
            ok = int(value.strip()) >= 1
        except ValueError:
            ok = False
        if not ok:
            raise InputError(f"NUMBA_NUM_THREADS = {value!r} is not allowed: give {ENVIRONMENT['NUMBA_NUM_THREADS']}")


def run_cli(prog: str, main, argv=None) -> int:
    """Run ``main(argv)`` and return the exit status.

    0 (or what ``main`` returns); 2 and one line ``PROG: error: ...`` for an
    :class:`~beetleleg_gen.errors.InputError`; 1 for a closed pipe; 130 / 143
    and one line ``PROG: interrupted (SIGINT)`` for SIGINT / SIGTERM (see the
    module's docstring). The signal handlers are in place only while it runs.
    """
    from beetleleg_gen.errors import InputError

    import warnings

    global _received, _running
    previous = _install()
    _running += 1
    caught = warnings.catch_warnings()
    caught.__enter__()
    warnings.simplefilter("always", UserWarning)      # every run's warning, even one said before
    warnings.showwarning = lambda message, category, *a, **k: print(f"{prog}: warning: {message}",
                                                                     file=sys.stderr)
    try:
        line = None
        try:
            raise_if_interrupted()        # one that arrived while the tool was importing, and was swallowed
            check_environment()
            code = int(main(argv) or 0)
        except InputError as exc:
            code, line = 2, f"{prog}: error: {exc}"
        except BrokenPipeError:
            code = 1
        except KeyboardInterrupt as exc:  # ours, or Python's own where ours are not installed
            if _received is None:
                _received = getattr(exc, "signum", signal.SIGINT)
        except Exception:
            if _received is None:
                raise
            # the interrupt, raised inside code that turned it into another error: an extension module's
            # import (numpy's, interrupted while importing datetime, fails with an ImportError)
        if _received is not None:         # also when main returned normally: an interrupt was swallowed
            code, line = 128 + _received, (None if _early_said else _message(prog, _received))
        with signals_deferred():
            if line:
                print(line, file=sys.stderr)
        return code
    finally:
        caught.__exit__(None, None, None)
        _running -= 1
        _received = None
        _restore(previous)

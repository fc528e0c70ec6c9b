"""Sweeps on a Dask cluster: ``sweep --dask local[:N]`` or ``--dask tcp://HOST:PORT``.

``local[:N]`` starts a :class:`distributed.LocalCluster` of ``N`` worker
processes (default: one per core, one thread each) for the sweep and stops it
after; ``tcp://HOST:PORT`` (or ``tls://``) uses the scheduler running there,
whose workers must have this package installed (each loads the kernels from its
numba cache). Each chunk of an :class:`~beetleleg_gen.execution.Executor` is
one task (:func:`~beetleleg_gen.execution.run_job`); the results come back as
they complete and are joined in case order, so the bytes written are those of a
local run.

Dask is optional (``pip install 'beetleleg_gen[dask]'``). A bad ``--dask``
value, a missing package and an address where no scheduler answers within
:data:`CONNECT_TIMEOUT_S` are one-line :class:`~beetleleg_gen.errors.InputError`\\ s,
raised before anything is written.

Examples
--------
>>> parse_dask("local:2"), parse_dask("local"), parse_dask("tcp://10.0.0.5:8786")
(('local', 2), ('local', None), ('address', 'tcp://10.0.0.5:8786'))
>>> parse_dask("local:0")
Traceback (most recent call last):
...
beetleleg_gen.errors.InputError: --dask 'local:0': N must be a whole number 1..256 (local:N worker processes)
"""

from __future__ import annotations

import contextlib
import logging
import re

from beetleleg_gen.errors import InputError

__all__ = ["parse_dask", "cluster", "completed", "CONNECT_TIMEOUT_S", "MAX_LOCAL_WORKERS"]

#: seconds to wait for a scheduler at an address before giving up
CONNECT_TIMEOUT_S = 10
#: most worker processes ``local:N`` starts
MAX_LOCAL_WORKERS = 256
_ALLOWED = "local, local:N (N worker processes) or a scheduler address tcp://HOST:PORT"


def parse_dask(text: str) -> tuple[str, object]:
    """``--dask``'s value: ``("local", N or None)`` or ``("address", "tcp://HOST:PORT")``.

    Raises
    ------
    InputError
        Anything else (one line naming the value and what is allowed).
    """
    t = text.strip()
    if t == "local":
        return "local", None
    if t.startswith("local:"):
        n = t[len("local:"):]
        if not re.fullmatch(r"[0-9]+", n) or not 1 <= int(n) <= MAX_LOCAL_WORKERS:
            raise InputError(f"--dask {text!r}: N must be a whole number 1..{MAX_LOCAL_WORKERS} "
                             "(local:N worker processes)")
        return "local", int(n)
    if re.fullmatch(r"(tcp|tls)://[^\s/:]+:[0-9]{1,5}", t):
        return "address", t
    raise InputError(f"--dask {text!r} is not allowed: give {_ALLOWED}")


def _require():
    try:
        import distributed
    except ImportError:
        raise InputError("--dask needs dask.distributed: pip install 'beetleleg_gen[dask]'") from None
    return distributed


@contextlib.contextmanager
def _quiet_logs():
    """Dask's own log lines (connection retries, worker start-up) kept off stderr."""
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, lv in zip(loggers, levels):
            lg.setLevel(lv)


@contextlib.contextmanager
def _workers_ignore_sigint():
    """Worker processes started inside ignore SIGINT (the disposition is inherited through their exec): a
    Ctrl-C in the terminal reaches the whole process group, and only this process should answer it (one
    line, 130; the workers stop when the cluster is closed) -- not each worker with its traceback. (A
    blocked signal mask is not inherited by them, so this process ignores SIGINT too while the cluster
    starts, a second or two; SIGTERM stays handled.)"""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def cluster(text: str, threads: int | None = None, timeout_s: float = CONNECT_TIMEOUT_S):
    """A :class:`distributed.Client` for ``--dask text``, closed (and a local cluster stopped) after.

    Yields ``(client, threads)``: the threads each chunk's batch kernels should
    use where it runs (``local:N``: the cores shared out, at least 1; an
    address: ``threads`` as given, None to leave the workers' setting).
    ``timeout_s``: how long to wait for the scheduler at an address.

    Raises
    ------
    InputError
        A bad value, dask missing, or no scheduler answering at the address.
    """
    kind, arg = parse_dask(text)
    distributed = _require()
    with _quiet_logs():
        if kind == "local":
            import os

            cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
            n = arg or cores
            with _workers_ignore_sigint():
                lc = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                              dashboard_address=None, silence_logs=logging.CRITICAL)
            with lc, distributed.Client(lc) as client:
                yield client, threads if threads is not None else max(1, cores // n)
            return
        try:
            client = distributed.Client(arg, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--dask {text!r}: no Dask scheduler answered there within {timeout_s:g} s "
                             f"({type(exc).__name__})") from None
        try:
            yield client, threads
        finally:
            client.close()


def completed(client, jobs: list, pending: list[int]):
    """``(index, result)`` of ``jobs[k]`` for ``k`` in ``pending``, run on ``client``'s workers, as they complete.

    Each job is its own task (``pure=False``: never merged with another). A task
    that fails raises its error here.
    """
    from distributed import as_completed

    from beetleleg_gen.execution import run_job

    futures = {client.submit(run_job, jobs[k], pure=False): k for k in pending}
    try:
        for fut in as_completed(list(futures)):
            yield futures[fut], fut.result()
    finally:
        for fut in futures:
            fut.cancel()

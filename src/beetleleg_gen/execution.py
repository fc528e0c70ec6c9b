"""Where a sweep's cases run: cut into chunks, each chunk checkpointed, run here or on a Dask cluster.

An :class:`Executor` takes what a study would give :func:`~beetleleg_gen.batch.run_batch`
and :func:`~beetleleg_gen.tune.tune` and cuts the cases into chunks of
``chunk_size``. Each chunk is one call of those functions -- here, or on a worker
of a Dask cluster (:mod:`beetleleg_gen.distributed`) -- and the chunks' results
are joined in case order (:func:`concat`). Every case runs on its own (a batch's
results do not depend on the other cases, nor on the thread count), so the
results, and the bytes a sweep writes of them, are the same whatever the chunk
size and wherever the chunks ran.

With :class:`~beetleleg_gen.checkpoint.Checkpoints`, each chunk's result is
saved as soon as it is complete, and a chunk saved by an earlier, interrupted
run of the same inputs is loaded instead of run again (``sweep --resume``).

Examples
--------
>>> from beetleleg_gen.settings import RunSettings
>>> whole = Executor(chunk_size=0).run_batch("two-link", [6.0, 8.0, 10.0], [8.0] * 3, 1400.0,
...                                          settings=RunSettings())
>>> parts = Executor(chunk_size=2).run_batch("two-link", [6.0, 8.0, 10.0], [8.0] * 3, 1400.0,
...                                          settings=RunSettings())
>>> parts.time_ms.tolist() == whole.time_ms.tolist(), parts.stop_reasons == whole.stop_reasons
(True, True)
>>> chunk_slices(5, 2)
[slice(0, 2, None), slice(2, 4, None), slice(4, 5, None)]
"""

from __future__ import annotations

import dataclasses
import hashlib
import pickle
from dataclasses import dataclass

import numpy as np

from beetleleg_gen.model_cache import spec_source

__all__ = ["Executor", "Job", "run_job", "concat", "chunk_slices", "DEFAULT_CHUNK"]

#: cases (runs, or tuned positions) per chunk by default
DEFAULT_CHUNK = 256


def chunk_slices(n: int, size: int) -> list[slice]:
    """``range(n)`` cut into slices of ``size`` (the last shorter); one slice when ``size`` <= 0."""
    if size <= 0 or n <= size:
        return [slice(0, n)]
    return [slice(a, min(a + size, n)) for a in range(0, n, size)]


@dataclass(frozen=True)
class Job:
    """One chunk's work: a ``run_batch`` (``kind="batch"``) or ``tune`` call, picklable for a worker.

    Attributes
    ----------
    kind : str
        ``batch`` or ``tune``.
    model : str
    x_mm, y_mm : numpy.ndarray
    T2 : numpy.ndarray or None
        Knee torques (``batch`` only).
    t_f : numpy.ndarray or None
        Friction torques, or None for the model's default.
    settings : RunSettings
    tune_settings : TuneSettings or None
    threads : int or None
        Threads for the batch kernels where the job runs (None: leave as set there).
    spec : tuple of str or None
        For a model loaded from a spec file: ``(file name, text)``, so that a worker that has not
        loaded it derives or finds it in its own model cache (:func:`beetleleg_gen.model_cache.spec_source`).
    """

    kind: str
    model: str
    x_mm: np.ndarray
    y_mm: np.ndarray
    T2: np.ndarray | None
    t_f: np.ndarray | None
    settings: object
    tune_settings: object = None
    threads: int | None = None
    spec: tuple[str, str] | None = None

    def digest(self) -> str:
        """sha256 of everything that decides the result (not ``threads``: results do not depend on it)."""
        h = hashlib.sha256()
        h.update(repr((self.kind, self.model, self.settings, self.tune_settings, self.spec)).encode())
        for a in (self.x_mm, self.y_mm, self.T2, self.t_f):
            h.update(b"none" if a is None else np.ascontiguousarray(a, dtype=np.float64).tobytes() + b"|")
        return h.hexdigest()


def run_job(job: Job):
    """Run one :class:`Job` (here or on a Dask worker); its :class:`BatchResult` or :class:`TuneResult`."""
    from beetleleg_gen.batch import run_batch, set_threads
    from beetleleg_gen.tune import tune

    if job.threads is not None:
        set_threads(job.threads)
    if job.spec is not None:
        from beetleleg_gen.model_cache import load_model_text

        load_model_text(*job.spec)
    if job.kind == "batch":
        return run_batch(job.model, job.x_mm, job.y_mm, job.T2, job.t_f, settings=job.settings)
    return tune(job.model, job.x_mm, job.y_mm, job.t_f, settings=job.tune_settings, run_settings=job.settings)


def _cat(values: list):
    v0 = values[0]
    if isinstance(v0, np.ndarray):
        return np.concatenate(values)
    if isinstance(v0, tuple):
        return tuple(x for v in values for x in v)
    if isinstance(v0, list):
        return [x for v in values for x in v]
    if isinstance(v0, dict):
        return {k: _cat([v[k] for v in values]) for k in v0}
    if any(pickle.dumps(v) != pickle.dumps(v0) for v in values[1:]):
        raise ValueError(f"chunks disagree on a field that is not per case: {v0!r}")
    return v0


def concat(parts: list):
    """Results of consecutive chunks joined into one, in order (per-case fields concatenated).

    Examples
    --------
    >>> from beetleleg_gen.batch import run_batch
    >>> a, b = run_batch("two-link", 6.0, 8.0, 1400.0), run_batch("two-link", 10.0, 8.0, 1400.0)
    >>> r = concat([a, b])
    >>> len(r), r.x_mm.tolist()
    (2, [6.0, 10.0])
    """
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    return type(first)(**{f.name: _cat([getattr(p, f.name) for p in parts]) for f in dataclasses.fields(first)})


def _cases(*arrays) -> tuple[int, list]:
    """The per-case arrays (scalars, lists or arrays) broadcast to one length ``n``; None stays None."""
    given = [np.asarray(a, dtype=np.float64).ravel() for a in arrays if a is not None]
    n = max([a.size for a in given] + [1])
    return n, [None if a is None else np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=np.float64).ravel()
                                                                           if np.ndim(a) else float(a), (n,)))
               for a in arrays]


class Executor:
    """Runs a study's batches and tunings in chunks: here (default) or on a Dask client; checkpointed.

    Parameters
    ----------
    chunk_size : int
        Cases per chunk (``<= 0``: one chunk per call, as a direct call would run it).
    checkpoints : Checkpoints, optional
        Where each chunk's result is saved, and loaded from on ``--resume``.
    client : distributed.Client, optional
        Run the chunks on this cluster's workers (else in this process).
    threads : int, optional
        Batch-kernel threads for each chunk where it runs (None: as set there).
    """

    def __init__(self, chunk_size: int = DEFAULT_CHUNK, *, checkpoints=None, client=None,
                 threads: int | None = None):
        self.chunk_size = chunk_size
        self.checkpoints = checkpoints
        self.client = client
        self.threads = threads
        self.tasks = 0          # calls so far: a chunk's checkpoint is named by (task, chunk)
        self.chunks_run = 0
        self.chunks_loaded = 0

    def run_batch(self, model: str, x_mm, y_mm, T2, t_f=None, *, settings, progress=None):
        """:func:`~beetleleg_gen.batch.run_batch` of these cases, chunked (``progress(done, total)`` per chunk)."""
        n, (x, y, t2, tf) = _cases(x_mm, y_mm, T2, t_f)
        spec = spec_source(model)
        return self._run(n, lambda sl: Job("batch", model, x[sl], y[sl], t2[sl], None if tf is None else tf[sl],
                                           settings, None, self.threads, spec), progress)

    def tune(self, model: str, x_mm, y_mm, t_f=None, *, settings, run_settings, progress=None):
        """:func:`~beetleleg_gen.tune.tune` at these positions, chunked."""
        n, (x, y, tf) = _cases(x_mm, y_mm, t_f)
        spec = spec_source(model)
        return self._run(n, lambda sl: Job("tune", model, x[sl], y[sl], None, None if tf is None else tf[sl],
                                           run_settings, settings, self.threads, spec), progress)

    def _run(self, n: int, job_of, progress):
        self.tasks += 1
        task = self.tasks
        slices = chunk_slices(n, self.chunk_size)
        jobs = [job_of(sl) for sl in slices]
        results = [None] * len(jobs)
        done = 0
        for k, job in enumerate(jobs):
            if self.checkpoints is not None:
                results[k] = self.checkpoints.load(task, k, job.digest())
            if results[k] is not None:
                self.chunks_loaded += 1
                done += len(job.x_mm)
        if progress is not None and done:
            progress(done, n)
        pending = [k for k in range(len(jobs)) if results[k] is None]
        for k, res in self._results(jobs, pending):
            results[k] = res
            self.chunks_run += 1
            if self.checkpoints is not None:
                self.checkpoints.save(task, k, jobs[k].digest(), res)
            done += len(jobs[k].x_mm)
            if progress is not None:
                progress(done, n)
        return concat(results)

    def _results(self, jobs, pending):
        """``(index, result)`` of the pending jobs as they complete (here: in order)."""
        if self.client is None:
            for k in pending:
                yield k, run_job(jobs[k])
            return
        from beetleleg_gen.distributed import completed

        yield from completed(self.client, jobs, pending)

"""A sweep's chunks saved as they complete, so that a killed sweep resumes where it was.

The checkpoints of a run into ``--out NAME`` live beside it, in the hidden
folder ``.NAME.chunks`` (never in ``NAME``, which appears only when complete):
``inputs.json`` (what the sweep was asked: models, grids, settings, the models'
input hashes, the chunk size) and one ``chunk-TTTT-KKKKK.pkl`` per completed
chunk (task ``T`` -- the study's ``T``-th batch or tuning call --, chunk ``K``),
each holding the digest of its own inputs beside its result. Every file is
written atomically (:func:`~beetleleg_gen.output.write_file`), so a kill leaves
whole chunks or none.

A run without ``--resume`` starts afresh (earlier checkpoints are removed);
``--resume`` loads the chunks that are there and refuses checkpoints of other
inputs, saying which input differs. The checkpoints are removed when the
output folder is in place.

Examples
--------
>>> import tempfile, pathlib
>>> root = pathlib.Path(tempfile.mkdtemp())
>>> cp = Checkpoints.open(root / "out", {"x_mm": "6,10"}, resume=False)
>>> cp.save(1, 0, "abc", [1.0, 2.0]); cp.load(1, 0, "abc"), cp.load(1, 1, "abc")
([1.0, 2.0], None)
>>> Checkpoints.open(root / "out", {"x_mm": "6,12"}, resume=True)
Traceback (most recent call last):
...
beetleleg_gen.errors.InputError: --resume: the checkpoints in '.out.chunks' are of other inputs (x_mm: '6,10' there, '6,12' now); run without --resume to start afresh
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
from pathlib import Path

from beetleleg_gen.cli import signals_deferred
from beetleleg_gen.errors import InputError
from beetleleg_gen.output import json_text, write_file

__all__ = ["Checkpoints", "checkpoint_folder"]

_INPUTS = "inputs.json"


def checkpoint_folder(target) -> Path:
    """``.NAME.chunks`` beside the output folder ``NAME``."""
    target = Path(target)
    return target.parent / f".{target.name[:200]}.chunks"


def _differences(there: dict, now: dict) -> str:
    keys = sorted(set(there) | set(now))
    diff = [f"{k}: {json.dumps(there.get(k))!r} there, {json.dumps(now.get(k))!r} now"
            for k in keys if there.get(k) != now.get(k)]
    diff = [d.replace('"', "") for d in diff]
    return "; ".join(diff[:3]) + (f"; and {len(diff) - 3} more" if len(diff) > 3 else "")


class Checkpoints:
    """The checkpoint folder of one run (see the module's docstring); make it with :meth:`open`."""

    def __init__(self, folder: Path, inputs: dict):
        self.folder = folder
        self.inputs = inputs
        self.found = 0                    # chunk files there when opened

    @classmethod
    def open(cls, target, inputs: dict, *, resume: bool) -> "Checkpoints":
        """The checkpoints of a run into ``target`` with ``inputs``, ready to save into.

        Call while holding the output folder's lock. ``resume``: keep the chunks
        there (refused when they are of other inputs); else remove them.

        Raises
        ------
        InputError
            ``resume`` and the checkpoints there are of other inputs, or unreadable.
        """
        folder = checkpoint_folder(target)
        inputs = json.loads(json_text(inputs))          # as stored: JSON types
        cp = cls(folder, inputs)
        if folder.is_dir() and resume:
            try:
                there = json.loads((folder / _INPUTS).read_text(encoding="utf-8"))
            except (OSError, ValueError):
                there = None
            if there is None:
                raise InputError(f"--resume: {folder.name!r} holds no readable {_INPUTS}; run without --resume "
                                 "to start afresh")
            if there != inputs:
                raise InputError(f"--resume: the checkpoints in {folder.name!r} are of other inputs "
                                 f"({_differences(there, inputs)}); run without --resume to start afresh")
            cp.found = sum(1 for p in folder.glob("chunk-*.pkl"))
            return cp
        if folder.exists() or folder.is_symlink():
            cp.remove()
        try:
            folder.mkdir()
        except OSError as exc:
            raise InputError(f"cannot make the checkpoint folder {str(folder)!r}: {exc.strerror or exc}") from None
        write_file(folder / _INPUTS, json_text(inputs), what="checkpoint")
        return cp

    def _path(self, task: int, chunk: int) -> Path:
        return self.folder / f"chunk-{task:04d}-{chunk:05d}.pkl"

    def load(self, task: int, chunk: int, digest: str):
        """The result saved for ``(task, chunk)``, or None; refused if it was run with other inputs.

        Raises
        ------
        InputError
            The chunk's own inputs differ from ``digest`` (same options, different cases).
        """
        path = self._path(task, chunk)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return None
        saved_digest, result = pickle.loads(data)
        if saved_digest != digest:
            raise InputError(f"--resume: checkpoint {path.name} in {self.folder.name!r} was run with other cases "
                             "than this run's; run without --resume to start afresh")
        return result

    def save(self, task: int, chunk: int, digest: str, result) -> None:
        """Save a completed chunk's result (atomically)."""
        write_file(self._path(task, chunk), pickle.dumps((digest, result), protocol=pickle.HIGHEST_PROTOCOL),
                   what="checkpoint")

    def remove(self) -> None:
        """Remove the checkpoint folder (the output is in place, or a fresh run begins)."""
        with signals_deferred():
            if self.folder.is_symlink() or self.folder.is_file():
                os.unlink(self.folder)
            else:
                shutil.rmtree(self.folder, ignore_errors=True)

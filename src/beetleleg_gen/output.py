"""Output files and folders that appear complete or not at all, and byte-stable file formats.

One file: :func:`write_file`
    ``path`` names a regular file to create or to replace. The data go into a
    temporary file beside it (``.NAME.tmp-PID-RANDOM``, created inside the
    ``try``), renamed over ``path`` when complete; an error or an interrupt
    removes it. A new file gets the mode the umask allows
    (``0o666 & ~umask``), a replaced one keeps its mode (and its owner where
    that may be set; other hard links to it keep the old data). A symbolic
    link is followed: the regular file it names is replaced and the link stays.
    Anything else at ``path`` -- a folder, a FIFO, a character or block device,
    a socket, a link to nothing -- is refused and left untouched, as are an
    empty path and a path whose folder does not exist. Every refusal and every
    ``OSError`` is an :class:`~beetleleg_gen.errors.InputError` of one line.

A folder: :class:`OutputFolder` writes into a hidden temporary folder next to the target
(same parent, so the final rename is atomic) and renames it into place on
:meth:`~OutputFolder.commit`, with ``manifest.json`` (every file's size and
sha256) written last. An error or an interrupt before that removes the
temporary folder: no partial folder is ever left looking complete. An existing
target is replaced only when it is empty or is itself a previous output of
this tool (it has our ``manifest.json``); anything else is refused.

Formats are fixed so that the same inputs give the same bytes: floats in CSV
as ``repr`` (shortest round-trip), missing values empty, JSON with sorted keys.

Examples
--------
>>> fmt(0.1 + 0.2), fmt(float("nan")), fmt(float("inf")), fmt(3), fmt(None)
('0.30000000000000004', '', 'inf', '3', '')
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import math
import os
import secrets
import shutil
import stat
import tempfile
from pathlib import Path

import numpy as np

from beetleleg_gen.errors import InputError

__all__ = ["OutputFolder", "write_file", "file_target", "fmt", "csv_text", "json_text", "GENERATOR"]

#: the ``generator`` key of our manifest.json; marks a folder this tool may replace
GENERATOR = "beetleleg_gen.sweep"


def fmt(value) -> str:
    """One CSV cell: floats by ``repr``, NaN/None empty, ``inf``/``-inf``, bools ``true``/``false``."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if math.isnan(x):
            return ""
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    return str(value)


def csv_text(rows: list[dict], columns: list[str]) -> str:
    """CSV text of ``rows`` with exactly ``columns`` (missing keys empty), ``\\n`` line ends."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([fmt(r.get(c)) for c in columns])
    return buf.getvalue()


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    return v


def json_text(obj, compact: bool = False) -> str:
    """JSON text with sorted keys, NaN as ``null`` and infinities as strings (``compact``: no indentation)."""
    if compact:
        return json.dumps(_jsonable(obj), sort_keys=True, separators=(",", ":"), allow_nan=False) + "\n"
    return json.dumps(_jsonable(obj), sort_keys=True, indent=1, allow_nan=False) + "\n"


# -- names beside a target ------------------------------------------------------------------

def _hidden(name: str, kind: str) -> str:
    """``.NAME.KIND``: a hidden name beside ``name`` (the name cut to 200 characters, within NAME_MAX)."""
    return f".{name[:200]}.{kind}"


def _unique(parent: Path, prefix: str) -> Path:
    """A fresh path ``PREFIX-PID-RANDOM`` in ``parent``: the pid says which process made it."""
    return parent / f"{prefix}-{os.getpid()}-{secrets.token_hex(6)}"


def _label(what: str, path) -> str:
    """How messages name a path: ``trajectory 'run.csv'`` (or just ``'run.csv'``)."""
    return f"{what} {os.fspath(path)!r}" if what else repr(os.fspath(path))


# -- one file -------------------------------------------------------------------------------

def file_target(path, what: str = "file") -> Path:
    """The regular file :func:`write_file` would write for ``path``, checked; nothing is written.

    ``path`` itself, or for a symbolic link the regular file it names (the
    policy is in the module docstring). ``what`` names the file in messages.

    Raises
    ------
    InputError
        An empty path, a missing folder, an existing path that is not a
        regular file nor a link to one (one line naming ``what`` and ``path``).
    """
    text = os.fspath(path)
    label = _label(what, text)
    if not text:
        raise InputError(f"{label} is empty: give a file path, e.g. run.csv")
    if text.endswith(os.sep):
        raise InputError(f"{label} names a folder: give a file path, e.g. run.csv")
    p, link = Path(text), False
    try:
        if p.is_symlink():
            p, link = Path(os.path.realpath(p)), True
        st = os.stat(p)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise InputError(f"{label} cannot be written: {exc.strerror or exc}") from None
    via = f" (the link's target {str(p)!r})" if link else ""
    if st is None and link:
        raise InputError(f"{label} is a symbolic link to {str(p)!r}, which does not exist: give a file path")
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise InputError(f"{label}{via} is {kind}: give a file path")
    if not p.parent.is_dir():
        raise InputError(f"{label}: folder {str(p.parent)!r} does not exist")
    return p


def write_file(path, data: bytes | str, what: str = "file") -> Path:
    """Write ``data`` (``str``: UTF-8) to the regular file ``path`` atomically; returns the file written.

    What is replaced, followed and refused is said in the module docstring;
    every refusal and ``OSError`` is an :class:`InputError` of one line.
    """
    target = file_target(path, what)
    if isinstance(data, str):
        data = data.encode("utf-8")
    tmp = None
    try:
        try:
            old = os.stat(target)
        except FileNotFoundError:
            old = None
        tmp = _unique(target.parent, _hidden(target.name, "tmp"))
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)   # the umask applies
        with open(fd, "wb") as fh:
            if old is not None:
                if (old.st_uid, old.st_gid) != (os.geteuid(), os.getegid()):
                    with contextlib.suppress(OSError):
                        os.fchown(fd, old.st_uid, old.st_gid)
                os.fchmod(fd, stat.S_IMODE(old.st_mode))
            fh.write(data)
            fh.flush()
            os.fsync(fd)
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        raise InputError(f"cannot write {_label(what, path)}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return target


class OutputFolder:
    """Write a folder of results atomically.

    Parameters
    ----------
    target : str or Path
        The folder to produce. Its parent is created if missing.

    Raises
    ------
    InputError
        When the target exists and is not empty nor a previous output of this
        tool, is not a folder, or its parent cannot be written.
    """

    def __init__(self, target):
        self.target = Path(target)
        self.files: dict[str, bytes] = {}
        self._check_target()
        parent = self.target.parent
        self._made_parents = []
        try:
            missing = [p for p in [parent, *parent.parents] if not p.exists()]
            for p in reversed(missing):
                p.mkdir()
                self._made_parents.append(p)
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.tmp-", dir=parent))
        except OSError as exc:
            self._remove_parents()
            raise InputError(f"--out {str(self.target)!r} cannot be written: {exc.strerror or exc} "
                             f"(give a folder whose parent is writable)") from None

    def _check_target(self):
        t = self.target
        if t.name in ("", ".", ".."):
            raise InputError(f"--out {str(t)!r} is not allowed: name a folder, e.g. out/sweep")
        if t.exists() or t.is_symlink():
            if not t.is_dir() or t.is_symlink():
                raise InputError(f"--out {str(t)!r} exists and is not a folder: choose a new folder")
            if any(t.iterdir()) and not self._is_ours(t):
                raise InputError(f"--out {str(t)!r} exists and is not an output of this tool (no manifest.json "
                                 f"from {GENERATOR}): choose a new or empty folder")

    @staticmethod
    def _is_ours(folder: Path) -> bool:
        try:
            data = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return False
        return isinstance(data, dict) and data.get("generator") == GENERATOR

    def _remove_parents(self):
        for p in reversed(self._made_parents):
            try:
                p.rmdir()
            except OSError:
                pass
        self._made_parents = []

    def write_text(self, name: str, text: str) -> None:
        """Add a text file (UTF-8, written now into the temporary folder)."""
        self.write_bytes(name, text.encode("utf-8"))

    def write_bytes(self, name: str, data: bytes) -> None:
        """Add a file by name (no sub-folders)."""
        if "/" in name or name.startswith(".") or name == "manifest.json":
            raise ValueError(f"bad output file name {name!r}")
        (self.tmp / name).write_bytes(data)
        self.files[name] = data

    def path(self, name: str) -> Path:
        """Temporary path for a file written by another library (e.g. matplotlib); call :meth:`adopt` after."""
        return self.tmp / name

    def adopt(self, name: str) -> None:
        """Register a file written at :meth:`path` (made readable like the others)."""
        path = self.tmp / name
        os.chmod(path, 0o644)
        self.files[name] = path.read_bytes()

    def commit(self, meta: dict) -> Path:
        """Write ``manifest.json`` (``meta`` + every file's size and sha256) and move the folder into place."""
        manifest = dict(meta)
        manifest["generator"] = GENERATOR
        manifest["files"] = {n: {"bytes": len(d), "sha256": hashlib.sha256(d).hexdigest()}
                             for n, d in sorted(self.files.items())}
        (self.tmp / "manifest.json").write_text(json_text(manifest), encoding="utf-8")
        os.chmod(self.tmp, 0o755)
        old = None
        if self.target.exists():
            self._check_target()
            old = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.old-", dir=self.target.parent))
            os.rmdir(old)
            os.replace(self.target, old)
        os.replace(self.tmp, self.target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.target

    def abort(self) -> None:
        """Remove the temporary folder (and parents this object created)."""
        shutil.rmtree(self.tmp, ignore_errors=True)
        self._remove_parents()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self.abort()
        return False

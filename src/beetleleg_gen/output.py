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

A folder: :class:`OutputFolder`
    Files go into a hidden temporary folder next to the target
    (``.NAME.tmp-PID-RANDOM``: same parent, so the final rename is atomic),
    renamed into place by :meth:`~OutputFolder.commit` with ``manifest.json``
    (the tool's tag, every file's size and sha256) written last. An error or
    an interrupt before that removes the temporary folder. While a run writes
    ``NAME`` it holds an exclusive ``flock`` on ``.NAME.lock`` beside it (the
    file holds its pid, and is removed when the run ends): a second run into
    the same folder is refused, naming the first one's pid. Temporary folders
    left by runs that were killed (SIGKILL, power loss) are removed by the next
    run into the same target: it holds the lock, and their pid is gone.
    An existing target is replaced only when it is empty, or when it holds
    exactly what the same tool wrote there: its ``manifest.json`` names that
    tool and lists every other file in it, unchanged. Anything else -- a file
    the manifest does not list (a user's ``notes.md``), a changed file,
    another tool's output -- is refused, naming it.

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
import errno
import fcntl
import hashlib
import io
import json
import math
import os
import re
import secrets
import shutil
import stat
from pathlib import Path

import numpy as np

from beetleleg_gen.cli import raise_if_interrupted, signals_deferred
from beetleleg_gen.errors import InputError

__all__ = ["OutputFolder", "write_file", "file_target", "fmt", "csv_text", "json_text"]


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



#: the one tag all tools wrote before each had its own; the audit's and the forensics' manifests
#: of that time say which they are in "tool"
_SHARED_TAG = "beetleleg_gen.sweep"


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


def _alive(pid: int) -> bool:
    """Whether a process ``pid`` exists (ours counts; one of another user's too)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except PermissionError:
        return True
    return True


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


# -- a folder -------------------------------------------------------------------------------

def _sha256(path: Path) -> str:
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def _replace_problem(folder: Path, tool: str) -> str | None:
    """Why ``tool`` may not replace the existing folder ``folder``, or None when it may."""
    names = sorted(os.listdir(folder))
    if not names:
        return None
    path = folder / "manifest.json"
    try:
        manifest = None if path.is_symlink() or not path.is_file() else json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        manifest = None
    owner = manifest.get("generator") if isinstance(manifest, dict) else None
    if owner == _SHARED_TAG and "tool" in manifest:
        owner = manifest["tool"]
    if not isinstance(owner, str) or not isinstance(manifest.get("files"), dict):
        return f"exists and is not an output of this tool (no manifest.json from {tool}): choose a new or empty folder"
    if owner != tool:
        return f"holds the output of {owner} (its manifest.json), not of {tool}: choose another folder"
    for name in names:
        if name == "manifest.json":
            continue
        info = manifest["files"].get(name)
        if not isinstance(info, dict):
            return f"holds {name!r}, which {tool} did not write there: move it away or choose another folder"
        path = folder / name
        if path.is_symlink() or not path.is_file() or path.stat().st_size != info.get("bytes") \
                or _sha256(path) != info.get("sha256"):
            return f"holds {name!r}, changed since {tool} wrote it: move it away or choose another folder"
    return None


class _Lock:
    """An exclusive ``flock`` on a small file that holds the owner's pid; the file goes on release."""

    def __init__(self, path: Path):
        self.path = path
        self.fd: int | None = None

    def acquire(self, target: Path) -> None:
        """Take the lock, or raise InputError naming the run that holds it."""
        for _ in range(100):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o666)
            try:
                info = os.fstat(fd)
                content = os.pread(fd, 64, 0)
                if not stat.S_ISREG(info.st_mode) or not re.fullmatch(rb"\d*\n?", content):
                    raise InputError(f"--out {str(target)!r}: {str(self.path)!r} is not a lock file of this "
                                     "tool: move it away")
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    pid = content.strip().decode() or "unknown"
                    raise InputError(f"--out {str(target)!r} is being written by another run (pid {pid}); "
                                     "wait or choose another folder") from None
                try:       # its previous owner may have removed the file between our open and flock
                    now = os.stat(self.path, follow_symlinks=False)
                except FileNotFoundError:
                    now = None
                if now is not None and (now.st_dev, now.st_ino) == (info.st_dev, info.st_ino):
                    os.ftruncate(fd, 0)
                    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
                    self.fd, fd = fd, None
                    return
            finally:
                if fd is not None:
                    os.close(fd)
        raise OSError(errno.EAGAIN, f"{self.path} keeps being replaced")

    def release(self) -> None:
        if self.fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)
            os.close(self.fd)
            self.fd = None


class OutputFolder:
    """Write a folder of results atomically, for one tool (the rules are in the module docstring).

    The constructor checks and writes nothing; entering the ``with`` block
    creates missing parents, takes the lock and makes the temporary folder;
    :meth:`commit` puts the folder in place; leaving the block without a
    commit (an error, an interrupt) removes all of it again::

        out = OutputFolder("out/sweep", tool="beetleleg_gen.sweep")
        with out:
            out.write_text("table.csv", text)
            out.commit({"kind": "thesis"})

    Parameters
    ----------
    target : str or Path
        The folder to produce. Missing parents are created (and removed if the run fails).
    tool : str
        The writing tool's tag (``beetleleg_gen.sweep``, ``beetleleg_gen.audit``, ...):
        ``manifest.json``'s ``generator``; only the same tool replaces the folder.

    Raises
    ------
    InputError
        When the target is not a folder, holds anything but the same tool's
        output (naming the first file that is not), its parent cannot be
        written, or another run is writing it.
    """

    def __init__(self, target, *, tool: str):
        self.target = Path(target)
        self.tool = tool
        self.files: dict[str, bytes] = {}
        self.tmp: Path | None = None
        self._lock: _Lock | None = None
        self._made_parents: list[Path] = []
        self._committed = False
        self._check_target()
        self._check_parent()

    def _check_target(self) -> None:
        t = self.target
        if t.name in ("", ".", ".."):
            raise InputError(f"--out {str(t)!r} is not allowed: name a folder, e.g. out/sweep")
        if t.is_symlink() or (t.exists() and not t.is_dir()):
            raise InputError(f"--out {str(t)!r} exists and is not a folder: choose a new folder")
        if t.is_dir():
            try:
                problem = _replace_problem(t, self.tool)
            except OSError as exc:
                problem = f"cannot be read: {exc.strerror or exc}"
            if problem:
                raise InputError(f"--out {str(t)!r} {problem}")

    def _cannot(self, exc: OSError, what: str = "") -> InputError:
        return InputError(f"--out {str(self.target)!r} cannot be written{what}: {exc.strerror or exc} "
                          "(give a folder whose parent is writable)")

    def _check_parent(self) -> None:
        """The nearest existing ancestor must be a folder we may write in (checked, nothing made)."""
        parent = self.target.parent
        here = next(p for p in [parent, *parent.parents] if p.exists() or p.is_symlink())
        if not here.is_dir():
            raise self._cannot(NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR)), f" ({here})")
        if not os.access(here, os.W_OK | os.X_OK):
            raise self._cannot(PermissionError(errno.EACCES, os.strerror(errno.EACCES)), f" ({here})")

    def __enter__(self):
        if self.tmp is not None or self._committed:
            raise RuntimeError("an OutputFolder is entered once")
        try:
            with signals_deferred():
                self._open()
            raise_if_interrupted()
        except BaseException as exc:
            self.abort()
            if isinstance(exc, OSError):
                raise self._cannot(exc) from None
            raise
        return self

    def _open(self) -> None:
        """Parents, lock, stale temporary folders gone, the target checked again, the temporary folder."""
        parent = self.target.parent
        for p in reversed([p for p in [parent, *parent.parents] if not p.exists()]):
            try:
                p.mkdir()
            except FileExistsError:        # made by someone else meanwhile: not ours to remove
                continue
            self._made_parents.append(p)
        self._lock = _Lock(parent / _hidden(self.target.name, "lock"))
        self._lock.acquire(self.target)
        self._remove_stale()
        self._check_target()
        self.tmp = _unique(parent, _hidden(self.target.name, "tmp"))
        os.mkdir(self.tmp)                 # 0o777 & ~umask

    def _remove_stale(self) -> None:
        """Remove temporary folders of dead runs into this target (we hold its lock, their pid is gone).

        A ``.NAME.old-*`` (the previous output, moved aside during a commit
        that was killed) goes only when the target is in place again.
        """
        pattern = re.compile(re.escape(_hidden(self.target.name, "")) + r"(tmp|old)-(\d+)-[0-9a-f]{12}")
        for entry in os.scandir(self.target.parent):
            m = pattern.fullmatch(entry.name)
            if m and entry.is_dir(follow_symlinks=False) and not _alive(int(m[2])) \
                    and (m[1] == "tmp" or self.target.is_dir()):
                shutil.rmtree(entry.path, ignore_errors=True)

    def _require_tmp(self) -> Path:
        """The temporary folder; stops here if a signal was received (and swallowed) since."""
        if self.tmp is None:
            raise RuntimeError("write into an OutputFolder inside its with block, before commit")
        raise_if_interrupted()
        return self.tmp

    @staticmethod
    def _check_name(name: str) -> str:
        if not name or "/" in name or name.startswith(".") or name == "manifest.json":
            raise ValueError(f"bad output file name {name!r}")
        return name

    def write_text(self, name: str, text: str) -> None:
        """Add a text file (UTF-8, written now into the temporary folder)."""
        self.write_bytes(name, text.encode("utf-8"))

    def write_bytes(self, name: str, data: bytes) -> None:
        """Add a file by name (no sub-folders)."""
        path = self._require_tmp() / self._check_name(name)
        try:
            path.write_bytes(data)
        except OSError as exc:
            raise self._cannot(exc, f" ({name})") from None
        self.files[name] = data

    def path(self, name: str) -> Path:
        """Temporary path for a file written by another library (e.g. matplotlib); call :meth:`adopt` after."""
        return self._require_tmp() / self._check_name(name)

    def adopt(self, name: str) -> None:
        """Register a file written at :meth:`path`."""
        self.files[name] = self.path(name).read_bytes()

    def commit(self, meta: dict) -> Path:
        """Write ``manifest.json`` (``meta``, the tool's tag, every file's size and sha256) and move the folder
        into place, replacing the previous output (checked again now); the lock is released.

        Raises :class:`~beetleleg_gen.cli.Interrupted` instead when SIGINT or
        SIGTERM arrived during the run, even if something swallowed it.
        """
        tmp = self._require_tmp()
        manifest = dict(meta)
        manifest["generator"] = self.tool
        manifest["files"] = {n: {"bytes": len(d), "sha256": hashlib.sha256(d).hexdigest()}
                             for n, d in sorted(self.files.items())}
        try:
            (tmp / "manifest.json").write_text(json_text(manifest), encoding="utf-8")
        except OSError as exc:
            raise self._cannot(exc, " (manifest.json)") from None
        raise_if_interrupted()
        with signals_deferred():
            self._check_target()
            old = None
            try:
                if os.path.lexists(self.target):
                    old = _unique(self.target.parent, _hidden(self.target.name, "old"))
                    os.replace(self.target, old)
                os.replace(tmp, self.target)
            except OSError as exc:
                if old is not None and not os.path.lexists(self.target):
                    with contextlib.suppress(OSError):
                        os.replace(old, self.target)        # the previous output back in place
                raise self._cannot(exc) from None
            self.tmp, self._committed, self._made_parents = None, True, []
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
            self._lock.release()
        raise_if_interrupted()          # held during the rename: the new folder is in place, still 130/143
        return self.target

    def abort(self) -> None:
        """Remove the temporary folder, the lock and the parents this object created."""
        with signals_deferred():
            if self.tmp is not None:
                shutil.rmtree(self.tmp, ignore_errors=True)
                self.tmp = None
            if self._lock is not None:
                self._lock.release()
            for p in reversed(self._made_parents):
                with contextlib.suppress(OSError):
                    p.rmdir()
            self._made_parents = []

    def __exit__(self, exc_type, exc, tb):
        if not self._committed:
            self.abort()
        return False

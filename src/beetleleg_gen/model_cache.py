"""Models from specs anywhere: derived, checked, rendered once and kept in a per-user cache.

The thesis's models are checked in under ``generated/``; any other spec -- a
TOML file at any path, written as ``derive/models/*.toml`` are (see
:mod:`beetleleg_gen.derive.spec`) -- is derived on first use by
:func:`load_model`, which runs the derivation's checks (the mass matrix
positive definite over the joint ranges, the Lagrange equations against
``sympy.physics.mechanics``, energy conserved by an unforced run: see
:func:`beetleleg_gen.derive.pipeline.derive_checked`), renders its numba kernels
and stores them in the cache. A later call -- in this process or another --
finds them there by a key over everything the module depends on, without
importing sympy: the cost of a hit is reading and hashing a few files (and,
on the first run, loading the compiled kernels from numba's own cache).

The cache
---------
``$BEETLELEG_CACHE_DIR`` when set, else the platform's user cache folder
(``platformdirs.user_cache_dir("beetleleg_gen")``: ``~/.cache/beetleleg_gen``
on Linux). Each model is a folder ``models/<module>-<key>/`` holding the
generated module, a copy of the spec and ``manifest.json`` (what it was made
from, and the checks' report). A folder is written under a temporary name and
renamed into place complete, so an interrupted derivation leaves no entry; a
spec that fails a check leaves nothing at all. Entries are never modified:
an edited spec, template or solver source gives another key. Delete the
folder to clear the cache.

The key is the sha256 of the spec's text, its file name (recorded in the
module), the templates, the generator modules, the solver sources and the
installed sympy's version (:func:`beetleleg_gen.derive.fingerprint.inputs_hash`).

Names
-----
A loaded model is known by its ``[model] name`` for the rest of the process,
so results naming it decode (:func:`beetleleg_gen.kernels.get_model`); loading
another spec of the same name replaces it. A spec may not take a shipped
model's name (``two-link`` ...) unless its text is that model's own, in which
case the shipped model is returned.

Examples
--------
>>> import os, tempfile
>>> from pathlib import Path
>>> from beetleleg_gen.derive.spec import MODELS_DIR
>>> load_model(MODELS_DIR / "two_link.toml").module.__name__     # a shipped spec: its checked-in module
'beetleleg_gen.generated.two_link'
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from beetleleg_gen.errors import InputError

__all__ = ["CACHE_ENV", "cache_dir", "cache_key", "cached_module_path", "load_model", "load_model_text",
           "derive_to_cache", "spec_source"]

#: environment variable overriding the cache folder
CACHE_ENV = "BEETLELEG_CACHE_DIR"
#: the package the cached modules are imported under (``beetleleg_gen_user.<module>_<key>``)
_USER_PACKAGE = "beetleleg_gen_user"
_MANIFEST = "manifest.json"
#: model name -> (spec file name, text) of the models loaded from spec files in this process
_SOURCES: dict[str, tuple[str, str]] = {}


def cache_dir() -> Path:
    """The cache folder: ``$BEETLELEG_CACHE_DIR``, else the platform's user cache folder for beetleleg_gen."""
    env = os.environ.get(CACHE_ENV, "").strip()
    if env:
        return Path(env).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("beetleleg_gen", appauthor=False))


def _read_spec(path):
    """The validated spec at ``path``, with its recorded path reduced to the file name (the key covers it)."""
    from beetleleg_gen.derive.spec import SpecError, load_spec

    try:
        spec = load_spec(path)
    except SpecError as exc:
        raise InputError(str(exc)) from None
    return spec, dataclasses.replace(spec, path=Path(path).name)


def cache_key(spec) -> str:
    """The cache key of a validated spec (sha256 hex; see the module docstring). sympy is not imported."""
    from beetleleg_gen.derive.fingerprint import inputs_hash, installed_sympy_version

    inputs = inputs_hash(spec.text_sha256, installed_sympy_version() or "absent")
    return hashlib.sha256(f"{inputs}\0{Path(spec.path).name}".encode()).hexdigest()


def _entry(spec) -> Path:
    return cache_dir() / "models" / f"{spec.module_name}-{cache_key(spec)[:20]}"


def cached_module_path(spec_path) -> Path | None:
    """The cached module of the spec at ``spec_path``, or None when it has not been derived yet."""
    _, spec = _read_spec(spec_path)
    entry = _entry(spec)
    module = entry / f"{spec.module_name}.py"
    return module if (entry / _MANIFEST).is_file() and module.is_file() else None


def _shipped(spec):
    """The shipped model ``spec`` names, or None; refuses a different spec under a shipped name."""
    from beetleleg_gen.generated import MODELS

    if spec.name not in MODELS:
        return None
    from beetleleg_gen.kernels import get_model

    shipped = get_model(spec.name)
    if shipped.module.SPEC_SHA256 != spec.text_sha256:
        raise InputError(f"{spec.path}: model name {spec.name!r} is a shipped model's; give the spec its own "
                         "[model] name (lower-case words joined by '-')")
    return shipped


def derive_to_cache(spec_path, *, quiet: bool = True, progress=None) -> tuple[Path, bool]:
    """Derive, check and render the spec at ``spec_path`` into the cache unless it is there.

    Parameters
    ----------
    spec_path : str or os.PathLike
    quiet : bool
        Print nothing (else one line on stderr when it derived).
    progress : callable, optional
        ``progress(done, total)`` after each derivation stage (none on a cache hit).

    Returns
    -------
    module_path : Path
        The cached generated module (a shipped spec's: its checked-in module).
    derived : bool
        False when the cache already held it.

    Raises
    ------
    InputError
        A spec that cannot be read or is malformed, a failed derivation check
        (one line naming the spec, the field or the link/mass at fault), a
        missing derivation stage (sympy, jinja2), or a cache folder that cannot
        be written. Nothing is left in the cache then.
    """
    shown, spec = _read_spec(spec_path)
    shipped = _shipped(spec)
    if shipped is not None:                 # a shipped spec: its checked-in module
        return Path(shipped.module.__file__), False
    entry = _entry(spec)
    module = entry / f"{spec.module_name}.py"
    if (entry / _MANIFEST).is_file() and module.is_file():
        return module, False
    try:
        from beetleleg_gen.derive.pipeline import derive_checked
        from beetleleg_gen.derive.spec import SpecError
    except ModuleNotFoundError as exc:
        raise InputError(f"{shown.path}: deriving a new spec needs the derivation stage ({exc.name} is not "
                         "installed): pip install 'beetleleg_gen[derive]'") from None
    t0 = time.perf_counter()
    try:
        source, report = derive_checked(spec, progress=progress)
    except SpecError as exc:
        raise InputError(str(exc).replace(spec.path, shown.path, 1) if str(exc).startswith(spec.path)
                         else f"{shown.path}: {exc}") from None
    seconds = time.perf_counter() - t0
    root = entry.parent
    try:
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{entry.name}.", dir=root))
    except OSError as exc:
        raise InputError(f"cannot write the model cache {root} ({exc.strerror}); set {CACHE_ENV} to a "
                         "writable folder") from None
    try:
        (tmp / f"{spec.module_name}.py").write_text(source, encoding="utf-8")
        (tmp / Path(spec.path).name).write_text(Path(spec_path).read_bytes().decode("utf-8"), encoding="utf-8")
        manifest = {"model": spec.name, "module": spec.module_name, "spec_file": Path(spec.path).name,
                    "spec_sha256": spec.text_sha256, "key": cache_key(spec),
                    "derive_seconds": round(seconds, 3), "checks": _jsonable(dataclasses.asdict(report))}
        (tmp / _MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        try:
            os.replace(tmp, entry)
        except OSError:
            if not (entry / _MANIFEST).is_file():   # not another process's complete entry: a real failure
                raise
            shutil.rmtree(tmp, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise InputError(f"cannot write the model cache {root} ({exc.strerror}); set {CACHE_ENV} to a "
                         "writable folder") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if not quiet:
        print(f"derived {spec.name} in {seconds:.1f} s -> {module}", file=sys.stderr)
    return module, True


def _jsonable(v):
    """The derivation report as JSON can hold it (non-finite numbers and other objects as text)."""
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v if isinstance(v, (str, int, float, bool, type(None))) else str(v)


def _import(path: Path, key: str):
    name = f"{_USER_PACKAGE}.{path.stem}_{key[:12]}"
    if name in sys.modules:
        return sys.modules[name]
    if _USER_PACKAGE not in sys.modules:          # a namespace for the cached modules
        import types

        pkg = types.ModuleType(_USER_PACKAGE)
        pkg.__path__ = []
        sys.modules[_USER_PACKAGE] = pkg
    from beetleleg_gen.kernels import load_module_file

    return load_module_file(path, name)


def load_model(spec_path):
    """The model of the spec at ``spec_path`` (any path): from the cache, deriving it first if needed.

    Parameters
    ----------
    spec_path : str or os.PathLike
        A geometry spec (TOML; see :mod:`beetleleg_gen.derive.spec`).

    Returns
    -------
    beetleleg_gen.kernels.Model
        Usable wherever a model name is (``simulate``, ``run_batch``, ``tune``), and
        known by its name for the rest of the process.

    Raises
    ------
    InputError
        See :func:`derive_to_cache`.
    """
    from beetleleg_gen.kernels import Model, check_solver_sources, register_model

    shown, spec = _read_spec(spec_path)
    shipped = _shipped(spec)
    if shipped is not None:
        return shipped
    module_path, _ = derive_to_cache(spec_path)
    module = _import(module_path, cache_key(spec))
    check_solver_sources(module)
    _SOURCES[spec.name] = (Path(spec.path).name, (module_path.parent / Path(spec.path).name).read_text("utf-8"))
    return register_model(Model(spec.name, module))


def spec_source(name: str) -> tuple[str, str] | None:
    """``(file name, text)`` of the spec the model ``name`` was loaded from in this process, or None
    (a shipped model, or one not loaded from a spec): what another process needs to load it too."""
    return _SOURCES.get(name)


def load_model_text(file_name: str, text: str):
    """:func:`load_model` of a spec given as text (e.g. sent to a Dask worker): the text is kept
    under the cache's ``specs/`` folder, named by its hash, then loaded from there."""
    from beetleleg_gen.kernels import get_model

    if _SOURCES.get(name := _name_of(text)) == (file_name, text):
        return get_model(name)
    folder = cache_dir() / "specs" / hashlib.sha256(text.encode()).hexdigest()[:20]
    path = folder / Path(file_name).name
    if not path.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{path.name}.{os.getpid()}.tmp"
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return load_model(path)


def _name_of(text: str) -> str | None:
    import tomllib

    try:
        return tomllib.loads(text).get("model", {}).get("name")
    except (tomllib.TOMLDecodeError, AttributeError):
        return None

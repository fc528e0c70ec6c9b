"""The fingerprint of a generated module's inputs, computable without sympy.

A generated module depends on its spec's text, the templates, the derivation
modules that shape the code (:data:`GENERATOR_SOURCES`), the runtime solver
sources its kernels call (:func:`beetleleg_gen.solvers.source_hash`) and the
sympy version. :func:`inputs_hash` hashes them all; it reads files only, so the
runtime's model cache (:mod:`beetleleg_gen.model_cache`) can look a derived
spec up without importing sympy, and :func:`beetleleg_gen.derive.codegen.inputs_hash`
records the same value in every generated file.

Examples
--------
>>> h = inputs_hash("0" * 64, sympy_version="1.14.0")
>>> len(h), h == inputs_hash("0" * 64, sympy_version="1.14.0"), h == inputs_hash("1" * 64, sympy_version="1.14.0")
(64, True, False)
"""

from __future__ import annotations

import hashlib
from importlib import metadata
from pathlib import Path

from beetleleg_gen import solvers

__all__ = ["GENERATOR_SOURCES", "TEMPLATE_DIR", "inputs_hash", "installed_sympy_version"]

HERE = Path(__file__).resolve().parent
TEMPLATE_DIR = HERE / "templates"

#: the modules of derive/ that shape the generated code (the audit, cross-checks and CLI do not)
GENERATOR_SOURCES = ("spec.py", "spec_checks.py", "spec_names.py", "spec_muscles.py", "chain.py", "equations.py",
                     "interface.py", "printer.py", "codegen.py", "muscles.py")


def installed_sympy_version() -> str | None:
    """The installed sympy's version, read from its metadata (sympy is not imported); None when absent."""
    try:
        return metadata.version("sympy")
    except metadata.PackageNotFoundError:
        return None


def inputs_hash(spec_text_sha256: str, sympy_version: str) -> str:
    """sha256 over a spec's text hash and everything else a generated file depends on (module docstring)."""
    h = hashlib.sha256()
    h.update(spec_text_sha256.encode())
    named = [(p.relative_to(TEMPLATE_DIR).as_posix(), p) for p in sorted(TEMPLATE_DIR.rglob("*.jinja"))]
    named += [(name, HERE / name) for name in GENERATOR_SOURCES]
    for name, path in named:
        h.update(name.encode())
        h.update(path.read_bytes())
    h.update(solvers.source_hash().encode())
    h.update(sympy_version.encode())
    return h.hexdigest()

"""Root conftest (applies to the doctests in src/ and derive/ as well as tests/).

sympy's ``lambdify`` puts each generated function's source in ``linecache`` and removes it with a
``weakref.finalize`` when the function is collected. doctest calls ``linecache.checkcache()`` at the start
of every docstring it runs; a garbage collection inside that loop (it allocates) runs such a finalizer and
the loop fails with ``KeyError: '<lambdifygenerated-N>'`` -- an order- and timing-dependent failure of an
unrelated doctest. Collecting the garbage just before each doctest leaves no finalizer pending.
"""

from __future__ import annotations

import gc

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_call(item):
    if type(item).__name__ == "DoctestItem":
        gc.collect()

"""Root conftest (applies to the doctests in src/ and derive/ as well as tests/).

sympy's ``lambdify`` puts each generated function's source in ``linecache`` and removes it with a
``weakref.finalize`` when the function is collected. doctest calls ``linecache.checkcache()`` at the start
of every docstring it runs; a garbage collection inside that loop (it allocates) runs such a finalizer and
the loop fails with ``KeyError: '<lambdifygenerated-N>'`` -- an order- and timing-dependent failure of an
unrelated doctest. Collecting the garbage just before each doctest leaves no finalizer pending.

Under pytest-xdist (``make test``: ``--dist loadfile --no-loadscope-reorder``, a file to a worker in the
order collected) the files that hold tests marked ``slow`` come first, each file's tests in their own order:
the long files start while plenty of short ones are left to even out the workers' ends.
"""

from __future__ import annotations

import gc
import os

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_call(item):
    if type(item).__name__ == "DoctestItem":
        gc.collect()


def pytest_collection_modifyitems(config, items):
    if "PYTEST_XDIST_WORKER" not in os.environ:        # a serial run keeps the collection order
        return
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)      # stable: files and tests keep their order

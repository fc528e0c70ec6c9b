"""Ahead-of-time run kernels: a model's ``run`` compiled at install into an extension module.

A first run in a fresh process otherwise waits for numba to compile ``run`` (its typing and lowering take
3.5-4 s two-link and 8-10 s three-link on a 2-core machine), or to load it from numba's cache. The
extension that :func:`build` writes with ``numba.pycc`` -- the same generated function, compiled by the
same numba and LLVM for this machine's CPU, without fast-math -- is imported in a fraction of a second and
computes the same bits. :meth:`beetleleg_gen.kernels.Model.single_run_kernel` takes it for single runs when it
was built for the module's exact inputs (its name carries ``INPUTS_SHA256``, which covers the spec, the
templates and the solver sources); any other module, or arguments it was not compiled for, run on the JIT
kernel. ``python -m beetleleg_gen.warm`` builds it for the shipped models (``numba.pycc`` needs a C
compiler; without one the JIT kernel is all there is).

Examples
--------
>>> from beetleleg_gen.kernels import get_model
>>> aot_path(get_model("two-link")).name.startswith("two_link_run_")
True
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sysconfig
import tempfile
import warnings
from pathlib import Path

import numpy as np

__all__ = ["AOT_FOLDER", "RUN_ARGUMENTS", "aot_path", "build", "load_run", "checked_run"]

#: the folder, next to a generated module, that holds its ahead-of-time kernels
AOT_FOLDER = "_aot"

#: ``run(mode, y0, p, tau, t_f, settings, h, t_max, traj, y_end, out)``: the dimensions of its arguments
#: (0: a number, the mode an int64, the others float64; 1, 2: C-contiguous float64 arrays)
RUN_ARGUMENTS = (0, 1, 1, 2, 0, 1, 0, 0, 2, 1, 1)


def _stem(model) -> str:
    return f"{model.module.__name__.rsplit('.', 1)[-1]}_run_{model.module.INPUTS_SHA256[:16]}"


def aot_path(model) -> Path:
    """Where the ahead-of-time ``run`` of ``model``'s module is (or would be built): its name carries the
    module's inputs hash, so that a regenerated module never finds an old one."""
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    return Path(model.module.__file__).resolve().parent / AOT_FOLDER / (_stem(model) + suffix)


def _signature():
    from numba import types

    arr1, arr2 = types.float64[::1], types.float64[:, ::1]
    kinds = {0: types.float64, 1: arr1, 2: arr2}
    args = [types.int64] + [kinds[d] for d in RUN_ARGUMENTS[1:]]
    return types.void(*args)


def build(model) -> Path:
    """Compile ``model``'s ``run`` ahead of time into :func:`aot_path` (written to a temporary folder first,
    then moved into place: never a half-written module), and remove the module's kernels built for other
    inputs (a regenerated module's old ones); returns the path. Raises what ``numba.pycc`` raises (no C
    compiler, for one)."""
    from numba.core.errors import NumbaPendingDeprecationWarning

    with warnings.catch_warnings():      # pending deprecation since numba 0.57, its replacement not yet released
        warnings.simplefilter("ignore", NumbaPendingDeprecationWarning)
        from numba.pycc import CC

    target = aot_path(model)
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        cc = CC(_stem(model))
        cc.output_dir = tmp
        cc.target_cpu = "host"          # the JIT's target: the same instructions, the same bits
        cc.verbose = False
        cc.export("run", _signature())(model.module.run.py_func)
        cc.compile()
        os.replace(Path(tmp) / target.name, target)
    for old in target.parent.glob(_stem(model)[:-16] + "?" * 16 + ".*"):      # this module's, other inputs
        if old != target and old.is_file():
            old.unlink()
    return target


def load_run(model):
    """The ahead-of-time ``run`` built for ``model``'s module, or None when there is none."""
    path = aot_path(model)
    if not path.exists():
        return None
    loader = importlib.machinery.ExtensionFileLoader(_stem(model), str(path))
    spec = importlib.util.spec_from_file_location(_stem(model), path, loader=loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module.run


def _compiled_for(args) -> bool:
    if len(args) != len(RUN_ARGUMENTS):
        return False
    for a, d in zip(args, RUN_ARGUMENTS):
        if d == 0:
            if not isinstance(a, (int, float, np.integer, np.floating)) or isinstance(a, bool):
                return False
        elif not (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == d and a.flags.c_contiguous
                  and a.flags.aligned and a.flags.writeable):
            return False
    return isinstance(args[0], (int, np.integer))


def checked_run(aot_run, jit_run):
    """``run`` on the ahead-of-time kernel when the arguments are what it was compiled for (the mode an
    integer, the numbers real, the arrays writeable C-contiguous float64 of the right dimensions), else on the JIT
    kernel: an extension does not check its arguments' layout as the JIT's dispatcher does."""
    def run(*args):
        return aot_run(*args) if _compiled_for(args) else jit_run(*args)
    run.aot = aot_run
    run.jit = jit_run
    return run

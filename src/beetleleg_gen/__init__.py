"""beetleleg_gen: planar leg models derived, audited and simulated fast.

The runtime side of the pipeline spec -> symbolic model -> audit -> code
generation -> kernels -> runtime. It imports the numba kernels that
``make derive`` writes into ``generated/`` (no sympy at run time).
Names are imported lazily, so ``python -m beetleleg_gen.simulate`` runs its
module once. ``beetleleg_gen.simulate`` is the module of single runs (and
its command line); its function of the same name runs one case:

>>> from beetleleg_gen.simulate import simulate
>>> r = simulate("three-link", 6, 8, 1400, friction=10)
>>> r.stop_reason
'joint3_slip'

A leg of your own is a spec file anywhere: ``beetleleg_gen.load_model("my_leg.toml")``
derives, checks and caches it (:mod:`beetleleg_gen.model_cache`) and returns a model
that ``simulate`` takes like a name (or give ``spec="my_leg.toml"``).
"""

import sys as _sys
from importlib import import_module

if _sys.argv[:1] == ["-m"]:     # `python -m beetleleg_gen.NAME` is starting: handle SIGINT/SIGTERM from now on
    from beetleleg_gen import cli as _cli
    _cli.install_early_handlers()

__version__ = "0.1.0"

_EXPORTS = {
    "InputError": "beetleleg_gen.errors",
    "Model": "beetleleg_gen.kernels",
    "get_model": "beetleleg_gen.kernels",
    "load_model": "beetleleg_gen.model_cache",
    "model_names": "beetleleg_gen.kernels",
    "RunResult": "beetleleg_gen.simulate",
}
__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'beetleleg_gen' has no attribute {name!r}")

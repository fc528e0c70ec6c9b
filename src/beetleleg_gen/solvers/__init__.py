"""Solver code that does not depend on the model, written once as ordinary numba code.

The generated model modules hold the model's algebra and the solver kernels
whose inner loops must be specialised to it (the RK4 step, the run loop, the
batch drivers: ``beetleleg_gen/derive/templates/solver/``). What does not depend on
the model lives here and is called from those kernels: the in-step root finder
(:mod:`.roots`), the torque tuner's scan and Brent refinement (:mod:`.tuning`),
the interface layouts both sides share (:mod:`.layout`), and a sin/cos that LLVM
can vectorise, identical on every machine (:mod:`.trig`, with the fused multiply-add of
:mod:`.fused`; ``CodegenConfig(trig="poly")``, the default).

numba caches a compiled kernel together with the code it calls but checks only
the kernel's own file for changes. So the generated modules record
:func:`source_hash` of this package (``SOLVER_SHA256``), the code generator
includes these files in its inputs hash, and :mod:`beetleleg_gen.kernels`
refuses a generated module built against other solver sources -- a stale numba
cache can never run old solver code.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["SOURCES", "source_hash"]

#: the modules of this package that generated kernels compile against
SOURCES = ("layout.py", "roots.py", "tuning.py", "fused.py", "trig.py", "dopri.py", "sharing.py")


def source_hash() -> str:
    """sha256 over :data:`SOURCES` (names and bytes), as recorded in generated modules."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in SOURCES:
        h.update(name.encode())
        h.update((here / name).read_bytes())
    return h.hexdigest()

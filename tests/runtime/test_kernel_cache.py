"""Every generated kernel is loaded from numba's on-disk cache in a second process: nothing recompiles.

numba refuses to cache a function whose code holds a "dynamic global" (a first-class function value
embedded as an address, a ctypes pointer ...) and recompiles it in every process -- seconds before a
first result. The solver library is written in reverse communication so that no kernel passes a
function; this pins it.
"""

from __future__ import annotations

import json

import pytest

from tests.helpers import run_cli

pytestmark = pytest.mark.slow

_CHILD = """
import json, warnings
from numba.core.errors import NumbaWarning
from numba.core.registry import CPUDispatcher
warnings.simplefilter("always", NumbaWarning)
with warnings.catch_warnings(record=True) as caught:
    from beetleleg_gen.warm import warm
    warm(verbose=False)
from beetleleg_gen.kernels import get_model, model_names
misses = sorted(f"{name}.{k}" for name in model_names(include_variants=True)
                for k, v in vars(get_model(name).module).items()
                if isinstance(v, CPUDispatcher) and v.signatures and v.stats.cache_misses)
print(json.dumps({"misses": misses, "warnings": sorted({str(w.message)[:120] for w in caught
                                                        if "cache" in str(w.message).lower()})}))
"""


def test_a_second_process_compiles_no_kernel_and_numba_never_refuses_a_cache():
    first = json.loads(run_cli("-c", _CHILD).stdout)          # may compile (a fresh cache), must not refuse
    assert first["warnings"] == []
    second = json.loads(run_cli("-c", _CHILD).stdout)
    assert second == {"misses": [], "warnings": []}


def test_warm_refuses_a_job_count_below_one_in_one_line():
    r = run_cli("-m", "beetleleg_gen.warm", "--jobs", "0")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "python -m beetleleg_gen.warm: error: --jobs 0 is not allowed: give a whole number >= 1"]

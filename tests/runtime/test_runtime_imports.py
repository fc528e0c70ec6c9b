"""The runtime never loads the derivation stage: no sympy, no jinja2, no ``beetleleg_gen.derive``."""

from __future__ import annotations

import json

from tests.helpers import run_cli

_CHILD = """
import json, sys
import beetleleg_gen.simulate, beetleleg_gen.batch, beetleleg_gen.tune, beetleleg_gen.sweep
from beetleleg_gen.simulate import simulate
simulate("three-link", 6, 8, 1400)
print(json.dumps(sorted(m for m in sys.modules if m.split(".")[0] in ("sympy", "jinja2")
                        or m.startswith("beetleleg_gen.derive"))))
"""


def test_a_run_imports_no_sympy_jinja2_or_derivation_module():
    r = run_cli("-c", _CHILD)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout) == []

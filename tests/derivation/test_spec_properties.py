"""Property: any mutation of a shipped spec is either derived into a module that compiles and says what
the spec says, or refused with one line naming the problem -- never a traceback, never a file written.

Hypothesis mutates the two-link spec's text: a value replaced (numbers extreme or not numbers, names
with quotes, paths, keywords, control characters), a line dropped or repeated. Derandomized.
"""

from __future__ import annotations

import ast
import os
import re

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from beetleleg_gen.derive.checks import check_mass_matrix
from beetleleg_gen.derive.codegen import GENERATED_DIR, render_model
from beetleleg_gen.derive.equations import EquationsOfMotion
from beetleleg_gen.derive.spec import MODELS_DIR, SpecError, parse_spec

pytestmark = pytest.mark.slow                 # each example derives a leg with sympy (about 0.3 s)

BASE = (MODELS_DIR / "two_link.toml").read_text(encoding="utf-8")
LINES = BASE.splitlines()
#: the lines of the spec that set a value (``key = value``), by index
VALUE_LINES = [i for i, ln in enumerate(LINES) if re.match(r"^\s*\w+\s*=", ln)]

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(lambda v: repr(v) if v == v and abs(v) != float("inf")
                                                       else {"nan": "nan", "inf": "inf", "-inf": "-inf"}[repr(v)]),
    st.integers(min_value=-10**6, max_value=10**6).map(str),
    st.sampled_from(['"../evil"', '"two_link"', '"__init__"', '"a b"', '"x\\"y"', '"C:\\\\Users"', '"""x"""',
                     '"def"', '"MODEL"', '"_deriv"', '"theta1"', '""', '"\\u0000"', '"é"', "[]", "[1.0]",
                     "[180.0, 0.0]", "[0.0, 1e400]", "true", '"knee"', '"below"', '"driven"', '"friction"']),
    st.text(min_size=0, max_size=12).map(lambda s: '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'),
)


def _mutate(kind: str, line: int, value: str) -> str:
    lines = list(LINES)
    i = VALUE_LINES[line % len(VALUE_LINES)]
    if kind == "replace":
        key = lines[i].split("=", 1)[0]
        lines[i] = f"{key}= {value}"
    elif kind == "drop":
        del lines[i]
    else:
        lines.insert(i, lines[i])
    return "\n".join(lines) + "\n"


@settings(derandomize=True, database=None, deadline=None,
          max_examples=max(25, int(os.environ.get("BEETLELEG_PROPERTY_EXAMPLES", "60")) // 4),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(["replace", "replace", "replace", "drop", "repeat"]),
       line=st.integers(min_value=0, max_value=200), value=values)
def test_a_mutated_spec_is_derived_into_a_sound_module_or_refused_in_one_line(tmp_path_factory, kind, line, value):
    text = _mutate(kind, line, value)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in GENERATED_DIR.glob("*.py"))
    path = tmp_path_factory.mktemp("spec") / "leg.toml"
    path.write_text(text, encoding="utf-8")
    try:
        spec = parse_spec(text, str(path))
        check_mass_matrix(spec, EquationsOfMotion.from_spec(spec))
        src = render_model(spec)
    except SpecError as exc:
        event("refused")
        assert "\n" not in str(exc) and str(exc), repr(exc)
    else:
        event("derived")
        tree = ast.parse(src)                            # it is Python ...
        compile(tree, "<generated>", "exec")
        consts = {t.id: node.value for node in tree.body if isinstance(node, ast.Assign)
                  for t in node.targets if isinstance(t, ast.Name)}
        assert ast.literal_eval(consts["MODEL"]) == spec.name        # ... that says what the spec says,
        assert ast.literal_eval(consts["TITLE"]) == spec.title       # strings escaped, never pasted
        assert ast.get_docstring(tree).startswith(spec.title)
    after = sorted((p.name, p.stat().st_mtime_ns) for p in GENERATED_DIR.glob("*.py"))
    assert after == before                               # nothing written into generated/

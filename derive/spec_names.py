"""The rules a spec's names follow, and the names generated code reserves.

Every name in a spec becomes a module or file name, an identifier or a key of
generated code; :mod:`beetleleg_gen.derive.spec` states the rules for whoever
writes a spec (its section Names). This module holds them as code: the patterns
(:data:`MODEL_NAME_PATTERN`, :data:`NAME_PATTERN`, :data:`MAX_NAME_LENGTH`), the
names a generated module defines (:data:`GENERATED_MODULE_NAMES`, its per-run-mode
kernels such as ``run_free`` and its upper-case constants) and the names its kernels
compute with (:data:`KERNEL_LOCAL_NAMES` and numbered temporaries such as ``x0``).
:func:`model_name_problem` and :func:`identifier_problem` say why a name is
refused; the spec's readers :func:`_model_name` and :func:`_name` refuse it with a
one-line :class:`~beetleleg_gen.derive.spec_checks.SpecError`.

Examples
--------
>>> identifier_problem("run_free")
'it is a name the generated module defines'
>>> identifier_problem("x0", coordinate=True)
'it is an argument or local variable of the generated kernels'
>>> model_name_problem("class")
"its module name 'class' is a Python keyword; choose another name, e.g. 'four-link'"
"""

from __future__ import annotations

import builtins
import keyword
import re

from beetleleg_gen.derive.spec_checks import _fail, _string

__all__ = ["MODEL_NAME_PATTERN", "NAME_PATTERN", "MAX_NAME_LENGTH", "GENERATED_MODULE_NAMES", "KERNEL_LOCAL_NAMES",
           "model_name_problem", "identifier_problem"]

#: a model name: lower-case words joined by '-' (its module name replaces '-' by '_')
MODEL_NAME_PATTERN = r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$"
#: a joint, coordinate, link or mass name: a Python identifier
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"
#: the longest name allowed (model names become file names)
MAX_NAME_LENGTH = 64

#: names a generated kernel module defines at its top level (derive/templates/model.py.jinja):
#: imports, constants, kernels; the per-run-mode kernels match _MODE_KERNEL below
GENERATED_MODULE_NAMES = frozenset({
    "math", "np", "njit", "prange", "roots", "sharing", "tuning",
    "_deriv_call", "_drive", "_locate", "_rk4", "_rk4_call", "_stop_value", "_tune_told", "eval_rhs",
    "rhs", "rk4_step", "run", "run_batch", "tune", "tune_one", "torques_at", "_torque_at", "_fault",
    "MODEL", "TITLE", "SPEC_PATH", "SPEC_SHA256", "INPUTS_SHA256", "N_JOINTS", "N_STATE",
    "JOINT_NAMES", "COORDINATES", "JOINT_MODES", "LINK_NAMES", "MASS_NAMES", "DRIVEN_JOINTS",
    "FRICTION_JOINT", "FRICTION_DEFAULT", "PARAM_NAMES", "PARAM_DOCS", "DEFAULT_PARAMS", "STOPS",
    "EVENT_MODE_INDEX", "EVENT_MODES", "STOP_REASONS", "RUN_MODES", "OUT_FIELDS", "TRAJ_COLUMNS",
    "N_AUX", "N_CON", "INIT_STATUS", "TUNE_STATUS", "TUNE_FIELDS",
    "mass_matrix", "velocity_terms", "gravity_terms", "energy", "body_position", "body_velocity",
    "joint_positions", "initial_angles", "initial_states", "constraints", "_constraints", "_record", "muscle_states",
    "run_dopri5", "run_batch_dopri5", "tune_dopri5", "tune_one_dopri5", "_dp_step",
    "_dp_step_call", "_dp_fault", "_dp_initial_step", "_dense_coeffs", "_dense_at", "_dense_state", "_dense_locate",
    "_transition", "run_batch_lanes", "tune_lanes", "ssin", "scos", "ssincos", "vsin", "vcos", "vsincos",
})
_MODE_KERNEL = re.compile(r"_?(eval|step|deriv|locate|ytravel|rk4_step|rhs|run|run_batch|tune|tune_one)_[a-z]+(_call)?")

#: the generated modules' constants (their named layouts: OUT_REASON, S_THETA2_HIGH_RAD, ...) are
#: upper-case: an upper-case name is reserved for them
_CONSTANT = re.compile(r"[A-Z][A-Z0-9_]*")

#: arguments and locals of the generated kernels that compute with the coordinates
#: (derive/codegen.py): a coordinate or its rate ``d<coordinate>`` named so would be
#: overwritten there; numbered names match _KERNEL_NUMBERED below
KERNEL_LOCAL_NAMES = frozenset({
    "q", "qd", "p", "y", "P", "T", "tau", "dy", "aux", "out", "M", "C", "G", "E", "d", "g",
    "hj", "hold", "bx", "by", "x_b", "y_b", "x_cm", "y_cm", "mass_bad", "mass_ok", "fx", "fy",
})
#: x0.. / z0.. / f0.. common subexpressions (f: the ground's force on the foot), s1, c12 .. sines and
#: cosines, u0.. state, a0.., b0.., M00.., Mj0.. solve temporaries, l1.. lengths, m1.. masses, T1.. torques,
#: v0.. muscle-state rates
_KERNEL_NUMBERED = re.compile(r"(u|v|x|z|f|a|b|l|m|s|c|T|M|Mj)[0-9]+")


def model_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a model name, or None when it can (see :mod:`beetleleg_gen.derive.spec`, Names).

    Examples
    --------
    >>> model_name_problem("four-link") is None
    True
    >>> model_name_problem("two_link")
    "use lower-case words joined by '-' (^[a-z][a-z0-9]*(-[a-z0-9]+)*$, at most 64 characters), e.g. 'four-link'"
    """
    if len(name) > MAX_NAME_LENGTH or not re.fullmatch(MODEL_NAME_PATTERN, name):
        return (f"use lower-case words joined by '-' ({MODEL_NAME_PATTERN}, at most {MAX_NAME_LENGTH} "
                f"characters), e.g. 'four-link'")
    module = name.replace("-", "_")
    if keyword.iskeyword(module):
        return f"its module name {module!r} is a Python keyword; choose another name, e.g. 'four-link'"
    return None


def identifier_problem(name: str, *, coordinate: bool = False) -> str | None:
    """Why ``name`` cannot be a joint, link, mass or (``coordinate=True``) coordinate name, or None.

    Parameters
    ----------
    name : str
    coordinate : bool
        Also refuse the names a coordinate (or its rate ``d<name>``) cannot take
        because it becomes a local variable of the generated kernels.

    Examples
    --------
    >>> identifier_problem("knee") is None
    True
    >>> identifier_problem("the ta")
    'it is not a Python identifier'
    >>> identifier_problem("p", coordinate=True)
    'it is an argument or local variable of the generated kernels'
    >>> identifier_problem("ir", coordinate=True)
    "its rate 'dir' is a Python builtin"
    """
    if not re.fullmatch(NAME_PATTERN, name):
        return "it is not a Python identifier"
    if len(name) > MAX_NAME_LENGTH:
        return f"it is longer than {MAX_NAME_LENGTH} characters"
    if keyword.iskeyword(name):
        return "it is a Python keyword"
    if name.startswith("__") and name.endswith("__"):
        return "it is a dunder name (__x__)"
    if name in GENERATED_MODULE_NAMES or _MODE_KERNEL.fullmatch(name) or _CONSTANT.fullmatch(name):
        return "it is a name the generated module defines"
    if name.startswith("_"):
        return "it starts with '_': such names are the generated module's own"
    if coordinate:
        for what, local in (("it", name), (f"its rate {'d' + name!r}", "d" + name)):
            if local in KERNEL_LOCAL_NAMES or _KERNEL_NUMBERED.fullmatch(local):
                return f"{what} is an argument or local variable of the generated kernels"
            if local in vars(builtins):
                return f"{what} is a Python builtin"
    return None


def _model_name(where: str, key: str, value: object) -> str:
    name = _string(where, key, value)
    problem = model_name_problem(name)
    if problem:
        label = "model name" if key == "name" else f"{key} (a model name)"
        raise _fail(where, f"{label} {name!r} is not allowed: {problem}")
    return name


_NAME_EXAMPLES = {"joint": "knee", "coordinate": "theta2", "link": "femur", "mass": "body", "muscle": "extensor"}


def _name(where: str, kind: str, value: object) -> str:
    """A joint, coordinate, link or mass name (see :mod:`beetleleg_gen.derive.spec`, Names)."""
    name = _string(where, "coordinate" if kind == "coordinate" else "name", value)
    problem = identifier_problem(name, coordinate=kind == "coordinate")
    if problem:
        label = "coordinate" if kind == "coordinate" else f"{kind} name"
        raise _fail(where, f"{label} {name!r} is not allowed: {problem}; use a Python identifier "
                           f"({NAME_PATTERN}, at most {MAX_NAME_LENGTH} characters) that is not a keyword, "
                           f"dunder or generated-code name, e.g. {_NAME_EXAMPLES[kind]!r}")
    return name

"""A model with no driven joint (a passive leg, a pendulum) runs with zero torque and refuses any other.

A spec may declare no ``mode = "driven"`` joint (``Spec.driven_joints == ()``); its generated module
then has ``DRIVEN_JOINTS = ()``. No shipped spec is passive, so the model here is the two-link
kernels with that one constant emptied.
"""

from __future__ import annotations

import types

import pytest

from beetleleg_gen.errors import InputError
from beetleleg_gen.kernels import Model, get_model
from beetleleg_gen.simulate import simulate


def passive_two_link() -> Model:
    """The two-link kernels presented as a model with no driven joint."""
    base = get_model("two-link").module
    module = types.ModuleType("passive_two_link")
    module.__dict__.update(vars(base))
    module.DRIVEN_JOINTS = ()
    module.JOINT_MODES = ("free", "free")
    return Model("passive-two-link", module)


def test_a_model_with_no_driven_joint_runs_with_zero_torque():
    r = simulate(passive_two_link(), 6, 8, 0)
    assert r.T2 == 0.0 and r.time_ms > 0


def test_simulate_refuses_a_torque_on_a_model_with_no_driven_joint():
    with pytest.raises(InputError, match=r"model passive-two-link has no driven joint: torque 99999 cannot be "
                                         r"applied; give torque=0"):
        simulate(passive_two_link(), 6, 8, 99999)

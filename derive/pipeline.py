"""One spec through the whole derivation: derive, check, render (no side effects).

Examples
--------
>>> from beetleleg_gen.derive.spec import load_spec, MODELS_DIR
>>> source, report = derive_checked(load_spec(MODELS_DIR / "two_link.toml"))
>>> source.splitlines()[1], sorted(report)
('GENERATED FILE -- DO NOT EDIT. Regenerate with `make derive`.', ['mass_matrix'])
"""

from __future__ import annotations

from beetleleg_gen.derive.checks import check_mass_matrix
from beetleleg_gen.derive.codegen import render_model
from beetleleg_gen.derive.equations import EquationsOfMotion

__all__ = ["derive_checked"]


def derive_checked(spec):
    """Derive ``spec``'s equations, check them and render its kernel module.

    Returns
    -------
    source : str
        The generated module's text.
    report : dict
        What was checked.

    Raises
    ------
    SpecError
        One line naming the spec and what failed.
    """
    eom = EquationsOfMotion.from_spec(spec)
    check_mass_matrix(spec, eom)
    return render_model(spec), {"mass_matrix": "positive definite over the sampled joint ranges"}

"""Documented variants: the printed-coefficient model and the event modes of the run kernel."""

from __future__ import annotations

import pytest

from beetleleg_gen.kernels import get_model, model_names
from beetleleg_gen.simulate import simulate


def test_variants_are_generated_but_not_default_models():
    assert "three-link-printed" not in model_names()
    assert "three-link-printed" in model_names(include_variants=True)
    assert get_model("three-link-printed").variant_of == "three-link"


def test_printed_variant_differs_only_by_the_tibia_mass_placement(eoms):
    text, printed = eoms["three-link"], eoms["three-link-printed"]
    ch = text.chain
    dM = (printed.M - text.M).applyfunc(lambda e: e.expand())
    m1, l1 = ch.mass_symbols[0], ch.lengths[0]
    assert dM[0, 0] == m1 * l1**2 - m1 * l1**2 / 4 and all(dM[i, j] == 0 for i in range(3) for j in range(3)
                                                           if (i, j) != (0, 0))
    assert (printed.G - text.G).applyfunc(lambda e: e.expand()) == 0 * printed.G


def test_consequences_of_the_printed_coefficients_are_reported_for_every_three_link_row():
    from beetleleg_gen.derive.audit import consequences
    from beetleleg_gen.thesis_data import load_rows

    cons = consequences()
    n_rows = sum(r.model == "three-link" for r in load_rows())
    assert len(cons["rows"]) == n_rows
    assert all(r["d_time_ms"] != 0.0 for r in cons["rows"])
    assert set(cons["summary"]) == {"time_ms", "xtravel_mm", "ytravel_mm"}


@pytest.mark.parametrize("model,xy,T2", [("two-link", (6, 8), 1450), ("three-link", (6, 8), 1400)])
def test_event_modes_bracket_the_located_stop_on_the_grid(model, xy, T2):
    h = 0.1
    located = simulate(model, *xy, T2, step_ms=h)
    before = simulate(model, *xy, T2, step_ms=h, event_mode="grid_before")
    after = simulate(model, *xy, T2, step_ms=h, event_mode="grid_after")
    assert before.stop_reason == located.stop_reason == after.stop_reason
    assert before.time_ms < located.time_ms <= after.time_ms
    assert after.time_ms - before.time_ms == pytest.approx(h, abs=1e-9)
    assert before.time_ms / h == pytest.approx(round(before.time_ms / h), abs=1e-9)


def test_unknown_event_mode_is_an_input_error():
    from beetleleg_gen.errors import InputError
    with pytest.raises(InputError, match="allowed: located, grid_before, grid_after"):
        simulate("two-link", 6, 8, 1450, event_mode="late")

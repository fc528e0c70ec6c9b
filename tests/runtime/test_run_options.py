"""Run options given one way or the other are never silently dropped, and odd-but-valid values work."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beetleleg_gen.batch import timed_chunks
from beetleleg_gen.errors import InputError
from beetleleg_gen.settings import RunSettings
from beetleleg_gen.simulate import simulate
from beetleleg_gen.tune import TuneSettings, tune


def test_an_option_given_twice_is_refused_even_when_it_equals_the_default():
    s = RunSettings(event_mode="grid_after", t_max_ms=100.0)
    for kw in ({"event_mode": "located"}, {"t_max_ms": 2000.0}, {"frictionless": False}):
        with pytest.raises(InputError, match="give settings= or"):
            simulate("three-link", 6, 8, 1400, settings=s, **kw)


def test_tune_names_its_run_settings_keyword_when_given_run_settings_as_settings():
    with pytest.raises(InputError, match="run_settings="):
        tune("two-link", [6.0], [8.0], settings=RunSettings())


def test_numbers_given_as_text_work_everywhere():
    r = simulate("two-link", "6", "8", 1450, step_ms=0.5)          # a warned (coarse) run formats its message
    assert r.stop_reason == "theta2_max"
    s = TuneSettings(T2_lo="1000", T2_hi="2000", T2_step="250", maxiter=np.int64(50))
    assert s.grid().tolist() == [1000.0, 1250.0, 1500.0, 1750.0, 2000.0] and s.maxiter == 50


def test_the_give_up_time_is_bounded_by_the_models_own_start_step():
    simulate("two-link", 6, 8, 1450, t_max_ms=60000)               # 600k steps of 0.1 ms: fine
    with pytest.raises(InputError, match="too long"):
        simulate("three-link", 6, 8, 1400, frictionless=True, t_max_ms=60000)   # 12M steps of 0.005 ms


def test_a_tuned_position_whose_runs_diverge_has_no_torque():
    r = tune("two-link", [6.0], [8.0], settings=TuneSettings(T2_lo=1e199, T2_hi=1e200, T2_step=1e199))
    assert r.status[0] in ("nan", "no_bracket") and math.isnan(r.T2[0]) and r.converged[0] is None


def test_chunks_keep_every_thread_busy():
    import numba

    threads = numba.get_num_threads()
    sizes = []
    for sl in timed_chunks(200, seconds=1e-9, first=1):           # cases that take "forever" per second
        sizes.append(sl.stop - sl.start)
    assert all(s >= min(threads, 200 - sum(sizes[:i])) for i, s in enumerate(sizes))

"""CodegenConfig.trig: the default ("poly") renders the vectorisable beetleleg_gen.solvers.trig functions in
every kernel of the model's algebra and a lane kernel; "libm" renders math.sin/math.cos and no lane kernel,
and its kernels run to the same results within what the last bits of sin/cos can move them."""

from __future__ import annotations

import re

import pytest

from beetleleg_gen.derive.codegen import CodegenConfig, render_model
from beetleleg_gen.derive.spec import MODELS_DIR, load_spec


@pytest.fixture(scope="module")
def spec():
    return load_spec(MODELS_DIR / "three_link.toml")


def test_an_unknown_trig_is_refused():
    with pytest.raises(ValueError, match="trig"):
        CodegenConfig(trig="svml")


def test_default_is_poly_with_lanes():
    assert CodegenConfig().trig == "poly" and CodegenConfig().lane_width == 8
    assert CodegenConfig(trig="libm").lane_width == 0 and CodegenConfig(trig="poly", lane_width=0).lane_width == 0


def test_libm_calls_math_and_poly_calls_the_vectorisable_functions(spec):
    libm = render_model(spec, CodegenConfig(trig="libm"))
    poly = render_model(spec, CodegenConfig(trig="poly", lane_width=0))
    assert "vsin(" not in libm and "from beetleleg_gen.solvers.trig" not in libm
    assert "from beetleleg_gen.solvers.trig import scos, ssin, ssincos, vcos, vsin, vsincos" in poly
    # the model's algebra: every sin/cos of a joint angle (only initial_angles' angle wrap keeps libm)
    calls = lambda src, fn: set(re.findall(rf"\b{fn}\((\w+\[?\d*\]?)\)", src))
    assert calls(poly, "math.sin") == {"a0", "a1", "a2"} and calls(poly, "math.cos") == {"a0", "a1", "a2"}
    both = calls(poly, "ssincos")
    assert both and calls(poly, "ssin") | both == calls(libm, "math.sin") - {"a0", "a1", "a2"}
    assert calls(poly, "scos") | both == calls(libm, "math.cos") - {"a0", "a1", "a2"}
    assert not calls(poly, "vsincos") | calls(poly, "vsin") | calls(poly, "vcos")      # no lane kernel here
    # nothing else changes: s1, c1 = ssincos(u) stands for s1 = math.sin(u) and c1 = math.cos(u)
    def as_libm(src):
        src = src.replace("from beetleleg_gen.solvers.trig import scos, ssin, ssincos, vcos, vsin, vsincos  "
                          "# noqa: F401 -- not all used\n", "")
        src = src.replace("Options:   CodegenConfig(trig='poly', lane_width=0)\n", "")
        src = re.sub(r"^( *)(s\d+), (c\d+) = ssincos\(([^)]*)\)$",
                     r"\1\2 = math.sin(\4)\n\1\3 = math.cos(\4)", src, flags=re.M)
        return re.sub(r"\bs(sin|cos)\(", r"math.\1(", src)
    assert as_libm(poly) == libm


@pytest.mark.slow
def test_libm_kernels_run_to_the_poly_results(tmp_path):
    from beetleleg_gen.bench.trig_study import variant_models
    from beetleleg_gen.kernels import _LOADED, get_model
    from beetleleg_gen.simulate import simulate

    before = simulate("three-link", 6, 8, 1400, friction=10, step_ms=0.1)
    assert "vsin" in vars(get_model("three-link").module)
    try:
        variant_models(tmp_path, models=("three-link",), trig="libm")
        assert "vsin" not in vars(get_model("three-link").module)
        after = simulate("three-link", 6, 8, 1400, friction=10, step_ms=0.1)
    finally:
        _LOADED.pop("three-link", None)
    assert after.stop_reason == before.stop_reason
    assert abs(after.time_ms - before.time_ms) < 1e-9
    assert abs(after.xtravel_mm - before.xtravel_mm) < 1e-9 and abs(after.ytravel_mm - before.ytravel_mm) < 1e-9


def test_lane_width_needs_the_vectorisable_trig():
    with pytest.raises(ValueError, match="lane_width"):
        CodegenConfig(trig="libm", lane_width=8)
    with pytest.raises(ValueError, match="lane_width"):
        CodegenConfig(trig="poly", lane_width=-1)


def test_the_lane_kernel_is_rendered_unless_lane_width_is_0(spec):
    assert "run_batch_lanes" not in render_model(spec, CodegenConfig(trig="poly", lane_width=0))
    assert "\nLANE_WIDTH = 8\n" in render_model(spec)
    src = render_model(spec, CodegenConfig(trig="poly", lane_width=4))
    assert "\nLANE_WIDTH = 4\n" in src and "def run_batch_lanes(" in src
    assert "def _lanes_stage_free(" in src and "def _lanes_stage_locked(" in src     # three joints: stage loops
    fused = render_model(spec, CodegenConfig(trig="poly", lane_width=4, lane_fuse=True))
    assert "def _lanes_rk4_free(" in fused and "def _lanes_rk4_locked(" in fused and "_lanes_stage_" not in fused
    assert "LANE_ROW_ACC" in src and "LANE_ROW_ACC" not in fused
    # the lanes' right-hand sides: the scalar ones, line for line, with the trig inlined
    scalar = src[src.index("def _deriv_locked("):].split("\n\n\n")[0]
    lanes = src[src.index("def _lanes_deriv_locked("):].split("\n\n\n")[0]
    assert "vsincos(" in lanes and "ssincos(" not in lanes
    assert re.sub(r"\bv(sin|cos|sincos)\(", r"s\1(", lanes.split('"""')[2]) == scalar.split('"""')[2]


def test_a_model_with_muscles_gets_no_lane_kernel():
    from tests.helpers import ROOT

    src = render_model(load_spec(ROOT / "examples" / "specs" / "three_link_muscles.toml"))
    assert "def run_batch_lanes(" not in src and "def ssincos" not in src and "ssincos(" in src
    assert "Options:   CodegenConfig(trig='poly', lane_width=0)" in src

"""The ahead-of-time run kernel (:mod:`beetleleg_gen.aot`): the same bits as the JIT kernel, taken only for
the module it was built for and the arguments it was compiled for, and an install that goes on without it."""

import shutil
import sysconfig
from types import SimpleNamespace

import numpy as np
import pytest

import beetleleg_gen.kernels as kernels
from beetleleg_gen import aot, warm
from beetleleg_gen.kernels import get_model
from beetleleg_gen.simulate import simulate

_HAS_CC = shutil.which("cc") is not None or shutil.which("gcc") is not None


def _args(**change):
    args = dict(mode=0, y0=np.zeros(4), p=np.ones(5), tau=np.zeros((1, 3)), t_f=np.inf, settings=np.zeros(9),
                h=1e-4, t_max=2.0, traj=np.empty((0, 7)), y_end=np.empty(4), out=np.empty(16))
    args.update(change)
    return tuple(args.values())


@pytest.mark.parametrize("change", [
    {}, {"mode": np.int64(1)}, {"t_f": 10}, {"h": np.float64(1e-4)},
])
def test_arguments_it_was_compiled_for_run_on_the_aot_kernel(change):
    run = aot.checked_run(lambda *a: "aot", lambda *a: "jit")
    assert run(*_args(**change)) == "aot"


@pytest.mark.parametrize("change", [
    {"y0": np.zeros(8)[::2]},                           # not contiguous
    {"tau": np.zeros((3, 2)).T},                        # Fortran order
    {"p": np.ones(5, dtype=np.float32)},                # another dtype
    {"traj": np.empty(7)},                              # another dimension
    {"mode": 0.0},                                      # a float mode
    {"h": True},                                        # a bool is no number here
    {"out": np.broadcast_to(np.empty(1), (16,))},       # read-only
])
def test_arguments_it_was_not_compiled_for_run_on_the_jit_kernel(change):
    run = aot.checked_run(lambda *a: "aot", lambda *a: "jit")
    assert run(*_args(**change)) == "jit"
    assert run(*_args()[:-1]) == "jit"                  # one argument short


def test_a_module_with_other_inputs_looks_for_another_aot_kernel(tmp_path):
    def model(sha):
        return SimpleNamespace(module=SimpleNamespace(__name__="beetleleg_gen.generated.leg",
                                                      __file__=str(tmp_path / "leg.py"), INPUTS_SHA256=sha))
    a, b = aot.aot_path(model("a" * 64)), aot.aot_path(model("b" * 64))
    assert a != b and a.parent == b.parent == tmp_path / aot.AOT_FOLDER
    assert aot.load_run(model("a" * 64)) is None                   # none built: the JIT kernel


def test_warm_goes_on_with_one_line_when_the_aot_kernel_cannot_be_built(monkeypatch, tmp_path, capsys):
    def no_compiler(m):
        raise OSError("no C compiler\nsecond line")
    monkeypatch.setattr(aot, "aot_path", lambda m: tmp_path / "missing.so")
    monkeypatch.setattr(aot, "build", no_compiler)
    warm._build_aot(get_model("two-link"))
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "two-link" in err[0] and "OSError: no C compiler" in err[0]


@pytest.mark.slow
@pytest.mark.skipif(not _HAS_CC, reason="numba.pycc needs a C compiler")
def test_an_aot_run_equals_the_jit_run_bit_for_bit(monkeypatch, tmp_path):
    m = get_model("two-link")
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    monkeypatch.setattr(aot, "aot_path", lambda model: tmp_path / aot.AOT_FOLDER / (aot._stem(model) + suffix))
    stale = tmp_path / aot.AOT_FOLDER / (aot._stem(m)[:-16] + "0" * 16 + suffix)     # built for other inputs
    other_model = tmp_path / aot.AOT_FOLDER / ("x" + aot._stem(m) + suffix)
    for p in (stale, other_model):
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"")
    path = aot.build(m)
    assert path.exists() and not list(path.parent.glob("tmp*"))      # moved into place, nothing left over
    assert not stale.exists() and other_model.exists()           # the module's old kernel removed, no other

    def results(with_aot):
        monkeypatch.setattr(kernels, "_SINGLE_RUN", {})
        if not with_aot:
            monkeypatch.setattr(aot, "load_run", lambda model: None)
        out = [simulate("two-link", x, y, T2, trajectory=True, step_ms=0.05)
               for x, y, T2 in ((6, 8, 1450.0), (2, 12, 900.0), (9, 5, 2500.0))]
        assert hasattr(m.single_run_kernel("run"), "aot") == with_aot
        return out

    for a, j in zip(results(True), results(False)):
        assert (a.stop_reason, a.time_ms, a.xtravel_mm, a.ytravel_mm) == (j.stop_reason, j.time_ms, j.xtravel_mm,
                                                                         j.ytravel_mm)
        assert np.array_equal(np.asarray(a.trajectory), np.asarray(j.trajectory))

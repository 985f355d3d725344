"""evaluate_batch is evaluate bit for bit at every point, and what makes it fast changes no bit.

Every signal of every point (good or failed: a failed point has the scalar call's safe values) is
the scalar call's double, sign of zero included (NaN equal to NaN), over the kinds of program of
tests/test_python_batch.py, where numpy's elementary functions are libm's. On a CPU with AVX-512,
numpy's float64 sin, cos, exp and power are its own (SVML), a few ulp from libm's that the scalar
call uses, so that comparison runs in a fresh interpreter with numpy's AVX-512 paths turned off
(``NPY_DISABLE_CPU_FEATURES``, tests/libm_numpy.py): the same test on every x86 CPU; in the process
itself it holds the codes and the 1e-12 contract. The batch body's two rewrites are checked against numpy written here:
an operation written into a row (``out=``) is the Python operator's result bit for bit, and
freeing each name after its last use (``del``) gives the same values while the batch's largest
heap (tracemalloc, which numpy reports its arrays to) shrinks.
"""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest

from hons_codegen.codegen.backends.python import batch as batch_mod
from hons_codegen.derive.load import load_spec
from tests import libm_numpy
from tests.ctools import EXAMPLES, ROOT
from tests.test_python_batch import FIELDS, _module, _points


def _same_bits(want, got) -> bool:
    """The same doubles, -0 apart from +0, NaN equal to NaN."""
    want, got = np.asarray(want, dtype=float), np.asarray(got, dtype=float)
    return (want.shape == got.shape and np.array_equal(want, got, equal_nan=True)
            and np.array_equal(np.signbit(want), np.signbit(got)))


@pytest.mark.parametrize("spec_path", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml",
                                       EXAMPLES / "fig7d_switching.yaml", EXAMPLES / "fig5_nmf31.yaml",
                                       EXAMPLES / "example2.yaml"], ids=lambda p: p.stem)
def test_batch_is_the_scalar_call(spec_path, tmp_path):
    """Bit for bit where numpy's elementary functions are libm's (tests/libm_numpy.py), else the same
    codes and the values to 1e-12 (the contract; on AVX-512 numpy's own are a few ulp off)."""
    exact = libm_numpy.libm_numpy()
    if exact:
        libm_numpy.check_libm()
    spec = load_spec(spec_path)
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 1200, seed=20261220)
    batch = mod.evaluate_batch(th, t, x)
    good = 0
    for k in range(len(t)):
        sig = mod.evaluate(list(th[k]), float(t[k]), list(x[k]))
        assert (sig.code, sig.fault_state) == (batch.code[k], batch.fault_state[k]), k
        good += sig.code == mod.OK
        for f in FIELDS:
            want, got = np.asarray(getattr(sig, f), dtype=float), np.asarray(getattr(batch, f)[k], dtype=float)
            same = _same_bits(want, got) if exact else np.allclose(got, want, rtol=1e-12, atol=1e-300, equal_nan=True)
            assert same, (f, k, want, got)
    assert good > 250  # the law ran at many points, not only the checks


def test_batch_is_the_scalar_call_bit_for_bit_with_libm_numpy():
    """The test above, bit for bit, in a fresh interpreter whose numpy's elementary functions are libm's."""
    if libm_numpy.libm_numpy():  # already that interpreter: the test above compared bits
        return
    libm_numpy.run_tests("tests/test_python_batch_bits.py::test_batch_is_the_scalar_call", 5)


_ARRAYS = {"a": np.array([1.5, -0.0, 0.0, 3e-300, -7.25, math.inf, math.nan, 1e300, 2.0]),
           "b": np.array([0.3, 2.0, -0.0, 1e-10, 4.0, -math.inf, 1.0, 1e300, -2.0]),
           "c": np.array([-1.0, 0.5, 1e-320, 5.0, math.nan, 2.0, 3.0, -1e300, 0.0])}


@pytest.mark.parametrize("expr", ["a*b - c", "-(a*c + 0.1)/(-2.0*a + 2.0*b) + (b*c + 0.1)/(2.0*b - 2.0*c)",
                                  "0.5*a*(b*c + 0.1) - 0.5*c*(a*b + 0.1)", "-a", "-b*c", "1.5 - c",
                                  "np.sqrt(a*a + 1.0)", "np.abs(b)", "25.0*c*np.abs(a) - b", "a/b", "-a + c"])
def test_an_operation_into_a_row_is_the_operator(expr):
    rng = np.random.default_rng(20261220)
    names = {k: np.concatenate([v, rng.normal(0.0, 3.0, 200)]) for k, v in _ARRAYS.items()} | {"np": np}
    with np.errstate(all="ignore"):
        want = eval(expr, {}, names)  # the Python operators on numpy arrays: what the scalar body's text does
        row = np.full(want.shape, 123.0)
        call = batch_mod.into("row", expr)
        assert call is not None and "out=row" in call
        exec(call, {}, names | {"row": row})
    assert _same_bits(want, row), (expr, call)


@pytest.mark.parametrize("expr", ["a", "a**(1.0/3.0)", "2.0**(-0.3*a)", "np.arctan2(a, b)", "x[0]", "(a, b)"])
def test_what_is_not_one_operation_is_left_to_the_operator(expr):
    assert batch_mod.into("row", expr) is None


def test_names_are_freed_after_their_last_use_only():
    lines = ["    a = x + 1.0", "    b = a * 2.0  # a comment", "    c = (b", "         + a)", "    out.v = c",
             "    d = c - x", "    out.w = d * b"]
    freed = batch_mod.free_after_last_use(lines, frozenset({"out", "x"}))
    # a is last read by the statement that ends on the continued line; b and d by the last statement,
    # after which nothing is freed; c by the statement before it; out and x are parameters
    assert freed == lines[:4] + ["    del a"] + lines[4:6] + ["    del c"] + lines[6:]

    class Out:
        pass

    def run(body: list[str]) -> tuple[float, float]:
        scope: dict = {}
        exec("def f(out, x):\n" + "\n".join(body), scope)
        o = Out()
        scope["f"](o, np.arange(4.0))
        return o.v, o.w

    for got, want in zip(run(freed), run(lines), strict=True):
        assert _same_bits(want, got)


def _peak(mod, th, t, x) -> int:
    mod.evaluate_batch(th, t, x)  # the heap hint and the caches of the first call
    tracemalloc.start()
    try:
        mod.evaluate_batch(th, t, x)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_freeing_names_keeps_the_values_and_shrinks_the_heap(tmp_path, monkeypatch):
    spec = load_spec(EXAMPLES / "example1.yaml")
    fast = _module(spec, tmp_path / "fast")
    monkeypatch.setattr(batch_mod, "free_after_last_use", lambda lines, keep: lines)
    kept = _module(spec, tmp_path / "kept")
    assert "del " in (tmp_path / "fast" / "example1_controller.py").read_text()
    t, x, th = _points(spec, 4096, seed=20261221)
    a, b = fast.evaluate_batch(th, t, x), kept.evaluate_batch(th, t, x)
    for f in (*FIELDS, "code", "fault_state"):
        assert _same_bits(getattr(a, f), getattr(b, f)), f
    # measured 1.13 MB against 1.61 MB at K = 4096 (0.70)
    assert _peak(fast, th, t, x) < 0.8 * _peak(kept, th, t, x)

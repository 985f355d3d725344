"""The scalar Python controller's unrolled recurrences ``_fuzzy_diag_K(s)`` (codegen/backends/python/
fuzzy.py) are the generic ``_fuzzy_diag`` with the step's constants, bit for bit: at random sums near
and far from the centres, at the clamps, at ±0, ±inf, NaN and where exp overflows (the same
OverflowError), for layouts of 2 to 8 centres with negative, zero and positive first centres and
spacings that are not 1; a layout of 9 centres keeps the generic loop. The batch recurrence is the
scalar one bit for bit, also where the points share their nearest centres."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import sympy as sp

from hons_codegen.derive import program as prog
from hons_codegen.derive.load import load_spec
from tests import libm_numpy
from tests.ctools import EXAMPLES
from tests.test_deploy_codegen import write_variant
from tests.test_python_batch import _module

LAYOUTS = [(5, [-2, 2], 2), (2, [-1, 1], 1), (3, [-3, 0.5], 0.7), (4, [0, 3], 3), (6, [1, 6], 1.5),
           (8, [-4, 4], 2)]


def _generic_args(lay) -> tuple:
    """dim, 1/dim, c0, h, 1/h, m, 1/spread^2, C, q of the layout, each the double nearest the exact value."""
    g = prog.diagonal(lay)
    assert g is not None
    return (float(g.dim), float(sp.Rational(1, g.dim)), float(g.c0), float(g.h), float(1 / g.h), g.m,
            float(g.inv2), float(g.curv), float(g.q))


def _sums(rng: random.Random, lay) -> list[float]:
    c0, cm = float(lay.centers[0][0]), float(lay.centers[-1][0])
    dim = len(lay.centers[0])
    near = [rng.uniform(dim * (c0 - 3), dim * (cm + 3)) for _ in range(3000)]
    far = [rng.choice((-1, 1)) * 10 ** rng.uniform(-5, 308) for _ in range(1000)]
    centres = [dim * float(r[0]) + d for r in lay.centers for d in (-1e-12, 0.0, 1e-12, 0.5 * dim)]
    return near + far + centres + [0.0, -0.0, math.inf, -math.inf, math.nan, 1e308, -1e308, 5e-324]


def _call(f, *args):
    try:
        return repr(f(*args))
    except OverflowError:
        return "OverflowError"


@pytest.mark.parametrize("rules,centre_range,spread", LAYOUTS)
def test_unrolled_recurrence_is_the_generic_one_bit_for_bit(rules, centre_range, spread, tmp_path):
    src = write_variant(EXAMPLES / "example1.yaml", tmp_path / "v.yaml",
                        design={"fuzzy": {"rules": rules, "center_range": centre_range, "spread": spread}})
    spec = load_spec(src)
    mod = _module(spec, tmp_path / "out")
    text = (tmp_path / "out" / f"{spec.name}_controller.py").read_text()
    rng = random.Random(rules)
    for k, lay in enumerate(spec.fuzzy, start=1):
        fast, args = getattr(mod, f"_fuzzy_diag_{k}"), _generic_args(lay)
        assert f"_fuzzy_diag_{k}(zsum_{k})" in text
        for s in _sums(rng, lay):
            assert _call(fast, s) == _call(mod._fuzzy_diag, s, *args), (k, s)
    assert "= _fuzzy_diag(" not in text  # every step of these layouts is unrolled


@pytest.mark.parametrize("rules,centre_range,spread", LAYOUTS[:4])
def test_batch_recurrence_is_the_scalar_one(rules, centre_range, spread, tmp_path):
    """_fuzzy_diag_batch over arrays against _fuzzy_diag point by point: all the sums at once, and
    sums that share one nearest centre or a few (so the centres no point has are left out). Bit for
    bit where numpy's exp is libm's (tests/libm_numpy.py), else to 1e-13."""
    exact = libm_numpy.libm_numpy()
    if exact:
        libm_numpy.check_libm()
    src = write_variant(EXAMPLES / "example1.yaml", tmp_path / "v.yaml",
                        design={"fuzzy": {"rules": rules, "center_range": centre_range, "spread": spread}})
    spec = load_spec(src)
    mod = _module(spec, tmp_path / "out")
    rng = random.Random(100 + rules)
    for lay in spec.fuzzy:
        args = _generic_args(lay)
        sums = _sums(rng, lay)
        dim, c0, cm = len(lay.centers[0]), float(lay.centers[0][0]), float(lay.centers[-1][0])
        groups = [sums, sums[:1], sums[:0]] + [[dim * float(r[0]) + rng.uniform(-0.1, 0.1) for _ in range(50)]
                                               for r in lay.centers]
        groups += [[rng.uniform(dim * c0, dim * (c0 + cm) / 2) for _ in range(50)],
                   [rng.uniform(dim * (c0 + cm) / 2, dim * cm) for _ in range(50)]]
        for group in groups:
            with np.errstate(all="ignore"):
                got = mod._fuzzy_diag_batch(np.array(group, dtype=float), *args)
            for k, s in enumerate(group):
                try:
                    want = mod._fuzzy_diag(s, *args)
                except OverflowError:
                    continue  # the scalar call re-evaluates with IEEE arithmetic (test_python_batch)
                pair = (float(got[0][k]), float(got[1][k]))
                if exact:
                    assert repr(pair) == repr(want), (s, got[0][k], want)
                else:  # this CPU's numpy: its exp may be its own, a few ulp from libm's
                    assert all(a == b or math.isclose(a, b, rel_tol=1e-13) or (math.isnan(a) and math.isnan(b))
                               for a, b in zip(pair, want, strict=True)), (s, pair, want)


def test_batch_recurrence_is_the_scalar_one_bit_for_bit_with_libm_numpy():
    """The test above, bit for bit, in a fresh interpreter whose numpy's exp is libm's."""
    if libm_numpy.libm_numpy():  # already that interpreter: the test above compared bits
        return
    libm_numpy.run_tests("tests/test_python_unrolled.py::test_batch_recurrence_is_the_scalar_one", 4)


def test_nine_centres_keep_the_generic_loop(tmp_path):
    src = write_variant(EXAMPLES / "example1.yaml", tmp_path / "v.yaml",
                        design={"fuzzy": {"rules": 9, "center_range": [-2, 2], "spread": 2}})
    spec = load_spec(src)
    mod = _module(spec, tmp_path / "out")
    text = (tmp_path / "out" / f"{spec.name}_controller.py").read_text()
    assert "_fuzzy_diag_1" not in text and "= _fuzzy_diag(" in text
    assert mod.evaluate([3.0, 4.0], 1.0, [0.4, 0.1]).code == mod.OK

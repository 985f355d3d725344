"""The two-exponential recurrence of the default fuzzy layout (docs/mathematics.md §8) against the
generic evaluation and against a 50-digit one.

The recurrence never forms |z - c_j|^2, so far from the centers it is the more accurate of the
two: the generic path loses about eps * max_j d_j to cancellation (1e-9 at |z| ~ 1e3), the
recurrence stays within a few 1e-14 of the exact value. Where the generic path is itself accurate
to 1e-13 the two agree to 1e-13 relative.
"""

from __future__ import annotations

import math
import random

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

import hons_codegen.derive.ordering as ordering
import hons_codegen.derive.program as program
from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import FuzzyLayout
from tests.ctools import EXAMPLES, CController, compile_c, import_module


def _exact(z, cs, iota) -> float:
    with mp.workdps(50):
        d = [sum((mp.mpf(zk) - mp.mpf(c)) ** 2 for zk in z) / mp.mpf(iota) ** 2 for c in cs]
        dmin = min(d)
        w = [mp.exp(dmin - dj) for dj in d]
        return float(sum(x * x for x in w) / sum(w) ** 2)


def _generic(z, cs, iota) -> float:
    """The generic helper's arithmetic (NAME_fuzzy_norm2 / _fuzzy_norm2)."""
    d = [sum((zk - c) * (zk - c) for zk in z) * (1.0 / (iota * iota)) for c in cs]
    dmin = min(d)
    w = [math.exp(dmin - dj) for dj in d]
    return sum(x * x for x in w) / sum(w) ** 2


def _points(dim: int, rng: random.Random, count: int):
    """Near the centers, far along the diagonal, and far off it (mean near the centers, |z| large)."""
    for k in range(count):
        scale = 10 ** rng.uniform(-2, 3)
        if k % 3 == 0:
            yield [rng.gauss(0, 1) * scale for _ in range(dim)]
        elif k % 3 == 1:
            yield [rng.gauss(scale * rng.choice((-1, 1)), 0.3) for _ in range(dim)]
        else:
            yield [rng.uniform(-3, 3) for _ in range(dim)]


@pytest.mark.parametrize("m,c0,h,iota", [(5, -2.0, 1.0, 2.0), (16, -4.0, 0.5, 3.0), (64, -8.0, 0.25, 1.0)])
@pytest.mark.parametrize("dim", [4, 6, 22])
def test_recurrence_is_within_3e_14_of_50_digits(m, c0, h, iota, dim, tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    generate(spec, tmp_path)
    mod = import_module(tmp_path / "example1_controller.py")
    cs = [c0 + j * h for j in range(m)]
    lay = FuzzyLayout(tuple(tuple(program.sp.Rational(c).limit_denominator(1000) for _ in range(dim)) for c in cs),
                      tuple(program.sp.Rational(iota).limit_denominator(1000) for _ in cs))
    dg = program.diagonal(lay)
    assert dg is not None and dg.m == m
    rng = random.Random(1000 * m + dim)
    worst_fast = worst_vs_generic = 0.0
    for z in _points(dim, rng, 600):
        got, inv = mod._fuzzy_diag(math.fsum(z), float(dim), 1.0 / dim, c0, h, 1.0 / h, m, float(dg.inv2),
                                   float(dg.curv), math.exp(-2.0 * float(dg.curv)))
        assert abs(inv * got - 1.0) <= 4e-16
        exact, gen = _exact(z, cs, iota), _generic(z, cs, iota)
        assert 1.0 / m - 1e-15 <= got <= 1.0 + 1e-15
        worst_fast = max(worst_fast, abs(got - exact) / exact)
        dmax = max(sum((zk - c) ** 2 for zk in z) / iota**2 for c in cs)
        if 8 * dmax * 2.2e-16 <= 1e-14:  # where the generic path's own rounding is below 1e-14
            worst_vs_generic = max(worst_vs_generic, abs(got - gen) / gen)
    assert worst_fast <= 3e-14, worst_fast
    assert worst_vs_generic <= 1e-13, worst_vs_generic


def test_layouts_that_are_not_the_default_shape_keep_the_generic_path():
    r = program.sp.Rational
    diag = FuzzyLayout(((r(-1),) * 4, (r(0),) * 4, (r(1),) * 4), (r(2),) * 3)
    assert program.diagonal(diag) is not None
    for lay in (FuzzyLayout(((r(-1),) * 4, (r(0),) * 4, (r(2),) * 4), (r(2),) * 3),  # uneven spacing
                FuzzyLayout(((r(-1),) * 4, (r(0),) * 4, (r(1),) * 4), (r(2), r(2), r(3))),  # two spreads
                FuzzyLayout(((r(-1),) * 4, (r(0), r(0), r(0), r(1)), (r(1),) * 4), (r(2),) * 3),  # off the diagonal
                FuzzyLayout(((r(0),) * 4,), (r(2),))):  # one rule
        assert program.diagonal(lay) is None


@pytest.mark.parametrize("spec_name", ["example1.yaml", "example2.yaml"])
def test_generated_fast_controller_equals_generic_one(spec_name, tmp_path, monkeypatch):
    """The same spec generated twice, the second time with the recurrence switched off, at random
    points inside the constraint set (theta up to 1e3 and x near its bounds, so Z_i lies far from
    every center): each ||Omega_i||^2 of the fast build is within 3e-14 of a 50-digit evaluation at
    that Z_i, and within 1e-13 (plus the generic build's own cancellation error, 8 eps max_j d_j) of
    the generic build."""
    spec = load_spec(EXAMPLES / spec_name)
    generate(spec, tmp_path / "fast")
    monkeypatch.setattr(ordering, "diagonal", lambda layout: None)  # where build() looks it up
    generate(spec, tmp_path / "generic")
    monkeypatch.undo()
    src = {k: (tmp_path / k / f"{spec.name}_controller.c").read_text() for k in ("fast", "generic")}
    assert f"{spec.name}_fuzzy_diag(" in src["fast"] and f"{spec.name}_fuzzy_norm2(" not in src["fast"]
    assert f"{spec.name}_fuzzy_diag(" not in src["generic"]
    cs = {k: CController.for_spec(compile_c([tmp_path / k / f"{spec.name}_controller.c"],
                                            tmp_path / k / "lib.so", ["-O2"], "shared"), spec) for k in src}
    yd = [sp.lambdify(T, sp.diff(spec.reference, T, k)) for k in range(spec.n)]
    bound = lambda e, t, inf: inf if e is None else float(e.subs(T, t))  # noqa: E731
    rng = np.random.default_rng(5)
    compared = vs_generic = 0
    for _ in range(600):
        t = float(rng.uniform(0, float(spec.horizon)))
        x = []
        for st in spec.states:
            pc = st.piece_at(t)
            lo, hi = bound(pc.lower, t, -5.0), bound(pc.upper, t, 5.0)
            f = rng.choice([rng.uniform(0.05, 0.95), rng.uniform(0.9999, 0.999999), rng.uniform(1e-6, 1e-4)])
            x.append(lo + (hi - lo) * float(f))
        theta = [float(10 ** rng.uniform(-1, 3) if rng.uniform() < 0.5 else rng.uniform(0.5, 3)) for _ in spec.states]
        res = {k: c.evaluate(c.state(theta), t, x) for k, c in cs.items()}
        (rc_f, sig_f), (rc_g, sig_g) = res["fast"], res["generic"]
        assert rc_f == rc_g
        if rc_f != 0:
            continue
        compared += 1
        for i, lay in enumerate(spec.fuzzy):
            z = x[: i + 1] + [sig_f.xi[i]] + [float(yd[k](t)) for k in range(i + 1)] + [theta[i]]
            cs_, iota = [float(r[0]) for r in lay.centers], float(lay.spreads[0])
            exact, a, b = _exact(z, cs_, iota), sig_f.omega2[i], sig_g.omega2[i]
            assert abs(a - exact) <= 3e-14 * exact, (t, x, theta, i, a, exact)
            generic_error = 8 * 2.2e-16 * max(sum((zk - c) ** 2 for zk in z) / iota**2 for c in cs_)
            assert abs(a - b) <= (1e-13 + generic_error) * b, (t, x, theta, i, a, b, generic_error)
            vs_generic += generic_error <= 1e-13  # points where the agreement is 2e-13 or better
    assert compared > 300 and vs_generic > 100, (compared, vs_generic)

"""evaluate_batch's cheap paths keep its contract: u and mu_n are kept as the law left them only
when they are fresh arrays of their own (so resetting the failed points touches nothing else), the
inputs are never written, the good-input shortcut gives the codes of the checks it skips, and a
batch of good points equals the same points inside a batch with failing ones (so the checks that
return early when nothing fails change no value)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hons_codegen.derive.load import load_spec
from tests.ctools import EXAMPLES, ROOT
from tests.test_python_batch import _module, _points


@pytest.mark.parametrize("spec_path", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"],
                         ids=lambda p: p.stem)
def test_batch_results_own_their_memory_and_inputs_stay(spec_path, tmp_path):
    spec = load_spec(spec_path)
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 600, seed=20261219)
    t0, x0, th0 = t.copy(), x.copy(), th.copy()
    out = mod.evaluate_batch(th, t, x)
    for a, b in ((t, t0), (x, x0), (th, th0)):  # the inputs as they were
        assert np.array_equal(a, b, equal_nan=True)
    arrays = [out.u, out.mu_n, out.theta_dot, out.xi, out.e, out.alpha, out.omega2, out.lower, out.upper]
    for i, a in enumerate(arrays):
        for b in arrays[i + 1:] + [t, x, th]:
            assert not np.shares_memory(a, b)
    assert out.u.flags.owndata and out.mu_n.flags.owndata
    bad = out.code != mod.OK
    assert bad.any() and (~bad).any()
    assert (out.u[bad] == mod.SAFE_U).all() and (out.mu_n[bad] == 0.0).all()
    for k in np.flatnonzero(bad)[:50]:  # the codes of the checks the good-input shortcut skips
        assert mod.evaluate(list(th[k]), float(t[k]), list(x[k])).code == out.code[k]


def test_good_points_alone_equal_the_same_points_among_failing_ones(tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 800, seed=20261220)
    mixed = mod.evaluate_batch(th, t, x)
    good = mixed.code == mod.OK
    alone = mod.evaluate_batch(th[good], t[good], x[good])  # every check returns early here
    assert (alone.code == mod.OK).all()
    for f in ("u", "mu_n", "theta_dot", "xi", "e", "alpha", "omega2", "lower", "upper"):
        assert np.array_equal(getattr(alone, f), getattr(mixed, f)[good]), f
    k = int(np.flatnonzero(good)[0])
    sig = mod.evaluate(list(th[k]), float(t[k]), list(x[k]))
    assert math.isclose(sig.u, alone.u[0], rel_tol=1e-12, abs_tol=1e-300)

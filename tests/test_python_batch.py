"""evaluate_batch of the generated Python is evaluate at every point: the same code (and fault
state) per point and the same signals to 1e-12, on random points inside and outside the bounds,
with non-finite and hostile inputs, over each kind of program (recurrence and table fuzzy
layouts, a piecewise-in-time mapping, runtime parameters with saturation, caller-supplied
signals); the codes also against the compiled C."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.codegen.options import Options, parse_caller_signals
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.inputs import expression_inputs
from tests.ctools import EXAMPLES, ROOT, build_controller, import_module
from tests.test_deploy_codegen import write_variant

FIELDS = ("u", "theta_dot", "xi", "e", "alpha", "omega2", "lower", "upper", "mu_n")
HOSTILE = [math.inf, -math.inf, math.nan, 1e300, -1e300, 1e30, -1e30, 0.0, -0.0]
THETA_HOSTILE = [0.0, -1.0, math.inf, math.nan, 1e300, 1e-300]


def _module(spec, folder, options=None):
    generate(spec, folder, options)
    return import_module(folder / f"{spec.name}_controller.py")


def _points(spec, k: int, seed: int):
    """k points: mostly inside the bounds (so the law runs), some anywhere, some hostile."""
    rng = np.random.default_rng(seed)
    n, horizon = spec.n, float(spec.horizon)
    t = rng.uniform(0.0, horizon, k)
    x = np.empty((k, n))
    th = rng.uniform(0.05, 8.0, (k, n))
    for j in range(k):
        e = expression_inputs(spec, float(t[j]))
        for i, (lo, hi) in enumerate(zip(e["lower"], e["upper"], strict=True)):
            lo, hi = (lo if math.isfinite(lo) else -2.0), (hi if math.isfinite(hi) else 2.0)
            x[j, i] = lo + (hi - lo) * rng.uniform(0.05, 0.95)
    anywhere = rng.random(k) < 0.25
    x[anywhere] = rng.uniform(-3.0, 3.0, (int(anywhere.sum()), n))
    for arr, pool, share in ((x, HOSTILE, 0.03), (th, THETA_HOSTILE, 0.03)):
        hit = rng.random(arr.shape) < share
        arr[hit] = rng.choice(pool, int(hit.sum()))
    bad_t = rng.random(k) < 0.02
    t[bad_t] = rng.choice([math.nan, math.inf, -math.inf, -1e300], int(bad_t.sum()))
    return t, x, th


def _scale(values: np.ndarray) -> float:
    finite = np.abs(values[np.isfinite(values)])
    return float(finite.max()) if finite.size else 1.0


def _compare(mod, batch, t, x, th, inputs=None, params=None) -> np.ndarray:
    """Each point's scalar call against the batch; returns the scalar codes."""
    codes = []
    ok = batch.code == mod.OK
    scales = {f: _scale(np.asarray(getattr(batch, f))[ok]) if ok.any() else 1.0 for f in FIELDS}
    for k in range(len(t)):
        args = [list(th[k]), float(t[k]), list(x[k])]
        if inputs is not None:
            args.append(inputs[k])
        sig = mod.evaluate(*args) if params is None else mod.evaluate(*args, params)
        codes.append(sig.code)
        assert (sig.code, sig.fault_state) == (batch.code[k], batch.fault_state[k]), (k, t[k], x[k], th[k])
        for f in FIELDS:
            want = np.asarray(getattr(sig, f), dtype=float)
            got = np.asarray(getattr(batch, f)[k], dtype=float)
            assert np.array_equal(np.isfinite(want), np.isfinite(got)), (f, k, want, got)
            fin = np.isfinite(want)
            assert np.array_equal(want[~fin], got[~fin]), (f, k, want, got)  # +-inf bounds, exactly
            # relative 1e-12, with a floor of 1e-12 of the signal's size where a value is a difference
            assert np.allclose(got[fin], want[fin], rtol=1e-12, atol=1e-12 * scales[f]), (f, k, want, got)
        for f in ("u_unsat", "saturated"):
            if hasattr(sig, f):
                assert math.isclose(getattr(sig, f), getattr(batch, f)[k], rel_tol=1e-12, abs_tol=1e-300), f
    return np.array(codes)


@pytest.mark.parametrize("spec_path", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml",
                                       EXAMPLES / "fig7d_switching.yaml", EXAMPLES / "fig5_nmf31.yaml"],
                         ids=lambda p: p.stem)
def test_batch_is_the_scalar_call_at_every_point(spec_path, tmp_path):
    spec = load_spec(spec_path)
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 1500, seed=20261217)
    batch = mod.evaluate_batch(th, t, x)
    codes = _compare(mod, batch, t, x, th)
    seen = set(codes.tolist())
    # the sample reaches the law and every input check (a test that can fail: a sample of only
    # one code would compare nothing of interest)
    assert {mod.OK, mod.ERR_INPUT, mod.ERR_STATE, mod.ERR_CONSTRAINT} <= seen, seen
    assert (codes == mod.OK).sum() > 300


def test_nonfinite_result_code(tmp_path):
    """theta = 1e300 overflows Psi^4 in (40): the scalar call and the batch both say ERR_NONFINITE."""
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    t = np.array([0.3, 0.3, 1.0])
    x = np.array([[0.1, -0.1], [0.1, -0.1], [0.4, 0.2]])
    th = np.array([[1e300, 4.0], [3.0, 4.0], [3.0, 1e300]])
    batch = mod.evaluate_batch(th, t, x)
    codes = _compare(mod, batch, t, x, th)
    assert codes.tolist() == [mod.ERR_NONFINITE, mod.OK, mod.ERR_NONFINITE]
    assert batch.u[0] == mod.SAFE_U and not batch.theta_dot[0].any()


def test_batch_codes_are_the_c_codes(tmp_path):
    spec, c, mod = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    t, x, th = _points(spec, 800, seed=7)
    batch = mod.evaluate_batch(th, t, x)
    for k in range(len(t)):
        rc, sig = c.evaluate(c.state(list(th[k])), float(t[k]), list(x[k]))
        assert rc == batch.code[k], (k, t[k], x[k], th[k])
        if rc == 0:
            assert math.isclose(batch.u[k], sig.u, rel_tol=1e-9, abs_tol=1e-300)


def test_runtime_params_and_saturation(tmp_path):
    src = write_variant(EXAMPLES / "deploy" / "example1.yaml", tmp_path / "rt.yaml", runtime=True, u_max=40.0)
    spec = load_spec(src)
    mod = _module(spec, tmp_path / "gen")
    t, x, th = _points(spec, 600, seed=3)
    batch = mod.evaluate_batch(th, t, x)
    codes = _compare(mod, batch, t, x, th)
    assert (batch.saturated == 1).any() and (batch.saturated[codes == mod.OK] == 0).any()
    other = mod.Params(**{f: (tuple(2 * v for v in getattr(mod.DEFAULT_PARAMS, f))
                              if isinstance(getattr(mod.DEFAULT_PARAMS, f), tuple) else getattr(mod.DEFAULT_PARAMS, f))
                          for f in mod.Params.__dataclass_fields__})
    _compare(mod, mod.evaluate_batch(th, t, x, other), t, x, th, params=other)
    bad = mod.Params(**{**vars(mod.DEFAULT_PARAMS), "r2": -1.0})
    out = mod.evaluate_batch(th, t, x, bad)
    assert (out.code == mod.ERR_PARAMS).all() and (out.u == mod.SAFE_U).all()
    assert mod.evaluate(list(th[0]), float(t[0]), list(x[0]), bad).code == mod.ERR_PARAMS


def test_caller_signals(tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path, Options(caller_signals=parse_caller_signals("reference,x1,x2", spec)))
    t, x, th = _points(spec, 500, seed=11)
    rows = [expression_inputs(spec, float(v) if 0.0 <= v <= float(spec.horizon) else 0.0) for v in t]
    yd, lo, hi = (np.array([r[f] for r in rows]) for f in ("yd", "lower", "upper"))
    lo[::37, 0] = math.nan  # a caller signal that is not finite: ERR_SIGNALS
    hi[5::41, 1] = lo[5::41, 1] - 0.1  # L >= H: ERR_SIGNALS
    scalar_inputs = [mod.Inputs(list(yd[k]), list(lo[k]), list(hi[k])) for k in range(len(t))]
    batch = mod.evaluate_batch(th, t, x, mod.Inputs(yd, lo, hi))
    codes = _compare(mod, batch, t, x, th, inputs=scalar_inputs)
    assert mod.ERR_SIGNALS in set(codes.tolist()) and mod.OK in set(codes.tolist())
    none = mod.evaluate_batch(th, t, x, object())  # no signals at all
    assert set(none.code.tolist()) <= {mod.ERR_SIGNALS, mod.ERR_INPUT, mod.ERR_STATE}


def test_shapes_and_refusals(tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    x = np.array([[0.1, -0.1], [0.2, 0.0], [0.0, 0.1]])
    one = mod.evaluate_batch([3.0, 4.0], 0.3, x)  # theta (N,) and t a number: the same at every point
    for k in range(3):
        sig = mod.evaluate([3.0, 4.0], 0.3, list(x[k]))
        assert sig.code == one.code[k] and math.isclose(sig.u, one.u[k], rel_tol=1e-12)
    assert one.theta_dot.shape == (3, 2) and one.u.shape == (3,) and one.lower.shape == (3, 2)
    assert mod.evaluate_batch([3.0, 4.0], np.zeros(0), np.zeros((0, 2))).u.shape == (0,)
    with pytest.raises(ValueError, match=r"x: expected shape \(K, 2\)"):
        mod.evaluate_batch([3.0, 4.0], 0.3, [0.1, -0.1])
    with pytest.raises(ValueError, match="t: expected shape"):
        mod.evaluate_batch([3.0, 4.0], [0.1, 0.2], x)
    with pytest.raises(ValueError, match="theta: expected shape"):
        mod.evaluate_batch([3.0, 4.0, 1.0], 0.3, x)
    for bad in (np.array([["0.1", "0.2"]] * 3), np.ones((3, 2), dtype=bool), np.array([[None, 1.0]] * 3)):
        with pytest.raises(TypeError, match="x: expected an array of real numbers"):
            mod.evaluate_batch([3.0, 4.0], 0.3, bad)


def test_scalar_fast_path_keeps_the_contract(tmp_path):
    """The fast path takes plain floats, ints and numpy floats; everything else still gets the
    checks of the C: text and bool refused, an int beyond double range read as inf."""
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    ref = mod.evaluate([3.0, 4.0], 0.3, [0.1, -0.1])
    for theta, t, x in (((3, 4), 0.3, (0.1, -0.1)), (np.array([3.0, 4.0]), np.float64(0.3), np.array([0.1, -0.1])),
                        ([np.float32(3.0), 4.0], 0.3, [0.1, -0.1])):
        sig = mod.evaluate(theta, t, x)
        assert sig.code == mod.OK and math.isclose(sig.u, ref.u, rel_tol=1e-7)
        assert type(sig.u) is float
    with pytest.raises(TypeError):
        mod.evaluate([3.0, 4.0], True, [0.1, -0.1])
    with pytest.raises(TypeError):
        mod.evaluate([3.0, 4.0], 0.3, [0.1, "0.1"])
    with pytest.raises(ValueError):
        mod.evaluate([3.0, 4.0], 0.3, [0.1, -0.1, 0.0])
    assert mod.evaluate([3.0, 4.0], 10**400, [0.1, -0.1]).code == mod.ERR_INPUT
    assert mod.evaluate([3.0, 4.0], 0.3, [1e308, 1e308]).code == mod.ERR_CONSTRAINT  # finite, sum is not
    assert mod.evaluate([3.0, -4.0], 0.3, [0.1, -0.1]).code == mod.ERR_STATE
    assert mod.evaluate([3.0, 4.0], 0.3, [math.nan, -0.1]).code == mod.ERR_INPUT

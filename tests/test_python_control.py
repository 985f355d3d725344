"""control(theta, t, x) of the generated Python is evaluate(...).u without the Signals record: the
same u (and, through Controller.control, the same dθ̂/dt) wherever evaluate's code is OK, and
ControllerError with evaluate's code and fault state everywhere else, on random points inside and
outside the bounds with non-finite and hostile values, over each kind of program (recurrence and
table fuzzy layouts, a piecewise-in-time mapping, runtime parameters with saturation, caller-supplied
signals); u also against the compiled C. The fast path builds no record at all."""

from __future__ import annotations

import math

import pytest

from hons_codegen.codegen.options import Options, parse_caller_signals
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.inputs import expression_inputs
from tests.ctools import EXAMPLES, ROOT, build_controller
from tests.test_deploy_codegen import write_variant
from tests.test_python_batch import _module, _points


def _same(mod, sig, call) -> None:
    """``call()`` (control) against evaluate's ``sig``: u exactly (the same statements on the same
    floats), or the error with evaluate's code and state."""
    if sig.code == mod.OK:
        u = call()
        assert type(u) is float and (u == sig.u or (math.isnan(u) and math.isnan(sig.u))), (u, sig)
        return
    with pytest.raises(mod.ControllerError) as err:
        call()
    assert (err.value.code, err.value.state, err.value.safe_u) == (sig.code, sig.fault_state, mod.SAFE_U)


@pytest.mark.parametrize("spec_path", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml",
                                       EXAMPLES / "fig7d_switching.yaml", EXAMPLES / "fig5_nmf31.yaml"],
                         ids=lambda p: p.stem)
def test_control_is_evaluate_u_at_every_point(spec_path, tmp_path):
    spec = load_spec(spec_path)
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 1200, seed=20261218)
    codes = []
    for k in range(len(t)):
        a, b, c = list(map(float, th[k])), float(t[k]), list(map(float, x[k]))
        sig = mod.evaluate(a, b, c)
        codes.append(sig.code)
        _same(mod, sig, lambda a=a, b=b, c=c: mod.control(a, b, c))
        _same(mod, sig, lambda a=a, b=b, c=c: mod.control(tuple(a), b, tuple(c)))  # tuples: the fast path too
        if k % 5 == 0:  # numpy arrays and scalars take _plain's path
            _same(mod, sig, lambda k=k: mod.control(th[k], t[k], x[k]))
    seen = set(codes)
    assert {mod.OK, mod.ERR_INPUT, mod.ERR_STATE, mod.ERR_CONSTRAINT} <= seen, seen
    assert codes.count(mod.OK) > 250


def test_n20_the_wrapped_fast_test(tmp_path):
    """n = 20 (the fast test spans lines): near the reference, where the 20-step cascade is finite
    (bench_speed's points), and with one hostile value at a time in each position."""
    spec = load_spec(ROOT / "benchmarks" / "synthetic_n20.yaml")
    mod = _module(spec, tmp_path)
    codes = []
    for k in range(300):
        t = 10.0 * (k * 487 % 4096) / 4096
        x = [0.05 * math.sin(0.37 * k + i) for i in range(20)]
        x[0] = 0.5 * math.sin(t) + 0.02 * math.sin(0.013 * k)
        th = [1.0 + 0.5 * math.sin(0.11 * k + 2 * i) for i in range(20)]
        if k % 3 == 1:
            (x if k % 2 else th)[k % 20] = [math.nan, math.inf, -1.0, 0.0, 1e300][k % 5]
        sig = mod.evaluate(th, t, x)
        codes.append(sig.code)
        _same(mod, sig, lambda th=th, t=t, x=x: mod.control(th, t, x))
    assert codes.count(mod.OK) > 150 and len(set(codes)) >= 3, set(codes)


def test_controller_control_is_evaluate(tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    t, x, th = _points(spec, 400, seed=5)
    ctl = mod.Controller()
    for k in range(len(t)):
        ctl.theta = th[k]
        sig = mod.evaluate(list(th[k]), float(t[k]), list(x[k]))
        if sig.code != mod.OK:
            with pytest.raises(mod.ControllerError) as err:
                ctl.control(float(t[k]), list(x[k]))
            assert err.value.code == sig.code
            continue
        u, td = ctl.control(float(t[k]), list(x[k]))
        assert u == sig.u and td.tolist() == sig.theta_dot


def test_fast_path_builds_no_record_and_hostile_values_still_get_the_checks(tmp_path, monkeypatch):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path)
    ref = mod.evaluate([3.0, 4.0], 0.3, [0.1, -0.1])
    assert ref.code == mod.OK
    with monkeypatch.context() as m:
        m.setattr(mod, "Signals", None)  # any record built on the fast path would fail here
        m.setattr(mod, "evaluate", None)
        assert mod.control([3.0, 4.0], 0.3, [0.1, -0.1]) == ref.u
    # what the fast test does not accept is evaluate's, with its messages and codes
    assert mod.control((3, 4), 0.3, (0.1, -0.1)) == ref.u  # ints: as floats
    with pytest.raises(TypeError):
        mod.control([3.0, 4.0], True, [0.1, -0.1])
    with pytest.raises(TypeError):
        mod.control([3.0, 4.0], 0.3, [0.1, "0.1"])
    with pytest.raises(ValueError):
        mod.control([3.0, 4.0], 0.3, [0.1, -0.1, 0.0])
    with pytest.raises(TypeError):
        mod.control([3.0, 4.0], 0.3, (v for v in (0.1, -0.1)))  # no length: refused, as evaluate does
    for args, code in ((([3.0, 4.0], 10**400, [0.1, -0.1]), mod.ERR_INPUT),
                       (([3.0, 4.0], 0.3, [1e308, 1e308]), mod.ERR_CONSTRAINT),  # finite, the sum is not
                       (([3.0, -4.0], 0.3, [0.1, -0.1]), mod.ERR_STATE),
                       (([3.0, 4.0], 0.3, [math.nan, -0.1]), mod.ERR_INPUT),
                       (([1e300, 4.0], 0.3, [0.1, -0.1]), mod.ERR_NONFINITE)):  # overflow in (40)
        with pytest.raises(mod.ControllerError) as err:
            mod.control(*args)
        assert err.value.code == code == mod.evaluate(*args).code, args


def test_control_u_is_the_c_u(tmp_path):
    spec, c, mod = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    t, x, th = _points(spec, 600, seed=9)
    ok = 0
    for k in range(len(t)):
        rc, sig = c.evaluate(c.state(list(th[k])), float(t[k]), list(x[k]))
        try:
            u = mod.control(list(map(float, th[k])), float(t[k]), list(map(float, x[k])))
        except mod.ControllerError as err:
            assert err.code == rc, (k, rc, err.code)
            continue
        assert rc == 0
        assert math.isclose(u, sig.u, rel_tol=1e-9, abs_tol=1e-300), (k, u, sig.u)
        ok += 1
    assert ok > 200


def test_runtime_params_and_saturation(tmp_path):
    src = write_variant(EXAMPLES / "deploy" / "example1.yaml", tmp_path / "rt.yaml", runtime=True, u_max=40.0)
    spec = load_spec(src)
    mod = _module(spec, tmp_path / "gen")
    t, x, th = _points(spec, 500, seed=3)
    other = mod.Params(**{f: (tuple(2 * v for v in getattr(mod.DEFAULT_PARAMS, f))
                              if isinstance(getattr(mod.DEFAULT_PARAMS, f), tuple) else getattr(mod.DEFAULT_PARAMS, f))
                          for f in mod.Params.__dataclass_fields__})
    bad = mod.Params(**{**vars(mod.DEFAULT_PARAMS), "r2": -1.0})
    saturated = 0
    for k in range(len(t)):
        a, b, c = list(map(float, th[k])), float(t[k]), list(map(float, x[k]))
        for prm in (mod.DEFAULT_PARAMS, other, bad):
            sig = mod.evaluate(a, b, c, prm)
            saturated += getattr(sig, "saturated", 0)
            _same(mod, sig, lambda a=a, b=b, c=c, prm=prm: mod.control(a, b, c, prm))
    assert saturated > 0


def test_caller_signals(tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    mod = _module(spec, tmp_path, Options(caller_signals=parse_caller_signals("reference,x1,x2", spec)))
    t, x, th = _points(spec, 400, seed=11)
    seen = set()
    for k in range(len(t)):
        r = expression_inputs(spec, float(t[k]) if 0.0 <= t[k] <= float(spec.horizon) else 0.0)
        lo = list(r["lower"])
        if k % 37 == 0:
            lo[0] = math.nan  # a caller signal that is not finite: ERR_SIGNALS
        inp = mod.Inputs(list(r["yd"]), lo, list(r["upper"]))
        a, b, c = list(map(float, th[k])), float(t[k]), list(map(float, x[k]))
        sig = mod.evaluate(a, b, c, inp)
        seen.add(sig.code)
        _same(mod, sig, lambda a=a, b=b, c=c, inp=inp: mod.control(a, b, c, inp))
    assert {mod.OK, mod.ERR_SIGNALS} <= seen

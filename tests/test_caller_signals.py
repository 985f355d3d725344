"""Caller-supplied signals (generate --caller-signals): y_d, its derivatives and bounds L_i, H_i as
inputs (NAME_inputs / Inputs) instead of expressions of t.

fed with the spec's own expression values, the caller form equals the expression form, point by
point and along a sampled-data trajectory; bad inputs (non-finite, L >= H, y_d outside x_1's
bounds, none at all) give NAME_ERR_SIGNALS with the safe outputs, in C and Python alike.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.codegen.options import Options, parse_caller_signals
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.inputs import expression_inputs
from tests.ctools import EXAMPLES, ROOT, CController, compile_c, import_module

GENERAL = ROOT / "tests" / "specs" / "general.yaml"


def _build(spec, folder, options=None, flags=("-O2",)):
    generate(spec, folder, options)
    cs = options.caller_signals if options else None
    so = compile_c([folder / f"{spec.name}_controller.c"], folder / "lib.so", list(flags), "shared")
    return CController.for_spec(so, spec, caller=cs), import_module(folder / f"{spec.name}_controller.py")


def _inside(spec, rng, t):
    e = expression_inputs(spec, t)
    x = []
    for lo, hi in zip(e["lower"], e["upper"], strict=True):
        lo, hi = (lo if math.isfinite(lo) else -2.0), (hi if math.isfinite(hi) else 2.0)
        x.append(lo + (hi - lo) * float(rng.uniform(0.2, 0.8)))
    return x


def _close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(abs(a), abs(b), 1.0)


@pytest.mark.parametrize("spec_path,which", [(EXAMPLES / "example1.yaml", "reference,x1,x2"),
                                             (EXAMPLES / "example1.yaml", "reference"),
                                             (EXAMPLES / "example1.yaml", "x2"),
                                             (GENERAL, "reference,x1,x2,x3")],
                         ids=["ex1-all", "ex1-reference", "ex1-x2", "general-all"])
def test_caller_form_equals_expression_form(spec_path, which, tmp_path):
    spec = load_spec(spec_path)
    opts = Options(caller_signals=parse_caller_signals(which, spec))
    c_expr, py_expr = _build(spec, tmp_path / "expr")
    c_in, py_in = _build(spec, tmp_path / "caller", opts)
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(400):
        t = float(rng.uniform(0, float(spec.horizon)))
        x = _inside(spec, rng, t)
        theta = [float(v) for v in rng.uniform(0.5, 5, spec.n)]
        e = expression_inputs(spec, t)
        rc0, sig0 = c_expr.evaluate(c_expr.state(theta), t, x)
        rc1, sig1 = c_in.evaluate(c_in.state(theta), t, x, e)
        p0 = py_expr.evaluate(theta, t, x)
        p1 = py_in.evaluate(theta, t, x, py_in.Inputs(*[e[f] for f in ("yd", "lower", "upper")
                                                          if f in {n for n, _ in c_in.Inputs._fields_}]))
        assert rc0 == rc1 == p0.code == p1.code
        if rc0 != 0:
            continue
        compared += 1
        for a, b in [(sig0.u, sig1.u), (sig0.u, p1.u), *zip(sig0.theta_dot, sig1.theta_dot, strict=True),
                     *zip(p0.theta_dot, p1.theta_dot, strict=True), *zip(sig0.xi, sig1.xi, strict=True)]:
            assert _close(a, b), (t, x, theta, a, b)
        for a, b in [*zip(sig0.lower, sig1.lower, strict=True), *zip(sig0.upper, sig1.upper, strict=True)]:
            assert a == b or _close(a, b), (t, a, b)  # the bounds the law used (inf where a side is open)
    assert compared > 300


def test_caller_form_follows_the_same_sampled_trajectory(tmp_path):
    """1 kHz loop of Example 1 from rest: the caller form, fed the expression values at each sample,
    gives the same u and theta as the expression form at every one of 5000 samples."""
    spec = load_spec(EXAMPLES / "example1_sampled.yaml")
    c_expr, _ = _build(spec, tmp_path / "expr")
    c_in, _ = _build(spec, tmp_path / "caller", Options(caller_signals=parse_caller_signals("reference,x1,x2", spec)))
    s0, s1 = c_expr.state(), c_in.state()
    x = np.zeros(2)
    dt = 1e-3
    for k in range(5000):
        t = k * dt
        rc0, u0 = c_expr.step(s0, t, list(x), dt)
        rc1, u1 = c_in.step(s1, t, list(x), dt, expression_inputs(spec, t))
        assert rc0 == rc1 == 0 and _close(u0, u1, 1e-11), (k, u0, u1)
        assert all(_close(a, b, 1e-11) for a, b in zip(s0.theta, s1.theta, strict=True))
        for _ in range(4):  # the paper's plant (79), explicit Euler substeps: a stand-in for the hardware
            dx = [math.sin(x[0]) * math.exp(-0.5 * x[1]) + (1 + x[0] ** 2) * x[1] ** 3,
                  x[0] * x[1] ** 2 + (3 - math.cos(x[0]) * math.cos(x[1])) * u0 ** 3]
            x = x + dt / 4 * np.array(dx)
    assert abs(x[0] - 0.5 * math.sin(5.0)) < 0.06


@pytest.mark.parametrize("real", ["double", "float"])
def test_bad_inputs_fault_with_err_signals(real, tmp_path):
    spec = load_spec(EXAMPLES / "example1.yaml")
    opts = Options(real=real, caller_signals=parse_caller_signals("reference,x1,x2", spec))
    c, py = _build(opts.apply(spec), tmp_path / real, opts)
    assert py.ERR_SIGNALS == 6
    t, theta = 1.0, [3.0, 4.0]
    good = expression_inputs(spec, t)
    x = [good["yd"][0] + 0.01, 0.0]

    def with_(**kw):
        e = {k: list(v) for k, v in good.items()}
        for key, (i, v) in kw.items():
            e[key][i] = v
        return e

    assert c.evaluate(c.state(theta), t, x, good)[0] == 0
    cases = {"yd nan": (with_(yd=(0, math.nan)), 0), "yd' inf": (with_(yd=(1, math.inf)), 0),
             "L_1 nan": (with_(lower=(0, math.nan)), 1), "H_2 -inf": (with_(upper=(1, -math.inf)), 2),
             "L_2 >= H_2": (with_(lower=(1, good["upper"][1])), 2),
             "y_d above H_1": (with_(yd=(0, good["upper"][0] + 0.1)), 1),
             "y_d below L_1": (with_(yd=(0, good["lower"][0] - 0.1)), 1), "no inputs": (None, 0)}
    for what, (inp, state) in cases.items():
        s = c.state(theta)
        rc, sig = c.evaluate(s, t, x, inp)
        assert (rc, sig.fault_state, sig.u, list(sig.theta_dot)) == (6, state, 0.0, [0.0, 0.0]), what
        rc, u = c.step(s, t, x, 0.01, inp)
        assert (rc, u, list(s.theta)) == (6, 0.0, theta), what
        pin = None if inp is None else py.Inputs(inp["yd"], inp["lower"], inp["upper"])
        sig = py.evaluate(theta, t, x, pin)
        assert (sig.code, sig.fault_state, sig.u) == (6, state, 0.0), what
        with pytest.raises(py.ControllerError) as exc:
            py.Controller().control(t, x, pin)
        assert exc.value.code == 6
    # x outside the caller's bounds is still the constraint code
    assert c.evaluate(c.state(theta), t, [good["upper"][0] + 0.01, 0.0], good)[0] == 3


def test_caller_form_compiles_strictly_and_sim_agrees(tmp_path):
    """The caller form under the strict flags (double and float), and its emitted simulation, which
    passes the spec's expressions as the inputs, reproduces the expression form's CSV."""
    import subprocess

    spec = load_spec(EXAMPLES / "example1.yaml")
    cs = parse_caller_signals("reference,x1", spec)
    for real in ("double", "float"):
        opts = Options(real=real, caller_signals=cs)
        generate(spec, tmp_path / real, opts)
        compile_c([tmp_path / real / "example1_controller.c"], tmp_path / real / "c.o", ["-O2"], "object")
    rows = {}
    for tag, opts in (("caller", Options(caller_signals=cs)), ("expr", None)):
        d = tmp_path / f"sim_{tag}"
        generate(spec, d, opts)
        exe = compile_c([d / "example1_sim.c", d / "example1_controller.c"], d / "sim", ["-O2", "-Wno-conversion"])
        out = subprocess.run([str(exe), "--horizon", "5"], capture_output=True, text=True, check=True).stdout
        rows[tag] = [[float(v) for v in ln.split(",")] for ln in out.splitlines()[1:]]
    assert len(rows["caller"]) == len(rows["expr"]) > 100
    worst = max(abs(a - b) / max(1.0, abs(b)) for ra, rb in zip(rows["caller"], rows["expr"], strict=True)
                for a, b in zip(ra, rb, strict=True))
    assert worst < 1e-7, worst


def test_verify_says_what_the_caller_must_guarantee():
    """verify --caller-signals: caller.signals holds only on the set where the caller's signals equal
    the spec's, with what the controller checks and what the caller must guarantee; the generated C
    and Python, fed the spec's values, still equal the law; without the option it is a vacuous pass."""
    from hons_codegen.verify.registry import HOLDS_ON, PASS, run_all
    from hons_codegen.verify.runner import _subject

    spec = load_spec(EXAMPLES / "example1.yaml")
    rs = run_all(_subject(spec, "reference,x2"), only=["caller.signals", "impl.c-law", "impl.python-law"])
    by = {r.name: r for r in rs}
    ref, x2 = by["caller.signals[reference]"], by["caller.signals[x2]"]
    assert ref.status == HOLDS_ON and "derivative" in ref.detail and "Assumption 2" in ref.detail
    assert x2.status == HOLDS_ON and "(15)" in x2.detail and "L_2 < H_2" in x2.detail and "nu_2 (34)" in x2.detail
    assert by["impl.c-law"].status == PASS and by["impl.python-law"].status == PASS, by
    plain = run_all(_subject(spec, None), only=["caller.signals"])
    assert [r.status for r in plain] == [PASS] and "vacuous" in plain[0].detail

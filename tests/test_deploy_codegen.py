"""Saturation (deployment.u_max) and runtime design parameters (codegen.runtime_params) in the
generated C and Python controllers.

The runtime-parameter form is held against the folded form: with the defaults against the same
spec folded, and with a changed parameter set against a spec whose design section has those
values, written out as YAML and generated folded (an independent path through the loader).
"""

from __future__ import annotations

import ctypes
import dataclasses as dc
import math
import random
from pathlib import Path

import pytest
import sympy as sp
import yaml

from hons_codegen.codegen.backends.c.printer import CPrinter
from hons_codegen.codegen.emit import render
from hons_codegen.codegen.printing import CodegenError
from hons_codegen.derive.derivation import derive
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.params import FIELDS, PER_STEP, r2_min
from hons_codegen.spec.expressions import AbsPow, OddPow
from hons_codegen.verify.checks.common import state_points
from hons_codegen.verify.checks.implementation import _points
from hons_codegen.verify.registry import FAIL, HOLDS_ON, PASS, Subject, run_all
from tests.ctools import EXAMPLES, ROOT, build_controller

EX1 = EXAMPLES / "example1.yaml"
GENERAL = ROOT / "tests" / "specs" / "general.yaml"
FIELDS_COMPARED = ("u", "theta_dot", "xi", "e", "alpha", "omega2", "mu_n")
RTOL = 1e-12


def write_variant(src: Path, out: Path, *, runtime: bool = False, u_max: float | None = None,
                  design: dict | None = None) -> Path:
    """``src`` with codegen.runtime_params, a deployment.u_max and/or changed design values."""
    doc = yaml.safe_load(src.read_text())
    if runtime:
        doc.setdefault("codegen", {})["runtime_params"] = True
    if u_max is not None:
        doc["deployment"] = {"dt": 0.01, "u_max": u_max}
    doc["design"].update(design or {})
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def c_params_type(c):
    """The ctypes NAME_params of a compiled runtime-parameter controller (layout of derive.params)."""
    return type("Params", (ctypes.Structure,),
                {"_fields_": [(f, c.real * c.n if f in PER_STEP else c.real) for f in FIELDS]})


def c_params(c, values: dict):
    struct = c_params_type(c)()
    for f in FIELDS:
        if f in PER_STEP:
            for i, v in enumerate(values[f]):
                getattr(struct, f)[i] = float(v)
        else:
            setattr(struct, f, float(values[f]))
    return struct


def c_state_with(c, struct, theta: list[float] | None = None):
    """NAME_init_params(&s, &struct), then theta if given; the caller keeps ``struct`` alive."""
    f = getattr(c.lib, f"{c.name}_init_params")
    f.argtypes, f.restype = [ctypes.POINTER(c.State), ctypes.c_void_p], None
    s = c.State()
    f(ctypes.byref(s), ctypes.cast(ctypes.pointer(struct), ctypes.c_void_p) if struct is not None else None)
    for i, v in enumerate(theta or ()):
        s.theta[i] = v
    return s


def spec_values(spec) -> dict:
    return {f: getattr(spec, f) for f in FIELDS}


def points(spec, count: int, seed: int) -> list[tuple[float, list[float], list[float]]]:
    """Half near the law's manifold (small e_i, as along a run), half uniform in the constraint set."""
    near = _points(Subject.of(spec, seed=seed), count // 2, 1)
    rng = random.Random(seed)
    far = [(t, x, [0.05 + 10 * rng.random() ** 2 for _ in range(spec.n)]) for t, x in
           state_points(spec, rng, count - count // 2)]
    return near + far


def close(a: float, b: float, scale: float = 0.0) -> bool:
    return a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= RTOL * max(abs(a), abs(b), scale))


def as_list(v) -> list[float]:
    return [float(a) for a in v] if hasattr(v, "__len__") else [float(v)]


def scales(spec, sig: dict, theta: list[float]) -> dict[str, list[float]]:
    """The size of the terms each signal is computed from, carried through the cascade to first
    order: e_i = xi_i - alpha_(i-1) cancels (|xi| + |alpha|)/|e| times the error of alpha_(i-1),
    alpha_i = -Lambda_i e_i and u inherit that of e_i, and theta_dot_i = drive_i - sigma_i theta_i
    with drive_i ~ |e_i|^(P_i - 1). Rounding error of a different but equivalent expression is
    relative to these, not to the (possibly tiny) value."""
    n = spec.n
    xi, al, e, td = (as_list(sig[f]) for f in ("xi", "alpha", "e", "theta_dot"))
    c_alpha = [1.0] + [0.0] * n
    c_e = []
    for i in range(n):
        c = (abs(xi[i]) + abs(al[i]) * c_alpha[i]) / abs(e[i]) if e[i] else math.inf
        c_e.append(c)
        c_alpha[i + 1] = c + 1.0
    sig_th = [float(spec.sigma[i]) * theta[i] for i in range(n)]
    drive = [td[i] + sig_th[i] for i in range(n)]
    return {"e": [abs(e[i]) * c_e[i] for i in range(n)], "alpha": [abs(al[i]) * c_alpha[i] for i in range(n)],
            "u": [abs(as_list(sig["u"])[0]) * c_alpha[n]],
            "theta_dot": [abs(drive[i]) * (float(spec.P(i) - 1) * c_e[i] + 1.0) + sig_th[i] for i in range(n)]}


def compare_ref(where: str, got: tuple[int, dict], want: tuple[int, dict], spec, theta) -> list[str]:
    """Same code; on success every compared field within RTOL of ``want``, relative to its scales."""
    (rc_a, a), (rc_b, b) = got, want
    if rc_a != rc_b:
        return [f"{where}: code {rc_a} vs {rc_b}"]
    if rc_a != 0:
        return []
    scale, bad = scales(spec, b, theta), []
    for field in FIELDS_COMPARED:
        for i, (x, y) in enumerate(zip(as_list(a[field]), as_list(b[field]), strict=True)):
            sc = scale.get(field, [0.0] * len(as_list(b[field])))[i]
            if not close(x, y, sc):
                bad.append(f"{where}: {field}[{i}] {x!r} vs {y!r} (|diff| {abs(x - y):.3g}, scale {sc:.3g})")
    return bad


def c_eval(c, s, t, x) -> tuple[int, dict]:
    rc, sig = c.evaluate(s, t, x)
    return rc, c.fields(sig)


def py_eval(mod, theta, t, x, params=None) -> tuple[int, dict]:
    sig = mod.evaluate(theta, t, x) if params is None else mod.evaluate(theta, t, x, params)
    return sig.code, {f: getattr(sig, f) for f in FIELDS_COMPARED}


# ------------------------------------------------------------------ fixtures: one build per variant

@pytest.fixture(scope="module", params=[EX1, GENERAL], ids=["example1", "general3"])
def pair(request, tmp_path_factory):
    """(spec, folded C, folded Python, runtime C, runtime Python, workdir) of one spec."""
    work = tmp_path_factory.mktemp(Path(request.param).stem)
    spec, c_f, py_f = build_controller(request.param, work / "folded")
    rt_path = write_variant(request.param, work / "runtime.yaml", runtime=True)
    spec_rt, c_r, py_r = build_controller(rt_path, work / "runtime")
    assert spec_rt.runtime_params and not spec.runtime_params
    return spec, c_f, py_f, c_r, py_r, work


FACTORS = {"lambda1": 1.3, "lambda2": 0.7, "sigma": 1.5, "gamma": 0.9, "a": 1.2, "epsilon": 0.5, "delta": 1.7,
           "g_lower": 0.8}


def changed_design(spec) -> dict:
    """A different, valid parameter set (every field changed), as YAML design values."""
    out = {f: [float(v) * k for v in getattr(spec, f)] if f in PER_STEP else float(getattr(spec, f)) * k
           for f, k in FACTORS.items()}
    return out | {"r2": float(spec.r2) + 0.25, "theta0": [float(v) + 0.5 * (i + 1) for i, v in enumerate(spec.theta0)]}


# ------------------------------------------------------------------ B: runtime design parameters

def test_defaults_are_the_spec_values(pair):
    spec, _, _, c_r, py_r, _ = pair
    default = c_params_type(c_r).in_dll(c_r.lib, f"{spec.name}_params_default")
    for f in FIELDS:
        want = [float(v) for v in getattr(spec, f)] if f in PER_STEP else [float(getattr(spec, f))]
        got = list(getattr(default, f)) if f in PER_STEP else [getattr(default, f)]
        assert got == want, f
        py_got = getattr(py_r.DEFAULT_PARAMS, f)
        assert (list(py_got) if f in PER_STEP else [py_got]) == want, f
    assert py_r.R2_MIN == float(r2_min(spec))
    assert c_r.initial_theta() == [float(v) for v in spec.theta0]
    assert list(py_r.Controller().theta) == [float(v) for v in spec.theta0]


def test_runtime_defaults_agree_with_folded(pair):
    spec, c_f, py_f, c_r, py_r, _ = pair
    bad, ok = [], 0
    for k, (t, x, th) in enumerate(points(spec, 240, 11)):
        where = f"point {k} t={t!r} x={x!r} theta={th!r}"
        ref = c_eval(c_f, c_f.state(th), t, x)
        bad += compare_ref(f"C {where}", c_eval(c_r, c_r.state(th), t, x), ref, spec, th)
        bad += compare_ref(f"Python {where}", py_eval(py_r, th, t, x), py_eval(py_f, th, t, x), spec, th)
        ok += ref[0] == 0
    assert not bad, "\n".join(bad[:10])
    assert ok >= 100, f"only {ok} points where the law is finite"


def test_runtime_changed_parameters_agree_with_folded_spec(pair):
    """NAME_init_params / Controller(params) with new values == a spec written with those values."""
    spec, _, _, c_r, py_r, work = pair
    design = changed_design(spec)
    new_path = write_variant(Path(spec.file), work / "changed.yaml", design=design)
    spec_new, c_n, py_n = build_controller(new_path, work / "changed")
    values = spec_values(spec_new)
    struct = c_params(c_r, values)
    prm = py_r.Params(**{f: (tuple(float(v) for v in values[f]) if f in PER_STEP else float(values[f]))
                         for f in FIELDS})
    assert c_state_with(c_r, struct).theta[:] == c_n.initial_theta()
    assert list(py_r.Controller(prm).theta) == [float(v) for v in spec_new.theta0]
    bad, ok = [], 0
    for k, (t, x, th) in enumerate(points(spec_new, 240, 12)):
        where = f"point {k} t={t!r} x={x!r} theta={th!r}"
        ref = c_eval(c_n, c_n.state(th), t, x)
        bad += compare_ref(f"C {where}", c_eval(c_r, c_state_with(c_r, struct, th), t, x), ref, spec_new, th)
        bad += compare_ref(f"Python {where}", py_eval(py_r, th, t, x, prm), py_eval(py_n, th, t, x), spec_new, th)
        ok += ref[0] == 0
    assert not bad, "\n".join(bad[:10])
    assert ok >= 100
    # NAME_step / Controller.step advance theta with the new sigma, as the folded controller does
    t, x, th = points(spec_new, 2, 13)[0]
    s_r, s_n = c_state_with(c_r, struct, th), c_n.state(th)
    ctl_r, ctl_n = py_r.Controller(prm), py_n.Controller()
    ctl_r.theta[:], ctl_n.theta[:] = th, th
    for dt in (1e-3, 0.05, 0.4):
        (rc_r, u_r), (rc_n, u_n) = c_r.step(s_r, t, x, dt), c_n.step(s_n, t, x, dt)
        assert rc_r == rc_n == 0 and close(u_r, u_n)
        assert all(close(a, b) for a, b in zip(s_r.theta, s_n.theta, strict=True))
        assert close(ctl_r.step(t, x, dt), ctl_n.step(t, x, dt))
        assert all(close(a, b) for a, b in zip(ctl_r.theta, ctl_n.theta, strict=True))
    assert all(close(a, b) for a, b in zip(ctl_r.theta, s_r.theta, strict=True))


def invalid_sets(spec) -> list[tuple[str, dict]]:
    base = {f: (list(map(float, v)) if f in PER_STEP else float(v)) for f, v in spec_values(spec).items()}
    out = []
    for f in FIELDS:
        for bad in (0.0, -1.0, math.nan, math.inf):
            vals = {k: (list(v) if isinstance(v, list) else v) for k, v in base.items()}
            if f in PER_STEP:
                vals[f][spec.n - 1] = bad
            else:
                vals[f] = bad
            out.append((f"{f}={bad}", vals))
    for r2 in (float(r2_min(spec)), float(r2_min(spec)) - 0.1, 1.0):
        out.append((f"r2={r2}", {**base, "r2": r2}))
    return out


def test_invalid_parameters_return_err_params(pair):
    spec, _, _, c_r, py_r, _ = pair
    t, x, th = points(spec, 2, 14)[0]
    err = py_r.ERR_PARAMS
    header = render(dc.replace(spec, runtime_params=True)).files[f"{spec.name}_controller.h"]
    assert err == 5 and f"#define {spec.name.upper()}_ERR_PARAMS 5" in header
    check = getattr(c_r.lib, f"{spec.name}_check_params")
    check.argtypes, check.restype = [ctypes.c_void_p], ctypes.c_int
    ok_struct = c_params(c_r, spec_values(spec))
    assert check(ctypes.cast(ctypes.pointer(ok_struct), ctypes.c_void_p)) == 0
    for label, vals in invalid_sets(spec):
        struct = c_params(c_r, vals)
        assert check(ctypes.cast(ctypes.pointer(struct), ctypes.c_void_p)) == err, label
        s = c_state_with(c_r, struct, th)
        rc, sig = c_r.evaluate(s, t, x)
        assert rc == err and sig.u == py_r.SAFE_U and list(sig.theta_dot) == [0.0] * spec.n, label
        rc, u, td = c_r.control(s, t, x)
        assert (rc, u, td) == (err, py_r.SAFE_U, [0.0] * spec.n), label
        before = list(s.theta)
        assert c_r.step(s, t, x, 0.01) == (err, py_r.SAFE_U) and list(s.theta) == before, label
        prm = py_r.Params(**{f: (tuple(v) if f in PER_STEP else v) for f, v in vals.items()})
        sig = py_r.evaluate(th, t, x, prm)
        assert sig.code == err and sig.u == py_r.SAFE_U and sig.theta_dot == [0.0] * spec.n, label
        ctl = py_r.Controller(prm)
        ctl.theta[:] = th
        with pytest.raises(py_r.ControllerError) as exc:
            ctl.step(t, x, 0.01)
        assert exc.value.code == err and exc.value.safe_u == py_r.SAFE_U and list(ctl.theta) == th, label
    # no parameter set at all, and a malformed Python one
    s = c_state_with(c_r, None)
    assert c_r.control(s, t, x)[0] == err
    assert py_r.evaluate(th, t, x, None).code == err
    assert py_r.evaluate(th, t, x, dc.replace(py_r.DEFAULT_PARAMS, lambda1=(1.0,) * (spec.n + 1))).code == err


# ------------------------------------------------------------------ the printers' power rules

def test_symbolic_exponents_print_only_with_a_nonnegative_base():
    r = sp.Symbol("r2", positive=True)
    x = sp.Symbol("x", real=True)
    y = sp.Symbol("y", positive=True)
    pr = CPrinter("t", "double", {r: "prm->r2", x: "x", y: "y"})
    assert pr.expr(AbsPow(x, 4 * r - 8)) == "pow(fabs(x), 4.0*prm->r2 - 8.0)"
    assert pr.expr(y ** (2 * r)) == "pow(y, 2.0*prm->r2)"
    with pytest.raises(CodegenError):
        pr.expr(x**r)  # the base may be negative
    with pytest.raises(CodegenError):
        pr.expr(OddPow(x, r))  # an odd power needs a numeric exponent
    with pytest.raises(CodegenError):
        pr.expr(AbsPow(x, sp.Symbol("z")))  # an exponent that is not provably real


def test_folded_derivation_is_the_default(pair):
    spec = pair[0]
    assert derive(spec).params == ()
    slots = derive(spec, runtime_params=True).params
    assert {(s.field, s.index) for s in slots} == (
        {(f, i) for f in PER_STEP if f != "theta0" for i in range(spec.n)} | {("r2", None), ("g_lower", None)})


# ------------------------------------------------------------------ A: saturation

@pytest.fixture(scope="module", params=[(EX1, False), (GENERAL, True)], ids=["example1", "general3-runtime"])
def saturated(request, tmp_path_factory):
    """(spec, limited C, limited Python, unlimited C, unlimited Python) with u_max at ~ the median |u|."""
    src, runtime = request.param
    work = tmp_path_factory.mktemp("sat")
    spec, c_f, py_f = build_controller(src, work / "free")
    us = sorted(abs(c_f.control(c_f.state(th), t, x)[1]) for t, x, th in points(spec, 40, 21)
                if c_f.control(c_f.state(th), t, x)[0] == 0)
    u_max = float(f"{us[len(us) // 2]:.3g}")
    path = write_variant(src, work / "limited.yaml", runtime=runtime, u_max=u_max)
    spec_l, c_l, py_l = build_controller(path, work / "limited")
    assert spec_l.deployment is not None and spec_l.deployment.u_max == u_max
    return spec_l, c_l, py_l, c_f, py_f


def test_saturation_clamps_and_reports(saturated):
    spec, c_l, py_l, c_f, py_f = saturated
    u_max = spec.deployment.u_max
    assert py_l.U_MAX == u_max
    assert f"#define {spec.name.upper()}_U_MAX ({py_l.U_MAX!r})" in render(spec).files[f"{spec.name}_controller.h"]
    clamped = inside = 0
    for t, x, th in points(spec, 120, 22):
        rc_f, sig_f = c_f.evaluate(c_f.state(th), t, x)
        rc, sig = c_l.evaluate(c_l.state(th), t, x)
        psig = py_l.evaluate(th, t, x)
        assert rc == psig.code == rc_f  # the return code stays what the law gives (OK inside the set)
        if rc != 0:
            assert sig.u == psig.u == py_l.SAFE_U and sig.saturated == psig.saturated == 0
            continue
        free = py_f.evaluate(th, t, x)
        sig_th = [float(spec.sigma[i]) * th[i] for i in range(spec.n)]
        # the unlimited build may be another program (folded against runtime parameters: its powers
        # through other helpers, a few ulp apart), so u is compared at the cascade's scale (scales)
        u_scale = scales(spec, c_f.fields(sig_f), th)["u"][0]
        for u, u_unsat, sat, td, u_free, td_free in (
                (sig.u, sig.u_unsat, sig.saturated, list(sig.theta_dot), sig_f.u, list(sig_f.theta_dot)),
                (psig.u, psig.u_unsat, psig.saturated, psig.theta_dot, free.u, free.theta_dot)):
            assert close(u_unsat, u_free, u_scale)  # the law's value before the clamp
            assert all(close(a, b, sc) for a, b, sc in zip(td, td_free, sig_th, strict=True))  # unchanged
            if abs(u_unsat) > u_max:
                assert u == math.copysign(u_max, u_unsat) and sat == 1
            else:
                assert u == u_unsat and sat == 0
        clamped += sig.saturated
        inside += 1 - sig.saturated
        rc2, u2, td2 = c_l.control(c_l.state(th), t, x)
        assert (rc2, u2, td2) == (0, sig.u, list(sig.theta_dot))
    assert clamped >= 10 and inside >= 10, (clamped, inside)


def test_saturated_step_advances_theta_as_the_law(saturated):
    """theta_dot uses the law's own e_i: NAME_step gives the same theta with and without the limit."""
    spec, c_l, py_l, c_f, py_f = saturated
    for t, x, th in points(spec, 30, 23):
        s_l, s_f = c_l.state(th), c_f.state(th)
        (rc_l, u_l), (rc_f, u_f) = c_l.step(s_l, t, x, 0.02), c_f.step(s_f, t, x, 0.02)
        assert rc_l == rc_f
        if rc_l == 0:
            u_max = spec.deployment.u_max
            assert close(u_l, max(-u_max, min(u_max, u_f)), 1e-9)
            assert all(close(a, b, 1e-9) for a, b in zip(s_l.theta, s_f.theta, strict=True))
            ctl_l, ctl_f = py_l.Controller(), py_f.Controller()
            ctl_l.theta[:], ctl_f.theta[:] = th, th
            ctl_l.step(t, x, 0.02), ctl_f.step(t, x, 0.02)
            assert all(close(a, b, 1e-9) for a, b in zip(ctl_l.theta, ctl_f.theta, strict=True))


def test_default_output_has_neither_feature(tmp_path):
    for spec, present in ((load_spec(EX1), False),
                          (load_spec(write_variant(EX1, tmp_path / "b.yaml", runtime=True, u_max=2.5)), True)):
        files = render(spec).files
        for text in (files[f"{spec.name}_controller.{ext}"] for ext in ("h", "c", "py")):
            assert all((w in text) == present for w in ("U_MAX", "_params", "u_unsat")), spec.file
    assert "#define EXAMPLE1_U_MAX (2.5)" in files["example1_controller.h"]


# ------------------------------------------------------------------ verify

def test_verify_runs_on_a_runtime_params_spec(tmp_path):
    spec = load_spec(write_variant(EX1, tmp_path / "rt.yaml", runtime=True))
    rs = run_all(Subject.of(spec))
    bad = [(r.name, r.status, r.detail[:200]) for r in rs if r.status == FAIL]
    assert not bad, bad
    impl = {r.id: r.status for r in rs if r.id.startswith("impl.")}
    assert impl == {"impl.casadi-law": PASS, "impl.c-law": PASS, "impl.python-law": PASS}, impl


def test_verify_saturation_check(tmp_path):
    spec = load_spec(write_variant(EX1, tmp_path / "sat.yaml", runtime=True, u_max=3.0))
    rs = run_all(Subject.of(spec), only=["deploy.saturation", "impl.c-law", "impl.python-law"])
    by = {r.id: r for r in rs}
    assert by["deploy.saturation"].status == HOLDS_ON and "|u| < 3" in by["deploy.saturation"].detail
    assert by["impl.c-law"].status == PASS and by["impl.python-law"].status == PASS
    plain = run_all(Subject.of(load_spec(EX1)), only=["deploy.saturation"])
    assert [r.status for r in plain] == [PASS] and "vacuous" in plain[0].detail

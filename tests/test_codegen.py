"""The generated C and Python controllers against each other and against an independent
numpy evaluation of the law of docs/mathematics.md §6 (tests/reference_law.py)."""

from __future__ import annotations

import math
import os
import shutil
import subprocess

import numpy as np
import pytest
import sympy as sp

from hons_codegen.codegen.emit import generate
from hons_codegen.spec.expressions import T
from hons_codegen.spec.loader import load_spec
from tests.ctools import EXAMPLES, ROOT, STRICT, build_controller, compile_c
from tests.reference_law import Params, law, law_with_scales

EX1 = EXAMPLES / "example1.yaml"
GENERAL = ROOT / "tests" / "specs" / "general.yaml"
N_POINTS = 1500


def rel_close(a: float, b: float, rtol: float = 1e-12, scale: float = 0.0) -> bool:
    """|a - b| <= rtol * max(|a|, |b|, scale); ``scale`` is the size of terms that cancel in a."""
    return abs(a - b) <= rtol * max(abs(a), abs(b), scale) or a == b


# ------------------------------------------------------------------ Example 1, typed in from the paper

def ex1_params() -> Params:
    c = np.linspace(-2.0, 2.0, 5)
    return Params(p=[3, 3], lambda1=[15, 15], lambda2=[5, 5], sigma=[1, 1], gamma=[10, 30], a=[0.1, 0.1],
                  epsilon=[0.1, 0.1], delta=[1, 1], r2=3, g_lower=2, lbar=[0.1, 0.1], hund=[-0.1, -0.1],
                  centers=[np.outer(c, np.ones(4)), np.outer(c, np.ones(6))],
                  spreads=[np.full(5, 2.0), np.full(5, 2.0)])


def ex1_bounds(t: float) -> list[tuple[float, float]]:
    return [(-0.2 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) - 0.75, 0.3 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) + 0.5),
            (-1 - 0.2 * math.sin(t + 5), 1.5 - 2 ** (-0.3 * t))]


def ex1_yd(t: float) -> list[float]:
    return [0.5 * math.sin(t), 0.5 * math.cos(t)]


# ------------------------------------------------------------------ the general test spec, read from its fields

def general_fns(spec):
    """Bounds and y_d derivatives of tests/specs/general.yaml by lambdify of the spec's expressions."""
    f = lambda e: sp.lambdify(T, e, "math")  # noqa: E731
    yds = [f(sp.diff(spec.reference, T, k)) for k in range(spec.n)]
    pieces = [[(pc.end, f(pc.lower) if pc.lower is not None else None, f(pc.upper) if pc.upper is not None else None)
               for pc in st.pieces] for st in spec.states]

    def bounds(t: float):
        out = []
        for ps in pieces:
            for end, lo, hi in ps:
                if end is None or t <= float(end):
                    out.append((lo(t) if lo else None, hi(t) if hi else None))
                    break
        return out

    return bounds, (lambda t: [g(t) for g in yds])


def spec_params(spec) -> Params:
    fl = lambda seq: [float(v) for v in seq]  # noqa: E731
    return Params(p=[float(s.p) for s in spec.states], lambda1=fl(spec.lambda1), lambda2=fl(spec.lambda2),
                  sigma=fl(spec.sigma), gamma=fl(spec.gamma), a=fl(spec.a), epsilon=fl(spec.epsilon),
                  delta=fl(spec.delta), r2=float(spec.r2), g_lower=float(spec.g_lower),
                  lbar=[float(s.L_bar) for s in spec.states], hund=[float(s.H_under) for s in spec.states],
                  centers=[np.array([[float(c) for c in row] for row in lay.centers]) for lay in spec.fuzzy],
                  spreads=[np.array([float(s) for s in lay.spreads]) for lay in spec.fuzzy])


def sample(rng, count: int, horizon: float, bounds_fn):
    pts = []
    for _ in range(count):
        t = float(rng.uniform(0.0, horizon))
        x = []
        for lo, hi in bounds_fn(t):
            lo_ = lo if lo is not None else (hi - 3.0 if hi is not None else -2.0)
            hi_ = hi if hi is not None else lo_ + 3.0
            x.append(float(lo_ + (hi_ - lo_) * rng.uniform(0.02, 0.98)))
        theta = [float(v) for v in rng.uniform(0.05, 10.0, size=len(x))]
        pts.append((t, x, theta))
    return pts


@pytest.fixture(scope="module")
def ex1(tmp_path_factory):
    return build_controller(EX1, tmp_path_factory.mktemp("ex1"))


@pytest.fixture(scope="module")
def general(tmp_path_factory):
    return build_controller(GENERAL, tmp_path_factory.mktemp("general"))


def _agree(built, prm, bounds_fn, yd_fn, seed: int, horizon: float) -> int:
    spec, c, py = built
    rng = np.random.default_rng(seed)
    checked = 0
    for t, x, theta in sample(rng, N_POINTS, horizon, bounds_fn):
        rc, u_c, td_c = c.control(c.state(theta), t, x)
        sig = py.evaluate(theta, t, x)
        if rc == 4:  # far from y_d the high-gain law overflows double: both must say so
            assert sig.code == 4 and u_c == 0.0
            try:
                u_ref = law(prm, t, x, theta, yd_fn(t), bounds_fn(t))[0]
            except OverflowError:
                u_ref = math.inf
            assert not math.isfinite(u_ref) or abs(u_ref) > 1e300, (t, x, theta, u_ref)
            continue
        assert rc == 0, (t, x, theta, rc)
        assert sig.code == 0
        u_ref, td_ref, scales = law_with_scales(prm, t, x, theta, yd_fn(t), bounds_fn(t))
        assert math.isfinite(u_c)
        assert rel_close(u_c, sig.u), ("C vs Python u", t, x, theta, u_c, sig.u)
        assert rel_close(u_c, u_ref, scale=scales[0]), ("C vs reference u", t, x, theta, u_c, u_ref)
        for a, b, r, sc in zip(td_c, sig.theta_dot, td_ref, scales[1:], strict=True):
            assert rel_close(a, b), ("C vs Python theta_dot", t, x, theta, a, b)
            assert rel_close(a, r, scale=sc), ("C vs reference theta_dot", t, x, theta, a, r)
        checked += 1
    return checked


def test_example1_c_python_reference_agree(ex1):
    assert _agree(ex1, ex1_params(), ex1_bounds, ex1_yd, seed=1, horizon=20.0) >= 1000


def test_general_spec_c_python_reference_agree(general):
    spec = general[0]
    bounds, yd = general_fns(spec)
    assert _agree(general, spec_params(spec), bounds, yd, seed=2, horizon=float(spec.horizon)) >= 1000


def test_general_spec_covers_every_piece_kind(general):
    spec = general[0]
    kinds = {pc.kind for st in spec.states for pc in st.pieces}
    assert kinds == {"none", "two-sided", "lower", "upper"}
    assert any(not s.p.is_Integer for s in spec.states)


def test_example1_init_and_known_point(ex1):
    """theta(0) from the spec; u at the paper's initial condition from the reference evaluation."""
    _, c, py = ex1
    s = c.state()
    assert list(s.theta) == [3.0, 4.0]
    assert list(py.Controller().theta) == [3.0, 4.0]
    rc, u, td = c.control(s, 0.0, [0.1, -0.1])
    u_ref, td_ref = law(ex1_params(), 0.0, [0.1, -0.1], [3.0, 4.0], ex1_yd(0.0), ex1_bounds(0.0))
    assert rc == 0 and rel_close(u, u_ref) and all(rel_close(a, b) for a, b in zip(td, td_ref, strict=True))


def test_errors_give_safe_outputs(ex1):
    _, c, py = ex1
    s = c.state()
    ctl = py.Controller()
    cases = [
        (0.0, [5.0, 0.0], 3),  # x1 above H1
        (0.0, [0.1, -3.0], 3),  # x2 below L2
        (0.0, [float("nan"), 0.0], 1),
        (float("inf"), [0.1, 0.0], 1),
    ]
    for t, x, code in cases:
        rc, u, td = c.control(s, t, x)
        assert rc == code and u == 0.0 and td == [0.0, 0.0]
        with pytest.raises(py.ControllerError) as err:
            ctl.control(t, x)
        assert err.value.code == code and err.value.safe_u == 0.0
    rc, sig = c.evaluate(s, 0.0, [5.0, 0.0])
    assert rc == 3 and sig.fault_state == 1
    bad = c.state([3.0, -1.0])
    assert c.control(bad, 0.0, [0.1, -0.1])[0] == 2
    huge = c.state([1e300, 4.0])  # sqrt(1 + theta^2) overflows: the law is not finite
    rc, u, _ = c.control(huge, 0.0, [0.1, -0.1])
    assert rc == 4 and u == 0.0
    assert py.evaluate([1e300, 4.0], 0.0, [0.1, -0.1]).code == 4


def test_step_matches_exact_adaptive_update(ex1):
    """NAME_step: u as NAME_control, theta advanced by the exact solution with the drive held."""
    _, c, py = ex1
    s = c.state()
    ctl = py.Controller()
    prm = ex1_params()
    rng = np.random.default_rng(3)
    for k in range(60):
        t = 0.05 * k
        lo_hi = ex1_bounds(t)
        x = [lo + (hi - lo) * float(rng.uniform(0.2, 0.8)) for lo, hi in lo_hi]
        dt = [1e-3, 0.05, 10.0][k % 3]
        theta = list(s.theta)
        u_ref, td_ref = law(prm, t, x, theta, ex1_yd(t), lo_hi)
        rc, u = c.step(s, t, x, dt)
        assert rc == 0 and rel_close(u, u_ref)
        u_py = ctl.step(t, x, dt)
        assert rel_close(u, u_py)
        for i in range(2):
            sig = prm.sigma[i]
            drive = td_ref[i] + sig * theta[i]
            expect = theta[i] * math.exp(-sig * dt) + drive / sig * (1 - math.exp(-sig * dt))
            assert rel_close(s.theta[i], expect, 1e-10)
            assert rel_close(s.theta[i], float(ctl.theta[i]), 1e-12)
            assert s.theta[i] > 0
    s_before = list(s.theta)
    assert c.step(s, 0.0, [0.1, -0.1], 0.0)[0] == 1
    assert c.step(s, 0.0, [0.1, -0.1], float("nan"))[0] == 1
    assert c.step(s, 0.0, [9.0, -0.1], 0.01)[0] == 3
    assert list(s.theta) == s_before, "a failed step must not advance theta"


@pytest.mark.parametrize("opt", ["-O0", "-O2", "-O3"])
def test_c_compiles_strictly(ex1, tmp_path, opt):
    spec = ex1[0]
    generate(spec, tmp_path / "src")
    compile_c([tmp_path / "src" / f"{spec.name}_controller.c"], tmp_path / "c.o", [opt, "-c"])


def required_tool(name: str) -> str:
    """The tool's path; in CI (which installs it) its absence fails, elsewhere it skips."""
    path = shutil.which(name)
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must provide {name} (.ci/run installs it)")
        pytest.skip(f"{name} not installed")
    return path


@pytest.mark.parametrize("spec_path", [EX1, GENERAL], ids=["example1", "general"])
def test_clang_compiles_strictly(spec_path, tmp_path):
    clang = required_tool("clang")
    spec = load_spec(spec_path)
    generate(spec, tmp_path / "src")
    cmd = [clang, *STRICT, "-Weverything", "-Wno-declaration-after-statement", "-Wno-padded",
           "-Wno-unsafe-buffer-usage", "-Wno-unknown-warning-option", "-O2", "-c",
           str(tmp_path / "src" / f"{spec.name}_controller.c"), "-o", str(tmp_path / "c.o")]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr


@pytest.mark.parametrize("spec_path", [EX1, GENERAL], ids=["example1", "general"])
def test_cppcheck_finds_nothing(spec_path, tmp_path):
    cppcheck = required_tool("cppcheck")
    spec = load_spec(spec_path)
    generate(spec, tmp_path / "src")
    proc = subprocess.run([cppcheck, "--enable=warning,style,performance,portability", "--std=c99",
                           "--error-exitcode=1", "--quiet", str(tmp_path / "src" / f"{spec.name}_controller.c")],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr

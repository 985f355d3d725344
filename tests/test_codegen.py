"""The generated C and Python controllers against each other and against an independent
numpy evaluation of the law of docs/mathematics.md §6 (tests/reference_law.py)."""

from __future__ import annotations

import ctypes
import dataclasses
import math
import shutil
import subprocess

import numpy as np
import pytest
import sympy as sp

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.cbinding import SIGNALS, CController
from hons_codegen.numeric.cbuild import find_cc
from hons_codegen.spec.expressions import T
from tests.ctools import EXAMPLES, ROOT, build_controller, check_codegen, compile_c, import_module, required_tool
from tests.reference_law import Params, ex1_bounds, ex1_params, ex1_yd, law, reference

EX1 = EXAMPLES / "example1.yaml"
GENERAL = ROOT / "tests" / "specs" / "general.yaml"
SYNTH20 = ROOT / "benchmarks" / "synthetic_n20.yaml"  # its law calls NAME_pow_third and NAME_pow_fifth
N_POINTS = 1500


def rel_close(a: float, b: float, rtol: float = 1e-12, scale: float = 0.0) -> bool:
    """|a - b| <= rtol * max(|a|, |b|, scale); ``scale`` is the size of terms that cancel in a."""
    return abs(a - b) <= rtol * max(abs(a), abs(b), scale) or a == b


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


# the compile-time choices should not change the law: every compiler at hand builds example 1
COMPILERS = [cc for cc in dict.fromkeys((find_cc(), shutil.which("clang"))) if cc]


def test_example1_c_python_reference_agree():
    check_codegen(EX1, sample(np.random.default_rng(1), N_POINTS, 20.0, ex1_bounds),
                  reference(ex1_params(), ex1_bounds, ex1_yd), compilers=COMPILERS, min_compared=1000)


def test_general_spec_c_python_reference_agree():
    spec = load_spec(GENERAL)
    bounds, yd = general_fns(spec)
    check_codegen(spec, sample(np.random.default_rng(2), N_POINTS, float(spec.horizon), bounds),
                  reference(spec_params(spec), bounds, yd), min_compared=1000)


def test_general_spec_covers_every_piece_kind():
    spec = load_spec(GENERAL)
    kinds = {pc.kind for st in spec.states for pc in st.pieces}
    assert kinds == {"none", "two-sided", "lower", "upper"}
    assert any(not s.p.is_Integer for s in spec.states)


def test_example1_init_and_known_point():
    """theta(0) from the spec; u at the paper's initial condition from the reference evaluation."""
    checked = check_codegen(EX1, [(0.0, [0.1, -0.1], [3.0, 4.0])],
                            reference(ex1_params(), ex1_bounds, ex1_yd, scaled=False))
    assert checked.c.initial_theta() == [3.0, 4.0]
    assert list(checked.py.Controller().theta) == [3.0, 4.0]


@pytest.mark.parametrize("theta1", [0.0, -0.0, -1.0, -1e-300, float("nan"), float("inf"), float("-inf")])
def test_estimate_not_positive_and_finite_is_err_state(ex1, theta1):
    """The estimates' entry test (theta_i > 0 and at most the largest double, one comparison pair)
    refuses exactly what "> 0 and isfinite" refused, in NAME_evaluate and NAME_control alike, and the
    Python controller gives the same code; the largest finite double passes the entry test."""
    _, c, py = ex1
    for th in ([theta1, 4.0], [3.0, theta1]):
        assert c.evaluate(c.state(th), 0.0, [0.1, -0.1])[0] == 2
        assert c.control(c.state(th), 0.0, [0.1, -0.1])[0] == 2
        assert py.evaluate(th, 0.0, [0.1, -0.1]).code == 2
    big = [3.0, 1.7976931348623157e308]
    rc = c.evaluate(c.state(big), 0.0, [0.1, -0.1])[0]
    assert rc != 2 and rc == py.evaluate(big, 0.0, [0.1, -0.1]).code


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


OFFSETS = r"""
#include <stddef.h>
#include <stdio.h>
#include "NAME_controller.h"

int main(void)
{
    printf("%lu\n", (unsigned long)sizeof(NAME_state));
    printf("%lu\n", (unsigned long)sizeof(NAME_signals));
FIELDS    return 0;
}
"""


@pytest.mark.parametrize("real", ["double", "float"])
def test_binding_signals_layout_is_the_headers(ex1, tmp_path, real):
    """cbinding's signal fields, the one description of NAME_signals: the C compiler's offsets and
    size of the header's struct (and the size of NAME_state) equal the ctypes structs built from
    them, and the Python Signals has the same fields."""
    spec = dataclasses.replace(ex1[0], real=real)
    generate(spec, tmp_path)
    c = CController.for_spec(compile_c([tmp_path / f"{spec.name}_controller.c"], tmp_path / "lib.so", kind="shared"),
                             spec)
    fields = "".join(f'    printf("%lu\\n", (unsigned long)offsetof(NAME_signals, {f}));\n' for f, _ in c.signal_fields)
    (tmp_path / "offsets.c").write_text(OFFSETS.replace("FIELDS", fields).replace("NAME", spec.name))
    exe = compile_c([tmp_path / "offsets.c"], tmp_path / "offsets", ["-O0", f"-I{tmp_path}"])
    state, size, *offsets = map(int, subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split())
    assert state == ctypes.sizeof(c.State) and size == ctypes.sizeof(c.Signals)
    assert offsets == [getattr(c.Signals, f).offset for f, _ in c.signal_fields]
    assert [f for f, _ in c.signal_fields] == [f for f, _ in SIGNALS]  # example 1 sets no deployment.u_max
    py = import_module(tmp_path / f"{spec.name}_controller.py")
    assert [f for f in vars(py.Signals()) if f != "code"] == [f for f, _ in c.signal_fields]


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
    compile_c([tmp_path / "src" / f"{spec.name}_controller.c"], tmp_path / "c.o", [opt], kind="object")


@pytest.mark.parametrize("spec_path", [EX1, GENERAL, SYNTH20], ids=["example1", "general", "synth20"])
def test_clang_compiles_strictly(spec_path, tmp_path):
    clang = required_tool("clang")
    spec = load_spec(spec_path)
    generate(spec, tmp_path / "src")
    compile_c([tmp_path / "src" / f"{spec.name}_controller.c"], tmp_path / "c.o",
              ["-Weverything", "-Wno-declaration-after-statement", "-Wno-padded", "-Wno-unsafe-buffer-usage",
               "-Wno-unknown-warning-option", "-O2"], kind="object", cc=clang)


@pytest.mark.parametrize("spec_path", [EX1, GENERAL, SYNTH20], ids=["example1", "general", "synth20"])
def test_cppcheck_finds_nothing(spec_path, tmp_path):
    cppcheck = required_tool("cppcheck")
    spec = load_spec(spec_path)
    generate(spec, tmp_path / "src")
    proc = subprocess.run([cppcheck, "--enable=warning,style,performance,portability", "--std=c99",
                           "--error-exitcode=1", "--quiet", str(tmp_path / "src" / f"{spec.name}_controller.c")],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr

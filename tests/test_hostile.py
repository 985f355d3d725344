"""Hostile and careless input: nothing may break the tool or its proofs.

One group per class of problem. Every spec-level case ends in exit 0 or in a located message
(exit 2, ``FILE:LINE: FIELD: message``), never a traceback, a hang or a huge allocation.

1. rigorous intervals      4. atomic writes
2. located messages         5. names and escaped spec text
3. broken or unbounded work 6. reports for CI
and a property test of the spec loader (any text, and mutations of examples/example1.yaml).
"""

from __future__ import annotations

import ast
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import sympy as sp
import yaml
from flint import arb, ctx, fmpq
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hons_codegen.budget import checkpoint
from hons_codegen.cli import main
from hons_codegen.codegen.escape import c_comment, c_identifier, py_docstring, py_identifier, py_string
from hons_codegen.codegen.files import Rendered, write_atomic
from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.errors import SpecErrors
from hons_codegen.spec import intervals as I
from hons_codegen.spec.expressions import AbsPow, ExpressionError, OddPow, T, parse
from hons_codegen.verify.registry import NOT_RUN, CheckDef, Outcome, Subject, run_check

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "example1.yaml"
BASE = EXAMPLE.read_text()


def patched(*pairs: tuple[str, str]) -> str:
    text = BASE
    for old, new in pairs:
        assert old in text, f"patch does not apply: {old!r}"
        text = text.replace(old, new, 1)
    return text


def run_cli(capsys, argv: list[str]) -> tuple[int, str]:
    rc = main(argv)
    err = capsys.readouterr().err
    return rc, err


def assert_located(rc: int, err: str, file: str, field: str | None, fragment: str | None = None) -> None:
    assert rc == 2, err
    assert "Traceback" not in err, err
    assert file in err, err
    if field is not None:
        assert f" {field}:" in err, err
    if fragment is not None:
        assert fragment in err, err


X2_LOWER = 'lower: "-1 - 0.2*sin(t + 5)"'
X2_UPPER = 'upper: "1.5 - 2**(-0.3*t)"'
X2_P = "  - name: x2\n    p: 3"


# ================================================================ 1. rigorous intervals

_FUN1 = ["sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log", "sqrt", "abs"]


def _random_text(rng: random.Random, depth: int) -> str:
    """An expression of the spec grammar in t: + - * / **, the functions, oddpow, constants."""
    if depth <= 0 or rng.random() < 0.25:
        r = rng.random()
        if r < 0.45:
            return "t"
        if r < 0.6:
            return rng.choice(["pi", "E"])
        if r < 0.8:
            return str(rng.randint(0, 9))
        return repr(round(rng.uniform(-3, 3), rng.randint(0, 3)))
    r = rng.random()
    if r < 0.35:
        return f"({_random_text(rng, depth - 1)} {rng.choice('+-*/')} {_random_text(rng, depth - 1)})"
    if r < 0.5:
        ex = rng.choice(["2", "3", "-1", "-2", "(1/3)", "(7/5)", "(1/2)", "0.5", "t", "(2/3)", "5", "(-1/3)"])
        return f"({_random_text(rng, depth - 1)})**{ex}"
    if r < 0.9:
        return f"{rng.choice(_FUN1)}({_random_text(rng, depth - 1)})"
    return f"oddpow({_random_text(rng, depth - 1)}, {rng.choice(['3', '1/3', '5/3', '7/5', '-1/3'])})"


_REF_FUN = {"sin": arb.sin, "cos": arb.cos, "tan": arb.tan, "cot": arb.cot, "asin": arb.asin, "acos": arb.acos,
            "atan": arb.atan, "sinh": arb.sinh, "cosh": arb.cosh, "tanh": arb.tanh, "exp": arb.exp, "log": arb.log,
            "Abs": abs, "sign": arb.sgn}


def reference(e: sp.Expr, t: float) -> arb | None:
    """The value of ``e`` at the exact point t in Arb at the current (200-bit) precision, written
    independently of spec/intervals.py; None where e is undefined (or not decidably defined)."""
    if e == T:
        return arb(t)
    if e.is_Rational:
        return arb(fmpq(int(e.p), int(e.q)))
    if e is sp.pi:
        return arb.pi()
    if e is sp.E:
        return arb.const_e()
    if e.is_Add or e.is_Mul:
        acc = arb(0) if e.is_Add else arb(1)
        for a in e.args:
            v = reference(a, t)
            if v is None:
                return None
            acc = acc + v if e.is_Add else acc * v
        return acc
    if e.is_Pow:
        b, x = e.args
        vb = reference(b, t)
        if vb is None:
            return None
        if x.is_Integer:
            return None if int(x) < 0 and vb.contains(0) else vb ** int(x)
        vx = reference(x, t)
        if vx is None:
            return None
        if vb > 0:
            return vb ** vx
        if vb == 0 and x.is_Rational and x > 0:
            return arb(0)
        return None
    if isinstance(e, (OddPow, AbsPow)):
        vb = reference(e.args[0], t)
        if vb is None:
            return None
        r = arb(fmpq(int(e.args[1].p), int(e.args[1].q)))
        if vb == 0:
            return arb(0) if e.args[1] > 0 else None
        if vb.contains(0):
            return None
        v = abs(vb) ** r
        return v if isinstance(e, AbsPow) or vb > 0 else -v
    v = reference(e.args[0], t)
    return None if v is None else _REF_FUN[e.func.__name__](v)


INTERVAL_STATS: dict[str, int] = {}


@pytest.mark.parametrize("seed", range(6))
def test_random_enclosures_contain_every_true_value(seed):
    """600 random expressions per seed on random intervals: every 200-bit Arb value at the ends and
    at sample points must lie in the enclosure of the whole interval and in that of the point."""
    rng = random.Random(1000 + seed)
    tried = failed = undefined = points = 0
    bad = []
    while tried < 600:
        text = _random_text(rng, rng.randint(1, 5))
        try:
            e = parse(text, {"t": T})
        except ExpressionError:
            continue
        if I.undefined_constant(e) is not None:
            continue
        a = rng.uniform(-10, 10)
        if rng.random() < 0.2:
            a = float(round(a))
        b = a + 10 ** rng.uniform(-8, 1)
        if rng.random() < 0.1:
            a, b = 0.0, b - a
        tried += 1
        try:
            whole = I.enclose(e, a, b)
        except I.Undefined:
            whole, undefined = None, undefined + 1
        for tp in [a, b] + [rng.uniform(a, b) for _ in range(8)]:
            try:
                at = I.enclose(e, tp, tp)
            except I.Undefined:
                at = None
            old = ctx.prec
            ctx.prec = 200
            try:
                v = reference(e, tp)
                if v is None or not v.is_finite():
                    continue
                points += 1
                for enc in (whole, at):
                    if enc is not None and (v.upper() < arb(enc.lo) or v.lower() > arb(enc.hi)):
                        failed += 1
                        bad.append((text, a, b, tp, enc, str(v)))
            finally:
                ctx.prec = old
    INTERVAL_STATS[f"seed {seed}"] = tried
    print(f"intervals seed {seed}: {tried} expressions, {points} points, {undefined} possibly undefined, "
          f"{failed} outside")
    assert not bad, bad[:5]


def test_cos_at_pi_over_2_and_other_former_holes():
    half_pi = arb.pi() / 2
    lo, hi = float(half_pi.lower()), float(half_pi.upper())
    c = I.enclose(sp.cos(T), lo, hi)
    assert c.lo <= 0 <= c.hi  # cos(pi/2) = 0 lies inside (the old sin(x + pi/2) shift lost it)
    v = I.enclose(10**T, 0.0, 1.0)  # a constant base to a variable power: log(10) as a ball
    assert v.lo <= 1 and v.hi >= 10 and v.hi < 10.000001
    r = I.enclose(T ** sp.Rational(7, 5), 2.0, 2.0)  # exact exponents, not 1.4 as a float
    old = ctx.prec
    ctx.prec = 200
    try:
        exact = arb(2) ** (arb(7) / 5)
        assert r.lo <= exact.lower() and exact.upper() <= r.hi
        third = I.enclose(T ** sp.Rational(1, 3), 27.0, 27.0)
        assert third.lo <= 3 <= third.hi
    finally:
        ctx.prec = old


@pytest.mark.parametrize("expr, a, b, reason", [
    (sp.log(T), -0.5, 1.0, "log"), (sp.sqrt(T), -1e-30, 1.0, "fractional power"),
    (sp.acos(T), 0.5, 1.5, "acos"), (1 / T, -1.0, 1.0, "division by zero"), (sp.tan(T), 1.0, 2.0, "tan"),
    (sp.asin(T + 1), -0.1, 0.5, "asin"), (T ** sp.Rational(-1, 3), 0.0, 1.0, "pole"),
])
def test_domain_edges_are_undefined_not_exceptions(expr, a, b, reason):
    with pytest.raises(I.Undefined) as exc:
        I.enclose(expr, a, b)
    assert reason in exc.value.reason
    res = I.prove_positive(expr + 10, a, b)  # reported, never raised
    assert res.status in ("violated", "inconclusive")


def test_first_crossing_is_located_not_a_grid_point():
    f = sp.Rational(1, 10) + sp.sin(3 * T)  # first zero at (pi + asin(0.1))/3 = 1.0805...
    res = I.prove_positive(f, 0.0, 20.0)
    assert res.status == "violated"
    first = (float(sp.pi) + float(sp.asin(sp.Rational(1, 10)))) / 3
    assert abs(res.worst_t - first) < 1e-6


def test_cos_spec_rejected_with_exit_2(tmp_path, capsys):
    """x_1's lower bound cos(t), L_bar 0, horizon just past pi/2: (15) fails at t = pi/2 exactly."""
    text = patched(('lower: "-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75"\n    upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"'
                    "\n    L_bar: 0.1", 'lower: "cos(t)"\n    upper: "4"\n    L_bar: 0'),
                   ("horizon: 20", "horizon: 1.5707963267948968"),
                   ('reference: "0.5*sin(t)"', 'reference: "2 + 0.5*sin(t)"'), ("x0: [0.1, -0.1]", "x0: [2, -0.1]"))
    text = text[: text.index("simulation:")]
    spec = tmp_path / "cos.yaml"
    spec.write_text(text)
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), "states[0].L_bar", "(15)")
    assert not (tmp_path / "out").exists()


# ================================================================ 2. located messages, not tracebacks

LOCATED = [
    ("log-t", [(X2_LOWER, 'lower: "-1 - 0.2*sin(t + 5) + log(t)"')], "states[1].lower", "undefined at t = 0"),
    ("log-minus-1", [(X2_LOWER, 'lower: "-1 + log(-1)"')], "states[1].lower", "not real"),
    ("acos-2", [(X2_LOWER, 'lower: "-1 + acos(2)"')], "states[1].lower", "acos(2) is undefined"),
    ("sqrt-t-30", [(X2_LOWER, 'lower: "-1 + sqrt(t - 30)"')], "states[1].lower", "undefined at t = 0"),
    ("t-to-acos-5", [(X2_LOWER, 'lower: "-1 + t**acos(5)"')], "states[1].lower", "acos(5) is undefined"),
    ("log-of-zero", [(X2_LOWER, 'lower: "-1 + atan(log(t - t))"')], "states[1].lower", "undefined"),
    ("p-1001-999", [(X2_P, "  - name: x2\n    p: '1001/999'")], "states[1].p", "digits"),
    ("int-5000-digits", [(X2_P, "  - name: x2\n    p: " + "7" * 5000)], "states[1].p", "characters"),
    ("float-5000-digits", [("lambda1: 15", "lambda1: 0." + "1" * 5000)], "design.lambda1", "characters"),
    ("deep-flow-list", [("lambda1: 15", "lambda1: " + "[" * 500 + "]" * 500)], None, "nested"),
    ("deep-flow-map", [("lambda1: 15", "lambda1: " + "{a: " * 300 + "1" + "}" * 300)], None, "nested"),
    ("deep-expression", [('reference: "0.5*sin(t)"', 'reference: "' + "(" * 1000 + "t" + ")" * 1000 + '"')],
     "reference", None),
    ("deep-unary", [('reference: "0.5*sin(t)"', 'reference: "' + "-" * 5000 + 't"')], "reference", None),
    ("pole-at-switch", [(f"    {X2_LOWER}\n    {X2_UPPER}",
                         '    bounds:\n      - {until: 5, lower: -inf, upper: "1.5 + 1/(5 - t)"}\n'
                         '      - {lower: -inf, upper: "1.5 + 1/(t - 5)"}')],
     "states[1].bounds[0].upper", "belongs to the next piece"),
    ("pole-inside", [(X2_UPPER, 'upper: "1.5 + 1/(t - 5)**2"')], "states[1].upper",
     "undefined at t = 5 (division by zero"),
    ("first-crossing", [(X2_UPPER, 'upper: "1.5 - 2**(-0.3*t) - 2.8*exp(-10000*(t - 7.31)**2)"')], "states[1]",
     "cross (lower >= upper) at t = 7.305"),
    ("name-with-tab", [("name: example1", 'name: "exam\\tple1"')], "name", "not usable"),
]


@pytest.mark.parametrize("cid, pairs, field, fragment", LOCATED, ids=[c[0] for c in LOCATED])
def test_located_message(tmp_path, capsys, cid, pairs, field, fragment):
    spec = tmp_path / f"{cid}.yaml"
    spec.write_text(patched(*pairs))
    t0 = time.perf_counter()
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), field, fragment)
    assert "value nan" not in err
    assert time.perf_counter() - t0 < 60
    assert not (tmp_path / "out").exists()


def test_large_exact_parts_of_a_moderate_constant_are_fine(tmp_path, capsys):
    """p = 97/89 makes phi_2's constant (259/356)^(356/259) hold a 335-digit integer inside a root;
    the literal the printer emits is 0.447..., so the spec is accepted."""
    spec = tmp_path / "p97.yaml"
    spec.write_text(patched((X2_P, "  - name: x2\n    p: '97/89'")))
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, err
    lines = [ln for ln in (tmp_path / "out" / "example1_controller.c").read_text().splitlines() if " phi_2 = " in ln]
    assert lines and all("inf" not in ln.split("/*")[0] and "nan" not in ln.split("/*")[0] for ln in lines)


def test_oddpow_of_a_negative_constant_generates(tmp_path, capsys):
    """Accepted safely: oddpow(0.05 - sin(1), 7/5) is a real constant (it used to be a traceback)."""
    spec = tmp_path / "oddpow.yaml"
    spec.write_text(patched((X2_LOWER, 'lower: "-1.5 + 0.1*oddpow(0.05 - sin(1), 7/5)"')))
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, err
    code = ("import example1_controller as m; s = m.evaluate([3.0, 4.0], 0.0, [0.1, -0.1]); "
            "print(s.code, repr(s.lower[1]))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path / "out", capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    rc_law, lower = proc.stdout.split()
    assert rc_law == "0" and abs(float(lower) - (-1.5 - 0.1 * 0.7207904064613683)) < 1e-12


def test_alias_bomb_fails_fast(tmp_path, capsys):
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for k in range(1, 10):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    spec = tmp_path / "bomb.yaml"
    spec.write_text(BASE + "\n" + "\n".join(lines) + "\n")
    t0 = time.perf_counter()
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert time.perf_counter() - t0 < 10
    assert_located(rc, err, str(spec), None, "more than 100000 values")


def test_dev_zero_is_refused_without_reading(tmp_path, capsys):
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    t0 = time.perf_counter()
    rc, err = run_cli(capsys, ["generate", "/dev/zero", "-o", str(tmp_path / "out")])
    assert time.perf_counter() - t0 < 10
    assert_located(rc, err, "/dev/zero", None, "a device")


def test_simulate_dt_1e_12_is_refused_before_any_allocation(capsys):
    rc, err = run_cli(capsys, ["simulate", str(EXAMPLE), "--mode", "sampled", "--dt", "1e-12", "--quiet"])
    assert_located(rc, err, str(EXAMPLE), "--dt", "GiB")


def test_horizon_1e6(tmp_path, capsys):
    spec = tmp_path / "long.yaml"
    spec.write_text(patched(("horizon: 20", "horizon: 1000000")))
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), "simulation.output_dt", "samples")
    # without the periodic terms: the proof of the text as written over 10^6 s of sin(t) would exceed the
    # loader's budget (docs/hostile-input.md), and this is about simulate's refusal
    spec.write_text(patched(("horizon: 20", "horizon: 1000000"), ("simulation:\n", "simulation:\n  output_dt: 1\n"),
                            ('reference: "0.5*sin(t)"', 'reference: "0.2"'),
                            ("-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75", "-0.2*2**(-0.3*t) - 0.75"),
                            ("0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5", "0.3*2**(-0.3*t) + 0.5"),
                            ('"-1 - 0.2*sin(t + 5)"', '"-1"')))
    rc, err = run_cli(capsys, ["simulate", str(spec), "--mode", "sampled", "--quiet"])
    assert_located(rc, err, str(spec), "simulation.sampled.dt", "GiB")


# ================================================================ 3. accepted before, broken or unbounded

BROKEN = [
    ("inf-literal", [(X2_UPPER, 'upper: "1.5 + 1e15**64"')], "states[1].upper", "overflows the double type"),
    ("exp-exp-exp-exp", [(X2_UPPER, 'upper: "1.5 + exp(exp(exp(exp(t))))"')], "states[1].upper",
     "magnitude reaches"),
    ("t-plus-2-to-4096", [(X2_UPPER, 'upper: "1.5 + ((t+2)**64)**64"')], "states[1].upper", "combined exponent"),
    ("3-to-16777216", [(X2_UPPER, 'upper: "1.5 + (((3**64)**64)**64)**64"')], "states[1].upper", "digits"),
    ("p-999999-999997", [(X2_P, "  - name: x2\n    p: '999999/999997'")], "states[1].p", "digits"),
    ("poles-of-tan", [(X2_UPPER, 'upper: "1.5 + tan(t)**2"')], "states[1].upper", "could not be proven finite"),
    ("float-theta0-1e-50", [("theta0: [3, 4]", "theta0: [1e-50, 4]"), ("horizon: 20", "horizon: 20\ncodegen: {real: float}")],
     "design.theta0", "smallest normal float"),
    ("float-bound-overflow", [(X2_UPPER, 'upper: "1.5 + 1e10*1e10 + 0*t"'), ("horizon: 20", "horizon: 20\ncodegen: {real: float}")],
     "states[1].upper", "beyond"),
    ("reference-derivative-pole", [('reference: "0.5*sin(t)"', 'reference: "0.1*sqrt(t)"')], "reference",
     "derivative y_d^(1)"),
    ("float-epsilon-squared", [("  epsilon: 0.1", "  epsilon: 1e-30"), ("horizon: 20", "horizon: 20\ncodegen: {real: float}")],
     "design", "in G_1, 1e-60 is below the smallest normal float"),
    ("float-constant-underflow", [(X2_UPPER, 'upper: "1.5 + 1e-300*exp(t)"'),
                                  ("horizon: 20", "horizon: 20\ncodegen: {real: float}")],
     "states[1].upper", "below the smallest normal float"),
    ("huge-spread", [("  theta0: [3, 4]", "  theta0: [3, 4]\n  fuzzy: {rules: 3, center_range: [-1, 1], spread: 1e-200}")],
     "design.fuzzy", "1/spread^2"),
]


@pytest.mark.parametrize("cid, pairs, field, fragment", BROKEN, ids=[c[0] for c in BROKEN])
def test_refused_before_broken_code(tmp_path, capsys, cid, pairs, field, fragment):
    spec = tmp_path / f"{cid}.yaml"
    spec.write_text(patched(*pairs))
    t0 = time.perf_counter()
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), field, fragment)
    assert time.perf_counter() - t0 < 60


def test_the_loader_has_a_time_budget(tmp_path, capsys, monkeypatch):
    """A bound whose proof needs millions of cells ends in 'the time budget ran out', fast, saying
    what was being proven and blaming no field."""
    from hons_codegen.spec import conditions, limits

    monkeypatch.setattr(conditions, "LOAD_BUDGET", 2.0)
    monkeypatch.setattr(limits, "LOAD_BUDGET", 2.0)
    spec = tmp_path / "slow.yaml"
    spec.write_text(patched((X2_UPPER, 'upper: "-0.5 + sin(1000*t)**2*exp(-t/7) + 1e-40*cos(t)"'),
                            (X2_LOWER, 'lower: "-0.5"'), ("x0: [0.1, -0.1]", "x0: [0.1, -0.4999]")))
    t0 = time.perf_counter()
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert time.perf_counter() - t0 < 20
    assert_located(rc, err, str(spec), None, "time budget ran out (2 s")
    assert "states[1]" in err and "no field was found wrong" in err


def _subject():
    from hons_codegen.derive.load import load_spec

    return Subject.of(load_spec(EXAMPLE))


def test_verify_budget_cooperative_check_ends_as_not_run():
    def slow(subj):
        while True:
            checkpoint()
            time.sleep(0.01)
        yield  # pragma: no cover

    cd = CheckDef("test.slow", "-", "a check that never ends", "constraints", slow)
    t0 = time.perf_counter()
    rs = list(run_check(cd, _subject(), budget=0.3))
    assert time.perf_counter() - t0 < 3
    assert [r.status for r in rs] == [NOT_RUN] and rs[0].budget_exceeded
    assert "budget exceeded" in rs[0].detail


def test_verify_budget_uncooperative_check_is_abandoned():
    stop = threading.Event()

    def stuck(subj):
        stop.wait(30)  # never calls checkpoint
        yield Outcome("pass", "late", "-", "-")

    cd = CheckDef("test.stuck", "-", "a check that blocks", "constraints", stuck)
    t0 = time.perf_counter()
    rs = list(run_check(cd, _subject(), budget=0.2))
    stop.set()
    assert time.perf_counter() - t0 < 3
    assert rs[0].status == NOT_RUN and rs[0].budget_exceeded


def test_verify_exit_code_is_1_when_a_check_is_over_budget(monkeypatch, capsys):
    from hons_codegen.verify import registry

    def slow(subj):
        while True:
            checkpoint()
            time.sleep(0.01)
        yield  # pragma: no cover

    monkeypatch.setattr(registry, "all_checks", lambda: [CheckDef("test.slow", "-", "slow", "constraints", slow)])
    rc = main(["verify", str(EXAMPLE), "--budget", "0.2", "--quiet"])
    out = capsys.readouterr().out
    assert rc == 1 and "budget exceeded" in out


@pytest.mark.parametrize("text", ["(3**64)**64", "((t+2)**64)**64", "(1e-300)**64", "((2**60)**60)**60",
                                  "exp(t)**64**64", "(t**64)**(64)"])
def test_exact_arithmetic_is_capped(text):
    t0 = time.perf_counter()
    with pytest.raises(ExpressionError):
        parse(text, {"t": T})
    assert time.perf_counter() - t0 < 2


# ================================================================ 4. atomic writes

_CHILD = textwrap.dedent("""
    import json, sys
    from hons_codegen.codegen.files import Rendered, write_atomic
    write_atomic(Rendered(json.loads(open(sys.argv[1]).read())), sys.argv[2])
""")


def _set(tag: str, size: int) -> dict[str, str]:
    return {f"f{k}.txt": f"{tag} {k}\n" + (tag[0] * size) for k in range(6)}


def _state(out: Path, sets: list[dict[str, str]]) -> str:
    """Which complete set ``out`` holds ('old'/'new'), or a description of the damage."""
    if not out.is_dir():
        return "missing"
    have = {p.name: p.read_text() for p in out.iterdir() if p.name.startswith("f")}
    for name, s in zip(("old", "new"), sets, strict=True):
        if have == s:
            return name
    return f"mixed: {sorted(have)}"


def test_kill_9_during_write_leaves_old_or_new(tmp_path):
    """Real SIGKILLs at random moments of write_atomic (big files, so the kills land inside it)."""
    rng = random.Random(7)
    old, new = _set("old", 3_000_000), _set("new", 3_000_000)
    payload = tmp_path / "new.json"
    payload.write_text(json.dumps(new))
    out = tmp_path / "out"
    write_atomic(Rendered(old), out)
    (out / "keep.me").write_text("user file")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    seen: dict[str, int] = {}
    for _ in range(16):
        write_atomic(Rendered(old), out)  # the next run: also removes what a kill left behind
        assert not list(tmp_path.glob(".out.hons-*")), "stale staging folders were not cleaned"
        proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(payload), str(out)], env=env)
        time.sleep(rng.uniform(0.02, 0.6))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        state = _state(out, [old, new])
        seen[state] = seen.get(state, 0) + 1
        assert state in ("old", "new"), state
        assert (out / "keep.me").read_text() == "user file"
    print(f"atomic writes: 16 kills: {seen}")


def test_kill_9_during_generate_cli(tmp_path):
    """The real command, killed near its end (where it writes), a bounded number of times."""
    spec_a, spec_b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    spec_a.write_text(BASE.replace('description: "Paper Example 1 (79)', 'description: "Variant A (79)'))
    spec_b.write_text(BASE.replace('description: "Paper Example 1 (79)', 'description: "Variant B (79)'))
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "hons_codegen", "generate"]
    ref = tmp_path / "ref"
    rng = random.Random(11)
    for _ in range(3):
        t0 = time.perf_counter()
        subprocess.run(cmd + [str(spec_a), "-o", str(out)], env=env, check=True, capture_output=True)
        duration = time.perf_counter() - t0
        old = {p.name: p.read_text() for p in out.iterdir()}
        subprocess.run(cmd + [str(spec_b), "-o", str(ref)], env=env, check=True, capture_output=True)
        new = {p.name: p.read_text() for p in ref.iterdir()}
        proc = subprocess.Popen(cmd + [str(spec_b), "-o", str(out)], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.6, 1.1) * duration)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        have = {p.name: p.read_text() for p in out.iterdir()}
        assert have in (old, new)


def test_a_folder_named_like_an_output_file_fails_before_anything_is_replaced(tmp_path, capsys):
    out = tmp_path / "out"
    write_atomic(Rendered(_set("old", 10)), out)
    (out / "f3.txt").unlink()
    (out / "f3.txt").mkdir()
    with pytest.raises(OSError, match="is a folder"):
        write_atomic(Rendered(_set("new", 10)), out)
    assert (out / "f0.txt").read_text().startswith("old")
    gen = tmp_path / "gen"
    (gen / "example1_controller.c").mkdir(parents=True)
    rc, err = run_cli(capsys, ["generate", str(EXAMPLE), "-o", str(gen)])
    assert_located(rc, err, str(gen), "-o", "is a folder")
    assert sorted(p.name for p in gen.iterdir()) == ["example1_controller.c"]


@pytest.mark.parametrize("output", ["", "   ", "a\0b"])
def test_empty_or_bad_output_name_is_a_located_error(capsys, output):
    rc, err = run_cli(capsys, ["generate", str(EXAMPLE), "-o", output])
    assert_located(rc, err, str(EXAMPLE), "-o", "output folder")


def test_folders_that_must_not_be_swapped_are_refused(tmp_path, capsys):
    repo = tmp_path / "repo"
    (repo / ".git").mkdir(parents=True)
    for out in ("/", str(repo)):
        rc, err = run_cli(capsys, ["generate", str(EXAMPLE), "-o", out])
        assert_located(rc, err, out, "-o", "give a folder of its own")
    assert sorted(p.name for p in repo.iterdir()) == [".git"]


def test_stale_staging_is_cleaned_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    write_atomic(Rendered(_set("old", 10)), out)
    stale = tmp_path / ".out.hons-stage-crashed"
    stale.mkdir()
    (stale / "f0.txt").write_text("half")
    write_atomic(Rendered(_set("new", 10)), out)
    assert not stale.exists()
    assert _state(out, [_set("old", 10), _set("new", 10)]) == "new"


# ================================================================ 5. names and escaped spec text

NAMES = [
    ("spec-name-newline", [("name: example1", 'name: "example1\\n"')], "name", "not usable"),
    ("state-name-newline", [("  - name: x1", '  - name: "x1\\n"')], "states[0].name", "not a usable state name"),
    ("param-name-newline", [("  f: [", '  params: {"k\\n": 1}\n  f: [')], None, "not a usable parameter name"),
    ("state-L_1", [("  - name: x2", "  - name: L_1")], "states[1].name", "generator uses itself"),
    ("state-e_1", [("  - name: x2", "  - name: e_1")], "states[1].name", "generator uses itself"),
    ("state-xi_1", [("  - name: x2", "  - name: xi_1")], "states[1].name", "generator uses itself"),
    ("state-theta_2", [("  - name: x2", "  - name: theta_2")], "states[1].name", "generator uses itself"),
    ("state-x", [("  - name: x2", "  - name: x")], "states[1].name", "generator uses itself"),
    ("state-u_plant", [("  - name: x2", "  - name: u_plant")], "states[1].name", "generator uses itself"),
    ("param-G_1", [("  f: [", "  params: {G_1: 1}\n  f: [")], "plant.params.G_1", "generator uses itself"),
]


@pytest.mark.parametrize("cid, pairs, field, fragment", NAMES, ids=[c[0] for c in NAMES])
def test_names(tmp_path, capsys, cid, pairs, field, fragment):
    text = patched(*pairs)
    if "name: x2" not in text:  # the renamed state appears in the plant rows too
        new = [p[1] for p in pairs if "- name:" in p[1]][0].split("name: ")[1]
        text = text.replace("x2", new)
    spec = tmp_path / f"{cid}.yaml"
    spec.write_text(text)
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), field, fragment)


_U_AT = ("import example1_controller as m\n"
         "for t, x in ((0.0, [0.1, -0.1]), (1.3, [0.2, 0.3]), (7.7, [-0.4, 0.5])):\n"
         "    s = m.evaluate([3.0, 4.0], t, x)\n"
         "    print(s.code, repr(s.u))\n")


def _u_values(out: Path) -> str:
    proc = subprocess.run([sys.executable, "-c", _U_AT], cwd=out, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


GENERATOR_LIKE = ["pos2", "b1_0", "c1_0", "r_0", "L_1", "H_2", "e_1", "xi_2", "theta_dot_1", "omega2_1", "alpha_0",
                  "mu_2", "yd_0", "G_2", "Lambda_1", "u_plant", "x", "L", "Hdot", "Lbar", "e2k_1", "phi_2"]


@pytest.mark.parametrize("name", GENERATOR_LIKE)
def test_generator_like_state_names_are_refused_or_safe(tmp_path, capsys, name):
    """A state named like a generator temporary is refused with a located message, or accepted and then
    the Python controller computes exactly the u of the same spec with the state named x2."""
    base_out = tmp_path / "base"
    assert main(["generate", str(EXAMPLE), "-o", str(base_out)]) == 0
    spec = tmp_path / "named.yaml"
    spec.write_text(BASE.replace("x2", name))
    out = tmp_path / "out"
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(out)])
    if rc == 2:
        assert_located(rc, err, str(spec), "states[1].name", "generator uses itself")
    else:
        assert rc == 0, err
        assert _u_values(out) == _u_values(base_out)


INJECT = 'description: "*/ int x; /* \\"\\"\\" import os; os.system(1) \\\\ ??/ caf\\u00e9 \\u0007 end\\\\"'


def test_description_cannot_inject_code(tmp_path, capsys):
    text = BASE.replace('description: "Paper Example 1 (79), case (1) constraints, L_1 sign corrected"', INJECT)
    spec = tmp_path / 'we"ird"""name*.yaml'
    spec.write_text(text)
    out = tmp_path / "out"
    rc, err = run_cli(capsys, ["generate", str(spec), "-o", str(out)])
    assert rc == 0, err
    c_src = (out / "example1_controller.c").read_text()
    assert "int x;" not in c_src.replace("* / int x; / *", "")
    head = c_src[: c_src.index("*/")]
    assert all(ord(ch) < 128 for ch in head) and "caf<U+00E9> <U+0007> end\\." in head
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc:
        for f in ("example1_controller.c", "example1_sim.c"):
            proc = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror=comment", "-fsyntax-only",
                                   str(out / f)],
                                  capture_output=True, text=True)
            assert proc.returncode == 0, proc.stderr
    plain = tmp_path / "plain"
    assert main(["generate", str(EXAMPLE), "-o", str(plain)]) == 0
    for f in ("example1_controller.c", "example1_controller.h", "example1_sim.c"):
        strip = [(d / f).read_text().split("*/", 1)[1] for d in (out, plain)]
        assert strip[0] == strip[1], f"{f}: the code after the header comment changed"
    for f in ("example1_controller.py", "example1_sim.py"):
        trees = [ast.parse((d / f).read_text()) for d in (out, plain)]
        doc = ast.get_docstring(trees[0])
        assert doc is not None and "*/ int x; /*" in doc and '"""' in doc
        assert [ast.dump(n) for n in trees[0].body[1:]] == [ast.dump(n) for n in trees[1].body[1:]], \
            f"{f}: the code after the docstring changed"
    proc = subprocess.run([sys.executable, "-c", "import example1_controller as m; m.Controller()"], cwd=out,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    for build in [p for p in out.iterdir() if p.suffix in (".mk", ".cmake", ".txt") or p.name == "Makefile"]:
        for line in build.read_text().splitlines():
            assert "int x" not in line or line.lstrip().startswith("#"), (build.name, line)


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.text())
def test_escape_functions_are_safe_for_any_text(text):
    c = c_comment(text)
    assert "*/" not in c and "/*" not in c and "??" not in c and "\n" not in c and not c.endswith("\\")
    assert all(32 <= ord(ch) < 127 for ch in c)
    d = py_docstring(text)
    assert all(32 <= ord(ch) < 127 for ch in d)
    for raw in ("", "r"):
        node = ast.parse(f'{raw}"""{d}"""', mode="eval").body
        assert isinstance(node, ast.Constant) and isinstance(node.value, str)
    value = ast.literal_eval(f'"""{d}"""')
    expect = text if len(text) <= 300 else text[:297] + "..."
    assert value == expect
    assert ast.literal_eval(py_string(text)) == text


@pytest.mark.parametrize("bad", ["", "a b", "1x", "int", "x\n", "caf\u00e9", "__x", "a-b", None])
def test_c_identifier_refuses(bad):
    with pytest.raises(ValueError):
        c_identifier(bad)
    assert c_identifier("example1") == "example1"


@pytest.mark.parametrize("bad", ["", "if", "lambda", "x\n", "caf\u00e9", "__x", "a.b"])
def test_py_identifier_refuses(bad):
    with pytest.raises(ValueError):
        py_identifier(bad)
    assert py_identifier("example1") == "example1"


# ================================================================ 6. reports for CI

def test_verify_reports_on_a_bad_spec(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text(patched(("lambda1: 15", "lambda1: 0"), ("g_lower: 2", "g_lower: -1")))
    junit, js = tmp_path / "r" / "v.xml", tmp_path / "r" / "v.json"
    rc, err = run_cli(capsys, ["verify", str(spec), "--junit", str(junit), "--json", str(js)])
    assert_located(rc, err, str(spec), "design.lambda1")
    root = ET.parse(junit).getroot()
    cases = root.findall(".//testcase")
    assert int(root.get("failures")) == len(cases) >= 2
    assert all(c.find("failure") is not None for c in cases)
    assert any("design.lambda1" in (c.find("failure").text or "") for c in cases)
    doc = json.loads(js.read_text())
    assert doc["exit_code"] == 2 and {e["field"] for e in doc["spec_errors"]} >= {"design.lambda1",
                                                                                  "design.g_lower"}


def test_verify_json_to_stdout_prints_only_json(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text(patched(("lambda1: 15", "lambda1: 0")))
    rc = main(["verify", str(spec), "--json", "-"])
    cap = capsys.readouterr()
    assert rc == 2 and json.loads(cap.out)["exit_code"] == 2


def _stderr_on_a_pty(args: list[str], env: dict) -> bytes:
    import pty

    master, slave = pty.openpty()
    proc = subprocess.Popen(args, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    proc.wait()
    os.close(master)
    return b"".join(chunks)


def test_verify_progress_only_on_a_terminal():
    """Progress on stderr when it is a TTY (a pty here); none on a pipe, under --quiet or --json -."""
    pytest.importorskip("pty")
    code = ("import sys; from hons_codegen.verify import registry\n"
            "from hons_codegen.verify.registry import CheckDef, Outcome\n"
            "registry.all_checks = lambda: [CheckDef(f'test.c{k}', '-', 't', 'constraints', "
            "lambda s: iter([Outcome('pass', 'ok', '-', '-')])) for k in range(3)]\n"
            "from hons_codegen.cli import main; raise SystemExit(main(sys.argv[1:]))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    args = [sys.executable, "-c", code, "verify", str(EXAMPLE)]
    piped = subprocess.run(args, env=env, capture_output=True, text=True)
    assert piped.returncode == 0 and "verify: [" not in piped.stderr
    assert b"verify: [3/3] test.c2" in _stderr_on_a_pty(args, env)
    assert b"verify: [" not in _stderr_on_a_pty(args + ["--quiet"], env)
    assert b"verify: [" not in _stderr_on_a_pty(args + ["--json", "-"], env)


# ================================================================ the spec loader: property tests

def _load(text: str | bytes) -> None:
    raw = text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
    try:
        load_spec_bytes("prop.yaml", raw)
    except SpecErrors as exc:
        assert exc.errors and all(e.file == "prop.yaml" for e in exc.errors)
        assert all(str(e).startswith("prop.yaml") for e in exc.errors)


@settings(max_examples=200, deadline=20_000, suppress_health_check=[HealthCheck.too_slow], derandomize=True,
          database=None)
@given(st.text(max_size=400))
def test_loader_any_text(text):
    _load(text)


@settings(max_examples=100, deadline=20_000, suppress_health_check=[HealthCheck.too_slow], derandomize=True,
          database=None)
@given(st.binary(max_size=200))
def test_loader_any_bytes(data):
    _load(data)


_DATA = yaml.safe_load(BASE)
_FRAGMENTS = ["t", "1/0", "log(t)", "sqrt(-t)", "1e308*10", "9**9**9", "exp(exp(t))", "oddpow(t, 1/3)", "tan(t)",
              "acos(2)", "x1", "x2", "inf", "-inf", "nan", "", " ", "(", "1e-400", "0", "-1", "1/(t-5)", "t**t",
              "sin(", "__import__('os')", "\u00e9", "a\nb", "1" * 40, "{", "*", "[1, 2]"]
_leaf = st.one_of(st.none(), st.booleans(), st.integers(min_value=-10**30, max_value=10**30),
                  st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(_FRAGMENTS),
                  st.text(max_size=20), st.lists(st.integers(-5, 5), max_size=4),
                  st.dictionaries(st.sampled_from(["a", "until", "lower", "p"]), st.integers(-3, 3), max_size=2))


def _paths(obj, path=()):
    yield path
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, path + (i,))


_ALL_PATHS = [p for p in _paths(_DATA) if p]


def _set_at(obj, path, value):
    import copy

    out = copy.deepcopy(obj)
    cur = out
    for part in path[:-1]:
        cur = cur[part]
    if value == "__delete__":
        del cur[path[-1]]
    else:
        cur[path[-1]] = value
    return out


@settings(max_examples=250, deadline=30_000, suppress_health_check=[HealthCheck.too_slow], derandomize=True,
          database=None)
@given(st.lists(st.tuples(st.sampled_from(_ALL_PATHS), st.one_of(_leaf, st.just("__delete__"))), min_size=1,
                max_size=3))
def test_loader_structured_mutations_of_example1(edits):
    data = _DATA
    for path, value in edits:
        try:
            data = _set_at(data, path, value)
        except (KeyError, IndexError, TypeError):
            continue
    t0 = time.perf_counter()
    _load(yaml.safe_dump(data, allow_unicode=True))
    assert time.perf_counter() - t0 < 30

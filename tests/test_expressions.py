"""The whitelist parser: what it accepts becomes the intended sympy object; the rest is refused."""

from __future__ import annotations

import pytest
import sympy as sp

from hons_codegen.spec.expressions import AbsPow, ExpressionError, OddPow, T, parse

X1 = sp.Symbol("x1", real=True)
VARS = {"t": T, "x1": X1}


@pytest.mark.parametrize("text, expected", [
    ("0.5*sin(t)", sp.sin(T) / 2),
    ("-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75", -sp.Rational(1, 5) * 2 ** (-sp.Rational(3, 10) * T) + sp.sin(T) / 2
     - sp.Rational(3, 4)),
    ("1/(t - 5)", 1 / (T - 5)),
    ("sqrt(abs(x1)) + exp(-t) + log(2 + t) + tanh(t) + atan(t)", sp.sqrt(sp.Abs(X1)) + sp.exp(-T) + sp.log(2 + T)
     + sp.tanh(T) + sp.atan(T)),
    ("pi*E", sp.pi * sp.E),
    ("+t - -t", 2 * T),
    ("1e-3*t", T / 1000),
    ("oddpow(x1, 5/3)", OddPow(X1, sp.Rational(5, 3))),
])
def test_accepted(text, expected):
    assert sp.simplify(parse(text, VARS) - expected) == 0


def test_literals_are_exact_rationals():
    assert parse("0.1", VARS) == sp.Rational(1, 10)
    assert parse("3", VARS) == 3


def test_inf_only_as_whole_bound():
    assert parse("-inf", VARS, allow_inf=True) == -sp.oo
    assert parse("inf", VARS, allow_inf=True) == sp.oo
    with pytest.raises(ExpressionError):
        parse("inf", VARS)
    with pytest.raises(ExpressionError):
        parse("1 + inf", VARS, allow_inf=True)


@pytest.mark.parametrize("text", [
    "__import__('os')", "t.real", "(lambda: 1)()", "[t for t in (1,)]", "'s'", "b'x'", "t if t else 1",
    "t < 1", "t and 1", "{1: 2}", "f(t)", "sin(t, t)", "sin(x=t)", "9**9**9", "2**100", "t^2",
    "1" * 20, "t" + "+t" * 500, "(-8)**(1/3)", "oddpow(t, 2)", "oddpow(t, t)", "1/0", "True", "None",
    "getattr(t, 'x')", "eval('1')", "exec('1')", "t[0]", "t @ t", "t // 2", "t % 2", "~t", "not t", "",
])
def test_rejected(text):
    with pytest.raises(ExpressionError):
        parse(text, VARS)


def test_error_column_points_at_offender():
    with pytest.raises(ExpressionError) as exc:
        parse("sin(t) + foo(t)", VARS)
    assert exc.value.col == 9


def test_oddpow_abspow_semantics():
    r = sp.Rational(5, 3)
    assert OddPow(sp.Integer(-8), sp.Rational(1, 3)) == -2
    assert OddPow(X1, 3) == X1**3
    assert AbsPow(X1, 2) == X1**2
    assert AbsPow(X1, 1) == sp.Abs(X1)
    assert sp.diff(OddPow(X1, r), X1) == r * AbsPow(X1, sp.Rational(2, 3))
    assert sp.diff(AbsPow(X1, sp.Rational(7, 3)), X1) == sp.Rational(7, 3) * OddPow(X1, sp.Rational(4, 3))
    for v in (-2.5, -0.3, 0.7, 3.0):
        assert float(OddPow(X1, r).rewrite(sp.Abs).subs(X1, v)) == pytest.approx((1 if v > 0 else -1) * abs(v) ** (5 / 3))

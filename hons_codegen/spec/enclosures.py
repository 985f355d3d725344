"""Rigorous enclosures of sympy expressions of one variable (usually t), over whole intervals.

An expression is compiled once into a function from an interval of the variable to an ``Iv``
enclosing every value there, built from the operations of ``spec.interval_arithmetic``; where the
expression may be undefined on the interval it raises ``Undefined`` with the reason. Constants
like log(10) or pi are Arb balls, never floats taken as exact. Also the float point evaluation
(``compile_point``) that callers use instead of eval of generated text. The branch-and-bound over
these enclosures is ``spec.intervals``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import sympy as sp
from flint import arb, ctx, fmpq

from hons_codegen.spec.expressions import AbsPow, OddPow, T
from hons_codegen.spec.interval_arithmetic import (
    INF,
    WHOLE,
    Iv,
    Undefined,
    Unsupported,
    const,
    fold_terms,
    hull,
    iabs,
    iabspow,
    iacos,
    iasin,
    icos,
    icosh,
    icot,
    iexp,
    iinv,
    ilog,
    imul,
    ioddpow,
    ipow_int,
    ipow_rational,
    isign,
    isin,
    itan,
    monotone,
)

PREC = 64  # working precision of Arb (bits); any precision is rigorous, this one is tight enough

IvFn = Callable[[Iv], Iv]
PtFn = Callable[[float], float]

_UNARY: dict[type, IvFn] = {
    sp.sin: isin,
    sp.cos: icos,
    sp.tan: itan,
    sp.cot: icot,
    sp.exp: iexp,
    sp.log: ilog,
    sp.atan: lambda a: monotone(arb.atan, a),
    sp.tanh: lambda a: monotone(arb.tanh, a),
    sp.sinh: lambda a: monotone(arb.sinh, a),
    sp.cosh: icosh,
    sp.asin: iasin,
    sp.acos: iacos,
    sp.Abs: iabs,
    sp.sign: isign,
}


def _fmpq(r: sp.Rational) -> fmpq:
    return fmpq(int(r.p), int(r.q))


def _raise(reason: str) -> IvFn:
    def f(a: Iv) -> Iv:
        raise Undefined(reason)
    return f


def compile_raising(expr: sp.Expr, var: sp.Symbol) -> IvFn:
    """A function from an interval of ``var`` to an enclosure of ``expr``; it raises ``Undefined``
    where ``expr`` may be undefined on that interval."""
    e = sp.sympify(expr)
    if e == var:
        return lambda a: a
    if e.free_symbols - {var}:
        raise Unsupported(f"free symbol {sorted(map(str, e.free_symbols - {var}))[0]}")
    if not e.free_symbols:
        try:
            c = _constant(e)
        except Undefined as exc:
            return _raise(exc.reason)
        return lambda a: c
    return _compile_node(e, var)


def _constant(e: sp.Expr) -> Iv:
    """A rigorous enclosure of a constant sympy expression (raises Undefined if it is not real)."""
    if e.is_Rational:
        return const(arb(_fmpq(e)))
    if e is sp.pi:
        return const(arb.pi())
    if e is sp.E:
        return const(arb.const_e())
    if e.is_Float:
        return const(arb(_fmpq(sp.Rational(e))))
    if e.has(sp.I, sp.zoo, sp.nan, sp.oo, -sp.oo, sp.AccumBounds):
        raise Undefined(f"{e} is not a real number")
    f = _compile_node(e, T)
    return f(Iv(0.0, 0.0))


def _compile_node(e: sp.Expr, var: sp.Symbol) -> IvFn:
    if e.is_Add or e.is_Mul:
        return fold_terms([compile_raising(x, var) for x in e.args], e.is_Add)
    if e.is_Pow:
        base, ex = e.args
        fb = compile_raising(base, var)
        if ex.is_Integer:
            n = int(ex)
            if n == -1:
                return lambda a: iinv(fb(a))
            return lambda a: ipow_int(fb(a), n)
        if ex.is_Rational:
            r = _fmpq(ex)
            return lambda a: ipow_rational(fb(a), r)
        fe = compile_raising(ex, var)
        if not base.free_symbols:
            # constant base to a variable power: b^y, monotone in y; b > 0 is required
            try:
                b = _constant(base)
            except Undefined:
                b = None
            if b is None or not b.lo > 0:
                return _raise("a constant base <= 0 (or not real) to a variable power")
            bb = _const_ball(base)

            def cpow(a: Iv) -> Iv:
                y = fe(a)
                return hull(*(_pow_end(bb, v) for v in (y.lo, y.hi)))
            return cpow
        return lambda a: iexp(imul(fe(a), ilog(fb(a))))
    if isinstance(e, (OddPow, AbsPow)):
        fb = compile_raising(e.args[0], var)
        r_expr = e.args[1]
        if not r_expr.is_Rational:
            raise Unsupported(f"{type(e).__name__} with a non-rational exponent")
        r = _fmpq(r_expr)
        return (lambda a: ioddpow(fb(a), r)) if isinstance(e, OddPow) else (lambda a: iabspow(fb(a), r))
    if e.func in _UNARY and len(e.args) == 1:
        f = compile_raising(e.args[0], var)
        g = _UNARY[e.func]
        return lambda a: g(f(a))
    raise Unsupported(f"no interval rule for {e.func}")


def _const_ball(e: sp.Expr) -> arb:
    """An Arb ball of a positive constant (the base of b^y), evaluated rigorously."""
    c = _constant(e)
    if e.is_Rational:
        return arb(_fmpq(e))
    if e is sp.E:
        return arb.const_e()
    mid = 0.5 * (c.lo + c.hi) if math.isfinite(c.lo + c.hi) else c.lo
    return arb(mid, max(mid - c.lo, c.hi - mid))


def _pow_end(b: arb, y: float) -> arb:
    if y == INF:
        return arb(INF) if b > 1 else (arb(0) if b < 1 else arb(0).union(arb(INF)))
    if y == -INF:
        return arb(0) if b > 1 else (arb(INF) if b < 1 else arb(0).union(arb(INF)))
    return b ** arb(y)


def compile_interval(expr: sp.Expr, var: sp.Symbol = T) -> IvFn:
    """A function from an interval of ``var`` to an enclosure of ``expr``; WHOLE where the
    expression may be undefined on that interval (use ``enclose`` to learn why)."""
    with ArbPrecision():
        f = compile_raising(expr, var)

    def safe(a: Iv) -> Iv:
        with ArbPrecision():
            try:
                return f(a)
            except Undefined:
                return WHOLE
    return safe


def enclose(expr: sp.Expr, a: float, b: float, var: sp.Symbol = T) -> Iv:
    """A rigorous enclosure of ``expr`` over [a, b]; raises Undefined (with the reason) if it may be
    undefined somewhere there, Unsupported if no rule covers it."""
    with ArbPrecision():
        return compile_raising(expr, var)(Iv(a, b))


def undefined_constant(expr: sp.Expr) -> str | None:
    """Why a constant part of ``expr`` is not a real number (``log(-1)``, ``acos(2)``), or None."""
    e = sp.sympify(expr)
    if e.has(sp.I):
        return "it is not real (a complex value, e.g. log or sqrt of a negative number)"
    if e.has(sp.zoo, sp.nan, sp.AccumBounds):
        return "it is undefined (a division by zero or a log of 0)"
    seen = set()
    with ArbPrecision():
        for sub in sp.preorder_traversal(e):
            if sub in seen or not isinstance(sub, sp.Expr) or sub.free_symbols or sub.is_Number:
                continue
            seen.add(sub)
            try:
                _constant(sub)
            except Undefined as exc:
                return f"{sub} is undefined ({exc.reason})"
            except Unsupported:
                continue
    return None


class ArbPrecision:
    """Arb's working precision for the block (restored after; Arb is rigorous at any precision)."""

    def __enter__(self) -> None:
        self.old = ctx.prec
        ctx.prec = PREC

    def __exit__(self, *exc: object) -> None:
        ctx.prec = self.old


# ---------------------------------------------------------------- point evaluation (floats)

@functools.lru_cache(maxsize=1024)
def compile_point(expr: sp.Expr, var: sp.Symbol = T) -> PtFn:
    """A float evaluation of ``expr`` (no eval of generated text): the midpoint of the rigorous
    enclosure at the point, nan where ``expr`` is undefined there. Cached: the numeric searches
    of verify and robust evaluate the same bounds at thousands of points, and compiling is the
    costly part."""
    with ArbPrecision():
        f = compile_raising(expr, var)

    def at(x: float) -> float:
        with ArbPrecision():
            try:
                v = f(Iv(x, x))
            except Undefined:
                return math.nan
        if v.lo == v.hi:
            return v.lo
        if math.isinf(v.lo) or math.isinf(v.hi):
            return v.hi if v.lo >= 0 else (v.lo if v.hi <= 0 else math.nan)
        return 0.5 * v.lo + 0.5 * v.hi
    return at

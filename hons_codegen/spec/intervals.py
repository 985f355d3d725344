"""Rigorous interval bounds for functions of time, so a check over a horizon cannot miss a crossing.

A grid can step over a short dip of H(t) - L(t) below zero. Here every function of t is
bounded over whole intervals, and a branch-and-bound either proves f > 0 on [a, b], finds the
first point where f <= 0 (or where f is undefined), or says it could not decide within its budget.

The enclosures are not hand-written: every elementary operation is evaluated by Arb (python-flint
``arb``, rigorous ball arithmetic) at the interval's endpoints, and the result is rounded outward
to the float endpoints of an ``Iv``. What is left here is which endpoints and critical points an
operation needs (monotone functions: the two ends; sin/cos: the ends and any crest or trough
inside, located with Arb's pi; tan: no pole inside), the domains (log, sqrt and fractional powers
of numbers that may be <= 0 or < 0, asin/acos outside [-1, 1], division by an interval holding 0
are *undefined*, reported as such, never guessed), and the branch-and-bound itself. Exact
exponents stay exact (an Arb root of order q, then an integer power), and constants like log(10)
or pi are Arb balls, never floats taken as exact.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp
from flint import arb, ctx, fmpq

from hons_codegen.budget import checkpoint
from hons_codegen.spec.expressions import AbsPow, OddPow, T

INF = math.inf
DBL_MAX = sys.float_info.max
PREC = 64  # working precision of Arb (bits); any precision is rigorous, this one is tight enough


@dataclass(frozen=True)
class Iv:
    """The closed interval [lo, hi] (floats, possibly infinite ends: unbounded)."""

    lo: float
    hi: float

    def __post_init__(self) -> None:
        if math.isnan(self.lo) or math.isnan(self.hi):
            object.__setattr__(self, "lo", -INF)
            object.__setattr__(self, "hi", INF)


WHOLE = Iv(-INF, INF)


class Unsupported(ValueError):
    """The expression has a node no interval rule covers (a free symbol other than t, ...)."""


class Undefined(ArithmeticError):
    """The expression may be undefined on the interval (outside a function's domain, a pole)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


# ---------------------------------------------------------------- Arb <-> float endpoints

def _down(x: arb) -> float:
    """The largest float <= every point of the ball ``x`` (-inf if x is nan)."""
    lo = x.lower()
    if lo.is_nan():
        return -INF
    d = float(lo)
    if d != d:
        return -INF
    if d == INF:
        return DBL_MAX
    if d == -INF:
        return -INF
    if arb(d) > lo:
        d = math.nextafter(d, -INF)
    return d


def _up(x: arb) -> float:
    """The smallest float >= every point of the ball ``x`` (+inf if x is nan)."""
    hi = x.upper()
    if hi.is_nan():
        return INF
    d = float(hi)
    if d != d:
        return INF
    if d == -INF:
        return -DBL_MAX
    if d == INF:
        return INF
    if arb(d) < hi:
        d = math.nextafter(d, INF)
    return d


def _iv(*balls: arb) -> Iv:
    """The hull of some Arb balls as an Iv."""
    return Iv(min(_down(b) for b in balls), max(_up(b) for b in balls))


def const(value: arb) -> Iv:
    return _iv(value)


# ---------------------------------------------------------------- operations

def iadd(a: Iv, b: Iv) -> Iv:
    lo = -INF if a.lo == -INF or b.lo == -INF else _down(arb(a.lo) + arb(b.lo))
    hi = INF if a.hi == INF or b.hi == INF else _up(arb(a.hi) + arb(b.hi))
    return Iv(lo, hi)


def ineg(a: Iv) -> Iv:
    return Iv(-a.hi, -a.lo)


def _mul_end(x: float, y: float) -> arb:
    if x == 0.0 or y == 0.0:
        return arb(0)  # 0 times an unbounded end: the zero end wins (the values are finite)
    return arb(x) * arb(y)


def imul(a: Iv, b: Iv) -> Iv:
    if a.lo == a.hi == 0.0 or b.lo == b.hi == 0.0:
        return Iv(0.0, 0.0)
    if a.lo >= 0 and b.lo >= 0:  # the common sign cases need two products, not four
        return Iv(_down(_mul_end(a.lo, b.lo)), _up(_mul_end(a.hi, b.hi)))
    if a.hi <= 0 and b.hi <= 0:
        return Iv(_down(_mul_end(a.hi, b.hi)), _up(_mul_end(a.lo, b.lo)))
    if a.lo >= 0 and b.hi <= 0:
        return Iv(_down(_mul_end(a.hi, b.lo)), _up(_mul_end(a.lo, b.hi)))
    if a.hi <= 0 and b.lo >= 0:
        return Iv(_down(_mul_end(a.lo, b.hi)), _up(_mul_end(a.hi, b.lo)))
    return _iv(*(_mul_end(x, y) for x in (a.lo, a.hi) for y in (b.lo, b.hi)))


def iinv(a: Iv) -> Iv:
    if a.lo <= 0.0 <= a.hi:
        raise Undefined("division by zero (a pole)")
    return _iv(1 / arb(a.hi), 1 / arb(a.lo))


def _ipow_end(x: float, n: int) -> arb:
    if math.isinf(x):
        return arb(INF) if (x > 0 or n % 2 == 0) else arb(-INF)
    return arb(x) ** n


def ipow_int(a: Iv, n: int) -> Iv:
    if n == 0:
        return Iv(1.0, 1.0)
    if n < 0:
        if a.lo <= 0.0 <= a.hi:
            raise Undefined("division by zero (a pole of a negative power)")
        return iinv(ipow_int(a, -n))
    lo, hi = _ipow_end(a.lo, n), _ipow_end(a.hi, n)
    if n % 2 == 1 or a.lo >= 0:
        return _iv(lo, hi)
    if a.hi <= 0:
        return _iv(lo, hi)
    return Iv(0.0, max(_up(lo), _up(hi)))


def _root_end(x: float, r: fmpq) -> arb:
    """x^r for x >= 0 and an exact rational r = p/q: an Arb root of order q, then the power p."""
    p, q = int(r.p), int(r.q)
    if x == 0.0:
        if p > 0:
            return arb(0)
        raise Undefined("zero to a negative power (a pole)")
    if x == INF:
        return arb(INF) if p > 0 else arb(0)
    base = arb(x)
    root = base if q == 1 else (base.sqrt() if q == 2 else base.root(q))
    return root ** p


def ipow_rational(a: Iv, r: fmpq) -> Iv:
    """a^r for a rational r that is not an integer: defined for a >= 0 only (principal root)."""
    if a.lo < 0:
        raise Undefined("a fractional power (or sqrt) of a negative number")
    return _iv(_root_end(a.lo, r), _root_end(a.hi, r))


def ioddpow(a: Iv, r: fmpq) -> Iv:
    """sign(x)|x|^r: increasing in x for r > 0; for r < 0 decreasing on each side of its pole at 0."""
    if r == 0:
        raise Unsupported("oddpow with exponent 0")
    if r < 0 and a.lo <= 0.0 <= a.hi:
        raise Undefined("a negative odd power of 0 (a pole)")

    def end(x: float) -> arb:
        return _root_end(x, r) if x >= 0 else -_root_end(-x, r)

    return _iv(end(a.lo), end(a.hi))


def iabs(a: Iv) -> Iv:
    if a.lo >= 0:
        return a
    if a.hi <= 0:
        return Iv(-a.hi, -a.lo)
    return Iv(0.0, max(-a.lo, a.hi))


def iabspow(a: Iv, r: fmpq) -> Iv:
    m = iabs(a)
    if r < 0 and m.lo == 0:
        raise Undefined("zero to a negative power (a pole)")
    return _iv(_root_end(m.lo, r), _root_end(m.hi, r)) if r > 0 else _iv(_root_end(m.hi, r), _root_end(m.lo, r))


def _mono(f: Callable[[arb], arb], a: Iv, increasing: bool = True) -> Iv:
    lo, hi = f(arb(a.lo)), f(arb(a.hi))
    return _iv(lo, hi) if increasing else _iv(hi, lo)


def iexp(a: Iv) -> Iv:
    return _mono(arb.exp, a)


def ilog(a: Iv) -> Iv:
    if not a.lo > 0:
        raise Undefined("log of a number <= 0")
    return _mono(arb.log, a)


def _contains_point(a: Iv, offset: arb, period: arb) -> bool:
    """Whether [a.lo, a.hi] may contain offset + k*period for an integer k (may: errs to True)."""
    kl = ((arb(a.lo) - offset) / period).lower().ceil()
    ku = ((arb(a.hi) - offset) / period).upper().floor()
    return bool(kl <= ku)


def _trig(a: Iv, f: Callable[[arb], arb], crest: arb, trough: arb) -> Iv:
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or a.hi - a.lo >= 6.3:
        return Iv(-1.0, 1.0)
    two_pi = 2 * arb.pi()
    r = _iv(f(arb(a.lo)), f(arb(a.hi)))
    hi = 1.0 if _contains_point(a, crest, two_pi) else min(r.hi, 1.0)
    lo = -1.0 if _contains_point(a, trough, two_pi) else max(r.lo, -1.0)
    return Iv(lo, hi)


def isin(a: Iv) -> Iv:
    half_pi = arb.pi() / 2
    return _trig(a, arb.sin, half_pi, -half_pi)


def icos(a: Iv) -> Iv:
    return _trig(a, arb.cos, arb(0), arb.pi())


def itan(a: Iv) -> Iv:
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or _contains_point(a, arb.pi() / 2, arb.pi()):
        raise Undefined("tan at a pole (pi/2 + k pi)")
    return _mono(arb.tan, a)


def icot(a: Iv) -> Iv:
    """cot: poles at k pi, decreasing between them (sympy writes tan(pi/2 - x) as cot(x))."""
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or _contains_point(a, arb(0), arb.pi()):
        raise Undefined("cot at a pole (k pi)")
    return _mono(arb.cot, a, increasing=False)


def _unit(a: Iv, name: str) -> None:
    if a.lo < -1.0 or a.hi > 1.0:
        raise Undefined(f"{name} of a number outside [-1, 1]")


def iasin(a: Iv) -> Iv:
    _unit(a, "asin")
    return _mono(arb.asin, a)


def iacos(a: Iv) -> Iv:
    _unit(a, "acos")
    return _mono(arb.acos, a, increasing=False)


def icosh(a: Iv) -> Iv:
    return _mono(arb.cosh, iabs(a))


def isign(a: Iv) -> Iv:
    return Iv(-1.0 if a.lo < 0 else (0.0 if a.lo == 0 else 1.0), 1.0 if a.hi > 0 else (0.0 if a.hi == 0 else -1.0))


IvFn = Callable[[Iv], Iv]
PtFn = Callable[[float], float]

_UNARY: dict[type, IvFn] = {
    sp.sin: isin,
    sp.cos: icos,
    sp.tan: itan,
    sp.cot: icot,
    sp.exp: iexp,
    sp.log: ilog,
    sp.atan: lambda a: _mono(arb.atan, a),
    sp.tanh: lambda a: _mono(arb.tanh, a),
    sp.sinh: lambda a: _mono(arb.sinh, a),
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


def _compile(expr: sp.Expr, var: sp.Symbol) -> IvFn:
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
        fs = [_compile(x, var) for x in e.args]
        op = iadd if e.is_Add else imul

        def fold(a: Iv) -> Iv:
            acc = fs[0](a)
            for f in fs[1:]:
                acc = op(acc, f(a))
            return acc
        return fold
    if e.is_Pow:
        base, ex = e.args
        fb = _compile(base, var)
        if ex.is_Integer:
            n = int(ex)
            if n == -1:
                return lambda a: iinv(fb(a))
            return lambda a: ipow_int(fb(a), n)
        if ex.is_Rational:
            r = _fmpq(ex)
            return lambda a: ipow_rational(fb(a), r)
        fe = _compile(ex, var)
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
                return _iv(*(_pow_end(bb, v) for v in (y.lo, y.hi)))
            return cpow
        return lambda a: iexp(imul(fe(a), ilog(fb(a))))
    if isinstance(e, (OddPow, AbsPow)):
        fb = _compile(e.args[0], var)
        r_expr = e.args[1]
        if not r_expr.is_Rational:
            raise Unsupported(f"{type(e).__name__} with a non-rational exponent")
        r = _fmpq(r_expr)
        return (lambda a: ioddpow(fb(a), r)) if isinstance(e, OddPow) else (lambda a: iabspow(fb(a), r))
    if e.func in _UNARY and len(e.args) == 1:
        f = _compile(e.args[0], var)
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
    with _Prec():
        f = _compile(expr, var)

    def safe(a: Iv) -> Iv:
        with _Prec():
            try:
                return f(a)
            except Undefined:
                return WHOLE
    return safe


def enclose(expr: sp.Expr, a: float, b: float, var: sp.Symbol = T) -> Iv:
    """A rigorous enclosure of ``expr`` over [a, b]; raises Undefined (with the reason) if it may be
    undefined somewhere there, Unsupported if no rule covers it."""
    with _Prec():
        return _compile(expr, var)(Iv(a, b))


def undefined_constant(expr: sp.Expr) -> str | None:
    """Why a constant part of ``expr`` is not a real number (``log(-1)``, ``acos(2)``), or None."""
    e = sp.sympify(expr)
    if e.has(sp.I):
        return "it is not real (a complex value, e.g. log or sqrt of a negative number)"
    if e.has(sp.zoo, sp.nan, sp.AccumBounds):
        return "it is undefined (a division by zero or a log of 0)"
    seen = set()
    with _Prec():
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


class _Prec:
    """Arb's working precision for the block (restored after; Arb is rigorous at any precision)."""

    def __enter__(self) -> None:
        self.old = ctx.prec
        ctx.prec = PREC

    def __exit__(self, *exc: object) -> None:
        ctx.prec = self.old


# ---------------------------------------------------------------- point evaluation (floats)

def compile_point(expr: sp.Expr, var: sp.Symbol = T) -> PtFn:
    """A float evaluation of ``expr`` (no eval of generated text): the midpoint of the rigorous
    enclosure at the point, nan where ``expr`` is undefined there."""
    with _Prec():
        f = _compile(expr, var)

    def at(x: float) -> float:
        with _Prec():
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


# ---------------------------------------------------------------- branch and bound

@dataclass(frozen=True)
class Positivity:
    """Outcome of proving f(t) > 0 on [a, b]."""

    status: str  # "proven", "violated", "inconclusive"
    a: float
    b: float
    worst_t: float  # violated: the first point found with f <= 0 or f undefined; else the smallest sample
    worst_value: float  # f there (an upper bound of its enclosure; nan where f is undefined)
    lower_bound: float  # proven lower bound on the minimum (valid when status == "proven")
    cells: int
    undefined: str | None = None  # violated because f is undefined at worst_t: the reason
    reason: str | None = None  # inconclusive: why (cell budget, width limit)
    undecided_t: float | None = None  # inconclusive: the middle of the first cell left undecided


def prove_positive(expr: sp.Expr, a: float, b: float, var: sp.Symbol = T,
                   max_cells: int = 200_000, min_width: float = 1e-12, mean_value: bool = True) -> Positivity:
    """Branch-and-bound on ``expr > 0`` over [a, b] with natural and mean-value interval bounds.

    Cells are searched left to right; a point found with f <= 0 (or undefined) ends the search
    to its right, and the cells to its left are refined, so the reported point is the first
    crossing to within the cell resolution, not a grid point. Raises ``Unsupported`` for an
    expression no rule covers; ``budget.BudgetExceeded`` propagates from ``checkpoint``.
    """
    with _Prec():
        natural = _compile(expr, var)
        slope = None
        if mean_value:
            try:
                slope = _compile(sp.diff(expr, var), var)
            except (Unsupported, TypeError, ValueError):
                slope = None
        return _bnb(natural, slope, float(a), float(b), max_cells, min_width)


def _bnb(natural: IvFn, slope: IvFn | None, a: float, b: float, max_cells: int, min_width: float) -> Positivity:
    def bound(lo: float, hi: float) -> float:
        box = Iv(lo, hi)
        try:
            nb = natural(box).lo
        except Undefined:
            return -INF
        if slope is None or nb > 0:
            return nb
        c = 0.5 * (lo + hi)
        try:
            fc = natural(Iv(c, c))
            mv = iadd(fc, imul(slope(box), Iv(_down(arb(lo) - arb(c)), _up(arb(hi) - arb(c))))).lo
        except Undefined:
            return nb
        return max(nb, mv)

    def point(t: float) -> tuple[str, float, str | None]:
        """("bad" | "good" | "unsure", an upper bound of f(t), the undefined reason)."""
        try:
            v = natural(Iv(t, t))
        except Undefined as exc:
            return "bad", math.nan, exc.reason
        if v.hi <= 0:
            return "bad", v.hi, None
        if v.lo > 0:
            return "good", v.hi, None
        return "unsure", v.hi, None

    worst_t, worst_v = a, INF
    bad: tuple[float, float, str | None] | None = None
    undecided_why: str | None = None
    undecided_t: float | None = None
    for t0 in (a, b):
        kind, v, why = point(t0)
        if kind == "bad":
            if t0 == a:
                return Positivity("violated", a, b, a, v, -INF, 0, why)
            bad = (t0, v, why)
        elif v < worst_v:
            worst_t, worst_v = t0, v
    if b <= a:
        ok = point(a)[0] == "good"
        return Positivity("proven" if ok else "inconclusive", a, b, a, worst_v, bound(a, a) if ok else -INF, 1,
                          reason=None if ok else "touches 0")
    stack = [(a, b)]
    lower = INF
    cells = 0
    while stack:
        checkpoint()
        lo, hi = stack.pop()
        cells += 1
        lb = bound(lo, hi)
        if lb > 0:
            lower = min(lower, lb)
            continue
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            undecided_why = undecided_why or "cells at float resolution"
            undecided_t = lo if undecided_t is None else min(undecided_t, lo)
            continue
        kind, v, why = point(mid)
        if kind == "bad":
            bad = (mid, v, why)
            stack = [(lo, mid)]  # every other cell on the stack lies to the right of mid
            continue
        if v < worst_v:
            worst_t, worst_v = mid, v
        if hi - lo < min_width * max(1.0, abs(mid)):
            undecided_why = undecided_why or "cells at the width limit"
            undecided_t = mid if undecided_t is None else min(undecided_t, mid)
            continue
        if cells > max_cells:
            undecided_why = "cell budget exhausted"
            undecided_t = mid if undecided_t is None else min(undecided_t, mid)
            continue
        stack.append((mid, hi))
        stack.append((lo, mid))
    if bad is not None:
        return Positivity("violated", a, b, bad[0], bad[1], -INF, cells, bad[2])
    if undecided_why is not None:
        return Positivity("inconclusive", a, b, worst_t, worst_v, -INF, cells, reason=undecided_why,
                          undecided_t=undecided_t)
    return Positivity("proven", a, b, worst_t, worst_v, lower, cells)

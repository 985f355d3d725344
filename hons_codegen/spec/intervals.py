"""Interval bounds for functions of time, so a check over a horizon cannot miss a crossing.

A grid can step over a short dip of H(t) - L(t) below zero. Here every function of t is
bounded over whole intervals (natural and mean-value interval extensions, rounded outward by
one ulp per operation), and a branch-and-bound either proves f > 0 on [a, b], finds a point
where f <= 0, or says it could not decide within its cell budget.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from hons_codegen.spec.expressions import AbsPow, OddPow, T

INF = math.inf


@dataclass(frozen=True)
class Iv:
    lo: float
    hi: float

    def __post_init__(self) -> None:
        if math.isnan(self.lo) or math.isnan(self.hi):
            object.__setattr__(self, "lo", -INF)
            object.__setattr__(self, "hi", INF)


WHOLE = Iv(-INF, INF)


def _out(lo: float, hi: float) -> Iv:
    if math.isnan(lo) or math.isnan(hi):
        return WHOLE
    return Iv(math.nextafter(lo, -INF), math.nextafter(hi, INF))


def iadd(a: Iv, b: Iv) -> Iv:
    return _out(a.lo + b.lo, a.hi + b.hi)


def imul(a: Iv, b: Iv) -> Iv:
    ps = []
    for x in (a.lo, a.hi):
        for y in (b.lo, b.hi):
            p = x * y
            ps.append(0.0 if math.isnan(p) else p)  # 0 * inf: the zero end wins
    return _out(min(ps), max(ps))


def iinv(a: Iv) -> Iv:
    if a.lo > 0 or a.hi < 0:
        return _out(1.0 / a.hi, 1.0 / a.lo)
    if a.lo == 0 and a.hi > 0:
        return _out(1.0 / a.hi, INF)
    if a.hi == 0 and a.lo < 0:
        return _out(-INF, 1.0 / a.lo)
    return WHOLE


def ipow_int(a: Iv, n: int) -> Iv:
    if n == 0:
        return Iv(1.0, 1.0)
    if n < 0:
        return iinv(ipow_int(a, -n))
    lo, hi = _safe_pow(a.lo, n), _safe_pow(a.hi, n)
    if n % 2 == 1:
        return _out(lo, hi)
    if a.lo >= 0:
        return _out(lo, hi)
    if a.hi <= 0:
        return _out(hi, lo)
    return _out(0.0, max(lo, hi))


def _safe_pow(x: float, n: float) -> float:
    try:
        return math.pow(x, n)
    except OverflowError:
        return INF if x > 0 or float(n).is_integer() and int(n) % 2 == 0 else -INF
    except ValueError:
        return math.nan


def _mono(f: Callable[[float], float], a: Iv, increasing: bool = True) -> Iv:
    lo, hi = _apply(f, a.lo), _apply(f, a.hi)
    return _out(lo, hi) if increasing else _out(hi, lo)


def _apply(f: Callable[[float], float], x: float) -> float:
    try:
        return f(x)
    except OverflowError:
        return INF
    except ValueError:
        return math.nan


def iexp(a: Iv) -> Iv:
    return _mono(math.exp, a)


def ilog(a: Iv) -> Iv:
    if a.hi <= 0:
        return WHOLE
    lo = math.log(a.lo) if a.lo > 0 else -INF
    return _out(lo, math.log(a.hi) if a.hi != INF else INF)


def ipow_real(a: Iv, r: float) -> Iv:
    """a^r for a >= 0 (a non-integer exponent needs a nonnegative base)."""
    if a.lo < 0:
        return WHOLE
    lo, hi = _safe_pow(a.lo, r), _safe_pow(a.hi, r)
    return _out(min(lo, hi), max(lo, hi))


def isin(a: Iv) -> Iv:
    return _trig(a, 0.0)


def icos(a: Iv) -> Iv:
    return _trig(a, math.pi / 2)


def _trig(a: Iv, shift: float) -> Iv:
    """sin(x + shift): extremes at the interval ends or at crests/troughs inside."""
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or a.hi - a.lo >= 2 * math.pi:
        return Iv(-1.0, 1.0)
    lo_x, hi_x = a.lo + shift, a.hi + shift
    vals = [math.sin(lo_x), math.sin(hi_x)]
    k = math.ceil((lo_x - math.pi / 2) / (2 * math.pi))
    if math.pi / 2 + 2 * math.pi * k <= hi_x:
        vals.append(1.0)
    k = math.ceil((lo_x + math.pi / 2) / (2 * math.pi))
    if -math.pi / 2 + 2 * math.pi * k <= hi_x:
        vals.append(-1.0)
    r = _out(min(vals), max(vals))
    return Iv(max(r.lo, -1.0), min(r.hi, 1.0))


def itan(a: Iv) -> Iv:
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)):
        return WHOLE
    k = math.ceil((a.lo - math.pi / 2) / math.pi)
    if math.pi / 2 + math.pi * k <= a.hi:
        return WHOLE
    return _mono(math.tan, a)


def iabs(a: Iv) -> Iv:
    if a.lo >= 0:
        return a
    if a.hi <= 0:
        return Iv(-a.hi, -a.lo)
    return Iv(0.0, max(-a.lo, a.hi))


def icosh(a: Iv) -> Iv:
    m = iabs(a)
    return _mono(math.cosh, m)


def ioddpow(a: Iv, r: float) -> Iv:
    f = lambda x: math.copysign(_safe_pow(abs(x), r), x)  # noqa: E731
    return _mono(f, a)


def iabspow(a: Iv, r: float) -> Iv:
    return ipow_real(iabs(a), r)


IvFn = Callable[[Iv], Iv]
PtFn = Callable[[float], float]

_UNARY: dict[type, tuple[IvFn, PtFn]] = {
    sp.sin: (isin, math.sin),
    sp.cos: (icos, math.cos),
    sp.tan: (itan, math.tan),
    sp.exp: (iexp, math.exp),
    sp.log: (ilog, math.log),
    sp.atan: (lambda a: _mono(math.atan, a), math.atan),
    sp.tanh: (lambda a: _mono(math.tanh, a), math.tanh),
    sp.sinh: (lambda a: _mono(math.sinh, a), math.sinh),
    sp.cosh: (icosh, math.cosh),
    sp.asin: (lambda a: _mono(math.asin, Iv(max(a.lo, -1.0), min(a.hi, 1.0))) if a.lo >= -1 and a.hi <= 1
              else WHOLE, math.asin),
    sp.acos: (lambda a: _mono(math.acos, Iv(max(a.lo, -1.0), min(a.hi, 1.0)), False)
              if a.lo >= -1 and a.hi <= 1 else WHOLE, math.acos),
    sp.Abs: (iabs, abs),
}


class Unsupported(ValueError):
    pass


def compile_interval(expr: sp.Expr, var: sp.Symbol = T) -> IvFn:
    """A function from an interval of ``var`` to an enclosure of ``expr``."""
    e = sp.sympify(expr)
    if e.is_Number or (e.is_number and e.is_real):
        v = float(e)
        c = _out(v, v)
        return lambda a: c
    if e == var:
        return lambda a: a
    if isinstance(e, sp.Symbol):
        raise Unsupported(f"free symbol {e}")
    if e.is_Add or e.is_Mul:
        fs = [compile_interval(x, var) for x in e.args]
        op = iadd if e.is_Add else imul

        def fold(a: Iv) -> Iv:
            acc = fs[0](a)
            for f in fs[1:]:
                acc = op(acc, f(a))
            return acc
        return fold
    if e.is_Pow:
        base, ex = e.args
        fb = compile_interval(base, var)
        if ex.is_Integer:
            n = int(ex)
            return lambda a: ipow_int(fb(a), n)
        if ex.is_number:
            r = float(ex)
            return lambda a: ipow_real(fb(a), r)
        fe = compile_interval(ex, var)
        if base.is_number and base.is_positive:
            lb = math.log(float(base))
            return lambda a: iexp(imul(fe(a), Iv(lb, lb)))
        return lambda a: iexp(imul(fe(a), ilog(fb(a))))
    if isinstance(e, (OddPow, AbsPow)):
        fb = compile_interval(e.args[0], var)
        r = float(e.args[1])
        return (lambda a: ioddpow(fb(a), r)) if isinstance(e, OddPow) else (lambda a: iabspow(fb(a), r))
    if e.func in _UNARY:
        f = compile_interval(e.args[0], var)
        g = _UNARY[e.func][0]
        return lambda a: g(f(a))
    raise Unsupported(f"no interval rule for {e.func}")


def compile_point(expr: sp.Expr, var: sp.Symbol = T) -> PtFn:
    """A plain float evaluation of ``expr`` (no eval of generated text)."""
    e = sp.sympify(expr)
    if e.is_number:
        v = float(e)
        return lambda x: v
    if e == var:
        return lambda x: x
    if e.is_Add:
        fs = [compile_point(x, var) for x in e.args]
        return lambda x: math.fsum(f(x) for f in fs)
    if e.is_Mul:
        fs = [compile_point(x, var) for x in e.args]

        def mul(x: float) -> float:
            acc = 1.0
            for f in fs:
                acc *= f(x)
            return acc
        return mul
    if e.is_Pow:
        fb, fe = compile_point(e.args[0], var), compile_point(e.args[1], var)
        return lambda x: _safe_pow(fb(x), fe(x))
    if isinstance(e, OddPow):
        fb, r = compile_point(e.args[0], var), float(e.args[1])
        return lambda x: math.copysign(_safe_pow(abs(fb(x)), r), fb(x))
    if isinstance(e, AbsPow):
        fb, r = compile_point(e.args[0], var), float(e.args[1])
        return lambda x: _safe_pow(abs(fb(x)), r)
    if e.func in _UNARY:
        f, g = compile_point(e.args[0], var), _UNARY[e.func][1]
        return lambda x: _apply(g, f(x))
    raise Unsupported(f"no evaluation rule for {e.func}")


@dataclass(frozen=True)
class Positivity:
    """Outcome of proving f(t) > 0 on [a, b]."""

    status: str  # "proven", "violated", "inconclusive"
    a: float
    b: float
    worst_t: float  # where the smallest sampled value was found
    worst_value: float  # smallest sampled value (an upper bound on the minimum)
    lower_bound: float  # proven lower bound on the minimum (valid when status == "proven")
    cells: int


def prove_positive(expr: sp.Expr, a: float, b: float, var: sp.Symbol = T,
                   max_cells: int = 200_000, min_width: float = 1e-12) -> Positivity:
    """Branch-and-bound on ``expr > 0`` over [a, b] with mean-value interval bounds."""
    natural = compile_interval(expr, var)
    point = compile_point(expr, var)
    try:
        slope = compile_interval(sp.diff(expr, var), var)
    except Unsupported:
        slope = None

    def bound(lo: float, hi: float) -> float:
        box = Iv(lo, hi)
        nb = natural(box).lo
        if slope is None:
            return nb
        c = 0.5 * (lo + hi)
        fc = natural(Iv(c, c))
        mv = iadd(fc, imul(slope(box), Iv(lo - c, hi - c))).lo
        return max(nb, mv)

    worst_t, worst_v = a, INF
    for t0 in (a, b, 0.5 * (a + b)):
        v = point(t0)
        if math.isnan(v) or v < worst_v:
            worst_t, worst_v = t0, v
    if not worst_v > 0:
        return Positivity("violated", a, b, worst_t, worst_v, -INF, 0)
    stack = [(a, b)]
    lower = INF
    cells = 0
    undecided = False
    while stack:
        lo, hi = stack.pop()
        cells += 1
        lb = bound(lo, hi)
        if lb > 0:
            lower = min(lower, lb)
            continue
        mid = 0.5 * (lo + hi)
        v = point(mid)
        if math.isnan(v) or v <= 0:
            return Positivity("violated", a, b, mid, v, -INF, cells)
        if v < worst_v:
            worst_t, worst_v = mid, v
        if hi - lo < min_width * max(1.0, abs(mid)) or cells > max_cells:
            undecided = True
            continue
        stack.append((mid, hi))
        stack.append((lo, mid))
    if undecided:
        return Positivity("inconclusive", a, b, worst_t, worst_v, -INF, cells)
    return Positivity("proven", a, b, worst_t, worst_v, lower, cells)

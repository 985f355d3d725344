"""Interval arithmetic on floats, rounded outward through Arb, for the enclosures of ``spec.enclosures``.

Every elementary operation is evaluated by Arb (python-flint ``arb``, rigorous ball arithmetic) at
the interval's endpoints, and the result is rounded outward to the float endpoints of an ``Iv``.
What is written here is which endpoints and critical points an operation needs (monotone
functions: the two ends; sin/cos: the ends and any crest or trough inside, located with Arb's pi;
tan: no pole inside) and the domains (log, sqrt and fractional powers of numbers that may be <= 0
or < 0, asin/acos outside [-1, 1], division by an interval holding 0 are *undefined*: ``Undefined``
is raised, never a guess). Exact exponents stay exact (an Arb root of order q, then an integer
power). Kept apart from the compiling of expressions so each operation can be read on its own.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

from flint import arb, fmpq

INF = math.inf
DBL_MAX = sys.float_info.max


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

def down(x: arb) -> float:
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


def up(x: arb) -> float:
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


def hull(*balls: arb) -> Iv:
    """The hull of some Arb balls as an Iv."""
    return Iv(min(down(b) for b in balls), max(up(b) for b in balls))


def const(value: arb) -> Iv:
    return hull(value)


# ---------------------------------------------------------------- operations

def iadd(a: Iv, b: Iv) -> Iv:
    lo = -INF if a.lo == -INF or b.lo == -INF else down(arb(a.lo) + arb(b.lo))
    hi = INF if a.hi == INF or b.hi == INF else up(arb(a.hi) + arb(b.hi))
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
        return Iv(down(_mul_end(a.lo, b.lo)), up(_mul_end(a.hi, b.hi)))
    if a.hi <= 0 and b.hi <= 0:
        return Iv(down(_mul_end(a.hi, b.hi)), up(_mul_end(a.lo, b.lo)))
    if a.lo >= 0 and b.hi <= 0:
        return Iv(down(_mul_end(a.hi, b.lo)), up(_mul_end(a.lo, b.hi)))
    if a.hi <= 0 and b.lo >= 0:
        return Iv(down(_mul_end(a.lo, b.hi)), up(_mul_end(a.hi, b.lo)))
    return hull(*(_mul_end(x, y) for x in (a.lo, a.hi) for y in (b.lo, b.hi)))


def iinv(a: Iv) -> Iv:
    if a.lo <= 0.0 <= a.hi:
        raise Undefined("division by zero (a pole)")
    return hull(1 / arb(a.hi), 1 / arb(a.lo))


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
        return hull(lo, hi)
    if a.hi <= 0:
        return hull(lo, hi)
    return Iv(0.0, max(up(lo), up(hi)))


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
    return hull(_root_end(a.lo, r), _root_end(a.hi, r))


def ioddpow(a: Iv, r: fmpq) -> Iv:
    """sign(x)|x|^r: increasing in x for r > 0; for r < 0 decreasing on each side of its pole at 0."""
    if r == 0:
        raise Unsupported("oddpow with exponent 0")
    if r < 0 and a.lo <= 0.0 <= a.hi:
        raise Undefined("a negative odd power of 0 (a pole)")

    def end(x: float) -> arb:
        return _root_end(x, r) if x >= 0 else -_root_end(-x, r)

    return hull(end(a.lo), end(a.hi))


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
    return hull(_root_end(m.lo, r), _root_end(m.hi, r)) if r > 0 else hull(_root_end(m.hi, r), _root_end(m.lo, r))


def fold_terms(fs: list[Callable], add: bool) -> Callable:
    """The enclosure of a sum (``add``) or a product of the terms' enclosures ``fs``, each called
    with the same argument (a time interval, or a box of intervals): one fold for every compiler."""
    op = iadd if add else imul

    def fold(arg: object) -> Iv:
        acc = fs[0](arg)
        for f in fs[1:]:
            acc = op(acc, f(arg))
        return acc
    return fold


def monotone(f: Callable[[arb], arb], a: Iv, increasing: bool = True) -> Iv:
    lo, hi = f(arb(a.lo)), f(arb(a.hi))
    return hull(lo, hi) if increasing else hull(hi, lo)


def iexp(a: Iv) -> Iv:
    return monotone(arb.exp, a)


def ilog(a: Iv) -> Iv:
    if not a.lo > 0:
        raise Undefined("log of a number <= 0")
    return monotone(arb.log, a)


def _contains_point(a: Iv, offset: arb, period: arb) -> bool:
    """Whether [a.lo, a.hi] may contain offset + k*period for an integer k (may: errs to True)."""
    kl = ((arb(a.lo) - offset) / period).lower().ceil()
    ku = ((arb(a.hi) - offset) / period).upper().floor()
    return bool(kl <= ku)


def _trig(a: Iv, f: Callable[[arb], arb], crest: arb, trough: arb) -> Iv:
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or a.hi - a.lo >= 6.3:
        return Iv(-1.0, 1.0)
    two_pi = 2 * arb.pi()
    r = hull(f(arb(a.lo)), f(arb(a.hi)))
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
    return monotone(arb.tan, a)


def icot(a: Iv) -> Iv:
    """cot: poles at k pi, decreasing between them (sympy writes tan(pi/2 - x) as cot(x))."""
    if not (math.isfinite(a.lo) and math.isfinite(a.hi)) or _contains_point(a, arb(0), arb.pi()):
        raise Undefined("cot at a pole (k pi)")
    return monotone(arb.cot, a, increasing=False)


def _unit(a: Iv, name: str) -> None:
    if a.lo < -1.0 or a.hi > 1.0:
        raise Undefined(f"{name} of a number outside [-1, 1]")


def iasin(a: Iv) -> Iv:
    _unit(a, "asin")
    return monotone(arb.asin, a)


def iacos(a: Iv) -> Iv:
    _unit(a, "acos")
    return monotone(arb.acos, a, increasing=False)


def icosh(a: Iv) -> Iv:
    return monotone(arb.cosh, iabs(a))


def isign(a: Iv) -> Iv:
    return Iv(-1.0 if a.lo < 0 else (0.0 if a.lo == 0 else 1.0), 1.0 if a.hi > 0 else (0.0 if a.hi == 0 else -1.0))

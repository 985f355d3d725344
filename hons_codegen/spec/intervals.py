"""Proving f(t) > 0 over a whole horizon by branch-and-bound, so a check cannot miss a crossing.

A grid can step over a short dip of H(t) - L(t) below zero. Here f is bounded over whole
intervals (the Arb enclosures of ``spec.enclosures``, natural and mean-value), and a
branch-and-bound either proves f > 0 on [a, b], finds the first point where f <= 0 (or where f is
undefined), or says it could not decide within its budget.

This module is also the public face of the interval code: the names callers use (``Iv``,
``compile_interval``, ``compile_point``, ``enclose``, the operations, the errors) are importable
from here as before; they live in ``spec.interval_arithmetic`` and ``spec.enclosures``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp
from flint import arb

from hons_codegen.budget import checkpoint
from hons_codegen.spec.enclosures import (
    PREC,
    ArbPrecision,
    IvFn,
    PtFn,
    compile_interval,
    compile_point,
    compile_raising,
    enclose,
    undefined_constant,
)
from hons_codegen.spec.expressions import T
from hons_codegen.spec.interval_arithmetic import (
    DBL_MAX,
    INF,
    WHOLE,
    Iv,
    Undefined,
    Unsupported,
    const,
    down,
    fold_terms,
    iabs,
    iabspow,
    iacos,
    iadd,
    iasin,
    icos,
    icosh,
    icot,
    iexp,
    iinv,
    ilog,
    imul,
    ineg,
    ioddpow,
    ipow_int,
    ipow_rational,
    isign,
    isin,
    itan,
    up,
)

__all__ = [
    "DBL_MAX", "INF", "PREC", "WHOLE", "Iv", "IvFn", "Positivity", "PtFn", "Undefined", "Unsupported",
    "compile_interval", "compile_point", "const", "enclose", "fold_terms", "iabs", "iabspow", "iacos", "iadd",
    "iasin", "icos",
    "icosh", "icot", "iexp", "iinv", "ilog", "imul", "ineg", "ioddpow", "ipow_int", "ipow_rational", "isign", "isin",
    "itan", "prove_positive", "prove_positive_fn", "undefined_constant",
]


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
    cell: tuple[float, float] | None = None  # violated: the cell whose point worst_t was found bad


def prove_positive(expr: sp.Expr, a: float, b: float, var: sp.Symbol = T,
                   max_cells: int = 200_000, min_width: float = 1e-12, mean_value: bool = True) -> Positivity:
    """Branch-and-bound on ``expr > 0`` over [a, b] with natural and mean-value interval bounds.

    Cells are searched left to right; a point found with f <= 0 (or undefined) ends the search
    to its right, and the cells to its left are refined, so the reported point is the first
    crossing to within the cell resolution, not a grid point. Raises ``Unsupported`` for an
    expression no rule covers; ``budget.BudgetExceeded`` propagates from ``checkpoint``.
    """
    with ArbPrecision():
        natural = compile_raising(expr, var)
        slope = _LazySlope(expr, var) if mean_value else None
        try:
            return _bnb(natural, slope, float(a), float(b), max_cells, min_width)
        except (OverflowError, ZeroDivisionError) as exc:  # flint on extreme operands (arb.root of degree 1e20)
            raise Unsupported(f"an interval operation overflowed ({exc})") from None


class _LazySlope:
    """The enclosure of df/dt, differentiated and compiled on its first use: most conditions are
    proven by the natural enclosure of their first cell, and sympy's derivative costs more than
    that proof. An f whose derivative no rule covers has no mean-value bound (``fn`` None)."""

    def __init__(self, expr: sp.Expr, var: sp.Symbol) -> None:
        self.expr, self.var, self.done = expr, var, False
        self.fn: IvFn | None = None

    def __call__(self, box: Iv) -> Iv | None:
        if not self.done:
            self.done = True
            try:
                self.fn = compile_raising(sp.diff(self.expr, self.var), self.var)
            except (Unsupported, TypeError, ValueError, OverflowError):
                self.fn = None
        return None if self.fn is None else self.fn(box)


def prove_positive_fn(natural: IvFn, a: float, b: float, max_cells: int = 200_000,
                      min_width: float = 1e-12) -> Positivity:
    """The same branch-and-bound on a function given as its own enclosure (``natural``: an interval
    of t to an ``Iv`` of f there, raising ``Undefined`` where f may be undefined), for an f that is
    not one sympy expression (``spec.text_proof``: the text as written against sympy's form)."""
    return _bnb(natural, None, float(a), float(b), max_cells, min_width)


def _bnb(natural: IvFn, slope: _LazySlope | None, a: float, b: float, max_cells: int, min_width: float) -> Positivity:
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
            ds = slope(box)
            if ds is None:
                return nb
            mv = iadd(fc, imul(ds, Iv(down(arb(lo) - arb(c)), up(arb(hi) - arb(c))))).lo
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
    bad: tuple[float, float, str | None, float, float] | None = None
    undecided_why: str | None = None
    undecided_t: float | None = None
    for t0 in (a, b):
        kind, v, why = point(t0)
        if kind == "bad":
            if t0 == a:
                return Positivity("violated", a, b, a, v, -INF, 0, why, cell=(a, a))
            bad = (t0, v, why, t0, t0)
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
            bad = (mid, v, why, lo, hi)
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
        return Positivity("violated", a, b, bad[0], bad[1], -INF, cells, bad[2], cell=(bad[3], bad[4]))
    if undecided_why is not None:
        return Positivity("inconclusive", a, b, worst_t, worst_v, -INF, cells, reason=undecided_why,
                          undecided_t=undecided_t)
    return Positivity("proven", a, b, worst_t, worst_v, lower, cells)

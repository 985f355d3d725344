"""The proof of one node of the plant's f or g over a box of its variables (``spec.plant_proof``):
``text_proof``'s Taylor-model branch-and-bound in k variables.

On a cell c ± r both readings are Taylor models (``spec.multiseries``; Arb's own series for k = 1):
the coefficients of order < N at the point c, those of order N over the whole cell, which enclose
∂^α(T − F)(ξ)/α! for every ξ there (the multivariate Lagrange remainder), so
|T − F| ≤ Σ_{|α|<N} |d_α(c)|·r^α + Σ_{|α|=N} |d_α(cell)|·r^α on the cell. A cell that does not prove
is split at its widest side. Before that, for k ≥ 2, a grid of points is searched (cheap, and a
difference is usually found there at once); the grid proves nothing, the cells do.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp
from flint import arb, arb_series, ctx

from hons_codegen.budget import checkpoint
from hons_codegen.spec.multiseries import MSeries
from hons_codegen.spec.text_proof import PREC, TOL
from hons_codegen.spec.text_series import Kink, NoSeries, coef, form_series, source_series

ORDER = {1: 40, 2: 12, 3: 8, 4: 6}  # Taylor order by the number of variables; 5 past 4
MAX_CELLS = 2_000  # cells one node of one variable may take; past that it is refused as unproven
MAX_CELLS_K = 64  # for k >= 2: a cell costs 10-100 ms there, so a node that needs more is refused quickly
GRID_POINTS = 1024  # points of the search before the cells, for k >= 2

Box = list[tuple[float, float]]


@dataclass(frozen=True)
class Outcome:
    status: str  # "proven", "violated", "inconclusive"
    point: tuple[float, ...] = ()
    reason: str = ""
    cells: int = 0


class _Node:
    """tol − |text − form| on cells of the box of ``names`` (parameters fixed at ``consts``)."""

    def __init__(self, node: ast.AST, form: sp.Expr, names: list[str], symbols: dict[str, sp.Symbol],
                 consts: dict[str, arb], real: str, inner: tuple[str, sp.Expr] | None = None) -> None:
        self.node, self.form, self.names, self.inner = node, form, names, inner
        self.syms = [symbols[nm] for nm in names]
        self.psyms = {symbols[nm]: v for nm, v in consts.items() if nm in symbols}
        self.consts = consts
        self.rel, self.abs = TOL[real]

    def _env(self, make: Callable[[int, arb], object], const: Callable[[arb], object]):
        src = {nm: make(i, c) for i, (nm, c) in enumerate(self._c)}
        src.update({nm: const(v) for nm, v in self.consts.items()})
        frm = {s: src[nm] for s, nm in zip(self.syms, self.names, strict=True)}
        frm.update({s: const(v) for s, v in self.psyms.items()})
        if self.inner is not None:  # the text's name is an inner form H(U) of the variable (spec.plant_reduce)
            name, h = self.inner
            src[name] = form_series(h, None, None, self._n, frm)
        return src, frm

    def readings(self, at: list[arb], n: int) -> tuple[object, object]:
        """Both readings' series of length n with each variable's constant term ``at``."""
        k = len(at)
        self._c, self._n = list(zip(self.names, at, strict=True)), n
        if n == 1 or k == 1:
            def make(i: int, c: arb):
                return arb_series([c, 1], prec=n) if n > 1 else arb_series([c], prec=1)
            src, frm = self._env(make, lambda v: arb_series([v], prec=n))
        else:
            src, frm = self._env(lambda i, c: MSeries.var(i, c, k, n), lambda v: MSeries.const(v, k, n))
        return source_series(self.node, None, n, src), form_series(self.form, None, None, n, frm)

    def point(self, x: list[float]) -> tuple[arb, arb]:
        old = ctx.prec
        ctx.prec = PREC
        try:
            s, f = self.readings([arb(v) for v in x], 1)
            return coef(s, 0), coef(f, 0)
        finally:
            ctx.prec = old

    def far_apart(self, x: list[float]) -> bool:
        s, f = self.point(x)
        return bool(abs(s - f) - (self.rel * abs(f) + self.abs) > 0)

    def proves(self, cell: Box) -> bool:
        c = [(arb(a) + arb(b)) / 2 for a, b in cell]
        r = [((arb(b) - arb(a)) / 2).upper() for a, b in cell]
        whole = [ci + arb(0, ri) for ci, ri in zip(c, r, strict=True)]
        orders = (ORDER.get(len(cell), 5), 1)
        for n in orders:
            try:
                bound, f_range = self._bound(c, whole, r, n)
            except NoSeries:  # a kink, a pole or a domain's edge: a shorter model, or a split
                continue
            if bound.is_finite() and bool(self.rel * _low_abs(f_range) + self.abs - bound > 0):
                return True
        return False

    def _bound(self, c: list[arb], whole: list[arb], r: list[arb], n: int) -> tuple[arb, arb]:
        sx, fx = self.readings(whole, n)
        if n == 1:
            return abs(coef(sx, 0) - coef(fx, 0)).upper(), coef(fx, 0)
        sc, fc = self.readings(c, n - 1)
        total = arb(0)
        for alpha, v in _diff_terms(sc, fc):
            total += abs(v) * _mono(r, alpha)
        for alpha, v in _diff_terms(sx, fx):
            if sum(alpha) == n - 1:
                total += abs(v) * _mono(r, alpha)
        if not total.is_finite():
            raise Kink("the model's bound is not finite")
        return total.upper(), coef(fx, 0)


def _terms(x: object) -> dict[tuple[int, ...], arb]:
    if isinstance(x, MSeries):
        return dict(x.terms())
    return {(j,): c for j, c in enumerate(x.coeffs())}  # type: ignore[attr-defined]


def _diff_terms(a: object, b: object):
    ta, tb = _terms(a), _terms(b)
    for alpha in set(ta) | set(tb):
        yield alpha, ta.get(alpha, arb(0)) - tb.get(alpha, arb(0))


def _mono(r: list[arb], alpha: tuple[int, ...]) -> arb:
    out = arb(1)
    for ri, e in zip(r, alpha, strict=True):
        if e:
            out *= ri ** e
    return out


def _low_abs(x: arb) -> arb:
    return arb(0) if 0 in x else abs(x).lower()


def prove_node(prover: _Node, box: Box) -> Outcome:
    """Branch-and-bound over the box: every cell proven, or a point found too far apart."""
    old = ctx.prec
    ctx.prec = PREC
    try:
        return _bnb(prover, box)
    finally:
        ctx.prec = old


def _bnb(prover: _Node, box: Box) -> Outcome:
    if not all(math.isfinite(a) and math.isfinite(b) for a, b in box):
        return Outcome("inconclusive", reason="the box of a state it uses is not finite")
    if not box:  # no state or t: a constant, given the parameters
        try:
            if prover.far_apart([]):
                return Outcome("violated", ())
            s, f = prover.point([])
        except NoSeries as exc:
            return Outcome("inconclusive", (), f"a reading is undefined or not decidable ({exc})")
        ok = bool(prover.rel * _low_abs(f) + prover.abs - abs(s - f) > 0)
        return Outcome("proven" if ok else "inconclusive", (), "" if ok else "the two readings are not decided")
    if len(box) > 1:
        found = _search(prover, box)
        if found is not None:
            return found
    stack = [list(box)]
    cells = 0
    while stack:
        checkpoint()
        cell = stack.pop()
        cells += 1
        mid = [0.5 * (a + b) for a, b in cell]
        try:
            if prover.far_apart(mid):
                return Outcome("violated", tuple(mid), cells=cells)
        except NoSeries as exc:
            return Outcome("inconclusive", tuple(mid), f"a reading is undefined or not decidable there ({exc})",
                           cells)
        if prover.proves(cell):
            continue
        budget = MAX_CELLS if len(box) == 1 else MAX_CELLS_K
        if cells >= budget:
            return Outcome("inconclusive", tuple(mid), f"the cell budget ({budget}) ran out", cells)
        j = max(range(len(cell)), key=lambda i: cell[i][1] - cell[i][0])
        a, b = cell[j]
        m = 0.5 * (a + b)
        if not a < m < b:
            return Outcome("inconclusive", tuple(mid), "cells at float resolution", cells)
        stack.append(cell[:j] + [(m, b)] + cell[j + 1:])
        stack.append(cell[:j] + [(a, m)] + cell[j + 1:])
    return Outcome("proven", cells=cells)


def _search(prover: _Node, box: Box) -> Outcome | None:
    """A difference at the centres of a grid of about ``GRID_POINTS`` cells (found, or None: no proof)."""
    import itertools

    m = max(1, int(GRID_POINTS ** (1 / len(box))))
    axes = [[a + (b - a) * (j + 0.5) / m for j in range(m)] for a, b in box]
    for x in itertools.product(*axes):
        checkpoint()
        try:
            if prover.far_apart(list(x)):
                return Outcome("violated", tuple(x), cells=0)
        except NoSeries:
            continue  # the cells judge it
    return None

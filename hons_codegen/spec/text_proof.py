"""The text as written against sympy's reading of it, over a whole time window: a proof, not samples.

``spec.source_check`` compares each constant part of an expression with sympy's form when the text
is parsed. A part with t in it (``tanh(16 + 0*t)``, which sympy reads as ``tanh(16)`` and then
misevaluates above it) can only be compared over time, and at sample times a difference between
them is missed. Here, for every expression of t alone (y_d, the bounds, the disturbance), once the
loader knows its window, the difference d(t) = text(t) − form(t) is bounded on t-intervals by the
branch-and-bound of ``spec.intervals`` (``prove_positive_fn``): on each interval [c − r, c + r], by a
Taylor model of order ``ORDER`` (d's coefficients at c, tight at ``PREC`` bits, and the Lagrange
remainder from the series over the whole interval, ``spec.text_series``), or where the expression
has a kink there, to first order (its Clarke slope), or by plain enclosures. The margin proven is

    TOL(real) = rel·|form(t)| + abs,   double: 2^-50·|form| + 2^-64,   float: 2^-21·|form| + 2^-30

(2^-50 is 4 units in the last place of double at the value's magnitude; 1/256 of the least gap
``spec.conditions`` proves, so what is proven about sympy's form with that gap holds for the text).
Either every interval proves |d| <= TOL, or a point is found where the text's and the form's
enclosures lie further apart than TOL: the field is refused with the time interval. If the
proof cannot finish (cells at float resolution, the cell budget or the loader's budget), the spec
is refused saying so: the difference is never taken as proven.
"""

from __future__ import annotations

import ast
from collections.abc import Callable

import sympy as sp
from flint import arb, ctx

from hons_codegen.budget import BudgetExceeded
from hons_codegen.spec.expressions import T
from hons_codegen.spec.interval_arithmetic import INF, Iv, Undefined, down, up
from hons_codegen.spec.intervals import prove_positive_fn
from hons_codegen.spec.text_series import Kink, NoSeries, coef, form_series, source_series

ORDER = 40  # Taylor order of the difference on an interval
PREC = 128  # bits of the Arb evaluations (a coefficient at a point is exact to far below TOL)
MAX_CELLS = 10_000  # intervals one expression may take; past that the proof is refused as unfinished
TOL = {"double": (arb(2) ** -50, arb(2) ** -64), "float": (arb(2) ** -21, arb(2) ** -30)}

Add = Callable[[tuple, str], None]


def _ball(lo: float, hi: float) -> tuple[arb, arb]:
    a, b = arb(lo), arb(hi)
    c = (a + b) / 2
    return c, (b - a) / 2


class _Margin:
    """tol(t) − |text(t) − form(t)| enclosed on an interval: what the branch-and-bound proves > 0."""

    def __init__(self, tree: ast.AST, form: sp.Expr, real: str) -> None:
        self.tree, self.form = tree, form
        self.rel, self.abs = TOL[real]

    def __call__(self, box: Iv) -> Iv:
        old = ctx.prec
        ctx.prec = PREC
        try:
            return self._margin(box.lo, box.hi)
        finally:
            ctx.prec = old

    def _tol(self, f: arb) -> arb:
        return self.rel * abs(f) + self.abs

    def _margin(self, lo: float, hi: float) -> Iv:
        if lo == hi:  # a point: both readings at PREC bits
            t0 = arb(lo)
            try:
                s, f = coef(source_series(self.tree, t0, 1), 0), coef(form_series(self.form, T, t0, 1), 0)
            except NoSeries as exc:
                raise Undefined(f"one reading is undefined or not decidable at this point ({exc})") from None
            m = self._tol(f) - abs(s - f)
            return Iv(down(m), up(m))
        c, r = _ball(lo, hi)
        whole = c + arb(0, r.upper())
        for n in (ORDER, 2, 1):
            try:
                bound, f_range = self._bound(c, whole, r, n)
            except Kink:
                continue  # a shorter model may hold across the kink
            except NoSeries:
                break  # a pole or a domain's edge in the interval: no model holds, split it
            if not bound.is_finite():
                continue
            m = self.rel * _low_abs(f_range) + self.abs - bound
            return Iv(down(m), INF)
        return Iv(-INF, INF)

    def _bound(self, c: arb, whole: arb, r: arb, n: int) -> tuple[arb, arb]:
        """An upper bound of |d| over c ± r from the order-n model, and the form's range there."""
        sx, fx = source_series(self.tree, whole, n), form_series(self.form, T, whole, n)
        if n == 1:
            return abs(coef(sx, 0) - coef(fx, 0)).upper(), coef(fx, 0)
        sc, fc = source_series(self.tree, c, n - 1), form_series(self.form, T, c, n - 1)
        total = arb(0)
        rk = arb(1)
        for k in range(n - 1):
            total += abs(coef(sc, k) - coef(fc, k)) * rk
            rk *= r
        total += abs(coef(sx, n - 1) - coef(fx, n - 1)) * rk
        if not total.is_finite():
            raise Kink("the model's bound is not finite")
        return total.upper(), coef(fx, 0)


def _low_abs(x: arb) -> arb:
    """A lower bound of |x| over the ball (0 if the ball holds 0)."""
    if 0 in x:
        return arb(0)
    return abs(x).lower()


def prove_text(tree: ast.AST, form: sp.Expr, window: tuple[float, float], real: str):
    """The branch-and-bound's ``Positivity`` of tol − |text − form| over ``window``."""
    return prove_positive_fn(_Margin(tree, form, real), window[0], window[1], max_cells=MAX_CELLS, min_width=0.0)


def check_text(items: list[tuple[tuple, str, sp.Expr, tuple[float, float]]], real: str, add: Add) -> None:
    """Prove each (path, text, form, window): the form agrees with the text over the window."""
    from hons_codegen.spec.yaml_source import field_name

    for path, text, form, window in items:
        if not window[1] >= window[0]:
            continue
        tree = ast.parse(text.strip(), mode="eval").body
        if not any(isinstance(nd, ast.Name) and nd.id == "t" for nd in ast.walk(tree)):
            continue  # no t as written: every part is constant, and source_check compared each
        try:
            res = prove_text(tree, form, window, real)
        except BudgetExceeded:
            raise BudgetExceeded(f"proving that sympy's reading of {field_name(path)} is the text as written "
                                 f"on t in [{window[0]:g}, {window[1]:g}]") from None
        if res.status == "proven":
            continue
        clip = text if len(text) <= 120 else text[:120] + "..."
        if res.status == "violated":
            a, b = res.cell if res.cell is not None else (res.worst_t, res.worst_t)
            part = _part(text.strip(), tree, res.worst_t, real)
            add(path, f"sympy reads {clip!r} as {_clip(sp.sstr(form))}, which differs from the text as written "
                      f"on t in [{a:.17g}, {b:.17g}]: at t = {res.worst_t:.17g} {_values(tree, form, res.worst_t)}"
                      f" (more than {real}'s tolerance of 4 units in the last place){part}; the proofs would be "
                      "about another expression, so write it another way")
        else:
            add(path, f"could not prove that sympy's reading of {clip!r} is the text as written on t in "
                      f"[{window[0]:g}, {window[1]:g}]: the proof's budget ran out ({res.reason}, near t = "
                      f"{res.undecided_t if res.undecided_t is not None else res.worst_t:.6g}); write it more simply "
                      "or shorten the horizon")
            return  # the spec is refused: the other expressions need not spend the same budget


def _part(text: str, tree: ast.AST, t: float, real: str) -> str:
    """The innermost part as written whose own reading by sympy differs from it at t (re-read)."""
    from hons_codegen.spec.expressions import _Builder

    builder = _Builder({"t": T})
    builder.build(tree, 0)
    rel, floor = TOL[real]
    old = ctx.prec
    ctx.prec = PREC
    try:
        for node in reversed(list(ast.walk(tree))):  # the innermost first
            form = builder.built.get(id(node))
            if form is None or node is tree:
                continue
            try:
                s, f = coef(source_series(node, arb(t), 1), 0), coef(form_series(form, T, arb(t), 1), 0)
            except NoSeries:
                continue
            if abs(s - f) > rel * abs(f) + floor:
                seg = ast.get_source_segment(text, node) or ast.unparse(node)
                return (f"; the part that differs is {seg!r}, which sympy reads as {_clip(sp.sstr(form))}: "
                        f"{float(s.mid()):.6g} as written, {float(f.mid()):.6g} as read")
    finally:
        ctx.prec = old
    return ""


def _clip(text: str) -> str:
    return repr(text if len(text) <= 120 else text[:120] + "...")


def _values(tree: ast.AST, form: sp.Expr, t: float) -> str:
    old = ctx.prec
    ctx.prec = PREC
    try:
        s, f = coef(source_series(tree, arb(t), 1), 0), coef(form_series(form, T, arb(t), 1), 0)
        return (f"the text is {float(s.mid()):.17g} and sympy's reading {float(f.mid()):.17g} (they differ by "
                f"{float(abs(s - f).mid()):.3g})")
    except NoSeries:
        return "one reading is undefined"
    finally:
        ctx.prec = old

"""The sign of a function of (t, x) on a constraint set {L(t) < x < H(t)}, proved or located.

The set is parametrised by s in (0, 1): x = L + s W with W = H - L (x in (L, L + R) for a lower
bound only, (H - R, H) for an upper one, (-R, R) without bounds, R = ``SPAN``). A rational function
of x is split into its numerator and denominator factors; the factors whose sign is known on the
set (s, 1 - s, W) are set aside, and each other factor is bounded on cells of (t, s) by interval
arithmetic: L(t) and W(t) are enclosed rigorously by ``spec.intervals.compile_interval`` (Arb),
the algebraic rest by the same module's operations. A cell whose enclosure keeps one sign is
proved; a cell centre with the other sign, or a zero, is a located counterexample (t, x); a cell
budget left over makes the answer inconclusive, and then the numeric sampling decides what is
reported, as numeric. Piecewise functions ((28)-(30)) are analysed branch by branch on the part of
the set where each branch holds. See docs/mappings.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from hons_codegen.derive.mappings.base import H, L, X
from hons_codegen.spec.intervals import (
    Iv,
    compile_interval,
    compile_point,
    fold_terms,
    iabs,
    iinv,
    ipow_int,
)
from hons_codegen.spec.model import Piece

S, W = sp.Symbol("s_set", positive=True), sp.Symbol("W_set", positive=True)
SPAN = 100.0  # extent of the checked part of an unbounded side
_R = sp.Integer(int(SPAN))
WHOLE = Iv(-math.inf, math.inf)
BoxFn = Callable[[dict], Iv]


class NoRule(ValueError):
    """No interval rule here (the numeric sampling answers instead)."""


def _const(v: float) -> Iv:
    return Iv(math.nextafter(v, -math.inf), math.nextafter(v, math.inf))


def _inv(b: Iv) -> Iv:
    """1/b; where b only touches 0 at an end (a factor like s W on a cell at the set's edge, which
    the open set excludes) the enclosure is one-sided and unbounded, not the whole line."""
    if b.lo > 0 or b.hi < 0:
        return iinv(b)
    if b.lo == 0 and b.hi > 0:
        return Iv(math.nextafter(1 / b.hi, -math.inf) if math.isfinite(b.hi) else 0.0, math.inf)
    if b.hi == 0 and b.lo < 0:
        return Iv(-math.inf, math.nextafter(1 / b.lo, math.inf) if math.isfinite(b.lo) else 0.0)
    return WHOLE


def compile_box(e: sp.Expr) -> BoxFn:
    """An enclosure of a rational expression (integer powers, |.|) over a box {symbol: Iv}."""
    if e.is_Symbol:
        return lambda env: env[e]
    if e.is_Rational:
        c = _const(float(e)) if not e.is_Integer else Iv(float(e), float(e))
        return lambda env: c
    if e.is_Add or e.is_Mul:
        return fold_terms([compile_box(a) for a in e.args], e.is_Add)
    if e.is_Pow and e.exp.is_Integer:
        fb, n = compile_box(e.base), int(e.exp)

        def power(env: dict) -> Iv:
            b = fb(env)
            try:
                return ipow_int(b, n) if n > 0 else ipow_int(_inv(b), -n)
            except ArithmeticError:
                return WHOLE
        return power
    if isinstance(e, sp.Abs):
        fa = compile_box(e.args[0])
        return lambda env: iabs(fa(env))
    raise NoRule(f"no interval rule for {e.func}")


@dataclass(frozen=True)
class Param:
    """How x, L, H of a generic expression are written on the set, and the functions of t it needs."""

    kind: str
    subs: dict  # X, L, H -> expressions in S and the t-symbols
    tfuncs: dict  # t-symbol -> expression in t
    linear: dict  # x - L, H - x, H - L -> their factored forms (so a cell keeps their sign)

    def apply(self, e: sp.Expr) -> sp.Expr:
        return e.subs(self.linear).subs(self.subs, simultaneous=True)


def parametrise(piece: Piece) -> Param:
    kind = piece.kind
    if kind == "two-sided":
        return Param(kind, {X: L + S * W, H: L + W}, {L: piece.lower, W: piece.upper - piece.lower},
                     {H - X: W * (1 - S), X - L: S * W, H - L: W})
    if kind == "lower":
        return Param(kind, {X: L + S * _R}, {L: piece.lower}, {X - L: S * _R})
    if kind == "upper":
        return Param(kind, {X: H - S * _R}, {H: piece.upper}, {H - X: S * _R})
    return Param(kind, {X: _R * (2 * S - 1)}, {}, {})


def x_at(p: Param, t: float, s: float) -> float:
    env = {sym: compile_point(f)(t) for sym, f in p.tfuncs.items()}
    return float(p.subs[X].subs({S: s, **env}))


@dataclass(frozen=True)
class Sign:
    """The sign of a function on the set: proved (+1/-1), or where it is 0 or changes sign."""

    status: str  # "proven", "changes", "zero", "inconclusive", "undefined"
    sign: int  # the sign at the reference point (the centre of the set at mid-window)
    where: tuple[float, float] | None = None  # (t, x) of a zero / the other sign
    other: tuple[float, float] | None = None  # (t, x) with the reference sign at the same t
    cells: int = 0
    method: str = "interval"  # "interval" or "numeric"
    note: str = ""


_KNOWN = {S: 1, W: 1}


def _known_sign(f: sp.Expr) -> int | None:
    if f.is_number:
        return 1 if f > 0 else (-1 if f < 0 else 0)
    if f in _KNOWN:
        return _KNOWN[f]
    if f.is_Pow and f.exp.is_Integer and _known_sign(f.base) is not None:
        return _known_sign(f.base) ** int(f.exp)
    if sp.expand(f - (1 - S)) == 0:
        return 1
    if sp.expand(f - (S - 1)) == 0:
        return -1
    return None


def factors(e: sp.Expr, denominator: bool) -> list[sp.Expr]:
    """The distinct irreducible factors of e's numerator (or denominator) whose sign is not known."""
    num, den = sp.fraction(sp.factor(sp.together(e)))
    _c, facs = sp.factor_list(sp.expand(den if denominator else num))
    return [f for f, _m in facs if _known_sign(f) is None]


class _Cells:
    """Enclosures of the t-functions per t-cell (cached) and their values at points."""

    def __init__(self, tfuncs: dict) -> None:
        self.iv = {sym: compile_interval(f) for sym, f in tfuncs.items()}
        self.pt = {sym: compile_point(f) for sym, f in tfuncs.items()}
        self.cache: dict[tuple[float, float], dict] = {}

    def box(self, t0: float, t1: float) -> dict:
        key = (t0, t1)
        if key not in self.cache:
            self.cache[key] = {sym: f(Iv(t0, t1)) for sym, f in self.iv.items()}
        return self.cache[key]

    def point(self, t: float) -> dict:
        return {sym: f(t) for sym, f in self.pt.items()}


def _cond_box(cond: sp.Basic, fl: BoxFn, fr: BoxFn, env: dict) -> bool | None:
    a, b = fl(env), fr(env)
    le = isinstance(cond, (sp.LessThan, sp.StrictLessThan))
    lo_side, hi_side = (a, b) if le else (b, a)
    if lo_side.hi < hi_side.lo or (isinstance(cond, (sp.LessThan, sp.GreaterThan)) and lo_side.hi <= hi_side.lo):
        return True
    if lo_side.lo > hi_side.hi:
        return False
    return None


Domain = tuple[tuple[sp.Basic, bool], ...]  # (condition, must hold): a branch's part of the set


def factor_sign(f: sp.Expr, domain: Domain, p: Param, window: tuple[float, float],
                max_cells: int = 4000) -> Sign:
    """Branch and bound for one expression in (s, t-symbols) on the part of the set in ``domain``."""
    a, b = window
    box = compile_box(f)
    syms = [S, *p.tfuncs]
    pt = sp.lambdify(syms, f, "math")
    conds = [(compile_box(c.lhs), compile_box(c.rhs), sp.lambdify(syms, c, "math"), c, want) for c, want in domain]
    cells = _Cells(p.tfuncs)

    def value(t: float, s: float) -> float | None:
        args = [s, *cells.point(t).values()]
        if any(bool(fc(*args)) is not want for _l, _r, fc, _c, want in conds):
            return None
        try:
            return float(pt(*args))
        except (ZeroDivisionError, OverflowError, ValueError):
            return math.nan

    def outside(env: dict) -> bool:
        return any(_cond_box(c, fl, fr, env) is (not want) for fl, fr, _f, c, want in conds)

    ref = 0
    for s in np.linspace(0.05, 0.95, 19):
        for t in np.linspace(a, b, 7):
            v = value(float(t), float(s))
            if v is not None and math.isfinite(v) and v != 0:
                ref = 1 if v > 0 else -1
                break
        if ref:
            break
    if not ref:
        return Sign("proven", 1, note="the branch holds nowhere on the set") if conds else \
            Sign("zero", 0, (a, x_at(p, a, 0.5)))
    stack = [(a, b, 0.0, 1.0)]
    n, undecided = 0, None
    while stack:
        t0, t1, s0, s1 = stack.pop()
        n += 1
        env = {S: Iv(s0, s1), **cells.box(t0, t1)}
        if conds and outside(env):
            continue
        enc = box(env)
        if (ref > 0 and enc.lo > 0) or (ref < 0 and enc.hi < 0):
            continue
        tc, sc = 0.5 * (t0 + t1), 0.5 * (s0 + s1)
        v = value(tc, sc)
        if v is not None and 0.0 < sc < 1.0 and (not math.isfinite(v) or v * ref <= 0):
            return _located(value, p, tc, sc, v, ref, n)
        if n >= max_cells or (t1 - t0 < 1e-9 * max(1.0, b - a) and s1 - s0 < 1e-9):
            undecided = undecided or (tc, sc)
            continue
        if (t1 - t0) / max(b - a, 1e-300) > (s1 - s0):
            stack += [(tc, t1, s0, s1), (t0, tc, s0, s1)]
        else:
            stack += [(t0, t1, sc, s1), (t0, t1, s0, sc)]
    if undecided is not None:
        return Sign("inconclusive", ref, (undecided[0], x_at(p, *undecided)), cells=n,
                    note="cell budget or resolution reached (near the boundary of the set?)")
    return Sign("proven", ref, cells=n)


def _located(value, p: Param, t: float, s: float, v: float, ref: int, n: int) -> Sign:
    """A point without the reference sign: if the sign is the other one, the zero between it and
    a point with the reference sign at the same t, by bisection."""
    if not math.isfinite(v):
        return Sign("undefined", ref, (t, x_at(p, t, s)), None, n)
    if v == 0:
        return Sign("zero", ref, (t, x_at(p, t, s)), None, n)
    good = next((float(q) for q in np.linspace(0.01, 0.99, 99)
                 if (w := value(t, float(q))) is not None and math.isfinite(w) and w * ref > 0), None)
    if good is None:
        return Sign("changes", ref, (t, x_at(p, t, s)), None, n, note="the other sign over the whole section")
    lo, hi = good, s
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        w = value(t, mid)
        if w is not None and math.isfinite(w) and w * ref > 0:
            lo = mid
        else:
            hi = mid
    return Sign("changes", ref, (t, x_at(p, t, 0.5 * (lo + hi))), (t, x_at(p, t, s)), n)


def _branches(e: sp.Expr, p: Param) -> list[tuple[sp.Expr, Domain]]:
    """(expression, domain) per branch on the set's parametrisation: branch k holds where its
    condition does and the earlier ones do not."""
    e = sp.piecewise_fold(e)
    pairs = e.args if isinstance(e, sp.Piecewise) else ((e, sp.true),)
    out, earlier = [], []
    for expr, cond in pairs:
        dom = tuple((c, False) for c in earlier) + (() if cond is sp.true else ((p.apply(cond), True),))
        out.append((p.apply(expr), dom))
        if cond is not sp.true:
            earlier.append(p.apply(cond))
    return out


def sign_on_set(e: sp.Expr, piece: Piece, window: tuple[float, float], max_cells: int = 4000) -> Sign:
    """The sign of ``e`` (in X, L, H, constants substituted) on the set over ``window``: evaluated as
    written (no common denominator: each partial fraction keeps its sign at the set's edges)."""
    p = parametrise(piece)
    results = []
    for expr, dom in _branches(e, p):
        try:
            results.append(factor_sign(expr, dom, p, window, max_cells))
        except NoRule as exc:
            results.append(Sign("inconclusive", 0, None, note=str(exc), method="numeric"))
    bad = [r for r in results if r.status != "proven"]
    if bad:
        return next((r for r in bad if r.status in ("changes", "zero")), bad[0])
    signs = {r.sign for r in results if r.note != "the branch holds nowhere on the set"}
    cells = sum(r.cells for r in results)
    if len(signs) > 1:
        return Sign("changes", results[0].sign, None, None, cells, note="the branches have opposite signs")
    return Sign("proven", signs.pop() if signs else 1, cells=cells)


def denominators(e: sp.Expr, piece: Piece, window: tuple[float, float],
                 max_cells: int = 4000) -> list[tuple[sp.Expr, Sign]]:
    """Each denominator factor of ``e`` whose sign is not known on the set, with its sign there
    (proved nonzero, or a located zero: e is undefined there)."""
    p = parametrise(piece)
    out = []
    for expr, dom in _branches(e, p):
        for f in factors(expr, denominator=True):
            try:
                out.append((f, factor_sign(f, dom, p, window, max_cells)))
            except NoRule as exc:
                out.append((f, Sign("inconclusive", 0, None, note=str(exc), method="numeric")))
    return out


def sample(e: sp.Expr, piece: Piece, window: tuple[float, float], nt: int = 121, ns: int = 99):
    """e on a (t, s) grid inside the set: (t grid, x grid (nt, ns), values (nt, ns))."""
    p = parametrise(piece)
    f = sp.lambdify([X, L, H], e, "numpy")
    ts = np.linspace(window[0], window[1], nt)
    ss = np.linspace(0.5 / ns, 1 - 0.5 / ns, ns)
    lo = np.array([compile_point(piece.lower)(t) for t in ts]) if piece.lower is not None else None
    hi = np.array([compile_point(piece.upper)(t) for t in ts]) if piece.upper is not None else None
    if p.kind == "two-sided":
        xs = lo[:, None] + ss[None, :] * (hi - lo)[:, None]
    elif p.kind == "lower":
        xs = lo[:, None] + ss[None, :] * SPAN
    elif p.kind == "upper":
        xs = hi[:, None] - ss[None, :] * SPAN
    else:
        xs = np.broadcast_to(SPAN * (2 * ss - 1), (nt, ns)).copy()
    lv = lo[:, None] if lo is not None else np.zeros((nt, 1))
    hv = hi[:, None] if hi is not None else np.zeros((nt, 1))
    with np.errstate(all="ignore"):
        vals = np.asarray(f(xs, lv, hv), dtype=float) * np.ones_like(xs)
    return ts, xs, vals

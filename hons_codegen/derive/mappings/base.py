"""A mapping is one definition of xi(x, L, H); mu, nu and the one-sided forms are derived from it.

mu = d xi/dx and nu = (d xi/dL) dL/dt + (d xi/dH) dH/dt, so that d xi/dt = mu dx/dt + nu (the
form of (22), (26), (32)) for bounds L(t), H(t). The one-sided and unconstrained forms are limits
L -> -oo and/or H -> +oo taken by sympy (dL/dt, dH/dt held finite), as docs/mathematics.md §3
says for (14). A kind whose limit does not exist, or degenerates to a xi without x (then mu = 0),
is not supported by that mapping: (21) and (31) tend to 0 when the bounds are removed (Remarks 5-6).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import sympy as sp

X, L, H, LD, HD, LBAR, HUND = sp.symbols("x L H Ldot Hdot Lbar Hunder", real=True)
_S = sp.Symbol("s", positive=True)
KINDS = ("two-sided", "lower", "upper", "none")
CASES = ("1", "2", "3", "4", "5", "6", "none", "switching")  # cases 1-6 of the paper's introduction


@dataclass(frozen=True)
class GenericForm:
    """xi, mu, nu in the symbols X, L, H, LD, HD (and the mapping's constant symbols) for one kind."""

    kind: str
    xi: sp.Expr
    mu: sp.Expr
    nu: sp.Expr
    mapping: str = "umf"


@dataclass(frozen=True)
class Param:
    """A constant of a mapping. With a symbol it stays symbolic in the forms (like L_bar of (14));
    without one it is a structural integer (m of (29)) fixed before differentiating."""

    key: str
    symbol: sp.Symbol | None
    default: Callable[[int], sp.Rational]  # number of states -> default value
    doc: str


@dataclass(frozen=True)
class Condition:
    """``expr > 0`` for every t where the ``side`` bound is finite (the analogue of (15))."""

    label: str
    side: str  # "lower" or "upper"
    expr: sp.Expr  # in L or H and the params' symbols


@dataclass(frozen=True, eq=False)  # hashed by identity: one object per mapping (derive_forms' cache)
class Mapping:
    name: str
    eq: str  # where the paper prints xi
    eq_mu: str  # where it prints mu (or how mu is obtained)
    title: str
    source: str  # whose mapping, as the paper cites it
    define: Callable[..., sp.Expr]  # (**structural params) -> xi in X, L, H and the params' symbols
    params: tuple[Param, ...] = ()
    conditions: tuple[Condition, ...] = ()
    static: Callable[[int, dict], str | None] | None = None  # (n, param values) -> why not, or None
    barrier: bool = True  # claims xi -> -oo at L+ and xi -> +oo at H-
    kinds: tuple[str, ...] = KINDS  # the kinds of piece it is meant for (besides having a form there)
    kinds_why: str = ""
    claims: dict[str, str] = field(default_factory=dict)  # case -> "applies" / "does not apply" (the paper)
    reasons: dict[str, str] = field(default_factory=dict)  # case -> the question the paper says fails there
    remark: str = ""  # where the paper says so
    eq_printed: str = ""  # where the paper prints mu and nu themselves ("" when it prints neither)
    # the condition under which the printed nu holds, when the paper prints it for a special case only
    # (then a derived nu that differs is reported with this note, not as a failure)
    printed_nu_note: str = ""

    def param(self, key: str) -> Param:
        return next(p for p in self.params if p.key == key)

    def structural(self, values: dict[str, sp.Rational]) -> tuple[tuple[str, int], ...]:
        return tuple((p.key, int(values[p.key])) for p in self.params if p.symbol is None)


@dataclass(frozen=True)
class Support:
    """Whether a mapping has a form for a kind of piece; ``form`` when it does, ``why`` when not."""

    kind: str
    form: GenericForm | None
    why: str = ""


def _limit(expr: sp.Expr, sym: sp.Symbol, sign: int) -> sp.Expr:
    """lim expr as sym -> sign*oo, computed as s -> 0+ with sym = sign/s (branchwise for Piecewise)."""
    if isinstance(expr, sp.Piecewise):
        return sp.Piecewise(*[(_limit(e, sym, sign), c) for e, c in expr.args])
    return sp.simplify(sp.limit(sp.together(expr.subs(sym, sign / _S)), _S, 0, "+"))


def _oriented_apart(expr: sp.Expr) -> sp.Expr | None:
    """Partial fractions in x over the factors (x - L) and (H - x), each written so it is positive
    inside the set: (14)'s derivative then reads exactly as the paper prints (33). None if the
    poles are elsewhere."""
    try:
        terms = sp.Add.make_args(sp.apart(sp.together(expr), X))
    except (sp.PolynomialError, NotImplementedError):
        return None
    acc: dict[tuple[sp.Expr, int], sp.Expr] = {}
    poly = sp.Integer(0)
    for term in terms:
        num, den = sp.fraction(sp.factor(term))
        coeff, facs = sp.factor_list(den)
        c, root, k = num / coeff, None, 0
        for f, m in facs:
            if not f.has(X):
                c = c / f**m
                continue
            if root is not None or sp.degree(f, X) != 1:
                return None
            a1, a0 = sp.Poly(f, X).all_coeffs()
            root, k = sp.simplify(-a0 / a1), m
            c = c / a1**m
        if root is None:
            poly += c
        elif root in (L, H):
            key = (root, k)
            acc[key] = acc.get(key, sp.Integer(0)) + (c * (-1) ** k if root == H else c)
        else:
            return None
    out = poly
    for (root, k), c in acc.items():
        out += sp.factor(c) * ((H - X) if root == H else (X - L)) ** (-k)
    return out


def tidy(expr: sp.Expr) -> sp.Expr:
    """A readable normal form of a derived rational expression (branchwise for Piecewise)."""
    if expr.has(sp.Piecewise):
        expr = sp.piecewise_fold(expr)
    if isinstance(expr, sp.Piecewise):
        return sp.Piecewise(*[(tidy(e), c) for e, c in expr.args])
    if expr.is_number:
        return expr
    out = _oriented_apart(expr)
    return out if out is not None else sp.factor(sp.cancel(sp.together(expr)))


def _degenerate(f: GenericForm) -> str:
    bad = [nm for nm, e in (("xi", f.xi), ("mu", f.mu), ("nu", f.nu))
           if e.has(sp.oo, -sp.oo, sp.zoo, sp.nan, sp.AccumBounds)]
    if bad:
        return f"the limit of {', '.join(bad)} does not exist"
    if not f.xi.has(X) or f.mu == 0:
        return f"xi tends to {f.xi}, which does not depend on x (mu = 0)"
    return ""


@cache
def derive_forms(m: Mapping, kind: str, structural: tuple[tuple[str, int], ...] = ()) -> Support:
    """The forms of ``m`` for ``kind``: read from the committed table (``mappings.table``) when it
    was derived from the library as it is now, else derived here (``fresh_forms``)."""
    from hons_codegen.derive.mappings.table import lookup

    hit = lookup(m.name, kind, structural)
    return hit if hit is not None else fresh_forms(m, kind, structural)


def fresh_forms(m: Mapping, kind: str, structural: tuple[tuple[str, int], ...] = ()) -> Support:
    """xi from the definition, mu and nu derived, the one-sided kinds as limits."""
    if kind not in m.kinds:
        return Support(kind, None, m.kinds_why)
    xi = m.define(**dict(structural))
    mu = tidy(sp.diff(xi, X))
    nu = tidy(sp.diff(xi, L) * LD + sp.diff(xi, H) * HD)
    forms = [xi, mu, nu]
    if kind in ("upper", "none"):
        forms = [_limit(f, L, -1) for f in forms]
    if kind in ("lower", "none"):
        forms = [_limit(f, H, +1) for f in forms]
    f = GenericForm(kind, *forms, mapping=m.name)
    why = _degenerate(f) if kind != "two-sided" else ""
    return Support(kind, None if why else f, why)

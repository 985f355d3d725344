"""The unified mapping function (14) and its derivative terms mu (33), nu (34).

The two-sided forms are the paper's formulas in symbols L, H, dL/dt, dH/dt. One-sided and
unconstrained forms are *derived* as limits L -> -oo and/or H -> +oo of those same formulas
(dL/dt, dH/dt held finite), never written by hand; the checks confirm they come out as
Remark 9 says (xi = x, mu = 1, nu = 0 when unconstrained).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Piece

X, L, H, LD, HD, LBAR, HUND = sp.symbols("x L H Ldot Hdot Lbar Hunder", real=True)
_S = sp.Symbol("s", positive=True)


def umf(x: sp.Expr, lower: sp.Expr, upper: sp.Expr, lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
    """(14): xi = (H x - H_)/(2(H - x)) - (L x + L^-)/(2(x - L))."""
    return (upper * x - hund) / (2 * (upper - x)) - (lower * x + lbar) / (2 * (x - lower))


def mu_formula(x: sp.Expr, lower: sp.Expr, upper: sp.Expr, lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
    """(33)."""
    return (lower**2 + lbar) / (2 * (x - lower) ** 2) + (upper**2 - hund) / (2 * (upper - x) ** 2)


def nu_formula(x: sp.Expr, lower: sp.Expr, upper: sp.Expr, ldot: sp.Expr, hdot: sp.Expr,
               lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
    """(34)."""
    return (-(ldot * x**2 + ldot * lbar) / (2 * (x - lower) ** 2)
            + (-hdot * x**2 + hdot * hund) / (2 * (upper - x) ** 2))


@dataclass(frozen=True)
class GenericForm:
    """xi, mu, nu in the symbols X, L, H, LD, HD, LBAR, HUND for one kind of piece."""

    kind: str
    xi: sp.Expr
    mu: sp.Expr
    nu: sp.Expr


def _limit(expr: sp.Expr, sym: sp.Symbol, sign: int) -> sp.Expr:
    """lim expr as sym -> sign*oo, computed as s -> 0+ with sym = sign/s."""
    return sp.simplify(sp.limit(sp.together(expr.subs(sym, sign / _S)), _S, 0, "+"))


@cache
def generic(kind: str) -> GenericForm:
    xi = umf(X, L, H, LBAR, HUND)
    mu = mu_formula(X, L, H, LBAR, HUND)
    nu = nu_formula(X, L, H, LD, HD, LBAR, HUND)
    forms = [xi, mu, nu]
    if kind in ("upper", "none"):
        forms = [_limit(f, L, -1) for f in forms]
    if kind in ("lower", "none"):
        forms = [_limit(f, H, +1) for f in forms]
    return GenericForm(kind, *forms)


@dataclass(frozen=True)
class PieceMap:
    """The UMF on one time piece of one state, in the piece's own L(t), H(t)."""

    piece: Piece
    form: GenericForm
    lower: sp.Expr | None
    upper: sp.Expr | None
    lower_dot: sp.Expr | None
    upper_dot: sp.Expr | None

    def subs_time(self) -> dict[sp.Symbol, sp.Expr]:
        out: dict[sp.Symbol, sp.Expr] = {}
        if self.lower is not None:
            out[L] = self.lower
            out[LD] = self.lower_dot  # type: ignore[assignment]
        if self.upper is not None:
            out[H] = self.upper
            out[HD] = self.upper_dot  # type: ignore[assignment]
        return out

    def instantiate(self, expr: sp.Expr, x: sp.Expr, lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
        """``expr`` (one of form.xi/mu/nu) as a function of x and t for this piece."""
        return expr.subs({X: x, LBAR: lbar, HUND: hund, **self.subs_time()}, simultaneous=True)


def piece_map(piece: Piece) -> PieceMap:
    lo, hi = piece.lower, piece.upper
    return PieceMap(piece, generic(piece.kind), lo, hi,
                    None if lo is None else sp.diff(lo, T),
                    None if hi is None else sp.diff(hi, T))

"""The mapping of each state on each time piece, over the mapping library (``derive.mappings``).

(14) is the default; its mu (33) and nu (34) and the one-sided and unconstrained forms are
derived from the one definition of xi by sympy (derivatives, then limits L -> -oo and/or
H -> +oo with dL/dt, dH/dt held finite), never written by hand; the checks confirm they come out
as the paper prints (33), (34) and as Remark 9 says (xi = x, mu = 1, nu = 0 when unconstrained).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from hons_codegen.derive.mappings import Bound, library_forms
from hons_codegen.derive.mappings.base import HD, HUND, LBAR, LD, GenericForm, H, L, X
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Piece

__all__ = ["HD", "HUND", "LBAR", "LD", "GenericForm", "H", "L", "PieceMap", "X", "generic", "piece_map", "umf"]


def umf(x: sp.Expr, lower: sp.Expr, upper: sp.Expr, lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
    """(14) in given arguments: xi = (H x - H_)/(2(H - x)) - (L x + L^-)/(2(x - L))."""
    return (upper * x - hund) / (2 * (upper - x)) - (lower * x + lbar) / (2 * (x - lower))


def generic(kind: str) -> GenericForm:
    """(14)'s forms for one kind of piece: xi, mu (33), nu (34) or their limits."""
    return library_forms(kind)


@dataclass(frozen=True)
class PieceMap:
    """The mapping on one time piece of one state, in the piece's own L(t), H(t)."""

    piece: Piece
    form: GenericForm
    lower: sp.Expr | None
    upper: sp.Expr | None
    lower_dot: sp.Expr | None
    upper_dot: sp.Expr | None
    bound: Bound | None = None  # the mapping and its constants; None: (14)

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


@lru_cache(maxsize=512)  # a pure function of frozen values; every derivation of a spec asks for the same pieces
def piece_map(piece: Piece, bound: Bound | None = None) -> PieceMap:
    lo, hi = piece.lower, piece.upper
    form = generic(piece.kind) if bound is None or bound.name == "umf" else bound.form(piece.kind)
    return PieceMap(piece, form, lo, hi,
                    None if lo is None else sp.diff(lo, T),
                    None if hi is None else sp.diff(hi, T), bound)

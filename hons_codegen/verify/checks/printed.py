"""The mappings as the paper prints them, typed again here (not taken from ``derive.mappings``), so
the checks compare the library's single definition and its derived mu, nu with the printed text:
(14) with (33), (34); (21) with (23), (24); (25) with (27); (28)-(30); (31). The one-sided forms
are limits taken here with sympy.limit, independently of the library's own.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.derive.mappings.base import HD, HUND, LBAR, LD, H, L, X


def xi_printed(name: str, m: int = 2) -> sp.Expr:
    if name == "umf":  # (14)
        return (H * X - HUND) / (2 * (H - X)) - (L * X + LBAR) / (2 * (X - L))
    if name == "nmf21":  # (21)
        return X / ((X - L) * (H - X))
    if name == "nmf25":  # (25)
        return -L * H * X / ((X - L) * (H - X))
    if name == "nmf28":  # (28)-(30), written per branch of C(x)
        return sp.Piecewise((X / (1 - (X / L) ** (2 * m)), X <= 0), (X / (1 - (X / H) ** (2 * m)), True))
    if name == "nmf31":  # (31)
        return (X - HUND) / (H - X) + (X - LBAR) / (X - L)
    return X  # Remark 9


def mu_nu_printed(name: str) -> tuple[sp.Expr, sp.Expr] | None:
    """(mu, nu) where the paper prints them: (33)-(34), (23)-(24), (27) (with (26): nu = 0)."""
    d2 = (X - L) ** 2 * (H - X) ** 2
    if name == "umf":
        return ((L**2 + LBAR) / (2 * (X - L) ** 2) + (H**2 - HUND) / (2 * (H - X) ** 2),
                -(LD * X**2 + LD * LBAR) / (2 * (X - L) ** 2) + (-HD * X**2 + HD * HUND) / (2 * (H - X) ** 2))
    if name == "nmf21":
        return (X**2 - L * H) / d2, ((H * LD + HD * L) * X - (LD + HD) * X**2) / d2
    if name == "nmf25":
        return H * L * (L * H - X**2) / d2, sp.Integer(0)
    return None


def limit_of(expr: sp.Expr, kind: str) -> sp.Expr:
    """The one-sided or unconstrained form of a printed expression, branchwise."""
    if isinstance(expr, sp.Piecewise):
        return sp.Piecewise(*[(limit_of(e, kind), c) for e, c in expr.args])
    if kind in ("upper", "none"):
        expr = sp.limit(expr, L, -sp.oo)
    if kind in ("lower", "none"):
        expr = sp.limit(expr, H, sp.oo)
    return tidy(expr)


def tidy(expr: sp.Expr) -> sp.Expr:
    """A readable form of the same function: a rational function cancelled to p/q (exact and cheap),
    anything else through sympy's simplify."""
    return sp.cancel(expr) if expr.is_rational_function() else sp.simplify(expr)


def same(a: sp.Expr, b: sp.Expr) -> bool:
    """a == b as functions (branchwise when either is piecewise in x): the difference's numerator over
    one denominator expands to the zero polynomial, or (where expansion does not decide) simplify
    takes it to 0."""
    d = sp.piecewise_fold(a - b)
    parts = [e for e, _c in d.args] if isinstance(d, sp.Piecewise) else [d]
    return all(sp.expand(sp.numer(sp.together(p))) == 0 or sp.simplify(sp.together(p)) == 0 for p in parts)

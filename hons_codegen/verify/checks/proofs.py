"""Small exact proof tools shared by the checks, and the numeric searches that back them up.

Exact first: an identity is proven when the difference expands to 0; a bound sup_s(c s^a - A s^b)
is computed in closed form (one critical point, s* = (c a/(A b))^(1/(b-a))). When an exact route
does not close, the numeric search looks for a counterexample so a failure can name one; it is
never reported as a proof.
"""

from __future__ import annotations

import math

import sympy as sp

from hons_codegen.numeric.search import _safe, log_uniform, rewrite_powers, search_max  # noqa: F401  (the checks' tools)


def is_zero(expr: sp.Expr) -> bool:
    """Exact zero test: cheap expansion first, sympy's simplify only when that does not close."""
    e = sp.expand(rewrite_powers(expr))
    if e == 0:
        return True
    e = sp.expand(sp.powsimp(e, force=True))
    if e == 0:
        return True
    if sp.count_ops(e) > 400 or not e.free_symbols:
        return False  # a constant that did not expand to 0: deciding it exactly can take minutes
    return sp.simplify(e) == 0


def sup_power_gap(c: sp.Expr, a: sp.Expr, A: sp.Expr, b: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(s*, sup_{s >= 0} (c s^a - A s^b)) for c, A > 0 and 0 < a < b.

    h(s) = c s^a - A s^b has h(0) = 0, h -> -oo, and h'(s) = s^(a-1) (a c - b A s^(b-a)) changes
    sign once, so the supremum is h(s*) = c s*^a (b - a)/b at s* = (a c/(b A))^(1/(b - a)).
    """
    s_star = (a * c / (b * A)) ** (1 / (b - a))
    return s_star, c * s_star**a * (b - a) / b


def to_float(expr: sp.Expr) -> float:
    try:
        return float(sp.N(expr, 30))
    except (TypeError, ValueError):
        return math.nan


def fmt(v: float) -> str:
    """A figure of a check's result: the reports' number format, to six digits."""
    from hons_codegen.reports import fmt as report_fmt

    return report_fmt(float(v), ".6g")


def show(expr: sp.Expr, limit: int = 160) -> str:
    text = str(expr)
    return text if len(text) <= limit else text[: limit - 3] + "..."

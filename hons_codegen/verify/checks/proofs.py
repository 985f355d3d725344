"""Small exact proof tools shared by the checks, and the numeric searches that back them up.

Exact first: an identity is proven when the difference expands to 0; a bound sup_s(c s^a - A s^b)
is computed in closed form (one critical point, s* = (c a/(A b))^(1/(b-a))). When an exact route
does not close, the numeric search looks for a counterexample so a failure can name one; it is
never reported as a proof.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Sequence

import numpy as np
import sympy as sp

from hons_codegen.spec.expressions import AbsPow, OddPow


def rewrite_powers(expr: sp.Expr) -> sp.Expr:
    """oddpow/abspow as sign(x)|x|^r and |x|^r, so sympy can use the signs of positive symbols."""
    expr = expr.replace(lambda z: isinstance(z, OddPow), lambda z: sp.sign(z.args[0]) * sp.Abs(z.args[0]) ** z.args[1])
    return expr.replace(lambda z: isinstance(z, AbsPow), lambda z: sp.Abs(z.args[0]) ** z.args[1])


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


def log_uniform(rng: random.Random, lo: float, hi: float) -> float:
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def search_max(f: Callable[[np.ndarray], float], bounds: Sequence[tuple[float, float]], n: int = 400,
               seed: int = 1, log: bool = True) -> tuple[float, np.ndarray]:
    """Largest value of f found by log-uniform sampling and a local polish (numeric evidence only)."""
    from scipy.optimize import minimize

    rng = random.Random(seed)
    best_v, best_x = -math.inf, np.array([lo for lo, _ in bounds], dtype=float)
    pts = []
    for _ in range(n):
        x = np.array([log_uniform(rng, lo, hi) if log and lo > 0 else rng.uniform(lo, hi) for lo, hi in bounds])
        v = _safe(f, x)
        pts.append((v, x))
        if v > best_v:
            best_v, best_x = v, x
    pts.sort(key=lambda p: -p[0] if math.isfinite(p[0]) else math.inf)
    for _, x0 in pts[:3]:
        res = minimize(lambda x: -_safe(f, x), x0, method="Nelder-Mead", bounds=list(bounds),
                       options={"maxiter": 400, "xatol": 1e-12, "fatol": 1e-14})
        v = _safe(f, res.x)
        if v > best_v:
            best_v, best_x = v, res.x
    return best_v, best_x


def _safe(f: Callable[[np.ndarray], float], x: np.ndarray) -> float:
    try:
        v = float(f(x))
    except (OverflowError, ZeroDivisionError, ValueError):
        return -math.inf
    return v if math.isfinite(v) else -math.inf


def fmt(v: float) -> str:
    """A figure of a check's result: the reports' number format, to six digits."""
    from hons_codegen.reports import fmt as report_fmt

    return report_fmt(float(v), ".6g")


def show(expr: sp.Expr, limit: int = 160) -> str:
    text = str(expr)
    return text if len(text) <= limit else text[: limit - 3] + "..."

"""Numeric searches shared by verify, robust and tune: evidence, never a proof.

A search for the largest value of a function over a box (sampling, then a local polish), and the
one that uses it everywhere: the least g_n over the closure of the constraint set and the plant
parameters' ranges (Assumption 1; verify's plant.g-lower, robust's warning, tune's floor). Here,
below the stages that report it, so each of them asks the same search.
"""

from __future__ import annotations

import functools
import math
import random
from collections.abc import Callable, Sequence

import numpy as np
import sympy as sp

from hons_codegen.reports import fmt as report_fmt
from hons_codegen.spec.expressions import AbsPow, OddPow, T
from hons_codegen.spec.intervals import compile_point
from hons_codegen.spec.model import Piece
from hons_codegen.spec.plant_proof import closure_point


def fmt(v: float) -> str:
    return report_fmt(float(v), ".6g")


def rewrite_powers(expr: sp.Expr) -> sp.Expr:
    """oddpow/abspow as sign(x)|x|^r and |x|^r, so sympy can use the signs of positive symbols."""
    expr = expr.replace(lambda z: isinstance(z, OddPow), lambda z: sp.sign(z.args[0]) * sp.Abs(z.args[0]) ** z.args[1])
    return expr.replace(lambda z: isinstance(z, AbsPow), lambda z: sp.Abs(z.args[0]) ** z.args[1])


def bounds_at(piece: Piece, t: float) -> tuple[float, float]:
    lo = -math.inf if piece.lower is None else compile_point(piece.lower)(t)
    hi = math.inf if piece.upper is None else compile_point(piece.upper)(t)
    return lo, hi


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


def g_n_minimum(spec, uncertainty: dict[str, tuple[float, float]], seed: int) -> tuple[float, str, str]:
    """The least g_n found over the closure of the constraint set and the parameter ranges
    ``uncertainty`` (tune widens them by its margin): (minimum, where, method). Numeric evidence."""
    psyms = spec.param_symbols()
    unc = uncertainty
    g = spec.plant_g_params[-1] if spec.plant_g_params else spec.plant_g[-1]
    g = g.subs({psyms[k]: v for k, v in spec.plant_params.items() if k not in unc})
    drawn = sorted(k for k in unc if psyms[k] in g.free_symbols)  # parameters g_n depends on
    g = g.subs({psyms[k]: spec.plant_params[k] for k in unc if k not in drawn})
    syms = [s.symbol for s in spec.states]
    n = spec.n
    h = float(spec.horizon)
    f_num = sp.lambdify([T, *syms, *[psyms[k] for k in drawn]], rewrite_powers(g), modules="math")

    def at(v: np.ndarray) -> tuple[float, list[float], list[float]]:
        t = float(np.clip(v[0], 0.0, h))
        xs = []
        for st, u in zip(spec.states, v[1:1 + n], strict=True):
            pc = st.piece_at(t)
            if pc.start is not None and t <= float(pc.start) + 1e-3:
                t = min(h, float(pc.start) + 1e-3)
                pc = st.piece_at(t)
            xs.append(_closure_point(*_float_bounds(pc)(t), float(np.clip(u, 0.0, 1.0))))
        ps = [unc[k][0] + (unc[k][1] - unc[k][0]) * float(np.clip(w, 0.0, 1.0))
              for k, w in zip(drawn, v[1 + n:], strict=True)]
        return t, xs, ps

    def neg_g(v: np.ndarray) -> float:
        t, xs, ps = at(v)
        return -float(f_num(t, *xs, *ps))

    rng_bounds = [(0.0, h)] + [(0.0, 1.0)] * (n + len(drawn))
    worst_neg, v = search_max(neg_g, rng_bounds, n=600 + 60 * (n + len(drawn)), seed=seed, log=False)
    gmin = -worst_neg
    t, xs, ps = at(v)
    where = (f"min g_n found {fmt(gmin)} at t = {t:.6g}, x = [{', '.join(fmt(x) for x in xs)}]"
             + (", " + ", ".join(f"{k} = {fmt(p)}" for k, p in zip(drawn, ps, strict=True)) if drawn else ""))
    over = (f" and the parameters {', '.join(drawn)} over their ranges" if drawn else "")
    method = (f"{600 + 60 * (n + len(drawn))} uniform samples of (t, x{', parameters' if drawn else ''}) over the "
              f"closure of the constraint set on [0, {h:g}]{over} (one-sided and unbounded states over a 10-unit "
              "band inside their bound / [-10, 10]), then Nelder-Mead from the 3 best; evidence, not a proof, and "
              "only for the spec's model of g_n")
    return gmin, where, method


@functools.lru_cache(maxsize=256)
def _float_bounds(piece: Piece) -> Callable[[float], tuple[float, float]]:
    """L(t), H(t) of a piece in floats (sympy's math printer) for the search's thousands of points:
    the search is evidence, so the Arb enclosures' midpoints (``bounds_at``) are not needed there.
    nan where a bound is undefined, as ``bounds_at`` gives."""
    fns = [None if b is None else sp.lambdify(T, b, "math") for b in (piece.lower, piece.upper)]

    def at(t: float) -> tuple[float, float]:
        out = []
        for f, inf in zip(fns, (-math.inf, math.inf), strict=True):
            if f is None:
                out.append(inf)
                continue
            try:
                out.append(float(f(t)))
            except (ValueError, ZeroDivisionError, OverflowError, TypeError):
                out.append(math.nan)
        return out[0], out[1]

    return at


def _closure_point(lo: float, hi: float, u: float) -> float:
    """The one closure of the constraint set (``spec.plant_proof`` proves f and g over its hull)."""
    return closure_point(lo, hi, u)

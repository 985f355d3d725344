"""Helpers the check modules share: piece labels, interval proofs over a piece's time window,
and sample points inside the constraint set."""

from __future__ import annotations

import math
import random

import sympy as sp

from hons_codegen.numeric.search import bounds_at  # noqa: F401  (the checks import it from here)
from hons_codegen.spec.expressions import T
from hons_codegen.spec.intervals import Positivity, Unsupported, prove_positive
from hons_codegen.spec.model import Piece, Spec, State, window
from hons_codegen.verify.checks.proofs import fmt
from hons_codegen.verify.registry import FAIL, INTERVAL, PASS, Outcome


def piece_label(st: State, k: int, piece: Piece, horizon: float) -> str:
    if len(st.pieces) == 1:
        return st.name
    a = "0" if piece.start is None else f"{float(piece.start):g}"
    b = f"{horizon:g}" if piece.end is None else f"{float(piece.end):g}"
    lo = "[" if piece.start is None else "("
    return f"{st.name}, piece {k + 1} (t in {lo}{a}, {b}])"


def windows(spec: Spec, piece: Piece) -> list[tuple[float, float]]:
    return window(piece, float(spec.horizon))


def prove_on(expr: sp.Expr, w: tuple[float, float]) -> Positivity | str:
    try:
        return prove_positive(expr, w[0], w[1])
    except Unsupported as exc:
        return f"no interval bound for this expression: {exc}"


def positivity_outcome(expr: sp.Expr, spec: Spec, piece: Piece, instance: str, what: str) -> Outcome:
    """expr(t) > 0 on the piece's part of the horizon, by branch and bound (cannot miss a dip)."""
    ws = windows(spec, piece)
    method = (f"branch and bound on t over the piece's part of [0, {float(spec.horizon):g}] with natural and "
              "mean-value interval bounds evaluated in Arb ball arithmetic (intervals.prove_positive); a dip "
              "between samples cannot be missed")
    if not ws:
        return Outcome(PASS, "the piece does not meet the horizon", INTERVAL, method, instance)
    lows, worst = [], []
    for w in ws:
        res = prove_on(expr, w)
        if isinstance(res, str):
            return Outcome(FAIL, f"{what}: {res}", INTERVAL, method, instance)
        where = f"smallest value seen {fmt(res.worst_value)} at t = {res.worst_t:.9g}"
        if res.status == "violated" and res.undefined:
            return Outcome(FAIL, f"{what} cannot hold: the expression is undefined at t = {res.worst_t:.9g} "
                           f"({res.undefined})", INTERVAL, method, instance, worst=where)
        if res.status == "violated":
            return Outcome(FAIL, f"{what} is violated: value {fmt(res.worst_value)} at t = {res.worst_t:.9g} "
                           "(the first crossing)", INTERVAL, method, instance, worst=where)
        if res.status == "inconclusive":
            return Outcome(FAIL, f"{what} could not be proven on t in [{w[0]:.9g}, {w[1]:.9g}] "
                           f"({res.cells} cells): it touches or nearly touches 0 ({where})",
                           INTERVAL, method, instance, worst=where)
        lows.append(res.lower_bound)
        worst.append((res.worst_value, res.worst_t))
    wv, wt = min(worst)
    return Outcome(PASS, f"{what} proven: value >= {fmt(min(lows))} on the whole window",
                   INTERVAL, method, instance, worst=f"smallest value seen {fmt(wv)} at t = {wt:.9g}")


def sample_times(spec: Spec, piece: Piece, rng: random.Random, n: int) -> list[float]:
    ws = windows(spec, piece)
    if not ws:
        return []
    a, b = ws[0]
    a = a + 1e-6 * max(1.0, b - a) if piece.start is not None else a
    return [rng.uniform(a, b) for _ in range(n)]


def point_inside(lo: float, hi: float, u: float) -> float:
    """A point of (lo, hi) parametrised by u in (0, 1), also for one-sided or no bounds."""
    if math.isfinite(lo) and math.isfinite(hi):
        return lo + (0.05 + 0.9 * u) * (hi - lo)
    if math.isfinite(lo):
        return lo + 0.05 + 3.0 * u
    if math.isfinite(hi):
        return hi - 0.05 - 3.0 * u
    return -2.0 + 4.0 * u


def state_points(spec: Spec, rng: random.Random, n: int) -> list[tuple[float, list[float]]]:
    """(t, x) with every x_i strictly inside its constraint set at t, t over the horizon.

    Times just after a switch into a piece whose bound starts at infinity (1/(t - 5)) are moved
    1e-3 later, where the bounds are finite numbers.
    """
    out = []
    horizon = float(spec.horizon)
    starts = sorted({float(pc.start) for st in spec.states for pc in st.pieces if pc.start is not None})
    for _ in range(n):
        t = rng.uniform(0.0, horizon)
        for s0 in starts:
            if s0 < t <= s0 + 1e-3:
                t = min(horizon, s0 + 1e-3 + 1e-9)
        xs = []
        for st in spec.states:
            lo, hi = bounds_at(st.piece_at(t), t)
            xs.append(point_inside(lo, hi, rng.random()))
        out.append((t, xs))
    return out


def time_of(expr: sp.Expr) -> bool:
    return T in expr.free_symbols

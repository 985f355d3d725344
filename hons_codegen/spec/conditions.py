"""Conditions of the spec that need all of it: the r_2 condition, L < H, (15), y_d and x(0) inside.

Conditions over time are proved over the whole horizon by interval branch-and-bound
(``spec.intervals``), never sampled on a grid, so a crossing between grid points is found.
"""

from __future__ import annotations

from collections.abc import Callable

import sympy as sp

from hons_codegen.spec.expressions import T
from hons_codegen.spec.intervals import Unsupported, prove_positive
from hons_codegen.spec.model import Spec, window


def check_conditions(spec: Spec, add: Callable[[tuple, str], None]) -> None:
    """Conditions that need the whole spec; ``add(path, message)`` records each failure."""
    p = spec.p
    for i in range(spec.n):
        P = spec.P(i)
        need = max(sp.Integer(1), (sp.Rational(3, 2) + p) / P)
        if not spec.r2 > need:
            add(("design", "r2"), f"r2 = {spec.r2} must exceed max(1, (3/2 + p)/P_{i + 1}) = {need} "
                    f"(p = {p}, P_{i + 1} = {P}), so that 2k_{i + 1} > 1")
            break
    horizon = float(spec.horizon)
    for i, st in enumerate(spec.states):
        for k, piece in enumerate(st.pieces):
            path = ("states", i) if len(st.pieces) == 1 else ("states", i, "bounds", k)
            for w in window(piece, horizon):
                if piece.upper is not None and piece.lower is not None:
                    _positivity(add, path, piece.upper - piece.lower, w, "upper > lower",
                                    f"the boundaries of {st.name} cross (lower >= upper)")
                if piece.lower is not None and not st.L_bar > 0:
                    _positivity(add, path + ("L_bar",), piece.lower**2 + st.L_bar, w, "(15)",
                                    f"(15) fails: L^2 + L_bar must stay > 0 for {st.name}")
                if piece.upper is not None and not st.H_under < 0:
                    _positivity(add, path + ("H_under",), piece.upper**2 - st.H_under, w, "(15)",
                                    f"(15) fails: H^2 - H_under must stay > 0 for {st.name}")
                if i == 0 and piece.upper is not None:
                    _positivity(add, ("reference",), piece.upper - spec.reference, w, "H_1 > y_d",
                                    f"the reference y_d reaches the upper bound of {st.name}")
                if i == 0 and piece.lower is not None:
                    _positivity(add, ("reference",), spec.reference - piece.lower, w, "y_d > L_1",
                                    f"the reference y_d reaches the lower bound of {st.name}")
        piece = st.piece_at(0.0)
        x0 = spec.x0[i]
        for bound, sign, word in ((piece.lower, 1, "lower"), (piece.upper, -1, "upper")):
            if bound is None:
                continue
            v = float(bound.subs(T, 0))
            if not sign * (float(x0) - v) > 0:
                add(("plant", "x0", i), f"x0 = {float(x0)} is not strictly inside the {word} bound of "
                        f"{st.name} at t = 0 ({word} = {v:.6g})")
            if spec.deployment is not None:
                lo, hi = spec.deployment.x0_box[i]
                edge = lo if sign > 0 else hi
                if not sign * (edge - v) > 0:
                    add(("deployment", "x0_box"), f"the initial box of {st.name} [{lo:g}, {hi:g}] is not "
                            f"strictly inside its {word} bound at t = 0 ({word} = {v:.6g})")


def _positivity(add: Callable[[tuple, str], None], path: tuple, f: sp.Expr, w: tuple[float, float], what: str,
                message: str) -> None:
    try:
        res = prove_positive(f, w[0], w[1])
    except Unsupported as exc:
        add(path, f"cannot bound {what} over t in [{w[0]:g}, {w[1]:g}]: {exc}")
        return
    if res.status == "violated":
        add(path, f"{message} at t = {res.worst_t:.6g} (value {res.worst_value:.3g})")
    elif res.status == "inconclusive":
        add(path, f"could not prove {what} on t in [{w[0]:g}, {w[1]:g}] (smallest value seen "
                     f"{res.worst_value:.3g} at t = {res.worst_t:.6g}); widen the margin")

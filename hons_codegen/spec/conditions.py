"""Conditions of the spec that need all of it: the r_2 condition, L < H, (15), y_d and x(0) inside,
and what the generated code can represent (``spec.limits``).

Conditions over time are proved over the whole horizon by interval branch-and-bound
(``spec.intervals``), never sampled on a grid, so a crossing between grid points is found; a
reported crossing is the first one, located by bisection. A bound that is undefined somewhere on
its window (a pole, log or sqrt of a negative number) is reported as undefined there, once, and
the conditions that use it are not tried.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import sympy as sp

from hons_codegen.budget import BudgetExceeded, deadline
from hons_codegen.spec.expressions import T, unprintable_power
from hons_codegen.spec.fields import power_message
from hons_codegen.spec.intervals import Unsupported, compile_point, prove_positive
from hons_codegen.spec.limits import (
    LOAD_BUDGET,
    check_cascade,
    check_expression_numbers,
    check_numbers,
    check_powers,
    time_function_problem,
)
from hons_codegen.spec.model import Piece, Spec, window

Add = Callable[[tuple, str], None]


def check_conditions(spec: Spec, add: Add) -> None:
    """Conditions that need the whole spec; ``add(path, message)`` records each failure. The proofs
    over time share one wall-clock budget (``limits.LOAD_BUDGET``): what is left unproven when it
    runs out is reported as not proven, so a hostile spec cannot keep the loader busy."""
    with deadline(LOAD_BUDGET):
        _check_conditions(spec, add)


def _check_conditions(spec: Spec, add: Add) -> None:
    p = spec.p
    for i in range(spec.n):
        P = spec.P(i)
        need = max(sp.Integer(1), (sp.Rational(3, 2) + p) / P)
        if not spec.r2 > need:
            add(("design", "r2"), f"r2 = {spec.r2} must exceed max(1, (3/2 + p)/P_{i + 1}) = {need} "
                    f"(p = {p}, P_{i + 1} = {P}), so that 2k_{i + 1} > 1")
            break
    check_powers(spec, add)
    check_cascade(spec, add)
    _check_constants(spec, add)
    horizon = float(spec.horizon)
    ref_ok = _check_reference(spec, horizon, add)
    if spec.deployment is not None:  # the disturbance enters the plant rows: defined and finite like a bound
        why = time_function_problem(spec.deployment.disturbance, (0.0, horizon), spec.real)
        if why is not None:
            add(("deployment", "disturbance"), f"the disturbance: {why}")
    for i, st in enumerate(spec.states):
        for k, piece in enumerate(st.pieces):
            path = ("states", i) if len(st.pieces) == 1 else ("states", i, "bounds", k)
            for w in window(piece, horizon):
                ok = {side: _check_bound(spec, st.name, piece, side, path, w, add)
                      for side in ("lower", "upper") if getattr(piece, side) is not None}
                lo_ok, hi_ok = ok.get("lower", False), ok.get("upper", False)
                if lo_ok and hi_ok:
                    _gap(spec, add, path, piece.upper, piece.lower, w, "upper > lower",
                         f"the boundaries of {st.name} cross (lower >= upper)", f"upper - lower of {st.name}")
                if lo_ok and not st.L_bar > 0:
                    _positivity(add, path + ("L_bar",), piece.lower**2 + st.L_bar, w, "(15)",
                                f"(15) fails: L^2 + L_bar must stay > 0 for {st.name}")
                if hi_ok and not st.H_under < 0:
                    _positivity(add, path + ("H_under",), piece.upper**2 - st.H_under, w, "(15)",
                                f"(15) fails: H^2 - H_under must stay > 0 for {st.name}")
                if i == 0 and hi_ok and ref_ok:
                    _gap(spec, add, ("reference",), piece.upper, spec.reference, w, "H_1 > y_d",
                         f"the reference y_d reaches the upper bound of {st.name}", f"upper of {st.name} - y_d")
                if i == 0 and lo_ok and ref_ok:
                    _gap(spec, add, ("reference",), spec.reference, piece.lower, w, "y_d > L_1",
                         f"the reference y_d reaches the lower bound of {st.name}", f"y_d - lower of {st.name}")
        piece = st.piece_at(0.0)
        x0 = spec.x0[i]
        for bound, sign, word in ((piece.lower, 1, "lower"), (piece.upper, -1, "upper")):
            if bound is None:
                continue
            v = compile_point(bound)(0.0)
            if v != v:
                continue  # undefined at 0: reported with the bound above
            if not sign * (float(x0) - v) > 0:
                add(("plant", "x0", i), f"x0 = {float(x0)} is not strictly inside the {word} bound of "
                        f"{st.name} at t = 0 ({word} = {v:.6g})")
            if spec.deployment is not None:
                lo, hi = spec.deployment.x0_box[i]
                edge = lo if sign > 0 else hi
                if not sign * (edge - v) > 0:
                    add(("deployment", "x0_box"), f"the initial box of {st.name} [{lo:g}, {hi:g}] is not "
                            f"strictly inside its {word} bound at t = 0 ({word} = {v:.6g})")


def _check_constants(spec: Spec, add: Add) -> None:
    """Every number the generated code holds must be a usable literal of the chosen real type."""
    real = spec.real
    for key in ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0"):
        for j, v in enumerate(getattr(spec, key)):
            check_numbers(("design", key), [v], real, add, f"{key}[{j}]: ")
    check_numbers(("design", "r2"), [spec.r2], real, add)
    check_numbers(("design", "g_lower"), [spec.g_lower], real, add)
    check_numbers(("codegen", "safe_u"), [spec.safe_u], real, add)
    check_numbers(("codegen", "theta_min"), [spec.theta_min], real, add)
    if spec.deployment is not None and spec.deployment.u_max is not None:  # the clamp's literal NAME_U_MAX
        check_numbers(("deployment", "u_max"), [sp.Rational(repr(spec.deployment.u_max))], real, add,
                      f"u_max in codegen.real = {real}: ")
    check_numbers(("plant", "x0"), spec.x0, real, add)
    for i, lay in enumerate(spec.fuzzy):
        path = ("design", "fuzzy")
        check_numbers(path, [c for row in lay.centers for c in row], real, add, f"step {i + 1} centers: ")
        check_numbers(path, [s for s in lay.spreads], real, add, f"step {i + 1} spreads: ")
        check_numbers(path, [1 / (s * s) for s in lay.spreads], real, add, f"step {i + 1}, 1/spread^2: ")
    check_expression_numbers(("reference",), spec.reference, real, add)
    for i, st in enumerate(spec.states):
        for k, pc in enumerate(st.pieces):
            base = ("states", i) if len(st.pieces) == 1 else ("states", i, "bounds", k)
            for side in ("lower", "upper"):
                e = getattr(pc, side)
                if e is not None:
                    check_expression_numbers(base + (side,), e, real, add)
    for j, (f, g) in enumerate(zip(spec.plant_f, spec.plant_g, strict=False)):
        check_expression_numbers(("plant", "f", j), f, "double", add)
        check_expression_numbers(("plant", "g", j), g, "double", add)


def _check_reference(spec: Spec, horizon: float, add: Add) -> bool:
    """y_d and the derivatives the law uses (up to order n-1) are defined and representable."""
    d = spec.reference
    ds = []
    for k in range(spec.n):
        why = time_function_problem(d, (0.0, horizon), spec.real)
        if why is not None:
            which = "the reference y_d" if k == 0 else f"the derivative y_d^({k}) of the reference (the law uses it)"
            add(("reference",), f"{which}: {why}")
            return False
        ds.append(d)
        d = sp.diff(d, T)
    if unprintable_power(ds[0]) is not None:
        return True  # y_d itself: reported with its text where it was read (fields.expr, deferred)
    for k, dk in enumerate(ds[1:], start=1):  # what the code evaluates: each derivative the law uses
        bad = unprintable_power(dk)
        if bad is not None:
            add(("reference",), f"the derivative y_d^({k}) of the reference (the law uses it): "
                f"{power_message(bad, str(dk))}")
            return False
    return True


def _check_bound(spec: Spec, name: str, piece: Piece, side: str, path: tuple, w: tuple[float, float],
                 add: Add) -> bool:
    expr = getattr(piece, side)
    why = time_function_problem(expr, w, spec.real)
    if why is None:
        return True
    word = "lower" if side == "lower" else "upper"
    hint = ""
    m = re.search(r"(?:undefined at|near) t = ([-+0-9.e]+)", why)
    if m:
        t = float(m.group(1))
        end = None if piece.end is None else float(piece.end)
        if end is not None and abs(t - end) <= 1e-9 * max(1.0, abs(end)):
            hint = ("; this piece holds up to and including its 'until' (a piece holds for until_(k-1) < t <= "
                    "until_k), so a bound singular there belongs to the next piece")
        elif w[0] < t < w[1] and t < float(spec.horizon):
            hint = (f"; if the bound is meant to switch at t = {t:.6g}, give a piecewise `bounds` entry that switches "
                    "there (bounds: [{until: T, lower: ..., upper: ...}, {lower: ..., upper: ...}]; a piece holds "
                    "for until_(k-1) < t <= until_k, so the next piece may start at its singularity)")
    add(path + (side,), f"the {word} bound of {name}: {why}{hint}")
    return False


# the least gap a - b the generated code can work with, relative to |a| + |b| and absolute: 2^10 units
# in the last place of the real type, and far enough from 0 that (14)'s 1/(H - x)^2 and (33)'s
# powers of it stay finite (double: 2^-42 and 2^-200; float: 2^-13 and 2^-30)
GAP = {"double": (sp.Rational(1, 2**42), sp.Rational(1, 2**200)),
       "float": (sp.Rational(1, 2**13), sp.Rational(1, 2**30))}


def _gap(spec: Spec, add: Add, path: tuple, a: sp.Expr, b: sp.Expr, w: tuple[float, float], what: str,
         message: str, name: str) -> None:
    """a > b over the window, and by a gap the real type holds (else the code sees a = b, or a
    division by the gap overflows): the real-type condition first (it implies the other)."""
    rel, floor = GAP[spec.real]
    # |a| and |b| left unevaluated: the enclosure takes the absolute value of an interval exactly, and
    # sympy's evaluation of Abs would ask the sign of a and b (most of this check's time) for nothing
    held = a - b - rel * (sp.Abs(a, evaluate=False) + sp.Abs(b, evaluate=False)) - floor
    try:
        res = prove_positive(held, w[0], w[1])
    except Unsupported:
        res = None
    except BudgetExceeded:
        raise BudgetExceeded(f"proving that {spec.real} holds the gap {name} ({_where(path)})") from None
    if res is not None and res.status == "proven":
        return
    if not _positivity(add, path, a - b, w, what, message) or res is None:
        return
    if res.status == "violated" and not res.undefined:
        gap = compile_point(a - b)(res.worst_t)
        add(path, f"{name} is {gap:.3g} at t = {res.worst_t:.6g}, which {spec.real} cannot hold as a gap: it "
                  f"must exceed {float(rel):.3g}*(|a| + |b|) + {float(floor):.3g} (1024 units in the last place of "
                  f"{spec.real}, and far from 0), or the code sees both sides equal or overflows dividing by it")
    elif res.status == "inconclusive":
        add(path, f"could not prove that {spec.real} holds the gap {name} on t in [{w[0]:g}, {w[1]:g}] (smallest "
                  f"margin {res.worst_value:.3g} at t = {res.worst_t:.6g}); widen it")


def _where(path: tuple) -> str:
    from hons_codegen.spec.yaml_source import field_name

    return field_name(path) or "the spec"


def _positivity(add: Add, path: tuple, f: sp.Expr, w: tuple[float, float], what: str, message: str) -> bool:
    """Prove f > 0 over the window; record why not and return False otherwise."""
    try:
        res = prove_positive(f, w[0], w[1])
    except Unsupported as exc:
        add(path, f"cannot bound {what} over t in [{w[0]:g}, {w[1]:g}]: {exc}")
        return False
    except BudgetExceeded:  # the loader says the budget ran out, and where; no field is blamed
        raise BudgetExceeded(f"proving {what} on t in [{w[0]:g}, {w[1]:g}] ({_where(path)})") from None
    if res.status == "violated":
        if res.undefined:
            add(path, f"cannot check {what}: it is undefined at t = {res.worst_t:.6g} ({res.undefined})")
        else:
            add(path, f"{message} at t = {res.worst_t:.6g} (first crossing; value there {res.worst_value:.3g})")
    elif res.status == "inconclusive":
        add(path, f"could not prove {what} on t in [{w[0]:g}, {w[1]:g}] (smallest value seen "
                     f"{res.worst_value:.3g} at t = {res.worst_t:.6g}); widen the margin")
    return res.status == "proven"

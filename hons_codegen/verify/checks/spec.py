"""The spec itself over the whole horizon: (12), (13), (15), x(0), y_d, r_2, Assumptions 1-2.

The loader already rejects a spec that breaks these (exit 2); verify re-proves them as checks so
the report shows how each one was established, and so a Spec built in a test (bypassing the
loader) is still caught.
"""

from __future__ import annotations

import math

import sympy as sp

from hons_codegen.numeric.search import g_n_minimum
from hons_codegen.spec.expressions import T, is_odd_rational
from hons_codegen.spec.intervals import Iv as _Iv
from hons_codegen.spec.intervals import Unsupported, compile_interval
from hons_codegen.verify.checks.common import piece_label, positivity_outcome
from hons_codegen.verify.checks.proofs import fmt
from hons_codegen.verify.registry import CONSTRAINTS, EXACT, FAIL, INTERVAL, NUMERIC, PASS, Outcome, Subject, check


@check("spec.powers", "(12)", "p_i are odd rationals >= 1; P_i = p - p_i + 2", CONSTRAINTS)
def powers(subj: Subject):
    spec = subj.spec
    for i, st in enumerate(spec.states):
        p = sp.Rational(st.p)
        P = spec.P(i)
        ok = p >= 1 and is_odd_rational(p) and is_odd_rational(P - 1) and P >= 2
        yield Outcome(PASS if ok else FAIL,
                      f"p_{i + 1} = {p}, P_{i + 1} = {P}, P_{i + 1} - 1 = {P - 1}"
                      + ("" if ok else ": p_i must be a ratio of odd integers >= 1 (then P_i - 1 is odd too)"),
                      EXACT, "rational arithmetic on the spec's exponents", st.name)


@check("spec.r2", "(45)", "r_2 > max{1, (3/2 + p)/P_i}, so 2 k_i = 2(P_i r_2 - p - 1) > 1", CONSTRAINTS)
def r2_condition(subj: Subject):
    spec = subj.spec
    p, r2 = spec.p, spec.r2
    for i in range(spec.n):
        P = spec.P(i)
        need = max(sp.Integer(1), (sp.Rational(3, 2) + p) / P)
        k = P * r2 - p - 1
        ok = r2 > need and 2 * k > 1
        yield Outcome(PASS if ok else FAIL,
                      f"r_2 = {r2} {'>' if r2 > need else '<='} {need} (P_{i + 1} = {P}); 2 k_{i + 1} = {2 * k}"
                      + ("" if ok else ": |e|^(2k) is then not differentiable at e = 0, so alpha_i is not C^1 "
                         "(Remark 10) and the step inequality exponent P_i r_2 falls below p + 1"),
                      EXACT, "rational arithmetic", f"step {i + 1}")


@check("spec.design", "(40), (45), A1", "design constants positive: lambda, sigma, gamma, a, epsilon, delta, "
       "theta(0), g_lower", CONSTRAINTS)
def design_positive(subj: Subject):
    spec = subj.spec
    bad = []
    for name in ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0"):
        for j, v in enumerate(getattr(spec, name)):
            if not v > 0:
                bad.append(f"{name}[{j + 1}] = {v}")
    if not spec.g_lower > 0:
        bad.append(f"g_lower = {spec.g_lower}")
    yield Outcome(FAIL if bad else PASS, ("not positive: " + ", ".join(bad)) if bad else
                  f"all positive; g_lower = {spec.g_lower}", EXACT, "rational comparison")


@check("spec.bounds-order", "(13)", "L_i(t) < H_i(t) over the horizon", CONSTRAINTS)
def bounds_order(subj: Subject):
    spec = subj.spec
    h = float(spec.horizon)
    if not any(pc.lower is not None and pc.upper is not None for st in spec.states for pc in st.pieces):
        yield Outcome(PASS, "no piece has both bounds finite: nothing to order", EXACT, "-")
    for st in spec.states:
        for k, pc in enumerate(st.pieces):
            if pc.lower is None or pc.upper is None:
                continue
            yield positivity_outcome(pc.upper - pc.lower, spec, pc, piece_label(st, k, pc, h), "H - L > 0")


@check("spec.15", "(15)", "L_i(t)^2 + L_bar_i > 0 and H_i(t)^2 - H_under_i > 0 over the horizon", CONSTRAINTS)
def condition_15(subj: Subject):
    spec = subj.spec
    h = float(spec.horizon)
    if all(pc.lower is None and pc.upper is None for st in spec.states for pc in st.pieces):
        yield Outcome(PASS, "no finite bound: (15) is void (xi = x, Remark 9)", EXACT, "-")
    for i, st in enumerate(spec.states):
        for k, pc in enumerate(st.pieces):
            inst = piece_label(st, k, pc, h)
            if getattr(st, "mapping", "umf") != "umf":
                yield _mapping_conditions(spec, i, pc, inst)
                continue
            for bound, const, side in ((pc.lower, st.L_bar, "L"), (pc.upper, -st.H_under, "H")):
                if bound is None:
                    continue
                label = f"{inst}, {side}"
                name = "L^2 + L_bar" if side == "L" else "H^2 - H_under"
                if const > 0:
                    yield Outcome(PASS, f"{name} >= {const} > 0 for every t", EXACT,
                                  "a square plus a positive constant", label)
                else:
                    yield positivity_outcome(bound**2 + const, spec, pc, label, f"{name} > 0")


def _mapping_conditions(spec, i: int, pc, inst: str) -> Outcome:
    """A state on another mapping (docs/mappings.md): that mapping's own conditions instead of (15)."""
    from hons_codegen.derive.mappings import for_state
    from hons_codegen.derive.mappings.applicability import condition_problems

    b = for_state(spec, i)
    tag = f"{inst} [{b.name} {b.mapping.eq}]"
    probs = condition_problems(b, pc, float(spec.horizon), inst)
    conds = ", ".join(c.label for c in b.mapping.conditions) or "none"
    if probs:
        return Outcome(FAIL, "; ".join(probs), INTERVAL, "branch and bound on t (intervals.prove_positive)", tag)
    return Outcome(PASS, f"(15) does not apply to {b.mapping.eq}; its conditions ({conds}) are proved over the "
                   "horizon", INTERVAL if b.mapping.conditions else EXACT,
                   "branch and bound on t (intervals.prove_positive)", tag)


@check("spec.x0-inside", "(13)", "x_i(0) strictly inside its constraint set", CONSTRAINTS)
def x0_inside(subj: Subject):
    spec = subj.spec
    for i, st in enumerate(spec.states):
        pc = st.piece_at(0.0)
        x0 = spec.x0[i]
        parts, ok = [], True
        for bound, sign in ((pc.lower, 1), (pc.upper, -1)):
            if bound is None:
                continue
            gap = sp.nsimplify(sign * (x0 - bound.subs(T, 0)))
            pos = gap.is_positive
            if pos is None:
                pos = float(sp.N(gap, 50)) > 0
            ok = ok and bool(pos)
            parts.append(f"{'x0 - L(0)' if sign > 0 else 'H(0) - x0'} = {sp.N(gap, 6)}")
        yield Outcome(PASS if ok else FAIL, (", ".join(parts) or "unconstrained at t = 0") + ("" if ok else
                      ": x(0) must lie strictly inside (Lemma 6 starts from x_i(0) in A_i)"),
                      EXACT, "the boundaries evaluated exactly at t = 0", st.name)


@check("spec.yd-inside", "(36)", "y_d strictly inside x_1's boundaries, with a margin, over the horizon",
       CONSTRAINTS)
def yd_inside(subj: Subject):
    spec = subj.spec
    st = spec.states[0]
    h = float(spec.horizon)
    yd = spec.reference
    for k, pc in enumerate(st.pieces):
        inst = piece_label(st, k, pc, h)
        if pc.lower is not None:
            yield _margin(positivity_outcome(yd - pc.lower, spec, pc, f"{inst}, y_d - L_1", "y_d - L_1 > 0"))
        if pc.upper is not None:
            yield _margin(positivity_outcome(pc.upper - yd, spec, pc, f"{inst}, H_1 - y_d", "H_1 - y_d > 0"))
        if pc.lower is None and pc.upper is None:
            yield Outcome(PASS, "x_1 unconstrained on this piece: alpha_0 = y_d (Remark 9)", EXACT, "-", inst)


def _margin(o: Outcome) -> Outcome:
    if o.status != PASS:
        return Outcome(o.status, o.detail + "; alpha_0 = (14)(y_d) is then unbounded (or undefined)", o.kind,
                       o.method, o.instance, o.worst)
    return Outcome(o.status, o.detail.replace("proven: value >=", "proven, margin >="), o.kind, o.method,
                   o.instance, o.worst)


@check("spec.yd-smooth", "A2", "y_d and its derivatives up to order n-1 bounded on the horizon", CONSTRAINTS)
def yd_smooth(subj: Subject):
    spec = subj.spec
    d = spec.reference
    h = float(spec.horizon)
    for k in range(spec.n):
        try:
            iv = compile_interval(d, T)(_Iv(0.0, h))
            ok = math.isfinite(iv.lo) and math.isfinite(iv.hi)
            detail = f"y_d^({k}) in [{fmt(iv.lo)}, {fmt(iv.hi)}] on [0, {h:g}]"
        except Unsupported as exc:
            ok, detail = False, f"cannot bound y_d^({k}): {exc}"
        yield Outcome(PASS if ok else FAIL, detail, INTERVAL, "natural interval extension over the whole horizon "
                      "(an enclosure, so finite means bounded)", f"order {k}")
        d = sp.diff(d, T)


@check("plant.g-lower", "A1, (60)", "0 < g_lower <= g_n(x) on the constraint set, for the nominal plant and "
       "every plant parameter in the deployment's uncertainty range", CONSTRAINTS)
def g_lower(subj: Subject):
    """Numeric: the true g_n is unknown; this checks the spec's model (over its uncertainty range)."""
    spec = subj.spec
    unc = spec.deployment.uncertainty if spec.deployment is not None else {}
    gmin, where, method = g_n_minimum(spec, unc, subj.seed)
    tol = 1e-12 * max(1.0, abs(float(spec.g_lower)))
    ok = spec.g_lower > 0 and gmin >= float(spec.g_lower) - tol
    detail = (f"g_lower = {spec.g_lower} <= min g_n = {fmt(gmin)}" if ok else
              f"g_n = {fmt(gmin)} < g_lower = {spec.g_lower}: (60) then does not dominate mu_n g_n u^p_n")
    yield Outcome(PASS if ok else FAIL, detail, NUMERIC, method, worst=where)

"""From (62) to the theorem: (63)-(78), Lemma 1, and the printed formulas that differ.

Two routes are checked apart. Boundedness (and so, by Lemma 6, the constraints) follows from
(64) alone: dV/dt <= -kappa V + Delta'. The fixed-time claim needs (65)-(73) on top, and (68)
is a power bound with r_2 > 1 that holds on no unbounded set.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.derive.fixedtime import least_settling_time, lemma1_T, lemma5_pi, settling_bound
from hons_codegen.derive.mapping import HUND, LBAR, H, L, X
from hons_codegen.verify.checks.common import piece_label, positivity_outcome
from hons_codegen.verify.checks.law import step_quantities
from hons_codegen.verify.checks.proofs import fmt, is_zero, sup_power_gap, to_float
from hons_codegen.verify.registry import (
    CONSTRAINTS,
    ERRATUM,
    EXACT,
    FAIL,
    HOLDS_ON,
    INTERVAL,
    PAPER,
    PASS,
    SETTLING,
    Outcome,
    Subject,
    check,
)

TT, TH = sp.symbols("Theta_tilde Theta", real=True)


# The printed constants of (64)-(68) that the checks test (mutation tests swap them).
def theta_young_rhs(tt: sp.Expr, theta_true: sp.Expr) -> sp.Expr:
    """(64) corrected: Theta~ theta <= -Theta~^2/2 + Theta^2/2, Theta the true weight."""
    return -tt**2 / 2 + theta_true**2 / 2


def r1_constant(r1: sp.Expr) -> sp.Expr:
    """The constant of (65) and (67)."""
    return (1 - r1) * r1 ** (r1 / (1 - r1))


def printed_68_constant(r2: sp.Expr) -> sp.Expr:
    """The constant of (68) as printed."""
    return (1 - r2) * r2 ** (r2 / (1 - r2))


def lambda2_bar(spec) -> sp.Expr:
    """lambda2_bar of (66)."""
    return sp.Min(*spec.lambda2)


@check("bound.64", "(64)", "Theta~ theta <= -Theta~^2/2 + Theta^2/2 with the true weight Theta = Theta~ + theta",
       CONSTRAINTS)
def bound_64(subj: Subject):
    theta_hat = TH - TT
    gap = theta_young_rhs(TT, TH) - TT * theta_hat
    ok = is_zero(gap - theta_hat**2 / 2)
    yield Outcome(PASS if ok else FAIL, "RHS - LHS = theta^2/2 >= 0 (the printed form with theta^2 instead of "
                  "Theta^2 is false, see paper.64-theta)" if ok else f"RHS - LHS = {sp.simplify(gap)} is not a square: "
                  "the inequality is not proven (with theta_hat^2 in place of Theta^2 it is false)", EXACT,
                  "symbolic identity RHS - LHS = (Theta - Theta~)^2/2")


def kappa_of(subj: Subject) -> tuple[sp.Expr, tuple[sp.Expr, ...]]:
    spec = subj.spec
    p = spec.p
    pis = tuple(lemma5_pi(spec.P(j), p, spec.states[j].p, spec.analysis["v"][j]) for j in range(spec.n))
    terms = [spec.lambda1[j] * spec.P(j) / pis[j] for j in range(spec.n)] + list(spec.sigma)
    return sp.Min(*terms), pis


@check("bound.V", "(62)-(64), Lemma 6", "dV/dt <= -kappa V + Delta' with kappa > 0: V, e_i, Theta~_i, alpha_i, u "
       "bounded, so xi_i bounded and (Lemma 6) x_i never leaves its set", CONSTRAINTS)
def bound_V(subj: Subject):
    spec = subj.spec
    kappa, pis = kappa_of(subj)
    ok = bool(kappa.is_positive)
    # lambda_j1 e^P/pi_j >= kappa e^P/P_j and sigma_j Theta~^2/(2 gamma_j) >= kappa Theta~^2/(2 gamma_j)
    for j in range(spec.n):
        ok &= bool((spec.lambda1[j] / pis[j] - kappa / spec.P(j)).is_nonnegative)
        ok &= bool((spec.sigma[j] - kappa).is_nonnegative)
    yield Outcome(PASS if ok else FAIL, f"kappa = min_j min(lambda_j1 P_j/pi_j, sigma_j) = {sp.N(kappa, 6)}; so "
                  "V(t) <= V(0) e^(-kappa t) + Delta'/kappa with Delta' = Delta_0 + sum lambda_j1 v_j/pi_j + "
                  "sum sigma_j Theta_j^2/(2 gamma_j); alpha_i stays bounded because ||Omega||^2 >= 1/m "
                  "(lemma.omega-range). This route needs no step of (65)-(73)", EXACT,
                  "term-by-term comparison of (64) with V = sum e_j^P_j/P_j + Theta~_j^2/(2 gamma_j), exact rationals")


@check("thm.65-67", "(65), (67)", "X^r1 <= X + (1 - r1) r1^(r1/(1-r1)) for X >= 0, r1 in (0, 1)", SETTLING)
def thm_65_67(subj: Subject):
    r1 = subj.spec.analysis["r1"]
    const = r1_constant(r1)
    _, sup = sup_power_gap(sp.Integer(1), r1, sp.Integer(1), sp.Integer(1))
    ok = is_zero(sp.powsimp(sup - const, force=True)) or to_float(const - sup) >= -1e-30
    yield Outcome(PASS if ok else FAIL, f"sup_X (X^r1 - X) = {sp.N(sup, 8)} <= the constant {sp.N(const, 8)} at "
                  f"r1 = {r1}: holds for every X >= 0" if ok else f"the constant {sp.N(const, 8)} is below "
                  f"sup_X (X^r1 - X) = {sp.N(sup, 8)}: false near X = r1^(1/(1-r1))", EXACT,
                  "closed-form supremum (r1 < 1)", f"r1 = {r1}")


@check("thm.66", "(66), (10)", "-sum lambda_j2 e_j^(P_j r2) <= -lambda2_bar (sum e_j^P_j)^r2 / n^(r2-1)", SETTLING)
def thm_66(subj: Subject):
    spec = subj.spec
    lam_bar = lambda2_bar(spec)
    ok = all((lj - lam_bar).is_nonnegative for lj in spec.lambda2) and spec.r2 >= 1
    yield Outcome(PASS if ok else FAIL, f"lambda2_bar = {lam_bar}; e^(P r2) = (e^P)^r2 and (10) with kappa = r2, "
                  f"n = {spec.n} (lemma.4-10)", EXACT, "exact: lambda_j2 >= lambda2_bar and Lemma 4 (10)")


@check("thm.68", "(68)", "X^r2 <= X + (1 - r2) r2^(r2/(1-r2)) for X = sum sigma_j Theta~_j^2/(4 gamma_j) (r2 > 1)",
       SETTLING)
def thm_68(subj: Subject):
    r2 = subj.spec.r2
    printed = printed_68_constant(r2)
    # sup_X (X - X^r2) = -printed: X^r2 >= X + printed everywhere, equality only at X*
    x_star, sup = sup_power_gap(sp.Integer(1), sp.Integer(1), sp.Integer(1), r2)
    tight = to_float(printed + sup) >= -1e-30  # printed >= min_X (X^r2 - X): it holds somewhere
    xs = to_float(x_star)
    witness = 2.0 ** float(r2) - (2.0 + to_float(printed))
    holds_on = (f"with the printed constant {fmt(to_float(printed))} only at the single point X = r2^(-1/(r2-1)) = "
                f"{fmt(xs)}; with the constant c(Xbar) = max(0, Xbar^r2 - Xbar) on the bounded set X <= Xbar, and "
                "on no unbounded set for any constant. Along a trajectory bound.V gives Xbar = (max_j sigma_j/2) "
                "sup_t V(t) <= (max_j sigma_j/2) max(V(0), Delta'/kappa), so (73) holds with Delta + c(Xbar): the "
                "settling time T keeps its value but the residual set then depends on the initial condition")
    detail = (f"false as printed: min_X (X^r2 - X) = {fmt(to_float(-sup))} = the printed constant, so the "
              f"inequality is reversed except at X = {fmt(xs)} (e.g. X = 2: X^r2 - X - c = {fmt(witness)} > 0); "
              "X^r2 outgrows X, so no constant makes it hold for all X")
    yield Outcome(HOLDS_ON if tight else FAIL, detail, EXACT, "closed-form minimum of X^r2 - X (r2 > 1)",
                  f"r2 = {r2}", holds_on=holds_on)


@check("thm.70", "(69)-(70)", "lambda1_hat, lambda2_hat are the minima that turn (69) into (70)", SETTLING)
def thm_70(subj: Subject):
    spec = subj.spec
    sb = settling_bound(spec)
    r1, r2, n = sb.r1, sb.r2, spec.n
    pis = [lemma5_pi(spec.P(j), spec.p, spec.states[j].p, spec.analysis["v"][j]) for j in range(n)]
    l1 = sp.Min(*[(spec.lambda1[j] * spec.P(j) / pis[j]) ** r1 for j in range(n)],
                *[(spec.sigma[j] / 2) ** r1 for j in range(n)])
    l2 = sp.Min(*[sp.Min(*spec.lambda2) * spec.P(j) ** r2 / n ** (r2 - 1) for j in range(n)],
                *[(spec.sigma[j] / 2) ** r2 / n ** (r2 - 1) for j in range(n)])
    ok = abs(to_float(l1 - sb.lambda1)) < 1e-30 and abs(to_float(l2 / 2 ** (r2 - 1) - sb.lambda2)) < 1e-30
    ok = ok and bool(l1.is_positive) and bool(l2.is_positive)
    yield Outcome(PASS if ok else FAIL, f"lambda1_hat = {sp.N(l1, 6)}, lambda2_hat = {sp.N(l2, 6)} (min over the "
                  "coefficients; s^r increasing); fixedtime.settling_bound agrees" if ok else
                  "fixedtime.settling_bound does not match the minima of (70)", EXACT,
                  "coefficientwise comparison sum c_j y_j >= min_j c_j sum y_j, raised to r1 and r2; independent "
                  "recomputation")


@check("thm.73", "(71)-(73)", "V^r1 and V^r2 bounded by the two halves: lambda1 = lambda1_hat, lambda2 = "
       "lambda2_hat/2^(r2-1)", SETTLING)
def thm_73(subj: Subject):
    sb = settling_bound(subj.spec)
    ok = bool(sb.lambda1.is_positive) and bool(sb.lambda2.is_positive)
    yield Outcome(PASS if ok else FAIL, f"(71) is (10) with kappa = r1, n = 2; (72) is (10) with kappa = r2, n = 2 "
                  f"(lemma.4-10); lambda1 = {sp.N(sb.lambda1, 6)}, lambda2 = {sp.N(sb.lambda2, 6)}", EXACT,
                  "Lemma 4 (10) instances")


@check("lemma.1", "(4), (74)-(76)", "T <= 1/(lambda1 eta (1 - r1)) + 1/(lambda2 eta (r2 - 1)), and the least "
       "such bound (Aldana-Lopez et al. 2019)", SETTLING)
def lemma_1(subj: Subject):
    sb = settling_bound(subj.spec)
    a, b, v = sp.symbols("a b V", positive=True)
    r1, r2, eta = sb.r1, sb.r2, sb.eta
    split = sp.integrate(1 / (a * v**r1), (v, 0, 1)) + sp.integrate(1 / (b * v**r2), (v, 1, sp.oo))
    ok = is_zero(sp.simplify(split - lemma1_T(a, b, r1, r2)))
    T76 = to_float(sb.T)
    Tl = to_float(least_settling_time(eta * sb.lambda1, eta * sb.lambda2, r1, r2))
    ok = ok and Tl <= T76 * (1 + 1e-12)
    yield Outcome(PASS if ok else FAIL, f"outside the residual set (75), dV/dt <= -eta(lambda1 V^r1 + lambda2 V^r2), "
                  f"whose settling time is <= int_0^1 dV/(a V^r1) + int_1^oo dV/(b V^r2) = (4); T (76) = {fmt(T76)} s, "
                  f"least upper bound for the same inequality {fmt(Tl)} s", EXACT,
                  "symbolic integrals with the spec's r1, r2; closed-form least bound (Gamma functions)")


@check("thm.tracking", "Theorem part 2)", "e_1 = Q z_1 with the paper's Q, and Q bounded away from 0 "
       "(what 'z_1 small when e_1 small' needs)", SETTLING)
def tracking(subj: Subject):
    spec, d = subj.spec, subj.derivation
    st = spec.states[0]
    sb = d.states[0]
    y = sp.Symbol("y", real=True)
    h = float(spec.horizon)
    for k, pb in enumerate(sb.pieces):
        inst = piece_label(st, k, pb.piece, h)
        rep = {d.x[0]: X}
        for q in pb.bounds:
            rep[q.symbol] = L if q.symbol.name.startswith("L_") else H
        xi = next(q.expr for q in pb.values if q.symbol == d.xi[0]).subs(rep, simultaneous=True)
        kind = pb.piece.kind
        if getattr(st, "mapping", "umf") != "umf" and kind != "none":
            yield _tracking_other(subj, pb, inst)
            continue
        if kind != "two-sided":
            yield Outcome(PASS, f"{kind}: Q = (xi(x) - xi(y_d))/(x - y_d) >= 1/2 (a mean of mu > 1/2)" if kind != "none"
                          else "unconstrained: e_1 = z_1 (Q = 1)", EXACT, "-", inst)
            continue
        Q = ((H**2 - HUND) / ((H - X) * (H - y)) + (L**2 + LBAR) / ((y - L) * (X - L))) / 2
        Q = Q.subs({LBAR: st.L_bar, HUND: st.H_under})
        ok = is_zero(sp.together(xi - xi.subs(X, y) - Q * (X - y)))
        if not ok:
            yield Outcome(FAIL, "e_1 != Q z_1 with the printed Q", EXACT, "symbolic identity", inst)
            continue
        lo, hi = pb.piece.lower, pb.piece.upper
        qmin = (lo**2 + st.L_bar + hi**2 - st.H_under) / (2 * (hi - lo) ** 2)
        o = positivity_outcome(qmin, spec, pb.piece, inst, "Q >= (L^2 + L_bar + H^2 - H_under)/(2(H - L)^2) > 0")
        yield Outcome(o.status, "e_1 = Q z_1 exactly (the paper says 'Q is bounded'; what is needed is Q bounded "
                      "below): " + o.detail, EXACT + " + " + INTERVAL, o.method, inst, worst=o.worst)


def _tracking_other(subj: Subject, pb, inst: str) -> Outcome:
    """Another mapping on x_1: e_1 = Q z_1 with Q = (xi(x) - xi(y_d))/(x - y_d), a mean of mu on
    [y_d, x]; Q > 0 wherever mu > 0 on the whole set (proved by intervals, derive.mappings.sets)."""
    from hons_codegen.derive.mappings import for_state
    from hons_codegen.derive.mappings.questions import NO, mu_sign
    from hons_codegen.spec.model import window

    b = for_state(subj.spec, 0)
    ws = window(pb.piece, float(subj.spec.horizon))
    tag = f"{inst} [{b.name} {b.mapping.eq}]"
    if not ws:
        return Outcome(PASS, "the piece does not meet the horizon", EXACT, "-", tag)
    vanish, _mono, sign = mu_sign(b.form(pb.piece.kind).mu.subs(b.subs), pb.piece, ws[0])
    ok = vanish.verdict == NO and sign.status == "proven" and sign.sign > 0
    return Outcome(PASS if ok else FAIL, "e_1 = Q z_1 with Q a mean of mu_1 between y_d and x_1: " + (
        "Q > 0 since mu_1 > 0 on the whole set" if ok else f"Q may vanish or change sign ({vanish.detail}): e_1 = 0 "
        "then does not imply y = y_d"), INTERVAL,
        "sign of mu_1 by interval branch-and-bound (derive.mappings.sets)", tag)


# ---------------------------------------------------------------- errata of the printed paper

@check("paper.44", "(44)", "printed Lambda_1 = G_1^(1/P_1) (the tool uses (53): G_1^(1/p_1))", PAPER)
def paper_44(subj: Subject):
    spec = subj.spec
    i = 0
    P, p_i = spec.P(i), spec.states[i].p
    if P == p_i or spec.n == 1:
        yield Outcome(PASS, f"P_1 = p_1 = {P}: the printed exponent coincides", EXACT, "-")
        return
    lam1 = spec.lambda1[0]
    r = p_i / P
    if r > 1:
        verdict = ("(46) would still hold, with slack, because G_1 >= lambda_11 >= 1" if lam1 >= 1 else
                   f"(46) would fail where G_1 < 1 (G_1 >= lambda_11 = {lam1})")
    else:
        verdict = "(46) would fail wherever G_1 > 1" + (", i.e. everywhere" if lam1 >= 1 else "")
    yield Outcome(ERRATUM, f"with Lambda_1 = G_1^(1/P_1), e^(P-1) alpha_1^p_1 = -G_1^(p_1/P_1) |e|^(p+1) (p_1/P_1 = "
                  f"{r}), not -G_1 |e|^(p+1) as (46) uses; for this spec {verdict}. (46) itself also prints "
                  "alpha_1^P_1 for alpha_1^p_1", EXACT, "exponent arithmetic",
                  )


@check("paper.41-psi", "(41), (51)", "printed psi_i uses (p+2) and the exponent (p+1)/(p+2)", PAPER)
def paper_41(subj: Subject):
    spec, d = subj.spec, subj.derivation
    p = spec.p
    if spec.n == 1:
        yield Outcome(PASS, "n = 1: no virtual-control step, (41) does not occur", EXACT, "-")
    for i in range(spec.n - 1):
        p_i = spec.states[i].p
        Xi = p_i * (2 ** (p_i - 2) + 2)
        c_star = ((p + 2) / p) ** (p * (p + 2) / (2 * (p + 1)))
        lam_min = (spec.lambda1[i]) ** (1 / p_i)  # G_i >= lambda_i1
        c_min = Xi * lam_min ** (p_i - 1)
        qs = step_quantities(d, i)
        assert qs  # the step exists
        bad = to_float(c_min) > to_float(c_star)
        yield Outcome(ERRATUM, f"Young gives c|e_i|^p|e_(i+1)| <= p/(p+1) c^((p+1)/p) |e_i|^(p+1) + 1/(p+1) "
                      "|e_(i+1)|^(p+1); the printed (p+2)/(p+1) c^((p+1)/(p+2)) is smaller for c > "
                      f"{fmt(to_float(c_star))}; "
                      f"here c = Xi Lambda^(p_i-1) >= {fmt(to_float(c_min))}, so the printed psi_{i + 1} is "
                      f"{'too small in every state' if bad else 'large enough on the law range'}. Harmless for the "
                      "law: psi_i only enters f_bar_i, which the fuzzy system approximates (step.41 checks the "
                      "corrected psi_i). The printed 'pi_1' there stands for Lambda_1", EXACT,
                      "closed-form comparison of the two constants", f"step {i + 1}")


@check("paper.64-theta", "(64), (69)", "printed Theta~ theta <= -Theta~^2/2 + theta^2/2 (estimate, not true weight)",
       PAPER)
def paper_64(subj: Subject):
    v = {TT: 1, TH: 2}  # Theta~ = 1, theta = Theta - Theta~ = 1
    lhs = (TT * (TH - TT)).subs(v)
    rhs = (-TT**2 / 2 + (TH - TT) ** 2 / 2).subs(v)
    yield Outcome(ERRATUM, f"false as printed: Theta~ = theta = 1 gives {lhs} <= {rhs}; it holds with the true "
                  "weight Theta (bound.64), so Delta in (69) contains sum sigma_j Theta_j^2/(2 gamma_j) (unknown "
                  "constants), not the printed sum sigma_j Theta~_j^2/(2 gamma_j) (a state)", EXACT, "counterexample")


@check("paper.77", "(77)", "printed |e_i| <= P_i Vbar^(1/p_i) (from V >= e_i^P_i/P_i it is (P_i Vbar)^(1/P_i))",
       PAPER)
def paper_77(subj: Subject):
    spec = subj.spec
    for i in range(spec.n):
        P, p_i = spec.P(i), spec.states[i].p
        if P == p_i:
            yield Outcome(PASS, "P_i = p_i: the printed and the correct bound agree", EXACT, "-", f"step {i + 1}")
            continue
        # printed >= correct  <=>  P V^(1/p_i) >= (P V)^(1/P)  <=>  V^(1/p_i - 1/P) >= P^(1/P - 1)
        v_star = P ** ((1 / P - 1) / (1 / p_i - 1 / P))
        assert is_zero(P * v_star ** (1 / p_i) - (P * v_star) ** (1 / P)) or \
            abs(to_float(P * v_star ** (1 / p_i) - (P * v_star) ** (1 / P))) < 1e-25
        where = f"V <= {sp.N(v_star, 6)}" if p_i > P else f"V >= {sp.N(v_star, 6)}"
        yield Outcome(ERRATUM, f"the printed bound is an upper bound of |e_{i + 1}| only for {where}; the tool "
                      "reports (P_i Vbar)^(1/P_i)", EXACT, "solve P V^(1/p_i) = (P V)^(1/P_i)", f"step {i + 1}")


@check("paper.typos", "(39), (46), (49), (57), (67)-(72)", "misprints the tool reads as intended", PAPER)
def paper_typos(subj: Subject):
    yield Outcome(ERRATUM, "(39): e_1^(p_1+1) for e_1^(p+1); (46): alpha_1^P_1 for alpha_1^p_1; (49): xi_(i+1)^P_i, "
                  "alpha_i^P_i for ^p_i; (57): lambda_n1 eps_n for lambda_n2 eps_n; (67), (68), (70)-(72): 4 lambda_j "
                  "and 2 lambda_j for 4 gamma_j and 2 gamma_j; (69): Theta~_j^2 in Delta for Theta_j^2 "
                  "(paper.64-theta)",
                  "reading", "each misprint read against the step it belongs to")

"""The generated law against the steps of Sec. III-B that it must satisfy: (36), (40)-(41),
(45)-(46), (50)-(55), (58)-(62).

Every check reads the derivation's own quantities (what the C and Python code compute), with the
other quantities of the step kept as symbols: phi_i is whatever phi_i is in (46), and the Young
check asks whether it is the right phi_i. So swapping one quantity fails one check.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.derive.derivation import Derivation, Quantity
from hons_codegen.derive.mapping import H, L, X
from hons_codegen.spec.expressions import AbsPow, OddPow
from hons_codegen.verify.checks.mapping import consts_of, form_of
from hons_codegen.verify.checks.printed import same
from hons_codegen.verify.checks.proofs import fmt, is_zero, rewrite_powers, search_max, show, sup_power_gap, to_float
from hons_codegen.verify.registry import CONSTRAINTS, EXACT, FAIL, NUMERIC, PASS, Outcome, Subject, check

S = sp.Symbol("s", positive=True)  # |e_i|
W = sp.Symbol("w", nonnegative=True)  # g_n = g_lower (1 + w)
PSI = sp.Symbol("Psi", positive=True)
DELTA = sp.Symbol("delta", positive=True)
EPS = sp.Symbol("epsbar", positive=True)
C = sp.Symbol("c", positive=True)


def young_eps_terms(P: sp.Expr, eps: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(40): e^(P-1) eps <= coeff e^P + const with (coeff, const) = ((P-1)/P, eps^P/P)."""
    return (P - 1) / P, eps**P / P


def step_quantities(d: Derivation, i: int) -> dict[str, Quantity]:
    return {it.name: it for it in d.steps[i].items if isinstance(it, Quantity)}


def resolve(expr: sp.Expr, qs: dict[str, Quantity], keep: set[sp.Symbol]) -> sp.Expr:
    """Substitute the step's quantities into expr until only inputs and ``keep`` remain."""
    table = {q.symbol: q.expr for q in qs.values() if q.symbol not in keep}
    for _ in range(len(table) + 1):
        new = expr.subs(table)
        if new == expr:
            return new
        expr = new
    return expr


def _lemma4_bracket(s: sp.Expr, k: sp.Expr, eps: sp.Expr) -> sp.Expr:
    """chi - eps - chi^2/sqrt(chi^2 + eps^2) with chi = s^k: < 0 by Lemma 4 (9)."""
    chi = s**k
    return chi - eps - chi**2 / sp.sqrt(chi**2 + eps**2)


@check("law.errors", "(36)", "e_i = xi_i - alpha_(i-1)", CONSTRAINTS)
def errors(subj: Subject):
    d = subj.derivation
    for i in range(subj.spec.n):
        q = step_quantities(d, i)[f"e_{i + 1}"]
        want = d.xi[i] - d.alpha[i]
        ok = is_zero(q.expr - want)
        yield Outcome(PASS if ok else FAIL, f"e_{i + 1} = {show(q.expr)}", EXACT, "symbolic difference",
                      f"step {i + 1}")


@check("law.mu-n", "(33), (60)", "mu_n in the control law is d xi_n/d x_n, i.e. (33) (or the state's mapping's)",
       CONSTRAINTS)
def mu_n(subj: Subject):
    d, spec = subj.derivation, subj.spec
    sb = d.states[-1]
    st = spec.states[-1]
    for k, pb in enumerate(sb.pieces):
        rep = {d.x[-1]: X}
        for q in pb.bounds:
            rep[q.symbol] = L if q.symbol.name.startswith("L_") else H
        xi = next(q.expr for q in pb.values if q.symbol == d.xi[-1]).subs(rep, simultaneous=True)
        mu = next(q.expr for q in pb.values if q.symbol == d.mu_n).subs(rep, simultaneous=True)
        form = form_of(subj, spec.n - 1, pb.piece.kind).mu.subs(consts_of(subj, spec.n - 1), simultaneous=True)
        ok1 = same(sp.diff(xi, X), mu)
        ok2 = same(mu, form)
        detail = (f"mu_{spec.n} = {show(mu)}" + ("" if ok1 else "; it is not d xi/dx of the law's xi")
                  + ("" if ok2 else "; it is not the mapping's mu ((33) for (14))"))
        yield Outcome(PASS if ok1 and ok2 else FAIL, detail, EXACT, "symbolic derivative and difference",
                      f"{st.name}, piece {k + 1}" if len(sb.pieces) > 1 else st.name)


@check("law.lambda-exponent", "(53), (60) vs printed (44)", "Lambda_i^p_i = G_i (i < n), Lambda_n^p_n = "
       "G_n/(mu_n g_lower): the exponent is 1/p_i", CONSTRAINTS)
def lambda_exponent(subj: Subject):
    d, spec = subj.derivation, subj.spec
    for i in range(spec.n):
        qs = step_quantities(d, i)
        k = i + 1
        lam = qs[f"Lambda_{k}"]
        target = qs[f"gain_{k}"].symbol if i == spec.n - 1 else qs[f"G_{k}"].symbol
        p_i = spec.states[i].p
        lam_e = lam.expr
        ok = is_zero(lam_e**p_i - target)
        detail = f"Lambda_{k} = {show(lam_e)}, p_{k} = {p_i}"
        if not ok:
            P = spec.P(i)
            hint = " (the printed (44) exponent 1/P_i)" if is_zero(lam_e - target ** (1 / P)) else ""
            detail += (f": Lambda^p = {show(sp.simplify(lam_e**p_i))} is not {target}{hint}; e^(P-1) alpha^p then "
                       "is not -G e^(p+1), which is how (46)/(62) are obtained")
        yield Outcome(PASS if ok else FAIL, detail, EXACT, "symbolic power of the law's Lambda_i", f"step {k}")


@check("law.young-phi", "(40), (50), (58)", "the Young step behind phi_i: sup_e (Psi_i |e|^(P_i-1) - phi_i "
       "|e|^(p+1)) = delta_i exactly", CONSTRAINTS)
def young_phi(subj: Subject):
    d, spec = subj.derivation, subj.spec
    p = spec.p
    for i in range(spec.n):
        qs = step_quantities(d, i)
        k = i + 1
        psi, phi = qs[f"Psi_{k}"].symbol, qs[f"phi_{k}"]
        P = spec.P(i)
        A = phi.expr.subs(psi, PSI)
        if not A.free_symbols <= {PSI}:
            yield Outcome(FAIL, f"phi_{k} = {show(phi.expr)} depends on more than Psi_{k}", EXACT, "-", f"step {k}")
            continue
        s_star, sup = sup_power_gap(PSI, P - 1, A, p + 1)
        gap = sp.simplify(sp.powsimp(sp.expand_power_base(sup - spec.delta[i], force=True), force=True))
        method = ("closed-form supremum of h(s) = Psi s^a - phi s^b (a = P_i - 1 < b = p + 1): one critical "
                  "point s* = (a Psi/(b phi))^(1/(b-a)), h(s*) = Psi s*^a (b - a)/b, for every Psi > 0")
        if gap == 0:
            yield Outcome(PASS, f"phi_{k} = {show(phi.expr)}: sup = delta_{k} = {spec.delta[i]} for every Psi_{k} "
                          f"(attained at |e| = {show(sp.simplify(s_star))})", EXACT, method, f"step {k}")
            continue
        vals = [(v, to_float(sup.subs(PSI, v))) for v in (sp.Rational(1, 10), 1, 10, 1000)]
        worst = max(vals, key=lambda z: z[1])
        bad = worst[1] > float(spec.delta[i]) * (1 + 1e-12)
        detail = (f"phi_{k} too small: sup = {fmt(worst[1])} > delta_{k} = {spec.delta[i]} at Psi = {worst[0]}"
                  if bad else f"phi_{k} is not the tight constant: sup = {show(sp.simplify(sup))} != delta_{k}"
                  " (then (40) holds with a different delta, not the one the analysis uses)")
        yield Outcome(FAIL, detail, EXACT, method, f"step {k}", worst=f"sup at Psi = {worst[0]}: {fmt(worst[1])}")


@check("law.fuzzy-young", "(40), (50), (58)", "e^(P-1) Upsilon^T Omega <= |e|^(P-1) Theta~/(4a||Omega||^2) + "
       "|e|^(P-1) Psi_i with the law's Psi_i", CONSTRAINTS)
def fuzzy_young(subj: Subject):
    d, spec = subj.derivation, subj.spec
    A, B, a = sp.symbols("A B a", positive=True)
    square = A**2 / (4 * a * B**2) + a * B**4 - A * B - (A / (2 * sp.sqrt(a) * B) - sp.sqrt(a) * B**2) ** 2
    generic_ok = is_zero(square)
    for i in range(spec.n):
        qs = step_quantities(d, i)
        k = i + 1
        psi = qs[f"Psi_{k}"].expr
        th, om = d.theta[i], d.omega2[i]
        a_i = spec.a[i]
        need = a_i + th / (4 * a_i * om)  # what ||Upsilon|| ||Omega|| <= Theta/(4a||Omega||^2) + a needs
        slack = sp.simplify((psi - need) * 4 * a_i * om)
        ok = generic_ok and is_zero(slack - (sp.sqrt(1 + th**2) - th))
        method = ("exact: ||U|| ||O|| <= ||U||^2/(4a||O||^2) + a||O||^4 (a completed square) <= Theta/(4a||O||^2) + a "
                  "as ||O||^2 <= 1; then Theta = Theta~ + theta and theta < sqrt(1 + theta^2)")
        if ok:
            yield Outcome(PASS, f"Psi_{k} - a - theta/(4a||O||^2) = (sqrt(1+theta^2) - theta)/(4a||O||^2) > 0",
                          EXACT, method, f"step {k}")
            continue
        f = sp.lambdify([th, om], -(psi - need), "math")
        m = len(spec.fuzzy[i].centers)
        val, pt = search_max(lambda v, f=f: f(*v), [(1e-6, 1e6), (1.0 / m, 1.0)], n=600, seed=subj.seed)
        where = f"theta = {fmt(pt[0])}, ||Omega||^2 = {fmt(pt[1])}"
        if val > 0:
            yield Outcome(FAIL, f"Psi_{k} = {show(psi)} is below a + theta/(4a||Omega||^2) by {fmt(val)} at {where}",
                          NUMERIC, method, f"step {k}", worst=where)
        else:
            yield Outcome(PASS, f"Psi_{k} = {show(psi)} is not the paper's Psi but dominates it (no point below "
                          "found)", NUMERIC, method + "; numeric: log-uniform sampling theta in [1e-6, 1e6], "
                          "||Omega||^2 in [1/m, 1], Nelder-Mead polish", f"step {k}", worst=where)


@check("law.young-eps", "(40), (50), (58)", "e^(P-1) eps(Z) <= (P-1)/P e^P + epsbar^P/P for the spec's P_i",
       CONSTRAINTS)
def young_eps(subj: Subject):
    spec = subj.spec
    for P in sorted({spec.P(i) for i in range(spec.n)}):
        coeff, const = young_eps_terms(P, EPS)
        _, sup = sup_power_gap(EPS, P - 1, coeff, P)
        ok = is_zero(sp.powsimp(sup - const, force=True))
        yield Outcome(PASS if ok else FAIL, f"sup_s (epsbar s^{P - 1} - {(P - 1) / P} s^{P}) = "
                      f"{show(sp.simplify(sup))}", EXACT, "closed-form supremum (one critical point)", f"P = {P}")


@check("law.adaptive", "(45), (54), (61)", "the adaptive law cancels the Theta~ term: |e|^(P-1) Theta~/(4a||O||^2)"
       " - Theta~ theta_dot/gamma = sigma Theta~ theta/gamma", CONSTRAINTS)
def adaptive(subj: Subject):
    d, spec = subj.derivation, subj.spec
    tt = sp.Symbol("Theta_tilde", real=True)
    for i in range(spec.n):
        k = i + 1
        qs = step_quantities(d, i)
        td = qs[f"theta_dot_{k}"].expr
        e = d.e[i]
        P = spec.P(i)
        lhs = AbsPow(e, P - 1) * tt / (4 * spec.a[i] * d.omega2[i]) - tt * td / spec.gamma[i]
        rhs = spec.sigma[i] * tt * d.theta[i] / spec.gamma[i]
        ok = is_zero(lhs - rhs)
        yield Outcome(PASS if ok else FAIL, f"theta_dot_{k} = {show(td)}" + ("" if ok else
                      ": the Theta~ term of (42) is not cancelled, so (47) does not follow"), EXACT,
                      "symbolic difference", f"step {k}")


@check("step.41", "(41), (51), (7)", "e_i^(P_i-1)(xi_(i+1)^p_i - alpha_i^p_i) <= (p_i+1)/(p+1) e_(i+1)^(p+1) + "
       "psi_i e_i^(p+1), with psi_i from Lemma 3 (7) and two Young steps", CONSTRAINTS)
def step_41(subj: Subject):
    d, spec = subj.derivation, subj.spec
    p = spec.p
    if spec.n == 1:
        yield Outcome(PASS, "n = 1: there is no virtual control step", EXACT, "-")
    for i in range(spec.n - 1):
        k = i + 1
        qs = step_quantities(d, i)
        P, p_i = spec.P(i), spec.states[i].p
        Xi = p_i * (2 ** (p_i - 2) + 2)
        lam = qs[f"Lambda_{k}"].symbol
        alpha = qs[f"alpha_{k}"].expr
        notes, ok = [], True
        # |alpha_i| = Lambda_i |e_i| (alpha_i = -Lambda_i e_i, Lambda_i > 0)
        good = is_zero(sp.Abs(alpha.subs(d.e[i], S)) - lam * S)
        ok &= good
        notes.append("|alpha| = Lambda |e|" if good else f"alpha_{k} = {show(alpha)} is not -Lambda e")
        # exponent bookkeeping: (P_i - 1) + (p_i - 1) = p, and P_(i+1) - 1 + p_(i+1) = p + 1
        good = (P - 1) + (p_i - 1) == p and spec.P(i + 1) - 1 + spec.states[i + 1].p == p + 1
        ok &= good
        notes.append("exponents add up" if good else "exponent bookkeeping fails")
        # Young 1: Xi t^(P-1) <= A1 t^(p+1) + p_i/(p+1), A1 = (P-1)/(p+1) Xi^((p+1)/(P-1)); proven for
        # every Xi > 0 (a symbol), which avoids deciding equalities of algebraic numbers
        A1 = (P - 1) / (p + 1) * C ** ((p + 1) / (P - 1))
        _, sup1 = sup_power_gap(C, P - 1, A1, p + 1)
        good = is_zero(sup1 - p_i / (p + 1))
        A1 = A1.subs(C, Xi)
        ok &= good
        # Young 2: c t^p <= A2 t^(p+1) + 1/(p+1), A2 = p/(p+1) c^((p+1)/p), c = Xi Lambda^(p_i-1)
        A2 = p / (p + 1) * C ** ((p + 1) / p)
        _, sup2 = sup_power_gap(C, p, A2, p + 1)
        good2 = is_zero(sup2 - 1 / (p + 1))
        ok &= good2
        notes.append("Young constants tight" if good and good2 else "a Young constant is wrong")
        psi = A1 + A2.subs(C, Xi * lam ** (p_i - 1))
        yield Outcome(PASS if ok else FAIL, "; ".join(notes) + f"; psi_{k} = {show(psi)} (only in f_bar, which the "
                      "fuzzy system absorbs)", EXACT, "Lemma 3 (7) (lemma.3-7) with m = xi_(i+1), n = alpha_i; "
                      "Young with exponents ((p+1)/(P-1), (p+1)/p_i) and ((p+1)/p, p+1) as closed-form suprema",
                      f"step {k}")


@check("step.46", "(46), (55), (62)", "the step inequality for the generated alpha_i / u: e^(P-1) alpha^p <= "
       "-lambda1 e^(p+1) - phi e^(p+1) + lambda2 eps e^(p+1) - lambda2 |e|^(P r2)", CONSTRAINTS)
def step_46(subj: Subject):
    d, spec = subj.derivation, subj.spec
    p, r2 = spec.p, spec.r2
    for i in range(spec.n):
        k = i + 1
        last = i == spec.n - 1
        qs = step_quantities(d, i)
        P, p_i = spec.P(i), spec.states[i].p
        kk = P * r2 - p - 1
        phi = qs[f"phi_{k}"].symbol
        keep = {phi, d.e[i], d.mu_n}
        law = resolve((qs["u"] if last else qs[f"alpha_{k}"]).expr, qs, keep)
        G = resolve(qs[f"G_{k}"].expr, qs, keep)
        lam1, lam2, eps = spec.lambda1[i], spec.lambda2[i], spec.epsilon[i]
        ok, notes = True, []
        worst = None
        for sign in (1, -1):
            e = sign * S
            if last:
                lhs = OddPow(e, P - 1) * d.mu_n * spec.g_lower * (1 + W) * OddPow(law.subs(d.e[i], e), p_i)
            else:
                lhs = OddPow(e, P - 1) * OddPow(law.subs(d.e[i], e), p_i)
            rhs = (-lam1 - phi + lam2 * eps) * S ** (p + 1) - lam2 * S ** (P * r2)
            gap = rewrite_powers(lhs - rhs)  # must be <= 0
            rest = gap - lam2 * S ** (p + 1) * _lemma4_bracket(S, kk, eps)
            if last:
                rest = rest + W * rewrite_powers(G.subs(d.e[i], e)) * S ** (p + 1)
            if is_zero(rest):
                continue
            ok = False
            f = sp.lambdify([S, phi, W, d.mu_n], gap, "math")
            val, pt = search_max(lambda v, f=f: f(*v), [(1e-4, 1e3), (1e-3, 1e4), (1e-6, 1e2), (1e-2, 1e2)],
                                 n=500, seed=subj.seed)
            where = f"e = {sign * pt[0]:.6g}, phi = {fmt(pt[1])}" + (f", g_n/g_lower = {fmt(1 + pt[2])}, "
                                                                    f"mu_n = {fmt(pt[3])}" if last else "")
            worst = f"largest LHS - RHS found {fmt(val)} at {where}"
            notes.append(f"e {'>' if sign > 0 else '<'} 0: violated, LHS - RHS = {fmt(val)} at {where}" if val > 0
                         else f"e {'>' if sign > 0 else '<'} 0: the law does not reduce to the form the proof "
                         f"needs (LHS - RHS - lambda2 e^(p+1) B != {'-w G e^(p+1)' if last else '0'}); no violation "
                         "found numerically, but it is not proven")
        method = ("exact: e = +-s, s > 0; e^(P-1) alpha^p = -Lambda^p s^(p+1) = -G s^(p+1), so LHS - RHS = "
                  "lambda2 s^(p+1) B(s^k)" + (" - w G s^(p+1) with g_n = g_lower (1 + w), w >= 0" if last else "")
                  + ", B(chi) = chi - eps - chi^2/sqrt(chi^2 + eps^2) < 0 by Lemma 4 (9) (lemma.4-9); "
                  f"k_{k} = P_{k} r2 - p - 1 = {kk}")
        yield Outcome(PASS if ok else FAIL, f"holds for every e, theta, ||Omega||^2{', g_n >= g_lower' if last else ''}"
                      if ok else "; ".join(notes), EXACT, method, f"step {k}", worst=worst,
                      eq="(62)" if last else ("(46)" if i == 0 else "(55)"))

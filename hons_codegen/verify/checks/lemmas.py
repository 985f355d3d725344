"""Lemmas 2-5 of the paper, instantiated with the spec's exponents.

Each lemma is proven exactly for the instances the argument uses (closed-form suprema, a
polynomial with positive coefficients, the sign of a second derivative), and then sampled so
the report also shows the worst value found.
"""

from __future__ import annotations

import math
import random

import sympy as sp

from hons_codegen.derive.fixedtime import lemma5_pi
from hons_codegen.verify.checks.proofs import fmt, is_zero, log_uniform, sup_power_gap
from hons_codegen.verify.registry import CONSTRAINTS, EXACT, FAIL, PASS, Outcome, Subject, check

_EXACT_NUM = "exact symbolic + numeric sampling"


# The constants each lemma claims, as printed; the checks test these (mutation tests swap them).
def lemma3_xi(p: sp.Expr) -> sp.Expr:
    """Xi of Lemma 3 (7)."""
    return p * (2 ** (p - 2) + 2)


def lemma3_8_constant(x: sp.Expr, y: sp.Expr, gamma: sp.Expr, zeta: sp.Expr) -> sp.Expr:
    """The coefficient of |n|^(x+y) in Lemma 3 (8)."""
    return y * gamma ** ((x + y) / y) * zeta ** (-x / y) / (x + y)


def lemma4_rhs(chi: float, eps: float) -> float:
    """The right side of Lemma 4 (9)."""
    return eps + chi * chi / math.sqrt(chi * chi + eps * eps)


def lemma4_10_constant(n: int, kappa: float) -> float:
    """max{1, n^(kappa - 1)} of Lemma 4 (10)."""
    return max(1.0, float(n) ** (kappa - 1))


def omega_claimed(m: int) -> tuple[sp.Expr, sp.Expr]:
    """The range of ||Omega||^2 the law relies on: [1/m, 1]."""
    return sp.Rational(1, m), sp.Integer(1)


def _lemma3_ratio(p: float, Xi: float, d: float) -> float:
    """LHS/RHS of (7) at n = 1, m = 1 + d (homogeneity and oddness reduce (7) to this)."""
    m = 1.0 + d
    lhs = abs(math.copysign(abs(m) ** p, m) - 1.0)
    rhs = Xi * abs(d) * (abs(d) ** (p - 1) + 1.0)
    return lhs / rhs if rhs > 0 else 0.0


@check("lemma.3-7", "(7)", "|m^p - n^p| <= Xi |m - n| (|m - n|^(p-1) + |n|^(p-1)), Xi = p(2^(p-2) + 2), "
       "for each p_i", CONSTRAINTS)
def lemma3_7(subj: Subject):
    rng = random.Random(subj.seed)
    for p in sorted({st.p for st in subj.spec.states}):
        Xi = lemma3_xi(p)
        suff = p * sp.Max(1, 2 ** (p - 2))
        ok = bool((Xi - suff).is_nonnegative) and bool((Xi - 1).is_nonnegative)
        pf, Xf = float(p), float(Xi)
        ds = [rng.uniform(-3, 3) for _ in range(2000)] + [math.copysign(log_uniform(rng, 1e-6, 1e6), rng.random() - .5)
                                                           for _ in range(2000)]
        worst_d = max(ds, key=lambda z: _lemma3_ratio(pf, Xf, z))
        worst = _lemma3_ratio(pf, Xf, worst_d)
        ok = ok and worst <= 1.0
        yield Outcome(PASS if ok else FAIL, f"Xi = {sp.N(Xi, 6)} >= p max(1, 2^(p-2)) = {sp.N(suff, 6)}; "
                      f"largest LHS/RHS sampled {fmt(worst)}", _EXACT_NUM,
                      "exact: both sides are homogeneous of degree p and odd in (m, n), so n = 1; mean value "
                      "theorem |(1+d)^p - 1| <= p (1+|d|)^(p-1) |d| and (10) give (7) whenever Xi >= p max(1, "
                      "2^(p-2)); numeric: 4000 values of d = m - 1 (uniform and log-uniform to 1e6)", f"p = {p}",
                      worst=f"LHS/RHS = {fmt(worst)} at m = {1 + worst_d:.6g}, n = 1")


@check("lemma.3-8", "(8)", "Gamma |m|^x |n|^y <= zeta x/(x+y) |m|^(x+y) + y Gamma^((x+y)/y) zeta^(-x/y)/(x+y) "
       "|n|^(x+y)", CONSTRAINTS)
def lemma3_8(subj: Subject):
    x, y, G, z = sp.symbols("x y Gamma zeta", positive=True)
    A = z * x / (x + y)
    K = lemma3_8_constant(x, y, G, z)
    _, sup = sup_power_gap(G, x, A, x + y)
    ok = is_zero(sp.powsimp(sp.expand_power_base(sup - K, force=True), force=True)) or \
        sp.simplify(sup - K) == 0
    yield Outcome(PASS if ok else FAIL, "tight for all x, y, Gamma, zeta > 0 (the constant of |n|^(x+y) is the "
                  "supremum)" if ok else f"sup = {sup} != {K}", EXACT,
                  "t = |m|/|n|: sup_t (Gamma t^x - zeta x/(x+y) t^(x+y)) in closed form, symbolic exponents; "
                  "the spec's instances are law.young-phi and step.41", "generic")


@check("lemma.4-9", "(9)", "0 <= |chi| < eps + chi^2/sqrt(chi^2 + eps^2)", CONSTRAINTS)
def lemma4_9(subj: Subject):
    s, eps, w = sp.symbols("s epsilon w", positive=True)
    # case s > eps: s^2 > (s - eps) sqrt(s^2 + eps^2)  <=>  s^4 - (s - eps)^2 (s^2 + eps^2) > 0
    poly = sp.Poly(sp.expand((s**4 - (s - eps) ** 2 * (s**2 + eps**2)).subs(s, eps * (1 + w)) / eps**4), w)
    ok = all(c > 0 for c in poly.all_coeffs())
    rng = random.Random(subj.seed)
    worst = math.inf
    for _ in range(4000):
        r = log_uniform(rng, 1e-8, 1e8)  # |chi| / eps
        v = lemma4_rhs(r, 1.0) - r
        worst = min(worst, v)
    ok = ok and worst > 0
    yield Outcome(PASS if ok else FAIL, f"case |chi| > eps reduces to eps^4 ({poly.as_expr()}) > 0 with |chi| = "
                  f"eps(1 + w); smallest (eps + chi^2/sqrt(chi^2+eps^2) - |chi|)/eps sampled {fmt(worst)}",
                  _EXACT_NUM, "exact: multiply by r = sqrt(chi^2 + eps^2): eps r + chi^2 - |chi| r; for |chi| <= eps "
                  "every term is >= 0 and not all 0; for |chi| > eps square both sides; numeric: 4000 log-uniform "
                  "|chi|/eps in [1e-8, 1e8]", "generic")


def _lemma4_10_instances(subj: Subject) -> list[tuple[sp.Expr, int, str]]:
    spec = subj.spec
    r1, r2 = spec.analysis["r1"], spec.r2
    return [(r2, spec.n, "(66)"), (r1, 2, "(71)"), (r2, 2, "(72)")]


@check("lemma.4-10", "(10)", "(sum |chi_i|)^kappa <= max{1, n^(kappa-1)} sum |chi_i|^kappa, for the kappa and n "
       "used in (66), (71), (72)", CONSTRAINTS)
def lemma4_10(subj: Subject):
    s = sp.Symbol("s", positive=True)
    rng = random.Random(subj.seed)
    for kappa, n, where in _lemma4_10_instances(subj):
        f2 = sp.diff(s**kappa, s, 2)
        convex = kappa >= 1
        ok = bool(f2.is_nonnegative) if convex else bool(f2.is_nonpositive)
        c = lemma4_10_constant(n, float(kappa))
        worst = 0.0
        kf = float(kappa)
        for trial in range(3000):
            chi = [rng.random() ** (1 + 3 * rng.random()) for _ in range(n)] if trial else [1.0] * n
            worst = max(worst, sum(chi) ** kf / (c * sum(v**kf for v in chi)))
        ok = ok and worst <= 1 + 1e-12
        route = "Jensen for the convex s^kappa" if convex else "subadditivity of the concave s^kappa, s^kappa(0) = 0"
        yield Outcome(PASS if ok else FAIL, f"kappa = {kappa}, n = {n}: d2/ds2 s^kappa = {f2} "
                      f"{'>= 0' if convex else '<= 0'}; largest LHS/RHS sampled {fmt(worst)} (1 means tight)",
                      _EXACT_NUM, f"exact: {route}; numeric: 3000 random nonnegative vectors and the centroid",
                      f"{where}: kappa = {kappa}, n = {n}")


@check("lemma.5-11", "(11), (63)", "x <= y + (x/a)^a ((a-1)/y)^(a-1) (a >= 1), and its instance e^P_i <= v_i + "
       "pi_i e^(p+1)", CONSTRAINTS)
def lemma5_11(subj: Subject):
    spec = subj.spec
    p = spec.p
    y = sp.Symbol("y", positive=True)
    for i in range(spec.n):
        P, p_i = spec.P(i), spec.states[i].p
        v = spec.analysis["v"][i]
        a = (p + 1) / P
        pi = lemma5_pi(P, p, p_i, v)
        if a == 1:
            ok = is_zero(pi - 1)
            yield Outcome(PASS if ok else FAIL, f"p_{i + 1} = 1: a = 1, (11) reads x <= y + x and pi_{i + 1} = {pi}",
                          EXACT, "-", f"step {i + 1}")
            continue
        coeff = a ** (-a) * ((a - 1) / y) ** (a - 1)
        _, sup = sup_power_gap(sp.Integer(1), sp.Integer(1), coeff, a)
        ok = is_zero(sp.powsimp(sp.expand_power_base(sup - y, force=True), force=True))
        # instance: x = |e|^P, y = v: x^a = |e|^(p+1), so pi = coeff at y = v
        inst = is_zero(lemma5_pi(P, p, p_i, y) - coeff)  # fixedtime's pi_i is (11)'s coefficient at y = v_i
        ok = ok and inst
        yield Outcome(PASS if ok else FAIL, f"a = (p+1)/P_{i + 1} = {a}: sup_x (x - (x/a)^a ((a-1)/y)^(a-1)) = y "
                      f"(tight); pi_{i + 1} = {sp.N(pi, 6)} with v_{i + 1} = {v}" + ("" if inst else
                      " does not match (11)"), EXACT, "closed-form supremum with y symbolic; x = |e|^P_i",
                      f"step {i + 1}")


@check("lemma.omega-range", "(5)-(6), Lemma 2", "the normalised basis has 1/m <= ||Omega||^2 <= 1 (Psi_i and "
       "theta_dot_i stay finite)", CONSTRAINTS)
def omega_range(subj: Subject):
    for m in sorted({len(lay.centers) for lay in subj.spec.fuzzy}):
        w = sp.symbols(f"w1:{m + 1}", positive=True)
        s1, s2 = sum(w), sum(wi**2 for wi in w)
        upper = sp.expand(s1**2 - s2)  # = 2 sum_{j<k} w_j w_k
        lower = sp.expand(m * s2 - s1**2)  # = sum_{j<k} (w_j - w_k)^2
        pairs = sum((w[j] - w[k]) ** 2 for j in range(m) for k in range(j + 1, m))
        positive = upper == 0 if m == 1 else all(c > 0 for c in sp.Poly(upper, *w).coeffs())  # m = 1: ||O||^2 = 1
        ok = positive and sp.expand(lower - pairs) == 0
        lo, hi = omega_claimed(m)
        ok = ok and 0 < lo <= sp.Rational(1, m) and hi >= 1  # 1/m and 1 are attained (equal weights, one rule)
        what = "= 0" if m == 1 else "has positive coefficients"
        yield Outcome(PASS if ok else FAIL, f"m = {m}: (sum w)^2 - sum w^2 {what}; m sum w^2 - "
                      f"(sum w)^2 is a sum of squares: ||Omega||^2 in [1/{m}, 1], the range claimed is [{lo}, {hi}]",
                      EXACT, "polynomial identities in the rule weights w_j > 0",
                      f"m = {m}")

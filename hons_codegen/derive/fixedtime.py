"""The paper's fixed-time settling bound, Lemma 1 (4) and (73)-(76), for a spec.

The bound has free analysis constants the controller never uses: r_1 in (0, 1), eta in (0, 1)
and v_i > 0 of Lemma 5 (the spec's ``analysis`` section, with defaults). The residual set (75)
also needs the unknown fuzzy approximation error bounds and true weights, so only its known
part is computed here.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from hons_codegen.spec.model import Spec


@dataclass(frozen=True)
class SettlingBound:
    r1: sp.Rational
    r2: sp.Rational
    eta: sp.Rational
    pi: tuple[sp.Expr, ...]  # pi_i of Lemma 5 after (62)
    lambda1: sp.Expr  # lambda_1 = lambda-hat_1 of (70), (73)
    lambda2: sp.Expr  # lambda_2 = lambda-hat_2 / 2^(r2-1) of (73)
    T: sp.Expr  # (76)
    delta_known: sp.Expr  # the part of Delta (69) that depends on design constants only

    def as_dict(self) -> dict[str, float]:
        return {"r1": float(self.r1), "r2": float(self.r2), "eta": float(self.eta),
                "lambda1": float(self.lambda1), "lambda2": float(self.lambda2), "T": float(self.T),
                "delta_known": float(self.delta_known)}


def lemma5_pi(P: sp.Expr, p: sp.Expr, p_i: sp.Expr, v: sp.Expr) -> sp.Expr:
    """pi_i = (P_i/(p+1))^((p+1)/P_i) ((p_i - 1)/(P_i v_i))^((p_i - 1)/P_i); the second factor is 1 at p_i = 1."""
    first = (P / (p + 1)) ** ((p + 1) / P)
    if p_i == 1:
        return first
    return first * ((p_i - 1) / (P * v)) ** ((p_i - 1) / P)


def settling_bound(spec: Spec) -> SettlingBound:
    n, p, r2 = spec.n, spec.p, spec.r2
    r1, eta = spec.analysis["r1"], spec.analysis["eta"]
    v = spec.analysis["v"]
    P = [spec.P(i) for i in range(n)]
    pis = tuple(lemma5_pi(P[i], p, spec.states[i].p, v[i]) for i in range(n))
    lam1_hat = sp.Min(*[(spec.lambda1[j] * P[j] / pis[j]) ** r1 for j in range(n)],
                      *[(spec.sigma[j] / 2) ** r1 for j in range(n)])
    lam2_bar = sp.Min(*spec.lambda2)
    lam2_hat = sp.Min(*[lam2_bar * P[j] ** r2 / n ** (r2 - 1) for j in range(n)],
                      *[(spec.sigma[j] / 2) ** r2 / n ** (r2 - 1) for j in range(n)])
    lam1 = lam1_hat
    lam2 = lam2_hat / 2 ** (r2 - 1)
    T = 1 / (lam1 * eta * (1 - r1)) + 1 / (lam2 * eta * (r2 - 1))
    delta_known = (sum(spec.delta) + sum(spec.lambda1[j] * v[j] / pis[j] for j in range(n))
                   + 2 * (1 - r1) * r1 ** (r1 / (1 - r1)))
    return SettlingBound(r1, r2, eta, pis, lam1, lam2, T, delta_known)


# ---------------------------------------------------------------- the least settling-time bound

def least_settling_time(a: sp.Expr, b: sp.Expr, r1: sp.Expr, r2: sp.Expr) -> sp.Expr:
    """Least upper bound of the settling time of every V >= 0 with dV/dt <= -a V^r1 - b V^r2.

    Aldana-López, Gómez-Gutiérrez, Jiménez-Rodríguez, Sánchez-Torres, Defoort, "Enhancing the
    settling time estimation of a class of fixed-time stable systems", Int. J. Robust Nonlinear
    Control 29 (2019), doi:10.1002/rnc.4600: for x' = -(a|x|^p + b|x|^q)^k sign(x) with kp < 1 < kq
    the least bound is Gamma(m_p) Gamma(m_q) / (a^k Gamma(k) (q - p)) (a/b)^m_p with
    m_p = (1 - kp)/(q - p), m_q = (kq - 1)/(q - p). Here k = 1, p = r1, q = r2; it equals the
    integral of dV / (a V^r1 + b V^r2) over (0, oo), which is what the comparison lemma needs.
    """
    m_p = (1 - r1) / (r2 - r1)
    m_q = (r2 - 1) / (r2 - r1)
    return sp.gamma(m_p) * sp.gamma(m_q) / (a * (r2 - r1)) * (a / b) ** m_p


def lemma1_T(a: sp.Expr, b: sp.Expr, r1: sp.Expr, r2: sp.Expr) -> sp.Expr:
    """The bound of Lemma 1 (4) for dV/dt <= -a V^r1 - b V^r2: split the integral at V = 1."""
    return 1 / (a * (1 - r1)) + 1 / (b * (r2 - 1))


@dataclass(frozen=True)
class ResidualSet:
    """The residual set (75) and the bounds (77)-(78), in the unknowns of the analysis.

    ``eps_bar[j]`` is the fuzzy approximation error bound of step j (Lemma 2), ``Theta[j]`` the
    true weight norm ||Upsilon_j||^2 and ``c68`` the constant that (68) needs on a bounded set
    (0 when (68) is dropped); none of them is known when the controller is designed.
    """

    eps_bar: tuple[sp.Symbol, ...]
    Theta: tuple[sp.Symbol, ...]
    c68: sp.Symbol
    Delta: sp.Expr  # (69) with (64) corrected (true weights Theta_j, not estimates)
    V_bound: sp.Expr  # (75)
    e_bound: tuple[sp.Expr, ...]  # |e_i| <= (P_i V)^(1/P_i): (77) corrected
    theta_tilde_bound: tuple[sp.Expr, ...]  # (78)


def residual_set(spec: Spec, sb: SettlingBound | None = None) -> ResidualSet:
    sb = sb or settling_bound(spec)
    n = spec.n
    eps_bar = tuple(sp.Symbol(f"epsbar_{j + 1}", positive=True) for j in range(n))
    Theta = tuple(sp.Symbol(f"Theta_{j + 1}", positive=True) for j in range(n))
    c68 = sp.Symbol("c_68", nonnegative=True)
    P = [spec.P(j) for j in range(n)]
    Delta = (sb.delta_known + sum(eps_bar[j] ** P[j] / P[j] for j in range(n))
             + sum(spec.sigma[j] * Theta[j] ** 2 / (2 * spec.gamma[j]) for j in range(n)) + c68)
    eta = sb.eta
    V = sp.Min((Delta / ((1 - eta) * sb.lambda1)) ** (1 / sb.r1), (Delta / ((1 - eta) * sb.lambda2)) ** (1 / sb.r2))
    e_b = tuple((P[j] * V) ** (1 / P[j]) for j in range(n))
    th_b = tuple(sp.sqrt(2 * spec.gamma[j] * V) for j in range(n))
    return ResidualSet(eps_bar, Theta, c68, Delta, V, e_b, th_b)

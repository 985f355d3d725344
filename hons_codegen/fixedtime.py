"""The paper's fixed-time settling bound, Lemma 1 (4) and (73)-(76), for a spec.

The bound has free analysis constants the controller never uses: r_1 in (0, 1), eta in (0, 1)
and v_i > 0 of Lemma 5 (the spec's ``analysis`` section, with defaults). The residual set (75)
also needs the unknown fuzzy approximation error bounds and true weights, so only its known
part is computed here.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .spec import Spec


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

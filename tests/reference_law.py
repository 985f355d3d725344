"""An independent, straightforward numpy evaluation of the law of docs/mathematics.md §3, §6 and §8.

Written from the formulas, not from the generator: no sympy derivation, no printers, no CSE,
no shifted exponents in the fuzzy basis; one-sided mappings are the hand-derived limits
  lower only:  xi = x/2 - (L x + Lbar) / (2 (x - L)),   mu = 1/2 + (L^2 + Lbar) / (2 (x - L)^2)
  upper only:  xi = (H x - Hund) / (2 (H - x)) + x/2,   mu = 1/2 + (H^2 - Hund) / (2 (H - x)^2)
  none:        xi = x,                                    mu = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def oddpow(x: float, r: float) -> float:
    return math.copysign(abs(x) ** r, x)


def umf(x: float, lo: float | None, hi: float | None, lbar: float, hund: float) -> tuple[float, float]:
    """(xi, mu) of (14), (33) and their one-sided limits."""
    if lo is None and hi is None:
        return x, 1.0
    if hi is None:
        return (x / 2 - (lo * x + lbar) / (2 * (x - lo)),
                0.5 + (lo**2 + lbar) / (2 * (x - lo) ** 2))
    if lo is None:
        return ((hi * x - hund) / (2 * (hi - x)) + x / 2,
                0.5 + (hi**2 - hund) / (2 * (hi - x) ** 2))
    return ((hi * x - hund) / (2 * (hi - x)) - (lo * x + lbar) / (2 * (x - lo)),
            (lo**2 + lbar) / (2 * (x - lo) ** 2) + (hi**2 - hund) / (2 * (hi - x) ** 2))


def fuzzy_norm2(z: np.ndarray, centers: np.ndarray, spreads: np.ndarray) -> float:
    """sum w^2 / (sum w)^2; far from every center all w underflow to 0, so there the same ratio
    is taken of w * exp(d_min) (it cancels), written here with numpy's max-shift idiom."""
    d = np.sum((z[None, :] - centers) ** 2, axis=1) / spreads**2
    w = np.exp(-d)
    if np.sum(w) > 1e-150:
        return float(np.sum(w**2) / np.sum(w) ** 2)
    ws = np.exp(-(d - d.min()))
    return float(np.sum(ws**2) / np.sum(ws) ** 2)


@dataclass
class Params:
    """Plain numbers of a spec, typed in by the test (or read from the spec's plain fields)."""

    p: list[float]
    lambda1: list[float]
    lambda2: list[float]
    sigma: list[float]
    gamma: list[float]
    a: list[float]
    epsilon: list[float]
    delta: list[float]
    r2: float
    g_lower: float
    lbar: list[float]
    hund: list[float]
    centers: list[np.ndarray]
    spreads: list[np.ndarray]


def law(prm: Params, t: float, x: list[float], theta: list[float], yd: list[float],
        bounds: list[tuple[float | None, float | None]]) -> tuple[float, list[float]]:
    """u and d theta/dt; ``yd`` holds y_d and its derivatives, ``bounds`` (L_i(t), H_i(t)) or None."""
    u, theta_dot, _ = law_with_scales(prm, t, x, theta, yd, bounds)
    return u, theta_dot


def law_with_scales(prm: Params, t: float, x: list[float], theta: list[float], yd: list[float],
                    bounds: list[tuple[float | None, float | None]]) -> tuple[float, list[float], list[float]]:
    """Also the size of the terms that cancel in each output (|Lambda|(|xi| + |alpha|) for u,
    the two terms of the adaptive law for theta_dot): rounding error is relative to those."""
    n = len(x)
    p = max(prm.p)
    xi, mu = zip(*(umf(x[i], *bounds[i], prm.lbar[i], prm.hund[i]) for i in range(n)), strict=True)
    alpha_prev = umf(yd[0], *bounds[0], prm.lbar[0], prm.hund[0])[0]
    theta_dot = []
    scales = []
    u = math.nan
    for i in range(n):
        P = p - prm.p[i] + 2
        k = P * prm.r2 - p - 1
        e = xi[i] - alpha_prev
        z = np.array(list(x[: i + 1]) + [xi[i]] + list(yd[: i + 1]) + [theta[i]])
        om = fuzzy_norm2(z, prm.centers[i], prm.spreads[i])
        psi = prm.a[i] + math.sqrt(1 + theta[i] ** 2) / (4 * prm.a[i] * om)
        phi = (((P - 1) * psi / (p + 1)) ** ((p + 1) / (P - 1))
               * (prm.p[i] / ((P - 1) * prm.delta[i])) ** (prm.p[i] / (P - 1)))
        s = abs(e) ** (2 * k)
        G = prm.lambda1[i] + prm.lambda2[i] * s / math.sqrt(s + prm.epsilon[i] ** 2) + phi
        e_scale = abs(xi[i]) + abs(alpha_prev)
        if i < n - 1:
            alpha_prev = -(G ** (1 / prm.p[i])) * e
        else:
            lam = (G / (mu[i] * prm.g_lower)) ** (1 / prm.p[i])
            u = -lam * e
            u_scale = lam * e_scale
        drive = prm.gamma[i] * abs(e) ** (P - 1) / (4 * prm.a[i] * om)
        theta_dot.append(drive - prm.sigma[i] * theta[i])
        scales.append(drive + prm.sigma[i] * theta[i])
    return u, theta_dot, [u_scale, *scales]


# ------------------------------------------------------------------ Example 1, typed in from the paper

def ex1_params() -> Params:
    c = np.linspace(-2.0, 2.0, 5)
    return Params(p=[3, 3], lambda1=[15, 15], lambda2=[5, 5], sigma=[1, 1], gamma=[10, 30], a=[0.1, 0.1],
                  epsilon=[0.1, 0.1], delta=[1, 1], r2=3, g_lower=2, lbar=[0.1, 0.1], hund=[-0.1, -0.1],
                  centers=[np.outer(c, np.ones(4)), np.outer(c, np.ones(6))],
                  spreads=[np.full(5, 2.0), np.full(5, 2.0)])


def ex1_bounds(t: float) -> list[tuple[float, float]]:
    return [(-0.2 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) - 0.75, 0.3 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) + 0.5),
            (-1 - 0.2 * math.sin(t + 5), 1.5 - 2 ** (-0.3 * t))]


def ex1_yd(t: float) -> list[float]:
    return [0.5 * math.sin(t), 0.5 * math.cos(t)]


def reference(prm: Params, bounds_fn, yd_fn, scaled: bool = True):
    """The law as a ``check_codegen`` reference: (t, x, theta) -> u and theta_dot, with the size of
    the terms that cancel in each when ``scaled`` (rounding error is relative to those)."""

    def ref(t: float, x, theta):
        u, theta_dot, scales = law_with_scales(prm, t, list(x), list(theta), yd_fn(t), bounds_fn(t))
        values = {"u": u, "theta_dot": theta_dot}
        return (values, {"u": scales[0], "theta_dot": scales[1:]}) if scaled else values

    return ref

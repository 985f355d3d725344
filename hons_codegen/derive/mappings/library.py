"""The mappings the paper discusses, each as its printed xi and nothing else (docs/mappings.md).

``claims`` is what the paper says about each (Remarks 5-7, Sec. I): the `mappings` command checks
the same questions on representative boundaries and reports where it agrees.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.derive.mappings.base import CASES, HUND, LBAR, Condition, H, L, Mapping, Param, X

_ALL = {c: "applies" for c in CASES}
_MU_ZERO = {c: "mu_vanishes" for c in ("2", "3", "4", "5", "6")}  # Remark 5: "mu_i = 0 might be true if ..."
_CASE1 = {**{c: "does not apply" for c in CASES if c not in ("none", "switching")}, "1": "applies"}


def _umf() -> sp.Expr:
    """(14): xi = (H x - H_)/(2(H - x)) - (L x + L^-)/(2(x - L))."""
    return (H * X - HUND) / (2 * (H - X)) - (L * X + LBAR) / (2 * (X - L))


def _nmf21() -> sp.Expr:
    """(21), the NMF of [12]-[16], [31], [32]."""
    return X / ((X - L) * (H - X))


def _nmf25() -> sp.Expr:
    """(25), the NMF of [17] (printed for constant L, H)."""
    return -L * H * X / ((X - L) * (H - X))


def _nmf28(m: int) -> sp.Expr:
    """(28)-(30), the NMF of [18], [33]: x / (h1 h2) with the switch C(x) of (30)."""
    c = sp.Piecewise((1, X <= 0), (0, True))
    h1 = -c * (X / L) ** (2 * m) + 1
    h2 = -(1 - c) * (X / H) ** (2 * m) + 1
    return sp.piecewise_fold(X / (h1 * h2))


def _nmf31() -> sp.Expr:
    """(31), the NMF of [19], [20]."""
    return (X - HUND) / (H - X) + (X - LBAR) / (X - L)


def _identity() -> sp.Expr:
    """xi = x: what Remark 9 substitutes when a state is unconstrained."""
    return X


def _m_static(n: int, values: dict) -> str | None:
    m = values["m"]
    if not (m == int(m) and m >= 1 and 2 * m > n):
        return f"(29) needs an integer m >= 1 with 2m > n = {n}, got m = {m}"
    return None


def _zero(n: int) -> sp.Rational:
    return sp.Integer(0)


UMF = Mapping(
    "umf", "(14)", "(33)", "unified mapping", "this paper", _umf,
    params=(Param("L_bar", LBAR, lambda n: sp.Rational(1, 10), "L_bar of (14) (states[i].L_bar)"),
            Param("H_under", HUND, lambda n: -sp.Rational(1, 10), "H_under of (14) (states[i].H_under)")),
    conditions=(Condition("(15): L^2 + L_bar > 0", "lower", L**2 + LBAR),
                Condition("(15): H^2 - H_under > 0", "upper", H**2 - HUND)),
    claims=dict(_ALL), remark="Remark 7 (cases 1-6), Remark 9 and Fig. 7 (unconstrained, switching)",
    eq_printed="(33), (34)")

NMF21 = Mapping(
    "nmf21", "(21)", "(23)", "NMF of [12]-[16], [31], [32]", "[31] (Figs 2-3)", _nmf21,
    claims={**_CASE1, "none": "does not apply", "switching": "does not apply"},
    reasons={**_MU_ZERO, "none": "limit_x"},
    remark="Remark 5: only case 1 (mu = 0 otherwise); xi -> 0 when unconstrained", eq_printed="(23), (24)")

NMF25 = Mapping(
    "nmf25", "(25)", "(27)", "NMF of [17]", "[17]", _nmf25,
    # no claim for case 1: Remark 5 limits (25) to constant L, H, and case 1's bounds vary in time
    claims={c: v for c, v in _CASE1.items() if c != "1"}, reasons=dict(_MU_ZERO),
    remark="Remark 5: only case 1 (mu = 0 otherwise), and only constant L, H ((26): d xi/dt = mu dx/dt)",
    eq_printed="(27)", printed_nu_note="(26) prints nu = 0, which holds for constant L, H only")

NMF28 = Mapping(
    "nmf28", "(28)-(30)", "d(28)/dx", "NMF of [18], [33]", "[33]", _nmf28,
    params=(Param("m", None, lambda n: sp.Integer(n // 2 + 1), "the exponent 2m of (29), 2m > n"),),
    static=_m_static,
    claims={**_CASE1, "none": "applies"},
    remark="Remark 5: only case 1; Sec. I: [33] also covers unconstrained systems")

NMF31 = Mapping(
    "nmf31", "(31)", "d(31)/dx", "NMF of [19], [20]", "[19] (Figs 5-6)", _nmf31,
    params=(Param("L_bar", LBAR, _zero, "L_bar of (31): L(t) < L_bar"),
            Param("H_under", HUND, _zero, "H_under of (31): H(t) > H_under")),
    conditions=(Condition("(31): L < L_bar", "lower", LBAR - L),
                Condition("(31): H > H_under", "upper", H - HUND)),
    claims={**_ALL, "none": "does not apply", "switching": "does not apply"}, reasons={"none": "limit_x"},
    remark="Remark 6: cases 1-6; xi -> 0 when unconstrained")

IDENTITY = Mapping(
    "identity", "Remark 9", "Remark 9", "identity (no constraint handling)", "Remark 9", _identity,
    barrier=False, kinds=("none",),
    kinds_why="xi = x has no barrier, so it would not keep x inside bounds (Remark 9 uses it without bounds)",
    claims={**{c: "does not apply" for c in CASES}, "none": "applies"},
    remark="Remark 9: xi = x, mu = 1, nu = 0 for an unconstrained state")

MAPPINGS: dict[str, Mapping] = {m.name: m for m in (UMF, NMF21, NMF25, NMF28, NMF31, IDENTITY)}

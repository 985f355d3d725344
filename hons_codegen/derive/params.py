"""The design parameters of the law: folded numbers, or symbols read at run time.

By default the spec's design constants are exact numbers folded into the law. With
``codegen.runtime_params`` the law is derived over positive symbols instead, one per parameter
and step, and the generated code reads them from a parameter record (C ``NAME_params``, Python
``Params``) whose default is the spec's values. ``FIELDS`` is that record's layout, in order.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from hons_codegen.spec.model import Spec

# per-step fields (one value per step, [N]) and scalars, in the record's order
PER_STEP = ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0")
SCALARS = ("r2", "g_lower")
FIELDS = PER_STEP + SCALARS
# what each field is, for the generated header and docstrings
MEANING = {
    "lambda1": "lambda_i1 of G_i (53), (60)", "lambda2": "lambda_i2 of G_i (53), (60)",
    "sigma": "sigma_i of the adaptive law (45), (54), (61)", "gamma": "gamma_i of the adaptive law",
    "a": "a_i of Psi_i (40), (50)", "epsilon": "epsilon_i of G_i (53)", "delta": "delta_i of phi_i (40), (50)",
    "theta0": "Theta-hat_i(0), the initial estimates", "r2": "r_2: k_i = P_i r_2 - p - 1 (44)",
    "g_lower": "g_lower of (60), Assumption 1",
}


@dataclass(frozen=True)
class Slot:
    """One runtime parameter of the law: its symbol and where the record holds it."""

    symbol: sp.Symbol
    field: str
    index: int | None  # 0-based step; None for a scalar field


@dataclass(frozen=True)
class DesignParams:
    """The design constants as the law uses them: numbers (folded) or symbols (runtime)."""

    lambda1: tuple[sp.Expr, ...]
    lambda2: tuple[sp.Expr, ...]
    sigma: tuple[sp.Expr, ...]
    gamma: tuple[sp.Expr, ...]
    a: tuple[sp.Expr, ...]
    epsilon: tuple[sp.Expr, ...]
    delta: tuple[sp.Expr, ...]
    r2: sp.Expr
    g_lower: sp.Expr
    slots: tuple[Slot, ...] = ()  # empty when folded


def default_values(spec: Spec) -> dict[str, tuple[sp.Rational, ...] | sp.Rational]:
    """The spec's value of every field of the parameter record."""
    return {f: getattr(spec, f) for f in FIELDS}


def r2_min(spec: Spec) -> sp.Rational:
    """max_i max(1, (3/2 + p)/P_i): the r_2 condition is r_2 > r2_min (so 2k_i > 1, Remark 10)."""
    return max(max(sp.Integer(1), (sp.Rational(3, 2) + spec.p) / spec.P(i)) for i in range(spec.n))


def design_params(spec: Spec, runtime: bool) -> DesignParams:
    """The spec's numbers, or with ``runtime`` one positive symbol per parameter the law reads."""
    values = default_values(spec)
    if not runtime:
        return DesignParams(**{f: values[f] for f in FIELDS if f != "theta0"})
    slots: list[Slot] = []
    out: dict[str, object] = {}
    for f in PER_STEP:
        if f == "theta0":  # read by NAME_init_params only, never by the law
            continue
        syms = tuple(sp.Symbol(f"{f}_{i + 1}", positive=True) for i in range(spec.n))
        slots += [Slot(s, f, i) for i, s in enumerate(syms)]
        out[f] = syms
    for f in SCALARS:
        s = sp.Symbol(f, positive=True)
        slots.append(Slot(s, f, None))
        out[f] = s
    return DesignParams(**out, slots=tuple(slots))  # type: ignore[arg-type]

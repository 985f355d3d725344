"""sympy -> CasADi: the derivation as a CasADi function, for CVODES and algorithmic derivatives.

This interprets the *derivation* (not the printed program), so a comparison of the generated C
with this function checks the whole path spec -> derivation -> program -> printer -> C against
an evaluation that shares only the derivation.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import sympy as sp

from hons_codegen.derive.derivation import Derivation, Fuzzy, Quantity
from hons_codegen.spec.expressions import AbsPow, OddPow
from hons_codegen.spec.model import FuzzyLayout

_UNARY: dict[type, Callable] = {
    sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.asin: ca.asin, sp.acos: ca.acos, sp.atan: ca.atan,
    sp.sinh: ca.sinh, sp.cosh: ca.cosh, sp.tanh: ca.tanh, sp.exp: ca.exp, sp.log: ca.log, sp.Abs: ca.fabs,
    sp.sign: ca.sign,
}


def to_casadi(expr: sp.Expr, env: dict[sp.Symbol, ca.SX]) -> ca.SX:
    """Translate a sympy expression; every free symbol must be in ``env``."""
    e = sp.sympify(expr)
    if e.is_Symbol:
        return env[e]
    if e.is_number:
        return ca.SX(float(e))
    if e.is_Add:
        acc = to_casadi(e.args[0], env)
        for a in e.args[1:]:
            acc = acc + to_casadi(a, env)
        return acc
    if e.is_Mul:
        acc = to_casadi(e.args[0], env)
        for a in e.args[1:]:
            acc = acc * to_casadi(a, env)
        return acc
    if e.is_Pow:
        base, ex = e.args
        b = to_casadi(base, env)
        if ex.is_Integer:
            return ca.constpow(b, float(ex))
        if ex.is_number:
            return b ** float(ex)
        return b ** to_casadi(ex, env)
    if isinstance(e, OddPow):
        b = to_casadi(e.args[0], env)
        return ca.sign(b) * ca.fabs(b) ** float(e.args[1])
    if isinstance(e, AbsPow):
        return ca.fabs(to_casadi(e.args[0], env)) ** float(e.args[1])
    if e.func in _UNARY:
        return _UNARY[e.func](to_casadi(e.args[0], env))
    if isinstance(e, sp.Piecewise):  # a mapping with branches, (28)-(30) (derive/mappings)
        out = to_casadi(e.args[-1][0], env)
        for val, cond in reversed(e.args[:-1]):
            out = ca.if_else(_relation(cond, env), to_casadi(val, env), out)
        return out
    raise ValueError(f"no CasADi translation for {e.func}")


def _relation(cond: sp.Basic, env: dict[sp.Symbol, ca.SX]) -> ca.SX:
    ops = {sp.LessThan: lambda a, b: a <= b, sp.StrictLessThan: lambda a, b: a < b,
           sp.GreaterThan: lambda a, b: a >= b, sp.StrictGreaterThan: lambda a, b: a > b}
    if cond.func not in ops:
        raise ValueError(f"no CasADi translation for the condition {cond}")
    return ops[cond.func](to_casadi(cond.args[0], env), to_casadi(cond.args[1], env))


def fuzzy_norm2(z: list[ca.SX], layout: FuzzyLayout) -> ca.SX:
    """||Omega||^2 of Lemma 2 (6), shifted by the smallest exponent as in the generated code."""
    d = []
    for row, spread in zip(layout.centers, layout.spreads, strict=True):
        acc = ca.SX(0.0)
        for zk, ck in zip(z, row, strict=True):
            acc = acc + (zk - float(ck)) ** 2
        d.append(acc / float(spread) ** 2)
    dmin = d[0]
    for dj in d[1:]:
        dmin = ca.fmin(dmin, dj)
    w = [ca.exp(dmin - dj) for dj in d]
    sw = sum(w[1:], w[0])
    sw2 = sum((wj * wj for wj in w[1:]), w[0] * w[0])
    return sw2 / (sw * sw)


def law_expressions(d: Derivation, t: ca.SX, x: ca.SX, theta: ca.SX) -> dict[str, ca.SX]:
    """u, theta_dot, xi, e, alpha, omega2, and ``inside`` (1 inside every constraint, else 0)."""
    n = d.spec.n
    env: dict[sp.Symbol, ca.SX] = {d.t: t}
    for i in range(n):
        env[d.x[i]] = x[i]
        env[d.theta[i]] = theta[i]
    for q in d.reference:
        env[q.symbol] = to_casadi(q.expr, env)
    inside = ca.SX(1.0)
    for sb in d.states:
        i = sb.index
        merged: dict[sp.Symbol, ca.SX] = {}
        piece_inside: ca.SX | None = None
        for pb in reversed(sb.pieces):  # build the if_else chain from the last piece backwards
            local = dict(env)
            ok = ca.SX(1.0)
            for q in pb.bounds:
                local[q.symbol] = to_casadi(q.expr, local)
                if q.symbol.name.startswith("L_"):
                    ok = ok * (x[i] > local[q.symbol])
                else:
                    ok = ok * (x[i] < local[q.symbol])
            vals = {q.symbol: to_casadi(q.expr, local) for q in pb.values}
            if not merged:
                merged, piece_inside = vals, ok
            else:
                cond = t <= float(pb.piece.end)
                merged = {s: ca.if_else(cond, vals[s], merged[s]) for s in vals}
                piece_inside = ca.if_else(cond, ok, piece_inside)
        env.update(merged)
        inside = inside * piece_inside
    for sb in d.steps:
        for item in sb.items:
            if isinstance(item, Fuzzy):
                env[item.symbol] = fuzzy_norm2([to_casadi(z, env) for z in item.inputs], item.layout)
            else:
                assert isinstance(item, Quantity)
                env[item.symbol] = to_casadi(item.expr, env)
    col = lambda syms: ca.vertcat(*[env[s] for s in syms])  # noqa: E731
    return {"u": env[d.u], "theta_dot": col(d.theta_dot), "xi": col(d.xi), "e": col(d.e),
            "alpha": col(d.alpha), "omega2": col(d.omega2), "inside": inside}


def law_function(d: Derivation) -> ca.Function:
    """CasADi Function law(t, x, theta) -> (u, theta_dot, xi, e, alpha, omega2, inside)."""
    n = d.spec.n
    t, x, theta = ca.SX.sym("t"), ca.SX.sym("x", n), ca.SX.sym("theta", n)
    out = law_expressions(d, t, x, theta)
    names = ["u", "theta_dot", "xi", "e", "alpha", "omega2", "inside"]
    return ca.Function("law", [t, x, theta], [out[k] for k in names], ["t", "x", "theta"], names)

"""The derived law as closed sympy expressions, for a notebook: ``design.derivation``.

``derive.derivation`` keeps the law as named quantities over the symbols of earlier ones (what
the printers need); a reader wants xi_i, mu_i, nu_i, alpha_i, u and d theta_i/dt as expressions of
t, x and theta. They are built here by substituting the quantities back in derivation order. The
fuzzy norms ||Omega_i||^2 stay the symbols ``omega2[i]`` (a sum over the rule base, Lemma 2 (6)).
A state with several time pieces gets a ``Piecewise`` in t.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from hons_codegen.derive.derivation import Derivation, Quantity
from hons_codegen.derive.mapping import X
from hons_codegen.derive.mappings import for_state
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Piece


def _over_time(pieces: list[tuple[Piece, sp.Expr]]) -> sp.Expr:
    """One expression per time piece as a Piecewise in t (piece k holds for t <= until_k)."""
    if len(pieces) == 1:
        return pieces[0][1]
    args = [(e, T <= pc.end) if pc.end is not None else (e, True) for pc, e in pieces]
    return sp.Piecewise(*args)


@dataclass(frozen=True)
class Law:
    """xi, mu, nu per state; alpha_0..alpha_{n-1}; u; theta_dot per step: closed sympy expressions."""

    raw: Derivation  # the quantities as the code generator sees them
    t: sp.Symbol
    x: tuple[sp.Symbol, ...]
    theta: tuple[sp.Symbol, ...]
    omega2: tuple[sp.Symbol, ...]  # ||Omega_i||^2, left as symbols
    xi: tuple[sp.Expr, ...]
    mu: tuple[sp.Expr, ...]
    nu: tuple[sp.Expr, ...]
    alpha: tuple[sp.Expr, ...]
    u: sp.Expr
    theta_dot: tuple[sp.Expr, ...]

    def __repr__(self) -> str:
        spec = self.raw.spec
        return (f"<Law of {spec.name}: n = {spec.n}; xi[i], mu[i], nu[i] (i < {spec.n}), alpha[0..{spec.n - 1}], "
                f"u, theta_dot[i]: sympy expressions of t, x = {tuple(map(str, self.x))}, "
                f"theta = {tuple(map(str, self.theta))}, omega2 (fuzzy norms)>")


def closed_law(d: Derivation) -> Law:
    spec = d.spec
    env: dict[sp.Symbol, sp.Expr] = {}
    for q in d.reference:
        env[q.symbol] = q.expr
    xi, mu, nu = [], [], []
    for i, sb in enumerate(d.states):
        bound = for_state(spec, i)
        xs, ms, ns, a0 = [], [], [], []
        for pb in sb.pieces:
            local = {q.symbol: q.expr for q in pb.bounds}
            vals = {q.symbol: q.expr.xreplace(local).xreplace(env) for q in pb.values}
            xs.append((pb.piece, vals[d.xi[i]]))
            if i == 0:
                a0.append((pb.piece, vals[d.alpha[0]]))
            sub = {**bound.subs, **pb.pmap.subs_time(), X: d.x[i]}
            ms.append((pb.piece, pb.pmap.form.mu.subs(sub, simultaneous=True)))
            ns.append((pb.piece, pb.pmap.form.nu.subs(sub, simultaneous=True)))
        xi.append(_over_time(xs))
        mu.append(_over_time(ms))
        nu.append(_over_time(ns))
        env[d.xi[i]] = xi[-1]
        if i == 0:
            env[d.alpha[0]] = _over_time(a0)
        if i == spec.n - 1:
            env[d.mu_n] = mu[-1]
    for q in d.step_quantities():
        env[q.symbol] = q.expr.xreplace(env)
    return Law(raw=d, t=d.t, x=d.x, theta=d.theta, omega2=d.omega2, xi=tuple(xi), mu=tuple(mu), nu=tuple(nu),
               alpha=tuple(env[a] for a in d.alpha), u=env[d.u], theta_dot=tuple(env[s] for s in d.theta_dot))


__all__ = ["Law", "Quantity", "closed_law"]

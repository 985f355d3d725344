"""An independent closed loop of the law: the derivation's sympy quantities, each lambdified on its
own and evaluated in order, the fuzzy norm by the plain formula of tests/reference_law.py, the
plant rows (12) from the spec, integrated by scipy. It shares with `compare` only the derivation
(no CasADi, no printers, no program order), so agreement checks the engines and the mapping plumbing.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from hons_codegen.derive.derivation import Fuzzy, derive
from hons_codegen.spec.expressions import AbsPow, OddPow, T
from hons_codegen.spec.model import Spec
from tests.reference_law import fuzzy_norm2, oddpow

_MODULES = [{"AbsPow": lambda b, e: abs(b) ** e, "OddPow": lambda b, e: math.copysign(abs(b) ** e, b)}, "math"]


def _fn(expr: sp.Expr):
    syms = sorted(expr.free_symbols, key=lambda s: s.name)
    return syms, sp.lambdify(syms, expr, _MODULES)


def law(spec: Spec):
    """(t, x, theta) -> (u, theta_dot) from the derivation of ``spec``."""
    d = derive(spec)
    ref = [(q.symbol, *_fn(q.expr)) for q in d.reference]
    states = []
    for sb in d.states:
        pieces = []
        for pb in sb.pieces:
            items = [(q.symbol, *_fn(q.expr)) for q in (*pb.bounds, *pb.values)]
            pieces.append((pb.piece, items))
        states.append(pieces)
    steps = []
    for sb in d.steps:
        for it in sb.items:
            if isinstance(it, Fuzzy):
                c = np.array([[float(v) for v in row] for row in it.layout.centers])
                s = np.array([float(v) for v in it.layout.spreads])
                steps.append((it.symbol, None, (it.inputs, c, s)))
            else:
                steps.append((it.symbol, *_fn(it.expr)))

    def ev(env, syms, f):
        return float(f(*(env[s] for s in syms)))

    def evaluate(t, x, theta):
        env = {d.t: t, **dict(zip(d.x, x, strict=True)), **dict(zip(d.theta, theta, strict=True))}
        for sym, syms, f in ref:
            env[sym] = ev(env, syms, f)
        for st, pieces in zip(spec.states, states, strict=True):
            piece = st.piece_at(t)
            items = next(its for pc, its in pieces if pc is piece)
            for sym, syms, f in items:
                env[sym] = ev(env, syms, f)
        for sym, syms, f in steps:
            if syms is None:
                inputs, c, s = f
                z = np.array([float(sp.sympify(e).subs(env)) if not e.is_Symbol else env[e] for e in inputs])
                env[sym] = fuzzy_norm2(z, c, s)
            else:
                env[sym] = ev(env, syms, f)
        return env[d.u], [env[s] for s in d.theta_dot]

    return evaluate


def plant(spec: Spec):
    xs = list(spec.symbols)
    fs = [sp.lambdify(xs, f, "math") for f in spec.plant_f]
    gs = [sp.lambdify(xs, g, "math") for g in spec.plant_g]
    ps = [float(st.p) for st in spec.states]

    def rows(x, u):
        n = len(xs)
        nxt = [*x[1:], u]
        return [fs[i](*x) + gs[i](*x) * oddpow(nxt[i], ps[i]) for i in range(n)]

    return rows


def run(spec: Spec, t_eval: np.ndarray, rtol: float = 1e-9, atol: float = 1e-11):
    """[x(t), theta(t)] on t_eval, integrated with scipy's LSODA."""
    ev, rows = law(spec), plant(spec)
    n = spec.n

    def rhs(t, y):
        u, thd = ev(t, y[:n], y[n:])
        return [*rows(list(y[:n]), u), *thd]

    y0 = [float(v) for v in spec.x0] + [float(v) for v in spec.theta0]
    sol = solve_ivp(rhs, (float(t_eval[0]), float(t_eval[-1])), y0, method="LSODA", t_eval=t_eval,
                    rtol=rtol, atol=atol)
    return sol


def reference_on(spec: Spec, t: np.ndarray) -> np.ndarray:
    f = sp.lambdify(T, spec.reference, "numpy")
    return np.broadcast_to(f(t), t.shape)


__all__ = ["AbsPow", "OddPow", "law", "plant", "reference_on", "run"]

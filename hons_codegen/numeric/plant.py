"""The plant rows, the bounds and the reference as CasADi expressions and on time grids.

The numeric side of ``derive.plant``: ``simulate`` integrates these rows and every report and
metric reads the bounds from here (the spec's pieces), never from the controller's own signals.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import sympy as sp

from hons_codegen.derive.plant import U, plant_rows
from hons_codegen.numeric.casadi_bridge import to_casadi
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec


def casadi_rows(spec: Spec, t: ca.SX, x: ca.SX, u: ca.SX) -> ca.SX:
    env = {T: t, U: u} | {st.symbol: x[i] for i, st in enumerate(spec.states)}
    return ca.vertcat(*[to_casadi(r, env) for r in plant_rows(spec)])


def _on_grid(expr: sp.Expr, t: np.ndarray) -> np.ndarray:
    if t.size == 0:
        return np.zeros(0)
    ts = ca.SX.sym("t")
    fn = ca.Function("f", [ts], [to_casadi(expr, {T: ts})])
    return np.asarray(fn.map(t.size)(t.reshape(1, -1))).ravel().astype(float)


def bounds_on_grid(spec: Spec, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """L_i(t), H_i(t) on a time grid (shape n x len(t)); -inf/+inf where a side is unbounded."""
    t = np.asarray(t, dtype=float)
    lo = np.full((spec.n, t.size), -np.inf)
    hi = np.full((spec.n, t.size), np.inf)
    for i, st in enumerate(spec.states):
        taken = np.zeros(t.size, dtype=bool)
        for pc in st.pieces:
            mask = ~taken if pc.end is None else (~taken & (t <= float(pc.end)))
            taken |= mask
            if pc.lower is not None:
                lo[i, mask] = _on_grid(pc.lower, t[mask])
            if pc.upper is not None:
                hi[i, mask] = _on_grid(pc.upper, t[mask])
    return lo, hi


def reference_on_grid(spec: Spec, t: np.ndarray, order: int = 0) -> np.ndarray:
    expr = spec.reference
    for _ in range(order):
        expr = sp.diff(expr, T)
    return _on_grid(expr, np.asarray(t, dtype=float))

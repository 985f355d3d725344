"""The nominal plant (12), the bounds and the reference as the simulations need them.

Two independent evaluations come from the same spec here: printed C/Python text for the emitted
simulations (through the controller's printers, so the sign-safe power rules are the same), and
CasADi expressions for ``simulate``. The bounds are printed afresh from the spec pieces rather
than read back from the controller, so a simulation checks the constraints on its own.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import sympy as sp

from .casadi_bridge import to_casadi
from .expressions import OddPow, T
from .printers import CPrinter, PyPrinter
from .spec import Spec

U = sp.Symbol("u_plant", real=True)


def plant_rows(spec: Spec, u: sp.Symbol = U) -> list[sp.Expr]:
    """x_i' = f_i + g_i x_{i+1}^{p_i} (i < n), x_n' = f_n + g_n u^{p_n}, odd powers sign-safe."""
    out = []
    for i, st in enumerate(spec.states):
        nxt = spec.states[i + 1].symbol if i + 1 < spec.n else u
        out.append(spec.plant_f[i] + spec.plant_g[i] * OddPow(nxt, st.p))
    return out


def breakpoints(spec: Spec, horizon: float) -> list[float]:
    """Times inside (0, horizon) where some state's boundaries switch piece (the law switches there)."""
    ends = {float(pc.end) for st in spec.states for pc in st.pieces if pc.end is not None}
    return sorted(e for e in ends if 0.0 < e < horizon)


def _pieces_text(spec: Spec, pr: CPrinter | PyPrinter, neg_inf: str, pos_inf: str) -> list[list[dict]]:
    out = []
    for st in spec.states:
        rows = []
        for pc in st.pieces:
            rows.append({"cond": None if pc.end is None else f"t <= {pr.lit(pc.end)}",
                         "lo": neg_inf if pc.lower is None else pr.expr(pc.lower),
                         "hi": pos_inf if pc.upper is None else pr.expr(pc.upper)})
        out.append(rows)
    return out


def sim_context(spec: Spec) -> dict:
    """Template context for NAME_sim.c and NAME_sim.py: plant rows, bounds, reference, defaults."""
    name = spec.name
    rows = plant_rows(spec)
    c_names = {st.symbol: f"x[{i}]" for i, st in enumerate(spec.states)} | {T: "t", U: "u"}
    py_names = dict(c_names)
    c = CPrinter(f"{name}_sim", "double", c_names)
    py = PyPrinter(py_names)
    c_rows = [c.expr(r) for r in rows]
    py_rows = [py.expr(r) for r in rows]
    c_bounds = _pieces_text(spec, c, "-HUGE_VAL", "HUGE_VAL")
    py_bounds = _pieces_text(spec, py, "-math.inf", "math.inf")
    c_ref, py_ref = c.expr(spec.reference), py.expr(spec.reference)
    c_text = "\n".join(c_rows)
    sim = spec.simulation
    return {
        "sim_c_rows": c_rows, "sim_py_rows": py_rows,
        "sim_c_bounds": c_bounds, "sim_py_bounds": py_bounds,
        "sim_c_reference": c_ref, "sim_py_reference": py_ref,
        "sim_uses_oddpow": f"{name}_sim_oddpow(" in c_text,
        "sim_py_uses_oddpow": "_oddpow(" in "\n".join(py_rows),
        "sim_breaks": [repr(b) for b in breakpoints(spec, sim.horizon)],
        "sim_x0": [repr(float(v)) for v in spec.x0],
        "sim_horizon": repr(sim.horizon), "sim_every": repr(sim.output_dt), "sim_rtol": repr(sim.rtol),
        "sim_atol": repr(sim.atol), "sim_max_steps": str(sim.max_steps), "sim_max_wall": repr(sim.max_wall_s),
        "sim_divergence": repr(sim.divergence), "sim_dt": repr(sim.sampled.dt),
        "sim_columns": columns(spec),
    }


def columns(spec: Spec) -> list[str]:
    """CSV columns of both emitted simulations and of ``simulate``'s trajectories."""
    names = [s.name for s in spec.states]
    n = spec.n
    return (["t"] + names + [f"theta_{i + 1}" for i in range(n)] + ["u", "y_d"]
            + [f"e_{i + 1}" for i in range(n)] + [f"alpha_{i}" for i in range(n)]
            + [f"lower_{nm}" for nm in names] + [f"upper_{nm}" for nm in names])


# ---------------------------------------------------------------- CasADi side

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

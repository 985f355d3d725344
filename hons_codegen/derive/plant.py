"""The nominal plant (12) as sympy rows, and the facts about it every later stage shares.

Plain sympy: the code generator prints these rows into the emitted simulations, and the numeric
side (``numeric.plant``) turns the same rows into CasADi expressions, so both evaluate one model.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.spec.expressions import OddPow
from hons_codegen.spec.model import Spec

U = sp.Symbol("u_plant", real=True)


def plant_rows(spec: Spec, u: sp.Symbol = U, with_params: bool = False) -> list[sp.Expr]:
    """x_i' = f_i + g_i x_{i+1}^{p_i} (i < n), x_n' = f_n + g_n u^{p_n}, odd powers sign-safe.

    With ``with_params`` the plant parameters stay symbols (``spec.param_symbols()``), so one
    compiled simulation runs any drawn parameter set; otherwise their nominal values are in.
    """
    f = spec.plant_f_params if with_params and spec.plant_f_params else spec.plant_f
    g = spec.plant_g_params if with_params and spec.plant_g_params else spec.plant_g
    out = []
    for i, st in enumerate(spec.states):
        nxt = spec.states[i + 1].symbol if i + 1 < spec.n else u
        out.append(f[i] + g[i] * OddPow(nxt, st.p))
    return out


def breakpoints(spec: Spec, horizon: float) -> list[float]:
    """Times inside (0, horizon) where some state's boundaries switch piece (the law switches there)."""
    ends = {float(pc.end) for st in spec.states for pc in st.pieces if pc.end is not None}
    return sorted(e for e in ends if 0.0 < e < horizon)


def columns(spec: Spec) -> list[str]:
    """CSV columns of both emitted simulations and of ``simulate``'s trajectories."""
    names = [s.name for s in spec.states]
    n = spec.n
    return (["t"] + names + [f"theta_{i + 1}" for i in range(n)] + ["u", "y_d"]
            + [f"e_{i + 1}" for i in range(n)] + [f"alpha_{i}" for i in range(n)]
            + [f"lower_{nm}" for nm in names] + [f"upper_{nm}" for nm in names])

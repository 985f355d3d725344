"""What the emitted simulations need from the spec, printed: plant rows, bounds, reference, defaults.

The bounds are printed afresh from the spec pieces rather than read back from the controller, so
a simulation checks the constraints on its own. The rows go through the controllers' printers,
so the sign-safe power rules are the same.
"""

from __future__ import annotations

from hons_codegen.codegen.backends.c.printer import CPrinter
from hons_codegen.codegen.backends.python.printer import PyPrinter
from hons_codegen.derive.plant import U, breakpoints, columns, plant_rows
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec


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
    """Template context for NAME_sim.c and NAME_sim.py."""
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
    sim = spec.simulation
    return {
        "sim_c_rows": c_rows, "sim_py_rows": py_rows,
        "sim_c_bounds": c_bounds, "sim_py_bounds": py_bounds,
        "sim_c_reference": c_ref, "sim_py_reference": py_ref,
        "sim_uses_oddpow": "oddpow" in c.used_helpers,
        "sim_py_uses_oddpow": "oddpow" in py.used_helpers,
        "sim_breaks": [repr(b) for b in breakpoints(spec, sim.horizon)],
        "sim_x0": [repr(float(v)) for v in spec.x0],
        "sim_horizon": repr(sim.horizon), "sim_every": repr(sim.output_dt), "sim_rtol": repr(sim.rtol),
        "sim_atol": repr(sim.atol), "sim_max_steps": str(sim.max_steps), "sim_max_wall": repr(sim.max_wall_s),
        "sim_divergence": repr(sim.divergence), "sim_dt": repr(sim.sampled.dt),
        "sim_columns": columns(spec),
    }

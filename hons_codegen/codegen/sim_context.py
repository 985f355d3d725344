"""What the emitted simulations need from the spec, printed: plant rows, bounds, reference, defaults;
and the runtime pieces (integrator, run loop) copied around them with the prefix substituted.

The bounds are printed afresh from the spec pieces rather than read back from the controller, so
a simulation checks the constraints on its own. The rows go through the controllers' printers,
so the sign-safe power rules are the same. A runtime helper is pasted only when the printer
recorded a call to it.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from hons_codegen.codegen import runtime
from hons_codegen.codegen.backends import c as c_backend
from hons_codegen.codegen.backends import python as py_backend
from hons_codegen.codegen.backends.c.printer import CPrinter
from hons_codegen.codegen.backends.c.sim_structs import c_declarations
from hons_codegen.codegen.backends.python.printer import PyPrinter
from hons_codegen.codegen.printing import Helper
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


C_HEAD = c_backend.RUNTIME_DIR / "sim_runtime.h"
C_BODY = c_backend.RUNTIME_DIR / "sim_runtime.c"
C_INTEGRATOR = c_backend.RUNTIME_DIR / "dopri5.c"
C_FIXED = c_backend.RUNTIME_DIR / "rk4.c"
PY_RUNTIME = py_backend.RUNTIME_DIR / "sim_runtime.py"


def _helpers(path: Path, used: set[Helper], name: str) -> str:
    """The runtime sections of the helpers the printed text calls, in the enumeration's order."""
    return "\n\n".join(runtime.section(path, h.value, name) for h in Helper if h in used)


def c_standalone_files(name: str) -> dict[str, str]:
    """The pieces NAME_sim.c pastes, as files (prefix substituted) that compile on their own beside
    NAME_controller.h, so the runtime is checked apart from any spec part."""
    return {"sim_runtime.h": runtime.whole(C_HEAD, name), "sim_structs.h": c_declarations(name),
            "dopri5.c": runtime.whole(C_INTEGRATOR, name), "rk4.c": runtime.whole(C_FIXED, name),
            "sim_runtime.c": runtime.whole(C_BODY, name)}


def runtime_context(name: str, c_helpers: set[Helper], py_helpers: set[Helper], n_params: int = 0) -> dict:
    """The runtime text the sim templates place around the spec part."""
    return {
        "sim_c_head": runtime.section(C_HEAD, "head", name),
        "sim_c_structs": c_declarations(name, n_params).rstrip("\n"),
        "sim_c_helpers": _helpers(C_BODY, c_helpers, name),
        "sim_c_integrator": runtime.section(C_INTEGRATOR, "integrator", name) + "\n\n"
        + runtime.section(C_FIXED, "fixed", name),
        "sim_c_body": runtime.section(C_BODY, "body", name),
        "sim_py_head": runtime.section(PY_RUNTIME, "head", name),
        "sim_py_helpers": _helpers(PY_RUNTIME, py_helpers, name),
        "sim_py_body": runtime.section(PY_RUNTIME, "body", name),
    }


def sim_context(spec: Spec) -> dict:
    """Template context for NAME_sim.c and NAME_sim.py."""
    name = spec.name
    rows = plant_rows(spec)
    c_names = {st.symbol: f"x[{i}]" for i, st in enumerate(spec.states)} | {T: "t", U: "u"}
    py_names = dict(c_names)
    c_names |= {sym: f"o->plant_params[{k}]" for k, sym in enumerate(spec.param_symbols().values())}
    c = CPrinter(f"{name}_sim", "double", c_names)
    py = PyPrinter(py_names)
    c_rows = [c.expr(r) for r in plant_rows(spec, with_params=True)]  # parameters from the options
    py_rows = [py.expr(r) for r in rows]  # the nominal plant
    dist = spec.deployment.disturbance if spec.deployment is not None else 0
    c_disturbance = None if dist == 0 else c.expr(dist)
    c_bounds = _pieces_text(spec, c, "-HUGE_VAL", "HUGE_VAL")
    py_bounds = _pieces_text(spec, py, "-math.inf", "math.inf")
    c_ref, py_ref = c.expr(spec.reference), py.expr(spec.reference)
    yd = [sp.diff(spec.reference, T, k) for k in range(spec.n)]  # caller-supplied signals: what a caller passes
    sim = spec.simulation
    return runtime_context(name, c.used_helpers, py.used_helpers, len(spec.plant_params)) | {
        "sim_c_rows": c_rows, "sim_py_rows": py_rows, "sim_c_disturbance": c_disturbance,
        "sim_plant_params": [repr(float(v)) for v in spec.plant_params.values()],
        "sim_param_names": list(spec.plant_params),
        "sim_c_bounds": c_bounds, "sim_py_bounds": py_bounds,
        "sim_c_reference": c_ref, "sim_py_reference": py_ref,
        "sim_c_yd": [c.expr(e) for e in yd], "sim_py_yd": [py.expr(e) for e in yd],
        "sim_breaks": [repr(b) for b in breakpoints(spec, sim.horizon)],
        "sim_x0": [repr(float(v)) for v in spec.x0],
        "sim_horizon": repr(sim.horizon), "sim_every": repr(sim.output_dt), "sim_rtol": repr(sim.rtol),
        "sim_atol": repr(sim.atol), "sim_max_steps": str(sim.max_steps), "sim_max_wall": repr(sim.max_wall_s),
        "sim_divergence": repr(sim.divergence), "sim_dt": repr(sim.sampled.dt),
        "sim_columns": columns(spec),
    }

"""The one description of the simulation's C structs: options, result and row buffer.

``NAME_sim.c`` declares these structs from the fields below (``c_declarations``), and the
simulate command's ctypes view of the compiled simulation is built from the same fields
(``ctypes_structs``), so the two can only disagree if a C type and its ctypes type do; a test
compiles the declarations and compares ``sizeof`` and ``offsetof`` with ctypes. C type names use
the runtime's placeholder prefix (``hons_``), substituted like the runtime text.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

from hons_codegen.codegen.runtime import substitute_prefix

# C spelling -> ctypes type; a function pointer is passed as an address
CTYPES: dict[str, type] = {
    "int": ctypes.c_int,
    "long": ctypes.c_long,
    "double": ctypes.c_double,
    "double *": ctypes.POINTER(ctypes.c_double),
    "const double *": ctypes.POINTER(ctypes.c_double),
    "const void *": ctypes.c_void_p,
    "void *": ctypes.c_void_p,
    "hons_sim_progress": ctypes.c_void_p,
}


@dataclass(frozen=True)
class Field:
    name: str
    ctype: str  # a key of CTYPES
    count: str | None = None  # None: a scalar; "N": one per state (HONS_N); "SIM_NP": one per plant parameter
    comment: str = ""


@dataclass(frozen=True)
class Struct:
    tag: str  # the C name after the prefix, e.g. "sim_options"
    comment: str
    fields: tuple[Field, ...]


D, L, I_ = "double", "long", "int"

OPTIONS = Struct("sim_options", "What to run; hons_sim_defaults fills it from the spec.", (
    Field("horizon", D, comment="end time"),
    Field("every", D, comment="spacing of the output rows"),
    Field("dt", D, comment="sample period; 0 selects continuous time"),
    Field("rtol", D, comment="relative integrator tolerance"),
    Field("atol", D, comment="absolute integrator tolerance"),
    Field("max_wall_s", D, comment="wall-clock cap"),
    Field("divergence", D, comment="divergence limit on |x_i| (theta must stay finite; u is reported, not limited)"),
    Field("max_steps", L, comment="step cap (accepted + rejected)"),
    Field("x0", D, "N", "initial state"),
    Field("progress", "hons_sim_progress", comment="NULL: silent"),
    Field("progress_ctx", "void *"),
    Field("plant_params", D, "SIM_NP", "plant.params in declaration order (the nominal values by default)"),
    Field("noise", "const double *", comment="sampled data: noise_rows x HONS_N added to the measured x (NULL: none)"),
    Field("noise_rows", L, comment="rows of noise; samples beyond it are measured exactly"),
    Field("delay", I_,
          comment="sampled data: apply u this many samples (0 to HONS_SIM_MAX_DELAY) after it is computed"),
    Field("noise_gain", D, "N", "factor on each state's noise column (1: as given)"),
    Field("disturbance", D, comment="scale of deployment.disturbance added to dx_n/dt (0: the nominal plant)"),
    Field("design", "const void *", comment="runtime parameters: a hons_params record (NULL: the defaults)"),
    Field("method", I_, comment="sampled data: HONS_SIM_DOPRI5 (adaptive) or HONS_SIM_RK4 (fixed steps)"),
    Field("substeps", I_, comment="HONS_SIM_RK4: classical Runge-Kutta steps per sample (>= 1)"),
    Field("error_after", D, comment="sampled data: |x_1 - y_d| is measured at samples t >= this"),
    Field("u_limit", D, comment="sampled data: |u| >= u_limit (1 - 1e-12) counts as saturated (0: no limit)"),
))

RESULT = Struct("sim_result", "How a run ended.", (
    Field("status", I_, comment="HONS_SIM_*"),
    Field("state", I_, comment="1-based state concerned, 0 if none"),
    Field("code", I_, comment="last controller return code (HONS_ERR_*)"),
    Field("t", D, comment="time reached"),
    Field("value", D, comment="that state's value at t"),
    Field("lower", D, comment="its lower bound L_i(t)"),
    Field("upper", D, comment="its upper bound H_i(t)"),
    Field("h", D, comment="step size when stopped"),
    Field("hmin", D, comment="smallest accepted step"),
    Field("hmax", D, comment="largest accepted step"),
    Field("steps", L, comment="accepted steps"),
    Field("rejected", L, comment="rejected steps"),
    Field("rhs_evals", L, comment="right-hand side evaluations"),
    Field("rows", L, comment="rows written"),
    Field("stiff", L, comment="accepted steps at the explicit method's stability limit (h |lambda| > 3.25)"),
    Field("x", D, "N", "state at t"),
    Field("theta", D, "N", "adaptive estimates at t"),
    Field("u", D, comment="the last control value"),
    Field("t_row", D, comment="time of the last row written"),
    Field("t_measured", D, comment="time of the last point measured"),
    Field("m_points", L, comment="sampled data: points measured (every sample, the end or the stop)"),
    Field("m_outside", L, comment="points with some x_i not strictly inside (L_i, H_i)"),
    Field("m_margin", D, comment="smallest min(x_i - L_i, H_i - x_i) over points and finite bounds"),
    Field("m_err_max", D, comment="largest |x_1 - y_d| at points t >= error_after"),
    Field("m_err_sq", D, comment="sum of (x_1 - y_d)^2 at those points"),
    Field("m_err_n", L, comment="how many such points"),
    Field("m_u_max", D, comment="largest |u| applied"),
    Field("m_sat", L, comment="samples with |u| at u_limit"),
    Field("m_samples", L, comment="samples (the points less the end or stop point)"),
))

BUFFER = Struct("sim_buffer", "Rows stored into caller memory by hons_sim_buffer_sink (for ctypes).", (
    Field("data", "double *", comment="capacity * ncol doubles, row after row"),
    Field("capacity", L, comment="rows data can hold; later rows are dropped"),
    Field("rows", L, comment="rows stored"),
))

STRUCTS: tuple[Struct, ...] = (OPTIONS, RESULT, BUFFER)


def _c_field(f: Field) -> str:
    star = f.ctype.endswith("*")
    base = f.ctype.rstrip(" *")
    dims = "" if f.count is None else f"[HONS_{f.count}]"
    return f"{base} {'*' if star else ''}{f.name}{dims};"


def c_declarations(name: str, n_params: int = 0) -> str:
    """The C definitions of every struct (their typedefs are in the runtime's head section)."""
    out: list[str] = [f"#define {name.upper()}_SIM_NP {param_slots(n_params)} /* slots of plant_params */", ""]
    for st in STRUCTS:
        decls = [substitute_prefix(_c_field(f), name) for f in st.fields]
        width = max(len(d) for d in decls)
        out += [substitute_prefix(f"/* {st.comment} */", name), f"struct {name}_{st.tag} {{"]
        for f, d in zip(st.fields, decls, strict=True):
            out.append(f"    {d.ljust(width)} /* {substitute_prefix(f.comment, name)} */" if f.comment else f"    {d}")
        out += ["};", ""]
    return "\n".join(out)


def param_slots(n_params: int) -> int:
    """HONS_SIM_NP: C has no zero-length arrays, so a plant without parameters keeps one slot."""
    return max(1, n_params)


def ctypes_fields(st: Struct, n: int, n_params: int = 0) -> list[tuple[str, type]]:
    counts = {"N": n, "SIM_NP": param_slots(n_params)}
    return [(f.name, CTYPES[f.ctype] if f.count is None else CTYPES[f.ctype] * counts[f.count]) for f in st.fields]


def ctypes_structs(n: int, n_params: int = 0) -> dict[str, type[ctypes.Structure]]:
    """ctypes ``Structure`` classes of every struct for a spec with n states, keyed by tag."""
    out: dict[str, type[ctypes.Structure]] = {}
    for st in STRUCTS:
        cls_name = "".join(w.title() for w in st.tag.split("_"))
        out[st.tag] = type(cls_name, (ctypes.Structure,), {"_fields_": ctypes_fields(st, n, n_params)})
    return out

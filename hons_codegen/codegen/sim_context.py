"""The runtime pieces the emitted simulations paste around the spec part (integrator, run loop,
helpers), and the bounds as the simulations print them.

The bounds are printed afresh from the spec pieces rather than read back from the controller, so
a simulation checks the constraints on its own. A runtime helper is pasted only when the printer
recorded a call to it (``printing.Helper``), in the enumeration's order.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from hons_codegen.codegen import runtime
from hons_codegen.codegen.backends.c.sim_structs import c_declarations
from hons_codegen.codegen.printing import Helper, SharedPrinter
from hons_codegen.spec.model import Spec

_BACKENDS = Path(__file__).resolve().parent / "backends"
C_HEAD = _BACKENDS / "c" / "runtime" / "sim_runtime.h"
C_BODY = _BACKENDS / "c" / "runtime" / "sim_runtime.c"
C_INTEGRATOR = _BACKENDS / "c" / "runtime" / "dopri5.c"
C_FIXED = _BACKENDS / "c" / "runtime" / "rk4.c"
PY_RUNTIME = _BACKENDS / "python" / "runtime" / "sim_runtime.py"


def pieces_text(spec: Spec, pr: SharedPrinter, neg_inf: str, pos_inf: str) -> list[list[dict]]:
    """Per state and piece: the piece's time condition and its bounds, printed by ``pr``."""
    out = []
    for st in spec.states:
        rows = []
        for pc in st.pieces:
            rows.append({"cond": None if pc.end is None else f"t <= {pr.lit(pc.end)}",
                         "lo": neg_inf if pc.lower is None else pr.expr(pc.lower),  # type: ignore[attr-defined]
                         "hi": pos_inf if pc.upper is None else pr.expr(pc.upper)})  # type: ignore[attr-defined]
        out.append(rows)
    return out


def timed_text(spec: Spec, reference: sp.Expr, pr: SharedPrinter, neg_inf: str, pos_inf: str) -> dict | None:
    """The bounds and y_d at one time with their common terms taken once (sympy ``cse``: sin(t),
    2^(-0.3 t) shared by L_i, H_i and y_d), for the sampled loop, which needs all three at every
    sample; None when a bound has several pieces (the loop then calls bounds and reference)."""
    if any(len(st.pieces) != 1 for st in spec.states):
        return None
    exprs = [e for st in spec.states for e in (st.pieces[0].lower, st.pieces[0].upper) if e is not None]
    temps, reduced = sp.cse([*exprs, reference], symbols=sp.numbered_symbols("tm_"), optimizations=None)
    temps, reduced = _with_signs(temps, reduced)
    for sym, _ in temps:
        pr.symbol_names[sym] = str(sym)  # type: ignore[attr-defined]
    out = iter(reduced)
    lo, hi = [], []
    for st in spec.states:
        pc = st.pieces[0]
        lo.append(neg_inf if pc.lower is None else pr.expr(next(out)))  # type: ignore[attr-defined]
        hi.append(pos_inf if pc.upper is None else pr.expr(next(out)))  # type: ignore[attr-defined]
    return {"temps": [(str(sym), pr.expr(e)) for sym, e in temps],  # type: ignore[attr-defined]
            "lo": lo, "hi": hi, "yd": pr.expr(next(out))}  # type: ignore[attr-defined]


def _with_signs(temps: list, reduced: list) -> tuple[list, list]:
    """The temporaries as real symbols that carry what their definitions are known to be (sin(t)**2
    is nonnegative), so a power of a temporary is printed as the power of what it stands for."""
    out, sub = [], {}
    for sym, e in temps:
        e = e.xreplace(sub)
        known = {k: True for k in ("positive", "nonnegative") if getattr(e, f"is_{k}")}
        new = sp.Symbol(str(sym), real=True, **known)
        sub[sym] = new
        out.append((new, e))
    return out, [r.xreplace(sub) for r in reduced]


def helpers_text(path: Path, used: set[Helper], name: str) -> str:
    """The runtime sections of the helpers the printed text calls, in the enumeration's order."""
    return "\n\n".join(runtime.section(path, h.value, name) for h in Helper if h in used)


def c_standalone_files(name: str) -> dict[str, str]:
    """The pieces NAME_sim.c pastes, as files (prefix substituted) that compile on their own beside
    NAME_controller.h, so the runtime is checked apart from any spec part."""
    return {"sim_runtime.h": runtime.whole(C_HEAD, name), "sim_structs.h": c_declarations(name),
            "dopri5.c": runtime.whole(C_INTEGRATOR, name), "rk4.c": runtime.whole(C_FIXED, name),
            "sim_runtime.c": runtime.whole(C_BODY, name)}


def c_runtime(name: str, helpers: set[Helper], n_params: int) -> dict:
    """The C runtime text NAME_sim.c places around the spec part."""
    return {"sim_head": runtime.section(C_HEAD, "head", name),
            "sim_structs": c_declarations(name, n_params).rstrip("\n"),
            "sim_helpers": helpers_text(C_BODY, helpers, name),
            "sim_integrator": runtime.section(C_INTEGRATOR, "integrator", name) + "\n\n"
            + runtime.section(C_FIXED, "fixed", name),
            "sim_body": runtime.section(C_BODY, "body", name)}


def py_runtime(name: str, helpers: set[Helper]) -> dict:
    """The Python runtime text NAME_sim.py places around the spec part."""
    return {"sim_head": runtime.section(PY_RUNTIME, "head", name),
            "sim_helpers": helpers_text(PY_RUNTIME, helpers, name),
            "sim_body": runtime.section(PY_RUNTIME, "body", name)}

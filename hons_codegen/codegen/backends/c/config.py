"""The C99 backend as one object: its templates, printer, statement writer and template context."""

from __future__ import annotations

import sympy as sp

from hons_codegen.codegen.backends.base import Backend, Output
from hons_codegen.codegen.backends.c import NAME, RUNTIME_DIR, TEMPLATE_DIR
from hons_codegen.codegen.backends.c.printer import CPrinter, pow_root_table
from hons_codegen.codegen.backends.c.statements import CLang
from hons_codegen.codegen.context import law, shared
from hons_codegen.codegen.escape import c_comment
from hons_codegen.codegen.printing import Helper
from hons_codegen.codegen.sim_context import c_runtime, pieces_text, timed_text
from hons_codegen.derive.program import Plant, Program, Role
from hons_codegen.spec.model import Spec

# how the simulation reads the plant rows' symbols (o: the run's options, which carry the parameters)
_SIM_READ = {Role.STATE: "x[{i}]", Role.TIME: "t", Role.PLANT_INPUT: "u", Role.PLANT_PARAMETER: "o->plant_params[{i}]"}


# the seeded roots: q, the helper the printer records, the template's key
_ROOTS = ((3, Helper.POW_THIRD, "pow_third"), (5, Helper.POW_FIFTH, "pow_fifth"),
          (7, Helper.POW_SEVENTH, "pow_seventh"))


def sim_context(plant: Plant, spec: Spec) -> dict:
    """NAME_sim.c's spec part (the rows with the plant parameters read from the options, bounds,
    reference) and the runtime around it; the plant FMU prints the same rows."""
    pr = CPrinter(f"{spec.name}_sim", "double", {s.symbol: _SIM_READ[s.role].format(i=s.index)
                                                 for s in plant.symbols})
    out = {"sim_rows": [pr.expr(r) for r in plant.param_rows],
           "sim_disturbance": None if plant.disturbance == 0 else pr.expr(plant.disturbance),
           "sim_bounds": pieces_text(spec, pr, "-HUGE_VAL", "HUGE_VAL"),
           "sim_reference": pr.expr(plant.reference), "sim_yd": [pr.expr(e) for e in plant.reference_derivatives],
           "sim_timed": timed_text(spec, plant.reference, pr, "-HUGE_VAL", "HUGE_VAL")}
    return out | c_runtime(spec.name, pr.used_helpers, len(spec.plant_params))


def context(backend: Backend, program: Program, spec: Spec) -> dict:
    on = program.caller.any
    fl = spec.real == "float"
    w = backend.writer(program, spec)
    return shared(program, spec) | law(w, program, spec, c_comment) | {
        # recorded by law(); a root's table only where the law calls it
        **{key: pow_root_table(q) if w.p.uses(helper) else None for q, helper, key in _ROOTS},
        **{f"uses_{key}": w.p.uses(helper) for _, helper, key in _ROOTS},
        "uses_pow_sq": w.p.uses(Helper.POW_SQ),
        "tiny": CPrinter(spec.name, spec.real, {}).lit(sp.Rational(1, 10**15) if fl else sp.Rational(1, 10**150)),
        "fsuffix": "f" if fl else "", "lsuffix": "F" if fl else "",
        "in_param": f", const {spec.name}_inputs *in" if on else "", "in_arg": ", in" if on else "",
    } | sim_context(program.plant, spec)


BACKEND = Backend(
    name=NAME,
    outputs=(Output("{name}_controller.h", "controller.h.j2", 0), Output("{name}_controller.c", "controller.c.j2", 1),
             Output("{name}_sim.c", "sim.c.j2", 3), Output("{name}.mk", "spec.mk.j2", 5),
             Output("{name}.cmake", "spec.cmake.j2", 6),
             # the same text for every spec: each includes every NAME.mk / NAME.cmake present
             Output("Makefile", "Makefile.j2", 7), Output("CMakeLists.txt", "CMakeLists.txt.j2", 8)),
    printer=CPrinter, writer=CLang, make_context=context, template_dir=TEMPLATE_DIR, runtime_dir=RUNTIME_DIR)

"""The Python backend as one object: its templates, printer, statement writer and template context."""

from __future__ import annotations

from hons_codegen.codegen.backends.base import Backend, Output
from hons_codegen.codegen.backends.python import NAME, RUNTIME_DIR, TEMPLATE_DIR
from hons_codegen.codegen.backends.python.batch import batch_body
from hons_codegen.codegen.backends.python.control_body import fast_entry, u_body
from hons_codegen.codegen.backends.python.printer import PyPrinter
from hons_codegen.codegen.backends.python.record import COMMENTS, fields, initial
from hons_codegen.codegen.backends.python.statements import PyLang
from hons_codegen.codegen.context import law, shared
from hons_codegen.codegen.escape import py_docstring
from hons_codegen.codegen.sim_context import pieces_text, py_runtime
from hons_codegen.derive.program import Plant, Program, Role
from hons_codegen.spec.model import Spec

# the nominal plant: its parameters are numbers in the rows
_SIM_READ = {Role.STATE: "x[{i}]", Role.TIME: "t", Role.PLANT_INPUT: "u"}


def sim_context(plant: Plant, spec: Spec) -> dict:
    """NAME_sim.py's spec part (the nominal rows, bounds, reference) and the runtime around it."""
    pr = PyPrinter({s.symbol: _SIM_READ[s.role].format(i=s.index) for s in plant.symbols if s.role in _SIM_READ})
    out = {"sim_rows": [pr.expr(r) for r in plant.rows],
           "sim_bounds": pieces_text(spec, pr, "-math.inf", "math.inf"),
           "sim_reference": pr.expr(plant.reference), "sim_yd": [pr.expr(e) for e in plant.reference_derivatives]}
    return out | py_runtime(spec.name, pr.used_helpers)


def context(backend: Backend, program: Program, spec: Spec) -> dict:
    on = program.caller.any
    helpers = PyLang(program, spec).fuzzy_helpers()
    body, written = batch_body(program, spec)
    w = backend.writer(program, spec)
    scalar = law(w, program, spec, py_docstring)
    assert isinstance(w, PyLang)
    scalar["body"] = [*w.record_head(), *scalar["body"], "", *w.record_tail()]  # record.py
    return shared(program, spec) | scalar | {
        # Signals' fields and their defaults (record.py)
        "record": [(name, initial(default, ps) + (f"  # {COMMENTS[name]}" if name in COMMENTS else ""))
                   for name, default, ps in fields(w.saturation)],
        "fuzzy_helpers": helpers,  # each unrolled step's _fuzzy_diag_K (fuzzy.py)
        "tiny": "1e-150", "in_param": ", inputs: Inputs" if on else "", "in_arg": ", inputs" if on else "",
        "batch_body": body,  # the same program over numpy arrays (evaluate_batch)
        "batch_written": written,  # the record's signals batch_body sets at every point
        "u_body": u_body(program, spec),  # the same program without the signals record (control)
        "u_entry": fast_entry(spec.n),  # control's test of plain inputs, unrolled
    } | sim_context(program.plant, spec)


BACKEND = Backend(
    name=NAME,
    outputs=(Output("{name}_controller.py", "controller.py.j2", 2), Output("{name}_sim.py", "sim.py.j2", 4)),
    printer=PyPrinter, writer=PyLang, make_context=context, template_dir=TEMPLATE_DIR, runtime_dir=RUNTIME_DIR)

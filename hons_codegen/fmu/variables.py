"""The variables of the two FMUs, listed once: modelDescription.xml and the C wrapper's
fmi2Get/fmi2Set switches are both written from these lists, so they cannot disagree.

Value references are unique across types (FMI 2.0 allows a reference per type; one numbering is
easier to read in a log). Names are the spec's own identifiers (state and parameter names pass
the loader's identifier check), so they need no escaping in C; the XML writer escapes anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from hons_codegen.derive.inputs import CallerSignals
from hons_codegen.derive.params import MEANING, PER_STEP, default_values
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec, State


@dataclass(frozen=True)
class Var:
    name: str
    vr: int
    kind: str  # "Real" or "Integer"
    causality: str  # input, output, parameter
    variability: str  # continuous, discrete, fixed, tunable
    c: str  # the C lvalue in the instance (``inst->`` prefix added by the template)
    start: float | int | None = None
    description: str = ""
    initial: str | None = None  # only where FMI 2.0 lets it differ from the default

    @property
    def unknown(self) -> bool:
        """Listed under ModelStructure/Outputs and InitialUnknowns."""
        return self.causality == "output"


def _f(v: object) -> float:
    return float(v)


def controller_variables(spec: Spec, caller: CallerSignals | None = None) -> list[Var]:
    """Inputs x (and caller signals), outputs u, theta-hat, code, saturated; runtime parameters."""
    n, out, vr = spec.n, [], 1

    def add(*args: object, **kw: object) -> None:
        nonlocal vr
        out.append(Var(args[0], vr, *args[1:], **kw))
        vr += 1

    for i, st in enumerate(spec.states):
        add(st.name, "Real", "input", "continuous", f"x[{i}]", _f(spec.x0[i]), f"measured state x_{i + 1}")
    if caller is not None and caller.reference:
        for k in range(n):
            add(f"yd_{k}", "Real", "input", "continuous", f"in.yd[{k}]",
                _f(sp.diff(spec.reference, T, k).subs(T, 0)), f"y_d^({k}), the reference's derivative of order {k}")
    if caller is not None:
        for i in caller.bounds:
            st = spec.states[i]
            for side in ("lower", "upper"):
                add(f"{side}_{st.name}", "Real", "input", "continuous", f"in.{side}[{i}]",
                    _bound_at_0(st, side), f"{'L' if side == 'lower' else 'H'}_{i + 1}(t) of {st.name}")
    add("u", "Real", "output", "discrete", "u", None, "control input (59), held over the step")
    for i in range(n):
        add(f"theta_{i + 1}", "Real", "output", "discrete", f"state.theta[{i}]", None,
            f"adaptive estimate Theta-hat_{i + 1}")
    if spec.runtime_params:
        for f, v in default_values(spec).items():
            if f in PER_STEP:
                for i, x in enumerate(v):
                    add(f"{f}_{i + 1}", "Real", "parameter", "tunable", f"params.{f}[{i}]", _f(x),
                        f"{MEANING[f]}, step {i + 1}")
            else:
                add(f, "Real", "parameter", "tunable", f"params.{f}", _f(v), MEANING[f])
    add("code", "Integer", "output", "discrete", "code", None, "return code of the last step (0: ok)")
    add("saturated", "Integer", "output", "discrete", "saturated", None, "1 when u is at the actuator limit")
    return out


def _bound_at_0(st: State, side: str) -> float:
    pc = st.pieces[0]
    e = pc.lower if side == "lower" else pc.upper
    return _f(e.subs(T, 0)) if e is not None else (-1e300 if side == "lower" else 1e300)


def plant_variables(spec: Spec) -> list[Var]:
    """Input u; outputs x (their start values are x(0)); the plant parameters, the disturbance
    scale and the integration step as parameters."""
    out, vr = [], 1

    def add(*args: object, **kw: object) -> None:
        nonlocal vr
        out.append(Var(args[0], vr, *args[1:], **kw))
        vr += 1

    add("u", "Real", "input", "continuous", "u", 0.0, "the plant's input, held over the step")
    for i, st in enumerate(spec.states):
        add(st.name, "Real", "output", "continuous", f"x[{i}]", _f(spec.x0[i]),
            f"state x_{i + 1} (its start value is x_{i + 1}(0))", initial="exact")
    for k, (name, v) in enumerate(spec.plant_params.items()):
        add(name, "Real", "parameter", "fixed", f"o.plant_params[{k}]", _f(v), "plant parameter")
    add("disturbance", "Real", "parameter", "fixed", "o.disturbance", 0.0,
        "scale of deployment.disturbance added to dx_n/dt (0: the nominal plant)")
    add("h_max", "Real", "parameter", "fixed", "h_max", 1e-3, "largest internal RK4 step, s")
    return out

"""The numbers the derived law holds must survive as literals of the chosen real type.

The spec's own numbers are checked where they are written (``spec.limits``), but the law
combines them: epsilon_i^2, 1/(4 a_i), the Young constants of phi_i. With ``codegen.real: float``
an epsilon of 1e-30 is a fine float, yet epsilon^2 = 1e-60 is 0 in float, and G_i of (53) would
divide 0 by 0 at e_i = 0. Each constant the printers emit as one literal (``limits.constant_problem``:
the constant part of a sum or product, judged on its rigorous enclosure) is checked against the
type's normal range.
"""

from __future__ import annotations

from hons_codegen.derive.derivation import Derivation, Quantity, derive
from hons_codegen.spec.limits import law_constant_problem
from hons_codegen.spec.model import Spec


def _quantities(d: Derivation) -> list[Quantity]:
    out = list(d.reference)
    for sb in d.states:
        for pb in sb.pieces:
            out += list(pb.bounds) + list(pb.values)
    return out + d.step_quantities()


def constant_problems(spec: Spec) -> list[tuple[str, str]]:
    """(quantity name, why) for each derived constant that is no usable ``spec.real`` literal."""
    d = derive(spec)
    out: list[tuple[str, str]] = []
    for q in _quantities(d):
        why = law_constant_problem(q.expr, spec.real)
        if why is not None:
            out.append((q.name, why))
    return out

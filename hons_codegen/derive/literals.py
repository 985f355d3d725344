"""The numbers the derived law holds must survive as literals of the chosen real type.

The spec's own numbers are checked where they are written (``spec.limits``), but the law
combines them: epsilon_i^2, 1/(4 a_i), the Young constants of phi_i. With ``codegen.real: float``
an epsilon of 1e-30 is a fine float, yet epsilon^2 = 1e-60 is 0 in float, and G_i of (53) would
divide 0 by 0 at e_i = 0. Every exact number, and every constant subexpression (like
(5/7)^(5/7)), of the folded derivation is checked against the type's normal range.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.derive.derivation import Derivation, Quantity, derive
from hons_codegen.spec.limits import REAL_RANGE, number_problem
from hons_codegen.spec.model import Spec


def _quantities(d: Derivation) -> list[Quantity]:
    out = list(d.reference)
    for sb in d.states:
        for pb in sb.pieces:
            out += list(pb.bounds) + list(pb.values)
    return out + d.step_quantities()


def _constant_problem(e: sp.Expr, real: str) -> str | None:
    from hons_codegen.spec.intervals import Undefined, Unsupported, enclose

    big, tiny = REAL_RANGE[real]
    try:
        iv = enclose(e, 0.0, 0.0)
    except (Undefined, Unsupported):
        return None
    lo, hi = abs(iv.lo), abs(iv.hi)
    if min(lo, hi) > big or (iv.lo > 0 or iv.hi < 0) and max(lo, hi) < tiny:
        return f"{e} is about {0.5 * (iv.lo + iv.hi):.3g}, outside the normal range of {real} ({tiny:.3g} .. {big:.3g})"
    return None


def constant_problems(spec: Spec) -> list[tuple[str, str]]:
    """(quantity name, why) for each derived constant that is no usable ``spec.real`` literal."""
    d = derive(spec)
    out: list[tuple[str, str]] = []
    for q in _quantities(d):
        why = None
        for atom in sorted(q.expr.atoms(sp.Rational), key=lambda r: -abs(r)):
            why = number_problem(atom, spec.real)
            if why:
                break
        if why is None:
            for sub in sp.preorder_traversal(q.expr):
                if isinstance(sub, sp.Expr) and sub.is_number and not sub.is_Rational and sub.args:
                    why = _constant_problem(sub, spec.real)
                    if why:
                        break
        if why is not None:
            out.append((q.name, why))
    return out


"""What a caller passes for caller-supplied signals, computed from the spec's own expressions.

verify and the tests feed these into a controller generated with ``--caller-signals``: y_d and its
derivatives (Assumption 2) and the bounds L_i(t), H_i(t) (13) of the piece active at t (-inf / inf
for a side the piece leaves open), for every state (the controller reads only the listed ones).
"""

from __future__ import annotations

import math

import sympy as sp

from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec

_CACHE: dict[tuple[str, str], tuple] = {}


def _functions(spec: Spec):
    key = (spec.file, spec.source_sha256)
    if key in _CACHE:
        return _CACHE[key]
    yd = [sp.lambdify(T, sp.diff(spec.reference, T, k), "math") for k in range(spec.n)]
    pieces = [[(pc, None if pc.lower is None else sp.lambdify(T, pc.lower, "math"),
                None if pc.upper is None else sp.lambdify(T, pc.upper, "math")) for pc in st.pieces]
              for st in spec.states]
    _CACHE[key] = (yd, pieces)
    return yd, pieces


def expression_inputs(spec: Spec, t: float) -> dict[str, list[float]]:
    """{"yd": [y_d^(k)(t)], "lower": [L_i(t)], "upper": [H_i(t)]} from the spec's expressions."""
    yd, pieces = _functions(spec)
    lower, upper = [], []
    for st, fns in zip(spec.states, pieces, strict=True):
        k = next((k for k, pc in enumerate(st.pieces) if pc.end is None or t <= float(pc.end)), len(st.pieces) - 1)
        _, lo, hi = fns[k]  # the piece active at t, as State.piece_at
        lower.append(-math.inf if lo is None else float(lo(t)))
        upper.append(math.inf if hi is None else float(hi(t)))
    return {"yd": [float(f(t)) for f in yd], "lower": lower, "upper": upper}

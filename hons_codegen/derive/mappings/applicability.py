"""Does a state's mapping apply to its boundaries? A located spec error (exit 2) where it does not.

A mapping applies to a piece when it has a form for the piece's kind (``base.derive_forms``: the
limit exists and still depends on x) and its own conditions hold over the piece's window, proved
like (15) by interval branch-and-bound (``spec.intervals.prove_positive``, docs/mathematics.md §2).
Whether mu can vanish, whether xi is monotone and a barrier is what `hons-codegen mappings` and
verify's mapping checks answer: a mapping can apply and still fail those (docs/mappings.md).
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import sympy as sp

from hons_codegen.derive.mappings import MAPPINGS, UMF, Bound, for_state
from hons_codegen.derive.mappings.base import H, L
from hons_codegen.spec.expressions import ExpressionError, parse_number_literal
from hons_codegen.spec.intervals import Unsupported, prove_positive
from hons_codegen.spec.model import Piece, Spec, window

Add = Callable[[tuple, str], None]
_WORD = {"lower": "a lower bound only", "upper": "an upper bound only", "none": "no bounds",
         "two-sided": "two-sided bounds"}


def _number(add: Add, path: tuple, value) -> sp.Rational | None:
    try:
        return parse_number_literal(value)
    except ExpressionError as exc:
        add(path, str(exc))
        return None


def _params(raw, n: int, add: Add) -> dict[str, dict[str, tuple[sp.Rational, ...]]]:
    out: dict[str, dict[str, tuple[sp.Rational, ...]]] = {}
    for name, given in (raw.mapping_params or {}).items():
        path = ("mapping_params", name)
        m = MAPPINGS.get(name)
        if m is None:
            add(path, f"unknown mapping '{name}' (known: {', '.join(MAPPINGS)})")
            continue
        if m is UMF:
            add(path, "the constants of (14) are states[i].L_bar and states[i].H_under")
            continue
        keys = [p.key for p in m.params]
        for key, value in given.items():
            if key not in keys:
                add(path + (key,), f"{name} {m.eq} has no constant '{key}'"
                    + (f" (it has: {', '.join(keys)})" if keys else " (it has none)"))
                continue
            vals = value if isinstance(value, list) else [value] * n
            if len(vals) != n:
                add(path + (key,), f"expected one number or one per state ({n}), got {len(vals)}")
                continue
            nums = [_number(add, path + (key, j) if isinstance(value, list) else path + (key,), v)
                    for j, v in enumerate(vals)]
            if all(v is not None for v in nums):
                out.setdefault(name, {})[key] = tuple(nums)  # type: ignore[arg-type]
    return out


def resolve_mappings(spec: Spec, raw, add: Add, check: bool = True) -> Spec:
    """The spec's ``mapping`` / ``states[i].mapping`` / ``mapping_params`` resolved into the Spec,
    then (with ``check``) every state's mapping checked against its boundaries (problems to ``add``)."""
    top = raw.mapping
    if top is not None and top not in MAPPINGS:
        add(("mapping",), f"unknown mapping '{top}' (known: {', '.join(MAPPINGS)})")
        top = None
    states, paths = [], []
    for i, (st, rs) in enumerate(zip(spec.states, raw.states, strict=True)):
        name, path = (rs.mapping, ("states", i, "mapping")) if rs.mapping is not None else (top, ("mapping",))
        if name is not None and name not in MAPPINGS:
            add(path, f"unknown mapping '{name}' (known: {', '.join(MAPPINGS)})")
            name = None
        states.append(dc.replace(st, mapping=name or "umf"))
        paths.append(path if name is not None else ("states", i))
    out = dc.replace(spec, states=tuple(states), mapping_params=_params(raw, spec.n, add))
    for i, path in enumerate(paths if check else []):
        for msg in state_problems(out, i, include_umf=False):
            add(path, msg)
    return out


def state_problems(spec: Spec, i: int, include_umf: bool = True, name: str | None = None) -> list[str]:
    """Why state i's mapping (or ``name``) does not apply, one message per reason; [] if it does."""
    b = for_state(spec, i, name)
    m, st = b.mapping, spec.states[i]
    if m is UMF and not include_umf:
        return []  # (15) is proved for every state by spec.conditions
    out = []
    if m.static is not None:
        why = m.static(spec.n, dict(b.values))
        if why:
            out.append(f"{m.name} {m.eq}: {why}")
    h = float(spec.horizon)
    for k, piece in enumerate(st.pieces):
        where = st.name if len(st.pieces) == 1 else f"{st.name}, piece {k + 1}"
        sup = b.support(piece.kind)
        if sup.form is None:
            out.append(f"{m.name} {m.eq} does not apply to {where} ({_WORD[piece.kind]}): {sup.why}")
            continue
        out += condition_problems(b, piece, h, where)
    return out


def condition_problems(b: Bound, piece: Piece, horizon: float, where: str) -> list[str]:
    """The mapping's own conditions on one piece, proved over its window."""
    out = []
    for cond in b.mapping.conditions:
        bound = piece.lower if cond.side == "lower" else piece.upper
        if bound is None:
            continue
        f = cond.expr.subs({**b.subs, L: piece.lower if piece.lower is not None else L,
                            H: piece.upper if piece.upper is not None else H}, simultaneous=True)
        for a, c in window(piece, horizon):
            try:
                res = prove_positive(f, a, c)
            except Unsupported as exc:
                out.append(f"{where}: cannot check {cond.label} on t in [{a:g}, {c:g}]: {exc}")
                continue
            consts = ", ".join(f"{k} = {v}" for k, v in b.values)
            if res.status == "violated":
                out.append(f"{b.name} {b.mapping.eq} does not apply to {where}: {cond.label} fails at "
                           f"t = {res.worst_t:.6g}" + (f" ({consts})" if consts else ""))
            elif res.status == "inconclusive":
                out.append(f"{b.name} {b.mapping.eq}: could not prove {cond.label} for {where} on t in "
                           f"[{a:g}, {c:g}] (smallest value {res.worst_value:.3g} at t = {res.worst_t:.6g})")
    return out

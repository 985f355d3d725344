"""The Python ``Signals`` record: its fields, and which of them ``_law`` writes once, at its end.

A store into the record per signal (``out.xi[0] = xi_1``) costs an attribute load and an item
store, and a record filled with defaults first costs a call and a list per field, all of it
thrown away on success. So a field whose every element the law sets on every path that reaches
the end, each from a local bound once on that path, is written once after the last block
(``out.xi = [xi_1, xi_2]``); the local still holds the stored value there, so the record is the
same. Any other field starts from its default at the top of the law and is stored where the C
stores it. A failed check refills the whole record (``_fail``), so ``evaluate`` hands ``_law`` a
record with no fields at all.
"""

from __future__ import annotations

from collections.abc import Callable

import sympy as sp

from hons_codegen.codegen.statements import bound_elements
from hons_codegen.derive.program import Assign, BoundCheck, FuzzyCall, Program, Stmt

# each field of Signals, in its order, with the value it holds before the law sets it (the C's
# zeroed struct; no bound is -inf/+inf); a per-state field's default is a tuple of N values
FIELDS: tuple[tuple[str, str, bool], ...] = (
    ("u", "SAFE_U", False), ("theta_dot", "_ZEROS", True), ("xi", "_ZEROS", True), ("e", "_ZEROS", True),
    ("alpha", "_ZEROS", True), ("omega2", "_ZEROS", True), ("lower", "_NO_LOWER", True),
    ("upper", "_NO_UPPER", True), ("mu_n", "0.0", False), ("fault_state", "0", False), ("code", "OK", False))
SATURATION: tuple[tuple[str, str, bool], ...] = (("u_unsat", "SAFE_U", False), ("saturated", "0", False))
COMMENTS = {"u_unsat": "the law's u (59) before the clamp to +-U_MAX", "saturated": "1 when u was clamped, else 0"}


def fields(saturation: bool) -> tuple[tuple[str, str, bool], ...]:
    return FIELDS + (SATURATION if saturation else ())


def initial(default: str, per_state: bool) -> str:
    """A field's value before the law sets it: a fresh list for a per-state field (from a tuple:
    cheaper than [0.0] * N)."""
    return f"[*{default}]" if per_state else default


def _stores(st: Stmt, sym: Callable[[sp.Symbol], str]) -> list[tuple[str, str]]:
    """(record element, the local it takes) of each store the C makes for ``st``."""
    if isinstance(st, Assign) and st.output:
        return [(st.output, sym(st.target))]
    if isinstance(st, FuzzyCall):
        return [(f"omega2[{st.step}]", sym(st.target))]
    if isinstance(st, BoundCheck):
        return [(el, sym(b)) for el, b in bound_elements(st)]
    return []


def binds(st: Stmt) -> list[sp.Symbol]:
    """The symbols ``st`` assigns (an assignment's target; a fuzzy call's value and inverse)."""
    if isinstance(st, Assign):
        return [st.target]
    if isinstance(st, FuzzyCall):
        return [st.target] + ([st.inverse] if st.inverse is not None else [])
    return []


def written_at_end(program: Program, sym: Callable[[sp.Symbol], str], n: int,
                   saturation: bool) -> dict[str, list[str]]:
    """The fields the law may write once at its end -> the local of each element (one for a scalar).

    An element qualifies when it is stored exactly once on every path (outside any time piece, or in
    every piece of a chain from the same local) and that local is bound at most once on any path,
    so at the end it still holds what the store would have read."""
    stored: dict[str, list[str]] = {}  # element -> its locals, one per path event
    bound: dict[str, int] = {}  # local -> the most bindings on one path
    for b in program.blocks:
        pieces = b.branches if len(b.branches) > 1 else ()
        for st in (*b.body, *(b.branches[0].body if len(b.branches) == 1 else ()), *b.after):
            for el, v in _stores(st, sym):
                stored.setdefault(el, []).append(v)
            for s in binds(st):
                bound[sym(s)] = bound.get(sym(s), 0) + 1
        if not pieces:
            continue
        per_piece = [{el: v for st in br.body for el, v in _stores(st, sym)} for br in pieces]
        counts = [[el for st in br.body for el, _ in _stores(st, sym)] for br in pieces]
        for el in set().union(*per_piece):
            values = {p.get(el) for p in per_piece}
            once = all(c.count(el) == 1 for c in counts)
            stored.setdefault(el, []).extend([values.pop()] if len(values) == 1 and None not in values and once
                                             else [None, None])  # not the same local on every path
        for s in {s for br in pieces for st in br.body for s in binds(st)}:
            most = max(sum(1 for st in br.body for x in binds(st) if x == s) for br in pieces)
            bound[sym(s)] = bound.get(sym(s), 0) + most

    def local(el: str) -> str | None:
        vs = stored.get(el, [])
        return vs[0] if len(vs) == 1 and vs[0] is not None and bound.get(vs[0], 0) <= 1 else None

    out: dict[str, list[str]] = {}
    for name, _, per_state in fields(saturation):
        values = [local(el) for el in ([f"{name}[{i}]" for i in range(n)] if per_state else [name])]
        kept = [v for v in values if v is not None]
        if len(kept) == len(values):
            out[name] = kept
    return out


def head(at_end: dict[str, list[str]], saturation: bool, ind: str) -> list[str]:
    """The law's first lines: the defaults of the stored fields it does not write at its end."""
    lines = [f"{ind}out.{name} = {initial(default, ps)}" for name, default, ps in fields(saturation)
             if name not in at_end and name not in _UNSTORED]
    return [f"{ind}# the signals stored where the C stores them (not on every path): their defaults first",
            *lines] if lines else []


def tail(at_end: dict[str, list[str]], saturation: bool, ind: str) -> list[str]:
    """The law's last lines: the record's fields written once, in the order of Signals."""
    lines = [f"{ind}# ---- the signals record, written once (a failed check returned above, with _fail's values) ----"]
    for name, default, ps in fields(saturation):
        if name in at_end:
            vals = at_end[name]
            lines.append(f"{ind}out.{name} = [{', '.join(vals)}]" if ps else f"{ind}out.{name} = {vals[0]}")
        elif name in _UNSTORED:
            lines.append(f"{ind}out.{name} = {initial(default, ps)}")
    return lines


# the fields no statement of the law stores: evaluate sets them after it (code, saturation)
_UNSTORED = frozenset({"fault_state", "code", "u_unsat", "saturated"})

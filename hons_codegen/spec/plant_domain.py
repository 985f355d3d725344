"""The plant's f and g proven defined and finite over the state box, as written.

The paper's f_i and g_i are continuous functions on the constraint set; the fuzzy systems
approximate them there, the simulation integrates them there. A text with a pole or a domain edge
inside the set (``1/x1`` where x1 may be 0, ``sqrt(x2)`` where x2 may be negative) is no such
plant: the simulation meets an inf or a NaN, or an ``ERR_NONFINITE`` in the loop, far from the
spec's line; so is one whose values leave double's range, in which the simulation integrates them
(``exp(1000*x1)``). Here every f_i and g_i is enclosed by Arb from the text as written (the ``ast``, the
same evaluation as ``spec.text_series``, nothing of sympy) over the box of the states it holds
(``spec.plant_proof.state_box``, the box the plant's other proofs use) and t over the horizon.
An enclosure of a cell within double's range proves the cell; otherwise the cell is split at its
side widest against the box's (states' boxes differ by orders of magnitude).
Where the text is undefined or not finite at a point of a cell, the spec is refused there; where
the cells run out (a pole's neighbourhood never encloses finitely), it is refused saying so:
an unfinished proof is never taken as proven.
"""

from __future__ import annotations

import ast
from collections.abc import Callable

from flint import arb, arb_series, ctx

from hons_codegen.budget import checkpoint
from hons_codegen.spec.text_proof import _ball as text_ball
from hons_codegen.spec.text_series import NoSeries, coef, source_series

MAX_CELLS = 2_000  # cells of one field's box; a field that is finite on its box proves in one
PREC = 64  # bits: an enclosure only needs to be finite, not tight
DBL_MAX = arb(2) ** 1024 * (1 - arb(2) ** -53)  # the simulation integrates f and g in double

Add = Callable[[tuple, str], None]
Box = dict[str, tuple[float, float]]


def _ball(lo: float, hi: float) -> arb:
    """[lo, hi] as one ball: text_proof's centre and radius, joined as its ``whole``."""
    c, r = text_ball(lo, hi)
    return c + arb(0, r.upper())


def _value(tree: ast.AST, cell: Box, consts: dict[str, arb]) -> arb | None:
    """The text's enclosure over ``cell`` (None: undefined somewhere in it, or not within double's range)."""
    env = {nm: arb_series([_ball(*iv)], prec=1) for nm, iv in cell.items() if nm != "t"}
    env.update({nm: arb_series([v], prec=1) for nm, v in consts.items()})
    t = _ball(*cell["t"]) if "t" in cell else None
    try:
        v = coef(source_series(tree, t, 1, env), 0)
    except NoSeries:
        return None
    return v if v.is_finite() and abs(v) < DBL_MAX else None


def _point(cell: Box) -> Box:
    return {nm: ((lo + hi) / 2,) * 2 for nm, (lo, hi) in cell.items()}


def _where(cell: Box) -> str:
    return ", ".join(f"{nm} = {lo:.6g}" for nm, (lo, _) in sorted(cell.items()))


def prove_finite(tree: ast.AST, box: Box, consts: dict[str, arb]) -> tuple[str, Box | None]:
    """("proven", None), ("undefined", the point) or ("unfinished", the cell where it stopped)."""
    old = ctx.prec
    ctx.prec = PREC
    try:
        stack, cells = [box], 0
        scale = {nm: (hi - lo) or 1.0 for nm, (lo, hi) in box.items()}  # split the side widest against its box
        while stack:
            checkpoint()
            cell = stack.pop()
            cells += 1
            if _value(tree, cell, consts) is not None:
                continue
            mid = _point(cell)
            if _value(tree, mid, consts) is None:
                return "undefined", mid
            if cells >= MAX_CELLS:
                return "unfinished", cell
            name, (lo, hi) = max(((nm, iv) for nm, iv in cell.items() if iv[1] > iv[0]),
                                 key=lambda kv: (kv[1][1] - kv[1][0]) / scale[kv[0]], default=(None, (0.0, 0.0)))
            c = (lo + hi) / 2
            if name is None or not lo < c < hi:  # at float resolution: the point itself is finite
                return "unfinished", cell
            stack += [{**cell, name: (lo, c)}, {**cell, name: (c, hi)}]
        return "proven", None
    finally:
        ctx.prec = old


def check_defined(items: list[tuple[tuple, str]], box_of: Callable[[str], tuple[float, float]],
                  variables: set[str], consts: dict[str, arb], add: Add) -> None:
    """Refuse each (path, text) of f and g that is not proven defined and finite over its box."""
    from hons_codegen.spec.yaml_source import field_name

    for path, text in items:
        tree = ast.parse(text.strip(), mode="eval").body
        names = {nd.id for nd in ast.walk(tree) if isinstance(nd, ast.Name)} & variables
        box = {nm: box_of(nm) for nm in sorted(names)}
        status, where = prove_finite(tree, box, consts)
        if status == "proven":
            continue
        span = "; ".join(f"{nm} in [{lo:.6g}, {hi:.6g}]" for nm, (lo, hi) in box.items()) or "every point"
        if status == "undefined":
            add(path, f"{text.strip()!r} is not defined, or not finite in double, at {_where(where)}, "
                      f"inside the box the constraints allow ({span}); the plant must be a finite function on "
                      "the constraint set")
        else:
            add(path, f"could not prove {text.strip()!r} finite over the box the constraints allow ({span}): "
                      f"near {_where(_point(where))} no enclosure is finite in double (a pole, a domain edge or "
                      "an overflow there?); "
                      f"{field_name(path)} must be a finite function on the constraint set")
        return  # the spec is refused: the other fields need not spend the same budget

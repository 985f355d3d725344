"""The text as written against sympy's reading of it.

sympy evaluates while it builds: ``atan(acos(tanh(16)))`` becomes exactly 0 (a numeric zero test
at too low a precision), though the value is 2.25e-7. Every later proof works on sympy's form, so
a spec whose text and form differ would be proven about an expression nobody wrote. Here each
constant part of the text (every call and operation without a variable) is enclosed by Arb
directly from the parsed source (``ast``, nothing of sympy) and compared with a rigorous enclosure
of sympy's form; where the two cannot both hold, the expression is refused at the part that
differs. An expression of t is compared over its whole window once the loader knows it
(``spec.text_proof``: a proof over every t, not samples).
"""

from __future__ import annotations

import ast

import sympy as sp
from flint import arb, ctx

from hons_codegen.spec.text_series import NoSeries, coef, source_series

SOURCE_PREC = 256  # bits for the source's own enclosures

def source_ball(node: ast.AST, t: arb | None) -> arb | None:
    """An Arb ball of ``node`` as written at time ``t`` (None: no time), or None where it is not a
    finite real there or depends on something else (a state). The same evaluation of the ``ast``
    as ``spec.text_series`` (its series of length 1)."""
    try:
        v = coef(source_series(node, t, 1), 0)
    except NoSeries:
        return None
    return v if v.is_finite() else None


def _disjoint(src: arb, lo: float, hi: float) -> bool:
    return bool(src > arb(hi) or src < arb(lo))


def compare(text: str, tree: ast.AST, built: dict[int, sp.Expr], expr: sp.Expr,
            variables: dict[str, sp.Symbol]) -> None:
    """Raise ``ExpressionError`` at the first part whose sympy form differs from the text as written.

    ``built`` maps ``id(node)`` of each call and operation to the sympy expression built for it."""
    from hons_codegen.spec.enclosures import ArbPrecision, _constant
    from hons_codegen.spec.expressions import ExpressionError
    from hons_codegen.spec.interval_arithmetic import Undefined, Unsupported

    old = ctx.prec
    try:
        for node in reversed(list(ast.walk(tree))):  # the innermost part that differs first
            form = built.get(id(node))
            if form is None or form.free_symbols:
                continue
            ctx.prec = SOURCE_PREC
            src = source_ball(node, None)
            if src is None:
                continue
            try:
                with ArbPrecision():
                    iv = _constant(form)
            except (Undefined, Unsupported, ValueError, TypeError):
                continue
            if _disjoint(src, iv.lo, iv.hi):
                part = ast.get_source_segment(text, node) or ast.unparse(node)
                raise ExpressionError(
                    f"sympy reads {part!r} as {sp.sstr(form)} (in [{iv.lo:.6g}, {iv.hi:.6g}]), but its "
                    f"value as written is {float(src.mid()):.6g}; the proofs would be about another expression, so "
                    "write this part another way", getattr(node, "col_offset", None))
    finally:
        ctx.prec = old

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
from fractions import Fraction

import sympy as sp
from flint import arb, ctx, fmpq

SOURCE_PREC = 256  # bits for the source's own enclosures

_ARB_FUN = {"sin": arb.sin, "cos": arb.cos, "tan": arb.tan, "asin": arb.asin, "acos": arb.acos, "atan": arb.atan,
            "sinh": arb.sinh, "cosh": arb.cosh, "tanh": arb.tanh, "exp": arb.exp, "log": arb.log, "sqrt": arb.sqrt,
            "abs": abs}


def _num(value: float | int) -> arb:
    q = Fraction(repr(value)) if isinstance(value, float) else Fraction(value)
    return arb(fmpq(q.numerator, q.denominator))


def source_ball(node: ast.AST, t: arb | None) -> arb | None:
    """An Arb ball of ``node`` as written at time ``t`` (None: no time), or None where it is not a
    finite real there or depends on something else (a state)."""
    try:
        v = _ball(node, t)
    except (ValueError, ZeroDivisionError, OverflowError, TypeError, ArithmeticError):
        return None
    return v if v is not None and v.is_finite() else None


def _ball(node: ast.AST, t: arb | None) -> arb | None:
    if isinstance(node, ast.Constant):
        return _num(node.value)
    if isinstance(node, ast.Name):
        if node.id == "t":
            return t
        return arb.pi() if node.id == "pi" else (arb.const_e() if node.id == "E" else None)
    if isinstance(node, ast.UnaryOp):
        v = _ball(node.operand, t)
        return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
    if isinstance(node, ast.BinOp):
        a, b = _ball(node.left, t), _ball(node.right, t)
        if a is None or b is None or not (a.is_finite() and b.is_finite()):
            return None
        op = node.op
        if isinstance(op, ast.Add):
            return a + b
        if isinstance(op, ast.Sub):
            return a - b
        if isinstance(op, ast.Mult):
            return a * b
        if isinstance(op, ast.Div):
            return None if 0 in b else a / b
        if isinstance(op, ast.Pow):
            return _pow(a, b, node.right)
        return None
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        args = [_ball(x, t) for x in node.args]
        if any(x is None or not x.is_finite() for x in args):
            return None
        if node.func.id == "oddpow":
            x, r = args
            if x > 0:
                return _pow(x, r, None)
            if x < 0:
                return -_pow(-x, r, None)
            return None
        f = _ARB_FUN.get(node.func.id)
        if f is None or (node.func.id == "log" and not args[0] > 0) or (node.func.id == "sqrt" and not args[0] >= 0):
            return None
        return f(args[0])
    return None


def _pow(a: arb, b: arb, exponent: ast.AST | None) -> arb | None:
    if b.is_exact() and b.is_integer():
        k = int(b.mid().floor().unique_fmpz())
        if k < 0 and 0 in a:
            return None
        return a ** k
    if a > 0:
        return (b * a.log()).exp()
    return None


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

"""Spec expressions: a whitelist parser from untrusted text to sympy, and the sign-safe powers.

Spec text is never given to eval, sympify or parse_expr: it is parsed by Python's ``ast`` and
every node is checked against a whitelist before a sympy object is built from it.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass

import sympy as sp

from hons_codegen.budget import BudgetExceeded

T = sp.Symbol("t", real=True)

MAX_TEXT = 2000
MAX_NODES = 400
MAX_DEPTH = 40
MAX_EXPONENT = 64
MAX_INT_DIGITS = 15
MAX_ROOT = 10**6  # the largest denominator of a fractional exponent (a root of that degree)
MAX_EXACT_BITS = 4096  # an exact constant power a**k may have at most this many bits (about 1233 digits)


class OddPow(sp.Function):
    """sign(x)·|x|^r: the odd power of the paper. Defined for negative x, unlike C's pow."""

    nargs = 2
    is_real = True

    @classmethod
    def eval(cls, x: sp.Expr, r: sp.Expr):  # type: ignore[override]
        if r == 1:
            return x
        if r.is_Integer and int(r) % 2 == 1:
            return x**r
        if x.is_Number:
            return sp.sign(x) * sp.Abs(x) ** r
        if x.is_positive:
            return x**r
        if x.is_number and x.is_extended_negative:
            return -((-x) ** r)  # a negative constant like 1/20 - sin(1): the odd power of its magnitude
        return None

    def _eval_evalf(self, prec: int):
        return self.rewrite(sp.Abs)._eval_evalf(prec)

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        x, r = self.args
        if argindex == 1:
            return r * AbsPow(x, r - 1)
        raise sp.ArgumentIndexError(self, argindex)

    def _eval_rewrite_as_Abs(self, x: sp.Expr, r: sp.Expr, **kwargs) -> sp.Expr:
        return sp.sign(x) * sp.Abs(x) ** r


class AbsPow(sp.Function):
    """|x|^r: the even (or absolute) powers e^{P_i}, |e|^{P_i-1}, |e|^{2k_i}."""

    nargs = 2
    is_real = True
    is_nonnegative = True

    @classmethod
    def eval(cls, x: sp.Expr, r: sp.Expr):  # type: ignore[override]
        if r == 0:
            return sp.Integer(1)
        if r == 1:
            return sp.Abs(x)
        if r.is_Integer and int(r) % 2 == 0:
            return x**r
        if x.is_Number:
            return sp.Abs(x) ** r
        if x.is_nonnegative:
            return x**r
        if x.is_number and x.is_extended_negative:
            return (-x) ** r
        return None

    def _eval_evalf(self, prec: int):
        return self.rewrite(sp.Abs)._eval_evalf(prec)

    def fdiff(self, argindex: int = 1) -> sp.Expr:
        x, r = self.args
        if argindex == 1:
            return r * OddPow(x, r - 1)
        raise sp.ArgumentIndexError(self, argindex)

    def _eval_rewrite_as_Abs(self, x: sp.Expr, r: sp.Expr, **kwargs) -> sp.Expr:
        return sp.Abs(x) ** r


FUNCTIONS: dict[str, tuple[int, object]] = {
    "sin": (1, sp.sin),
    "cos": (1, sp.cos),
    "tan": (1, sp.tan),
    "asin": (1, sp.asin),
    "acos": (1, sp.acos),
    "atan": (1, sp.atan),
    "sinh": (1, sp.sinh),
    "cosh": (1, sp.cosh),
    "tanh": (1, sp.tanh),
    "exp": (1, sp.exp),
    "log": (1, sp.log),
    "sqrt": (1, sp.sqrt),
    "abs": (1, sp.Abs),
    "oddpow": (2, OddPow),
}
CONSTANTS = {"pi": sp.pi, "E": sp.E}
RESERVED = set(FUNCTIONS) | set(CONSTANTS) | {"t", "inf", "u"}


class ExpressionError(ValueError):
    """A spec expression that is not in the accepted language; ``col`` is 0-based or None."""

    def __init__(self, message: str, col: int | None = None) -> None:
        super().__init__(message)
        self.col = col


@dataclass(frozen=True)
class Parsed:
    expr: sp.Expr
    text: str


def parse_number_literal(value: float | int) -> sp.Rational:
    """Exact rational of a literal as written (0.3 -> 3/10), so symbolic checks stay exact."""
    if isinstance(value, bool):
        raise ExpressionError("a boolean is not a number")
    if isinstance(value, int):
        if len(str(abs(value))) > MAX_INT_DIGITS:
            raise ExpressionError(f"integer literal too large (more than {MAX_INT_DIGITS} digits)")
        return sp.Integer(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ExpressionError("literal is not finite")
    if abs(value) > 1e15:
        raise ExpressionError("numeric literal too large (|value| > 1e15)")
    return sp.Rational(repr(value))


def parse(text: str, variables: dict[str, sp.Symbol], allow_inf: bool = False) -> sp.Expr:
    """Parse ``text`` into sympy using only whitelisted syntax and names.

    ``variables`` maps the names allowed in this field (``t``, state names) to their symbols.
    ``inf`` / ``-inf`` are accepted only as the whole expression, and only if ``allow_inf``.
    """
    if not isinstance(text, str):
        raise ExpressionError("expected an expression as text")
    if len(text) > MAX_TEXT:
        raise ExpressionError(f"expression longer than {MAX_TEXT} characters")
    stripped = text.strip()
    if stripped in ("inf", "+inf", "-inf"):
        if not allow_inf:
            raise ExpressionError("'inf' is allowed only as a whole boundary (lower: -inf, upper: inf)")
        return -sp.oo if stripped.startswith("-") else sp.oo
    if "^" in text:
        raise ExpressionError("'^' is not a power here; write powers as '**'", text.index("^"))
    try:
        tree = ast.parse(stripped, mode="eval")
    except SyntaxError as exc:
        col = (exc.offset - 1) if exc.offset else None
        raise ExpressionError(f"not a valid expression ({exc.msg})", col) from None
    except (ValueError, RecursionError, MemoryError):
        raise ExpressionError("not a valid expression") from None
    count = sum(1 for _ in ast.walk(tree))
    if count > MAX_NODES:
        raise ExpressionError(f"expression too large ({count} nodes, at most {MAX_NODES})")
    try:
        builder = _Builder(variables)
        expr = builder.build(tree.body, 0)
        check_real_form(expr)
        from hons_codegen.spec.source_check import compare  # the text as written vs sympy's reading

        compare(stripped, tree.body, builder.built, expr, variables)
    except ExpressionError:
        raise
    except BudgetExceeded:
        raise  # the loader's budget ran out while sympy worked: the loader says so, no field is blamed
    except Exception as exc:  # noqa: BLE001 - sympy on untrusted input: any failure is a refusal, not a crash
        raise ExpressionError(f"sympy cannot evaluate this expression ({type(exc).__name__})") from None
    return expr


# the nodes a parsed expression may hold after sympy's own simplification (tan(pi/2 - t) is cot(t))
_ALLOWED_FUNCS = tuple({f for _, f in FUNCTIONS.values()} - {sp.sqrt}) + (sp.cot,)


def check_real_form(expr: sp.Expr) -> None:
    """Refuse what sympy reduced to something not real or undefined (log(t - t) is zoo, sqrt(-1) is I,
    abs(exp(t**(7/5))) holds re/arg because t**(7/5) is complex for t < 0)."""
    if expr.has(sp.zoo, sp.nan, sp.AccumBounds):
        raise ExpressionError("the expression is undefined (it reduces to a division by zero or a log of 0)")
    if expr.has(sp.I):
        raise ExpressionError("the expression is not real (it reduces to a complex number: a log, sqrt or "
                              "fractional power of a negative number; use oddpow(x, r) for odd powers)")
    if expr.has(sp.oo, -sp.oo):
        raise ExpressionError("the expression is infinite")
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Function) and not isinstance(node, _ALLOWED_FUNCS):
            raise ExpressionError(f"the expression is not provably real: sympy rewrites it with {node.func} "
                                  "(a fractional power of a possibly negative number? use oddpow(x, r))")


class _Builder:
    def __init__(self, variables: dict[str, sp.Symbol]) -> None:
        self.variables = variables
        self.built: dict[int, sp.Expr] = {}  # id(node) -> its sympy form, for calls and operations

    def fail(self, node: ast.AST, message: str) -> ExpressionError:
        return ExpressionError(message, getattr(node, "col_offset", None))

    def build(self, node: ast.AST, depth: int) -> sp.Expr:
        out = self._build(node, depth)
        if isinstance(node, (ast.Call, ast.BinOp)):
            self.built[id(node)] = out
        if isinstance(node, (ast.Call, ast.BinOp)) and out.has(sp.I, sp.zoo, sp.nan, sp.AccumBounds):
            # stop at once: sympy's further simplification of complex or undefined parts can recurse deeply
            raise self.fail(node, "this part is not real or is undefined (a complex value, a division by zero, a log "
                            "of 0; use oddpow(x, r) for odd powers of negative numbers)")
        return out

    def _build(self, node: ast.AST, depth: int) -> sp.Expr:
        if depth > MAX_DEPTH:
            raise self.fail(node, f"expression nested deeper than {MAX_DEPTH}")
        d = depth + 1
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise self.fail(node, f"only numbers are allowed as literals, not {type(node.value).__name__}")
            try:
                return parse_number_literal(node.value)
            except ExpressionError as exc:
                raise self.fail(node, str(exc)) from None
        if isinstance(node, ast.Name):
            if node.id in self.variables:
                return self.variables[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            if node.id == "inf":
                raise self.fail(node, "'inf' is allowed only as a whole boundary (lower: -inf, upper: inf)")
            allowed = ", ".join(sorted(self.variables)) or "none"
            raise self.fail(node, f"unknown name '{node.id}' (variables allowed here: {allowed})")
        if isinstance(node, ast.UnaryOp):
            operand = self.build(node.operand, d)
            if isinstance(node.op, ast.USub):
                return -operand
            if isinstance(node.op, ast.UAdd):
                return operand
            raise self.fail(node, f"operator {type(node.op).__name__} is not allowed")
        if isinstance(node, ast.BinOp):
            left = self.build(node.left, d)
            right = self.build(node.right, d)
            op = node.op
            if isinstance(op, ast.Add):
                return left + right
            if isinstance(op, ast.Sub):
                return left - right
            if isinstance(op, ast.Mult):
                return left * right
            if isinstance(op, ast.Div):
                if right == 0:
                    raise self.fail(node, "division by zero")
                return left / right
            if isinstance(op, ast.Pow):
                return self.power(node, left, right)
            raise self.fail(node, f"operator {type(op).__name__} is not allowed (use + - * / **)")
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name):
                raise self.fail(node, "only calls of the listed functions are allowed")
            name = node.func.id
            if name not in FUNCTIONS:
                listed = ", ".join(sorted(FUNCTIONS))
                raise self.fail(node, f"unknown function '{name}' (allowed: {listed})")
            if node.keywords:
                raise self.fail(node, f"{name}() takes no keyword arguments")
            arity, func = FUNCTIONS[name]
            if len(node.args) != arity:
                raise self.fail(node, f"{name}() takes {arity} argument(s), got {len(node.args)}")
            args = [self.build(a, d) for a in node.args]
            if name == "oddpow":
                r = args[1]
                if not r.is_Rational or not is_odd_rational(r):
                    raise self.fail(node, "oddpow(x, r) needs r an odd rational constant like 3 or 5/3")
            return func(*args)  # type: ignore[operator]
        kind = type(node).__name__
        raise self.fail(node, f"{kind} is not allowed in an expression")

    def power(self, node: ast.AST, base: sp.Expr, exponent: sp.Expr) -> sp.Expr:
        if exponent.is_Number:
            if abs(float(exponent)) > MAX_EXPONENT:
                raise self.fail(node, f"exponent {exponent} too large (|exponent| at most {MAX_EXPONENT})")
            if base.is_Number and float(base) < 0 and not exponent.is_Integer:
                raise self.fail(node, "a negative number to a fractional power is not real; use oddpow")
        if exponent.is_Rational and not exponent.is_Integer and int(sp.Rational(exponent).q) > MAX_ROOT:
            raise self.fail(node, f"the exponent {exponent} is a root of degree {sp.Rational(exponent).q}; write "
                            f"exponents as ratios whose denominator is at most {MAX_ROOT} (like 1/3 or 0.25)")
        if base.is_Number and abs(float(base)) > 1e6 and not exponent.is_Number:
            raise self.fail(node, "base too large for a variable exponent")
        if base == 0 and exponent.is_Number and exponent <= 0:
            raise self.fail(node, "zero to a non-positive power")
        if base.is_Rational and exponent.is_Rational:
            r = sp.Rational(base)
            bits = max(abs(int(r.p)).bit_length(), int(r.q).bit_length()) * abs(int(sp.Rational(exponent).p))
            if bits > MAX_EXACT_BITS:
                raise self.fail(node, f"the exact value of this power would need about {int(bits * 0.30103)} "
                                f"digits (at most {int(MAX_EXACT_BITS * 0.30103)})")
        result = sp.Pow(base, exponent)
        if result.is_Pow and result.exp.is_Number and abs(float(result.exp)) > MAX_EXPONENT:
            raise self.fail(node, f"combined exponent {result.exp} too large (|exponent| at most {MAX_EXPONENT})")
        return result


def pow_base_printable(base: sp.Expr) -> bool:
    """Whether the generated code may raise ``base`` to a fractional power: sympy proves it >= 0 (for
    every real t), or it is a constant >= 0. The printers refuse any other; the loader asks first."""
    if base.is_nonnegative:
        return True
    return bool(base.is_number and float(base) >= 0)


def unprintable_power(expr: sp.Expr) -> sp.Pow | None:
    """The first fractional power in ``expr`` whose base may be negative (C's pow is NaN there), or None."""
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Pow) and not node.exp.is_Integer and not pow_base_printable(node.base):
            return node
    return None


def is_odd_rational(r: sp.Rational) -> bool:
    """True for a ratio of odd integers (in lowest terms), so x^r is real for negative x."""
    r = sp.Rational(r)
    return int(r.p) % 2 != 0 and int(r.q) % 2 != 0


def parse_ratio(value: object) -> sp.Rational:
    """A power as written in a spec: an integer, or text 'a/b' with integers a, b."""
    if isinstance(value, bool):
        raise ExpressionError("expected an integer or a ratio like '5/3'")
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        if value.is_integer():
            return sp.Integer(int(value))
        raise ExpressionError(f"{value} is not exact; write a ratio of odd integers like '5/3'")
    if isinstance(value, str):
        text = value.strip()
        parts = text.split("/")
        try:
            if len(parts) == 1:
                return sp.Integer(int(parts[0]))
            if len(parts) == 2:
                num, den = int(parts[0]), int(parts[1])
                if den == 0:
                    raise ExpressionError("zero denominator")
                if max(abs(num), abs(den)) > 10**6:
                    raise ExpressionError("ratio terms too large")
                return sp.Rational(num, den)
        except ValueError:
            pass
        raise ExpressionError(f"'{text}' is not an integer or a ratio like '5/3'")
    raise ExpressionError("expected an integer or a ratio like '5/3'")

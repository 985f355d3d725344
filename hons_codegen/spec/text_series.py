"""Truncated Taylor series (Arb's ``arb_series``) of an expression in t, from the text as written or
from sympy's form: what ``spec.text_proof`` bounds the difference of the two readings with.

``series(node, t0, n)`` gives the first ``n`` Taylor coefficients f^(k)(t0)/k! at t0, an Arb ball:
at a point ball they are the expansion there; at a ball covering a t-interval, coefficient k encloses
f^(k)(s)/k! for every s in it (the Lagrange remainder). Where f is not n-1 times differentiable on
the ball (abs, oddpow, sign at 0; log, sqrt at or below 0) ``NoSeries`` is raised; for n <= 2 the
Lipschitz functions (abs, oddpow and abs powers of exponent >= 1) give their range and their
Clarke slope, so a kink is still bounded to first order.
"""

from __future__ import annotations

import ast
import functools
from collections.abc import Callable
from fractions import Fraction

import sympy as sp
from flint import arb, arb_series, ctx, fmpq

from hons_codegen.spec.expressions import AbsPow, OddPow
from hons_codegen.spec.multiseries import MSeries


class NoSeries(Exception):
    """The expression has no series of this length on this ball (or it may be undefined there)."""


class Kink(NoSeries):
    """No series of this length because of a kink (abs, oddpow at 0): a shorter one may exist."""


S = arb_series


def coef(x: S, k: int) -> arb:
    """Coefficient k (0 past the stored length: Arb drops trailing zeros)."""
    try:
        return x[k]
    except IndexError:
        return arb(0)


def _c0(x: S) -> arb:
    return coef(x, 0)


def _const(v: arb, n: int, like: S | MSeries | None = None) -> S:
    """A constant of the series type of ``like`` (a one-variable ``arb_series`` without it)."""
    if isinstance(like, MSeries):
        return like.like(v)  # type: ignore[return-value]
    return S([v], prec=n)


def _check(x: S) -> S:
    if not all(c.is_finite() for c in x.coeffs()):
        raise NoSeries("not finite")
    return x


def _powr(x: S, r: arb, n: int) -> S:
    """x**r for x > 0 (r any real ball)."""
    return (r * x.log()).exp()


def _ipow(x: S, k: int, n: int) -> S:
    if abs(k) > 4096:  # the parser allows exponents up to 64: bounded work whatever reaches here
        raise NoSeries("an integer power too large")
    if k < 0:
        if 0 in _c0(x):
            raise NoSeries("division by a value that may be 0")
        return _ipow(x, -k, n).inv() if hasattr(x, "inv") else 1 / _ipow(x, -k, n)
    out, base = _const(arb(1), n, x), x
    while k:
        if k & 1:
            out = out * base
        base = base * base
        k >>= 1
    return out


def _kink(x: S, n: int, r: arb, odd: bool) -> S:
    """oddpow(x, r) (``odd``) or |x|**r where x's range may hold 0: its range, and for n = 2 its
    Clarke slope r·|x|^(r-1)·x' (times sign(x) in [-1, 1] for |x|**r), for r >= 1 only (then the
    function is Lipschitz there and the mean-value bound holds with that slope)."""
    m = abs(_c0(x)).upper()
    top = (m ** r) if m > 0 else arb(0)
    rng = arb(0, top.upper()) if odd else arb(0).union(top)
    if n == 1:
        return _const(rng, 1, x)
    if n == 2 and r >= 1 and not isinstance(x, MSeries):
        grow = arb(1) if r == 1 else (arb(0).union(m ** (r - 1)) if m > 0 else arb(0))
        sign = arb(1) if odd else arb(0, 1)
        return S([rng, r * grow * sign * coef(x, 1)], prec=2)
    raise Kink("a kink (abs or an odd power at 0) inside the interval")


def _signed(x: S, n: int, r: arb, odd: bool) -> S:
    c = _c0(x)
    if c > 0:
        return x if r == 1 else _powr(x, r, n)
    if c < 0:
        y = -x if r == 1 else _powr(-x, r, n)
        return -y if odd else y
    return _kink(x, n, r, odd)


def _unary(name: str, x: S, n: int) -> S:
    c = _c0(x)
    if name in ("sin", "cos", "tan", "atan", "exp"):
        return getattr(x, name)()
    if name == "log":
        if not c > 0:
            raise NoSeries("log of a value that may be <= 0")
        return x.log()
    if name == "sqrt":
        if c > 0:
            return x.sqrt()
        if n == 1 and c >= 0:
            return _const(c.sqrt(), 1, x)
        raise (Kink if c >= 0 else NoSeries)("sqrt of a value that may be <= 0")
    if name in ("asin", "acos"):
        if not (c > -1 and c < 1):
            raise NoSeries(f"{name} at or beyond +-1")
        return getattr(x, name)()
    if name == "sinh":
        return (x.exp() - (-x).exp()) / 2
    if name == "cosh":
        return (x.exp() + (-x).exp()) / 2
    if name == "tanh":
        if c > 0:
            return 1 - 2 / ((2 * x).exp() + 1)
        return 2 / ((-2 * x).exp() + 1) - 1
    if name == "cot":
        s = x.sin()
        if 0 in _c0(s):
            raise NoSeries("cot at a multiple of pi")
        return x.cos() / s
    if name == "abs":
        return _signed(x, n, arb(1), odd=False)
    if name == "sign":
        if c > 0:
            return _const(arb(1), n, x)
        if c < 0:
            return _const(arb(-1), n, x)
        raise Kink("sign at 0")
    raise NoSeries(f"no series rule for {name}")


def _div(a: S, b: S) -> S:
    if 0 in _c0(b):
        raise NoSeries("division by a value that may be 0")
    return a / b


def _pow(a: S, b: S, n: int, exact: fmpq | None) -> S:
    if exact is not None and exact.q == 1:
        return _ipow(a, int(exact.p), n)
    if exact is not None:
        return _signed_pow(a, arb(exact), n)
    if not _c0(a) > 0:
        raise NoSeries("a power of a base that may be <= 0")
    return (b * a.log()).exp()


def _signed_pow(a: S, r: arb, n: int) -> S:
    if not _c0(a) > 0:
        if n == 1 and _c0(a) >= 0 and r > 0:
            return _const(arb(0).union(abs(_c0(a)).upper() ** r.upper()), 1, a)
        raise (Kink if _c0(a) >= 0 else NoSeries)("a fractional power of a base that may be <= 0")
    return _powr(a, r, n)


# ---------------------------------------------------------------- the text as written (ast)

@functools.lru_cache(maxsize=4096)
def _exact_num(value: float | int) -> fmpq:
    q = Fraction(repr(value)) if isinstance(value, float) else Fraction(value)
    return fmpq(q.numerator, q.denominator)


def _num(value: float | int) -> arb:
    return arb(_exact_num(value))


def _exact(node: ast.AST) -> fmpq | None:
    """The exact rational an exponent written from numbers is (2, 0.5, -1, 1/3, 2*1), else None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        return _exact_num(node.value)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        e = _exact(node.operand)
        return None if e is None else (-e if isinstance(node.op, ast.USub) else e)
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div)):
        a, b = _exact(node.left), _exact(node.right)
        if a is None or b is None or (isinstance(node.op, ast.Div) and b == 0):
            return None
        op = node.op
        return a + b if isinstance(op, ast.Add) else a - b if isinstance(op, ast.Sub) else (
            a * b if isinstance(op, ast.Mult) else a / b)
    return None


def _capped(fn: Callable[[], S], n: int) -> S:
    """Run ``fn`` with Arb's series length (``ctx.cap``) set to n: operations truncate there."""
    old = ctx.cap
    ctx.cap = n
    try:
        return _check(fn())
    except (ValueError, ZeroDivisionError, ArithmeticError, TypeError) as exc:  # flint on a ball it cannot take
        raise NoSeries(str(exc)) from None
    finally:
        ctx.cap = old


def source_series(node: ast.AST, t0: arb | None, n: int, env: dict[str, S | MSeries] | None = None) -> S:
    """The series of the text as written (the parsed ``ast``; nothing of sympy); ``t0`` None: the
    text may not hold t (a constant part). ``env`` gives the series of other names (the states and
    parameters of the plant's f and g; ``MSeries`` for several variables)."""
    like = next((v for v in env.values() if isinstance(v, MSeries)), None) if env else None

    def go(nd: ast.AST) -> S:
        if isinstance(nd, ast.Constant):
            return _const(_num(nd.value), n, like)
        if isinstance(nd, ast.Name):
            if env is not None and nd.id in env:
                return env[nd.id]  # type: ignore[return-value]
            if nd.id == "t":
                if t0 is None:
                    raise NoSeries("t where no time is given")
                return S([t0, 1], prec=n) if n > 1 else _const(t0, n)
            if nd.id in ("pi", "E"):
                return _const(arb.pi() if nd.id == "pi" else arb.const_e(), n, like)
            raise NoSeries(f"the name {nd.id}")
        if isinstance(nd, ast.UnaryOp):
            v = go(nd.operand)
            return -v if isinstance(nd.op, ast.USub) else v
        if isinstance(nd, ast.BinOp):
            a, b = go(nd.left), go(nd.right)
            op = nd.op
            if isinstance(op, ast.Add):
                return a + b
            if isinstance(op, ast.Sub):
                return a - b
            if isinstance(op, ast.Mult):
                return a * b
            if isinstance(op, ast.Div):
                return _div(a, b)
            if isinstance(op, ast.Pow):
                r = _exact(nd.right)
                left = nd.left
                if (r is not None and r.q != 1 and isinstance(left, ast.Call) and isinstance(left.func, ast.Name)
                        and left.func.id == "abs"):  # |x|**r: known >= 0, so its kink at 0 is bounded too
                    return _signed(go(left.args[0]), n, arb(r), odd=False)
                return _pow(a, b, n, r)
        if isinstance(nd, ast.Call) and isinstance(nd.func, ast.Name):
            args = [go(x) for x in nd.args]
            if nd.func.id == "oddpow":
                r = _exact(nd.args[1])
                if r is None:
                    raise NoSeries("oddpow with an exponent not written as a number")
                return _signed(args[0], n, arb(r), odd=True)
            return _unary(nd.func.id, args[0], n)
        raise NoSeries(f"no series rule for {type(nd).__name__}")
    return _capped(lambda: go(node), n)


# ---------------------------------------------------------------- sympy's form

_SYMPY_UNARY: dict[type, str] = {sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.cot: "cot", sp.asin: "asin",
                                 sp.acos: "acos", sp.atan: "atan", sp.sinh: "sinh", sp.cosh: "cosh",
                                 sp.tanh: "tanh", sp.exp: "exp", sp.log: "log", sp.Abs: "abs", sp.sign: "sign"}


def form_series(expr: sp.Expr, var: sp.Symbol | None, t0: arb | None, n: int,
                env: dict[sp.Symbol, S | MSeries] | None = None) -> S:
    """The series of sympy's form of the expression (its own tree; nothing of the text); ``env`` as
    in ``source_series``, by symbol."""
    memo: dict[int, S] = {}  # by identity: sympy shares equal subtrees, and hashing them costs more
    like = next((v for v in env.values() if isinstance(v, MSeries)), None) if env else None

    def go(e: sp.Expr) -> S:
        key = id(e)
        if key not in memo:
            memo[key] = _go(e)
        return memo[key]

    def _go(e: sp.Expr) -> S:
        if e.is_Symbol and env is not None and e in env:
            return env[e]  # type: ignore[return-value]
        if e.is_Symbol and e == var and t0 is not None:
            return S([t0, 1], prec=n) if n > 1 else _const(t0, n)
        if e.is_Rational:
            return _const(arb(fmpq(int(e.p), int(e.q))), n, like)
        if e is sp.pi:
            return _const(arb.pi(), n, like)
        if e is sp.E:
            return _const(arb.const_e(), n, like)
        if e.is_Add or e.is_Mul:
            vals = [go(a) for a in e.args]
            out = vals[0]
            for v in vals[1:]:
                out = out + v if e.is_Add else out * v
            return out
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Rational:
                if ex.is_Integer:
                    return _ipow(go(base), int(ex), n)
                if isinstance(base, sp.Abs):  # |x|**r: known >= 0, so its kink at 0 is bounded too
                    return _signed(go(base.args[0]), n, arb(fmpq(int(ex.p), int(ex.q))), odd=False)
                return _signed_pow(go(base), arb(fmpq(int(ex.p), int(ex.q))), n)
            b, x = go(base), go(ex)
            if not _c0(b) > 0:
                raise NoSeries("a power of a base that may be <= 0")
            return (x * b.log()).exp()
        if isinstance(e, (OddPow, AbsPow)) and e.args[1].is_Rational:
            r = e.args[1]
            return _signed(go(e.args[0]), n, arb(fmpq(int(r.p), int(r.q))), odd=isinstance(e, OddPow))
        name = _SYMPY_UNARY.get(e.func)
        if name is not None and len(e.args) == 1:
            return _unary(name, go(e.args[0]), n)
        raise NoSeries(f"no series rule for {e.func}")
    return _capped(lambda: go(expr), n)


SeriesFn = Callable[[arb, int], S]

"""What both language printers share: the rules that keep the C and Python controllers identical.

The same literal for every number, small integer powers as multiplications, sign-safe odd powers
through a helper, and ``pow`` only where the base is provably nonnegative (C's pow is NaN
otherwise). Each backend's printer (``backends/<lang>/printer.py``) adds only its spelling. A
printer records the runtime helpers the text it printed calls (``add_helper`` into
``used_helpers``, members of the ``Helper`` enumeration), so templates paste in exactly those, as
CasADi's ``enum Auxiliary`` / ``add_auxiliary`` do, instead of searching the output.
"""
from __future__ import annotations

from decimal import Decimal, localcontext
from enum import Enum
from functools import lru_cache

import sympy as sp
from sympy.core.mul import _keep_coeff
from sympy.printing.precedence import PRECEDENCE

from hons_codegen.spec.expressions import AbsPow, OddPow, pow_base_printable

MAX_MUL_POWER = 8


class Helper(Enum):
    """A runtime helper printed text may call. The value names the helper's section in each
    backend's runtime sources (``backends/<lang>/runtime/``); sections are pasted in this order."""

    ODDPOW = "oddpow"  # sign-safe x^r for odd r: copysign(|x|^r, x)
    CBRT = "cbrt"  # the C controller's seeded cube root (double only; controller.c.j2 holds it, no sim uses it)
    POW_THIRD = "pow_third"  # the C controller's x^(p/3) as libm's pow gives it (double only; uses CBRT)
    POW_FIFTH = "pow_fifth"  # the same for x^(p/5), with its own fifth root (double only)
    POW_SEVENTH = "pow_seventh"  # the same for x^(p/7), with its own seventh root (double only)
    POW_SQ = "pow_sq"  # the C controller's |x|^(2a) as the square of a |x|^a it computes anyway (double only)


# helpers whose text is in the controller's own template, not in the simulation runtime's sources
CONTROLLER_ONLY = frozenset({Helper.CBRT, Helper.POW_THIRD, Helper.POW_FIFTH, Helper.POW_SEVENTH,
                             Helper.POW_SQ})


class CodegenError(ValueError):
    """An expression the printers refuse to emit (it would be wrong or undefined at run time)."""


def fold_numbers(expr: sp.Expr) -> sp.Expr:
    """Replace irrational numeric subexpressions (2**(2/3), pi, log 2) by 30-digit floats."""
    if expr.is_number and not expr.is_Rational:
        value = sp.N(expr, 30)
        if not value.is_real:
            raise CodegenError(f"the constant {expr} is not real")
        return sp.Float(value, 30)
    if not expr.args:
        return expr
    return expr.func(*(fold_numbers(a) for a in expr.args))


def number_text(value: sp.Expr) -> str:
    """The literal of a number, shared by both languages (before any float suffix)."""
    if value.is_Integer:
        return f"{int(value)}.0"
    if value.is_Rational:
        p, q = int(value.p), int(value.q)
        qq = q
        while qq % 2 == 0:
            qq //= 2
        while qq % 5 == 0:
            qq //= 5
        if qq == 1 and abs(p) < 10**15:
            if not 1e-4 <= abs(p / q) < 1e15:
                return repr(float(value))
            with localcontext() as ctx:
                ctx.prec = 40
                text = format(Decimal(p) / Decimal(q), "f")
            if len(text.replace("-", "").replace(".", "").lstrip("0")) <= 17:
                return text
        if abs(p) < 10**15 and q < 10**15:
            return f"{p}.0/{q}.0"
        return repr(float(value))
    f = float(value)
    text = repr(f)
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


_base_nonnegative = pow_base_printable  # one rule, which the spec loader applies first (located)


@lru_cache(maxsize=4096)
def _ordered_terms(expr: sp.Expr, order: str) -> tuple[sp.Expr, ...]:
    return tuple(expr.as_ordered_terms(order=order))


class SharedPrinter:
    """Mixin: the power and number rules common to both languages."""

    symbol_names: dict[sp.Symbol, str]
    used_helpers: set[Helper]  # the runtime helpers the printed text calls (``add_helper``)
    literal_suffix = ""
    func_suffix = ""
    # cbrt for ^(1/3) and exp2 for 2^x: exact-rounding-class library calls several times cheaper
    # than pow (C99 has both; the Python printer keeps **, which is what Python evaluates anyway)
    fast_roots = False

    def add_helper(self, helper: Helper) -> None:
        """Record that the text printed calls ``helper`` (its runtime section is then pasted)."""
        self.used_helpers.add(helper)

    def uses(self, helper: Helper) -> bool:
        return helper in self.used_helpers

    def _as_ordered_terms(self, expr: sp.Expr, order: str | None = None) -> list[sp.Expr]:
        """sympy's order of an Add's terms, kept per expression: every backend prints the same
        program (C, Python's scalar call and its batch), and sorting the terms (which evaluates
        each coefficient) was a quarter of the rendering."""
        order = order or self.order  # type: ignore[attr-defined]
        if order in ("old", "none"):
            return super()._as_ordered_terms(expr, order)  # type: ignore[misc]
        return list(_ordered_terms(expr, order))

    def lit(self, value: sp.Expr) -> str:
        text = number_text(value)
        if not self.literal_suffix:
            return text
        if "/" in text:
            a, b = text.split("/")
            return f"{a}{self.literal_suffix}/{b}{self.literal_suffix}"
        return text + self.literal_suffix

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        try:
            return self.symbol_names[expr]
        except KeyError:
            raise CodegenError(f"no name for symbol {expr}") from None

    def _print_Integer(self, expr: sp.Integer) -> str:
        return self.lit(expr)

    def _print_Rational(self, expr: sp.Rational) -> str:
        return self.lit(expr)

    def _print_Float(self, expr: sp.Float) -> str:
        return self.lit(expr)

    def parenthesize(self, item: sp.Expr, level: int, strict: bool = False) -> str:
        """A plain nonnegative decimal literal never needs parentheses; a power spelled as a
        product (x*x) or quotient always does inside a product or quotient."""
        if item.is_Pow and item.exp.is_Integer and item.exp != 1 and level >= PRECEDENCE["Mul"]:
            return f"({self._print(item)})"  # type: ignore[attr-defined]
        if isinstance(item, sp.Number) and item >= 0:
            text = self.lit(item)
            if "/" not in text:
                return text
        return super().parenthesize(item, level, strict)  # type: ignore[misc]

    def _print_Mul(self, expr: sp.Mul) -> str:
        """A negative product parenthesizes its factors at the precedence of a sum, which would leave
        a denominator power spelled as a product bare (-x/L*L); print it as minus the positive one."""
        c, rest = expr.as_coeff_Mul()
        if c < 0 and any(f.is_Pow and f.exp.is_Integer and f.exp < -1 for f in sp.Mul.make_args(rest)):
            return "-" + self._print_Mul(_keep_coeff(-c, rest))
        return super()._print_Mul(expr)  # type: ignore[misc]

    def _print_Half(self, expr: sp.Expr) -> str:
        return self.lit(expr)

    def _print_One(self, expr: sp.Expr) -> str:
        return self.lit(expr)

    def _print_Zero(self, expr: sp.Expr) -> str:
        return self.lit(expr)

    def _print_Pi(self, expr: sp.Expr) -> str:
        return self.lit(sp.Float(sp.N(sp.pi, 30), 30))

    def _print_Exp1(self, expr: sp.Expr) -> str:
        return self.lit(sp.Float(sp.N(sp.E, 30), 30))

    def _mul_chain(self, base: sp.Expr, n: int) -> str:
        b = self.parenthesize(base, PRECEDENCE["Mul"] + 1)  # type: ignore[attr-defined]
        return "*".join([b] * n)

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, ex = expr.args
        if ex.is_Integer:
            n = int(ex)
            if n == 1:
                return self._print(base)  # type: ignore[attr-defined]
            if 2 <= n <= MAX_MUL_POWER:
                return self._mul_chain(base, n)
            if -MAX_MUL_POWER <= n <= -1:
                inner = self._mul_chain(base, -n) if n < -1 else self.parenthesize(base, PRECEDENCE["Mul"] + 1)  # type: ignore[attr-defined]
                return f"{self.lit(sp.Integer(1))}/({inner})" if n < -1 else f"{self.lit(sp.Integer(1))}/{inner}"
            return self.call_pow(self._print(base), self.lit(ex), _atomic(base))  # type: ignore[attr-defined]
        if not _base_nonnegative(base):
            raise CodegenError(f"{base} ** {ex}: the base may be negative; use oddpow(x, r) for odd powers")
        if self.fast_roots and ex == sp.Rational(1, 3):
            return self.call("cbrt", self._print(base))  # type: ignore[attr-defined]
        if self.fast_roots and base == 2 and not ex.is_number:
            return self.call("exp2", self._print(ex))  # type: ignore[attr-defined]
        if ex == sp.Rational(1, 2):
            return self.call("sqrt", self._print(base))  # type: ignore[attr-defined]
        if ex == -sp.Rational(1, 2):
            return f"{self.lit(sp.Integer(1))}/{self.call('sqrt', self._print(base))}"  # type: ignore[attr-defined]
        if ex.is_Rational:
            return self.pow_const(self._print(base), ex, _atomic(base))  # type: ignore[attr-defined]
        return self.call_pow(self._print(base), self._exponent(ex), _atomic(base))  # type: ignore[attr-defined]

    def pow_const(self, base: str, ex: sp.Rational, atomic: bool) -> str:
        """base^ex for a nonnegative base and a constant exponent: pow, unless a backend has a
        cheaper spelling of the same value (the C controller's x^(p/3))."""
        return self.call_pow(base, self.lit(ex), atomic)  # type: ignore[attr-defined]

    def _exponent(self, ex: sp.Expr) -> str:
        """A non-literal exponent (a runtime parameter's, codegen.runtime_params): must be real."""
        if ex.is_number:
            return self.lit(ex)
        if not ex.is_real:
            raise CodegenError(f"the exponent {ex} is not provably real")
        return self._print(ex)  # type: ignore[attr-defined]

    def _print_OddPow(self, expr: OddPow) -> str:
        if not expr.args[1].is_number:
            raise CodegenError(f"{expr}: an odd power needs a numeric exponent")
        if self.fast_roots and expr.args[1] == sp.Rational(1, 3):
            return self.call("cbrt", self._print(expr.args[0]))  # type: ignore[attr-defined]  # odd already
        self.add_helper(Helper.ODDPOW)
        return self.call_helper(Helper.ODDPOW.value, self._print(expr.args[0]), self.lit(expr.args[1]))  # type: ignore[attr-defined]

    def _print_AbsPow(self, expr: AbsPow) -> str:
        base = self.call("fabs", self._print(expr.args[0]))  # type: ignore[attr-defined]
        if expr.args[1].is_Rational:
            return self.pow_const(base, expr.args[1], True)
        return self.call_pow(base, self._exponent(expr.args[1]), True)



def _atomic(base: sp.Expr) -> bool:
    """True when the printed base needs no parentheses before Python's ``**``."""
    return bool(base.is_Symbol or isinstance(base, sp.Function) or (base.is_Number and base >= 0
                                                                     and base.is_Integer))

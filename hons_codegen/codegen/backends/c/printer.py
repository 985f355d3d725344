"""The C99 printer: how an expression is spelled in the generated C (float or double)."""

from __future__ import annotations

from functools import cache

import sympy as sp
from sympy.printing.c import C99CodePrinter

from hons_codegen.codegen.printing import CodegenError, Helper, SharedPrinter, fold_numbers

# the p of x^(p/q) that NAME_pow_third, NAME_pow_fifth and NAME_pow_seventh take: x^n root(x^j),
# p = q n + j, n <= 2 and j <= 2 for thirds (p = 1 is cbrt itself), n <= 1 and j <= q - 1 for fifths
# and sevenths (the roundings of x^n and x^j stay within the 1e-15 the law's rule allows; the
# template's comments bound them)
POW_ROOTS = {3: (2, 4, 5, 7, 8), 5: (1, 2, 3, 4, 6, 7, 8, 9), 7: (1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13)}
_POW_HELPER = {3: Helper.POW_THIRD, 5: Helper.POW_FIFTH, 7: Helper.POW_SEVENTH}


@cache
def pow_root_table(q: int) -> dict[str, list[str]]:
    """NAME_pow_third's, NAME_pow_fifth's or NAME_pow_seventh's (q = 3, 5, 7) correction constants by p:
    delta_p = fl(p/q) - p/q exactly, times ln 2 (as 2^-52 and 1023 of it: the slope and offset of
    ln x read from the bits), each rounded once. Spec-independent: computed once, on first use
    (about 3 ms each, in sympy's 40-digit arithmetic)."""
    size = max(POW_ROOTS[q]) + 1
    slope, offset = ["0.0"] * size, ["0.0"] * size
    for p in POW_ROOTS[q]:
        delta = sp.Rational(float(sp.Rational(p, q))) - sp.Rational(p, q)  # the double's exact value
        slope[p] = repr(float(sp.N(delta * sp.log(2) / 2**52, 40)))
        offset[p] = repr(float(sp.N(delta * sp.log(2) * 1023, 40)))
    return {"slope": slope, "offset": offset}


class CPrinter(SharedPrinter, C99CodePrinter):
    """C99; with real='float' every literal has an F suffix and every math call its f form."""

    def __init__(self, prefix: str, real: str, symbol_names: dict[sp.Symbol, str], seeded_cbrt: bool = False) -> None:
        super().__init__({"strict": False})
        # the controller's own cube root (NAME_cbrt: seeded, one polynomial, one third-order step; within 1e-15 of
        # libm's, without its frexp/ldexp; docs/speed.md has what it gains); only for double
        self.seeded_cbrt = seeded_cbrt and real == "double"
        self.prefix = prefix
        self.symbol_names = symbol_names
        self.used_helpers = set()
        self.literal_suffix = "F" if real == "float" else ""
        self.func_suffix = "f" if real == "float" else ""
        self.fast_roots = True
        # |x|^a spelled from a name the writer declared (NAME_pow_sq's pairs, statements.py), by the
        # printed |x| and a: (the text, the name); the names printed so far
        self.shared_pows: dict[tuple[str, sp.Rational], tuple[str, str]] = {}
        self.shared_used: set[str] = set()

    def call(self, fn: str, *args: str) -> str:
        if fn == "cbrt" and self.seeded_cbrt:
            self.add_helper(Helper.CBRT)
            return self.call_helper(Helper.CBRT.value, *args)
        return f"{fn}{self.func_suffix}({', '.join(args)})"

    def prints_pow(self, ex: sp.Rational) -> bool:
        """True when |x|^ex (AbsPow) is printed as a call of libm's pow."""
        return not ex.is_Integer and not (self.seeded_cbrt and int(ex.p) in POW_ROOTS.get(int(ex.q), ()))

    def pow_const(self, base: str, ex: sp.Rational, atomic: bool) -> str:
        shared = self.shared_pows.get((base, ex))
        if shared is not None:
            self.shared_used.add(shared[1])
            if shared[0] != shared[1]:
                self.add_helper(Helper.POW_SQ)
            return shared[0]
        q, p = int(ex.q), int(ex.p)
        if self.seeded_cbrt and p in POW_ROOTS.get(q, ()):
            if q == 3:
                self.add_helper(Helper.CBRT)
            self.add_helper(_POW_HELPER[q])
            return self.call_helper(_POW_HELPER[q].value, base, str(p))
        return super().pow_const(base, ex, atomic)

    def call_isfinite(self, v: str) -> str:
        return f"isfinite({v})"

    def call_pow(self, base: str, ex: str, atomic: bool) -> str:
        return self.call("pow", base, ex)

    def call_helper(self, fn: str, *args: str) -> str:
        return f"{self.prefix}_{fn}({', '.join(args)})"

    def _print_Abs(self, expr: sp.Abs) -> str:
        return self.call("fabs", self._print(expr.args[0]))

    def _print_Function(self, expr: sp.Function) -> str:
        name = {sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.asin: "asin", sp.acos: "acos",
                sp.atan: "atan", sp.sinh: "sinh", sp.cosh: "cosh", sp.tanh: "tanh", sp.exp: "exp",
                sp.log: "log"}.get(expr.func)
        if name is None:
            raise CodegenError(f"no C spelling for {expr.func}")
        return self.call(name, *(self._print(a) for a in expr.args))

    _print_sin = _print_cos = _print_tan = _print_asin = _print_acos = _print_atan = _print_Function
    _print_sinh = _print_cosh = _print_tanh = _print_exp = _print_log = _print_Function

    def expr(self, e: sp.Expr) -> str:
        return self.doprint(fold_numbers(sp.sympify(e)))

"""The Python printer: plain floats and the math module, evaluated in the same order as the C."""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from hons_codegen.codegen.printing import SharedPrinter, fold_numbers


class PyPrinter(SharedPrinter, PythonCodePrinter):
    """Plain Python on floats with the math module, evaluated in the same order as the C."""

    def __init__(self, symbol_names: dict[sp.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})
        self.symbol_names = symbol_names
        self.used_helpers = set()

    def call(self, fn: str, *args: str) -> str:
        return f"{'abs' if fn == 'fabs' else 'math.' + fn}({', '.join(args)})"

    def call_isfinite(self, v: str) -> str:
        return f"math.isfinite({v})"

    def call_pow(self, base: str, ex: str, atomic: bool) -> str:
        return f"{base}**({ex})" if atomic else f"({base})**({ex})"

    def call_helper(self, fn: str, *args: str) -> str:
        return f"_{fn}({', '.join(args)})"

    def _print_Abs(self, expr: sp.Abs) -> str:
        return f"abs({self._print(expr.args[0])})"

    def expr(self, e: sp.Expr) -> str:
        return self.doprint(fold_numbers(sp.sympify(e)))

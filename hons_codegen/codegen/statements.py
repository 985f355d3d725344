"""Statement writing shared by the backends: a derivation's blocks become lines of one language.

The program (``derive.program``) says *what* is computed in which order and what each symbol is
(its ``Role``); a backend's
``StatementWriter`` subclass says how a comment, a declaration, an assignment, a fuzzy call, a
bound check and a piecewise branch are spelled. Everything language-neutral lives here.
"""

from __future__ import annotations

import sympy as sp

from hons_codegen.codegen.printing import SharedPrinter
from hons_codegen.derive.program import Assign, Block, BoundCheck, Branch, FuzzyCall, Program, SignalCheck, Stmt, Sym
from hons_codegen.spec.model import Spec


def bound_elements(b: BoundCheck) -> list[tuple[str, sp.Symbol]]:
    """(record element, bound symbol) of each bound a check records: ``lower[i]``, ``upper[i]``."""
    return [(f"{field}[{b.state - 1}]", bound) for bound, field in ((b.lower, "lower"), (b.upper, "upper"))
            if bound is not None]


class StatementWriter:
    """Spells a program's statements in one language. A subclass says how each role's symbol reads
    (``spell``) and how each statement is written; temporaries keep their own names."""

    comment_open = ""
    indent = "    "

    def __init__(self, program: Program, spec: Spec) -> None:
        self.program = program
        self.spec = spec
        self.names: dict[sp.Symbol, str] = {}
        for s in program.symbols:
            text = self.spell(s)
            if text is not None:
                self.names[s.symbol] = text
        self.p: SharedPrinter

    def spell(self, s: Sym) -> str | None:
        """How a symbol of this role is read (``x[0]``), or None for a local named as it is."""
        raise NotImplementedError

    out_ref = "out->"  # how the generated code reaches the signals record
    end = ";"  # statement terminator

    def sym(self, s: sp.Symbol) -> str:
        self.names.setdefault(s, s.name)
        return self.names[s]

    def fmt_time(self, value: sp.Rational) -> str:
        return self.p.lit(value)

    def bound_parts(self, b: BoundCheck) -> tuple[list[str], list[str]]:
        """The in-set conditions and the statements that record the bounds in the signals."""
        x = self.p.expr(b.x)
        conds = [f"{x} {op} {self.sym(bound)}" for bound, op in ((b.lower, ">"), (b.upper, "<")) if bound is not None]
        stores = [f"{self.out_ref}{el} = {self.sym(bound)}{self.end}" for el, bound in bound_elements(b)]
        return conds, stores

    def diag_args(self, f: FuzzyCall) -> str:
        """Arguments of the recurrence helper: sum of Z, then ``diag_constants``."""
        assert f.zsum is not None
        return ", ".join([self.p.expr(f.zsum), *self.diag_constants(f)])

    def diag_constants(self, f: FuzzyCall) -> list[str]:
        """dim, 1/dim, c0, h, 1/h, m, 1/spread^2, C, q (program.Diagonal) as the helper takes them;
        the reciprocals are constants, so the helper divides only where it must."""
        g = f.diag
        assert g is not None
        lit = self.p.lit
        return [lit(sp.Integer(g.dim)), lit(sp.Rational(1, g.dim)), lit(g.c0), lit(g.h), lit(1 / g.h), str(g.m),
                lit(g.inv2), lit(g.curv), self.p.expr(g.q)]

    def signal_conds(self, c: SignalCheck) -> list[str]:
        """The conditions of a caller-signal check: each value finite, each pair ordered."""
        return ([self.p.call_isfinite(self.p.expr(v)) for v in c.finite]
                + [f"{self.p.expr(a)} < {self.p.expr(b)}" for a, b in c.less])

    def span(self, br: Branch) -> str:
        start = f"t > {self.fmt_time(br.start)}" if br.start is not None else "from t = 0"
        return start + (f", t <= {self.fmt_time(br.end)}" if br.end is not None else "")

    def branch_cond(self, br: Branch) -> str:
        return f"t <= {self.fmt_time(br.end)}" if br.end is not None else ""

    def lines_block(self, block: Block, depth: int) -> list[str]:
        out = [self.comment(f"---- {block.title} ----", depth)]
        for sym in block.declares:
            out.append(self.declare(sym, depth))
        out += self.lines_stmts(block.body, depth)
        if block.branches:
            if len(block.branches) == 1:
                out += self.scoped(block.branches[0], depth)
            else:
                out += self.chain(block.branches, depth)
        out += self.lines_stmts(block.after, depth)
        return out

    def lines_stmts(self, stmts: tuple[Stmt, ...] | list[Stmt], depth: int) -> list[str]:
        out: list[str] = []
        for s in stmts:
            if isinstance(s, Assign):
                out += self.assign(s, depth)
            elif isinstance(s, FuzzyCall):
                out += self.fuzzy(s, depth)
            elif isinstance(s, BoundCheck):
                out += self.bound_check(s, depth)
            elif isinstance(s, SignalCheck):
                out += self.signal_check(s, depth)
        return out


"""C statements of the controller body: blocks, declarations, assignments into ``out->``."""

from __future__ import annotations

import sympy as sp

from hons_codegen.codegen.backends.c.printer import CPrinter
from hons_codegen.codegen.printing import Helper
from hons_codegen.codegen.statements import StatementWriter
from hons_codegen.derive.program import Assign, BoundCheck, Branch, FuzzyCall, Program, Role, SignalCheck, Stmt, Sym
from hons_codegen.spec.expressions import AbsPow
from hons_codegen.spec.model import Spec

# how the controller reads each role (s: NAME_state, in: NAME_inputs, prm: NAME_params)
_READ = {Role.TIME: "t", Role.STATE: "x[{i}]", Role.ESTIMATE: "s->theta[{i}]", Role.INPUT_REFERENCE: "in->yd[{i}]",
         Role.INPUT_LOWER: "in->lower[{i}]", Role.INPUT_UPPER: "in->upper[{i}]"}


class CLang(StatementWriter):
    def __init__(self, program: Program, spec: Spec) -> None:
        super().__init__(program, spec)
        name = spec.name
        self.real = f"{name}_real"
        self.p = CPrinter(name, spec.real, self.names, seeded_cbrt=True)
        self.upper = name.upper()
        self.taken = {sym.symbol.name for sym in program.symbols} | set(self.names.values())
        self.n_shared = 0

    def spell(self, s: Sym) -> str | None:
        if s.role is Role.PARAMETER:  # codegen.runtime_params: read from the NAME_params record
            return f"prm->{s.field}" + ("" if s.index is None else f"[{s.index}]")
        pattern = _READ.get(s.role)
        return None if pattern is None else pattern.format(i=s.index)

    def comment(self, text: str, depth: int) -> str:
        return f"{self.indent * depth}/* {text} */"

    def declare(self, sym: sp.Symbol, depth: int) -> str:
        return f"{self.indent * depth}{self.real} {self.sym(sym)};"

    def assign(self, a: Assign, depth: int) -> list[str]:
        ind = self.indent * depth
        target = self.sym(a.target)
        text = self.p.expr(a.expr)
        comment = f" /* {a.comment} */" if a.comment else ""
        decl = f"const {self.real} " if a.declare else ""
        out = [f"{ind}{decl}{target} = {text};{comment}"]
        if a.output:
            out.append(f"{ind}out->{a.output} = {target};")
        return out

    def lines_stmts(self, stmts: tuple[Stmt, ...] | list[Stmt], depth: int) -> list[str]:
        """The statements, where two of them take |x|^a and |x|^(2a) of one x through pow (|e_i|^k_i in
        (54) and |e_i|^(2 k_i) in (44)): |x|^a once, into a name declared before the first, and
        |x|^(2a) as its square (NAME_pow_sq); the shared program and the other backends keep both
        powers."""
        pairs = self.square_pairs(stmts) if self.p.seeded_cbrt else []
        if not pairs:
            return super().lines_stmts(stmts, depth)
        out: list[str] = []
        saved = dict(self.p.shared_pows)
        declared: dict[int, str] = {}  # line of out -> the name it declares
        for k, s in enumerate(stmts):
            for first, x, a in pairs:
                if first == k:
                    declared[len(out)], line = self.share_pow(x, a, depth)
                    out.append(line)
            out += super().lines_stmts([s], depth)
        self.p.shared_pows = saved
        # a name no statement printed (its power spelled otherwise) is not declared: no unused local
        return [ln for i, ln in enumerate(out) if declared.get(i, "") in self.p.shared_used or i not in declared]

    def square_pairs(self, stmts: tuple[Stmt, ...] | list[Stmt]) -> list[tuple[int, sp.Expr, sp.Rational]]:
        """(index of the first assignment that takes either, x, a) for each x with |x|^a and |x|^(2a)
        both printed as pow in these assignments."""
        first: dict[tuple[sp.Expr, sp.Rational], int] = {}
        for k, s in enumerate(stmts):
            if isinstance(s, Assign):
                for node in sp.preorder_traversal(s.expr):
                    if isinstance(node, AbsPow) and node.args[1].is_Rational and self.p.prints_pow(node.args[1]):
                        first.setdefault((node.args[0], node.args[1]), k)
        return sorted((min(k, first[(x, 2 * a)]), x, a) for (x, a), k in first.items()
                      if (x, 2 * a) in first and (x, a / 2) not in first)

    def share_pow(self, x: sp.Expr, a: sp.Rational, depth: int) -> tuple[str, str]:
        """The name and the line that declare |x|^a; the printer spells |x|^a and |x|^(2a) from it."""
        base = self.p.call("fabs", self.p.expr(x))
        self.n_shared += 1
        while f"pw_{self.n_shared}" in self.taken:
            self.n_shared += 1
        name = f"pw_{self.n_shared}"
        self.taken.add(name)
        line = (f"{self.indent * depth}const {self.real} {name} = {self.p.call_pow(base, self.p.lit(a), True)};"
                f" /* |{self.p.expr(x)}|^({a}), once: its square is |{self.p.expr(x)}|^({2 * a}) */")
        self.p.shared_pows[(base, a)] = (name, name)
        square = self.p.call_helper(Helper.POW_SQ.value, name, base, self.p.lit(2 * a))
        self.p.shared_pows[(base, 2 * a)] = (square, name)
        return name, line

    def fuzzy(self, f: FuzzyCall, depth: int) -> list[str]:
        ind = self.indent * depth
        k = f.step + 1
        zs = ", ".join(self.p.expr(z) for z in f.inputs)
        target = self.sym(f.target)
        nm = self.spec.name
        head = f"{ind}/* {f.comment}; input Z_{k} = [x_1..x_{k}, xi_{k}, y_d..y_d^({k - 1}), theta_{k}] */"
        if f.diag is not None:
            inv = self.sym(f.inverse)
            return [head, f"{ind}{self.real} {inv};",
                    f"{ind}const {self.real} {target} = {nm}_fuzzy_diag({self.diag_args(f)}, &{inv});",
                    f"{ind}out->omega2[{f.step}] = {target};"]
        return [head,
                f"{ind}const {self.real} z_{k}[{len(f.inputs)}] = {{{zs}}};",
                f"{ind}const {self.real} {target} = {nm}_fuzzy_norm2(z_{k}, {len(f.inputs)}, "
                f"{nm}_centers_{k}, {nm}_inv_spread2_{k}, {nm}_rules_{k});",
                f"{ind}out->omega2[{f.step}] = {target};"]

    def signal_check(self, c: SignalCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        return [f"{ind}/* {c.comment} */", f"{ind}if (!({' && '.join(self.signal_conds(c))})) {{",
                f"{ind}    return {self.spec.name}_fail(out, {self.upper}_ERR_SIGNALS, {c.state});", f"{ind}}}"]

    def bound_check(self, b: BoundCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        conds, stores = self.bound_parts(b)
        return [f"{ind}if (!({' && '.join(conds)})) {{",
                f"{ind}    return {self.spec.name}_fail(out, {self.upper}_ERR_CONSTRAINT, {b.state});",
                f"{ind}}}"] + [ind + st for st in stores]

    def scoped(self, br: Branch, depth: int) -> list[str]:
        ind = self.indent * depth
        return [f"{ind}{{ /* {br.comment} */"] + self.lines_stmts(br.body, depth + 1) + [f"{ind}}}"]

    def chain(self, branches: tuple[Branch, ...], depth: int) -> list[str]:
        ind = self.indent * depth
        out = []
        for k, br in enumerate(branches):
            cond = self.branch_cond(br)
            head = "if" if k == 0 else "} else if"
            span = self.span(br)
            if cond:
                out.append(f"{ind}{head} ({cond}) {{ /* {span}: {br.comment} */")
            else:
                out.append(f"{ind}}} else {{ /* {span}: {br.comment} */")
            out += self.lines_stmts(br.body, depth + 1)
        out.append(f"{ind}}}")
        return out


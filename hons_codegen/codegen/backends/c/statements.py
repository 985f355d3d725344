"""C statements of the controller body: blocks, declarations, assignments into ``out->``."""

from __future__ import annotations

import sympy as sp

from hons_codegen.codegen.backends.c.printer import CPrinter
from hons_codegen.codegen.statements import StatementWriter
from hons_codegen.derive.derivation import Derivation
from hons_codegen.derive.inputs import input_names
from hons_codegen.derive.program import Assign, BoundCheck, Branch, FuzzyCall, SignalCheck


class CLang(StatementWriter):
    def __init__(self, d: Derivation) -> None:
        super().__init__(d)
        name = d.spec.name
        self.real = f"{name}_real"
        for i, s in enumerate(d.x):
            self.names[s] = f"x[{i}]"
        for i, s in enumerate(d.theta):
            self.names[s] = f"s->theta[{i}]"
        self.names[d.t] = "t"
        self.names.update(input_names(d.spec.n, "in->"))  # caller-supplied signals (NAME_inputs)
        for slot in d.params:  # codegen.runtime_params: read from the NAME_params record
            self.names[slot.symbol] = f"prm->{slot.field}" + ("" if slot.index is None else f"[{slot.index}]")
        self.p = CPrinter(name, d.spec.real, self.names, seeded_cbrt=True)
        self.upper = name.upper()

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


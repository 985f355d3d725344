"""Python statements of the controller body, line for line the same order as the C."""

from __future__ import annotations

from functools import cached_property

import sympy as sp

from hons_codegen.codegen.backends.python.fuzzy import helper, helper_name, unrolled
from hons_codegen.codegen.backends.python.printer import PyPrinter
from hons_codegen.codegen.backends.python.record import head, tail, written_at_end
from hons_codegen.codegen.printing import CodegenError
from hons_codegen.codegen.statements import StatementWriter, bound_elements
from hons_codegen.derive.program import Assign, Block, BoundCheck, Branch, FuzzyCall, Program, Role, SignalCheck, Sym
from hons_codegen.spec.model import Spec

# how the controller reads each role (th: the estimates, inp: Inputs, prm: Params)
_READ = {Role.TIME: "t", Role.STATE: "x[{i}]", Role.ESTIMATE: "th[{i}]", Role.INPUT_REFERENCE: "inp.yd[{i}]",
         Role.INPUT_LOWER: "inp.lower[{i}]", Role.INPUT_UPPER: "inp.upper[{i}]"}


class PyLang(StatementWriter):
    def __init__(self, program: Program, spec: Spec) -> None:
        super().__init__(program, spec)
        self.p = PyPrinter(self.names)
        self.saturation = spec.deployment is not None and spec.deployment.u_max is not None

    @cached_property
    def at_end(self) -> dict[str, list[str]]:
        """The record's fields written once at the law's end (record.py), each element's local; only
        this writer's stores ask (the batch and u-only writers store otherwise)."""
        return written_at_end(self.program, self.sym, self.spec.n, self.saturation)

    def spell(self, s: Sym) -> str | None:
        if s.role is Role.PARAMETER:  # codegen.runtime_params: read from the Params record
            return f"prm.{s.field}" + ("" if s.index is None else f"[{s.index}]")
        pattern = _READ.get(s.role)
        return None if pattern is None else pattern.format(i=s.index)

    out_ref = "out."
    end = ""

    def comment(self, text: str, depth: int) -> str:
        return f"{self.indent * depth}# {text}"

    def declare(self, sym: sp.Symbol, depth: int) -> str:
        return ""

    def lines_block(self, block: Block, depth: int) -> list[str]:
        return [ln for ln in super().lines_block(block, depth) if ln]

    def assign(self, a: Assign, depth: int) -> list[str]:
        ind = self.indent * depth
        target = self.sym(a.target)
        comment = f"  # {a.comment}" if a.comment else ""
        out = [f"{ind}{target} = {self.p.expr(a.expr)}{comment}"]
        if a.output:
            out += self._store(a.output, target, ind)
        return out

    def _store(self, field: str, value: str, ind: str) -> list[str]:
        """A signal written into the output record where the C writes it, unless its field is
        written once at the end (record.py); the batch writer keeps it per time piece."""
        return [] if field.split("[")[0] in self.at_end else [f"{ind}out.{field} = {value}"]

    def record_head(self) -> list[str]:
        """The law's first lines: the defaults of the fields stored where the C stores them."""
        return head(self.at_end, self.saturation, self.indent)

    def record_tail(self) -> list[str]:
        """The law's last lines: the fields written once (record.py)."""
        return tail(self.at_end, self.saturation, self.indent)

    def fuzzy(self, f: FuzzyCall, depth: int) -> list[str]:
        ind = self.indent * depth
        k = f.step + 1
        zs = ", ".join(self.p.expr(z) for z in f.inputs)
        target = self.sym(f.target)
        comment = f"{ind}# {f.comment}; input Z_{k} = [x_1..x_{k}, xi_{k}, y_d..y_d^({k - 1}), theta_{k}]"
        if f.diag is not None and unrolled(f):  # the step's own helper, its constants in place
            call = f"{ind}{target}, {self.sym(f.inverse)} = {helper_name(f)}({self.p.expr(f.zsum)})"
        elif f.diag is not None:
            call = f"{ind}{target}, {self.sym(f.inverse)} = _fuzzy_diag({self.diag_args(f)})"
        else:
            call = f"{ind}{target} = _fuzzy_norm2(({zs},), _CENTERS_{k}, _INV_SPREAD2_{k})"
        return [comment, call] + self._store(f"omega2[{f.step}]", target, ind)

    def signal_check(self, c: SignalCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        return [f"{ind}# {c.comment}", f"{ind}if not ({' and '.join(self.signal_conds(c))}):",
                f"{ind}    return _fail(out, ERR_SIGNALS, {c.state})"]

    def bound_check(self, b: BoundCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        conds, _ = self.bound_parts(b)
        stores = [ln for el, bound in bound_elements(b) for ln in self._store(el, self.sym(bound), ind)]
        return [f"{ind}if not ({' and '.join(conds)}):",
                f"{ind}    return _fail(out, ERR_CONSTRAINT, {b.state})"] + stores

    def fuzzy_helpers(self) -> list[list[str]]:
        """The lines of each unrolled step's ``_fuzzy_diag_K`` (fuzzy.py)."""
        out: dict[str, list[str]] = {}
        for b in self.program.blocks:
            for st in (*b.body, *(s for br in b.branches for s in br.body), *b.after):
                if isinstance(st, FuzzyCall) and unrolled(st):
                    lines = helper(st, self.diag_constants(st), "1e-150")
                    if out.setdefault(helper_name(st), lines) != lines:
                        raise CodegenError(f"two layouts of step {st.step + 1}")
        return list(out.values())

    def scoped(self, br: Branch, depth: int) -> list[str]:
        return [self.comment(br.comment, depth)] + self.lines_stmts(br.body, depth)

    def chain(self, branches: tuple[Branch, ...], depth: int) -> list[str]:
        ind = self.indent * depth
        out = []
        for k, br in enumerate(branches):
            cond = self.branch_cond(br)
            head = ("if" if k == 0 else "elif") + f" {cond}:" if cond else "else:"
            out.append(f"{ind}{head}  # {self.span(br)}: {br.comment}")
            out += self.lines_stmts(br.body, depth + 1)
        return out


"""The Python controller's batch body: the same program as ``_law``, over numpy arrays of points.

Every name of the scalar body is kept (``x[i]``, ``th[i]`` are rows of (N, K) arrays, ``t`` a (K,)
array), so the two bodies read alike line by line. Where the scalar body returns at the first
failed check, the batch body records the code at the points that fail (``_flag``, only where no
earlier check failed, so each point gets the scalar call's first code) and goes on over every
point; the caller resets the failed points to the safe values at the end. A piecewise-in-time
block evaluates each piece over all points and keeps each value where the piece holds
(``np.where``), so the points of different pieces share one pass.

Each name the body binds is freed (``del``) after the last statement that reads it, so its K
doubles go back to the heap while the body still runs: the next arrays reuse memory that is still
in the cache instead of growing the batch's working set by one array per name (about 2 MB at K =
4096 for Example 1 without it).
"""

from __future__ import annotations

import ast

import sympy as sp

from hons_codegen.codegen.backends.python.printer import PyPrinter
from hons_codegen.codegen.backends.python.record import binds
from hons_codegen.codegen.backends.python.statements import PyLang
from hons_codegen.codegen.statements import bound_elements
from hons_codegen.derive.program import Assign, BoundCheck, Branch, FuzzyCall, Program, SignalCheck, Stmt
from hons_codegen.spec.model import Spec

# math-module names whose numpy ufunc is spelled differently
_NP_NAMES = {"asin": "arcsin", "acos": "arccos", "atan": "arctan", "atan2": "arctan2", "asinh": "arcsinh",
             "acosh": "arccosh", "atanh": "arctanh", "pow": "power", "fabs": "abs"}


class NpPrinter(PyPrinter):
    """PyPrinter with numpy ufuncs for the math module: the same expressions, elementwise."""

    def call(self, fn: str, *args: str) -> str:
        return f"np.{_NP_NAMES.get(fn, fn)}({', '.join(args)})"

    def call_isfinite(self, v: str) -> str:
        return f"np.isfinite({v})"

    def call_helper(self, fn: str, *args: str) -> str:
        return f"_{fn}_batch({', '.join(args)})"

    def _print_Abs(self, expr: sp.Abs) -> str:
        return f"np.abs({self._print(expr.args[0])})"

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("math."):
            name = fqn[len("math."):]
            return "np." + _NP_NAMES.get(name, name)
        return super()._module_format(fqn, register)


def _targets(stmts: tuple[Stmt, ...]) -> list[sp.Symbol]:
    """The symbols a piece's statements assign, in order."""
    return [s for st in stmts for s in binds(st)]


# the ufunc of each top-level operator (a Python operator on arrays is this ufunc, so its out=
# form is the same operation); ``**`` is left out: numpy's operator special-cases some exponents
_UFUNCS = {ast.Add: "np.add", ast.Sub: "np.subtract", ast.Mult: "np.multiply", ast.Div: "np.divide"}


def into(row: str, expr: str) -> str | None:
    """``expr`` with its last operation written into the array ``row`` (``out=``), or None when its
    top is not one elementwise operation (a name, a power, a call of several arguments). The
    operands keep the printer's text."""
    top = ast.parse(expr, mode="eval").body

    def text(node: ast.expr) -> str:
        seg = ast.get_source_segment(expr, node)
        return seg if seg is not None else ast.unparse(node)

    if isinstance(top, ast.BinOp) and type(top.op) in _UFUNCS:
        return f"{_UFUNCS[type(top.op)]}({text(top.left)}, {text(top.right)}, out={row})"
    if isinstance(top, ast.UnaryOp) and isinstance(top.op, ast.USub):
        return f"np.negative({text(top.operand)}, out={row})"
    if (isinstance(top, ast.Call) and isinstance(top.func, ast.Attribute) and isinstance(top.func.value, ast.Name)
            and top.func.value.id == "np" and len(top.args) == 1 and not top.keywords):
        return f"np.{top.func.attr}({text(top.args[0])}, out={row})"
    return None


def _bound_rows(program: Program, sym) -> dict[str, str]:
    """The bounds that can be computed straight into their row of the record: assigned once,
    outside any time piece, and checked once, outside any time piece (the batch stores a bound at
    every point whether its check fails or not, so storing it when it is computed is the same)."""
    assigned: dict[sp.Symbol, int] = {}
    checked: dict[sp.Symbol, list[str]] = {}
    for b in program.blocks:
        one = b.branches[0].body if len(b.branches) == 1 else ()  # a single piece is written unmasked
        for st in (*b.body, *one, *b.after):
            if isinstance(st, Assign):
                assigned[st.target] = assigned.get(st.target, 0) + 1
            elif isinstance(st, BoundCheck):
                for el, bound in bound_elements(st):
                    checked.setdefault(bound, []).append(el)
        for s in (s for br in b.branches for s in br.body) if len(b.branches) > 1 else ():
            for target in _targets((s,)):
                assigned[target] = assigned.get(target, 0) + 2  # never into a row
            if isinstance(s, BoundCheck):
                for bound in (s.lower, s.upper):
                    checked.setdefault(bound, []).extend(["", ""])
    return {sym(k): rows[0] for k, rows in checked.items() if k is not None and len(rows) == 1
            and assigned.get(k) == 1}


class BatchLang(PyLang):
    """Statements of ``_law_batch``: PyLang's, with checks that flag points instead of returning."""

    def __init__(self, program: Program, spec: Spec) -> None:
        super().__init__(program, spec)
        self.p = NpPrinter(self.names)
        self.piece: str | None = None  # the mask of the time piece being written, inside a chain
        self.pieces = 0
        self.written: set[str] = set()  # the record's fields (u) and rows (xi[0]) set at every point
        self.bound_rows = _bound_rows(program, self.sym)  # a bound's name -> its row of the record

    def assign(self, a: Assign, depth: int) -> list[str]:
        """A signal of a row of the record outside a time piece is computed into that row: its name
        is the row (a view), so the record needs no copy and the batch no array of its own."""
        target, expr = self.sym(a.target), self.p.expr(a.expr)
        row = a.output if a.output and "[" in a.output else self.bound_rows.get(target)
        names = {n.id for n in ast.walk(ast.parse(expr, mode="eval")) if isinstance(n, ast.Name)}
        call = into(target, expr) if row and self.piece is None and target not in names else None
        if call is None:
            if target in self.bound_rows:
                del self.bound_rows[target]  # stored by its check, as before
            return super().assign(a, depth)
        ind = self.indent * depth
        comment = f"  # {a.comment}" if a.comment else ""
        self.written.add(row)
        return [f"{ind}{target} = out.{row}", f"{ind}{call}{comment}"]

    def _store(self, field: str, value: str, ind: str) -> list[str]:
        if self.piece is None:
            self.written.add(field)
            return [f"{ind}out.{field} = {value}"]
        return [f"{ind}out.{field} = np.where({self.piece}, {value}, out.{field})"]

    def _flag(self, conds: list[str], code: str, state: int, ind: str) -> str:
        inside = " & ".join(f"({c})" for c in conds)
        if self.piece is None:  # one test of all points when none fails (the common case)
            return f"{ind}_flag_unless(out, {inside}, {code}, {state})"
        return f"{ind}_flag(out, {self.piece} & ~({inside}), {code}, {state})"

    def fuzzy(self, f: FuzzyCall, depth: int) -> list[str]:
        ind = self.indent * depth
        k = f.step + 1
        target = self.sym(f.target)
        head = f"{ind}# {f.comment}; input Z_{k} = [x_1..x_{k}, xi_{k}, y_d..y_d^({k - 1}), theta_{k}]"
        if f.diag is not None and self.piece is None:  # ||Omega||^2 computed into the record's row
            self.written.add(f"omega2[{f.step}]")
            return [head, f"{ind}{target}, {self.sym(f.inverse)} = _fuzzy_diag_batch({self.diag_args(f)}, "
                          f"out.omega2[{f.step}])"]
        if f.diag is not None:
            call = f"{ind}{target}, {self.sym(f.inverse)} = _fuzzy_diag_batch({self.diag_args(f)})"
        else:
            zs = ", ".join(self.p.expr(z) for z in f.inputs)
            call = f"{ind}{target} = _fuzzy_norm2_batch(({zs},), _CENTERS_{k}, _INV_SPREAD2_{k})"
        return [head, call] + self._store(f"omega2[{f.step}]", target, ind)

    def signal_check(self, c: SignalCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        return [f"{ind}# {c.comment}", self._flag(self.signal_conds(c), "ERR_SIGNALS", c.state, ind)]

    def bound_check(self, b: BoundCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        conds, _ = self.bound_parts(b)
        stores = [ln for el, bound in bound_elements(b) if self.sym(bound) not in self.bound_rows  # else in its row
                  for ln in self._store(el, self.sym(bound), ind)]
        return [self._flag(conds, "ERR_CONSTRAINT", b.state, ind)] + stores

    def chain(self, branches: tuple[Branch, ...], depth: int) -> list[str]:
        """Each piece over every point, its values kept where it holds (pieces in order, first wins)."""
        ind = self.indent * depth
        self.pieces += 1
        rest = f"rest_{self.pieces}"
        out = [f"{ind}{rest} = np.ones(t.shape, dtype=bool)  # points no earlier piece took"]
        seen: set[str] = set()
        for k, br in enumerate(branches):
            mask = f"piece_{self.pieces}_{k}"
            cond = self.branch_cond(br)
            out.append(f"{ind}{mask} = {rest} & ({cond})  # {self.span(br)}: {br.comment}" if cond
                       else f"{ind}{mask} = {rest}  # {self.span(br)}: {br.comment}")
            if k < len(branches) - 1:
                out.append(f"{ind}{rest} = {rest} & ~{mask}")
            self.piece = mask
            out += self.lines_stmts(br.body, depth)
            self.piece = None
            for s in _targets(br.body):
                name = self.sym(s)
                keep = f"{name}_pieces" if name in seen else "np.nan"
                out.append(f"{ind}{name}_pieces = np.where({mask}, {name}, {keep})")
                seen.add(name)
        out += [f"{ind}{name} = {name}_pieces" for name in sorted(seen)]
        return out


def free_after_last_use(lines: list[str], keep: frozenset[str]) -> list[str]:
    """``lines`` (a function body at one indent) with ``del`` of every name it binds after the last
    top-level statement that mentions it; ``keep`` (the parameters) are never freed. The body has no
    loops, so the last mention is the last use. Nothing is freed after the last statement."""
    tree = ast.parse("def _f():\n" + "\n".join(lines))
    body = tree.body[0].body  # type: ignore[attr-defined]
    bound: set[str] = set()
    last: dict[str, int] = {}
    for i, st in enumerate(body):
        for node in ast.walk(st):
            if isinstance(node, ast.Name):
                last[node.id] = i
                if isinstance(node.ctx, ast.Store):
                    bound.add(node.id)
    after: dict[int, list[str]] = {}  # line index -> the names freed after it
    indent: dict[int, int] = {}
    for name in bound - keep:
        if last[name] < len(body) - 1:
            st = body[last[name]]
            end = st.end_lineno - 2  # type: ignore[operator]  # the def line is line 1
            after.setdefault(end, []).append(name)
            indent[end] = st.col_offset
    out: list[str] = []
    for i, ln in enumerate(lines):
        out.append(ln)
        if i in after:
            out.append(" " * indent[i] + "del " + ", ".join(sorted(after[i])))
    return out


_PARAMS = frozenset({"out", "t", "x", "th", "inp", "prm"})  # _law_batch's parameters (the template's)


ROW_FIELDS = ("theta_dot", "xi", "e", "alpha", "omega2", "lower", "upper")  # the record's (N, K) signals


def batch_body(program: Program, spec: Spec) -> tuple[list[str], list[str]]:
    """The lines of ``_law_batch`` for the program's blocks (one blank line before each block), and
    the record's signals it sets at every point (``u``, ``mu_n``, or a per-state signal all of whose
    rows it writes): the record need not fill those before the law (every point the law does not
    reach fails, and a failed point gets the safe values)."""
    w = BatchLang(program, spec)
    lines = free_after_last_use([ln for b in program.blocks for ln in ([""] + w.lines_block(b, 1))], _PARAMS)
    whole = [f for f in ("u", "mu_n") if f in w.written]
    rows = [f for f in ROW_FIELDS if all(f"{f}[{i}]" in w.written for i in range(spec.n))]
    return lines, whole + rows

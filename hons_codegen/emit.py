"""Files: render the program through thin jinja2 templates and write them atomically.

Everything that decides *what* the code says happens in Python here (statement formatting per
language); the templates only place the pieces. Output is a pure function of the spec's bytes
and the tool version: no dates, no paths outside the spec's name, no hash-ordered iteration.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import jinja2
import sympy as sp

from . import __version__
from .derivation import Derivation, derive
from .plant import sim_context
from .printers import CPrinter, PyPrinter, number_text
from .program import Assign, Block, BoundCheck, Branch, FuzzyCall, Program, Stmt, build
from .spec import Spec


def templates_dir() -> Path:
    """Inside the installed wheel, or the repository's top-level templates/ in a checkout."""
    here = Path(__file__).resolve().parent
    for cand in (here / "templates", here.parent / "templates"):
        if (cand / "controller.c.j2").is_file():
            return cand
    raise FileNotFoundError("hons-codegen templates not found (broken installation)")


def _env() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True, autoescape=False)


# ---------------------------------------------------------------- statement formatting

class _Lang:
    comment_open = ""
    indent = "    "

    def __init__(self, d: Derivation) -> None:
        self.d = d
        self.spec = d.spec
        self.names: dict[sp.Symbol, str] = {}
        self.p: CPrinter | PyPrinter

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
        conds, stores = [], []
        for bound, op, field in ((b.lower, ">", "lower"), (b.upper, "<", "upper")):
            if bound is not None:
                conds.append(f"{x} {op} {self.sym(bound)}")
                stores.append(f"{self.out_ref}{field}[{b.state - 1}] = {self.sym(bound)}{self.end}")
        return conds, stores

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
        return out


class CLang(_Lang):
    def __init__(self, d: Derivation) -> None:
        super().__init__(d)
        name = d.spec.name
        self.real = f"{name}_real"
        for i, s in enumerate(d.x):
            self.names[s] = f"x[{i}]"
        for i, s in enumerate(d.theta):
            self.names[s] = f"s->theta[{i}]"
        self.names[d.t] = "t"
        self.p = CPrinter(name, d.spec.real, self.names)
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
        return [f"{ind}/* {f.comment}; input Z_{k} = [x_1..x_{k}, xi_{k}, y_d..y_d^({k - 1}), theta_{k}] */",
                f"{ind}const {self.real} z_{k}[{len(f.inputs)}] = {{{zs}}};",
                f"{ind}const {self.real} {target} = {nm}_fuzzy_norm2(z_{k}, {len(f.inputs)}, "
                f"{nm}_centers_{k}, {nm}_inv_spread2_{k}, {nm}_rules_{k});",
                f"{ind}out->omega2[{f.step}] = {target};"]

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


class PyLang(_Lang):
    def __init__(self, d: Derivation) -> None:
        super().__init__(d)
        for i, s in enumerate(d.x):
            self.names[s] = f"x[{i}]"
        for i, s in enumerate(d.theta):
            self.names[s] = f"th[{i}]"
        self.names[d.t] = "t"
        self.p = PyPrinter(self.names)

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
            out.append(f"{ind}out.{a.output} = {target}")
        return out

    def fuzzy(self, f: FuzzyCall, depth: int) -> list[str]:
        ind = self.indent * depth
        k = f.step + 1
        zs = ", ".join(self.p.expr(z) for z in f.inputs)
        target = self.sym(f.target)
        return [f"{ind}# {f.comment}; input Z_{k} = [x_1..x_{k}, xi_{k}, y_d..y_d^({k - 1}), theta_{k}]",
                f"{ind}{target} = _fuzzy_norm2(({zs},), _CENTERS_{k}, _INV_SPREAD2_{k})",
                f"{ind}out.omega2[{f.step}] = {target}"]

    def bound_check(self, b: BoundCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        conds, stores = self.bound_parts(b)
        return [f"{ind}if not ({' and '.join(conds)}):",
                f"{ind}    return _fail(out, ERR_CONSTRAINT, {b.state})"] + [ind + st for st in stores]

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


# ---------------------------------------------------------------- files

@dataclass(frozen=True)
class Rendered:
    files: dict[str, str]  # file name -> text, in a fixed order


def _header_lines(spec: Spec) -> list[str]:
    desc = spec.description or ""
    return [
        f"{spec.name}: constrained fixed-time fuzzy controller, generated by hons-codegen {__version__}",
        f"spec: {Path(spec.file).name} (sha256 {spec.source_sha256})",
        *( [f"description: {desc}"] if desc else []),
        "DO NOT EDIT: regenerate from the spec with `hons-codegen generate`.",
    ]


def _layout_tables(d: Derivation, lit) -> list[dict]:
    out = []
    for i, lay in enumerate(d.spec.fuzzy):
        rows = [", ".join(lit(c) for c in row) for row in lay.centers]
        inv = [lit(sp.Integer(1) / (s * s)) for s in lay.spreads]
        out.append({"k": i + 1, "m": len(lay.centers), "dim": len(lay.centers[0]), "rows": rows, "inv": inv})
    return out


def context(spec: Spec, d: Derivation | None = None) -> dict:
    d = d or derive(spec)
    prog: Program = build(d)
    c = CLang(d)
    py = PyLang(d)
    c_body = [ln for b in prog.blocks for ln in ([""] + c.lines_block(b, 1))]
    py_body = [ln for b in prog.blocks for ln in ([""] + py.lines_block(b, 1))]
    c_text = "\n".join(c_body)
    uses_oddpow = f"{spec.name}_oddpow(" in c_text
    n = spec.n
    return {
        "name": spec.name,
        "NAME": spec.name.upper(),
        "n": n,
        "real": spec.real,
        "header": _header_lines(spec),
        "version": __version__,
        "c_body": c_body,
        "py_body": py_body,
        "uses_oddpow": uses_oddpow,
        "py_uses_oddpow": "_oddpow(" in "\n".join(py_body),
        "max_rules": max(len(lay.centers) for lay in spec.fuzzy),
        "c_tables": _layout_tables(d, c.p.lit),
        "py_tables": _layout_tables(d, py.p.lit),
        "c_theta0": ", ".join(c.p.lit(v) for v in spec.theta0),
        "py_theta0": ", ".join(py.p.lit(v) for v in spec.theta0),
        "c_sigma": ", ".join(c.p.lit(v) for v in spec.sigma),
        "py_sigma": ", ".join(py.p.lit(v) for v in spec.sigma),
        "c_safe_u": c.p.lit(spec.safe_u),
        "py_safe_u": py.p.lit(spec.safe_u),
        "c_theta_min": c.p.lit(spec.theta_min),
        "py_theta_min": py.p.lit(spec.theta_min),
        "c_fsuffix": "f" if spec.real == "float" else "",
        "c_lsuffix": "F" if spec.real == "float" else "",
        "state_names": [s.name for s in spec.states],
        "powers": [str(s.p) for s in spec.states],
        "number_text": number_text,
    }


def render(spec: Spec) -> Rendered:
    env = _env()
    ctx = context(spec)
    name = spec.name
    files = {
        f"{name}_controller.h": env.get_template("controller.h.j2").render(**ctx),
        f"{name}_controller.c": env.get_template("controller.c.j2").render(**ctx),
        f"{name}_controller.py": env.get_template("controller.py.j2").render(**ctx),
        f"{name}_sim.c": env.get_template("sim.c.j2").render(**ctx, **sim_context(spec)),
        f"{name}_sim.py": env.get_template("sim.py.j2").render(**ctx, **sim_context(spec)),
        "Makefile": env.get_template("Makefile.j2").render(**ctx),
    }
    return Rendered(files)


def write_atomic(rendered: Rendered, out_dir: str | Path) -> list[Path]:
    """Write every file or none: stage all of them first, then rename into place.

    A new folder is built beside the target and renamed in one step. An existing folder keeps
    any other files it holds; ours are staged in it under hidden names and renamed over the old
    ones only after all were written.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"{out} exists and is not a folder")
    written = [out / fname for fname in rendered.files]
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
        try:
            for fname, text in rendered.files.items():
                (tmp / fname).write_text(text, encoding="utf-8", newline="\n")
            os.chmod(tmp, 0o755)
            os.rename(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return written
    staged: list[tuple[Path, Path]] = []
    try:
        for fname, text in rendered.files.items():
            fd, tmp_name = tempfile.mkstemp(prefix=f".{fname}.", dir=out)
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
            os.chmod(tmp_name, 0o644)
            staged.append((Path(tmp_name), out / fname))
        for tmp_path, final in staged:
            os.replace(tmp_path, final)
    except BaseException:
        for tmp_path, _ in staged:
            tmp_path.unlink(missing_ok=True)
        raise
    return written


def generate(spec: Spec, out_dir: str | Path) -> list[Path]:
    return write_atomic(render(spec), out_dir)

"""Backends as objects (codegen/backends/README.md): a toy backend built by the recipe renders and
computes the independent numpy law; the one frozen Program carries every role; codegen reads
derive only through it; runtime helpers are a typed enumeration recorded by the printer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

from hons_codegen.derive.load import load_spec
from tests.ctools import ROOT
from tests.reference_law import ex1_bounds, ex1_params, ex1_yd, fuzzy_norm2, reference
from tests.test_codegen import EX1, GENERAL, general_fns, rel_close, sample, spec_params

# ------------------------------------------------------------------ runtime helpers: a typed enumeration

def test_printer_records_helpers_as_enum_members():
    """An odd power other than 1/3 is printed as a helper call and recorded as Helper.ODDPOW; a text
    without one records nothing; every helper has its runtime section in each backend's runtime."""
    from hons_codegen.codegen import runtime
    from hons_codegen.codegen.backends.c.printer import CPrinter
    from hons_codegen.codegen.backends.python.printer import PyPrinter
    from hons_codegen.codegen.printing import CONTROLLER_ONLY, Helper
    from hons_codegen.codegen.sim_context import C_BODY, PY_RUNTIME
    from hons_codegen.spec.expressions import OddPow

    x = sp.Symbol("x", real=True)
    for pr in (CPrinter("toy", "double", {x: "x"}), PyPrinter({x: "x"})):
        assert pr.used_helpers == set()
        pr.expr(x * x + 1)
        assert pr.used_helpers == set()
        text = pr.expr(OddPow(x, sp.Rational(3, 5)))
        assert pr.used_helpers == {Helper.ODDPOW} and "oddpow(x, 0.6)" in text
        assert pr.uses(Helper.ODDPOW)
    for path in (C_BODY, PY_RUNTIME):
        assert {h.value for h in Helper if h not in CONTROLLER_ONLY} <= set(runtime.sections(path))
    # the C controller's seeded cube root: recorded by the controller's printer in double only
    for real, seeded, want in (("double", True, {Helper.CBRT}), ("double", False, set()), ("float", True, set())):
        pr = CPrinter("toy", real, {x: "x"}, seeded_cbrt=seeded)
        text = pr.expr(OddPow(x, sp.Rational(1, 3)))
        assert pr.used_helpers == want and (("toy_cbrt(x)" in text) == bool(want)), (real, seeded, text)


# ------------------------------------------------------------------ a backend is one object (backends/README.md)

TOY_TEMPLATE = '''{% for line in header %}
# {{ line }}
{% endfor %}
import math

{% if uses_oddpow %}
def _oddpow(x, r):
    return math.copysign(abs(x) ** r, x)

{% endif %}

def law(t, x, th, fuzzy):
{% for line in body %}
{{ line }}
{% endfor %}
    return u, [{% for i in range(n) %}theta_dot_{{ i + 1 }}, {% endfor %}]
'''


def _toy_backend(folder):
    """The recipe of hons_codegen/codegen/backends/README.md followed outside the package: a flat
    Python-like language whose fuzzy calls go to a function the caller passes."""
    from hons_codegen.codegen.backends.base import Backend, Output
    from hons_codegen.codegen.backends.python.printer import PyPrinter
    from hons_codegen.codegen.context import law, shared
    from hons_codegen.codegen.statements import StatementWriter
    from hons_codegen.derive.program import Role

    class ToyLang(StatementWriter):
        out_ref = "bound_"  # bound_parts' stores: bound_lower[0] = L_1 (a dead store here)
        end = ""

        def __init__(self, program, spec):
            super().__init__(program, spec)
            self.p = PyPrinter(self.names)

        def spell(self, s):
            return {Role.TIME: "t", Role.STATE: f"x[{s.index}]", Role.ESTIMATE: f"th[{s.index}]"}.get(s.role)

        def comment(self, text, depth):
            return f"{self.indent * depth}# {text}"

        def declare(self, sym, depth):
            return f"{self.indent * depth}{self.sym(sym)} = None"

        def assign(self, a, depth):
            return [f"{self.indent * depth}{self.sym(a.target)} = {self.p.expr(a.expr)}"]

        def fuzzy(self, f, depth):
            ind = self.indent * depth
            out = [f"{ind}{self.sym(f.target)} = fuzzy({f.step}, [{', '.join(self.p.expr(z) for z in f.inputs)}])"]
            if f.inverse is not None:  # the recurrence's 1/||Omega||^2, which later steps read
                out.append(f"{ind}{self.sym(f.inverse)} = 1.0 / {self.sym(f.target)}")
            return out

        def bound_check(self, b, depth):
            conds, _stores = self.bound_parts(b)
            return [f"{self.indent * depth}if not ({' and '.join(conds)}): raise ValueError({b.state})"]

        def signal_check(self, c, depth):
            return [f"{self.indent * depth}if not ({' and '.join(self.signal_conds(c))}): raise ValueError(0)"]

        def scoped(self, br, depth):
            return self.lines_stmts(br.body, depth)

        def chain(self, branches, depth):
            out = []
            for k, br in enumerate(branches):
                cond = self.branch_cond(br)
                out.append(self.indent * depth + (("if" if k == 0 else "elif") + f" {cond}:" if cond else "else:"))
                out += self.lines_stmts(br.body, depth + 1)
            return out

    def context(backend, program, spec):
        return shared(program, spec) | law(backend.writer(program, spec), program, spec,
                                           lambda s: s.replace("\n", " "))

    (folder / "toy").mkdir()
    (folder / "toy" / "law.py.j2").write_text(TOY_TEMPLATE)
    return Backend(name="toy", outputs=(Output("{name}_toy.py", "law.py.j2", 100),), printer=PyPrinter,
                   writer=ToyLang, make_context=context, template_dir=folder / "toy")


@pytest.mark.parametrize("spec_path", [EX1, GENERAL], ids=["example1", "general"])
def test_a_toy_backend_registered_by_the_recipe_renders(spec_path, tmp_path):
    """A backend built by the recipe renders beside the built-in ones (its file after theirs, its
    template in the manifest, the others' bytes unchanged), and the law it prints from the one
    Program computes what the independent numpy law (tests/reference_law.py) computes."""
    from hons_codegen.codegen.backends import builtin
    from hons_codegen.codegen.emit import render

    spec = load_spec(spec_path)
    toy = _toy_backend(tmp_path)
    plain = render(spec).files
    files = render(spec, backends=(*builtin(), toy)).files
    names = list(files)
    assert names[-2:] == [f"{spec.name}_toy.py", f"{spec.name}_manifest.json"]
    assert all(files[k] == plain[k] for k in plain if not k.endswith("manifest.json"))
    assert '"toy/law.py.j2"' in files[f"{spec.name}_manifest.json"]
    ns: dict = {}
    exec(compile(files[f"{spec.name}_toy.py"], "toy.py", "exec"), ns)  # noqa: S102 - the text just rendered
    if spec_path == EX1:
        bounds, yd, prm = ex1_bounds, ex1_yd, ex1_params()
    else:
        (bounds, yd), prm = general_fns(spec), spec_params(spec)
    ref = reference(prm, bounds, yd)

    def fuzzy(step, z):
        return fuzzy_norm2(np.array(z), prm.centers[step], prm.spreads[step])

    compared = 0
    for t, x, th in sample(np.random.default_rng(7), 300, float(spec.horizon), bounds):
        want, scale = ref(t, x, th)
        try:
            u, td = ns["law"](t, x, th, fuzzy)
        except (ValueError, ZeroDivisionError, OverflowError):
            continue
        assert rel_close(u, want["u"], 1e-9, scale["u"]), (t, x, th, u, want["u"])
        for a, b, s in zip(td, want["theta_dot"], scale["theta_dot"], strict=True):
            assert rel_close(a, b, 1e-9, s), (t, x, th, a, b)
        compared += 1
    assert compared >= 250


def test_codegen_reads_derive_only_through_the_program():
    """Every import codegen makes of derive (at any depth) is of derive.program, the frozen Program;
    and no module of codegen or derive reads a symbol's role from its name (startswith "L_" / "H_")."""
    import ast

    pkg = ROOT / "hons_codegen"
    seen = set()
    for path in sorted((pkg / "codegen").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            mods = ([node.module] if isinstance(node, ast.ImportFrom) and node.module else
                    [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            for m in mods:
                if m.startswith("hons_codegen.derive"):
                    seen.add(m)
                    assert m == "hons_codegen.derive.program", f"{path.relative_to(ROOT)} imports {m}"
    assert seen == {"hons_codegen.derive.program"}
    for path in [*(pkg / "codegen").rglob("*.py"), *(pkg / "derive").rglob("*.py"), pkg / "verify/checks/mapping.py"]:
        text = path.read_text()
        assert 'startswith("L_")' not in text and 'startswith("H_")' not in text, path


def test_the_program_is_frozen_and_carries_every_role():
    """program_of gives a frozen value; each bound a BoundCheck tests has the role of its side and
    state (read from the spec's pieces here, not from a name), and the states and estimates read by
    the backends are exactly the spec's."""
    from hons_codegen.derive.program import BoundCheck, Role, program_of

    spec = load_spec(GENERAL)
    prog = program_of(spec)
    with pytest.raises(dataclasses.FrozenInstanceError):
        prog.blocks = ()  # type: ignore[misc]
    assert isinstance(prog.blocks, tuple) and isinstance(prog.symbols, tuple)
    hash(prog.plant.rows)
    role = {s.symbol: (s.role, s.index) for s in prog.symbols}
    assert [s.symbol for s in prog.role(Role.STATE)] == [st.symbol for st in spec.states]
    assert len(prog.role(Role.ESTIMATE)) == spec.n
    checks = [s for b in prog.blocks for br in b.branches for s in br.body if isinstance(s, BoundCheck)]
    want = sum(1 for st in spec.states for pc in st.pieces if pc.lower is not None or pc.upper is not None)
    assert len(checks) == want
    for c in checks:
        i = c.state - 1
        for sym, r in ((c.lower, Role.LOWER_BOUND), (c.upper, Role.UPPER_BOUND)):
            if sym is not None:
                assert role[sym] == (r, i), (sym, role[sym])
    sides = {(r, i) for r, i in role.values() if r in (Role.LOWER_BOUND, Role.UPPER_BOUND)}
    assert sides == {(Role.LOWER_BOUND, i) for i, st in enumerate(spec.states) if any(pc.lower is not None
                                                                                     for pc in st.pieces)} | {
        (Role.UPPER_BOUND, i) for i, st in enumerate(spec.states) if any(pc.upper is not None for pc in st.pieces)}

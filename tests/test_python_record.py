"""The Python ``Signals`` record written once at the law's end (codegen/backends/python/record.py)
is the record the C fills store by store: every field, at points inside the constraint set and at
points of every failure, for specs with time pieces, bounds on some pieces only and none."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest
import sympy as sp

from hons_codegen.codegen.backends.python.record import written_at_end
from hons_codegen.codegen.backends.python.statements import PyLang
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.program import Assign, Block, Branch, program_of
from tests.ctools import EXAMPLES, ROOT, build_controller

SPECS = [EXAMPLES / "example1.yaml", EXAMPLES / "example2.yaml", EXAMPLES / "fig7d_switching.yaml",
         ROOT / "tests" / "specs" / "general.yaml"]


def _same(a: float, b: float) -> bool:
    return a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= 1e-12 * max(abs(a), abs(b)))


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_every_field_of_the_record_is_the_c_s(path, tmp_path):
    spec, c, py = build_controller(path, tmp_path)
    names = [f for f, _ in c.signal_fields]
    assert set(names) <= set(vars(py.Signals())), "a field of the C record the Python one lacks"
    rng = random.Random(20261218)
    codes: dict[int, int] = {}
    for _ in range(3000):
        t = rng.uniform(0.0, float(spec.horizon))
        x = [rng.uniform(-1.6, 1.6) for _ in range(spec.n)]
        th = [rng.choice((rng.uniform(0.05, 10.0), rng.uniform(0.05, 10.0), 0.0)) for _ in range(spec.n)]
        rc, sig = c.evaluate(c.state(th), t, x)
        want = c.fields(sig)
        out = py.evaluate(th, t, x)
        assert out.code == rc, (t, x, th)
        assert set(vars(out)) == set(vars(py.Signals())), sorted(vars(out))
        for f in names:  # on a failure too: every field is the safe value in both
            got, exp = getattr(out, f), want[f]
            got, exp = (got, exp) if isinstance(exp, list) else ([got], [exp])
            assert type(got[0]) in (float, int) and len(got) == len(exp), (f, got)
            assert all(_same(a, b) for a, b in zip(got, exp, strict=True)), (f, t, x, th, got, exp)
        codes[rc] = codes.get(rc, 0) + 1
    assert codes.get(py.OK, 0) > 100 and codes.get(py.ERR_CONSTRAINT, 0) > 100 and codes.get(py.ERR_STATE, 0) > 100, codes


def _program(path):
    spec = load_spec(path)
    return spec, program_of(spec)


def _at_end(spec, program) -> dict[str, list[str]]:
    return written_at_end(program, PyLang(program, spec).sym, spec.n, False)


def test_fields_set_on_every_path_are_written_at_the_end():
    spec, program = _program(EXAMPLES / "example1.yaml")
    assert set(_at_end(spec, program)) == {"u", "theta_dot", "xi", "e", "alpha", "omega2", "lower", "upper", "mu_n"}
    spec, program = _program(EXAMPLES / "fig7d_switching.yaml")
    at_end = _at_end(spec, program)
    # x1 has no bounds on its first piece: its bounds are stored where they are checked
    assert "lower" not in at_end and "upper" not in at_end
    assert at_end["xi"][0] == "xi_1"  # the same local in both pieces


def _rebind_last(program, target: sp.Symbol):
    last = program.blocks[-1]
    extra = Assign(target, sp.Integer(0), "a second binding", declare=False)
    blocks = (*program.blocks[:-1], dataclasses.replace(last, after=(*last.after, extra)))
    return dataclasses.replace(program, blocks=blocks)


def test_a_local_bound_again_is_stored_where_it_is_read():
    """If the stored local were written at the end after a second binding, the record would hold
    the later value."""
    spec, program = _program(EXAMPLES / "example1.yaml")
    xi1 = next(st.target for b in program.blocks for st in (*b.body, *(s for br in b.branches for s in br.body))
               if isinstance(st, Assign) and st.output == "xi[0]")
    at_end = _at_end(spec, _rebind_last(program, xi1))
    assert "xi" not in at_end and "e" in at_end


def test_pieces_storing_other_locals_keep_their_stores():
    spec, program = _program(EXAMPLES / "fig7d_switching.yaml")
    k, block = next((k, b) for k, b in enumerate(program.blocks) if len(b.branches) > 1)
    first = block.branches[0]
    other = sp.Symbol("xi_1_other")
    body = tuple(dataclasses.replace(st, target=other) if isinstance(st, Assign) and st.output == "xi[0]" else st
                 for st in first.body)
    branches = (Branch(**{**{f.name: getattr(first, f.name) for f in dataclasses.fields(Branch)}, "body": body}),
                *block.branches[1:])
    blocks = list(program.blocks)
    blocks[k] = Block(**{**{f.name: getattr(block, f.name) for f in dataclasses.fields(Block)}, "branches": branches})
    at_end = _at_end(spec, dataclasses.replace(program, blocks=tuple(blocks)))
    assert "xi" not in at_end and "e" in at_end

"""The name check reserves the ordered program's temporaries by their declared families
(``derive.ordering.TEMPORARIES``) instead of ordering four programs per spec. Shown here: the
ordering makes symbols only through ``_temp``, which refuses an undeclared family; and on every
example, for folded and runtime parameters, with and without caller signals, each symbol of the
ordered programs is of a reserved family (what the check found by ordering them, it still finds)."""

from __future__ import annotations

import ast
import dataclasses as dc
import inspect

import pytest
import sympy as sp

from hons_codegen.derive import ordering
from hons_codegen.derive.derivation import derive
from hons_codegen.derive.inputs import CallerSignals
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.names import _PLACEHOLDER, _symbols_of, family, reserved_families
from tests.ctools import EXAMPLES, ROOT

SPECS = sorted(EXAMPLES.glob("*.yaml")) + sorted((ROOT / "tests" / "specs").glob("*.yaml")) + [
    ROOT / "benchmarks" / "synthetic_n10.yaml"]


def test_the_ordering_makes_symbols_only_through_temp() -> None:
    tree = ast.parse(inspect.getsource(ordering))
    makers = []
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef):
            for call in ast.walk(fn):
                if isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute) and call.func.attr in (
                        "Symbol", "Dummy", "symbols", "numbered_symbols"):
                    makers.append(fn.name)
    assert makers and set(makers) == {"_temp"}, makers


def test_temp_refuses_an_undeclared_family() -> None:
    assert ordering._temp("c3_1") == sp.Symbol("c3_1", real=True)
    with pytest.raises(AssertionError, match="no family"):
        ordering._temp("q1_0")


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_every_symbol_of_every_ordered_program_is_reserved(path) -> None:
    spec = load_spec(path)
    states = tuple(dc.replace(st, name=f"{_PLACEHOLDER}{i}", symbol=sp.Symbol(f"{_PLACEHOLDER}{i}", real=True))
                   for i, st in enumerate(spec.states))
    probe = dc.replace(spec, states=states, plant_f=(), plant_g=(), plant_f_params=(), plant_g_params=(),
                       plant_params={})
    fams = reserved_families(spec)
    every = CallerSignals(reference=True, bounds=tuple(range(spec.n)))
    seen: set[str] = set()
    for runtime in (False, True):
        d = derive(probe, runtime_params=runtime)
        for caller in (None, every):
            for s in _symbols_of(ordering.ordered(d, caller)):
                if s.name != "t" and not s.name.startswith(_PLACEHOLDER):
                    seen.add(family(s.name))
    assert seen, path
    assert seen <= set(fams), sorted(seen - set(fams))
    # the examples do make temporaries (so the families are exercised, not vacuous)
    assert seen & ordering.TEMPORARIES

"""The mapping forms are read from a committed table, not derived in every process; the table is
current (its key is the sources' and sympy's) and equals a fresh sympy derivation, entry by entry."""

from __future__ import annotations

import json

import pytest
import sympy as sp

from hons_codegen.derive.mappings import base, table


def _same(a: sp.Expr, b: sp.Expr) -> bool:
    if a == b:
        return True
    if isinstance(a, sp.Piecewise) or isinstance(b, sp.Piecewise):
        return False  # structural equality only for branches
    return sp.simplify(a - b) == 0


def test_table_is_current_and_complete():
    data = json.loads(table.TABLE.read_text())
    assert data["key"] == table.source_key(), "forms.json is stale: python -m hons_codegen.derive.mappings.table"
    held = set(data["forms"])
    wanted = {table._entry_key(m.name, k, st) for m, k, st in table.entries()}
    assert wanted == held


def test_lookup_needs_no_derivation(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("derived at run time")
    monkeypatch.setattr(base, "fresh_forms", boom)
    base.derive_forms.cache_clear()
    try:
        for m, kind, st in table.entries():
            base.derive_forms(m, kind, st)
    finally:
        base.derive_forms.cache_clear()


def test_stale_key_is_not_read(tmp_path, monkeypatch):
    bad = tmp_path / "forms.json"
    data = json.loads(table.TABLE.read_text())
    data["key"] = "0" * 64
    bad.write_text(json.dumps(data))
    monkeypatch.setattr(table, "TABLE", bad)
    table._table.cache_clear()
    try:
        assert table.lookup("umf", "two-sided") is None
    finally:
        table._table.cache_clear()


@pytest.mark.parametrize("entry", list(table.entries()), ids=lambda e: table._entry_key(e[0].name, e[1], e[2]))
def test_table_equals_fresh_derivation(entry):
    m, kind, st = entry
    fresh = base.fresh_forms(m, kind, st)
    cached = table.lookup(m.name, kind, st)
    assert cached is not None
    assert (fresh.form is None) == (cached.form is None)
    if fresh.form is None:
        assert fresh.why == cached.why
        return
    for nm in ("xi", "mu", "nu"):
        assert _same(getattr(fresh.form, nm), getattr(cached.form, nm)), nm
    assert cached.form.xi.free_symbols == fresh.form.xi.free_symbols  # the same symbols, assumptions included

"""The mean-value bound of ``spec.intervals.prove_positive``: its derivative is taken only when a
cell needs it, and when taken it still tightens the search (fewer cells than the natural bound)."""

from __future__ import annotations

import sympy as sp

from hons_codegen.spec import intervals as I
from hons_codegen.spec.expressions import T


def _counting_diff(monkeypatch) -> list[sp.Expr]:
    calls: list[sp.Expr] = []
    real = sp.diff

    def counted(expr, *args, **kw):
        calls.append(expr)
        return real(expr, *args, **kw)

    monkeypatch.setattr(I.sp, "diff", counted)
    return calls


def test_a_first_cell_proof_takes_no_derivative(monkeypatch) -> None:
    calls = _counting_diff(monkeypatch)
    res = I.prove_positive(sp.sin(T) / 2 + 1 + 2 ** (-T), 0.0, 20.0)  # natural enclosure >= 0.5 on the window
    assert res.status == "proven" and res.cells == 1
    assert calls == []


def test_the_slope_is_taken_once_and_tightens_the_search(monkeypatch) -> None:
    # natural: 3/2 + [-1, 1] - [-1, 1] proves only cells narrower than about 0.75; mean value: f' is
    # cos t - cos(t + 1e-9) in [-2, 2], so 3/2 - w proves cells narrower than 1.5
    f = sp.Rational(3, 2) + sp.sin(T) - sp.sin(T + sp.Rational(1, 10**9))
    calls = _counting_diff(monkeypatch)
    with_mv = I.prove_positive(f, 0.0, 10.0)
    assert len(calls) == 1
    without = I.prove_positive(f, 0.0, 10.0, mean_value=False)
    assert len(calls) == 1
    assert with_mv.status == without.status == "proven"
    assert with_mv.cells < without.cells
    # the proven lower bound is a true one: below the minimum that numpy's sampling of f finds
    import numpy as np

    ts = np.linspace(0.0, 10.0, 100_001)
    sampled = 1.5 + np.sin(ts) - np.sin(ts + 1e-9)
    assert with_mv.lower_bound <= sampled.min()


def test_a_derivative_no_rule_covers_leaves_the_natural_bound(monkeypatch) -> None:
    # the derivative's enclosure refused (as for an f' with a function no rule covers): the search
    # still ends, by the natural bound alone, with the cells the natural bound needs
    f = sp.Rational(3, 2) + sp.sin(T) - sp.sin(T + sp.Rational(1, 10**9))
    natural_only = I.prove_positive(f, 0.0, 10.0, mean_value=False)
    real = I.compile_raising
    asked: list[sp.Expr] = []

    def refuse_the_slope(expr, var):
        asked.append(expr)
        if expr != f:
            raise I.Unsupported("no rule for this derivative")
        return real(expr, var)

    monkeypatch.setattr(I, "compile_raising", refuse_the_slope)
    res = I.prove_positive(f, 0.0, 10.0)
    assert len(asked) == 2 and asked[1] == sp.diff(f, T)  # the slope was asked for, and refused
    assert res.status == "proven"
    assert res.cells == natural_only.cells

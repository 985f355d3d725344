"""`hons-codegen compare` and `mappings` on closed loops: each mapping's loop against an independent
scipy loop of the same law (tests/independent_loop.py), and a loop that converges to the wrong
output where `mappings` said it would."""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

from hons_codegen.analysis.compare_command import compare, run_loop
from hons_codegen.analysis.mappings_command import analyse_spec
from hons_codegen.cli import main
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mappings import with_mapping
from hons_codegen.derive.mappings.questions import NO, YES
from tests import independent_loop
from tests.ctools import EXAMPLES, ROOT

APPLICABLE = ["umf", "nmf21", "nmf25", "nmf28", "nmf31"]


@pytest.fixture(scope="module")
def example1():
    spec = load_spec(EXAMPLES / "example1.yaml")
    rows, trs = compare(spec, [*APPLICABLE, "identity"])
    return spec, rows, trs


def test_compare_rows(example1):
    _spec, rows, trs = example1
    assert set(trs) == set(APPLICABLE)
    assert rows["identity"]["applicable"] is False and "no barrier" in rows["identity"]["why"]
    for name in APPLICABLE:
        r = rows[name]
        assert r["applicable"] and r["status"] == "completed" and r["violations"] == 0
        assert {"error_max", "error_rms", "max_abs_u", "settling_time"} <= set(r)


@pytest.mark.parametrize("name", APPLICABLE)
def test_compare_loop_equals_an_independent_scipy_loop(example1, name):
    spec, _rows, trs = example1
    tr = trs[name]
    sol = independent_loop.run(with_mapping(spec, name), tr.t)
    assert sol.status == 0 and sol.t.size == tr.t.size
    e_compare = tr.col("x1") - independent_loop.reference_on(spec, tr.t)
    e_scipy = sol.y[0] - independent_loop.reference_on(spec, sol.t)
    assert np.max(np.abs(e_compare - e_scipy)) < 1e-3


def test_wrong_output_flagged_then_reached():
    """(21) in case 5 is not monotone: `mappings` finds mu = 0 at sqrt(L H) and the other x with
    xi(x) = alpha_0; the loop goes there (e_1 -> 0 while y - y_d does not)."""
    spec = load_spec(ROOT / "tests" / "specs" / "wrong_output.yaml")
    res = analyse_spec(spec, ["nmf21"])["nmf21"]["x1"]
    a = res["pieces"][0]
    assert res["verdict"] == NO and a["mu_vanishes"]["verdict"] == YES and a["monotone"]["verdict"] == NO
    assert a["mu_vanishes"]["where"][0]["x"] == pytest.approx(0.6, abs=1e-6)
    assert a["other_preimage"]["verdict"] == YES
    tr = run_loop(spec, "casadi")  # the spec's own choice: (21) on x_1, (14) on x_2
    assert tr.status == "completed"
    t, x1, e1 = tr.t, tr.col("x1"), tr.col("e_1")
    yd = independent_loop.reference_on(spec, t)
    late = t >= 10
    assert np.max(np.abs(e1[late])) < 0.1  # the law's error is small ...
    assert np.min(np.abs(x1[late] - yd[late])) > 0.4  # ... but y is far from y_d
    # at the end, y sits at the other preimage of alpha_0: x/((x - L)(H - x)) = xi(y_d), x != y_d
    y, c = float(yd[-1]), float(yd[-1]) / ((float(yd[-1]) - 0.2) * (1.8 - float(yd[-1])))
    roots = [float(r) for r in sp.Poly(c * sp.Symbol("x") ** 2 - (2 * c - 1) * sp.Symbol("x") + 0.36 * c).nroots()]
    other = max(roots, key=lambda r: abs(r - y))
    assert 0.6 < x1[-1] and abs(x1[-1] - other) < 0.1  # on the other branch of xi, near its preimage
    assert a["other_preimage"]["where"][0]["x"] > 0.6  # the branch `mappings` named


def test_compare_and_mappings_commands(tmp_path, capsys):
    js, plots = tmp_path / "c.json", tmp_path / "png"
    assert main(["compare", str(EXAMPLES / "example1.yaml"), "--mappings", "umf,nmf21,identity", "--json", str(js),
                 "--plots", str(plots), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "inside this paper's law" in out and "identity" in out
    doc = json.loads(js.read_text())
    assert set(doc["mappings"]) == {"umf", "nmf21", "identity"} and "not a comparison" in doc["scope"]
    assert doc["mappings"]["nmf21"]["error_max"] < doc["mappings"]["umf"]["error_max"]
    assert sorted(p.name for p in plots.iterdir()) == ["example1_compare_error.png", "example1_compare_tracking.png"]
    mj = tmp_path / "m.json"
    assert main(["mappings", str(ROOT / "tests" / "specs" / "wrong_output.yaml"), "--mappings", "nmf21,umf",
                 "--json", str(mj)]) == 0
    out = capsys.readouterr().out
    assert "nmf21" in out and "mu = 0 at t" in out
    m = json.loads(mj.read_text())
    assert m["mappings"]["umf"]["x1"]["verdict"] == YES and m["mappings"]["nmf21"]["x1"]["verdict"] == NO
    assert main(["compare", str(EXAMPLES / "example1.yaml"), "--mappings", "nmf99"]) == 2

"""`mappings` advises, `compare` runs what `mappings` does not refuse: one set of verdicts
(analysis/verdicts.py). The 0 < L_1 < H_1 spec of tests/specs/positive_band.yaml: (21)'s mu
vanishes at x = sqrt(L H) inside x_1's band, which this test computes itself."""

from __future__ import annotations

import json
import math

import pytest

from hons_codegen.cli import main
from tests.ctools import ROOT

BAND = ROOT / "tests" / "specs" / "positive_band.yaml"


@pytest.fixture(scope="module")
def compare_doc(tmp_path_factory):
    js = tmp_path_factory.mktemp("cmp") / "c.json"
    assert main(["compare", str(BAND), "--mappings", "umf,nmf21", "--json", str(js), "--quiet"]) == 0
    return json.loads(js.read_text())


def test_compare_refuses_what_mappings_refuses(compare_doc):
    m = compare_doc["mappings"]
    assert m["nmf21"]["applicable"] is False and "status" not in m["nmf21"]  # not run
    root = math.sqrt(0.5 * 1.6)  # mu of (21) = (x^2 - L H)/(...) is 0 here, inside (0.5, 1.6)
    assert "mu = 0" in m["nmf21"]["why"] and f"{root:.4f}" in m["nmf21"]["why"]
    assert m["umf"]["applicable"] is True and m["umf"]["status"] == "completed"


def test_force_runs_a_refused_mapping_and_keeps_it_marked(tmp_path):
    js = tmp_path / "f.json"
    assert main(["compare", str(BAND), "--mappings", "nmf21", "--force", "--json", str(js), "--quiet"]) == 0
    row = json.loads(js.read_text())["mappings"]["nmf21"]
    assert row["applicable"] is False and row["forced"] is True and "status" in row


def test_mappings_advises_per_state_and_for_the_spec(tmp_path, capsys):
    js = tmp_path / "m.json"
    assert main(["mappings", str(BAND), "--mappings", "umf,nmf21", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    doc = json.loads(js.read_text())
    adv = {a["state"]: a for a in doc["advice"]["states"]}
    assert adv["x1"]["use"] == "umf" and "nmf21" in adv["x1"]["fails"]
    assert adv["x2"]["constrained"] is False and "unconstrained" in adv["x2"]["why"]
    assert doc["advice"]["spec"]["use"] == "umf"
    assert "x1  use umf:" in out and "spec  use umf:" in out
    # the unconstrained state is no row of any mapping's evidence, and the case table is behind --cases
    evidence = out.split("the evidence")[1]
    assert not any(line.split()[1:2] == ["x2"] for line in evidence.splitlines() if line.strip())
    assert doc["cases"] is None and "cases 1-6" not in out


def test_an_unconstrained_state_does_not_refuse_a_mapping(tmp_path):
    """(31) has no form without bounds; on a spec whose x_2 is free, it is judged on x_1 alone, and
    `mappings` and `compare` agree that it applies (L_1 < 0 < H_1, its constants L_bar = H_under = 0)."""
    text = BAND.read_text().replace("lower: 0.5", "lower: -1").replace("upper: 1.6", "upper: 2.5")
    spec = tmp_path / "wide.yaml"
    spec.write_text(text)
    mj, cj = tmp_path / "m.json", tmp_path / "c.json"
    assert main(["mappings", str(spec), "--mappings", "nmf31", "--json", str(mj)]) == 0
    m = json.loads(mj.read_text())
    assert m["mappings"]["nmf31"]["x1"]["verdict"] == "yes"
    assert main(["compare", str(spec), "--mappings", "nmf31", "--json", str(cj), "--quiet"]) == 0
    row = json.loads(cj.read_text())["mappings"]["nmf31"]
    assert row["applicable"] is True and row["status"] == "completed", row

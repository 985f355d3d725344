"""`hons-codegen verify`: the examples, exit codes, the JSON and JUnit reports, and the
fixed-time numbers against independent computations."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import sympy as sp
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from hons_codegen.cli import main
from hons_codegen.derive.derivation import derive
from hons_codegen.derive.fixedtime import least_settling_time, lemma1_T, residual_set, settling_bound
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.cbuild import find_cc
from hons_codegen.verify.registry import CONSTRAINTS, ERRATUM, FAIL, HOLDS_ON, NOT_RUN, PASS, SETTLING, all_checks
from hons_codegen.verify.runner import build_report

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml")) + [ROOT / "tests" / "specs" / "general.yaml"]
REJECTED = sorted((ROOT / "examples" / "rejected").glob("*.yaml"))
EX1 = ROOT / "examples" / "example1.yaml"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_passes_verify(path):
    """Nothing fails; the one step that holds only on a bounded set is (68), reported as such."""
    rep = build_report(load_spec(path))
    failed = [(r.name, r.detail) for r in rep.results if r.status == FAIL]
    assert not failed
    assert {r.id for r in rep.results if r.status == HOLDS_ON} == {"thm.68"}
    not_run = {r.id for r in rep.results if r.status == NOT_RUN}
    assert not_run == (set() if find_cc() else {"impl.c-law"})
    assert rep.exit_code == 0
    assert rep.verdict(CONSTRAINTS)["state"] == "holds"
    assert rep.verdict(SETTLING)["state"] == "holds only on stated sets"


@pytest.mark.parametrize("path", REJECTED, ids=lambda p: p.stem)
def test_rejected_examples_are_bad_input(path, capsys):
    assert main(["verify", str(path)]) == 2
    assert "y_d reaches the lower bound" in capsys.readouterr().err


def test_cli_exit_codes_json_and_junit(tmp_path, capsys):
    js, ju = tmp_path / "r.json", tmp_path / "out" / "r.xml"
    assert main(["verify", str(EX1), "--json", str(js), "--junit", str(ju)]) == 0
    out = capsys.readouterr().out
    assert "WARN  thm.68" in out and "guarantee 'boundedness" in out and "Aldana-Lopez" in out
    data = json.loads(js.read_text())
    assert data["exit_code"] == 0 and data["summary"][HOLDS_ON] == 1 and data["summary"][FAIL] == 0
    ids = {c["id"] for c in data["checks"]}
    assert {c.id for c in all_checks()} <= ids
    for c in data["checks"]:
        assert c["guarantee"] in ("constraints", "settling", "paper")
        assert c["status"] in (PASS, FAIL, HOLDS_ON, NOT_RUN, ERRATUM)
        assert c["eq"] and c["method"] and c["method_kind"]
    thm68 = next(c for c in data["checks"] if c["id"] == "thm.68")
    assert thm68["holds_on"] and "bounded set" in thm68["holds_on"]
    ft = data["fixed_time"]
    assert ft["T_least_aldana_lopez_2019"] < ft["T_paper_76"]
    assert {"id": "thm.68", "status": HOLDS_ON} in ft["depends_on"]
    root = ET.parse(ju).getroot()
    assert root.tag == "testsuites"
    cases = root.findall(".//testcase")
    assert len(cases) == len(data["checks"]) == int(root.get("tests"))
    assert int(root.get("failures")) == 0 == len(root.findall(".//failure"))
    assert int(root.get("skipped")) == data["summary"][NOT_RUN]
    warn = next(tc for tc in cases if tc.get("name") == "thm.68[r2 = 3]")
    assert "WARNING" in warn.find("system-out").text


def test_strict_turns_the_warning_into_a_failure(tmp_path):
    ju = tmp_path / "r.xml"
    assert main(["verify", str(EX1), "--strict", "--junit", str(ju)]) == 1
    root = ET.parse(ju).getroot()
    fails = root.findall(".//failure")
    assert [f.get("type") for f in fails] == [HOLDS_ON] and int(root.get("failures")) == 1
    suite = next(s for s in root.findall("testsuite") if "settling" in s.get("name"))
    assert suite.get("failures") == "1"


def test_unwritable_report_is_bad_input(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["verify", str(EX1), "--json", str(blocker / "r.json")]) == 2
    assert "--json" in capsys.readouterr().err


def test_missing_spec_is_bad_input(tmp_path):
    assert main(["verify", str(tmp_path / "nope.yaml")]) == 2


# ---------------------------------------------------------------- fixed time, independently

@pytest.mark.parametrize("a,b,r1,r2", [(0.35, 0.004, "1/2", "3"), (2.0, 5.0, "1/3", "5/3"), (1.0, 1.0, "9/10", "11/10")])
def test_least_settling_time_is_the_integral(a, b, r1, r2):
    R1, R2 = sp.Rational(r1), sp.Rational(r2)
    f = lambda v: 1.0 / (a * v ** float(R1) + b * v ** float(R2))  # noqa: E731
    integral = quad(f, 0, 1, limit=200)[0] + quad(f, 1, math.inf, limit=200)[0]
    assert float(least_settling_time(a, b, R1, R2)) == pytest.approx(integral, rel=1e-7)
    assert float(lemma1_T(a, b, R1, R2)) >= integral


def test_example1_fixed_time_numbers():
    spec = load_spec(EX1)
    sb = settling_bound(spec)
    # lambda1 = min((15*2/pi)^(1/2), (1/2)^(1/2)) with pi = 1/4; lambda2 = min(5*2^3/2^2, (1/2)^3/2^2)/2^2
    assert float(sb.lambda1) == pytest.approx(math.sqrt(0.5))
    assert float(sb.lambda2) == pytest.approx((0.5**3 / 4) / 4)
    assert float(sb.T) == pytest.approx(1 / (math.sqrt(0.5) * 0.5 * 0.5) + 1 / ((0.5**3 / 16) * 0.5 * 2))
    rs = residual_set(spec, sb)
    zero = {s: 0 for s in (*rs.eps_bar, *rs.Theta, rs.c68)}
    delta = float(sb.delta_known)
    want = min((delta / (0.5 * float(sb.lambda1))) ** 2, (delta / (0.5 * float(sb.lambda2))) ** (1 / 3))
    assert float(rs.V_bound.subs(zero)) == pytest.approx(want)
    assert float(rs.e_bound[0].subs(zero)) == pytest.approx((2 * want) ** 0.5)


def test_example1_young_constant_by_optimisation():
    """phi_1 of the law makes max_s (Psi s^(P-1) - phi s^(p+1)) = delta, found by a 1-D optimiser."""
    spec = load_spec(EX1)
    d = derive(spec)
    q = {it.name: it for it in d.steps[0].items if hasattr(it, "expr")}
    for psi in (0.3, 2.0, 40.0):
        phi = float(q["phi_1"].expr.subs(q["Psi_1"].symbol, psi))
        res = minimize_scalar(lambda s, psi=psi, phi=phi: -(psi * s - phi * s**4), bounds=(0, 10), method="bounded",
                              options={"xatol": 1e-12})
        assert -res.fun == pytest.approx(float(spec.delta[0]), rel=1e-9)


def test_printed_68_is_false_numerically():
    r2 = 3.0
    c = (1 - r2) * r2 ** (r2 / (1 - r2))
    assert any(x**r2 > x + c for x in (0.0, 0.1, 2.0, 10.0))
    assert all(x**r2 >= x + c - 1e-15 for x in [i / 1000 for i in range(5000)])  # reversed everywhere


def test_ci_workflow_runs_the_documented_command():
    import yaml

    wf = yaml.safe_load((ROOT / "docs" / "ci" / "verify-workflow.yml").read_text())
    runs = " ".join(step.get("run", "") for step in wf["jobs"]["verify"]["steps"])
    assert 'hons-codegen verify "$SPEC" --junit report.xml --json report.json' in runs
    assert "--strict" not in runs.replace("# run:", "#"), "the ready workflow must pass on a good spec"
    assert any(step.get("if") == "always()" for step in wf["jobs"]["verify"]["steps"])


def test_ci_workflow_command_passes_on_example1(tmp_path):
    """The workflow's command, run as written on a spec that verifies, exits 0 and writes both reports."""
    import shlex

    import yaml

    from hons_codegen.cli import main

    wf = yaml.safe_load((ROOT / "docs" / "ci" / "verify-workflow.yml").read_text())
    line = next(ln.strip() for step in wf["jobs"]["verify"]["steps"] for ln in step.get("run", "").splitlines()
                if ln.strip().startswith("hons-codegen verify"))
    argv = shlex.split(line.replace('"$SPEC"', str(ROOT / "examples" / "example1.yaml"))
                       .replace("report.xml", str(tmp_path / "report.xml"))
                       .replace("report.json", str(tmp_path / "report.json")))[1:]
    assert main(argv) == 0
    assert (tmp_path / "report.xml").is_file() and (tmp_path / "report.json").is_file()

"""The Python API (hons_codegen.api, docs/api.md): the acceptance script of the issue, each result
compared with an independent computation or with what the CLI produces for the same input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import hons_codegen as hc
from hons_codegen.cli import main
from tests.ctools import EXAMPLES, ROOT
from tests.reference_law import ex1_bounds, ex1_params, ex1_yd, fuzzy_norm2, law, umf

EX1 = EXAMPLES / "example1.yaml"


@pytest.fixture(scope="module")
def design():
    return hc.load(EX1)


def test_load_and_repr(design):
    assert isinstance(design, hc.Design) and design.spec.name == "example1"
    assert "example1" in repr(design) and "x1 (two-sided)" in repr(design)


def test_derivation_closed_forms_match_the_reference_law(design):
    d = design.derivation
    t0, x0 = 1.3, [0.12, -0.3]
    at = {d.t: t0, d.x[0]: x0[0], d.x[1]: x0[1]}
    (lo1, hi1), (lo2, hi2) = ex1_bounds(t0)
    prm = ex1_params()
    for i, (lo, hi) in enumerate(((lo1, hi1), (lo2, hi2))):
        xi_ref, mu_ref = umf(x0[i], lo, hi, prm.lbar[i], prm.hund[i])
        assert float(d.xi[i].subs(at)) == pytest.approx(xi_ref, rel=1e-12)
        assert float(d.mu[i].subs(at)) == pytest.approx(mu_ref, rel=1e-12)
        # nu (34) is d xi / dt at fixed x: the central difference of the reference mapping
        h = 1e-6
        (lp, hp), (lm, hm) = ex1_bounds(t0 + h)[i], ex1_bounds(t0 - h)[i]
        fd = (umf(x0[i], lp, hp, prm.lbar[i], prm.hund[i])[0] - umf(x0[i], lm, hm, prm.lbar[i], prm.hund[i])[0]) / (2 * h)
        assert float(d.nu[i].subs(at)) == pytest.approx(fd, rel=1e-6, abs=1e-8)
    # u and theta_dot with the fuzzy norms of the reference (the only symbols the closed forms keep)
    theta = [3.0, 4.0]
    u_ref, td_ref = law(prm, t0, x0, theta, ex1_yd(t0), ex1_bounds(t0))
    xi = [umf(x0[i], *ex1_bounds(t0)[i], prm.lbar[i], prm.hund[i])[0] for i in range(2)]
    yd = ex1_yd(t0)
    a1 = float(d.alpha[1].subs({**at, d.theta[0]: theta[0], d.omega2[0]: fuzzy_norm2(
        np.array([x0[0], xi[0], yd[0], theta[0]]), prm.centers[0], prm.spreads[0])}))
    om = [fuzzy_norm2(np.array([x0[0], xi[0], yd[0], theta[0]]), prm.centers[0], prm.spreads[0]),
          fuzzy_norm2(np.array([x0[0], x0[1], xi[1], yd[0], yd[1], theta[1]]), prm.centers[1], prm.spreads[1])]
    full = {**at, d.theta[0]: theta[0], d.theta[1]: theta[1], d.omega2[0]: om[0], d.omega2[1]: om[1]}
    assert float(d.u.subs(full)) == pytest.approx(u_ref, rel=1e-9)
    for i in range(2):
        assert float(d.theta_dot[i].subs(full)) == pytest.approx(td_ref[i], rel=1e-9)
    assert math.isfinite(a1) and d.u.free_symbols <= {d.t, *d.x, *d.theta, *d.omega2}
    assert "xi[i]" in repr(d)


def test_generate_writes_the_same_bytes_as_the_cli(design, tmp_path):
    written = design.generate(tmp_path / "api")
    assert main(["generate", str(EX1), "-o", str(tmp_path / "cli")]) == 0
    names = sorted(p.name for p in written)
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in names:
        assert (tmp_path / "api" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    golden = ROOT / "generated" / "example1" / "example1_controller.c"
    assert (tmp_path / "api" / "example1_controller.c").read_bytes() == golden.read_bytes()


def test_controller_is_the_generated_python_law(design):
    ctl = design.controller()
    prm = ex1_params()
    for t, x in ((0.0, [0.1, -0.1]), (2.5, [0.3, 0.2]), (7.0, [-0.2, 0.4])):
        u, theta_dot = ctl.control(t, x)
        u_ref, td_ref = law(prm, t, x, [3.0, 4.0], ex1_yd(t), ex1_bounds(t))
        assert u == pytest.approx(u_ref, rel=1e-9)
        assert list(theta_dot) == pytest.approx(td_ref, rel=1e-9)
    sig = ctl.signals(0.0, [0.1, -0.1])
    text = repr(sig)
    assert text.startswith("Signals(code=0, u=") and "xi=[" in text and "-0," not in text


def _bad_spec(tmp_path):
    text = EX1.read_text().replace("lambda1: 15", "lamda1: 15").replace("x0: [0.1, -0.1]", "x0: [0.1, 9]")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


def test_spec_error_problems_carry_the_cli_lines(tmp_path, capsys):
    path = _bad_spec(tmp_path)
    with pytest.raises(hc.SpecError) as info:
        hc.load(path)
    problems = info.value.problems
    assert problems and all(p.file == str(path) and p.message for p in problems)
    assert any(p.line is not None and "lamda1" in (p.field + p.message) for p in problems)
    assert main(["generate", str(path), "-o", str(tmp_path / "out")]) == 2
    cli = [ln.removeprefix("error: ") for ln in capsys.readouterr().err.splitlines() if ln.startswith("error: ")]
    assert cli == [str(p) for p in problems]
    # the line numbers are those of the file: the typo's line holds the typo
    lines = path.read_text().splitlines()
    typo = next(p for p in problems if "lamda1" in (p.field + p.message))
    assert "lamda1" in lines[typo.line - 1]
    assert not (tmp_path / "out").exists()


def test_bad_arguments_are_spec_errors(design, tmp_path):
    with pytest.raises(hc.SpecError) as info:
        design.simulate(mode="bogus")
    assert "bogus" in str(info.value.problems[0])
    with pytest.raises(hc.SpecError) as info:
        design.simulate(dt=1e-3)  # a sample period needs the sampled mode
    assert info.value.problems[0].field == "--dt"
    with pytest.raises(hc.SpecError):
        design.generate("")


def test_sampled_simulation_arrays_and_report(tmp_path):
    run = hc.load(EXAMPLES / "example1_sampled.yaml").simulate(mode="sampled", dt=1e-3)
    n = run.t.size
    assert run.x.shape == (n, 2) and run.u.shape == (n,) and run.theta.shape == (n, 2)
    assert run.report["mode"] == "sampled" and run.report["integrator"]["dt"] == 1e-3
    # the report's tracking error, recomputed here from the arrays and y_d = 0.5 sin t
    after = run.report["tracking_error"]["after"]
    late = run.t >= after
    err = np.max(np.abs(run.x[late, 0] - 0.5 * np.sin(run.t[late])))
    assert err == pytest.approx(run.report["tracking_error"]["max"], rel=1e-9)
    assert np.max(np.abs(run.u)) == pytest.approx(run.report["max_abs_u"], rel=1e-12)
    js = tmp_path / "cli.json"
    assert main(["simulate", str(EXAMPLES / "example1_sampled.yaml"), "--mode", "sampled", "--dt", "1e-3",
                 "--json", str(js), "--quiet"]) in (0, 1)
    cli = json.loads(js.read_text())
    api = json.loads(run.to_json())
    for key in ("status", "tracking_error", "violations", "max_abs_u", "passed", "expectations"):
        assert api[key] == cli[key], key
    assert "SimulationRun" in repr(run) and "<table>" in run._repr_html_()
    fig = run.plot()
    assert len(fig.axes) >= 3
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_robust_through_the_api(tmp_path):
    d = hc.load(EXAMPLES / "deploy" / "example1.yaml")
    rob = d.robust(cases=50, workers=0)
    js = tmp_path / "r.json"
    main(["robust", str(EXAMPLES / "deploy" / "example1.yaml"), "--cases", "50", "--workers", "0", "--json", str(js),
          "--quiet"])
    cli = json.loads(js.read_text())
    assert rob.cases == 50 and rob.violating_cases == cli["violating_cases"]
    assert rob.error_max == cli["error_max"] and rob.worst_case["index"] == cli["worst_case"]["index"]
    assert json.loads(rob.to_json())["cases"] == 50 and "violating_cases" in rob._repr_html_()
    assert "violating cases" in rob.text  # what the CLI prints


def test_html_is_escaped():
    from hons_codegen.api.reports import html_table

    page = html_table(["a"], [["<script>alert(1)</script>"]], "<b>")
    assert "<script>" not in page and "&lt;script&gt;" in page and "<b>" not in page


def test_verify_through_the_api_is_the_cli_report(design, tmp_path, capsys):
    report = design.verify()
    js = tmp_path / "v.json"
    code = main(["verify", str(EX1), "-v", "--json", str(js), "--quiet"])
    printed = capsys.readouterr().out
    cli = json.loads(js.read_text())
    assert report.exit_code == code == cli["exit_code"]
    api = json.loads(report.to_json())
    assert [c["name"] for c in api["checks"]] == [c["name"] for c in cli["checks"]]
    assert [c["status"] for c in api["checks"]] == [c["status"] for c in cli["checks"]]
    assert all(hasattr(r, a) for r in report.results for a in ("id", "status", "method", "detail"))
    page = report._repr_html_()
    assert page.count("<tr>") == len(report.results) + 1
    # verify -v prints every result in full: each detail's words all appear, none is cut with "..."
    flat = " ".join(printed.split())
    for c in cli["checks"]:
        assert " ".join(c["detail"].split()) in flat, c["name"]


def test_tune_through_the_api(tmp_path):
    """A tiny search: the wrapper passes the options by their CLI names and returns the CLI's report."""
    out = tmp_path / "tuned.yaml"
    rep = hc.load(EXAMPLES / "deploy" / "example1.yaml").tune(out, cases=2, budget=2, validate=0, workers=0)
    assert rep.exit_code == 0 and rep.budget == 2 and rep.cases == 2
    tuned = hc.load(out)  # the written spec loads: a design, not a report of one
    assert tuned.spec.name == "example1" and f"wrote {out}" in rep.text
    with pytest.raises(hc.SpecError):
        hc.load(EXAMPLES / "example1.yaml").tune(tmp_path / "x.yaml")  # no deployment section: refused

"""`hons-codegen simulate`: every example meets its expectations; failures are found and located.

The numbers the report gives are checked against computations that do not go through the
report: the trajectory CSV against the reference and bounds evaluated by sympy, the stop time of
a diverging loop against the analytic escape time, the boundary exit of a sampled loop against
scipy integrating the plant with the held u, the viability answer against brentq on row 1.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from hons_codegen.cli import main
from hons_codegen.derive.load import load_spec
from hons_codegen.spec.expressions import T
from tests.ctools import EXAMPLES, ROOT

SPECS = sorted(EXAMPLES.glob("*.yaml"))
REQUIRED = {"violations", "tracking_error", "settling_time", "bound_T", "max_abs_u", "theta_final", "wall_s",
            "integrator", "viability", "expectations", "status"}


def simulate(tmp_path: Path, spec: Path | str, *extra: str) -> tuple[int, dict | None, str]:
    out = tmp_path / f"{Path(spec).stem}.json"
    rc = main(["simulate", str(spec), "--json", str(out), "--quiet", *extra])
    doc = json.loads(out.read_text()) if out.exists() else None
    return rc, doc, str(out)


def variant(tmp_path: Path, src: Path, name: str, edit) -> Path:
    """A copy of an example with its text edited (a test spec, never an example file)."""
    text = edit((src).read_text())
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def strip_simulation(text: str) -> str:
    return text[: text.index("\nsimulation:")] + "\n" if "\nsimulation:" in text else text


def fn(expr: sp.Expr):
    return sp.lambdify(T, expr, "numpy")


# ---------------------------------------------------------------- every example


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_example_meets_its_expectations(spec_path, tmp_path):
    rel = spec_path.relative_to(ROOT)
    csv_path = tmp_path / "traj.csv"
    rc, doc, _ = simulate(tmp_path, rel, "--csv", str(csv_path))
    assert doc is not None and REQUIRED <= set(doc)
    failed = [e for e in doc["expectations"] if e["passed"] is False]
    assert rc == 0 and not failed, failed
    assert {"max", "rms", "after"} <= set(doc["tracking_error"])
    spec = load_spec(rel)
    assert set(doc["violations"]) == {s.name for s in spec.states}
    assert all({"count", "min_margin"} <= set(v) for v in doc["violations"].values())

    # the report's numbers, recomputed from the CSV with sympy's own reference and bounds
    with csv_path.open() as fh:
        rows = list(csv.reader(fh))
    cols = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    t = data[:, 0]
    x1 = data[:, cols.index(spec.states[0].name)]
    yd = np.broadcast_to(fn(spec.reference)(t), t.shape)
    np.testing.assert_allclose(data[:, cols.index("y_d")], yd, rtol=0, atol=1e-12)
    after = doc["tracking_error"]["after"]
    sel = t >= after - 1e-12
    if doc["status"] == "completed":
        assert doc["tracking_error"]["max"] == pytest.approx(np.max(np.abs(x1 - yd)[sel]), rel=1e-9)
        assert doc["tracking_error"]["rms"] == pytest.approx(math.sqrt(np.mean((x1 - yd)[sel] ** 2)), rel=1e-9)
        assert abs(t[-1] - float(spec.simulation.horizon)) < 1e-9
    for st in spec.states:
        xi = data[:, cols.index(st.name)]
        worst = math.inf
        for pc in st.pieces:
            mask = np.ones(t.size, bool)
            if pc.start is not None:
                mask &= t > float(pc.start)
            if pc.end is not None:
                mask &= t <= float(pc.end)
            if not mask.any():
                continue
            if pc.lower is not None:
                worst = min(worst, np.min(xi[mask] - np.broadcast_to(fn(pc.lower)(t[mask]), t[mask].shape)))
            if pc.upper is not None:
                worst = min(worst, np.min(np.broadcast_to(fn(pc.upper)(t[mask]), t[mask].shape) - xi[mask]))
        reported = doc["violations"][st.name]["min_margin"]
        if math.isfinite(worst):
            assert reported == pytest.approx(worst, rel=1e-6, abs=1e-9)
        assert (doc["violations"][st.name]["count"] > 0) == (worst <= 0)


def test_json_report_keys_and_bound(tmp_path):
    rc, doc, _ = simulate(tmp_path, "examples/example1.yaml")
    assert rc == 0
    from hons_codegen.derive.fixedtime import settling_bound

    assert doc["bound_T"] == pytest.approx(float(settling_bound(load_spec("examples/example1.yaml")).T))
    assert doc["integrator"]["engine"] == "casadi-cvodes" and doc["integrator"]["nsteps"] > 100
    assert len(doc["theta_final"]) == 2 and all(v > 0 for v in doc["theta_final"])
    assert doc["max_abs_u"] == pytest.approx(58.41, abs=0.05)  # u(0) of the law, see example1.yaml
    assert doc["wall_s"] < 5


# ---------------------------------------------------------------- failures are found and located


def test_diverging_loop_is_reported_with_time_and_state(tmp_path):
    """Example 2 as printed: x1' = x1^3 has no input; from 0.75 it reaches |x1| = 10 at
    t = (1/0.75^2 - 1/10^2)/2 exactly. With divergence: 10 both engines must stop there."""
    src = EXAMPLES / "example2_printed.yaml"
    path = variant(tmp_path, src, "diverges", lambda s: strip_simulation(s) + "simulation:\n  divergence: 10\n")
    t_star = (1 / 0.75**2 - 1 / 10**2) / 2
    for engine in ("casadi", "c"):
        rc, doc, _ = simulate(tmp_path, path, "--engine", engine)
        assert rc == 1, engine
        assert doc["status"] == "divergence", (engine, doc["status"], doc["stop"])
        assert doc["stop"]["state"] == "x1"
        assert doc["stop"]["t"] == pytest.approx(t_star, abs=2e-4), engine
        assert [e for e in doc["expectations"] if e["name"] == "outcome"][0]["passed"] is False


def test_sampled_boundary_exit_time_matches_scipy(tmp_path):
    """Example 1 sampled at 1 ms: the first u (held) carries x2 out of its set within microseconds.
    Independent: the generated Python controller's first u, scipy RK45 with an event on L_2."""
    from tests.ctools import build_controller

    rc, doc, _ = simulate(tmp_path, "examples/example1.yaml", "--mode", "sampled", "--dt", "0.001")
    assert rc == 1 and doc["status"] == "boundary_exit"
    assert doc["stop"]["state"] == "x2"
    assert doc["violations"]["x2"]["count"] >= 1 and doc["violations"]["x2"]["min_margin"] < 0
    spec, _c, py = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    u0, _ = py.Controller().control(0.0, [0.1, -0.1])

    def rhs(t, x):
        return [math.sin(x[0]) * math.exp(-0.5 * x[1]) + (1 + x[0] ** 2) * x[1] ** 3,
                x[0] * x[1] ** 2 + (3 - math.cos(x[0]) * math.cos(x[1])) * u0**3]

    def leave(t, x):
        return x[1] - (-1 - 0.2 * math.sin(t + 5))

    leave.terminal = True
    sol = solve_ivp(rhs, (0, 1e-3), [0.1, -0.1], events=leave, rtol=1e-10, atol=1e-12, max_step=1e-8)
    t_cross = sol.t_events[0][0]
    # the C loop checks the bounds at the end of each accepted integrator step
    assert t_cross <= doc["stop"]["t"] <= t_cross * 1.5, (t_cross, doc["stop"]["t"])


def test_continuous_boundary_exit_of_the_printed_case6_setup(tmp_path):
    """Figs 5-6 as printed: x_2 must go below L_2 on [4.64, 6.44] s; the loop stops there."""
    path = variant(tmp_path, EXAMPLES / "fig5_case6_printed.yaml", "case6", strip_simulation)
    rc, doc, _ = simulate(tmp_path, path)
    assert rc == 1
    assert doc["status"] == "boundary_exit" and doc["stop"]["state"] == "x2"
    assert 4.64 <= doc["stop"]["t"] <= 6.44
    assert doc["stop"]["value"] == pytest.approx(doc["stop"]["lower"], abs=1e-4)
    assert doc["viability"]["viable"] is False


def test_missed_expectation_exits_1(tmp_path):
    path = variant(tmp_path, EXAMPLES / "example1.yaml", "tight",
                   lambda s: s.replace("error_max: 0.06", "error_max: 0.01"))
    rc, doc, _ = simulate(tmp_path, path)
    assert rc == 1
    bad = [e for e in doc["expectations"] if e["passed"] is False]
    assert [e["name"] for e in bad] == ["tracking_error.max (t >= 2)"]
    assert bad[0]["measured"] > 0.04


def test_short_horizon_skips_late_expectations(tmp_path):
    rc, doc, _ = simulate(tmp_path, "examples/example1.yaml", "--horizon", "1.5")
    assert rc == 0
    skipped = {e["name"] for e in doc["expectations"] if e["passed"] is None}
    assert "tracking_error.max (t >= 2)" in skipped


# ---------------------------------------------------------------- viability of the reference


def test_viability_example1_against_brentq(tmp_path):
    """Row 1 of (79) along y_d: sin(y_d) e^(-x2/2) + (1 + y_d^2) x2^3 = y_d'. At t = 0, x2 = 0.5^(1/3)."""
    rc, doc, _ = simulate(tmp_path, "examples/example1.yaml")
    v = doc["viability"]
    assert v["first_violation"]["t"] == 0.0 and v["first_violation"]["state"] == "x2"
    assert v["first_violation"]["needed"] == pytest.approx(0.5 ** (1 / 3), rel=1e-9)

    def needed(t):  # the root next to the previous one, by brentq on a bracket around the upper branch
        yd, dyd = 0.5 * math.sin(t), 0.5 * math.cos(t)
        return brentq(lambda w: math.sin(yd) * math.exp(-0.5 * w) + (1 + yd**2) * w**3 - dyd, 0.2, 2.0)

    # needed x2 exceeds H_2 = 1.5 - 2^(-0.3t) until t_end; find t_end by bisection on the difference
    t_end = brentq(lambda t: needed(t) - (1.5 - 2 ** (-0.3 * t)), 0.1, 0.7)
    assert abs(v["viable_after"] - t_end) <= 0.011  # one grid step (output_dt = 0.01)
    assert v["intervals"][0]["from"] == 0.0 and abs(v["intervals"][0]["to"] - t_end) <= 0.011


def test_viability_example2_closed_form(tmp_path):
    """Example 2 (x1' = x2^3): needed x2 = (0.2 cos t)^(1/3), above H_2 = 1.5 - 2^(-0.3t) at first."""
    rc, doc, _ = simulate(tmp_path, "examples/example2.yaml")
    v = doc["viability"]
    t_end = brentq(lambda t: np.cbrt(0.2 * math.cos(t)) - (1.5 - 2 ** (-0.3 * t)), 0.05, 1.0)
    assert v["first_violation"]["needed"] == pytest.approx(0.2 ** (1 / 3), rel=1e-9)
    assert abs(v["viable_after"] - t_end) <= 0.011
    # u the plant needs: x2' = d/dt (0.2 cos t)^(1/3) = x1^2/(1+x2^2) + u; its max is finite here
    assert v["u_needed_max_abs"] is not None and v["u_needed_max_abs"] > 0


def test_viability_reports_an_unsteerable_row(tmp_path):
    rc, doc, _ = simulate(tmp_path, "examples/example2_printed.yaml")
    v = doc["viability"]
    assert v["viable"] is False and v["unsolvable_row"] == 1
    assert "does not contain x2" in v["reason"]
    # x1' = x1^3 = 0.125 at y_d(0) = 0.5, while y_d'(0) = 0.2
    assert v["first_violation"]["t"] == 0.0 and "-0.075" in v["first_violation"]["detail"]


def test_viability_finds_the_printed_case6_intervals(tmp_path):
    rc, doc, _ = simulate(tmp_path, "examples/fig5_case6_printed.yaml")
    spans = [(iv["from"], iv["to"]) for iv in doc["viability"]["intervals"]]
    assert len(spans) == 3 and spans[1][0] == pytest.approx(4.64, abs=0.011)
    assert doc["viability"]["min_margin"]["x2"] < -0.2


# ---------------------------------------------------------------- bad input: exit 2, named field


def test_rejected_printed_setups_exit_2(capsys):
    for name, when in (("example1_printed", "t = 4.129"), ("fig7d_switching_printed", "t = 10.43")):
        rc = main(["simulate", f"examples/rejected/{name}.yaml", "--quiet"])
        err = capsys.readouterr().err
        assert rc == 2
        assert "reference" in err and "lower bound of x1" in err and when in err


@pytest.mark.parametrize("section, field", [
    ("simulation:\n  output_dt: -1\n", "simulation.output_dt"),
    ("simulation:\n  expect:\n    error_mx: 1\n", "simulation.expect.error_mx"),
    ("simulation:\n  sampled:\n    dt_min: 0.1\n    dt_max: 0.01\n", "simulation.sampled.dt_max"),
    ("simulation:\n  expect:\n    outcome: fine\n", "simulation.expect.outcome"),
    ("simulation:\n  horizon: 50\n", "simulation.horizon"),
])
def test_bad_simulation_section_exit_2(tmp_path, capsys, section, field):
    path = variant(tmp_path, EXAMPLES / "example1.yaml", "bad", lambda s: strip_simulation(s) + section)
    rc = main(["simulate", str(path), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and field in err and f"{path}:" in err, err


@pytest.mark.parametrize("args, option", [
    (["--dt", "0.001"], "--dt"),
    (["--find-max-dt"], "--find-max-dt"),
    (["--horizon", "40"], "--horizon"),
    (["--mode", "sampled", "--dt", "-1"], "--dt"),
    (["--mode", "sampled", "--engine", "casadi"], "--engine"),
])
def test_bad_arguments_exit_2(capsys, args, option):
    rc = main(["simulate", "examples/example1.yaml", "--quiet", *args])
    err = capsys.readouterr().err
    assert rc == 2 and option in err and "Traceback" not in err


def test_plots_are_written(tmp_path):
    rc = main(["simulate", "examples/example1.yaml", "--quiet", "--plots", str(tmp_path / "png")])
    assert rc == 0
    names = sorted(p.name for p in (tmp_path / "png").iterdir())
    assert names == ["error.png", "overview.png", "theta.png", "tracking.png", "u.png", "x2_alpha1.png"]
    for p in (tmp_path / "png").iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000

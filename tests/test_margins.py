"""`robust --margins`, `robust --scale` and `simulate --case --scale`, against a loop written here.

Every margin is held against the independent sampled loop of tests/test_robust.py's spec: the
generated Python controller's ``Controller.step``, the plant rows typed in by hand, scipy's DOP853
between samples, the perturbation scaled *by hand* in this file (the noise draws times the factor,
x(0) and the parameters moved away from the centres of their box and ranges, the disturbance's
amplitude, a queue of held u for the delay, the period). For each kind the search's answer must
pass in that loop on every case, and its first failing factor must fail there on the case it names.

The two loops agree to ~1e-8 on the stated set, but a scaled set drives the loop hard (saturated
transients of a 16x wider x(0) box), where differences of 1e-9 in u grow to 1e-4 in the margin by
the end of the run. So a verdict is compared only where the C's margin is clear of 0 by more than
``DECISIVE``; a case nearer a bound than that is decided by rounding, which these tests do not judge.
"""

from __future__ import annotations

import json
import math
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.robust.margins import Level, search_factor
from hons_codegen.simulate.cases import Scale, draw_case, noise_for
from hons_codegen.simulate.evaluate import Evaluator
from tests.ctools import import_module
from tests.test_robust import SPEC_TEXT, bounds, cli

AGREE = 1e-6  # the C loop and this one agree to this at the samples of the stated set (tests/test_robust.py)
DECISIVE = 2e-3  # a margin this far from 0 is a verdict both loops must share, however hard the set drives them
DT, N = 0.002, 500


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("margins")


@pytest.fixture(scope="module")
def spec_path(work) -> Path:
    p = work / "dep.yaml"
    p.write_text(SPEC_TEXT)
    return p


@pytest.fixture(scope="module")
def spec(spec_path):
    return load_spec(spec_path)


@pytest.fixture(scope="module")
def mod(spec, work):
    generate(spec, work / "gen")
    return import_module(work / "gen" / "dep_controller.py")


@pytest.fixture(scope="module")
def report(spec_path, work) -> dict:
    out = work / "m.json"
    # factors up to 64, so that every amplitude reaches a failing factor on this spec
    rc, _, err = cli("robust", spec_path, "--margins", "--cases", "4", "--seed", "3", "--workers", "0",
                     "--factor-range", "1,64", "--json", out, "--quiet", "--plots", work / "plots")
    assert rc in (0, 1), err
    return json.loads(out.read_text())


def by_hand(spec, mod, index: int, seed: int, kind: str, factor: float) -> tuple[bool, float]:
    """(violated, margin) of case ``index`` with one perturbation scaled by hand, in the loop of this file."""
    dep = spec.deployment
    case = draw_case(dep, {"k": 1.0, "c": 1.0}, seed, index)
    f = {k: 1.0 for k in ("noise", "uncertainty", "x0_box", "disturbance", "dt")}
    if kind == "joint":
        f.update(noise=factor, uncertainty=factor, x0_box=factor, disturbance=factor)
    elif kind != "delay":
        f[kind] = factor
    delay = int(factor) if kind == "delay" else dep.delay
    # x(0) in the box (0.1, -0.1) +- 0.02 and k in [0.9, 1.1], c in [0.5, 1.5]: moved f times as far from the centre
    x = np.array([0.1 + f["x0_box"] * (case.x0[0] - 0.1), -0.1 + f["x0_box"] * (case.x0[1] + 0.1)])
    k = 1.0 + f["uncertainty"] * (case.params["k"] - 1.0)
    c = 1.0 + f["uncertainty"] * (case.params["c"] - 1.0)
    dt = DT * f["dt"]
    rng = np.random.default_rng(np.random.SeedSequence([seed, index, 1]))  # the case's noise draws
    noise = rng.standard_normal((N + 2, 2)) * np.array([1e-3, 2e-3]) * f["noise"]

    def rhs(t, y, u):
        x1, x2 = y
        d2 = (c * x1 * x2 ** 2 + k * (3 - math.cos(x1) * math.cos(x2)) * u ** 3
              + f["disturbance"] * 0.5 * math.sin(3 * t))
        return [math.sin(x1) * math.exp(-0.5 * x2) + (1 + x1 ** 2) * x2 ** 3, d2]

    ctrl = mod.Controller()
    held = deque([float(mod.SAFE_U)] * delay)
    margin = math.inf
    j = 0
    while True:  # samples at j dt below the horizon, the last one shortened to end at 1 s
        t = j * dt if j * dt < 1.0 - 1e-9 * dt else 1.0
        lo, hi = bounds(np.array([t]))
        m = float(np.min(np.minimum(x - lo[:, 0], hi[:, 0] - x)))
        margin = min(margin, m)
        if m <= 0:
            return True, margin
        if t == 1.0:
            break
        try:
            u = float(ctrl.step(t, list(x + noise[j]), min((j + 1) * dt, 1.0) - t))
        except mod.ControllerError:  # the measured state is outside: the loop stops, as the C's does
            return True, margin
        if delay:
            held.append(u)
            u = held.popleft()
        t1 = (j + 1) * dt if (j + 1) * dt < 1.0 - 1e-9 * dt else 1.0
        sol = solve_ivp(rhs, (t, t1), x, args=(u,), method="DOP853", rtol=1e-10, atol=1e-12)
        x = sol.y[:, -1]
        j += 1
    return False, margin


def c_margin(ev: Evaluator, index: int, seed: int, kind: str, factor: float) -> float:
    from hons_codegen.robust.margins import scale_for

    return ev.run_index(index, seed, scale=scale_for(kind, factor)).margin


@pytest.fixture(scope="module")
def evaluator(spec):
    ev = Evaluator(spec)
    yield ev
    ev.close()


@pytest.mark.parametrize("kind", ["noise", "uncertainty", "x0_box", "disturbance", "delay", "dt", "joint"])
def test_each_margin_against_the_loop_scaled_by_hand(kind, report, spec, mod, evaluator):
    m = report["margins"][kind]
    seed = report["seed"]
    assert m["factor"] is not None and m["factor"] >= (0 if kind == "delay" else 1), m
    if kind not in ("delay", "dt"):  # this spec's loop survives a 128 ms period and a 2-sample delay
        assert m["resolution"] == 0.05 and m["first_failing"] is not None, m
        assert m["first_failing"] / m["factor"] <= 1.05 + 1e-12
    decided = 0
    # at the answer every case passes, here as in the C
    for index in range(report["cases"]):
        cm = c_margin(evaluator, index, seed, kind, m["factor"])
        violated, margin = by_hand(spec, mod, index, seed, kind, m["factor"])
        assert cm > 0
        if cm > DECISIVE:
            assert not violated, (kind, index, margin, cm)
            assert margin == pytest.approx(cm, abs=DECISIVE / 2)
            decided += 1
    # at the first failing factor, the case it names fails here too
    if m["first_failing"] is not None:
        index = m["failing_case"]
        cm = c_margin(evaluator, index, seed, kind, m["first_failing"])
        violated, margin = by_hand(spec, mod, index, seed, kind, m["first_failing"])
        assert m["replay"].endswith(f"--case {index} --seed {seed} --scale {Scale.option(_scale(kind, m))}")
        if abs(cm) > DECISIVE or not math.isfinite(cm):
            assert violated, (kind, index, margin, cm)
            decided += 1
    assert decided >= 1


def _scale(kind: str, m: dict) -> Scale:
    from hons_codegen.robust.margins import scale_for

    return scale_for(kind, m["first_failing"])


def test_margins_report_and_plot(report, work):
    kinds = report["margins"]
    assert set(kinds) == {"noise", "uncertainty", "x0_box", "disturbance", "delay", "dt", "joint"}
    for m in kinds.values():
        assert {"factor", "first_failing", "cases", "resolution", "failing_case"} <= set(m)
        fr = [lv["factor"] for lv in m["levels"]]
        assert fr == sorted(fr) and len(set(fr)) == len(fr)
        # every level tried at or below the answer passed
        assert all(lv["violating"] == 0 for lv in m["levels"] if lv["factor"] <= m["factor"])
    assert kinds["joint"]["scales"] == ["noise", "uncertainty", "x0_box", "disturbance"]
    assert (work / "plots" / "robust_margins.png").stat().st_size > 10_000


def test_scale_option_runs_the_scaled_set(spec_path, spec, mod, work):
    """robust --scale joint=F and simulate --case K --scale: the same runs as the loop scaled by hand."""
    out = work / "scaled.json"
    rc, _, err = cli("robust", spec_path, "--cases", "2", "--seed", "3", "--workers", "0", "--scale", "joint=1.3",
                     "--json", out, "--quiet")
    assert rc in (0, 1), err
    rep = json.loads(out.read_text())
    assert rep["scale"] == {"noise": 1.3, "uncertainty": 1.3, "x0_box": 1.3, "disturbance": 1.3}
    w = rep["worst_case"]
    violated, margin = by_hand(spec, mod, w["index"], 3, "joint", 1.3)
    assert violated is w["violated"] and margin == pytest.approx(w["margin"], abs=AGREE)
    out2 = work / "replay.json"
    rc, _, err = cli("simulate", spec_path, "--case", w["index"], "--seed", "3", "--scale", "joint=1.3",
                     "--json", out2, "--quiet")
    doc = json.loads(out2.read_text())
    assert doc["case"]["robust_measures"]["margin"] == pytest.approx(w["margin"], abs=1e-12)


def _step_level(threshold: float):
    calls = []

    def evaluate(scale: Scale, label: str) -> Level:
        f = scale.noise
        calls.append(f)
        return Level(f, int(f > threshold), 1, 0 if f > threshold else None)

    return evaluate, calls


@pytest.mark.parametrize("threshold", [1.0, 1.37, 2.0, 5.5, 7.99])
def test_search_brackets_a_known_threshold(threshold):
    evaluate, calls = _step_level(threshold)
    m = search_factor("noise", evaluate)
    assert m["factor"] <= threshold < m["first_failing"] <= m["factor"] * 1.05
    assert len(calls) <= 9


def test_search_reports_a_set_that_already_fails_and_one_that_never_does():
    evaluate, _ = _step_level(0.3)
    m = search_factor("noise", evaluate)
    assert m["below_stated"] and m["factor"] <= 0.3 < m["first_failing"] and "stated set fails" in m["verdict"]
    evaluate, _ = _step_level(100)
    m = search_factor("noise", evaluate)
    assert m["factor"] == 8 and m["first_failing"] is None and "at least" in m["verdict"]


@pytest.mark.parametrize("argv, field", [
    (["--margins", "--factor-range", "3,2"], "--factor-range"),
    (["--margins", "--factor-range", "0,2"], "--factor-range"),
    (["--margins", "--factor-range", "a"], "--factor-range"),
    (["--margins", "--resolution", "0"], "--resolution"),
    (["--scale", "noise=-1"], "--scale"),
    (["--scale", "speed=2"], "--scale"),
    (["--scale", "delay=1.5"], "--scale"),
    (["--margins", "--scale", "noise=2"], "--scale"),
])
def test_bad_margin_options_are_located(spec_path, argv, field):
    rc, out, err = cli("robust", spec_path, "--cases", "1", "--workers", "0", *argv)
    assert rc == 2 and field in err and "Traceback" not in err, err


def test_margins_without_a_deployment_is_located(tmp_path):
    text = SPEC_TEXT[: SPEC_TEXT.index("deployment:")]
    p = tmp_path / "nodep.yaml"
    p.write_text(text)
    rc, out, err = cli("robust", p, "--margins")
    assert rc == 2 and "deployment" in err and "Traceback" not in err


def test_acceptance_tuned_example1_has_its_margin(tmp_path):
    """examples/tuned/example1.yaml (tuned with --margin 1.5): 0 violating of 200 cases with the noise
    std, the half-width of k's range and the x(0) box all 1.5 times the stated ones, and robust
    --margins (on 40 cases) finds a joint factor >= 1.5. The worst scaled case is re-run by the
    independent loop of tests/test_robust.py (scipy, the tuned spec's Python controller) with the
    perturbation scaled here, and must stay inside too."""
    from tests.test_robust import TUNED, scipy_loop

    out = tmp_path / "s.json"
    rc, _, err = cli("robust", TUNED, "--cases", "200", "--scale", "joint=1.5", "--workers", "0", "--json", out,
                     "--quiet")
    rep = json.loads(out.read_text())
    assert rep["violating_cases"] == 0 and rep["cases"] == 200, rep["violating_indices"]
    spec = load_spec(TUNED)
    dep = spec.deployment
    generate(spec, tmp_path / "gen")
    tmod = import_module(tmp_path / "gen" / "example1_controller.py")
    w = rep["worst_case"]
    case = draw_case(dep, {"k": 1.0}, dep.seed, w["index"])
    x0 = [c + 1.5 * (v - c) for v, c in zip(case.x0, (0.1, -0.1), strict=True)]
    k = 1.0 + 1.5 * (case.params["k"] - 1.0)
    n = round(spec.horizon / dep.dt)
    noise = 1.5 * noise_for(dep, dep.seed, w["index"], n + 2)
    refused: list = []
    xs, _, _ = scipy_loop(tmod, x0, k=k, noise=noise, u_max=dep.u_max, dt=dep.dt, samples=n, refusals=refused)
    t = np.arange(xs.shape[0]) * dep.dt
    lo, hi = bounds(t)
    assert not refused and float(np.min(np.minimum(xs.T - lo, hi - xs.T))) > 0
    out = tmp_path / "m.json"
    rc, _, err = cli("robust", TUNED, "--cases", "40", "--margins", "--workers", "0", "--json", out, "--quiet")
    m = json.loads(out.read_text())["margins"]
    assert m["joint"]["factor"] >= 1.5, m["joint"]

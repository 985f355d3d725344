"""The simulation engines: emitted C (strict build, CSV), its Python mirror, CVODES, and the
sampled-data loop against an independent scipy loop.

Stated tolerance of the C-vs-CasADi comparison (every example, every output row, spec rtol):
|x_C - x_CVODES| <= 1e-4 (1 + |x|) and |theta_C - theta_CVODES| <= 1e-3 (1 + |theta|). Measured
differences are far smaller (x ~1e-6, theta ~1e-4, see docs/simulation.md).
"""

from __future__ import annotations

import math
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hons_codegen.cli import main
from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.plant import columns
from hons_codegen.simulate.engines.c_engine import CSim
from hons_codegen.simulate.engines.casadi_engine import run_casadi
from tests.ctools import EXAMPLES, ROOT, compile_c, import_module

SPECS = sorted(EXAMPLES.glob("*.yaml"))
GENERATED = ROOT / "generated"


def build_sim(gen: Path, name: str, out: Path, flags: tuple[str, ...] = ("-O2",)) -> Path:
    """NAME_sim.c with NAME_controller.c, strictly through the one builder."""
    return compile_c([gen / f"{name}_sim.c", gen / f"{name}_controller.c"], out, flags)


def parse_csv(text: str) -> tuple[list[str], np.ndarray]:
    lines = text.strip().splitlines()
    header = lines[0].split(",")
    rows = [[float(v) for v in ln.split(",")] for ln in lines[1:]]
    assert all(len(r) == len(header) for r in rows)
    return header, np.array(rows)


# ---------------------------------------------------------------- the emitted C simulation


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_committed_sim_c_builds_strictly_and_prints_csv(spec_path, tmp_path):
    spec = load_spec(spec_path)
    exe = build_sim(GENERATED / spec_path.stem, spec.name, tmp_path / "sim")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    header, data = parse_csv(proc.stdout)
    assert header == columns(spec)
    t = data[:, 0]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    completed = "completed" in proc.stderr
    assert proc.returncode == (0 if completed else 1), proc.stderr
    if completed:
        assert t[-1] == pytest.approx(float(spec.simulation.horizon), abs=1e-12)
        assert len(t) == round(float(spec.simulation.horizon) / spec.simulation.output_dt) + 1
        signals = [k for k, c in enumerate(header) if not c.startswith(("lower_", "upper_"))]
        assert np.all(np.isfinite(data[:, signals]))  # bounds are +-inf where a side is unbounded
    else:  # a documented failing setup: the last line of stderr names the state and its bounds
        assert "state " in proc.stderr and "bounds (" in proc.stderr


def test_sim_c_arguments_and_caps(tmp_path):
    spec = load_spec(EXAMPLES / "fig7b_negative.yaml")
    exe = build_sim(GENERATED / "fig7b_negative", spec.name, tmp_path / "sim")
    for bad in (["--sampled"], ["--sampled", "abc"], ["--horizon", "-1"], ["--nope", "1"], ["--every", "inf"]):
        proc = subprocess.run([str(exe), *bad], capture_output=True, text=True, timeout=30)
        assert proc.returncode == 2 and "usage:" in proc.stderr, bad
    proc = subprocess.run([str(exe), "--max-steps", "1000"], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 1 and "step cap" in proc.stderr
    started = time.perf_counter()  # the stiff example takes > 3 s; the wall cap (1 s clock) stops it
    proc = subprocess.run([str(exe), "--max-wall", "0.5"], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 1 and "wall-clock cap" in proc.stderr
    assert time.perf_counter() - started < 2.5


def test_sim_c_has_no_undefined_behaviour(tmp_path):
    spec = load_spec(EXAMPLES / "fig7d_switching.yaml")  # piecewise bounds with 1/(t-5) after the switch
    exe = build_sim(GENERATED / "fig7d_switching", spec.name, tmp_path / "sim",
                    ("-O1", "-g", "-fsanitize=undefined,address", "-fno-sanitize-recover=all"))
    for args in ([], ["--sampled", "1e-6", "--horizon", "1e-4"]):
        proc = subprocess.run([str(exe), "--horizon", "6", *args], capture_output=True, text=True, timeout=120)
        assert "runtime error" not in proc.stderr and "AddressSanitizer" not in proc.stderr, proc.stderr[-2000:]


def test_float_controller_sim_builds_strictly_and_tracks(tmp_path):
    text = (EXAMPLES / "example1.yaml").read_text().replace("name: example1", "name: ex1f")
    path = tmp_path / "ex1f.yaml"
    path.write_text(text + "codegen:\n  real: float\n")
    spec = load_spec(path)
    generate(spec, tmp_path / "gen")
    exe = build_sim(tmp_path / "gen", "ex1f", tmp_path / "sim")
    proc = subprocess.run([str(exe), "--horizon", "5"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    _, data = parse_csv(proc.stdout)
    ref = CSim(load_spec(EXAMPLES / "example1.yaml"))
    try:
        dbl = ref.run(horizon=5.0)
    finally:
        ref.close()
    assert np.max(np.abs(data[:, 1:3] - dbl.data[:, 1:3])) < 1e-3  # single-precision law, same loop


# ---------------------------------------------------------------- C against CVODES on every example


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_c_simulation_agrees_with_casadi(spec_path):
    spec = load_spec(spec_path)
    n = spec.n
    tr = run_casadi(spec)
    sim = CSim(spec)
    try:
        tc = sim.run()
    finally:
        sim.close()
    ex = spec.simulation.expect
    if ex.outcome == "completed":
        assert tr.status == tc.status == "completed", (tr.stop, tc.stop)
        np.testing.assert_array_equal(tr.t, tc.t)
        m = tr.t.size
    else:  # both stop inside the documented window; compare up to the earlier stop
        assert tr.status != "completed" and tc.status != "completed"
        lo, hi = ex.stop_window
        assert lo <= tr.stop["t"] <= hi and lo <= tc.stop["t"] <= hi, (tr.stop, tc.stop)
        m = int(np.searchsorted(tr.t, min(tr.stop["t"], tc.stop["t"]) - 0.5))  # the approach is stiff
        np.testing.assert_array_equal(tr.t[:m], tc.t[:m])
    xa, xc = tr.data[:m, 1:1 + n], tc.data[:m, 1:1 + n]
    ta, tcth = tr.data[:m, 1 + n:1 + 2 * n], tc.data[:m, 1 + n:1 + 2 * n]
    assert np.all(np.abs(xa - xc) <= 1e-4 * (1 + np.abs(xa))), np.max(np.abs(xa - xc))
    assert np.all(np.abs(ta - tcth) <= 1e-3 * (1 + np.abs(ta))), np.max(np.abs(ta - tcth))


# ---------------------------------------------------------------- the Python mirror


@pytest.mark.parametrize("dt", [None, 1e-3])
def test_python_sim_mirrors_c(dt):
    spec = load_spec(EXAMPLES / "example1_sampled.yaml")
    mod = import_module(GENERATED / "example1_sampled" / "example1_sampled_sim.py")
    rows, res = mod.simulate(horizon=1.0, **({"dt": dt} if dt else {}))
    assert res["status"] == "completed" and list(mod.COLUMNS) == columns(spec)
    sim = CSim(spec)
    try:
        tc = sim.run(dt=dt, horizon=1.0)
    finally:
        sim.close()
    assert rows.shape == tc.data.shape
    # same algorithm and operation order; continuous time may still pick other steps after a
    # last-bit difference in an error estimate, so it agrees to the integration tolerance only
    np.testing.assert_allclose(rows, tc.data, rtol=1e-10 if dt else 1e-6, atol=1e-12 if dt else 1e-8)


def test_python_sim_cli(tmp_path, capsys):
    mod = import_module(GENERATED / "example1" / "example1_sim.py")
    assert mod.main(["--horizon", "0.2"]) == 0
    header, data = parse_csv(capsys.readouterr().out)
    assert header == list(mod.COLUMNS) and data[-1, 0] == pytest.approx(0.2)
    assert mod.main(["--horizon"]) == 2 and mod.main(["--bad", "1"]) == 2
    assert mod.main(["--sampled", "0.001", "--horizon", "0.01"]) == 1  # leaves x2's set, see example1_sampled.yaml
    assert "boundary exit" in capsys.readouterr().err


# ---------------------------------------------------------------- sampled data, independently


def scipy_sampled(py, spec, dt: float, horizon: float, x0=None) -> tuple[np.ndarray, float | None]:
    """The sampled loop without any of the tool's loop code: Controller.step + DOP853 per sample."""
    f = [lambda x, t: math.sin(x[0]) * math.exp(-0.5 * x[1]),
         lambda x, t: x[0] * x[1] ** 2]
    g = [lambda x: 1 + x[0] ** 2, lambda x: 3 - math.cos(x[0]) * math.cos(x[1])]
    ctrl = py.Controller()
    x = np.array([float(v) for v in (spec.x0 if x0 is None else x0)])
    out = [x.copy()]
    k = 0
    while k * dt < horizon - 1e-12:
        t0 = k * dt
        t1 = min((k + 1) * dt, horizon)
        try:
            u = ctrl.step(t0, x, t1 - t0)
        except py.ControllerError:
            return np.array(out), t0

        def rhs(t, y, u=u):
            return [f[0](y, t) + g[0](y) * y[1] ** 3, f[1](y, t) + g[1](y) * u ** 3]

        def leave(t, y):  # stop the integration where x2 leaves (L_2, H_2), before it can blow up
            return min(y[1] - (-1 - 0.2 * math.sin(t + 5)), 1.5 - 2 ** (-0.3 * t) - y[1])

        leave.terminal = True
        sol = solve_ivp(rhs, (t0, t1), x, method="DOP853", rtol=1e-11, atol=1e-13, events=leave)
        if sol.status == 1:
            return np.array(out), float(sol.t_events[0][0])
        x = sol.y[:, -1]
        out.append(x.copy())
        k += 1
    return np.array(out), None


def test_sampled_c_loop_against_scipy(tmp_path):
    from tests.ctools import build_controller

    spec, _c, py = build_controller(EXAMPLES / "example1_sampled.yaml", tmp_path)
    sim = CSim(spec)
    try:
        tc = sim.run(dt=1e-3, horizon=1.0, every=1e-3)
    finally:
        sim.close()
    ref, stop = scipy_sampled(py, spec, 1e-3, 1.0)
    assert stop is None and tc.status == "completed"
    np.testing.assert_allclose(tc.data[:, 1:3], ref, rtol=0, atol=1e-7)


def test_find_max_dt_has_a_margin_and_brackets_the_independent_answer(tmp_path):
    """The answer is not the chaotic edge: every grid period up to it passes nominally, it and every
    grid period down to half of it pass for 20 runs with x(0) moved by <= 1e-6, and the loop written
    here (Controller.step + DOP853, no loop code of the tool) passes at it from x(0) and from five
    x(0) of its own moved by 1e-6; above it, in the band where pass and fail alternate, that loop
    fails for some of those six starts at some of five periods (a fraction, not one knife-edge run)."""
    from tests.ctools import build_controller

    # judged by the constraints alone (the error expectations of the example are about t >= 2 of 20 s)
    text = (EXAMPLES / "example1_sampled.yaml").read_text()
    spec_path = tmp_path / "e1s.yaml"
    spec_path.write_text(text[: text.index("\nsimulation:")] + "\nsimulation:\n  sampled:\n    dt_min: 1e-4\n"
                         "    dt_max: 1e-2\n  expect:\n    violations: 0\n")
    out = tmp_path / "r.json"
    rc = main(["simulate", str(spec_path), "--mode", "sampled", "--find-max-dt",
               "--horizon", "2.5", "--quiet", "--json", str(out)])
    import json

    doc = json.loads(out.read_text())
    fm = doc["find_max_dt"]
    assert rc == 0 and fm["max_dt"] is not None and fm["first_failing"] > fm["max_dt"]
    assert fm["first_failing"] / fm["max_dt"] <= 1.0201
    assert all(r["passed"] for r in fm["tried"] if r["dt"] <= fm["max_dt"])
    grid = [1e-4 * 1.02 ** k for k in range(400)]
    near = [g for g in grid if fm["max_dt"] / 2 - 1e-15 <= g <= fm["max_dt"] * (1 + 1e-12)]
    checks = {round(c["dt"], 15): c for c in fm["ensemble"]["checks"]}
    assert fm["ensemble"]["runs"] == 20 and fm["ensemble"]["x0_jitter"] == 1e-6
    assert all(checks[round(g, 15)]["passed"] and checks[round(g, 15)]["runs"] == 20 for g in near), checks
    assert doc["integrator"]["dt"] == pytest.approx(fm["max_dt"])
    spec, _c, py = build_controller(EXAMPLES / "example1_sampled.yaml", tmp_path)
    rng = np.random.default_rng(2024)  # x(0) of this test's own, not the tool's ensemble
    starts = [None] + [list(np.array([0.0, 0.0]) + rng.uniform(-1e-6, 1e-6, 2)) for _ in range(5)]
    for x0 in starts:
        _, stop = scipy_sampled(py, spec, fm["max_dt"], 2.5, x0)
        assert stop is None, (x0, stop)
    tried = []
    for k in range(5):
        for x0 in starts:
            tried.append((k, scipy_sampled(py, spec, fm["first_failing"] * 1.0201 ** k, 2.5, x0)[1]))
            if tried[-1][1] is not None:
                break
        if tried[-1][1] is not None:
            break
    assert tried[-1][1] is not None, tried


def test_find_max_dt_of_example1_sampled_holds_on_any_cpu(tmp_path):
    """The acceptance: on the full example, the answer is the period the docs report, measured with
    glibc's FMA/AVX2 libm paths on; CI runs this again with them off (another x86 CPU's rounding),
    where the chaotic edge moves but the answer must not. At it, 20 runs from x(0) moved by at
    most 1e-6 (this test's own draws, not the tool's ensemble) complete inside the set."""
    import json

    out = tmp_path / "r.json"
    rc = main(["simulate", str(EXAMPLES / "example1_sampled.yaml"), "--mode", "sampled", "--find-max-dt",
               "--quiet", "--json", str(out)])
    fm = json.loads(out.read_text())["find_max_dt"]
    assert rc == 0
    assert fm["max_dt"] == pytest.approx(1e-4 * 1.02 ** 139, rel=1e-12)  # 1.568 ms (docs/simulation.md)
    spec = load_spec(EXAMPLES / "example1_sampled.yaml")
    sim = CSim(spec)
    try:
        rng = np.random.default_rng(7)
        for _ in range(20):
            tr = sim.run(dt=fm["max_dt"], x0=list(rng.uniform(-1e-6, 1e-6, 2)))
            assert tr.status == "completed", tr.stop
    finally:
        sim.close()


def test_find_max_dt_reports_when_no_period_works(tmp_path):
    out = tmp_path / "r.json"
    rc = main(["simulate", "examples/example1.yaml", "--mode", "sampled", "--find-max-dt", "--quiet",
               "--json", str(out)])
    import json

    fm = json.loads(out.read_text())["find_max_dt"]
    assert rc == 1 and fm["max_dt"] is None and "fails already at dt_min" in fm["note"]

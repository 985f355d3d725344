"""What the sampled loop does to be fast leaves its answers as they were (docs/speed.md, "The closed loop").

- ``NAME_sim_timed`` (bounds and y_d at one time, their common terms once) against the spec's
  bounds and reference evaluated here with numpy from the formulas typed in by hand, over the
  horizon and beyond;
- a sampled RK4 run of the tuned Example 1 against the same run with a stepper that recomputes
  the controller's step factors from scratch every sample (the Python controller's ``step``,
  independent of the C's cache) in a loop written here with scipy's ``solve_ivp`` on the plant
  typed in by hand;
- the calibration's reused runs: the same ``CaseResult`` as a fresh evaluator's run of the same
  case, and three C runs fewer per design.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.simulate.evaluate import Evaluator
from tests.ctools import EXAMPLES, import_module

TUNED = EXAMPLES / "tuned" / "example1.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_spec(TUNED)


@pytest.fixture(scope="module")
def ev(spec):
    e = Evaluator(spec)
    try:
        yield e
    finally:
        e.close()


def test_timed_equals_the_bounds_and_reference(ev):
    timed = ev.sim.lib.example1_sim_timed
    timed.argtypes = [ctypes.c_double, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double),
                      ctypes.POINTER(ctypes.c_double)]
    timed.restype = None
    lo, hi, yd = (ctypes.c_double * 2)(), (ctypes.c_double * 2)(), ctypes.c_double()
    ts = np.concatenate([np.linspace(0.0, 40.0, 4001), [1e-300, 7.77, 19.999]])
    got = np.empty((ts.size, 5))
    for k, t in enumerate(ts):
        timed(float(t), lo, hi, ctypes.byref(yd))
        got[k] = (lo[0], lo[1], hi[0], hi[1], yd.value)
    want = np.column_stack([
        -0.2 * 2.0 ** (-0.3 * ts) + 0.5 * np.sin(ts) - 0.75,  # examples/tuned/example1.yaml, typed in
        -1.0 - 0.2 * np.sin(ts + 5.0),
        0.3 * 2.0 ** (-0.3 * ts) + 0.5 * np.sin(ts) + 0.5,
        1.5 - 2.0 ** (-0.3 * ts),
        0.5 * np.sin(ts)])
    assert np.max(np.abs(got - want)) < 1e-14


def _plant(k_gain: float):
    def f(_t, x, u):
        return [np.sin(x[0]) * np.exp(-0.5 * x[1]) + (1 + x[0] ** 2) * x[1] ** 3,
                x[0] * x[1] ** 2 + k_gain * (3 - np.cos(x[0]) * np.cos(x[1])) * u ** 3]
    return f


def test_fixed_step_run_equals_an_independent_loop(ev, spec, tmp_path):
    """RK4 with the controller stepped at the period itself (its factors cached) against scipy with
    the Python controller, factors afresh at every sample; 2 s at 1 ms, one drawn case's inputs."""
    generate(spec, tmp_path)
    mod = import_module(tmp_path / "example1_controller.py")
    dt, horizon, x0, kg = 1e-3, 2.0, (0.105, -0.093), 1.04
    rng = np.random.default_rng(5)
    noise = rng.standard_normal((2002, 2))
    gain = [1e-3, 1e-3]
    tr = ev.sim.run(dt=dt, horizon=horizon, every=dt, x0=list(x0), plant_params=[kg], noise=noise,
                    noise_gain=gain, method="rk4", substeps=1, error_after=0.0, u_limit=ev.u_limit)
    assert tr.status == "completed"
    xc = np.column_stack([tr.col("x1"), tr.col("x2")])
    ctl = mod.Controller()
    f = _plant(kg)
    x = np.array(x0, dtype=float)
    xs = [x.copy()]
    for k in range(round(horizon / dt)):
        u = ctl.step(k * dt, [x[i] + gain[i] * noise[k, i] for i in range(2)], dt)
        sol = solve_ivp(f, (k * dt, (k + 1) * dt), x, args=(u,), method="DOP853", rtol=1e-11, atol=1e-13)
        x = sol.y[:, -1]
        xs.append(x.copy())
    xs = np.array(xs)
    assert xc.shape == xs.shape
    assert np.max(np.abs(xc - xs)) < 1e-6  # the TOLERANCE the calibration holds RK4 to


def test_calibration_runs_are_reused(spec, monkeypatch):
    a = Evaluator(spec)
    b = Evaluator(spec)
    try:
        calls = {"n": 0}
        run = a.sim.run

        def counted(*args, **kw):
            calls["n"] += 1
            return run(*args, **kw)

        monkeypatch.setattr(a.sim, "run", counted)
        got = [a.run_index(k, 3) for k in range(5)]
        # the calibration: case 0 decides alone (one adaptive run and its RK4 run); then the cases after it
        assert a.choice(3)["method"] == "rk4" and a.choice(3)["substeps"] == 1
        assert "one case decides" in a.choice(3)["reason"]
        assert calls["n"] == 2 + 5 - 1
        b.choice(3)
        b._calibrated.clear()  # every case run afresh
        assert got == [b.run_index(k, 3) for k in range(5)]
    finally:
        a.close()
        b.close()


def test_kept_noise_gives_the_same_runs(spec):
    """Cases run again (a tune trial, a margin level) with their kept noise equal a fresh evaluator's
    runs in another order; the kept draws are numpy's own draws of the case, read only."""
    a, b = Evaluator(spec), Evaluator(spec)
    try:
        first = [a.run_index(k, 2) for k in range(4)]
        again = [a.run_index(k, 2) for k in range(4)]
        other = [b.run_index(k, 2) for k in (3, 1, 0, 2)]
        assert first == again == [other[2], other[1], other[3], other[0]]
        kept = a._noise[(2, 1)]
        want = np.random.default_rng(np.random.SeedSequence([2, 1, 1])).standard_normal((a.samples + 1, 2))
        assert kept is not None and not kept.flags.writeable and np.array_equal(kept, want)
    finally:
        a.close()
        b.close()

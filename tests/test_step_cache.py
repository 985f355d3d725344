"""NAME_step keeps e^{-sigma dt} and (1 - e^{-sigma dt}) / sigma of its last dt in the state. Over
a run whose dt changes now and then (and, with runtime parameters, whose sigma changes), every
step must be the exact step of the adaptive law as computed afresh here: theta e^{-z} + drive
(1 - e^{-z}) / sigma with z = sigma dt, the drive from NAME_control at the same point."""

from __future__ import annotations

import ctypes
import math

import numpy as np

from hons_codegen.derive.load import load_spec
from hons_codegen.derive.params import default_values
from tests.ctools import EXAMPLES, build_controller
from tests.test_deploy_codegen import c_params, c_state_with, write_variant

DTS = [0.01] * 5 + [0.002] * 3 + [0.01] * 2 + [0.05, 0.001, 0.001, 1e-9, 0.3, 0.01]


def _fresh(theta, theta_dot, sigma, dt, theta_min):
    """One exact step, from scratch (Python's libm calls)."""
    out = []
    for th, td, sg in zip(theta, theta_dot, sigma, strict=True):
        z = sg * dt
        held = (-math.expm1(-z) / z if z > 0.0 else 1.0) * dt
        value = th * math.exp(-z) + (td + sg * th) * held
        out.append(max(value, theta_min))
    return out


def _run(c, s, sigma_of, theta_min, rng):
    t = 0.0
    checked = 0
    for k, dt in enumerate(DTS * 3):
        x = [0.5 * math.sin(t) + 0.05 * rng.uniform(-1, 1), 0.3 * rng.uniform(-1, 1)]
        before = list(s.theta)
        rc_c, _, theta_dot = c.control(s, t, x)
        rc, _ = c.step(s, t, x, dt)
        assert rc == rc_c == 0, (k, t, x)
        want = _fresh(before, theta_dot, sigma_of(k), dt, theta_min)
        np.testing.assert_allclose(list(s.theta), want, rtol=1e-14, atol=0.0, err_msg=f"step {k}, dt {dt}")
        assert s.dt_last == dt
        checked += 1
        t += dt
    return checked


def test_cached_factors_follow_dt(tmp_path):
    spec, c, _ = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    s = c.state()
    assert s.dt_last == 0.0  # NAME_init: nothing cached yet
    sigma = [float(v) for v in spec.sigma]
    assert _run(c, s, lambda k: sigma, float(spec.theta_min), np.random.default_rng(5)) == 3 * len(DTS)


def test_cached_factors_follow_sigma_of_runtime_params(tmp_path):
    src = write_variant(EXAMPLES / "example1.yaml", tmp_path / "rt.yaml", runtime=True)
    spec = load_spec(src)
    _, c, _ = build_controller(spec, tmp_path / "gen")
    sigma0 = [float(v) for v in spec.sigma]
    prm = c_params(c, default_values(spec))  # the spec's values; sigma is changed below
    s = c_state_with(c, prm)
    rng = np.random.default_rng(9)
    # change sigma in the params record the state points at, at a constant dt: the step must see it
    t = 0.0
    for k in range(12):
        sg = [v * (1.0 + 0.5 * (k // 4)) for v in sigma0]
        for i, v in enumerate(sg):
            prm.sigma[i] = v
        x = [0.5 * math.sin(t) + 0.05 * rng.uniform(-1, 1), 0.3 * rng.uniform(-1, 1)]
        before = list(s.theta)
        _, _, theta_dot = c.control(s, t, x)
        rc, _ = c.step(s, t, x, 0.01)
        assert rc == 0
        np.testing.assert_allclose(list(s.theta), _fresh(before, theta_dot, sg, 0.01, float(spec.theta_min)),
                                   rtol=1e-14, atol=0.0, err_msg=f"step {k}")
        assert list(s.sigma_last) == sg
        t += 0.01
    assert isinstance(prm, ctypes.Structure)

"""The theta-hat update cannot overflow where its exact value is finite: with sigma = 1e-300
(folded or a runtime parameter) a step returns OK with a finite theta equal to the exact
solution theta e^{-sigma dt} + c (1 - e^{-sigma dt}) / sigma (mpmath, 50 digits), C and Python
alike, and the next call is OK; a result beyond the real type is ERR_NONFINITE, theta not
advanced. Design constants whose law overflows at every x (a = 1e-300) are refused at load."""

from __future__ import annotations

import dataclasses
import math

import mpmath
import pytest

from hons_codegen.cli import main
from tests.ctools import build_controller
from tests.test_deploy_codegen import c_params, c_state_with, spec_values
from tests.test_hostile import BASE, assert_located

T0, X0, DT = 0.0, [0.7999, 0.4], 1e-3
SIGMAS = ["1e-300", "1e-200", "1e-30", "1e-8", "1", "1000"]
DTS = [1e-9, 1e-3, 1.0, 1e3]


def exact(theta: float, theta_dot: float, sigma: float, dt: float) -> mpmath.mpf:
    with mpmath.workdps(50):
        th, s, h = mpmath.mpf(theta), mpmath.mpf(sigma), mpmath.mpf(dt)
        c = mpmath.mpf(theta_dot) + s * th  # the drive, as the code forms it (in double)
        return th * mpmath.exp(-s * h) - c * mpmath.expm1(-s * h) / s


def _spec(tmp_path, sigma: str, runtime: bool):
    text = BASE.replace("  sigma: 1\n", f"  sigma: [1, {sigma}]\n")
    assert text != BASE
    if runtime:
        text += "codegen:\n  runtime_params: true\n"
    p = tmp_path / f"s_{runtime}.yaml"
    p.write_text(text)
    return p


def _close(got: float, want: mpmath.mpf) -> bool:
    return math.isfinite(got) and abs(got - float(want)) <= 1e-12 * max(abs(float(want)), 1e-300)


@pytest.fixture(scope="module", params=[False, True], ids=["folded", "runtime"])
def built(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("theta")
    return build_controller(_spec(tmp, "1e-300", request.param), tmp)


def test_the_issue_step_is_ok_with_a_finite_theta(built):
    spec, c, py = built
    s = c.state()
    th0 = list(s.theta)
    rc0, _u0, td = c.control(c.state(), T0, X0)
    assert rc0 == 0
    rc, u = c.step(s, T0, X0, DT)
    assert rc == 0 and math.isfinite(u)
    sig = [float(v) for v in spec.sigma]
    for i in range(2):
        assert _close(s.theta[i], exact(th0[i], td[i], sig[i], DT)), (i, s.theta[i])
    rc2, _ = c.step(s, T0 + DT, X0, DT)
    assert rc2 == 0  # not ERR_STATE
    ctl = py.Controller()
    ctl.step(T0, X0, DT)
    assert all(_close(float(ctl.theta[i]), mpmath.mpf(s_i)) for i, s_i in
               enumerate([exact(th0[0], td[0], sig[0], DT), exact(th0[1], td[1], sig[1], DT)]))
    ctl.step(T0 + DT, X0, DT)


def test_runtime_sigma_sweep_c_and_python(tmp_path):
    spec, c, py = build_controller(_spec(tmp_path, "1", True), tmp_path)
    base = spec_values(spec)
    checked = 0
    for sg in SIGMAS:
        for dt in DTS:
            vals = dict(base, sigma=(1.0, float(sg)))
            struct = c_params(c, vals)
            s = c_state_with(c, struct)
            th0 = list(s.theta)
            rc0, _u, td = c.control(c_state_with(c, struct), T0, X0)
            assert rc0 == 0
            rc, u = c.step(s, T0, X0, dt)
            want = [exact(th0[i], td[i], vals["sigma"][i], dt) for i in range(2)]
            params = dataclasses.replace(py.DEFAULT_PARAMS, sigma=vals["sigma"])
            ctl = py.Controller(params)
            if all(abs(w) < 1e300 for w in want):
                assert rc == 0, (sg, dt, rc)
                for i in range(2):
                    assert _close(s.theta[i], want[i]), (sg, dt, i, s.theta[i], want[i])
                ctl.step(T0, X0, dt)
                for i in range(2):
                    assert _close(float(ctl.theta[i]), want[i]), (sg, dt, i)
                checked += 1
            else:
                assert rc in (0, 4)
                assert rc == 4 or all(math.isfinite(v) for v in s.theta)
                if rc == 4:
                    assert list(s.theta) == th0  # not advanced
    assert checked >= 20


def test_a_law_overflowing_at_every_x_is_refused(tmp_path, capsys):
    p = tmp_path / "a.yaml"
    p.write_text(BASE.replace("  a: 0.1\n", "  a: 1e-300\n"))
    rc = main(["generate", str(p), "-o", str(tmp_path / "out")])
    assert_located(rc, capsys.readouterr().err, str(p), "design", "overflows double")
    assert not (tmp_path / "out").exists()

"""Conditions in the real type the code uses: a gap between the bounds, or between y_d and a
bound, that double (or float) cannot hold is refused with the field, the time and the type; the
collapse is shown independently with numpy's float64/float32."""

from __future__ import annotations

import numpy as np
import pytest

from hons_codegen.cli import main
from tests.test_hostile import X2_LOWER, X2_UPPER, assert_located, patched

X1_UPPER = 'upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"'
X0 = "x0: [0.1, -0.1]"


def _run(tmp_path, capsys, text: str, *extra: str) -> tuple[int, str]:
    spec = tmp_path / "s.yaml"
    spec.write_text(text)
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out"), *extra])
    return rc, capsys.readouterr().err


def test_the_issue_gap_really_collapses_in_double():
    for t in (0.5, 1.0, 5.0, 19.0):
        h = np.float64(-1) + np.float64(1e-300) * (2 + np.sin(t)) + 0.95 * np.exp(-1000 * t)
        assert h == np.float64(-1)  # H_2 = L_2: the code's L < x < H has no x


@pytest.mark.parametrize("upper", [
    "-1 + 1e-300*(2 + sin(t)) + 0.95*exp(-1000*t)",
    "-1 + 1e-14*(2 + sin(t))",
    "-1 + 1e-300",
])
def test_a_gap_double_cannot_hold_is_refused(tmp_path, capsys, upper):
    text = patched((X2_LOWER, "lower: -1"), (X2_UPPER, f'upper: "{upper}"'), (X0, "x0: [0.1, -0.9999999999999999]"))
    rc, err = _run(tmp_path, capsys, text)
    assert_located(rc, err, "s.yaml", "states[1]", "double cannot hold")
    assert not (tmp_path / "out").exists()


def test_a_reference_gap_double_cannot_hold_is_refused(tmp_path, capsys):
    rc, err = _run(tmp_path, capsys, patched((X1_UPPER, 'upper: "0.5*sin(t) + 1e-300"')))
    assert_located(rc, err, "s.yaml", "reference", "double cannot hold")
    h, yd = 0.5 * np.sin(np.float64(1.0)) + np.float64(1e-300), 0.5 * np.sin(np.float64(1.0))
    assert h == yd  # what the code would compare


def test_float_needs_a_wider_gap_than_double(tmp_path, capsys):
    text = patched((X2_LOWER, "lower: -1"), (X2_UPPER, 'upper: "-1 + 2e-5"'), (X0, "x0: [0.1, -0.99999]"))
    rc, err = _run(tmp_path, capsys, text, "--real", "float")
    assert_located(rc, err, "s.yaml", "states[1]", "float cannot hold")
    gap32 = np.float32(-1 + 2e-5) - np.float32(-1)
    assert gap32 < 1024 * np.finfo(np.float32).eps  # fewer than 1024 units in the last place
    rc, err = _run(tmp_path, capsys, text)
    assert rc == 0, err  # double holds the same gap with room: 2e-5 >> 1024 ulp of double


@pytest.mark.parametrize("u_max,fragment", [("1e300", "overflows the float"), ("1e-300", "below the smallest normal float")])
def test_u_max_is_checked_for_float(tmp_path, capsys, u_max, fragment):
    text = BASE_DEPLOY.replace("U_MAX", u_max)
    rc, err = _run(tmp_path, capsys, text, "--real", "float")
    assert_located(rc, err, "s.yaml", "deployment.u_max", fragment)
    assert not (tmp_path / "out").exists()
    with np.errstate(over="ignore"):
        assert not np.isfinite(np.float32(1e300)) if u_max == "1e300" else np.float32(1e-300) == 0


def test_u_max_that_double_holds_generates(tmp_path, capsys):
    rc, err = _run(tmp_path, capsys, BASE_DEPLOY.replace("U_MAX", "1e300"))
    assert rc == 0, err
    line = next(ln for ln in (tmp_path / "out" / "example1_controller.h").read_text().splitlines()
                if ln.startswith("#define EXAMPLE1_U_MAX"))
    assert float(line.split("(")[1].rstrip(")")) == 1e300


BASE_DEPLOY = patched() + "deployment:\n  dt: 0.001\n  u_max: U_MAX\n"

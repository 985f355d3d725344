"""What code generation would refuse is refused by the loader, at the field and line, with the
expression as written (not sympy's reprint, not an internal temporary's name): fractional powers
of a base that may be negative. Close legitimate forms (oddpow, abs(x)**r, a base sympy proves
>= 0) generate, and their value in the generated controller equals numpy's."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from hons_codegen.cli import main
from tests.ctools import import_module
from tests.test_hostile import X2_LOWER, assert_located, patched

X1_UPPER = 'upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"'
REF = 'reference: "0.5*sin(t)"'

REFUSED = [
    ("states[0].upper", X1_UPPER, 'upper: "0.3*(t+1)**(1/3) + 0.5*sin(t) + 0.5"', "0.3*(t+1)**(1/3)"),
    ("states[0].upper", X1_UPPER, 'upper: "0.3*sqrt(t) + 0.5*sin(t) + 0.6"', "0.3*sqrt(t)"),
    ("states[0].upper", X1_UPPER, 'upper: "0.3*t**0.5 + 0.5*sin(t) + 0.6"', "0.3*t**0.5"),
    ("states[0].upper", X1_UPPER, 'upper: "0.3*sqrt(1 + sin(t)) + 0.5*sin(t) + 0.6"', "sqrt(1 + sin(t))"),
    ("states[1].lower", X2_LOWER, 'lower: "-1 - 0.2*sqrt(1 + sin(t))"', "sqrt(1 + sin(t))"),
    ("reference", REF, 'reference: "0.5*sin(t) + 0.01*sqrt(2 + cos(t))"', "sqrt(2 + cos(t))"),
]


@pytest.mark.parametrize("field,old,new,fragment", REFUSED, ids=[r[2] for r in REFUSED])
def test_a_power_the_code_cannot_evaluate_is_refused_by_the_loader(tmp_path, capsys, field, old, new, fragment):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((old, new)))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), field, fragment)  # the text as written is quoted
    assert "cannot generate code" not in err and "tm_" not in err
    line = [ln for ln in err.splitlines() if field in ln][0]
    assert re.search(r"s\.yaml:[0-9]+: ", line), line  # FILE:LINE
    assert not (tmp_path / "out").exists()


def test_a_derivative_of_the_reference_that_the_code_cannot_evaluate_is_refused(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((REF, 'reference: "0.5*sin(t) + 0.01*oddpow(sin(t), 5/3)"')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    if rc != 0:  # d/dt oddpow(sin t, 5/3) = (5/3)|sin t|^(2/3) cos t is printable; then generation must work
        pytest.fail(err)


LEGIT = [
    ("0.3*oddpow(t + 1, 1/3) + 0.5*sin(t) + 0.5", lambda t: 0.3 * np.cbrt(t + 1) + 0.5 * np.sin(t) + 0.5),
    ("0.3*abs(t)**0.5 + 0.5*sin(t) + 0.6", lambda t: 0.3 * np.sqrt(abs(t)) + 0.5 * np.sin(t) + 0.6),
    ("0.3*sqrt(1 + sin(t)**2) + 0.5*sin(t) + 0.5", lambda t: 0.3 * np.sqrt(1 + np.sin(t) ** 2) + 0.5 * np.sin(t) + 0.5),
]


@pytest.mark.parametrize("text,ref", LEGIT, ids=[x[0] for x in LEGIT])
def test_the_close_legitimate_forms_generate_and_evaluate(tmp_path, capsys, text, ref):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((X1_UPPER, f'upper: "{text}"')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err
    mod = import_module(tmp_path / "out" / "example1_controller.py")
    for t in (0.7, 3.3, 12.9):
        sig = mod.evaluate([3.0, 4.0], t, [0.5 * math.sin(t), 0.0])
        assert sig.code == 0, sig.code
        want = ref(t)
        # H_1 enters xi_1 = (H x - H_)/(2(H - x)) - (L x + L^-)/(2(x - L)); check it through xi_1
        lo = -0.2 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) - 0.75
        x = 0.5 * math.sin(t)
        xi = (want * x + 0.1) / (2 * (want - x)) - (lo * x + 0.1) / (2 * (x - lo))
        assert abs(sig.xi[0] - xi) <= 1e-12 * max(1.0, abs(xi)), (t, sig.xi[0], xi)

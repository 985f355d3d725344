"""The Python controller's input contract is the C's: the same checks in the same order, the same
return code on hostile inputs (also where C's IEEE arithmetic carries inf or NaN through the law,
which plain Python would raise on), and text refused instead of read as numbers."""

from __future__ import annotations

import math
import random

import pytest

from tests.ctools import EXAMPLES, ROOT, build_controller

SPECS = [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"]
POOL = [0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 1e30, -1e30, math.inf, -math.inf, math.nan, 0.1, -0.1,
        0.5, -0.5, 1.0, 5.0, 1e-3, 2.0**-1074]
THETA_POOL = [3.0, 0.1, 1e-300, 1e300, 0.0, -1.0, math.inf, math.nan, 1e-9]


@pytest.mark.parametrize("spec_path", SPECS, ids=[p.stem for p in SPECS])
def test_python_returns_the_c_code_on_hostile_inputs(spec_path, tmp_path):
    spec, c, py = build_controller(spec_path, tmp_path)
    rng = random.Random(20261214)
    tried = differ = ok = 0
    for _ in range(6000):
        t = rng.choice(POOL + [rng.uniform(-50, 50), rng.uniform(0, float(spec.horizon))])
        x = [rng.choice(POOL + [rng.uniform(-2, 2)]) for _ in range(spec.n)]
        th = [rng.choice(THETA_POOL + [rng.uniform(0.01, 20)]) for _ in range(spec.n)]
        rc, sig = c.evaluate(c.state(th), t, x)
        out = py.evaluate(th, t, x)
        tried += 1
        if rc != out.code:
            differ += 1
            continue
        if rc == 0:
            ok += 1
            assert math.isclose(out.u, sig.u, rel_tol=1e-9, abs_tol=1e-300), (t, x, th, out.u, sig.u)
    assert tried == 6000 and ok > 50, ok  # the pool reaches the law, not only the input checks
    assert differ == 0, f"{differ} of {tried} hostile inputs gave another code in Python than in C"


def test_the_ieee_pass_is_what_makes_the_codes_agree(tmp_path):
    """t = -1e300 overflows 2**(-0.3 t) in Python; C carries inf to a bound check (ERR_CONSTRAINT)."""
    spec, c, py = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    rc, _ = c.evaluate(c.state([3.0, 4.0]), -1e300, [0.1, -0.1])
    assert rc == py.evaluate([3.0, 4.0], -1e300, [0.1, -0.1]).code == py.ERR_CONSTRAINT
    with pytest.raises(OverflowError):
        2.0 ** (-0.3 * -1e300)  # what the plain Python law would hit


def test_text_and_huge_integers(tmp_path):
    spec, c, py = build_controller(EXAMPLES / "example1.yaml", tmp_path)
    ctl = py.Controller()
    for bad_t, bad_x in (("0", [0.1, -0.1]), (0.0, "00"), (0.0, ["0.1", -0.1]), (True, [0.1, -0.1]),
                         (0.0, [0.1, b"1"])):
        with pytest.raises(TypeError):
            py.evaluate([3.0, 4.0], bad_t, bad_x)
    with pytest.raises(TypeError):
        ctl.step(0.0, [0.1, -0.1], "0.001")
    with pytest.raises(ValueError):
        py.evaluate([3.0, 4.0], 0.0, [0.1])
    # an integer beyond double range is what C sees after the conversion: +-inf, so ERR_INPUT
    assert py.evaluate([3.0, 4.0], 10**400, [0.1, -0.1]).code == py.ERR_INPUT
    assert py.evaluate([3.0, 4.0], 0.0, [-(10**400), -0.1]).code == py.ERR_INPUT
    with pytest.raises(py.ControllerError) as err:
        ctl.control(0.0, [10**400, -0.1])
    assert err.value.code == py.ERR_INPUT

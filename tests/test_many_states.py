"""Many states: the cap on n is what the real type carries through the cascade (spec.limits.check_cascade),
and the n = 50 synthetic spec generates, builds strictly and agrees with the independent numpy law."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.errors import SpecErrors
from hons_codegen.spec import conditions
from hons_codegen.verify.checks import implementation as impl
from hons_codegen.verify.registry import Subject
from tests.ctools import ROOT, check_codegen
from tests.reference_law import reference
from tests.test_codegen import general_fns, spec_params

sys.path.insert(0, str(ROOT / "benchmarks"))
from make_synthetic import synthetic_spec  # noqa: E402


def high_gain(n: int, real: str = "double") -> bytes:
    """The synthetic spec with the paper's Example 1 gains (lambda1 15, a 0.1, delta 1)."""
    text = (synthetic_spec(n).replace("lambda1: 1\n", "lambda1: 15\n").replace("  a: 2\n", "  a: 0.1\n")
            .replace("delta: 5\n", "delta: 1\n"))
    return (text + f"codegen: {{real: {real}}}\n").encode()


def floor_bits(n: int) -> float:
    """log2 prod_(i<n) (lambda1 + phi_i)^(1/p_i) at Psi = a + 1/(4a), typed in from (40)/(50), (53)."""
    p_i = [float(eval(s)) for s in ["5/3", "1", "5/3", "7/5", "1", "9/7", "7/5", "1", "5/3", "1"]]  # noqa: S307
    p = max(p_i)
    psi = 0.1 + 1 / (4 * 0.1)
    bits = 0.0
    for i in range(n - 1):
        q = p_i[i % 10]
        P = p - q + 2
        phi = ((P - 1) * psi / (p + 1)) ** ((p + 1) / (P - 1)) * (q / ((P - 1) * 1.0)) ** (q / (P - 1))
        bits += math.log2(15 + phi) / q
    return bits


@pytest.mark.parametrize("real, bits", [("double", 53), ("float", 24)])
def test_the_cap_is_where_the_amplification_reaches_one_over_eps(real, bits):
    most = max(n for n in range(2, 40) if floor_bits(n) < bits)  # from the formula, not from the loader
    assert floor_bits(most) < bits - 0.5 and floor_bits(most + 1) > bits + 0.5  # no knife edge: 1/2 bit either side
    load_spec_bytes(f"ok{most}.yaml", high_gain(most, real))  # the most that fit loads
    with pytest.raises(SpecErrors) as ei:
        load_spec_bytes(f"over{most + 1}.yaml", high_gain(most + 1, real))
    (err,) = [e for e in ei.value.errors if e.field == "states"]
    assert err.line == 6 and f"2^{bits}" in err.message and f"at most {most} states fit" in err.message, err
    assert f"{most + 1} states are more than {real} can carry" in err.message


def test_beyond_the_cap_u_is_rounding_noise(monkeypatch):
    """What the rule refuses is really lost: past the cap the double law (CasADi) and a 30-digit
    sympy evaluation of the same law disagree in every digit of u; well inside it they agree."""
    monkeypatch.setattr(conditions, "check_cascade", lambda spec, add: None)
    errors = {}
    for n in (4, 19):
        subj = Subject.of(load_spec_bytes(f"hi{n}.yaml", high_gain(n)))
        f = impl.law_function(subj.derivation)
        errors[n] = [abs(float(f(t, x, th)[0]) - impl.sympy_law(subj.derivation, t, x, th)[0])
                     / (1 + abs(impl.sympy_law(subj.derivation, t, x, th)[0])) for t, x, th in impl._points(subj, 3, 1)]
    assert floor_bits(19) >= 53 > floor_bits(4)
    assert max(errors[4]) < 1e-6, errors
    assert min(errors[19]) > 1e-2 or any(math.isnan(v) for v in errors[19]), errors


def test_n50_builds_strictly_and_agrees_with_numpy():
    """n = 50 (the synthetic spec of benchmarks/make_synthetic.py): generated, compiled with the strict
    flags, C and Python against tests/reference_law.py at points near the law's manifold."""
    spec = load_spec_bytes("synth50.yaml", synthetic_spec(50).encode())
    bounds, yd = general_fns(spec)
    subj = Subject.of(spec, seed=5)
    pts = impl._points(subj, 6, 1)  # where to look (|e_i| <= 0.3); what to expect is the numpy law's
    amp = impl.amplification(subj.derivation)
    assert max(amp(*p) for p in pts) < 1e8  # so 1e-6 is 100 eps A and more: rounding, not a knife edge
    got = check_codegen(spec, pts, reference(spec_params(spec), bounds, yd), rtol=1e-6, min_compared=len(pts))
    assert got.compared == len(pts)
    assert np.isfinite([p[1] for p in pts]).all()

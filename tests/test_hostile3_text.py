"""The proofs are about the text as written over the whole horizon, not at sample times: an
expression of t whose sympy form differs from the text only between the old four sample times
(sympy reads ``tanh(16 + 0*t)`` as ``tanh(16)`` and then ``atan(acos(tanh(16)))`` as exactly 0; it
is 2.25e-7) is refused at its field and line, with the part as written and a time interval; the
interval holds a point where mpmath at 50 digits, evaluating the text itself, differs from sympy's
form. Close variants whose difference stays below the tolerance (or outside the horizon) load."""

from __future__ import annotations

import re
from pathlib import Path

import mpmath
import pytest
import sympy as sp

from hons_codegen.budget import BudgetExceeded
from hons_codegen.cli import main
from hons_codegen.spec.expressions import T, parse
from tests.test_hostile import X2_LOWER, X2_UPPER, assert_located, patched
from tests.test_hostile2_source import mp_value

OLD_SAMPLE_T = ("0.375", "1.625", "4.8125", "13.5")  # where the earlier check compared the two readings
HIDDEN = "1e7*atan(acos(tanh(16 + 0*t)))"  # 2.25 as written, 0 as sympy reads it; t keeps it out of the constant check

REFUSED = [
    ("states[1].lower", X2_LOWER, f'lower: "-1 - {HIDDEN}*exp(-100*(t-3)**2)"',
     f"-1 - {HIDDEN}*exp(-100*(t-3)**2)"),
    ("states[1].upper", X2_UPPER, f'upper: "1.5 - 2**(-0.3*t) + 0.01*{HIDDEN}*exp(-100*(t-7)**2)"',
     f"1.5 - 2**(-0.3*t) + 0.01*{HIDDEN}*exp(-100*(t-7)**2)"),
    ("reference", 'reference: "0.5*sin(t)"', 'reference: "0.5*sin(t) + 1e5*atan(acos(tanh(16 + t - t)))*exp(-100*(t-10)**2)"',
     "0.5*sin(t) + 1e5*atan(acos(tanh(16 + t - t)))*exp(-100*(t-10)**2)"),
]


def _form(text: str) -> sp.Expr:
    return parse(text, {"t": T})


def _differs(text: str, t: mpmath.mpf) -> bool:
    """mpmath's 50-digit value of the text against sympy's form at t, beyond half the tolerance
    (2^-51·|form| + 2^-65: a margin of 2 below what the loader refused)."""
    with mpmath.workdps(50):
        v = mp_value(text, mpmath.nstr(t, 50))
        f = sp.N(_form(text).subs(T, sp.Rational(mpmath.nstr(t, 50))), 50)
        f = mpmath.mpf(str(f))
        return v is not None and abs(v - f) > mpmath.mpf(2) ** -51 * abs(f) + mpmath.mpf(2) ** -65


@pytest.mark.parametrize("field,old,new,text", REFUSED, ids=[r[0] for r in REFUSED])
def test_a_difference_between_the_old_sample_times_is_refused_with_its_place(tmp_path, capsys, field, old, new,
                                                                             text):
    for at in OLD_SAMPLE_T:  # the four samples see no difference: the old check accepted these
        assert not _differs(text, mpmath.mpf(at))
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((old, new)))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), field, "differs from the text as written")
    line = [ln for ln in err.splitlines() if f" {field}:" in ln][0]
    want = 1 + spec.read_text().splitlines().index(next(ln for ln in spec.read_text().splitlines() if new in ln))
    assert f"s.yaml:{want}: {field}:" in line, line  # FILE:LINE: FIELD, the line of the expression
    assert "atan(acos(tanh(16 + " in line  # the part as written
    assert not (tmp_path / "out").exists()
    m = re.search(r"on t in \[([-+0-9.e]+), ([-+0-9.e]+)\]: at t = ([-+0-9.e]+)", line)
    assert m, line
    a, b, at = (mpmath.mpf(x) for x in m.groups())
    assert a <= at <= b and 0 <= a and b <= 20
    with mpmath.workdps(50):  # the interval holds a point where the text and sympy's form really differ
        assert any(_differs(text, x) for x in (at, a, b, (a + b) / 2)), line


LEGIT = [
    # the same hidden constant, but its bump lies beyond the horizon [0, 20]: below 1e-4000 on it
    (X2_LOWER, f'lower: "-1 - {HIDDEN}*exp(-100*(t-30)**2)"'),
    # a constant sympy evaluates rightly, under the same bump
    (X2_LOWER, 'lower: "-1 - 0.1*atan(acos(tanh(1.6 + 0*t)))*exp(-100*(t-3)**2)"'),
    # the hidden constant scaled to 2.25e-27: far below double's tolerance (2^-64 absolute at least)
    (X2_UPPER, 'upper: "1.5 - 2**(-0.3*t) + 1e-20*atan(acos(tanh(16 + 0*t)))*sin(t)"'),
    # kinks (odd powers and abs at 0) inside and at the end of the horizon
    ('reference: "0.5*sin(t)"', 'reference: "0.5*sin(t) + 0.01*oddpow(sin(t), 5/3)"'),
    (X2_UPPER, 'upper: "1.5 - 2**(-0.3*t) + 0.1*abs(t)**0.5"'),
]


@pytest.mark.parametrize("old,new", LEGIT, ids=[x[1] for x in LEGIT])
def test_a_close_legitimate_variant_loads(tmp_path, capsys, old, new):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((old, new)))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err


def test_a_difference_above_the_tolerance_is_refused(tmp_path, capsys):
    """The close variant of the 1e-20 case above, scaled to 2.25e-12: 2500 times the tolerance."""
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((X2_UPPER, 'upper: "1.5 - 2**(-0.3*t) + 1e-5*atan(acos(tanh(16 + 0*t)))*sin(t)"')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, capsys.readouterr().err, str(spec), "states[1].upper", "differs from the text as written")


def test_the_tolerance_is_the_real_types(tmp_path, capsys):
    """2.25e-12·sin(t): 2500 times double's tolerance (2^-50·|v| + 2^-64) but below float's least one
    (2^-30, 9.3e-10, 400 times as large): refused for double, loads with --real float."""
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((X2_UPPER, 'upper: "1.5 - 2**(-0.3*t) + 1e-5*atan(acos(tanh(16 + 0*t)))*sin(t)"')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out"), "--real", "float"])
    assert rc == 0, capsys.readouterr().err


def test_the_disturbance_is_proven_over_the_horizon_too(tmp_path, capsys):
    from tests.test_robust import SPEC_TEXT

    text = SPEC_TEXT.replace("horizon: 1\n", "horizon: 20\n")
    new = f'disturbance: "0.5*sin(3*t) + 0.1*{HIDDEN}*exp(-100*(t-10)**2)"'
    spec = tmp_path / "d.yaml"
    spec.write_text(text.replace('disturbance: "0.5*sin(3*t)"', new))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "deployment.disturbance", "differs from the text as written")
    spec.write_text(text.replace('disturbance: "0.5*sin(3*t)"', new.replace("t-10", "t-30")))  # beyond the horizon
    assert main(["generate", str(spec), "-o", str(tmp_path / "out")]) == 0, capsys.readouterr().err


def test_when_the_proof_cannot_finish_the_spec_is_refused_saying_so(tmp_path, capsys, monkeypatch):
    from hons_codegen.spec import text_proof

    spec = tmp_path / "s.yaml"
    spec.write_text(patched())
    monkeypatch.setattr(text_proof, "MAX_CELLS", 2)  # the proof's own cell budget
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), None, "the proof's budget ran out")
    assert "could not prove that sympy's reading" in err and not (tmp_path / "out").exists()


def test_a_horizon_too_long_to_prove_is_refused_saying_the_budget_ran_out(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched(("horizon: 20", "horizon: 1000000"), ("simulation:\n", "simulation:\n  output_dt: 1\n")))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "states[0].lower", "the proof's budget ran out")
    assert "could not prove that sympy's reading" in err and not (tmp_path / "out").exists()


def test_when_the_loaders_budget_runs_out_in_the_proof_the_message_says_so(tmp_path, capsys, monkeypatch):
    from hons_codegen.spec import text_proof

    def ran_out(*args, **kwargs):
        raise BudgetExceeded("wall-clock budget exceeded")

    spec = tmp_path / "s.yaml"
    spec.write_text(patched())
    monkeypatch.setattr(text_proof, "prove_positive_fn", ran_out)
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), None, "time budget ran out")
    assert "sympy's reading" in err and "text as written" in err and not (tmp_path / "out").exists()


@pytest.mark.parametrize("path", sorted(Path("examples").glob("*.yaml")), ids=lambda p: p.name)
def test_every_example_loads_and_each_of_its_expressions_of_t_is_proven(path, monkeypatch):
    from hons_codegen.derive.load import load_spec
    from hons_codegen.spec import text_proof

    seen = []
    real = text_proof.prove_text

    def spy(tree, form, window, kind):
        res = real(tree, form, window, kind)
        seen.append(res.status)
        return res

    monkeypatch.setattr(text_proof, "prove_text", spy)
    load_spec(path)
    assert seen and set(seen) == {"proven"}, seen

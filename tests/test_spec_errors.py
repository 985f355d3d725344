"""Bad specs: each gives exit code 2, a message naming file, field and line, and writes nothing."""

from __future__ import annotations

import re

import pytest

from hons_codegen.cli import main
from tests.ctools import EXAMPLES

BASE = (EXAMPLES / "example1.yaml").read_text()


def line_of(text: str, needle: str) -> int:
    for k, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return k
    raise AssertionError(f"{needle!r} not in spec")


# (id, old text, new text, field named in the message, message fragment, line anchor or None)
CASES = [
    ("unknown-top-key", "horizon: 20", "horizon: 20\ncolour: red", "colour", "unknown key 'colour'", "colour: red"),
    ("unknown-state-key", "    p: 3\n    lower: \"-1", "    p: 3\n    P: 3\n    lower: \"-1", "states[1].P",
     "unknown key 'P'", "    P: 3"),
    ("wrong-length", "gamma: [10, 30]", "gamma: [10, 30, 5]", "design.gamma", "expected one number per step (2), got 3",
     "gamma: [10, 30, 5]"),
    ("even-power", "  - name: x2\n    p: 3", "  - name: x2\n    p: 2", "states[1].p", "odd rational >= 1", "    p: 2"),
    ("power-below-one", "  - name: x2\n    p: 3", "  - name: x2\n    p: \"1/3\"", "states[1].p", "odd rational >= 1",
     "p: \"1/3\""),
    ("power-not-a-ratio", "  - name: x2\n    p: 3", "  - name: x2\n    p: \"x/3\"", "states[1].p",
     "not an integer or a ratio", "p: \"x/3\""),
    ("zero-gain", "lambda1: 15", "lambda1: 0", "design.lambda1", "expected a positive number", "lambda1: 0"),
    ("negative-gain-in-list", "sigma: 1", "sigma: [-1, 1]", "design.sigma[0]", "expected a positive number",
     "sigma: [-1, 1]"),
    ("g-lower-zero", "g_lower: 2", "g_lower: 0", "design.g_lower", "expected a positive number", "g_lower: 0"),
    ("theta0-zero", "theta0: [3, 4]", "theta0: [3, 0]", "design.theta0[1]", "expected a positive number",
     "theta0: [3, 0]"),
    ("number-as-text", "lambda2: 5", "lambda2: five", "design.lambda2", "expected a number", "lambda2: five"),
    ("bounds-cross", "upper: \"1.5 - 2**(-0.3*t)\"", "upper: \"-1.5\"", "states[1]", "boundaries of x2 cross",
     "  - name: x2"),
    ("bounds-cross-between-grid-points", "upper: \"1.5 - 2**(-0.3*t)\"",
     "upper: \"1.5 - 2**(-0.3*t) - 2.8*exp(-10000*(t - 7.31)**2)\"", "states[1]", "boundaries of x2 cross (lower >= upper) at t = 7.305",
     "  - name: x2"),
    ("x0-outside", "x0: [0.1, -0.1]", "x0: [0.9, -0.1]", "plant.x0[0]", "x0 = 0.9 is not strictly inside the upper",
     "x0: [0.9, -0.1]"),
    ("yd-outside-printed-paper", "lower: \"-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75\"",
     "lower: \"-0.2*2**(-0.3*t) - 0.5*sin(t) - 0.75\"", "reference", "reaches the lower bound of x1 at t = 4.129",
     "reference:"),
    ("condition-15", "    L_bar: 0.1\n    H_under: -0.1\n  - name: x2", "    L_bar: -0.5\n    H_under: -0.1\n  - name: x2",
     "states[0].L_bar", "(15) fails", "    L_bar: -0.5"),
    ("r2-below-limit", "r2: 3", "r2: 2", "design.r2", "must exceed max(1, (3/2 + p)/P_1) = 9/4", "r2: 2"),
    ("bad-name", "name: example1", "name: my-ctrl", "name", "not usable as a C and Python identifier",
     "name: my-ctrl"),
    ("missing-field", "horizon: 20\n", "", "horizon", "required field is missing", None),
    ("duplicate-key", "horizon: 20", "horizon: 20\nhorizon: 30", "horizon", "duplicate key", "horizon: 30"),
    ("invalid-yaml", "horizon: 20", "horizon: [20", "", "not valid YAML", None),
    ("not-finite-number", "horizon: 20", "horizon: 1e400", "horizon", "not finite", "horizon: 1e400"),
    ("piece-without-until", "    lower: \"-1 - 0.2*sin(t + 5)\"\n    upper: \"1.5 - 2**(-0.3*t)\"",
     "    bounds:\n      - lower: -inf\n      - lower: \"-1 - 0.2*sin(t + 5)\"", "states[1].bounds[0].until",
     "needs 'until'", "      - lower: -inf"),
    # --- untrusted expression text (the whitelist of hons_codegen/spec/expressions.py)
    ("expr-import", "reference: \"0.5*sin(t)\"", "reference: \"__import__('os').system('touch /tmp/pwned')\"",
     "reference", "only calls of the listed functions", "reference:"),
    ("expr-attribute", "reference: \"0.5*sin(t)\"", "reference: \"t.real\"", "reference",
     "Attribute is not allowed", "reference:"),
    ("expr-lambda", "reference: \"0.5*sin(t)\"", "reference: \"(lambda: 1)()\"", "reference",
     "only calls of the listed functions", "reference:"),
    ("expr-comprehension", "reference: \"0.5*sin(t)\"", "reference: \"[t for t in (1, 2)]\"", "reference",
     "ListComp is not allowed", "reference:"),
    ("expr-string", "reference: \"0.5*sin(t)\"", "reference: \"'abc'\"", "reference",
     "only numbers are allowed as literals", "reference:"),
    ("expr-unknown-function", "reference: \"0.5*sin(t)\"", "reference: \"0.5*sinc(t)\"", "reference",
     "unknown function 'sinc'", "reference:"),
    ("expr-huge-power", "reference: \"0.5*sin(t)\"", "reference: \"9**9**9\"", "reference", "too large",
     "reference:"),
    ("expr-caret", "reference: \"0.5*sin(t)\"", "reference: \"t^2\"", "reference", "write powers as '**'",
     "reference:"),
    ("expr-unknown-name", "reference: \"0.5*sin(t)\"", "reference: \"0.5*sin(y)\"", "reference",
     "unknown name 'y'", "reference:"),
    ("expr-state-in-bound", "upper: \"1.5 - 2**(-0.3*t)\"", "upper: \"1.5 - x1\"", "states[1].upper",
     "unknown name 'x1'", "upper: \"1.5 - x1\""),
    ("expr-syntax", "reference: \"0.5*sin(t)\"", "reference: \"0.5*sin(t\"", "reference", "not a valid expression",
     "reference:"),
    ("expr-inf-inside", "reference: \"0.5*sin(t)\"", "reference: \"inf - t\"", "reference",
     "'inf' is allowed only as a whole boundary", "reference:"),
    ("expr-plant-unknown-state", "f: [\"sin(x1)*exp(-0.5*x2)\", \"x1*x2**2\"]", "f: [\"sin(x1)*exp(-0.5*x3)\", \"x1\"]",
     "plant.f[0]", "unknown name 'x3'", "  f: ["),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_spec(case, tmp_path, capsys):
    cid, old, new, field, fragment, anchor = case
    assert old in BASE, f"{cid}: patch does not apply"
    text = BASE.replace(old, new, 1)
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    rc = main(["generate", str(spec), "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err
    assert str(spec) in err
    assert fragment in err, err
    if field:
        assert re.search(rf"{re.escape(str(spec))}(:\d+)?: {re.escape(field)}:", err), err
    if anchor is not None:
        assert f"{spec}:{line_of(text, anchor)}:" in err, err
    assert not out.exists(), "nothing may be written for a bad spec"


def test_at_least_fifteen_cases():
    assert len(CASES) >= 15


def test_bad_spec_leaves_existing_output_untouched(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    (out / "example1_controller.c").write_text("old")
    spec = tmp_path / "bad.yaml"
    spec.write_text(BASE.replace("r2: 3", "r2: 1"))
    assert main(["generate", str(spec), "-o", str(out)]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["example1_controller.c", "keep.txt"]
    assert (out / "example1_controller.c").read_text() == "old"


def test_several_errors_reported_at_once(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text(BASE.replace("lambda1: 15", "lambda1: -1").replace("g_lower: 2", "g_lower: 0"))
    assert main(["generate", str(spec), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "design.lambda1" in err and "design.g_lower" in err


def test_a_misspelt_key_does_not_hide_the_other_problems(tmp_path, capsys):
    """The four problems a new user met one run at a time (a misspelt key, an even p, x(0) outside
    its bound, r2 too small) come in one run, each with its line; the misspelt key's value is read
    under the key it misspells, so the checks that need it still run."""
    text = (BASE.replace("  lambda1: 15", "  lamda1: 15").replace("  - name: x1\n    p: 3", "  - name: x1\n    p: 2")
            .replace("x0: [0.1, -0.1]", "x0: [5, -0.1]").replace("  r2: 3", "  r2: 0.5"))
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    out = tmp_path / "o"
    assert main(["generate", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    want = {"design.lamda1": "  lamda1: 15", "states[0].p": "    p: 2", "design.r2": "  r2: 0.5",
            "plant.x0[0]": "x0: [5, -0.1]"}
    for field, anchor in want.items():
        hit = [ln for ln in lines if f":{line_of(text, anchor)}: {field}:" in ln]
        assert hit, (field, err)
    assert "did you mean 'lambda1'" in err and "design.lambda1: required" not in err
    assert len(lines) == 4 and not out.exists()


def test_an_unknown_key_alone_is_still_an_error(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text(BASE.replace("  lambda1: 15", "  lamda1: 15"))  # otherwise a good spec
    assert main(["generate", str(spec), "-o", str(tmp_path / "o")]) == 2
    assert "did you mean 'lambda1'" in capsys.readouterr().err


def _errors(err: str) -> dict[str, int]:
    """field -> line of every ``error:`` line the CLI printed."""
    out = {}
    for ln in err.splitlines():
        m = re.match(r"error: [^:]+:(\d+): ([^:]+):", ln)
        if m:
            out[m.group(2)] = int(m.group(1))
    return out


# (field, its line in Example 1, the text it becomes): a value of the wrong type, or a leaf left out
WRONG = [
    ("design.lambda2", "  lambda2: 5", "  lambda2: five"),
    ("design.gamma", "  gamma: [10, 30]", "  gamma: {a: 1}"),
    ("horizon", "horizon: 20", "horizon: [20]"),
    ("states[1].L_bar", "    L_bar: 0.1\n    H_under: -0.1\ndesign", "    L_bar: small\n    H_under: -0.1\ndesign"),
    ("plant.x0", "  x0: [0.1, -0.1]", "  x0: 0.1"),
    ("design.r2", "  r2: 3", "  r2: true"),
]


@pytest.mark.parametrize(("field", "old", "new"), WRONG, ids=[w[0] for w in WRONG])
def test_a_value_of_the_wrong_type_does_not_hide_the_other_fields_problems(field, old, new, tmp_path, capsys):
    """The wrong value is held (read as a placeholder, never judged), so every other field is still
    read and its problems come in the same run, each on its own line; the conditions over the
    horizon are not judged on a placeholder, and the output says so."""
    assert BASE.count(old) == 1
    others = {"states[0].p": ("  - name: x1\n    p: 3", "  - name: x1\n    p: 2", "    p: 2"),
              "design.g_lower": ("  g_lower: 2", "  g_lower: -2", "  g_lower: -2"),
              "colour": ("name: example1\n", "name: example1\ncolour: red\n", "colour: red")}
    text = BASE.replace(old, new)
    for _, (a, b, _) in others.items():
        text = text.replace(a, b)
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    out = tmp_path / "o"
    assert main(["generate", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    got = _errors(err)
    anchor = new.split("\n")[0]
    want = {field: line_of(text, anchor), **{f: line_of(text, a) for f, (_, _, a) in others.items()}}
    assert got == want, err
    assert "Traceback" not in err and "note: the conditions over the horizon" in err and not out.exists()


def test_a_held_value_is_not_judged_and_the_conditions_wait(tmp_path, capsys):
    """x(0) outside its bound is a condition: with a value that cannot be read it is not judged
    (it would be judged with a placeholder); with that value fixed it is."""
    text = BASE.replace("  lambda2: 5", "  lambda2: five").replace("x0: [0.1, -0.1]", "x0: [5, -0.1]")
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    assert main(["generate", str(spec), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert set(_errors(err)) == {"design.lambda2"} and "note:" in err
    spec.write_text(text.replace("lambda2: five", "lambda2: 5"))
    assert main(["generate", str(spec), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert set(_errors(err)) == {"plant.x0[0]"} and "note:" not in err


def test_the_api_carries_the_held_problems(tmp_path):
    import hons_codegen as hc

    spec = tmp_path / "bad.yaml"
    text = BASE.replace("  lambda2: 5", "  lambda2: five").replace("  g_lower: 2", "  g_lower: -2")
    spec.write_text(text)
    with pytest.raises(hc.SpecError) as exc:
        hc.load(spec)
    assert {(p.field, p.line) for p in exc.value.problems} == {
        ("design.lambda2", line_of(text, "lambda2: five")), ("design.g_lower", line_of(text, "g_lower: -2"))}


def test_missing_file_and_bad_arguments(tmp_path, capsys):
    assert main(["generate", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "o")]) == 2
    assert "cannot read the spec file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["generate"])
    assert exc.value.code == 2

"""Bad deployment input: exit 2, the file, the field and its line; nothing run, nothing written.

The line each message must name is found here by searching the edited text for the edited value
(not taken from the tool), and every command that reads the spec is held to it.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from hons_codegen.cli import main
from tests.ctools import EXAMPLES

DEPLOY = EXAMPLES / "deploy" / "example1.yaml"
BASE = DEPLOY.read_text()
TUNE_BLOCK = "  error_max: 0.15\n  tune:\n    search:\n"


def line_of(text: str, needle: str) -> int:
    hits = [k for k, line in enumerate(text.splitlines(), start=1) if needle in line]
    assert len(hits) == 1, f"{needle!r} is on lines {hits}"
    return hits[0]


# (id, old text, new text, field named in the message, message fragment, line anchor)
CASES = [
    ("dt-negative", "dt: 0.001 ", "dt: -0.001 ", "deployment.dt", "expected a positive number", "dt: -0.001"),
    ("dt-zero", "dt: 0.001 ", "dt: 0 ", "deployment.dt", "expected a positive number", "dt: 0 "),
    ("dt-beyond-horizon", "dt: 0.001 ", "dt: 25 ", "deployment.dt", "longer than the horizon", "dt: 25"),
    ("u-max-zero", "u_max: 20 ", "u_max: 0 ", "deployment.u_max", "expected a positive number", "u_max: 0"),
    ("u-max-negative", "u_max: 20 ", "u_max: -5 ", "deployment.u_max", "expected a positive number", "u_max: -5"),
    ("noise-negative", "noise_std: 1e-3 ", "noise_std: [1e-3, -1e-3] ", "deployment.noise_std[1]",
     "standard deviation >= 0", "noise_std: [1e-3, -1e-3]"),
    ("box-empty", "x0_box: 0.02 ", "x0_box: [[0.2, 0.1], 0.02] ", "deployment.x0_box[0]",
     "the box is empty: low 0.2 > high 0.1", "x0_box: [[0.2, 0.1]"),
    ("box-half-width-negative", "x0_box: 0.02 ", "x0_box: -0.02 ", "deployment.x0_box", "half-width >= 0",
     "x0_box: -0.02"),
    ("box-outside-upper-x1", "x0_box: 0.02 ", "x0_box: [[0.1, 0.9], 0.02] ", "deployment.x0_box",
     "the initial box of x1 [0.1, 0.9] is not strictly inside its upper bound at t = 0 (upper = 0.8)",
     "x0_box: [[0.1, 0.9]"),
    ("box-outside-upper-x2", "x0_box: 0.02 ", "x0_box: 0.65 ", "deployment.x0_box",
     "the initial box of x2 [-0.75, 0.55] is not strictly inside its upper bound at t = 0 (upper = 0.5)",
     "x0_box: 0.65"),
    ("uncertainty-empty", "uncertainty: {k: [0.9, 1.1]}", "uncertainty: {k: [1.1, 0.9]}", "deployment.uncertainty.k",
     "the range is empty: low 1.1 > high 0.9", "uncertainty: {k: [1.1, 0.9]}"),
    ("uncertainty-not-a-pair", "uncertainty: {k: [0.9, 1.1]}", "uncertainty: {k: [0.9]}", "deployment.uncertainty.k",
     "expected [low, high]", "uncertainty: {k: [0.9]}"),
    ("uncertainty-unknown-parameter", "uncertainty: {k: [0.9, 1.1]}", "uncertainty: {gain: [0.9, 1.1]}",
     "deployment.uncertainty.gain", "unknown plant parameter 'gain' (known: k)", "uncertainty: {gain:"),
    ("delay-3", "delay: 0", "delay: 3", "deployment.delay", "0, 1 or 2", "delay: 3"),
    ("error-after-beyond-horizon", "error_after: 5", "error_after: 20", "deployment.error_after",
     "expected 0 <= error_after < horizon (20)", "error_after: 20"),
    ("tune-range-empty", "  error_max: 0.15", TUNE_BLOCK + "      lambda1: {low: 5, high: 1}",
     "deployment.tune.search.lambda1", "the range is empty: low 5 > high 1", "lambda1: {low: 5"),
    ("tune-range-not-positive", "  error_max: 0.15", TUNE_BLOCK + "      delta: {low: 0, high: 80}",
     "deployment.tune.search.delta.low", "expected a positive number", "delta: {low: 0"),
    ("tune-key-not-tunable", "  error_max: 0.15", TUNE_BLOCK + "      horizon: {low: 1, high: 5}",
     "deployment.tune.search.horizon", "'horizon' is not a design parameter tune can search", "horizon: {low: 1"),
    ("tune-fuzzy-not-tunable", "  error_max: 0.15", TUNE_BLOCK + "      fuzzy: 3",
     "deployment.tune.search.fuzzy", "is not a design parameter", "fuzzy: 3"),
]


def run(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's own errors: exit 2 with the usage
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("command", ["robust", "tune", "generate"])
@pytest.mark.parametrize(("case_id", "old", "new", "field", "fragment", "anchor"), CASES, ids=[c[0] for c in CASES])
def test_bad_deployment(tmp_path: Path, command, case_id, old, new, field, fragment, anchor):
    assert BASE.count(old) == 1, f"{case_id}: {old!r} not once in {DEPLOY}"
    text = BASE.replace(old, new)
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    argv = {"robust": ["robust", spec, "--cases", "1", "--workers", "0", "--json", out],
            "tune": ["tune", spec, "-o", out, "--budget", "1", "--cases", "1", "--workers", "0"],
            "generate": ["generate", spec, "-o", out]}[command]
    rc, stdout, stderr = run(*argv)
    assert rc == 2, stdout + stderr
    line = line_of(text, anchor)
    assert f"{spec}:{line}: {field}: " in stderr, stderr
    assert fragment in stderr, stderr
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["bad.yaml"]


def test_base_spec_is_good(tmp_path):
    """The control: the unedited spec passes the same gate (a case above fails only by its edit)."""
    rc, out, err = run("generate", DEPLOY, "-o", tmp_path / "out")
    assert rc == 0, err


@pytest.mark.parametrize("command", ["robust", "tune"])
def test_spec_without_deployment(tmp_path, command):
    spec = EXAMPLES / "example1.yaml"
    assert "deployment:" not in spec.read_text()
    argv = ["robust", spec, "--workers", "0"] if command == "robust" else ["tune", spec, "-o", tmp_path / "t.yaml"]
    rc, _, err = run(*argv)
    assert rc == 2
    assert f"{spec}: deployment: the spec has no deployment section" in err
    assert not (tmp_path / "t.yaml").exists()


def test_simulate_case_without_deployment():
    rc, _, err = run("simulate", EXAMPLES / "example1.yaml", "--case", "0", "--quiet")
    assert rc == 2 and "--case" in err and "no deployment section" in err


OPTION_CASES = [
    (["robust", "--cases", "0"], "--cases", "expected 1 to 1000000 cases, got 0"),
    (["robust", "--cases", "-3"], "--cases", "got -3"),
    (["robust", "--cases", "1000001"], "--cases", "got 1000001"),
    (["robust", "--cases", "x"], "--cases", "invalid int value: 'x'"),
    (["robust", "--seed", "-1"], "--seed", "expected a seed >= 0, got -1"),
    (["robust", "--seed", "1.5"], "--seed", "invalid int value"),
    (["robust", "--workers", "-1"], "--workers", "expected 0 to 256 workers, got -1"),
    (["robust", "--workers", "257"], "--workers", "got 257"),
    (["robust", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler", "not allowed with argument"),
    (["tune", "-o", "{out}", "--budget", "0"], "--budget", "expected 1 to 100000, got 0"),
    (["tune", "-o", "{out}", "--cases", "0"], "--cases", "got 0"),
    (["tune", "-o", "{out}", "--validate", "-1"], "--validate", "got -1"),
    (["tune", "-o", "{out}", "--workers", "-2"], "--workers", "got -2"),
    (["tune", "-o", "{out}", "--dt", "0"], "--dt", "expected a positive number"),
    (["tune", "-o", "{out}", "--u-max", "-1"], "--u-max", "expected a positive number"),
    (["tune", "-o", "{out}", "--dt-sweep", "0.001,fast"], "--dt-sweep", "separated by commas"),
    (["tune", "-o", "{out}", "--max-saturation", "1.5"], "--max-saturation", "expected a fraction in [0, 1]"),
    (["simulate", "--case", "-1"], "--case", "expected a case index and a seed >= 0"),
    (["simulate", "--case", "0", "--seed", "-4"], "--case", "got 0 and -4"),
]


@pytest.mark.parametrize(("argv", "option", "fragment"), OPTION_CASES, ids=[" ".join(c[0]) for c in OPTION_CASES])
def test_bad_option(tmp_path, argv, option, fragment):
    out = tmp_path / "tuned.yaml"
    full = [argv[0], DEPLOY, *[a.replace("{out}", str(out)) for a in argv[1:]]]
    if argv[0] == "robust":
        full += ["--json", tmp_path / "r.json"]
    if argv[0] == "simulate":
        full += ["--quiet"]
    rc, stdout, stderr = run(*full)
    assert rc == 2, stdout + stderr
    assert option in stderr and fragment in stderr, stderr
    assert not out.exists() and not (tmp_path / "r.json").exists()

"""codegen.caller_signals in the spec is the same as generate --caller-signals; bad names exit 2."""

from __future__ import annotations

import subprocess
import sys

from tests.ctools import EXAMPLES, ROOT


def _gen(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hons_codegen", "generate", *args], capture_output=True, text=True,
                          cwd=ROOT)


def _with_codegen(tmp_path, line: str):
    text = (EXAMPLES / "example1.yaml").read_text()
    assert "\ncodegen:" not in text
    p = tmp_path / "example1.yaml"
    p.write_text(text + f"codegen: {line}\n")
    return p


def test_spec_key_equals_the_option(tmp_path):
    spec = _with_codegen(tmp_path, "{caller_signals: [reference, x1]}")
    assert _gen(str(spec), "-o", str(tmp_path / "a")).returncode == 0
    assert _gen(str(EXAMPLES / "example1.yaml"), "-o", str(tmp_path / "b"), "--caller-signals",
                "reference,x1").returncode == 0
    for name in ("example1_controller.c", "example1_controller.h", "example1_controller.py"):
        a, b = ((tmp_path / "a" / name).read_text().splitlines(),
                (tmp_path / "b" / name).read_text().splitlines())
        body = lambda lines: [ln for ln in lines if "sha256" not in ln and "spec:" not in ln]  # noqa: E731
        assert body(a) == body(b), name
    assert "example1_inputs" in (tmp_path / "a" / "example1_controller.h").read_text()
    # and --check of the folder written from the spec key finds no drift
    assert _gen(str(spec), "-o", str(tmp_path / "a"), "--check").returncode == 0


def test_bad_caller_signal_name_is_located(tmp_path):
    spec = _with_codegen(tmp_path, "{caller_signals: [reference, x7]}")
    proc = _gen(str(spec), "-o", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert "codegen.caller_signals[1]" in proc.stderr and "x7" in proc.stderr
    assert f"{spec}:" in proc.stderr and not (tmp_path / "out").exists()

"""A report path that cannot be written is a located exit 2 for every command, never a traceback."""

from __future__ import annotations

import subprocess
import sys

from tests.ctools import EXAMPLES, ROOT

BAD = "/proc/hons-no-such-dir/report.json"  # /proc refuses new folders


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hons_codegen", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def test_robust_and_simulate_json_unwritable():
    spec = str(EXAMPLES / "tuned" / "example1.yaml")
    for args in (("robust", spec, "--cases", "1", "--workers", "0", "--quiet", "--json", BAD),
                 ("simulate", spec, "--horizon", "0.5", "--quiet", "--json", BAD)):
        proc = _run(*args)
        assert proc.returncode == 2, proc.stderr
        assert "Traceback" not in proc.stderr and "--json" in proc.stderr and "cannot write" in proc.stderr


def test_tune_json_unwritable(tmp_path):
    proc = _run("tune", str(EXAMPLES / "deploy" / "example1.yaml"), "-o", str(tmp_path / "t.yaml"), "--budget", "1",
                "--cases", "1", "--validate", "0", "--workers", "0", "--quiet", "--json", BAD)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "--json" in proc.stderr and "cannot write" in proc.stderr

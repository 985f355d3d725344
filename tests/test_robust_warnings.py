"""robust warns when design.g_lower does not cover the plants it draws (Assumption 1): judged
against the closed form of the tuned Example 1's g_2 = k (3 - cos x1 cos x2), whose least value
over any x is 2 k_min."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.ctools import EXAMPLES, ROOT

TUNED = EXAMPLES / "tuned" / "example1.yaml"  # g_lower 1.6, k in [0.9, 1.1]: least g_2 = 1.8


def _robust(*extra: str) -> tuple[dict, str]:
    proc = subprocess.run([sys.executable, "-m", "hons_codegen", "robust", str(TUNED), "--cases", "2", "--workers",
                           "0", "--json", "-", *extra], capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert proc.returncode in (0, 1), proc.stderr
    return json.loads(proc.stdout), proc.stderr


@pytest.mark.parametrize("factor", [1.0, 3.0])
def test_robust_warns_when_g_lower_does_not_cover_the_drawn_range(factor):
    k_lo = 1.0 - 0.1 * factor  # k's range [0.9, 1.1] widened about its centre
    least = 2.0 * k_lo  # min over x of k (3 - cos x1 cos x2), at cos x1 cos x2 = 1
    doc, err = _robust(*(["--scale", f"uncertainty={factor:g}"] if factor != 1 else []))
    covered = least >= 1.6 + 0.05  # a margin either way: 1.8 against 1.6, 1.4 against 1.6
    if covered:
        assert doc["warnings"] == [] and "warning" not in err
    else:
        (w,) = doc["warnings"]
        assert "design.g_lower = 1.6" in w and "k in [0.7, 1.3]" in w and "not a proof" in w
        found = float(w.split("min g_n found ")[1].split()[0])
        assert abs(found - least) <= 0.02  # the search reaches the closed-form least value
        assert "robust: warning: design.g_lower" not in err  # --json - keeps stderr quiet too


def test_the_warning_is_printed_on_stderr_without_json(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "hons_codegen", "robust", str(TUNED), "--cases", "1", "--workers",
                           "0", "--scale", "uncertainty=3", "--json", str(tmp_path / "r.json")],
                          capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert proc.returncode in (0, 1), proc.stderr
    assert "robust: warning: design.g_lower = 1.6" in proc.stderr
    assert json.loads((tmp_path / "r.json").read_text())["warnings"]

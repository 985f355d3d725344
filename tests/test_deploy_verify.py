"""verify's Assumption 1 check (g_lower <= g_n) covers the deployment's plant-parameter ranges."""

from __future__ import annotations

from hons_codegen.derive.load import load_spec
from hons_codegen.verify.checks.spec import g_lower
from hons_codegen.verify.registry import FAIL, PASS, Subject
from tests.ctools import EXAMPLES


def _spec(tmp_path, rng: str):
    text = (EXAMPLES / "deploy" / "example1.yaml").read_text()
    assert "uncertainty: {k: [0.9, 1.1]}" in text
    p = tmp_path / "e.yaml"
    p.write_text(text.replace("uncertainty: {k: [0.9, 1.1]}", f"uncertainty: {{k: {rng}}}"))
    return load_spec(p)


def test_g_lower_holds_over_the_stated_range(tmp_path):
    (out,) = list(g_lower(Subject.of(_spec(tmp_path, "[0.9, 1.1]"))))
    assert out.status == PASS, out.detail  # g_2 = k (3 - cos x1 cos x2) >= 2k >= 1.8
    assert "k = " in out.worst


def test_g_lower_fails_when_the_range_lets_g_n_drop_below_it(tmp_path):
    (out,) = list(g_lower(Subject.of(_spec(tmp_path, "[0.5, 1.1]"))))  # g_2 can drop to 2 * 0.5 = 1 < 1.8
    assert out.status == FAIL, out.detail
    gmin = float(out.detail.split("g_n = ")[1].split(" <")[0])
    assert 0.99 < gmin < 1.2  # an independent bound: min over x of k (3 - cos x1 cos x2) at k = 0.5 is >= 1

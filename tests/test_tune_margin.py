"""`tune --margin M`: a written design survives the set scaled M times, held against a loop scaled by hand.

The tuned spec's design is re-run here on the fresh cases it was checked on, with the noise, the
uncertainty half-widths, the x(0) box and the disturbance all 1.5 times the stated ones, in the
independent loop of tests/test_margins.py (the tuned spec's generated Python controller, the
plant typed in, scipy between samples); the g_lower refusal is held against g_2 = k (3 - cos x1
cos x2) >= 2k worked out by hand.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import import_module
from tests.test_margins import DECISIVE, by_hand
from tests.test_robust import SPEC_TEXT, cli

# g_2 >= 2k, and k in [0.9, 1.1] widened 1.5x is [0.85, 1.15]: g_lower 1.6 <= 1.7 holds, 1.8 does not
TEXT = (SPEC_TEXT.replace("u_max: 1           # active in the transient", "u_max: 2           # room to spare")
        .replace("g_lower: 1.8", "g_lower: 1.6"))
assert "g_lower: 1.6" in TEXT and "u_max: 2 " in TEXT


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> tuple[int, dict, Path]:
    d = tmp_path_factory.mktemp("tune_margin")
    src = d / "src.yaml"
    src.write_text(TEXT)
    rc, out, err = cli("tune", src, "-o", d / "tuned.yaml", "--json", d / "t.json", "--budget", "8", "--cases", "3",
                       "--validate", "4", "--workers", "0", "--seed", "3", "--quiet", "--margin", "1.5",
                       "--plots", d / "plots")
    return rc, json.loads((d / "t.json").read_text()), d


def test_the_written_design_survives_the_scaled_set_in_an_independent_loop(tuned):
    rc, doc, d = tuned
    assert rc == 0 and doc["chosen"] is not None and doc["margin"] == 1.5
    assert doc["chosen"]["margin_violating_cases"] == 0 and doc["chosen"]["feasible"]
    spec = load_spec(d / "tuned.yaml")
    generate(spec, d / "gen")
    mod = import_module(d / "gen" / "dep_controller.py")
    decided = 0
    for index in range(doc["validate_cases"]):  # the fresh cases (seed + 1) it was checked on
        violated, margin = by_hand(spec, mod, index, doc["seed"] + 1, "joint", 1.5)
        if abs(margin) > DECISIVE:
            assert not violated, (index, margin)
            decided += 1
    assert decided >= 1
    # the search's feasible trials all passed the scaled set; the header and the report say so
    assert all(t["margin_violating_cases"] == 0 for t in doc["trials"] if t["feasible"])
    head = (d / "tuned.yaml").read_text().splitlines()[:4]
    assert any("all 1.5x" in line and "joint margin on the 3 search cases" in line for line in head), head
    jm = doc["joint_margins"][str(doc["chosen"]["trial"])]
    assert jm["factor"] >= 1.5 and jm["resolution"] == 0.05
    assert (d / "plots" / "tune_margin.png").stat().st_size > 5_000


def test_a_g_lower_the_widened_range_does_not_cover_is_refused(tmp_path):
    src = tmp_path / "src.yaml"
    src.write_text(TEXT.replace("g_lower: 1.6", "g_lower: 1.8"))
    rc, out, err = cli("tune", src, "-o", tmp_path / "t.yaml", "--budget", "1", "--cases", "1", "--workers", "0",
                       "--margin", "1.5")
    assert rc == 2 and "--margin" in err and "g_lower = 1.8" in err and "Traceback" not in err, err
    assert not (tmp_path / "t.yaml").exists()
    # 1.8 <= 2 * 0.9 holds on the stated range: --margin 1 is accepted (no g_n check beyond verify's)
    rc, out, err = cli("tune", src, "-o", tmp_path / "t.yaml", "--budget", "1", "--cases", "1", "--workers", "0",
                       "--validate", "0", "--margin", "1", "--quiet")
    assert rc in (0, 1) and "--margin" not in err, err


@pytest.mark.parametrize("value", ["0", "-1", "nan", "9", "0.5"])
def test_bad_margins_are_located(tmp_path, value):
    src = tmp_path / "src.yaml"
    src.write_text(TEXT)
    rc, out, err = cli("tune", src, "-o", tmp_path / "t.yaml", "--budget", "1", "--cases", "1", "--workers", "0",
                       "--margin", value)
    assert rc == 2 and "--margin" in err and "Traceback" not in err, err

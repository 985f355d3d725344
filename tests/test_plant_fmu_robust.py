"""robust and tune with --plant-fmu: the spec's own plant exported as an FMU gives robust's answers.

The FMU is written by `hons-codegen fmu SPEC --plant` (its own C, stepped through FMPy), the cases
without it run the generated simulation's plant: two implementations of one plant, so equal
violating cases, errors and margins (to 1e-6) show that the FMU loop receives every case's x(0),
parameters, noise and design as the C loop does.
"""

from __future__ import annotations

import json

import pytest

from tests.test_robust import TUNED, cli


@pytest.fixture(scope="module")
def plant(tmp_path_factory):
    d = tmp_path_factory.mktemp("pfmu")
    rc, out, err = cli("fmu", TUNED, "--plant", "-o", d)
    assert rc == 0, err
    return d / "example1_plant.fmu"


def test_robust_with_the_specs_plant_fmu_equals_robust(plant, tmp_path):
    docs = []
    for extra in ((), ("--plant-fmu", plant)):
        out = tmp_path / f"r{len(docs)}.json"
        rc, _, err = cli("robust", TUNED, "--cases", "8", "--seed", "4", "--workers", "0", "--json", out, "--quiet",
                         "--scale", "joint=1.2", *extra)
        assert rc in (0, 1), err
        docs.append(json.loads(out.read_text()))
    a, b = docs
    assert a["violating_indices"] == b["violating_indices"]
    for key in ("error_max", "error_rms", "worst_margin", "max_abs_u"):
        assert b[key] == pytest.approx(a[key], abs=1e-6), key


def test_tune_takes_a_plant_fmu_and_a_bad_one_is_located(plant, tmp_path):
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    for cmd in (["robust", TUNED, "--cases", "1", "--workers", "0"],
                ["tune", TUNED, "-o", tmp_path / "t.yaml", "--budget", "1", "--cases", "1", "--workers", "0"]):
        rc, out, err = cli(*cmd, "--plant-fmu", bad)
        assert rc == 2 and "--plant-fmu" in err and "Traceback" not in err, err
        assert not (tmp_path / "t.yaml").exists()
    rc, out, err = cli("tune", TUNED, "-o", tmp_path / "t.yaml", "--budget", "2", "--cases", "1", "--workers", "0",
                       "--validate", "0", "--margin", "1", "--plant-fmu", plant, "--json", tmp_path / "t.json",
                       "--quiet")
    assert rc in (0, 1), err
    doc = json.loads((tmp_path / "t.json").read_text())
    assert len(doc["trials"]) == 2

"""The smaller causes: the disturbance proven defined and finite over the horizon; YAML 1.1
readings refused (base 60, octal, hex, digit groups, yes/no); generate --check stays inside its
folder (no symlink followed, no manifest entry joined out of it); report paths checked before
the work."""

from __future__ import annotations

import json
import os
import time

import pytest

from hons_codegen.cli import main
from tests.test_hostile import BASE, EXAMPLE, assert_located
from tests.test_robust import SPEC_TEXT


def _run(capsys, argv):
    t0 = time.perf_counter()
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err, time.perf_counter() - t0


@pytest.mark.parametrize("dist", ["1/(t-5)", "log(t)", "exp(exp(exp(t)))", "sqrt(t - 3)"])
def test_a_disturbance_undefined_or_infinite_on_the_horizon_is_refused(tmp_path, capsys, dist):
    text = SPEC_TEXT.replace("horizon: 1\n", "horizon: 20\n").replace('disturbance: "0.5*sin(3*t)"',
                                                                       f'disturbance: "{dist}"')
    spec = tmp_path / "d.yaml"
    spec.write_text(text)
    rc, _, err, _ = _run(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), "deployment.disturbance")
    assert not (tmp_path / "out").exists()


def test_a_disturbance_fine_on_the_horizon_is_accepted(tmp_path, capsys):
    spec = tmp_path / "d.yaml"
    spec.write_text(SPEC_TEXT.replace('disturbance: "0.5*sin(3*t)"', 'disturbance: "1/(t-5)"'))  # horizon 1
    rc, _, err, _ = _run(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, err


@pytest.mark.parametrize("old,new,field", [
    ("horizon: 20", "horizon: 1:20", "horizon"),
    ("horizon: 20", "horizon: 020", "horizon"),
    ("horizon: 20", "horizon: 0x14", "horizon"),
    ("horizon: 20", "horizon: 2_0", "horizon"),
    ("  r2: 3", "  r2: 0b11", "design.r2"),
    ("  x0: [0.1, -0.1]", "  x0: [0.1, -1:10]", "plant.x0[1]"),
    ("horizon: 20", "horizon: 20\ncodegen:\n  runtime_params: yes", "codegen.runtime_params"),
])
def test_yaml_11_surprises_are_refused(tmp_path, capsys, old, new, field):
    spec = tmp_path / "y.yaml"
    assert old in BASE
    spec.write_text(BASE.replace(old, new, 1))
    rc, _, err, _ = _run(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), field)
    assert "YAML 1.1" in err


def test_plain_numbers_still_read(tmp_path, capsys):
    spec = tmp_path / "y.yaml"
    spec.write_text(BASE.replace("horizon: 20", "horizon: 20.0").replace("  r2: 3", "  r2: 3e0"))
    rc, _, err, _ = _run(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert rc == 0, err


@pytest.fixture
def generated(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", str(EXAMPLE), "-o", str(out)]) == 0
    capsys.readouterr()
    return out


def test_check_does_not_follow_a_symlink_out_of_the_folder(generated, capsys, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-CONTENT\n")
    target = generated / "example1_controller.c"
    target.unlink()
    target.symlink_to(secret)
    rc, out, err, _ = _run(capsys, ["generate", str(EXAMPLE), "-o", str(generated), "--check", "-v"])
    assert rc == 1, err
    assert "TOP-SECRET" not in out + err and "symbolic link" in out


def test_check_never_joins_a_manifest_entry_out_of_the_folder(generated, capsys):
    m = generated / "example1_manifest.json"
    doc = json.loads(m.read_text())
    doc["files"]["/etc/hostname"] = "0" * 64
    doc["files"]["../out/example1.mk"] = "0" * 64
    doc["files"]["a\nb"] = "0" * 64
    m.write_text(json.dumps(doc))
    rc, out, err, _ = _run(capsys, ["generate", str(EXAMPLE), "-o", str(generated), "--check"])
    assert rc == 1
    assert "/etc/hostname: stale" not in out and "'/etc/hostname', which is not a file name" in out
    assert "'../out/example1.mk', which is not a file name" in out and "'a\\nb'" in out
    assert all(line.startswith(str(generated)) for line in out.splitlines())


@pytest.mark.parametrize("opt", ["--json", "--junit"])
def test_verify_report_paths_are_checked_before_the_run(tmp_path, capsys, opt):
    rc, _, err, took = _run(capsys, ["verify", str(EXAMPLE), opt, str(tmp_path), "--quiet"])
    assert_located(rc, err, str(EXAMPLE), opt, "is a folder")
    assert took < 5  # not after the checks ran


def test_simulate_csv_into_a_file_as_folder_is_checked_first(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    rc, _, err, took = _run(capsys, ["simulate", str(EXAMPLE), "--csv", str(f / "t.csv"), "--quiet"])
    assert_located(rc, err, str(EXAMPLE), "--csv", "not a folder")
    assert took < 5 and f.read_text() == "x" and not os.path.exists(f / "t.csv")

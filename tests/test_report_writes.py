"""The report contract (hons_codegen/reports.py): a report path that cannot be written is a located
exit 2 for every command, never a traceback; the one atomic writer leaves the old file whole when a
write fails or is killed midway; every command's JSON is in the one format."""

from __future__ import annotations

import json
import math
import os
import signal
import stat
import subprocess
import sys
import textwrap

import pytest

from hons_codegen import reports
from hons_codegen.errors import SpecErrors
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


# ------------------------------------------------------------------ one atomic writer

OLD = '{"old": true}\n'


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name != "r.json")


def test_a_write_that_fails_midway_leaves_the_old_file(tmp_path):
    target = tmp_path / "r.json"
    target.write_text(OLD)

    def half(fh):
        fh.write(b'{"new": ')
        raise RuntimeError("the disk went away")

    with pytest.raises(RuntimeError):
        reports.write_atomic(target, half)
    assert target.read_text() == OLD and _leftovers(tmp_path) == []


@pytest.mark.parametrize("step", ["fsync", "replace"])
def test_a_failing_fsync_or_rename_leaves_the_old_file_and_is_exit_2(tmp_path, monkeypatch, step):
    target = tmp_path / "r.json"
    target.write_text(OLD)

    def fail(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(reports.os, step, fail)
    with pytest.raises(SpecErrors) as exc:
        reports.write_report("spec.yaml", "--json", str(target), '{"new": 1}\n')
    (err,) = exc.value.errors
    assert err.field == "--json" and "cannot write" in err.message and "No space left" in err.message
    assert target.read_text() == OLD and _leftovers(tmp_path) == []


def test_a_killed_write_leaves_the_old_file_and_a_leftover_the_next_run_finds(tmp_path):
    target = tmp_path / "r.json"
    target.write_text(OLD)
    child = textwrap.dedent(f"""
        import os, signal
        from hons_codegen.reports import write_atomic
        def half(fh):
            fh.write(b'{{"new": ')
            fh.flush()
            os.kill(os.getpid(), signal.SIGKILL)
        write_atomic({str(target)!r}, half)
    """)
    proc = subprocess.run([sys.executable, "-c", child], cwd=ROOT, capture_output=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert target.read_text() == OLD
    left = reports.temp_names(target)
    assert len(left) == 1 and left[0].read_bytes() == b'{"new": '
    reports.write_atomic(target, '{"new": 1}\n')
    assert json.loads(target.read_text()) == {"new": 1}


def test_the_writer_keeps_permissions_and_writes_through_a_link(tmp_path):
    target = tmp_path / "r.json"
    target.write_text(OLD)
    os.chmod(target, 0o640)
    link = tmp_path / "link.json"
    link.symlink_to(target)
    reports.write_atomic(link, "new\n")
    assert link.is_symlink() and target.read_text() == "new\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    reports.write_atomic(os.devnull, "into a device, in place\n")  # nothing to rename over
    mask = os.umask(0o022)
    os.umask(mask)
    fresh = tmp_path / "fresh.json"
    reports.write_atomic(fresh, "{}\n")  # a new file as open() would make it, not mkstemp's 0600
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~mask


def test_a_command_whose_report_write_fails_keeps_the_old_report(tmp_path, monkeypatch, capsys):
    from hons_codegen.cli import main

    target = tmp_path / "r.json"
    target.write_text(OLD)
    monkeypatch.setattr(reports.os, "replace", lambda *a, **k: (_ for _ in ()).throw(OSError(5, "I/O error")))
    rc = main(["simulate", str(EXAMPLES / "tuned" / "example1.yaml"), "--horizon", "0.2", "--quiet",
               "--json", str(target)])
    assert rc == 2 and "--json" in capsys.readouterr().err
    assert target.read_text() == OLD and _leftovers(tmp_path) == []


# ------------------------------------------------------------------ one report format for every command

def _strict(text: str):
    def refuse(token: str):
        raise AssertionError(f"JSON holds {token}, which JSON does not define")

    return json.loads(text, parse_constant=refuse)


def _numbers(v, path="$"):
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _numbers(x, f"{path}.{k}")
    elif isinstance(v, list):
        for k, x in enumerate(v):
            yield from _numbers(x, f"{path}[{k}]")
    elif isinstance(v, float):
        yield path, v


def check_format(text: str) -> dict:
    """The one format: strict JSON, indented 2 as the standard library writes it, one newline at
    the end, every number finite and none a negative zero (non-finite values are 'inf', '-inf', 'nan')."""
    doc = _strict(text)
    assert text == json.dumps(doc, indent=2) + "\n"
    for path, v in _numbers(doc):
        assert math.isfinite(v) and not (v == 0 and math.copysign(1, v) < 0), path
    return doc


@pytest.fixture(scope="module")
def dep_spec(tmp_path_factory):
    from tests.test_robust import SPEC_TEXT

    p = tmp_path_factory.mktemp("dep") / "dep.yaml"
    p.write_text(SPEC_TEXT)
    return p


BAND = ROOT / "tests" / "specs" / "positive_band.yaml"


@pytest.mark.parametrize("command", ["verify", "simulate", "robust", "tune", "mappings", "compare"])
def test_every_command_writes_its_report_in_the_one_format(command, dep_spec, tmp_path):
    js = tmp_path / "r.json"
    args = {"verify": ("verify", str(dep_spec)),
            "simulate": ("simulate", str(dep_spec), "--quiet"),
            "robust": ("robust", str(dep_spec), "--cases", "1", "--workers", "0", "--quiet"),
            "tune": ("tune", str(dep_spec), "-o", str(tmp_path / "t.yaml"), "--budget", "1", "--cases", "1",
                     "--validate", "0", "--workers", "0", "--margin", "1", "--quiet"),
            "mappings": ("mappings", str(BAND), "--mappings", "umf,nmf21"),
            "compare": ("compare", str(BAND), "--mappings", "umf", "--quiet")}[command]
    proc = _run(*args, "--json", str(js))
    assert proc.returncode in (0, 1), proc.stderr
    doc = check_format(js.read_text())
    assert doc.get("name") and not reports.temp_names(js)
    # the console prints the JSON's numbers the one way: four significant digits
    figure = {"simulate": ("max |u| = ", doc.get("max_abs_u")), "robust": ("worst margin ", doc.get("worst_margin"))}
    if command in figure:
        label, v = figure[command]
        assert f"{label}{v:.4g}" in proc.stdout


@pytest.mark.parametrize("command", ["mappings", "simulate"])
def test_json_to_stdout_is_the_json_alone(command, dep_spec):
    args = {"mappings": ("mappings", str(BAND), "--mappings", "umf"),
            "simulate": ("simulate", str(dep_spec), "--horizon", "0.2")}[command]
    proc = _run(*args, "--json", "-")
    assert proc.returncode in (0, 1), proc.stderr
    check_format(proc.stdout)
    assert not (ROOT / "-").exists()


def test_json_safe_and_fmt_spell_numbers_alike():
    import numpy as np
    import sympy as sp

    doc = {"a": np.float64("inf"), "b": -0.0, "c": np.int64(3), "d": np.array([1.5, np.nan]), "e": sp.Rational(1, 3),
           "f": (np.float32(0.25), None, True)}
    assert reports.json_safe(doc) == {"a": "inf", "b": 0.0, "c": 3, "d": [1.5, "nan"], "e": "1/3",
                                      "f": [0.25, None, True]}
    assert [reports.fmt(v) for v in (math.inf, -math.inf, math.nan, -0.0, None, 12345, 0.000123456, [1.0, 2])] == \
        ["inf", "-inf", "nan", "0", "-", "12345", "0.0001235", "1, 2"]
    assert [reports.percent(f) for f in (0.0, 0.0003, 0.0314, 0.5)] == ["0%", "0.03%", "3.1%", "50.0%"]

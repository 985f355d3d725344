"""No traceback from the command line: each hostile option of robust / tune is a located exit 2
before any case runs, in bounded time, with nothing written; the loader refuses a root of
enormous degree instead of overflowing flint."""

from __future__ import annotations

import time

import pytest

from hons_codegen.cli import main
from tests.test_hostile import assert_located, patched
from tests.test_robust import SPEC_TEXT

BAD_SCHEDULERS = ["tcp://127.0.0.1:1", "not a url", "inproc://nothing", "tcp://127.0.0.1:99999", "tcp://:8786",
                  "http://127.0.0.1:8786"]


@pytest.fixture
def dep(tmp_path):
    p = tmp_path / "dep.yaml"
    p.write_text(SPEC_TEXT)
    return p


def _run(capsys, argv):
    t0 = time.perf_counter()
    rc = main(argv)
    return rc, capsys.readouterr().err, time.perf_counter() - t0


@pytest.mark.parametrize("command", ["robust", "tune"])
@pytest.mark.parametrize("address", BAD_SCHEDULERS)
def test_a_bad_scheduler_is_refused_before_any_case(tmp_path, capsys, dep, command, address):
    extra = ["-o", str(tmp_path / "tuned.yaml")] if command == "tune" else []
    rc, err, took = _run(capsys, [command, str(dep), "--scheduler", address, "--quiet", *extra])
    assert_located(rc, err, str(dep), "--scheduler")
    assert took < 30, took
    assert not (tmp_path / "tuned.yaml").exists()


def test_robust_plots_onto_a_file_is_refused(tmp_path, capsys, dep):
    rc, err, _ = _run(capsys, ["robust", str(dep), "--plots", str(dep), "--workers", "0", "--quiet"])
    assert_located(rc, err, str(dep), "--plots", "not a folder")
    assert dep.read_text() == SPEC_TEXT


@pytest.mark.parametrize("json_path", ["", "{dir}", "{dep}/x.json"])
def test_robust_json_path_checked_first(tmp_path, capsys, dep, json_path):
    path = json_path.format(dir=tmp_path, dep=dep)
    rc, err, took = _run(capsys, ["robust", str(dep), "--json", path, "--workers", "0", "--quiet"])
    assert_located(rc, err, str(dep), "--json")
    assert took < 30


@pytest.mark.parametrize("output", ["", "{dir}", "{dep}", "{dep}/sub.yaml"])
def test_tune_output_checked_first_and_never_the_source(tmp_path, capsys, dep, output):
    out = output.format(dir=tmp_path, dep=dep)
    rc, err, took = _run(capsys, ["tune", str(dep), "-o", out, "--workers", "0", "--quiet"])
    assert_located(rc, err, str(dep), "-o")
    assert took < 30
    assert dep.read_text() == SPEC_TEXT
    assert [p.name for p in tmp_path.iterdir()] == ["dep.yaml"]  # no .tmp, nothing else


def test_tune_output_through_a_link_to_the_source_is_refused(tmp_path, capsys, dep):
    link = tmp_path / "link.yaml"
    link.symlink_to(dep)
    rc, err, _ = _run(capsys, ["tune", str(dep), "-o", str(link), "--workers", "0", "--quiet"])
    assert_located(rc, err, str(dep), "-o", "--in-place")


def test_a_root_of_enormous_degree_is_refused_at_the_field(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched(('upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"', 'upper: "2 + 0.000001*(t**1e-20)"')))
    rc, err, took = _run(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), "states[0].upper", "root of degree")
    assert not (tmp_path / "out").exists()


def test_a_killed_tunes_temporary_file_is_removed_by_the_next_run(tmp_path, dep):
    import argparse

    from hons_codegen.tune.command import _check_paths

    out = tmp_path / "tuned.yaml"
    stale = tmp_path / ".tuned.yaml.tmp"
    stale.write_text("half a spec")
    _check_paths(argparse.Namespace(spec=str(dep), output=str(out), in_place=False, json=None, plots=None,
                                    scheduler=None))
    assert not stale.exists() and dep.read_text() == SPEC_TEXT

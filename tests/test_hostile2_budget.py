"""Bounded time for every input: a FIFO or a device is refused at once (never opened for a
blocking read), a spec with 1,000 bound pieces is refused by count, and the loader's budget
bounds the whole load, also work that never reaches a checkpoint (one long sympy call), with a
message that says the budget ran out and what was running, not that a field is wrong."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from hons_codegen.cli import main
from tests.test_hostile import BASE, ROOT, assert_located
from tests.test_robust import SPEC_TEXT


def _timed(capsys, argv):
    t0 = time.perf_counter()
    rc = main(argv)
    return rc, capsys.readouterr().err, time.perf_counter() - t0


@pytest.mark.parametrize("command", ["generate", "verify", "robust", "simulate"])
def test_a_fifo_spec_is_refused_at_once(tmp_path, capsys, command):
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)  # nobody ever writes: a blocking open would wait forever
    extra = ["-o", str(tmp_path / "out")] if command == "generate" else ["--quiet"]
    rc, err, took = _timed(capsys, [command, str(fifo), *extra])
    assert_located(rc, err, str(fifo), None, "named pipe")
    assert took < 5


def test_a_fifo_in_a_subprocess_does_not_hang(tmp_path):
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    r = subprocess.run([sys.executable, "-m", "hons_codegen", "generate", str(fifo), "-o", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 2 and "named pipe" in r.stderr and "Traceback" not in r.stderr


def test_a_thousand_bound_pieces_are_refused_by_count(tmp_path, capsys):
    pieces = "".join(f"      - {{until: {k + 1}, lower: \"-1 - 0.2*sin(t + 5)\", upper: \"1.5 - 2**(-0.3*t)\"}}\n"
                     for k in range(999)) + "      - {lower: \"-1 - 0.2*sin(t + 5)\", upper: \"1.5 - 2**(-0.3*t)\"}\n"
    text = BASE.replace('    lower: "-1 - 0.2*sin(t + 5)"\n    upper: "1.5 - 2**(-0.3*t)"\n', "    bounds:\n" + pieces)
    assert text != BASE and len(text) > 30_000
    spec = tmp_path / "many.yaml"
    spec.write_text(text)
    rc, err, took = _timed(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), "states[1].bounds", "at most 32")
    assert took < 30
    assert not (tmp_path / "out").exists()


def test_the_budget_bounds_work_without_checkpoints(tmp_path, capsys, monkeypatch):
    """A derivation that never checkpoints (here: a 60 s sleep in the name check) is cut by the hard
    timer at the budget plus its grace, and reported as the budget, not as a field."""
    from hons_codegen.derive import load, names
    from hons_codegen.spec import limits, loader

    monkeypatch.setattr(limits, "LOAD_BUDGET", 1.0)
    monkeypatch.setattr(loader, "HARD_GRACE", 1.0)
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    monkeypatch.setattr(names, "collisions", lambda spec, nms: time.sleep(60))
    spec = tmp_path / "s.yaml"
    spec.write_text(BASE)
    rc, err, took = _timed(capsys, ["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, err, str(spec), None, "time budget ran out (1 s")
    assert "deriving the control law" in err
    assert took < 15
    assert not (tmp_path / "out").exists()


def _spin(seconds: float) -> None:
    """Pure Python work that never checkpoints, as a long sympy call is (a sleep is one C call)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        sum(range(50))


def test_the_budget_bounds_work_without_checkpoints_in_any_thread(tmp_path, monkeypatch):
    """The same load through the API in a thread that is not the main one (a Dask worker's, a
    notebook's): no signal timer there, so the watchdog raises the budget in that thread; the
    thread goes on afterwards with no exception left pending."""
    import threading

    import hons_codegen as hc
    from hons_codegen.derive import load, names
    from hons_codegen.spec import limits, loader

    monkeypatch.setattr(limits, "LOAD_BUDGET", 1.0)
    monkeypatch.setattr(loader, "HARD_GRACE", 1.0)
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    monkeypatch.setattr(names, "collisions", lambda spec, nms: _spin(60))
    spec = tmp_path / "s.yaml"
    spec.write_text(BASE)
    seen: dict = {}

    def work() -> None:
        t0 = time.monotonic()
        try:
            hc.load(spec)
        except hc.SpecError as exc:
            seen["problems"] = [str(p) for p in exc.problems]
        seen["took"] = time.monotonic() - t0
        _spin(2.5)  # past the point where a withdrawn exception would have landed
        seen["after"] = "clean"

    th = threading.Thread(target=work)
    th.start()
    th.join(70)
    assert not th.is_alive()
    assert seen.get("after") == "clean", seen
    (msg,) = seen["problems"]
    assert "time budget ran out (1 s" in msg and "deriving the control law" in msg
    assert seen["took"] < 15


def test_a_budget_that_is_not_used_up_leaves_nothing_behind_in_a_thread():
    """A block that ends before its budget: the watchdog never raises, then or later."""
    import threading

    from hons_codegen.budget import hard_deadline

    seen: dict = {}

    def work() -> None:
        for _ in range(20):
            with hard_deadline(0.05):
                sum(range(100))
        _spin(0.5)
        seen["after"] = "clean"

    th = threading.Thread(target=work)
    th.start()
    th.join(30)
    assert seen.get("after") == "clean"


def test_robust_reads_through_the_same_refusal(tmp_path, capsys):
    dep = tmp_path / "dep.yaml"
    dep.write_text(SPEC_TEXT)
    rc, err, took = _timed(capsys, ["robust", "/dev/null", "--quiet"])
    assert_located(rc, err, "/dev/null", None, "a device")

"""What a person reads: no Python reprs, no -0, 'not reached', the default error_after said where
the error is printed, verify -v prints every result in full, every CLI argument has help."""

from __future__ import annotations

import argparse
import copy
import re

import pytest

import hons_codegen as hc
from hons_codegen.cli import build_parser
from hons_codegen.simulate.command import print_summary
from hons_codegen.verify.registry import FAIL, PASS, Result
from hons_codegen.verify.runner import Report, fixed_time_section, render_table
from tests.ctools import EXAMPLES


@pytest.fixture(scope="module")
def sampled():
    return hc.load(EXAMPLES / "example1_sampled.yaml").simulate(mode="sampled")


def _summary(doc: dict, capsys) -> str:
    print_summary(doc)
    return capsys.readouterr().out


def test_simulate_summary_has_no_python_reprs(sampled, capsys):
    doc = copy.deepcopy(sampled.report)
    outs = [_summary(doc, capsys)]
    doc["viability"] = {"checked": True, "min_margin": {"x1": 0.4703, "x2": 0.02055}}  # a viable reference
    outs.append(_summary(doc, capsys))
    for out in outs:
        prose = re.sub(r"\[-?[\d.e+-]+, -?[\d.e+-]+\]", "", out)  # time intervals [a, b] are notation
        assert not re.search(r"[{}\[\]]", prose), out  # no dict or list reprs
    theta = doc["theta_final"]
    assert f"theta final = {theta[0]:.4g}, {theta[1]:.4g}" in outs[0]
    assert "(min margins x1 0.4703, x2 0.02055)" in outs[1]


def test_simulate_summary_not_reached_no_minus_zero_and_the_default_error_after(sampled, capsys):
    doc = copy.deepcopy(sampled.report)
    doc["settling_time"] = None
    doc["max_abs_u"] = -0.0
    doc["tracking_error"]["after"] = 0.0
    out = _summary(doc, capsys)
    assert "settling (band +-0.05): not reached" in out and "- s" not in out
    assert "max |u| = 0;" in out and not re.search(r"-0(?![.\d])", out)
    assert "for t >= 0 s (simulation.expect.error_after, default 0: the start-up transient is included)" in out
    doc["tracking_error"]["after"] = 2.0  # the spec sets it: nothing more to say
    assert "default 0" not in _summary(doc, capsys)


def test_verify_verbose_prints_every_word_the_table_cuts():
    spec = hc.load(EXAMPLES / "example1.yaml").spec
    detail = "a long finding " + " ".join(f"word{k}" for k in range(60)) + " end-of-detail"
    results = [Result("demo.long", "", "(1)", "demo", "constraints", PASS, "exact symbolic", "m", detail, None,
                      None, 0.0),
               Result("demo.fail", "", "(2)", "demo", "constraints", FAIL, "exact symbolic", "how", detail, None,
                      None, 0.0)]
    rep = Report(spec, results, fixed_time_section(spec, results), False, 0.1)
    cut = render_table(rep, width=100)
    full = render_table(rep, width=100, verbose=True)
    first = next(ln for ln in cut.splitlines() if "demo.long" in ln)
    assert first.endswith("...") and "end-of-detail" not in first
    flat = " ".join(full.split())
    assert flat.count(" ".join(detail.split())) == 2  # both results in full, hyphenated words kept whole
    assert all(len(ln) <= 100 for ln in full.splitlines() if "word" in ln)
    assert "method: how" in full  # a failing result still says how it was checked


def _actions(parser: argparse.ArgumentParser):
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                for _, b in _actions(sub):
                    yield name, b
        elif not isinstance(a, argparse._HelpAction):
            yield "", a


def test_every_argument_has_help_and_the_description_has_no_markup():
    parser = build_parser()
    missing = [f"{cmd} {a.dest}" for cmd, a in _actions(parser) if not a.help]
    assert not missing, missing
    assert "`" not in (parser.description or "")
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert "-v" in sub.choices["verify"].format_help() and "--cases" in sub.choices["mappings"].format_help()


class _Stream:
    def __init__(self, tty: bool) -> None:
        self.tty, self.text = tty, ""

    def isatty(self) -> bool:
        return self.tty

    def write(self, s: str) -> int:
        self.text += s
        return len(s)

    def flush(self) -> None:
        pass


@pytest.mark.parametrize("tty", [True, False])
def test_simulate_progress_only_on_a_terminal(monkeypatch, tty):
    from hons_codegen.simulate.command import _Progress

    stream = _Stream(tty)
    monkeypatch.setattr("sys.stderr", stream)
    prog = _Progress(False, 20.0)
    prog.last -= 5.0  # the last line was 5 s ago, the run has taken 3 s
    prog(10.0, 3.0)
    assert ("simulate: t = 10 of 20 s" in stream.text) is tty
    prog.note("dt = 0.001 s: pass")  # notes are results, not progress: always
    assert "dt = 0.001 s: pass" in stream.text


@pytest.mark.parametrize("tty", [True, False])
def test_robust_and_tune_bars_only_on_a_terminal(monkeypatch, tty):
    """The bars of robust's runner and tune's search (hons_codegen.progress): drawn on a terminal,
    nothing in a redirected stderr, nothing when progress is off."""
    from hons_codegen.progress import bar

    stream = _Stream(tty)
    monkeypatch.setattr("sys.stderr", stream)
    with bar(5, "cases", "case", True) as b:
        for _ in range(5):
            b.update(1)
    assert ("cases" in stream.text) is tty
    stream.text = ""
    with bar(5, "tune", "trial", False) as b:
        b.update(5)
    assert stream.text == ""


def test_a_bar_starts_no_thread_and_leaves_tqdm_alone(monkeypatch):
    """A bar on a terminal starts no tqdm monitor thread (verify's fork needs none alive), and the
    caller's own tqdm keeps its monitor setting: ours is a subclass's, not tqdm's."""
    import threading

    import tqdm

    from hons_codegen.progress import bar

    monkeypatch.setattr("sys.stderr", _Stream(True))
    monkeypatch.setattr(tqdm.tqdm, "monitor_interval", 10)
    before = {t.ident for t in threading.enumerate()}
    with bar(3, "cases", "case", True) as b:
        b.update(3)
        started = [t for t in threading.enumerate() if t.ident not in before]
    assert started == []
    assert tqdm.tqdm.monitor_interval == 10
    with tqdm.tqdm(total=1, file=_Stream(False)) as theirs:  # the caller's bar: its monitor as set
        assert type(theirs).monitor_interval == 10


def test_robust_run_writes_no_bar_into_a_redirected_stderr(tmp_path):
    import subprocess
    import sys as _sys

    from tests.ctools import EXAMPLES, ROOT

    err = tmp_path / "err.txt"
    with err.open("w") as fh:
        proc = subprocess.run([_sys.executable, "-m", "hons_codegen", "robust", str(EXAMPLES / "tuned" / "example1.yaml"),
                               "--cases", "3", "--workers", "0"], stdout=subprocess.DEVNULL, stderr=fh, cwd=ROOT,
                              timeout=600)
    assert proc.returncode in (0, 1)
    text = err.read_text()
    assert "\r" not in text and "case/s" not in text and "it/s" not in text


@pytest.mark.parametrize("command", ["generate", "verify", "simulate", "robust", "tune", "mappings", "fmu",
                                     "compare"])
def test_every_command_prints_its_help(command, capsys):
    """A help text is printed by argparse's %-formatting: a literal '%' in it must be '%%'."""
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args([command, "--help"])
    out = capsys.readouterr().out
    assert exc.value.code == 0 and out.startswith(f"usage: hons-codegen {command}"), out

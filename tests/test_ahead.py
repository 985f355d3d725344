"""generate's rendering ahead (``api.ahead``): a forked copy renders the unproven spec while the
process proves it; its files are used only for an equal proven spec, and the bytes written are the
ones a serial run writes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from tests.ctools import EXAMPLES, ROOT


def _generate(spec, out, cache, *extra, jobs=None) -> subprocess.CompletedProcess:
    env = {**os.environ, "HONS_CODEGEN_CACHE": str(cache)}
    env.pop("HONS_GENERATE_JOBS", None)
    if jobs is not None:
        env["HONS_GENERATE_JOBS"] = jobs
    return subprocess.run([sys.executable, "-m", "hons_codegen", "generate", str(spec), "-o", str(out), *extra],
                          capture_output=True, text=True, timeout=600, env=env, cwd=ROOT)


def _folder(path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


@pytest.mark.parametrize("spec,extra", [("example1", ()), ("example2", ("--real", "float")),
                                        ("example1", ("--caller-signals", "reference"))])
def test_the_files_are_the_serial_runs(tmp_path, spec, extra) -> None:
    ahead = _generate(EXAMPLES / f"{spec}.yaml", tmp_path / "a", tmp_path / "ca", *extra)
    serial = _generate(EXAMPLES / f"{spec}.yaml", tmp_path / "s", tmp_path / "cs", *extra, jobs="1")
    assert ahead.returncode == serial.returncode == 0, ahead.stderr + serial.stderr
    assert _folder(tmp_path / "a") == _folder(tmp_path / "s")


def test_a_refused_spec_is_refused_alike_and_writes_nothing(tmp_path) -> None:
    # a state named like a generator symbol: the copy would render it; the proofs refuse it
    text = (EXAMPLES / "example1.yaml").read_text().replace("name: x1", "name: theta_1")
    assert "theta_1" in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    ahead = _generate(bad, tmp_path / "a", tmp_path / "ca")
    serial = _generate(bad, tmp_path / "s", tmp_path / "cs", jobs="1")
    assert ahead.returncode == serial.returncode == 2
    assert ahead.stderr == serial.stderr and "theta_1" in ahead.stderr
    assert not (tmp_path / "a").exists()
    renders = [p for p in (tmp_path / "ca").rglob("*.json") if '"render"' in json.loads(p.read_text())["key"]]
    assert renders == []


_IN_COPY = textwrap.dedent("""
    import json, os, sys
    from hons_codegen import cache, forked
    from hons_codegen.api import ahead
    from hons_codegen.codegen.emit import render
    from hons_codegen.derive.load import load_spec
    path, other = sys.argv[1], sys.argv[2]
    out = {"may_fork": forked.may_fork(ahead.ENV)}
    a = ahead.start(path, None, None, None)
    spec = load_spec(path)
    out["offered"] = a.offer(spec)
    key = ahead._key(spec, None, None)
    stored = cache.get("render", key)
    fresh = render(spec, ahead._options(spec, None, None)).files  # rendered here, independently of the copy
    out["equal"] = stored == [list(f) for f in fresh.items()]
    b = ahead.start(path, None, None, None)
    out["other_offered"] = b.offer(load_spec(other))  # another spec: the copy's files are not its
    c = ahead.start(path, None, None, None)
    c.cancel()
    try:
        os.waitpid(c.child.pid, os.WNOHANG)
        out["reaped"] = False
    except ChildProcessError:
        out["reaped"] = True
    d = ahead.start(path, None, None, None)
    out["again"] = d.offer(spec)  # the rendering is cached now: the copy renders nothing
    print(json.dumps(out))
""")


def test_the_copy_renders_what_this_process_renders(tmp_path) -> None:
    env = {**os.environ, "HONS_CODEGEN_CACHE": str(tmp_path / "c")}
    env.pop("HONS_GENERATE_JOBS", None)
    done = subprocess.run([sys.executable, "-c", _IN_COPY, str(EXAMPLES / "example1.yaml"),
                           str(EXAMPLES / "example2.yaml")], capture_output=True, text=True, timeout=600, env=env,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["may_fork"] == (len(os.sched_getaffinity(0)) >= 2)
    if not got["may_fork"]:  # one usable core: ahead.start gives None and the lines above raise
        pytest.fail("this machine has one usable core; the copy is never forked here")
    assert got == {"may_fork": True, "offered": True, "equal": True, "other_offered": False, "reaped": True,
                   "again": False}


def test_only_the_command_line_forks(monkeypatch, tmp_path) -> None:
    from hons_codegen import cli
    from hons_codegen.api import ahead

    started = []
    monkeypatch.setattr(ahead, "start", lambda *a: started.append(a))
    assert cli.main(["generate", str(EXAMPLES / "example1.yaml"), "-o", str(tmp_path / "o")]) == 0
    assert started == [] and cli._CONSOLE is False

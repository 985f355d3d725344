"""The simulation engine's compiled object is reused only for exactly the same inputs: the same
sources and the headers beside them, the same defines and flags, the same compiler. A compiler
wrapper counts its runs, and the loaded object's answer shows which source it was built from."""

from __future__ import annotations

import ctypes
import os
import stat
import time

import pytest

from hons_codegen.numeric.cbuild import cached_build, find_cc

CC = find_cc()
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


@pytest.fixture
def setup(tmp_path, monkeypatch):
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(tmp_path / "cache"))
    count = tmp_path / "count"
    count.write_text("")
    wrapper = tmp_path / "cc-wrapper"
    wrapper.write_text(f"#!/bin/sh\necho run >> {count}\nexec {CC} \"$@\"\n")
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    src = tmp_path / "src"
    src.mkdir()
    (src / "value.h").write_text("#define VALUE 42\n")
    (src / "f.c").write_text('#include "value.h"\nint f(void);\nint f(void) { return VALUE + EXTRA; }\n')
    return wrapper, count, src, tmp_path


def _build(wrapper, src, out, extra: int = 0) -> int:
    built = cached_build(str(wrapper), src / "f.c", out, defines=(f"EXTRA={extra}",))
    assert built.path == out
    return ctypes.CDLL(str(out)).f()


def _runs(count) -> int:
    return len(count.read_text().split())


def test_the_same_inputs_are_built_once(setup):
    wrapper, count, src, tmp = setup
    assert _build(wrapper, src, tmp / "a.so") == 42
    assert _build(wrapper, src, tmp / "b.so") == 42
    assert _runs(count) == 1


def test_a_changed_header_a_define_or_the_compiler_is_built_again(setup):
    wrapper, count, src, tmp = setup
    assert _build(wrapper, src, tmp / "a.so") == 42
    (src / "value.h").write_text("#define VALUE 43\n")  # a header beside the source, not named on the command
    assert _build(wrapper, src, tmp / "b.so") == 43
    assert _build(wrapper, src, tmp / "c.so", extra=1) == 44
    assert _runs(count) == 3
    later = time.time() + 5
    os.utime(wrapper, (later, later))  # another compiler (here: the same one, touched)
    assert _build(wrapper, src, tmp / "d.so", extra=1) == 44
    assert _runs(count) == 4


def test_an_altered_or_missing_object_is_built_again(setup):
    wrapper, count, src, tmp = setup
    assert _build(wrapper, src, tmp / "a.so") == 42
    (objects,) = [p for p in (tmp / "cache" / "objects").iterdir() if p.suffix == ".so"]
    data = bytearray(objects.read_bytes())
    data[len(data) // 2] ^= 0xFF
    objects.write_bytes(bytes(data))
    assert _build(wrapper, src, tmp / "b.so") == 42
    assert _runs(count) == 2
    for p in (tmp / "cache" / "objects").iterdir():
        p.unlink()
    assert _build(wrapper, src, tmp / "c.so") == 42
    assert _runs(count) == 3


def test_no_cache_builds_every_time(setup, monkeypatch):
    wrapper, count, src, tmp = setup
    monkeypatch.setenv("HONS_CODEGEN_CACHE", "off")
    assert _build(wrapper, src, tmp / "a.so") == 42
    assert _build(wrapper, src, tmp / "b.so") == 42
    assert _runs(count) == 2

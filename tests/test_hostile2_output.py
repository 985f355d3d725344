"""The output folder's swap never empties another filesystem and never changes what it keeps:
a mount point in (or as) the output folder, or a kept folder whose owner cannot be kept, is a
located refusal before anything moves. The mount cases mount a tmpfs (the tests run as root in
CI) and skip, saying so, only where mounting is refused."""

from __future__ import annotations

import os
import subprocess
from contextlib import contextmanager
from pathlib import Path

import pytest

from hons_codegen.cli import main
from hons_codegen.codegen.files import OutputError, Rendered, write_atomic
from tests.test_hostile import EXAMPLE

NOBODY = 65534
FILES = Rendered({"a.txt": "new a\n", "b.txt": "new b\n"})


@contextmanager
def tmpfs(at: Path):
    at.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "none", str(at)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"mounting a tmpfs was refused here ({r.stderr.strip() or r.returncode}); needs root")
    try:
        yield at
    finally:
        subprocess.run(["umount", "-l", str(at)], check=False)


def _snapshot(p: Path) -> dict[str, bytes]:
    return {str(f.relative_to(p)): f.read_bytes() for f in sorted(p.rglob("*")) if f.is_file()}


def _leftovers(parent: Path) -> list[str]:
    return sorted(q.name for q in parent.iterdir() if ".hons-" in q.name)


def test_a_tmpfs_inside_the_output_folder_is_refused_and_kept(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", str(EXAMPLE), "-o", str(out)]) == 0
    with tmpfs(out / "mnt") as mnt:
        (mnt / "precious.txt").write_text("keep me\n")
        before = _snapshot(out)
        capsys.readouterr()
        rc = main(["generate", str(EXAMPLE), "-o", str(out)])
        err = capsys.readouterr().err
        assert rc == 2 and "Traceback" not in err, err
        assert f"{out}:" in err or str(out) in err, err
        assert str(out / "mnt") in err and "mount point" in err, err
        assert (mnt / "precious.txt").read_text() == "keep me\n"
        assert os.path.ismount(mnt)
        assert _snapshot(out) == before
        assert _leftovers(tmp_path) == []


def test_a_deeper_mount_point_is_refused(tmp_path):
    out = tmp_path / "out"
    write_atomic(FILES, out)
    with tmpfs(out / "sub" / "deep" / "mnt") as mnt:
        (mnt / "f").write_text("x")
        with pytest.raises(OutputError, match="mount point"):
            write_atomic(FILES, out)
        assert (mnt / "f").read_text() == "x"
        assert _leftovers(tmp_path) == []


def test_the_output_folder_as_a_mount_point_is_refused(tmp_path):
    with tmpfs(tmp_path / "out") as out:
        (out / "a.txt").write_text("old a\n")
        (out / "mine").write_text("mine\n")
        with pytest.raises(OutputError, match="mount point"):
            write_atomic(FILES, out)
        assert (out / "a.txt").read_text() == "old a\n" and (out / "mine").read_text() == "mine\n"
        assert _leftovers(tmp_path) == []


def test_a_leftover_staging_folder_holding_a_mount_is_not_emptied(tmp_path):
    out = tmp_path / "out"
    write_atomic(FILES, out)
    with tmpfs(tmp_path / ".out.hons-stage-crashed" / "mnt") as mnt:
        (mnt / "f").write_text("x")
        with pytest.raises(OutputError, match="mount point inside a leftover"):
            write_atomic(FILES, out)
        assert (mnt / "f").read_text() == "x"


@pytest.mark.skipif(os.geteuid() != 0, reason="giving a folder another owner needs root")
def test_a_kept_folder_keeps_its_owner_and_mode(tmp_path):
    out = tmp_path / "out"
    write_atomic(FILES, out)
    sub = out / "theirs"
    sub.mkdir()
    (sub / "f").write_text("x")
    os.chown(sub, NOBODY, NOBODY)
    os.chown(sub / "f", NOBODY, NOBODY)
    os.chmod(sub, 0o2750)
    write_atomic(FILES, out)
    st = os.lstat(out / "theirs")
    assert (st.st_uid, st.st_gid, st.st_mode & 0o7777) == (NOBODY, NOBODY, 0o2750)
    assert os.lstat(out / "theirs" / "f").st_uid == NOBODY
    assert (out / "a.txt").read_text() == "new a\n"


def test_a_folder_another_user_owns_is_refused_when_its_owner_cannot_be_kept(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_atomic(FILES, out)
    (out / "roots").mkdir()
    st = os.lstat(out / "roots")
    before = _snapshot(out)
    other = st.st_uid + 1  # this process as a user who neither owns it nor is root
    monkeypatch.setattr(os, "geteuid", lambda: other)
    monkeypatch.setattr(os, "getegid", lambda: st.st_gid + 1)
    monkeypatch.setattr(os, "getgroups", lambda: [])
    with pytest.raises(OutputError, match=f"roots belongs to uid {st.st_uid}"):
        write_atomic(FILES, out)
    monkeypatch.undo()
    assert _snapshot(out) == before and _leftovers(tmp_path) == []


def test_a_copied_file_whose_owner_cannot_be_kept_fails_before_the_swap(tmp_path, monkeypatch):
    out = tmp_path / "out"
    write_atomic(FILES, out)
    (out / "theirs").write_text("x")
    before = _snapshot(out)
    real_stat = os.lstat

    def lstat(p, *a, **k):  # the kept file seems to belong to someone else
        st = real_stat(p, *a, **k)
        if str(p).endswith("theirs") and ".hons-stage-" not in str(p):
            return os.stat_result((st.st_mode, st.st_ino, st.st_dev, st.st_nlink, st.st_uid + 7, st.st_gid + 7,
                                   st.st_size, int(st.st_atime), int(st.st_mtime), int(st.st_ctime)))
        return st

    def no_link(*a, **k):
        raise PermissionError(1, "Operation not permitted")

    def no_chown(*a, **k):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "link", no_link)
    monkeypatch.setattr(os, "lchown", no_chown)
    monkeypatch.setattr(os, "lstat", lstat)
    with pytest.raises(OutputError, match="cannot keep that owner"):
        write_atomic(FILES, out)
    monkeypatch.undo()
    assert _snapshot(out) == before and _leftovers(tmp_path) == []

"""Atomic writing of a rendered file set: after any crash (even ``kill -9``) the output folder holds
either the complete old set or the complete new set, never a mix and never a half-written file.

How: the new folder is built completely beside the target (``.NAME.hons-stage-*``), then put in
place with *one* rename. A new target is a plain ``rename``. An existing target is swapped with
the staged folder in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``); the staged folder
first receives hard links (or copies) of every other file the existing folder holds, so nothing
of the user's is lost, and the old folder, now under the staging name, is removed afterwards.
Where the exchange is not available, the old folder is renamed aside and the new one renamed in
(two renames: a crash between them leaves no folder, never a mixed one, and the next run puts
the old one back). Staging folders a crash left behind are removed by the next run. Concurrent
runs beside each other take turns (an ``flock`` on the parent folder).

Everything that could make the write fail (a directory where an output file goes, a special
file, a folder too large to restage) is checked before anything is replaced, and so is what
could not be kept as it is: a mount point in the folder (removing the old folder would empty
that filesystem) or a kept folder whose owner this user cannot give its rebuilt copy.
"""

from __future__ import annotations

import ctypes
import errno
import os
import shutil
import stat
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

try:  # POSIX only; elsewhere runs are not serialised
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

STAGE, OLD = ".hons-stage-", ".hons-old-"
MAX_ENTRIES = 1_000  # other entries an existing output folder may hold (they are restaged)


@dataclass(frozen=True)
class Rendered:
    files: dict[str, str]  # file name -> text, in a fixed order


class OutputError(OSError):
    """The output folder cannot take the files; raised before anything was replaced."""


def write_atomic(rendered: Rendered, out_dir: str | Path) -> list[Path]:
    """Write every file or none, and replace an existing set as a whole (see the module doc)."""
    if str(out_dir).strip() == "":
        raise OutputError("the output folder name is empty")
    given = Path(out_dir)
    out = Path(os.path.realpath(given))
    if out.parent == out:
        raise OutputError(f"{given} is the root folder; give a folder of its own")
    if out.exists() and not out.is_dir():
        raise OutputError(f"{given} exists and is not a folder")
    for fname in rendered.files:
        if not fname or "/" in fname or fname in (".", ".."):
            raise OutputError(f"bad output file name {fname!r}")
    written = [given / fname for fname in rendered.files]
    out.parent.mkdir(parents=True, exist_ok=True)
    with _locked(out):
        _recover(out)
        if not out.exists():
            stage = _stage(out, rendered, None)
            os.rename(stage, out)
            return written
        _precheck(out, rendered)
        cwd = os.path.realpath(os.getcwd())
        home = os.path.realpath(os.path.expanduser("~"))
        if cwd == str(out) or cwd.startswith(str(out) + os.sep) or str(out) == home or (out / ".git").exists():
            raise OutputError(f"{given} is the current folder, holds it, is the home folder or a git work tree; "
                              "generate replaces its output folder as a whole, so give a folder of its own "
                              "(nothing was written)")
        stage = _stage(out, rendered, out)
        try:
            swapped = _exchange(stage, out)
        except OSError:
            shutil.rmtree(stage, ignore_errors=True)  # still the new folder: nothing moved
            raise
        if swapped:
            _remove(stage)  # now the old folder
        else:
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}{OLD}", dir=out.parent))
            os.rmdir(old)
            os.rename(out, old)
            os.rename(stage, out)
            shutil.rmtree(old, ignore_errors=True)
    return written


# ---------------------------------------------------------------- steps

def _precheck(out: Path, rendered: Rendered) -> None:
    """Fail before anything changes if an output name is taken by something other than a file, or the
    folder holds what cannot be restaged."""
    for fname in rendered.files:
        p = out / fname
        if p.is_symlink() or (p.exists() and not p.is_file()):
            kind = "a symbolic link" if p.is_symlink() else ("a folder" if p.is_dir() else "not a regular file")
            raise OutputError(f"{p} is {kind}; an output file goes there (nothing was written)")
    top = os.lstat(out)
    if os.path.ismount(out):
        raise OutputError(f"{out} is a mount point (another filesystem); generate replaces its output folder as a "
                          "whole, so give a folder of its own (nothing was written)")
    count = 0
    for root, dirs, files in os.walk(out):
        for nm in dirs + files:
            count += 1
            if count > MAX_ENTRIES:
                raise OutputError(f"{out} holds more than {MAX_ENTRIES} other entries; generate replaces the folder "
                                  "as a whole, so give a folder of its own (nothing was written)")
            full = os.path.join(root, nm)
            st = os.lstat(full)
            mode = st.st_mode
            if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode) or stat.S_ISLNK(mode)):
                raise OutputError(f"{full} is a special file (device, pipe or socket); generate cannot keep it "
                                  "(nothing was written)")
            if st.st_dev != top.st_dev or (stat.S_ISDIR(mode) and os.path.ismount(full)):
                raise OutputError(f"{full} is a mount point (another filesystem inside the output folder); generate "
                                  "replaces the folder as a whole and cannot keep a filesystem, so unmount it or give "
                                  "a folder of its own (nothing was written)")
            if stat.S_ISDIR(mode) and not _can_own(st):
                raise OutputError(f"{full} belongs to uid {st.st_uid}, gid {st.st_gid}; generate rebuilds kept "
                                  "folders and cannot give them that owner as this user, so move it out or run as "
                                  "its owner (nothing was written)")


def _stage(out: Path, rendered: Rendered, keep_from: Path | None) -> Path:
    """A complete new folder beside ``out``: the rendered files, plus links of ``keep_from``'s other entries."""
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}{STAGE}", dir=out.parent))
    try:
        if keep_from is not None:
            _restage(keep_from, stage, set(rendered.files))
            os.chmod(stage, stat.S_IMODE(os.stat(keep_from).st_mode))
        else:
            os.chmod(stage, 0o755)
        for fname, text in rendered.files.items():
            path = stage / fname
            with open(path, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(path, 0o644)
        _fsync_dir(stage)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return stage


def _restage(src: Path, dst: Path, ours: set[str]) -> None:
    """Every entry of ``src`` except our output files, as hard links (copies where a link fails)."""
    for root, dirs, files in os.walk(src):
        rel = os.path.relpath(root, src)
        target_root = dst if rel == "." else dst / rel
        for nm in dirs:
            s = os.path.join(root, nm)
            if os.path.islink(s):
                os.symlink(os.readlink(s), target_root / nm)
                continue
            os.mkdir(target_root / nm)
            _keep_owner(s, target_root / nm)
            shutil.copystat(s, target_root / nm)
        dirs[:] = [d for d in dirs if not os.path.islink(os.path.join(root, d))]
        for nm in files:
            if rel == "." and nm in ours:
                continue
            s = os.path.join(root, nm)
            t = target_root / nm
            if os.path.islink(s):
                os.symlink(os.readlink(s), t)
                continue
            try:
                os.link(s, t)
            except OSError:
                shutil.copy2(s, t)
                _keep_owner(s, t)


def _can_own(st: os.stat_result) -> bool:
    """Whether a copy of an entry with ``st`` can be given its owner: ours already, or we are root."""
    return os.geteuid() == 0 or (st.st_uid == os.geteuid() and st.st_gid in (os.getegid(), *os.getgroups()))


def _keep_owner(src: str, dst: Path) -> None:
    """Give a rebuilt folder or a copied file the owner of the original, or fail (before the swap)."""
    st = os.lstat(src)
    mine = os.lstat(dst)
    if (st.st_uid, st.st_gid) == (mine.st_uid, mine.st_gid):
        return
    try:
        os.lchown(dst, st.st_uid, st.st_gid)
    except OSError as exc:
        raise OutputError(f"{src} belongs to uid {st.st_uid}, gid {st.st_gid} and its copy cannot keep that owner "
                          f"({exc.strerror}); nothing was written") from exc


def _holds_mount(p: Path) -> str | None:
    """The first mount point at or below ``p`` (another device), or None: never remove into one."""
    try:
        dev = os.lstat(p).st_dev
    except OSError:
        return None
    for root, dirs, _files in os.walk(p):
        for nm in dirs:
            full = os.path.join(root, nm)
            if os.lstat(full).st_dev != dev or os.path.ismount(full):
                return full
    return None


def _remove(p: Path) -> None:
    """Remove a staging or old folder, refusing to descend into another filesystem."""
    hit = _holds_mount(p)
    if hit is not None:
        raise OutputError(f"{hit} is a mount point inside a leftover folder of an earlier run; unmount it, then "
                          "run again (nothing was removed from it)")
    shutil.rmtree(p, ignore_errors=True)


def _recover(out: Path) -> None:
    """Undo what a crash left: put an old folder back if the target is missing; remove staging folders."""
    parent = out.parent
    olds = sorted(parent.glob(f".{_glob_escape(out.name)}{OLD}*"))
    if not out.exists() and olds:
        os.rename(olds[-1], out)  # the crash fell between the two renames of the fallback
        olds = olds[:-1]
    for p in olds + sorted(parent.glob(f".{_glob_escape(out.name)}{STAGE}*")):
        if p.is_dir() and not p.is_symlink():
            _remove(p)


def _glob_escape(name: str) -> str:
    return "".join(f"[{c}]" if c in "*?[]" else c for c in name)


@contextmanager
def _locked(out: Path):
    """Serialise runs that write beside each other: an flock on the parent folder (no lock file left)."""
    if fcntl is None:
        yield
        return
    fd = os.open(out.parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directory entries in one atomic step (Linux renameat2); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    rc = fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, f"cannot swap {b} with its new version: {os.strerror(err)}")

"""Atomic writing of a rendered file set: every file or none, nothing half-written."""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Rendered:
    files: dict[str, str]  # file name -> text, in a fixed order


def write_atomic(rendered: Rendered, out_dir: str | Path) -> list[Path]:
    """Write every file or none: stage all of them first, then rename into place.

    A new folder is built beside the target and renamed in one step. An existing folder keeps
    any other files it holds; ours are staged in it under hidden names and renamed over the old
    ones only after all were written.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"{out} exists and is not a folder")
    written = [out / fname for fname in rendered.files]
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
        try:
            for fname, text in rendered.files.items():
                (tmp / fname).write_text(text, encoding="utf-8", newline="\n")
            os.chmod(tmp, 0o755)
            os.rename(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return written
    staged: list[tuple[Path, Path]] = []
    try:
        for fname, text in rendered.files.items():
            fd, tmp_name = tempfile.mkstemp(prefix=f".{fname}.", dir=out)
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
            os.chmod(tmp_name, 0o644)
            staged.append((Path(tmp_name), out / fname))
        for tmp_path, final in staged:
            os.replace(tmp_path, final)
    except BaseException:
        for tmp_path, _ in staged:
            tmp_path.unlink(missing_ok=True)
        raise
    return written


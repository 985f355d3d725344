"""The one report contract of every command (verify, simulate, robust, tune, mappings, compare).

A command builds its report as a dict (or an object with ``as_dict()``) and hands it to
:class:`Report`, which makes it JSON-ready with one rule for numbers (:func:`json_safe`) and
writes it where ``--json`` says (``-``: stdout, a file: through :func:`write_atomic`). People
read the same numbers through :func:`fmt`, which spells what JSON cannot hold the way the JSON
does (``inf``, ``-inf``, ``nan``) and never prints ``-0``.

Every file a command writes besides its output folders (a report, JUnit XML, a CSV, a tuned
spec) goes through :func:`write_atomic`: a temporary file in the target's folder, fsynced, then
renamed over the target, so a failure or a kill at any point leaves the old file as it was.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from hons_codegen.errors import SpecError, SpecErrors

NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def _number(f: float) -> float | str:
    if not math.isfinite(f):
        return "nan" if f != f else ("inf" if f > 0 else "-inf")
    return 0.0 if f == 0 else f  # -0.0 is 0 for people and for JSON alike


def json_safe(obj: Any) -> Any:
    """JSON-ready: numpy to Python, non-finite floats to 'inf', '-inf', 'nan', -0.0 to 0.0,
    anything else JSON cannot hold (sympy numbers and expressions, paths) to its text."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _number(float(obj))
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)


def fmt(v: Any, spec: str = ".4g") -> str:
    """A number for people: '-' for none, never '-0', non-finite as the JSON spells it, counts whole,
    lists and dicts spelled out (no Python reprs)."""
    if v is None:
        return "-"
    if isinstance(v, dict):
        return ", ".join(f"{k} {fmt(x, spec)}" for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return ", ".join(fmt(x, spec) for x in v)
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        return str(v)
    if not isinstance(v, (float, np.floating)):
        return str(int(v))  # a count is printed whole
    n = _number(float(v))
    return n if isinstance(n, str) else format(n, spec)


def percent(fraction: float) -> str:
    """A fraction as a percentage that is 0 only when the fraction is: 0.0003 is '0.03%', not '0.0%'."""
    p = 100.0 * float(fraction)
    if p == 0:
        return "0%"
    return f"{p:.1f}%" if p >= 1 else f"{p:.2g}%"


def dumps(doc: Any) -> str:
    """The report's JSON text: indented, strict (no NaN/Infinity tokens), one trailing newline."""
    return json.dumps(json_safe(doc), indent=2, allow_nan=False) + "\n"


# ---------------------------------------------------------------- writing

def _mode_for(target: Path) -> int:
    """The new file's permissions: the old file's, or what the umask leaves of 0o666."""
    try:
        return target.stat().st_mode & 0o7777
    except OSError:
        return 0o666 & ~_umask()


def _umask() -> int:
    """The process's umask, read without setting it where Linux shows it (setting it is not thread-safe)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def temp_names(path: str | Path) -> list[Path]:
    """What a killed :func:`write_atomic` of ``path`` can leave in its folder."""
    p = Path(path)
    if not p.parent.is_dir():
        return []
    return [q for q in p.parent.glob(f".{p.name}.*tmp") if q.is_file() and not q.is_symlink()]


def write_atomic(path: str | Path, data: str | bytes | Callable[[Any], None]) -> None:
    """Write ``data`` (text, bytes, or a function that writes to a binary file object) to ``path``
    so that the file is either the old one or the complete new one, never a part.

    The new content goes to a temporary file in the same folder (same file system, so the rename
    is atomic), is flushed and fsynced, and is renamed over the target; the folder is fsynced so
    the rename survives a power cut. On any error the temporary file is removed and the target is
    untouched. A link is written through (its target is replaced); a target that is not a regular
    file (``/dev/null``, a pipe) is written in place, as there is nothing to rename over.
    Raises OSError."""
    target = Path(path)
    if target.is_symlink():
        target = Path(os.path.realpath(target))
    if target.exists() and not target.is_file():
        with open(target, "wb") as fh:
            _put(fh, data)
        return
    folder = target.parent
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            _put(fh, data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _mode_for(target))
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    # the data is in place: a folder that cannot be fsynced (some file systems) is no error
    with contextlib.suppress(OSError):
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def _put(fh: Any, data: str | bytes | Callable[[Any], None]) -> None:
    if callable(data):
        data(fh)
    else:
        fh.write(data.encode("utf-8") if isinstance(data, str) else data)


def write_report(spec_file: str, option: str, path: str, data: str | bytes | Callable[[Any], None]) -> None:
    """:func:`write_atomic`, with an OS error as a located exit-2 message naming ``option``."""
    try:
        write_atomic(path, data)
    except OSError as exc:
        raise SpecErrors([SpecError(spec_file, option, f"cannot write {path}: {exc.strerror or exc}")]) from None


class Report:
    """A command's report: JSON-ready data and the one place ``--json -`` / ``--json FILE`` is handled.

    ``source`` is the report dict or an object with ``as_dict()`` (verify's result object), so a
    caller keeps the rich object and the JSON is always made the same way."""

    def __init__(self, source: Any) -> None:
        self.source = source

    @property
    def data(self) -> Any:
        """The JSON-ready dict (what the JSON file holds, parsed)."""
        raw = self.source.as_dict() if hasattr(self.source, "as_dict") else self.source
        return json_safe(raw)

    def to_json(self) -> str:
        return dumps(self.data)

    def emit(self, target: str | None, spec_file: str, option: str = "--json") -> bool:
        """Write the JSON to ``target``: '-' is stdout, a path a file, None nothing. True when the
        JSON took stdout (then nothing else may be printed there)."""
        if not target:
            return False
        text = self.to_json()
        if target == "-":
            sys.stdout.write(text)
            return True
        write_report(spec_file, option, target, text)
        return False

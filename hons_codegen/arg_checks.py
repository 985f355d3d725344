"""Checks of command-line arguments that must fail before any work starts, with a located message.

A scheduler address is parsed and asked for a connection at once (a few seconds at most), so a
mistyped ``--scheduler`` is exit 2 and not a Dask traceback after the cases were drawn; an
output path (``-o``, ``--json``, ``--plots``) that cannot be written is refused before a run of
minutes. Each function raises ``SpecErrors`` naming the option.
"""

from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import urlsplit

from hons_codegen.errors import SpecError, SpecErrors

SCHEMES = ("tcp", "tls", "ws", "wss")  # Dask's network protocols; inproc:// lives inside one process only
CONNECT_TIMEOUT = 3.0


def _bad(where: str, option: str, message: str) -> SpecErrors:
    return SpecErrors([SpecError(where, option, message)])


def check_scheduler(where: str, address: str | None) -> None:
    """``tcp://HOST:PORT`` (or tls, ws, wss) that accepts a connection now."""
    if address is None:
        return
    import socket  # only a command given --scheduler asks (generate never does)

    try:
        parts = urlsplit(address.strip())
        port = parts.port
    except ValueError:
        raise _bad(where, "--scheduler", f"{address!r} is not an address like tcp://HOST:PORT") from None
    if parts.scheme not in SCHEMES or not parts.hostname or port is None or parts.path not in ("", "/"):
        why = ("an in-process scheduler (inproc://) exists only inside one Python process"
               if parts.scheme == "inproc" else f"expected {'/'.join(SCHEMES)}://HOST:PORT")
        raise _bad(where, "--scheduler", f"{address!r} is not a scheduler address: {why}")
    if not 1 <= port <= 65535:
        raise _bad(where, "--scheduler", f"port {port} of {address!r} is outside 1..65535")
    try:
        with socket.create_connection((parts.hostname, port), timeout=CONNECT_TIMEOUT):
            pass
    except OSError as exc:
        reason = "timed out" if isinstance(exc, (socket.timeout, TimeoutError)) else (exc.strerror or str(exc))
        raise _bad(where, "--scheduler", f"no scheduler answers at {address} ({reason}); start one with "
                   "`dask scheduler` or leave --scheduler out to run on this machine") from None


def check_output_file(where: str, option: str, path: str | None, *, allow_stdout: bool = True) -> None:
    """A file that can be written: not empty, not a folder, its folder creatable and writable."""
    if path is None or (allow_stdout and path == "-"):
        return
    if not path.strip() or "\0" in path:
        raise _bad(where, option, f"expected a file name, got {path!r}")
    p = Path(path)
    if p.is_dir():
        raise _bad(where, option, f"{path} is a folder; give a file name")
    if p.exists() and not os.access(p, os.W_OK):
        raise _bad(where, option, f"{path} is not writable")
    _check_parent(where, option, p.parent, path)


def check_output_dir(where: str, option: str, path: str | None) -> None:
    """A folder that exists or can be made: not empty, not a file, writable."""
    if path is None:
        return
    if not path.strip() or "\0" in path:
        raise _bad(where, option, f"expected a folder name, got {path!r}")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise _bad(where, option, f"{path} exists and is not a folder")
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise _bad(where, option, f"{path} is not writable")
        return
    _check_parent(where, option, p.parent, path)


def _check_parent(where: str, option: str, parent: Path, path: str) -> None:
    for q in [parent, *parent.parents]:
        if q.exists():
            if not q.is_dir():
                raise _bad(where, option, f"cannot write {path}: {q} is not a folder")
            if not os.access(q, os.W_OK | os.X_OK):
                raise _bad(where, option, f"cannot write {path}: {q} is not writable")
            return


def same_file(a: str, b: str) -> bool:
    """Whether two paths name one file (also through links), for a write that would replace its input."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)

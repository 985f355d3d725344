"""Work on the second core: a forked copy of this process computes one value while this one goes on.

The copy shares everything loaded so far (sympy, the spec, the law), so nothing is imported or
derived twice. Its value comes back pickled over a pipe. A copy that dies, raises or sends an
incomplete answer gives None, and the caller computes the value itself: the copy only ever saves
time. ``verify`` runs its numeric checks so (``verify.parallel``), ``generate`` its rendering
(``api.ahead``).

A fork is used only where it is safe and pays (``may_fork``): Linux, two usable cores, no other
thread running (a lock that thread holds would stay held in the copy), and not turned off by the
caller's environment variable.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any


def may_fork(env: str) -> bool:
    """Whether a forked copy may run now; ``env`` is the variable whose value 1 (or 0) turns it off."""
    if os.environ.get(env, "").strip() in ("1", "0"):
        return False
    if not hasattr(os, "fork") or not sys.platform.startswith("linux"):
        return False
    if threading.active_count() > 1:
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return cores >= 2


class Forked:
    """A value being computed in a forked copy: ``result()`` waits for it, ``cancel()`` drops it."""

    def __init__(self, pid: int, read_end: int) -> None:
        self.pid, self.read_end = pid, read_end
        self.done = False

    def result(self) -> Any | None:
        """The copy's value, or None when it did not deliver one."""
        if self.done:
            return None
        self.done = True
        with os.fdopen(self.read_end, "rb") as r:
            data = r.read()
        _, status = os.waitpid(self.pid, 0)
        if status != 0 or not data:
            return None
        try:
            return pickle.loads(data)
        except Exception:  # noqa: BLE001 - an incomplete answer: the caller computes it
            return None

    def cancel(self) -> None:
        """Stop the copy and reap it (its value is not wanted)."""
        if self.done:
            return
        self.done = True
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.close(self.read_end)
        os.waitpid(self.pid, 0)


def start(fn: Callable[[], Any], quiet: bool = False, memory_bytes: int | None = None) -> Forked:
    """Run ``fn()`` in a forked copy. ``quiet``: the copy's stdout and stderr go to /dev/null (its
    work is speculative and says nothing); ``memory_bytes``: its address space is capped, so a
    copy that would grow without bound fails (and the caller computes the value) instead."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()  # nothing buffered is written twice
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the copy: compute, send, leave without running any exit handler
        code = 0
        try:
            os.close(read_end)
            if quiet:
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 1)
                os.dup2(devnull, 2)
            if memory_bytes is not None:
                import resource

                resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
            data = pickle.dumps(fn(), protocol=pickle.HIGHEST_PROTOCOL)
            with os.fdopen(write_end, "wb") as w:
                w.write(data)
        except BaseException:  # noqa: BLE001 - the caller computes the value itself
            code = 1
        finally:
            os._exit(code)
    os.close(write_end)
    return Forked(pid, read_end)

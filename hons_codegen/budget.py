"""Wall-clock budgets for long computations: a deadline per thread and cooperative checkpoints.

``verify`` gives each check a budget; the loops that can run long (the interval branch-and-bound
of ``spec.intervals``) call ``checkpoint()``, which raises ``BudgetExceeded`` once the deadline of
the running thread has passed. Code that never calls ``checkpoint`` is bounded by the caller's
hard timeout instead (``verify.registry``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

_local = threading.local()


class BudgetExceeded(Exception):
    """The running computation used up its wall-clock budget."""


@contextmanager
def deadline(seconds: float | None) -> Iterator[None]:
    """Within the block, ``checkpoint()`` raises once ``seconds`` have passed (None: no limit).

    Nested budgets keep the earlier deadline.
    """
    old = getattr(_local, "deadline", None)
    new = None if seconds is None else time.monotonic() + seconds
    if old is not None and (new is None or old < new):
        new = old
    _local.deadline = new
    try:
        yield
    finally:
        _local.deadline = old


def cancel_thread(thread: threading.Thread) -> None:
    """Ask ``thread`` to stop at its next checkpoint (it cannot be stopped from outside otherwise)."""
    with _cancel_lock:
        _cancelled.add(thread.ident)


_cancel_lock = threading.Lock()
_cancelled: set[int | None] = set()


def remaining() -> float | None:
    d = getattr(_local, "deadline", None)
    return None if d is None else d - time.monotonic()


def checkpoint() -> None:
    d = getattr(_local, "deadline", None)
    if d is not None and time.monotonic() > d:
        raise BudgetExceeded("wall-clock budget exceeded")
    if _cancelled and threading.get_ident() in _cancelled:
        raise BudgetExceeded("cancelled: wall-clock budget exceeded")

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
def deadline(seconds: float | None, cancel: threading.Event | None = None) -> Iterator[None]:
    """Within the block, ``checkpoint()`` raises once ``seconds`` have passed (None: no limit) or once
    ``cancel`` is set (by the thread that gave up waiting). Nested budgets keep the earlier deadline."""
    old, old_cancel = getattr(_local, "deadline", None), getattr(_local, "cancel", None)
    new = None if seconds is None else time.monotonic() + seconds
    if old is not None and (new is None or old < new):
        new = old
    _local.deadline = new
    _local.cancel = cancel if cancel is not None else old_cancel
    try:
        yield
    finally:
        _local.deadline, _local.cancel = old, old_cancel


def remaining() -> float | None:
    d = getattr(_local, "deadline", None)
    return None if d is None else d - time.monotonic()


def checkpoint() -> None:
    d = getattr(_local, "deadline", None)
    if d is not None and time.monotonic() > d:
        raise BudgetExceeded("wall-clock budget exceeded")
    c = getattr(_local, "cancel", None)
    if c is not None and c.is_set():
        raise BudgetExceeded("cancelled: wall-clock budget exceeded")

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


@contextmanager
def hard_deadline(seconds: float | None) -> Iterator[None]:
    """Within the block, raise ``BudgetExceeded`` once ``seconds`` have passed, *anywhere*: for work
    that never calls ``checkpoint``, like one large ``sympy.diff``. In the main thread of a POSIX
    process a SIGALRM timer raises it (when no other timer is set); in any other thread (a Dask
    worker's, a notebook's) a watchdog thread raises it asynchronously in the working thread
    (``PyThreadState_SetAsyncExc``). Either way it lands between two Python bytecodes, so a
    single long call into C (a sleep, one flint operation) ends before it is raised."""
    import signal

    if seconds is None:
        yield
        return
    if (hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
            and signal.getitimer(signal.ITIMER_REAL)[0] == 0):
        def ring(signum, frame):  # noqa: ARG001 - the signal handler's signature
            raise BudgetExceeded("wall-clock budget exceeded")

        old = signal.signal(signal.SIGALRM, ring)
        signal.setitimer(signal.ITIMER_REAL, max(float(seconds), 1e-3))
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
        return
    with _watchdog(threading.get_ident(), max(float(seconds), 1e-3)):
        yield


@contextmanager
def _watchdog(ident: int, seconds: float) -> Iterator[None]:
    """Raise ``BudgetExceeded`` in thread ``ident`` after ``seconds`` unless the block ended first;
    an exception set but not yet delivered when the block ends is withdrawn, so it never lands
    in the caller's code after the block."""
    import ctypes

    set_async = ctypes.pythonapi.PyThreadState_SetAsyncExc  # (thread id, exception or NULL to withdraw)
    lock, state = threading.Lock(), {"active": True, "fired": False}

    def fire() -> None:
        with lock:
            if state["active"]:
                state["fired"] = set_async(ctypes.c_ulong(ident), ctypes.py_object(BudgetExceeded)) == 1

    timer = threading.Timer(seconds, fire)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        with lock:
            state["active"] = False
            if state["fired"]:
                set_async(ctypes.c_ulong(ident), None)  # withdraw it, if still pending

"""The checks on two cores: a forked copy of the process (the spec loaded, the law derived) runs one
share of the checks while this process runs the rest, so no second process loads the spec again.

Each check runs exactly as it does serially (the same function, the same Subject, its own budget);
only where it runs differs. The share sent to the other process is the numeric one (the spec's
numeric searches, the compiled C, the generated Python, CasADi): the symbolic checks stay here.
The results come back pickled over a pipe and are listed in the registry's order. A copy that dies
or sends an incomplete answer costs nothing but time: its checks are then run here.
Forking is used only where it is safe and pays: Linux, two usable cores, no ``HONS_VERIFY_JOBS=1``,
no other thread running (a lock held by one would stay held in the copy), and a run of many
checks (a test that runs one check stays in process).
"""

from __future__ import annotations

import os
import pickle
import sys
import threading
from collections.abc import Callable

from hons_codegen.verify.registry import CheckDef, Result

# the check modules whose checks the other process runs (mostly numeric: compiled code, searches)
OTHER = ("hons_codegen.verify.checks.spec", "hons_codegen.verify.checks.implementation",
         "hons_codegen.verify.checks.deployment", "hons_codegen.verify.checks.caller")
MIN_CHECKS = 20  # fewer checks than this run in one process (forking costs a few milliseconds)


def jobs(todo: list[CheckDef]) -> int:
    """1 or 2: how many processes run ``todo``."""
    env = os.environ.get("HONS_VERIFY_JOBS", "").strip()
    if env in ("1", "0"):
        return 1
    if not hasattr(os, "fork") or not sys.platform.startswith("linux") or len(todo) < MIN_CHECKS:
        return 1
    if threading.active_count() > 1:  # a lock another thread holds would stay held in the copy
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return 2 if cores >= 2 else 1


def split(todo: list[CheckDef]) -> tuple[list[CheckDef], list[CheckDef]]:
    """(here, there): the registry's order kept within each share."""
    there = [cd for cd in todo if getattr(cd.fn, "__module__", "") in OTHER]
    return [cd for cd in todo if cd not in there], there


def run_forked(there: list[CheckDef], subj, run: Callable[[list[CheckDef], object], object]):
    """Start ``run(there, subj)`` in a forked child; returns a function that waits for its results
    (None when the child did not deliver them all: a list of ``Result`` covering ``there``, or a
    (text, such a list) pair)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()  # nothing buffered is written twice
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: run its share, send it, leave without running any exit handler
        code = 0
        try:
            os.close(read_end)
            data = pickle.dumps(run(there, subj), protocol=pickle.HIGHEST_PROTOCOL)
            with os.fdopen(write_end, "wb") as w:
                w.write(data)
        except BaseException:  # noqa: BLE001 - the parent runs the share itself
            code = 1
        finally:
            os._exit(code)
    os.close(write_end)

    def wait() -> list[Result] | None:
        with os.fdopen(read_end, "rb") as r:
            data = r.read()
        _, status = os.waitpid(pid, 0)
        if status != 0 or not data:
            return None
        try:
            got = pickle.loads(data)
        except Exception:  # noqa: BLE001 - an incomplete answer: run the share here
            return None
        rs = got[1] if isinstance(got, tuple) and len(got) == 2 and isinstance(got[0], str) else got
        if not isinstance(rs, list) or not all(isinstance(r, Result) for r in rs):
            return None
        ids = {r.id for r in rs}
        return got if all(cd.id in ids for cd in there) else None

    return wait

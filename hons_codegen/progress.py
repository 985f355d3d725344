"""Progress bars for long work: on a terminal only.

A bar written into a redirected file or a CI log is noise (tqdm's carriage returns end up in the
file), and under ``--json -`` it would sit beside the report. So every bar of the tool is made
here, shown only when asked for and when stderr is a terminal.
"""

from __future__ import annotations

import sys
from typing import Any

_BAR: Any = None


def _bar_class() -> Any:
    """tqdm with no monitor thread (its watch for stalled bars), set on a subclass so a caller's own
    tqdm keeps its setting: a thread alive when verify forks would leave its locks held in the copy,
    so verify would not fork (verify.parallel)."""
    global _BAR
    if _BAR is None:
        from tqdm import tqdm

        class Bar(tqdm):
            monitor_interval = 0

        _BAR = Bar
    return _BAR


def bar(total: int, desc: str, unit: str, enabled: bool = True) -> Any:
    """A tqdm bar on stderr, disabled unless ``enabled`` and stderr is a terminal."""
    stream = sys.stderr
    on = enabled and bool(getattr(stream, "isatty", lambda: False)())
    return _bar_class()(total=total, desc=desc, unit=unit, file=stream, disable=not on, leave=False,
                        dynamic_ncols=True)

"""What every command's report shares: JSON that holds no NaN/inf or numpy scalars, and one way to
write a report file that turns an OS error into a located exit-2 message (never a traceback)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hons_codegen.errors import SpecError, SpecErrors


def json_safe(obj):
    """JSON-safe: numpy to Python, non-finite floats to the strings 'inf', '-inf', 'nan'."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else ("nan" if f != f else ("inf" if f > 0 else "-inf"))
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def write_report(spec_file: str, option: str, path: str, text: str) -> None:
    """Write ``text`` to ``path`` (folders made); SpecErrors naming ``option`` when that fails."""
    try:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise SpecErrors([SpecError(spec_file, option, f"cannot write {path}: {exc.strerror or exc}")]) from None

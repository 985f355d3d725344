"""Copy the backends' runtime sources (``backends/<lang>/runtime/``) into the emitted files.

The runtime is ordinary source (C or Python) that compiles, imports and lints on its own. As in
CasADi's runtime, it is written with a fixed placeholder prefix, ``hons_`` for identifiers and
``HONS_`` for macros, which is replaced by the spec's name when a piece is copied; the spec's own
parts (plant, bounds, reference, defaults) stay in the thin templates. A file is cut into named
sections by marker lines (``/* hons-runtime: body */`` in C, ``# hons-runtime: body`` in Python);
the text before the first marker is the file's own preamble and is never copied.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

_MARKER = re.compile(r"^\s*(?:/\*|#)\s*hons-runtime:\s*([A-Za-z_]\w*)\s*(?:\*/)?\s*$")
_LOWER = re.compile(r"\bhons_")
_UPPER = re.compile(r"\bHONS_")


def substitute_prefix(text: str, name: str) -> str:
    """hons_x -> NAME_x and HONS_X -> UPPER-NAME_X, only where the placeholder starts a word."""
    text = _LOWER.sub(lambda _m: f"{name}_", text)
    return _UPPER.sub(lambda _m: f"{name.upper()}_", text)


@cache
def sections(path: Path) -> dict[str, str]:
    """The named sections of a runtime file, each without its marker line and outer blank lines."""
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _MARKER.match(line)
        if m:
            if m.group(1) in found:
                raise ValueError(f"{path.name}: section {m.group(1)!r} twice")
            current = found[m.group(1)] = []
        elif current is not None:
            current.append(line)
    return {key: "\n".join(lines).strip("\n") for key, lines in found.items()}


def section(path: Path, key: str, name: str) -> str:
    """Section ``key`` of the runtime file at ``path``, prefix replaced by the spec's ``name``."""
    try:
        text = sections(path)[key]
    except KeyError:
        raise ValueError(f"{path.name} has no runtime section {key!r}") from None
    return substitute_prefix(text, name)


def whole(path: Path, name: str) -> str:
    """The whole file with the prefix replaced, preamble included: it then builds on its own."""
    return substitute_prefix(path.read_text(encoding="utf-8"), name)

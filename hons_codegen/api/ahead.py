"""``generate``'s rendering started ahead, on the second core, while this process proves the spec.

Loading a new spec is mostly proving it (its conditions over the horizon, the names and constants
of its law), and rendering it needs none of those proofs' results. A forked copy
(``hons_codegen.forked``) therefore reads the spec without proving anything
(``derive.load.read_unproven``) and renders it, while this process loads it as always. Nothing the
copy made is used unless the proven spec is the copy's spec: when its fingerprint and generate's
options are equal, the copy's files are stored in the cache under that key (``hons_codegen.cache``,
where generate's rendering looks first); a spec the proofs refuse stops the copy unused. So the
files written are the bytes this process would render (the rendering is deterministic), and a
copy that fails or differs only means the files are rendered here, as without it.

It runs for the command line only (``cli.run``: a program calling the API is never forked), and
only where it can pay: the cache on (the copy's files reach generate through it), a fork allowed
(``forked.may_fork``; ``HONS_GENERATE_JOBS=1`` turns it off), no template folder given (those
renders are not cached), and no rendering of this spec cached already.
"""

from __future__ import annotations

import json
from typing import Any

from hons_codegen import cache, forked

ENV = "HONS_GENERATE_JOBS"
MEMORY_HEADROOM = 4 << 30  # bytes of address space the copy may add to what the process holds


class Ahead:
    """A rendering in a forked copy, for one spec file and generate's options."""

    def __init__(self, path: str, real: str | None, caller_signals: str | None) -> None:
        self.path, self.real, self.caller_signals = path, real, caller_signals
        self.child = forked.start(self._render, quiet=True, memory_bytes=_address_space() + MEMORY_HEADROOM)

    def _render(self) -> tuple[str, list[list[str]]] | None:
        """In the copy: the cache key and the files of the spec as read, unproven."""
        from hons_codegen.codegen.emit import render
        from hons_codegen.derive.load import read_unproven

        spec = read_unproven(self.path, self.real)
        key = _key(spec, self.real, self.caller_signals)
        if key is None or cache.get("render", key) is not None:
            return None
        return _text(key), [list(f) for f in render(spec, _options(spec, self.real, self.caller_signals)).files.items()]

    def offer(self, spec: Any) -> bool:
        """Wait for the copy; store its files under the proven ``spec``'s key when the copy rendered
        this spec with these options. Whether they were stored."""
        got = self.child.result()
        try:
            key = _key(spec, self.real, self.caller_signals)
        except Exception:  # noqa: BLE001 - options generate itself will refuse, with its own message
            return False
        if key is None or not isinstance(got, tuple) or len(got) != 2 or got[0] != _text(key):
            return False
        cache.put("render", key, got[1])
        return True

    def cancel(self) -> None:
        self.child.cancel()


def start(path: str, real: str | None, caller_signals: str | None, templates: str | None) -> Ahead | None:
    """An ``Ahead`` for generate of ``path``, or None where it cannot pay."""
    if templates is not None or cache.folder() is None or not forked.may_fork(ENV):
        return None
    return Ahead(path, real, caller_signals)


def _options(spec: Any, real: str | None, caller_signals: str | None):
    from hons_codegen.codegen.options import for_spec

    return for_spec(spec, real, caller_signals)


def _key(spec: Any, real: str | None, caller_signals: str | None) -> tuple | None:
    """The key ``codegen.emit.render`` caches this rendering under; None for a spec's own templates."""
    if spec.templates is not None:
        return None
    return (cache.fingerprint(spec), _options(spec, real, caller_signals).as_dict(spec))


def _text(key: tuple) -> str:
    return json.dumps(list(key), sort_keys=True)


def _address_space() -> int:
    """The process's virtual size now (bytes), from /proc (Linux, the only place a copy is forked)."""
    try:
        with open("/proc/self/statm") as fh:
            import resource

            return int(fh.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):
        return 8 << 30

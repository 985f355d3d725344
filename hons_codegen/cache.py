"""A small on-disk cache of derived results, keyed by a hash of their exact inputs.

What ``generate`` derives for a spec before it can write anything (the names the derivation
uses, the law's constants checked against the real type, the proofs of the conditions over the
horizon, the generated files) is a pure function of the resolved spec, the tool's own files and
sympy's version. Each process used to derive them again; the cache keeps them in
``$HONS_CODEGEN_CACHE`` (else ``$XDG_CACHE_HOME/hons-codegen``, else ``~/.cache/hons-codegen``;
``HONS_CODEGEN_CACHE=off`` turns it off). The key holds the spec's ``fingerprint`` (its exact
content) and the SHA-256 of every file of the package and its templates, so an edited tool or spec
never reads an entry of another; an entry records its whole key and a
checksum of its value, and one that does not match (stale, cut short, edited) is ignored and
recomputed. Writes are atomic (a temporary file renamed into place); a cache that cannot be
written (read-only home) only means the result is computed again next time.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

_PACKAGE = Path(__file__).resolve().parent
OFF = "off"
MAX_ENTRIES = 2000  # per folder (derived results, compiled templates); beyond it the oldest go first


def folder() -> Path | None:
    """The cache folder, or None when the cache is turned off."""
    own = os.environ.get("HONS_CODEGEN_CACHE")
    if own is not None:
        return None if own.strip().lower() in (OFF, "", "0", "no") else Path(own)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hons-codegen"


@cache
def code_key() -> str:
    """SHA-256 of what a derived result is a function of besides its own inputs: every file of the
    package (sources, the forms table, the runtime's C) and the templates, by relative path, and
    sympy's and Python's versions."""
    import sympy

    shipped = _PACKAGE / "_templates"
    roots = [_PACKAGE] + ([] if shipped.is_dir() else [_PACKAGE.parent / "templates"])
    h = hashlib.sha256()
    for root in roots:
        for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
            h.update(str(path.relative_to(root.parent)).encode() + b"\0")
            h.update(path.read_bytes() + b"\0")
    h.update(f"sympy {sympy.__version__}; python {sys.version}".encode())
    return h.hexdigest()


def _key_text(namespace: str, parts: tuple) -> str:
    return json.dumps([code_key(), namespace, list(parts)], sort_keys=True)


def _path(root: Path, key: str) -> Path:
    return root / "derived" / f"{hashlib.sha256(key.encode()).hexdigest()}.json"


def _checksum(value_text: str) -> str:
    return hashlib.sha256(value_text.encode()).hexdigest()


def get(namespace: str, parts: tuple) -> Any | None:
    """The stored value of ``(namespace, parts)``, or None when there is none that matches its key
    and checksum (a value of None is therefore never stored)."""
    root = folder()
    if root is None:
        return None
    key = _key_text(namespace, parts)
    try:
        entry = json.loads(_path(root, key).read_text(encoding="utf-8"))
        value_text = entry["value"]
        if entry["key"] != key or entry["sha256"] != _checksum(value_text):
            return None
        return json.loads(value_text)
    except (OSError, ValueError, KeyError, TypeError, RecursionError):  # absent, unreadable, cut short, not ours
        return None


def put(namespace: str, parts: tuple, value: Any) -> None:
    """Store a JSON-representable ``value`` under ``(namespace, parts)`` atomically; errors ignored."""
    root = folder()
    if root is None or value is None:
        return
    key = _key_text(namespace, parts)
    value_text = json.dumps(value, sort_keys=True)
    target = _path(root, key)
    entry = json.dumps({"key": key, "sha256": _checksum(value_text), "value": value_text})
    write_atomic(target, entry.encode("utf-8"))


def write_atomic(target: Path, data: bytes) -> None:
    """``data`` into ``target`` through a temporary file renamed into place (a reader sees the old
    entry or the new one, never a part); then the folder pruned to ``MAX_ENTRIES``. Errors ignored."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".tmp-", suffix=target.suffix)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        _prune(target.parent)
    except OSError:
        return


def _prune(where: Path) -> None:
    """Keep the folder bounded: past ``MAX_ENTRIES`` files, the least recently written go down to 80%."""
    with os.scandir(where) as it:
        entries = [e for e in it if e.is_file()]
    if len(entries) <= MAX_ENTRIES:
        return
    entries.sort(key=lambda e: e.stat().st_mtime)
    for e in entries[: len(entries) - int(0.8 * MAX_ENTRIES)]:
        Path(e.path).unlink(missing_ok=True)


def cached(namespace: str, parts: tuple, compute: Callable[[], Any]) -> Any:
    """``get``, else ``compute()`` stored with ``put``: the value JSON gives back either way, so a
    cached and a fresh call return equal values."""
    hit = get(namespace, parts)
    if hit is not None:
        return hit
    value = compute()
    put(namespace, parts, value)
    return json.loads(json.dumps(value, sort_keys=True))


def jinja_folder() -> Path | None:
    """Where jinja2 keeps the compiled templates (``FileSystemBytecodeCache``), or None when off."""
    root = folder()
    return None if root is None else root / "jinja2"


# the built-in templates compiled when the wheel was built (hatch_build.py): read where the user's
# folder has no entry yet, never written; absent in a checkout and an editable install
SHIPPED_TEMPLATES = _PACKAGE / "_compiled_templates"


def _jinja_cache_class() -> type:
    import jinja2

    class CompiledTemplates(jinja2.BytecodeCache):
        """jinja2's compiled templates on disk: keyed by the template's name, its file (relative to
        the built-in templates' folder when it is one of them, so an installed copy finds the entries
        the wheel's build wrote), jinja2's and Python's versions and the environment's options;
        jinja2 itself also checks the source's checksum. Each file carries the SHA-256 of its bytes,
        so a cut-short or edited entry is compiled afresh. A template the user's folder has not seen
        is read from ``shipped`` when that holds a matching entry."""

        def __init__(self, directory: Path, salt: str, templates: Path | None, shipped: Path | None) -> None:
            self.directory, self.salt, self.templates, self.shipped = directory, salt, templates, shipped

        def get_cache_key(self, name: str, filename: str | None = None) -> str:
            where = filename
            if filename is not None and self.templates is not None:
                path = Path(filename)
                if path.is_relative_to(self.templates):
                    where = "<templates>/" + path.relative_to(self.templates).as_posix()
            return hashlib.sha256(f"{self.salt}\0{name}\0{where}".encode()).hexdigest()

        def load_bytecode(self, bucket: jinja2.bccache.Bucket) -> None:
            for where in (self.directory, self.shipped):
                if where is None:
                    continue
                try:
                    data = (where / f"{bucket.key}.j2c").read_bytes()
                    digest, body = data[:32], data[32:]
                    if hashlib.sha256(body).digest() == digest:
                        bucket.bytecode_from_string(body)  # jinja2 resets it on another source or version
                except Exception:  # noqa: BLE001 - absent or unusable: the next place, else compiled afresh
                    bucket.reset()
                if bucket.code is not None:
                    return

        def dump_bytecode(self, bucket: jinja2.bccache.Bucket) -> None:
            body = bucket.bytecode_to_string()
            write_atomic(self.directory / f"{bucket.key}.j2c", hashlib.sha256(body).digest() + body)

    return CompiledTemplates


def jinja_cache(options: tuple, templates: Path | None = None) -> Any | None:
    """A ``jinja2.BytecodeCache`` for an environment of these ``options`` whose built-in templates
    are in ``templates`` (None when the cache is off)."""
    where = jinja_folder()
    if where is None:
        return None
    import jinja2

    shipped = SHIPPED_TEMPLATES if SHIPPED_TEMPLATES.is_dir() else None
    return _jinja_cache_class()(where, f"jinja2 {jinja2.__version__}; {sys.version}; {options!r}",
                                None if templates is None else templates.resolve(), shipped)


def fingerprint(value: Any) -> str:
    """SHA-256 of a value's exact content: dataclasses field by field, sympy objects by ``srepr``
    (which spells assumptions and classes, where ``str`` may not), containers in their order. The
    key of a result derived from a ``Spec`` is the spec's fingerprint, so a spec changed after loading
    (``dataclasses.replace``) is another key, never its file's entry."""
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()


def _feed(h: Any, value: Any) -> None:
    import dataclasses as dc

    import sympy as sp

    if isinstance(value, sp.Basic):
        h.update(b"S" + sp.srepr(value).encode() + b"\0")
    elif dc.is_dataclass(value) and not isinstance(value, type):
        h.update(b"D" + type(value).__qualname__.encode() + b"(")
        for f in dc.fields(value):
            h.update(f.name.encode() + b"=")
            _feed(h, getattr(value, f.name))
        h.update(b")")
    elif isinstance(value, dict):
        h.update(b"{")
        for k, v in value.items():
            _feed(h, k)
            _feed(h, v)
        h.update(b"}")
    elif isinstance(value, (tuple, list)):
        h.update(b"T(" if isinstance(value, tuple) else b"L(")
        for v in value:
            _feed(h, v)
        h.update(b")")
    elif isinstance(value, (frozenset, set)):
        h.update(b"F(")
        for text in sorted(repr(v) for v in value):
            h.update(text.encode() + b",")
        h.update(b")")
    else:
        h.update(b"R" + type(value).__qualname__.encode() + b":" + repr(value).encode() + b"\0")

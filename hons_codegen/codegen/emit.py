"""Render the program through each backend's thin jinja2 templates into a set of file texts.

Everything that decides *what* the code says happens in Python (the backends' printers and
statement writers); the templates only place the pieces. ``render`` derives one frozen
``Program`` and loops over the backends (``backends.builtin()``), each turning it into its own
template context. Output is a pure function of the spec's bytes and the tool version: no dates,
no paths outside the spec's name, no hash-ordered iteration.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from hons_codegen import cache
from hons_codegen.codegen.files import Rendered, write_atomic
from hons_codegen.codegen.options import Options
from hons_codegen.spec.model import Spec

if TYPE_CHECKING:  # the backends, their printers and jinja2 are imported when files are rendered, not read back
    from hons_codegen.codegen.backends.base import Backend

__all__ = ["_header_lines", "generate", "render"]


def render(spec: Spec, options: Options | None = None, backends: Sequence[Backend] | None = None,
           cached: bool = False) -> Rendered:
    """Every file of ``spec`` (with ``options`` applied) from each backend (the built-in ones unless
    given), listed by the outputs' rank, then the manifest that lists them. ``cached`` (what
    ``generate`` asks, through the API's ``Design``), with the built-in backends and templates: the
    files are kept in ``hons_codegen.cache`` under the spec's fingerprint and the options (the same
    spec renders the same bytes), so a later process reads them instead. The other callers (verify,
    the simulations) render afresh, so what they compare is always this process's rendering."""
    options = options or Options()
    if cached and backends is None and options.templates is None:  # built-in backends and templates: in the key
        key = (cache.fingerprint(spec), options.as_dict(spec))
        hit = cache.get("render", key)
        if isinstance(hit, list) and all(isinstance(f, list) and len(f) == 2 for f in hit):
            return Rendered({name: text for name, text in hit})
        rendered = _render(spec, options, None)
        cache.put("render", key, list(rendered.files.items()))  # pairs: the files' order is kept
        return rendered
    return _render(spec, options, backends)


def _header_lines(spec: Spec) -> list[str]:
    """The generated files' header lines (the FMU wrappers' header too)."""
    from hons_codegen.codegen.context import header_lines

    return header_lines(spec)


def _render(spec: Spec, options: Options, backends: Sequence[Backend] | None) -> Rendered:
    from hons_codegen.codegen import backends as registry
    from hons_codegen.codegen.manifest import manifest_name, manifest_text
    from hons_codegen.derive.program import program_of

    spec_g = options.apply(spec)
    program = program_of(spec_g, options.caller_signals)
    made: list[tuple[int, str, str]] = []
    records: dict[str, dict] = {}
    for backend in registry.builtin() if backends is None else backends:
        texts, recs = backend.render(program, spec_g, options.templates)
        ranks = {o.pattern.format(name=spec.name): o.rank for o in backend.outputs}
        made += [(ranks[fname], fname, text) for fname, text in texts.items()]
        records |= recs
    files = {fname: text for _rank, fname, text in sorted(made, key=lambda m: m[0])}
    files[manifest_name(spec)] = manifest_text(spec_g, files, options.as_dict(spec), records)
    return Rendered(files)


def generate(spec: Spec, out_dir: str | Path, options: Options | None = None) -> list[Path]:
    return write_atomic(render(spec, options), out_dir)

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

from hons_codegen.codegen import backends as registry
from hons_codegen.codegen.backends.base import Backend
from hons_codegen.codegen.context import header_lines as _header_lines  # the FMU wrappers' header too
from hons_codegen.codegen.files import Rendered, write_atomic
from hons_codegen.codegen.manifest import manifest_name, manifest_text
from hons_codegen.codegen.options import Options
from hons_codegen.derive.program import program_of
from hons_codegen.spec.model import Spec

__all__ = ["_header_lines", "generate", "render"]


def render(spec: Spec, options: Options | None = None, backends: Sequence[Backend] | None = None) -> Rendered:
    """Every file of ``spec`` (with ``options`` applied) from each backend (the built-in ones unless
    given), listed by the outputs' rank, then the manifest that lists them."""
    options = options or Options()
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

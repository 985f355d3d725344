"""A backend is one object: everything ``render`` needs to know of a target language.

Modelled on SymForce's per-language codegen configs: a small frozen value names the backend's
template folder, the templates it renders and the files they become, its printer, its statement
writer, and the function that turns the one frozen ``Program`` (and the spec's own values) into
that backend's template context. ``codegen.emit.render`` is a loop over backends; nothing outside
a backend's folder knows how the language is spelled. ``backends/README.md`` is the recipe.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import jinja2

from hons_codegen import template_dirs
from hons_codegen.codegen.printing import SharedPrinter
from hons_codegen.codegen.statements import StatementWriter
from hons_codegen.derive.program import Program
from hons_codegen.spec.model import Spec


@dataclass(frozen=True)
class Output:
    """One file a backend writes: ``pattern`` with ``{name}`` the spec's name, rendered from
    ``template`` in the backend's folder; ``rank`` orders the files of all backends as ``generate``
    lists them (the manifest comes last)."""

    pattern: str
    template: str
    rank: int


@dataclass(frozen=True)
class Backend:
    """A target language: its templates, printer, statement writer and template context."""

    name: str  # its folder in templates/ and in a user's --templates DIR
    outputs: tuple[Output, ...]
    printer: type[SharedPrinter]  # how an expression is spelled
    writer: type[StatementWriter]  # how the program's blocks are spelled
    # (backend, program, spec) -> the context every template of this backend is rendered with
    make_context: Callable[[Backend, Program, Spec], dict]
    template_dir: Path  # the built-in templates (templates/<name>/ at the top level)
    runtime_dir: Path | None = None  # ordinary sources copied into the output (codegen.runtime)

    @property
    def templates(self) -> dict[str, str]:
        """Output pattern -> template, in the order the backend lists them."""
        return {o.pattern: o.template for o in self.outputs}

    def context(self, program: Program, spec: Spec) -> dict:
        return self.make_context(self, program, spec)

    def environment(self, user: str | Path | None = None) -> jinja2.Environment:
        """The user's ``DIR/<name>/`` first (``--templates``), then the built-in folder."""
        return template_dirs.environment(self.name, user, self.template_dir)

    def render(self, program: Program, spec: Spec, user: str | Path | None = None) -> tuple[dict, dict]:
        """({file name: text}, {"<name>/<template>": manifest record}) of this backend."""
        ctx = self.context(program, spec)
        env = self.environment(user)
        files, records = {}, {}
        for o in self.outputs:
            files[o.pattern.format(name=spec.name)] = env.get_template(o.template).render(**ctx)
            records[f"{self.name}/{o.template}"] = template_dirs.record(self.name, o.template, user, self.template_dir)
        return files, records

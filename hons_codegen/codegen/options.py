"""What one `generate` run adds to the spec: a real-type override and caller-supplied signals.

Both are command-line options (``--real``, ``--caller-signals``), so one spec serves a double build
for the desk and a float build for the target; a spec may also name its caller signals
(``codegen.caller_signals``), which the option then overrides. They are recorded in
``NAME_manifest.json``, and ``generate --check`` must be given the same ones to find no drift.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from hons_codegen.derive.program import CallerSignals
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.spec.model import Spec

REALS = ("double", "float")


@dataclass(frozen=True)
class Options:
    real: str | None = None  # None: the spec's codegen.real
    caller_signals: CallerSignals | None = None
    templates: str | None = None  # a user's folder laid out like templates/ (generate --templates)
    templates_spec: str | None = None  # codegen.templates as written, when ``templates`` came from the spec

    def apply(self, spec: Spec) -> Spec:
        """The spec as generated: codegen.real replaced when overridden, after the check the loader
        makes for codegen.real (every constant of the law a normal number of that type)."""
        if self.real is None or self.real == spec.real:
            return spec
        from hons_codegen.derive.program import constant_problems

        out = dataclasses.replace(spec, real=self.real)
        problems = constant_problems(out)
        if problems:
            raise SpecErrors([SpecError(spec.file, "--real", f"the law's constants do not fit {self.real}: in {name}, "
                                        f"{why}") for name, why in problems[:3]])
        return out

    def as_dict(self, spec: Spec) -> dict:
        cs = self.caller_signals
        out = {"real": self.real, "caller_signals": {"reference": cs.reference, "bounds": [
            spec.states[i].name for i in cs.bounds]} if cs is not None and cs.any else None}
        if self.templates is not None and self.templates_spec is not None:  # relative to the spec: any cwd
            out["templates"] = self.templates_spec
            out["templates_from"] = "codegen.templates"
        elif self.templates is not None:
            out["templates"] = self.templates
        return out

    def argv(self, spec: Spec) -> list[str]:
        """The command-line options that reproduce these (for messages)."""
        out = ["--real", self.real] if self.real else []
        cs = self.caller_signals
        if cs is not None and cs.any:
            items = (["reference"] if cs.reference else []) + [spec.states[i].name for i in cs.bounds]
            out += ["--caller-signals", ",".join(items)]
        if self.templates is not None and self.templates_spec is None:  # the spec's codegen.templates needs none
            out += ["--templates", self.templates]
        return out


def for_spec(spec: Spec, real: str | None = None, caller_signals: str | None = None,
             templates: str | None = None, templates_spec: str | None = None) -> Options:
    """The options as the command line forms them: the spec's codegen.caller_signals unless given
    (one place for ``generate``, ``fmu`` and the Python API)."""
    cs = caller_signals
    if cs is None and spec.caller_signals:
        cs = ",".join(spec.caller_signals)
    return Options(real=real, caller_signals=parse_caller_signals(cs, spec) if cs is not None else None,
                   templates=templates, templates_spec=templates_spec)


def parse_caller_signals(text: str, spec: Spec, where: str = "--caller-signals") -> CallerSignals:
    """``reference`` and/or state names, comma separated (``reference,x1``); SpecErrors otherwise."""
    names = [s.name for s in spec.states]
    items = [w.strip() for w in text.split(",") if w.strip()]
    errors, bounds, ref = [], [], False
    for w in items:
        if w == "reference":
            ref = True
        elif w in names:
            if names.index(w) not in bounds:
                bounds.append(names.index(w))
        else:
            errors.append(SpecError(where, "", f"{w!r} is neither 'reference' nor a state of {spec.name} "
                                    f"({', '.join(names)})"))
    if not items:
        errors.append(SpecError(where, "", "expected 'reference' and/or state names, comma separated"))
    if errors:
        raise SpecErrors(errors)
    return CallerSignals(ref, tuple(sorted(bounds)))

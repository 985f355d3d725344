"""``hons_codegen.load(path)`` and the ``Design`` it returns: every command as a call.

Each call runs what the command line runs (the same functions, the same defaults, the same
report dicts); the CLI's argument parser builds the options, so a default changed there is the
API's default too. Bad input raises ``SpecError`` whose ``problems`` are the lines the CLI prints.
Heavy dependencies (CasADi, matplotlib, Dask) are imported by the calls that need them only.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import sys
import tempfile
import types
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hons_codegen import errors

if TYPE_CHECKING:  # the report classes (and numpy with them) are imported by the calls that return them
    from hons_codegen.api.reports import (
        CompareReport,
        MappingsReport,
        RobustReport,
        SimulationRun,
        TuneReport,
        VerifyReport,
    )

Problem = errors.SpecError
"""One problem of a spec: ``.file``, ``.line`` (the YAML line, or None), ``.field``, ``.message``;
``str()`` is the line the CLI prints after ``error:``."""


class SpecError(errors.SpecErrors):
    """The spec or an argument is refused: ``problems`` holds every problem found, each with its
    file, line, field and message, in the order the CLI prints them (``error: FILE:LINE: FIELD: ...``)."""

    @property
    def problems(self) -> list[Problem]:
        return list(self.errors)


@contextlib.contextmanager
def located() -> Iterator[None]:
    """The tool's bad-input exceptions as one ``SpecError``."""
    try:
        yield
    except SpecError:
        raise
    except errors.SpecErrors as exc:
        raise SpecError(list(exc.errors), exc.notes) from None
    except errors.SpecError as exc:
        raise SpecError([exc]) from None


def _args(command: str, path: str, argv: Sequence[str]) -> Any:
    """The CLI's parsed arguments for ``command`` (its defaults, its checks), or SpecError."""
    from hons_codegen.arguments import build_parser

    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            args = build_parser().parse_args([command, path, *argv])
    except SystemExit:
        msg = err.getvalue().strip().splitlines()
        raise SpecError([Problem(path, command, msg[-1].removeprefix("hons-codegen: error: ") if msg
                                 else "bad arguments")]) from None
    args.argv = [command, path, *argv]
    return args


def _opt(flag: str, value: Any) -> list[str]:
    if value is None or value is False:
        return []
    if value is True:
        return [flag]
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    return [flag, str(value)]


def load(path: str | Path) -> Design:
    """Read, validate and resolve a spec file (every problem at once, as ``SpecError``)."""
    from hons_codegen.derive.load import load_spec

    with located():
        return Design(str(path), load_spec(path))


class Design:
    """One loaded spec and what the tool does with it."""

    def __init__(self, path: str, spec: Any) -> None:
        self.path = path
        self.spec = spec  # the resolved hons_codegen.spec.model.Spec

    def __repr__(self) -> str:
        s = self.spec
        states = ", ".join(f"{st.name} ({'/'.join(sorted({pc.kind for pc in st.pieces}))})" for st in s.states)
        return f"<Design {s.name} from {self.path}: n = {s.n}, p = {s.p}, horizon {float(s.horizon):g} s; {states}>"

    @functools.cached_property
    def derivation(self):
        """The law as closed sympy expressions: .xi[i], .mu[i], .nu[i], .alpha[i], .u, .theta_dot[i]."""
        from hons_codegen.api.law import closed_law
        from hons_codegen.derive.derivation import derive

        return closed_law(derive(self.spec))

    def options(self, real: str | None = None, caller_signals: str | Sequence[str] | None = None,
                templates: str | None = None):
        """generate's options as the CLI forms them (the spec's codegen.caller_signals unless given;
        ``templates``: a folder laid out like templates/ whose files replace the built-in ones)."""
        from hons_codegen.codegen.options import for_spec

        cs = ",".join(caller_signals) if isinstance(caller_signals, (list, tuple)) else caller_signals
        from_spec = templates is None and self.spec.templates is not None  # --templates overrides the spec's key
        if from_spec:
            templates = self.spec.templates_dir()
        if templates is not None:  # the backends and jinja2 are imported only when something is rendered
            from hons_codegen import template_dirs
            from hons_codegen.codegen.backends import builtin

            known = {b.name: set(b.templates.values()) for b in builtin()}
            bad = template_dirs.user_problems(templates, known)
            if bad:
                raise SpecError([Problem(str(templates), "--templates", msg) for msg in bad[:5]])
        with located():
            return for_spec(self.spec, real, cs, None if templates is None else str(templates),
                            self.spec.templates if from_spec else None)

    def render(self, real: str | None = None, caller_signals: str | Sequence[str] | None = None,
               templates: str | None = None):
        """Every generated file in memory (``.files``: name -> text), nothing written."""
        from hons_codegen.codegen.emit import render

        opts = self.options(real, caller_signals, templates)
        try:
            return render(self.spec, opts, cached=True)  # generate's files: read back when rendered before
        except Exception as exc:  # noqa: BLE001 - sorted below; what is neither is raised as it was
            import jinja2

            from hons_codegen.codegen.printing import CodegenError

            if isinstance(exc, CodegenError):
                raise SpecError([Problem(self.path, "", f"cannot generate code: {exc}")]) from None
            if not isinstance(exc, jinja2.TemplateError):
                raise
            where = getattr(exc, "filename", None) or str(opts.templates)
            line = getattr(exc, "lineno", None)
            key = "codegen.templates" if opts.templates_spec is not None else "--templates"
            raise SpecError([Problem(where, key, f"the template does not render: {type(exc).__name__}: {exc}",
                                     line)]) from None

    def generate(self, out_dir: str | Path, real: str | None = None,
                 caller_signals: str | Sequence[str] | None = None, templates: str | None = None) -> list[Path]:
        """Write the controllers into ``out_dir`` atomically, as ``hons-codegen generate``; the paths."""
        from hons_codegen.codegen.files import write_atomic

        if not str(out_dir).strip() or "\0" in str(out_dir):
            raise SpecError([Problem(self.path, "-o", f"expected an output folder name, got {str(out_dir)!r}")])
        rendered = self.render(real, caller_signals, templates)
        try:
            return write_atomic(rendered, out_dir)
        except (OSError, ValueError) as exc:
            raise SpecError([Problem(str(out_dir), "-o", f"cannot write the output folder: {exc}")]) from None

    def controller_module(self, real: str | None = None) -> types.ModuleType:
        """The generated NAME_controller.py, imported from memory (Controller, evaluate, Signals, ...)."""
        text = self.render(real).files[f"{self.spec.name}_controller.py"]
        name = f"hons_codegen_generated_{self.spec.name}_{abs(hash(text))}"
        mod = types.ModuleType(name)
        mod.__file__ = f"<{self.spec.name}_controller.py generated from {self.path}>"
        sys.modules[name] = mod  # dataclasses look their module up
        exec(compile(text, mod.__file__, "exec"), mod.__dict__)  # noqa: S102 - our own generated code
        return mod

    def controller(self, real: str | None = None):
        """A ``Controller()`` of the generated Python module: control(t, x), step(t, x, dt), signals(t, x)."""
        return self.controller_module(real).Controller()

    def verify(self, strict: bool = False, caller_signals: str | Sequence[str] | None = None,
               budget: float | None = None) -> VerifyReport:
        """Every check of ``hons-codegen verify``; ``.exit_code`` is what the CLI would return."""
        from hons_codegen.verify.runner import _subject, build_report, render_table

        cs = ",".join(caller_signals) if isinstance(caller_signals, (list, tuple)) else caller_signals
        with located():
            subject = _subject(self.spec, cs)
            rep = build_report(self.spec, strict=strict, subject=subject, budget=budget)
        from hons_codegen.api.reports import VerifyReport

        return VerifyReport(rep, render_table(rep, verbose=True))

    def simulate(self, mode: str = "continuous", dt: float | None = None, engine: str | None = None,
                 horizon: float | None = None, case: int | None = None, seed: int | None = None,
                 find_max_dt: bool = False) -> SimulationRun:
        """The closed loop as ``hons-codegen simulate`` runs it: arrays .t, .x, .u and the .report."""
        from hons_codegen.simulate.command import print_summary, simulate_doc

        argv = [*_opt("--mode", mode), *_opt("--dt", dt), *_opt("--engine", engine), *_opt("--horizon", horizon),
                *_opt("--case", case), *_opt("--seed", seed), *_opt("--find-max-dt", find_max_dt), "--quiet"]
        args = _args("simulate", self.path, argv)
        with located():
            doc, tr, viability = simulate_doc(args, self.spec)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            print_summary(doc)
        from hons_codegen.api.reports import SimulationRun

        return SimulationRun(self.spec, tr, doc, viability, out.getvalue())

    def _through_cli(self, command: str, argv: list[str]) -> tuple[dict, str, int]:
        """Run a command exactly as the CLI does, with its JSON to a temporary file: (report, text, exit)."""
        import importlib

        with tempfile.TemporaryDirectory(prefix="hons-api-") as tmp:
            report = Path(tmp) / "report.json"
            args = _args(command, self.path, [*argv, "--json", str(report), "--quiet"])
            out = io.StringIO()
            with located(), contextlib.redirect_stdout(out):
                code = int(importlib.import_module(f"hons_codegen.{command}.command").run(args))
            data = json.loads(report.read_text(encoding="utf-8")) if report.exists() else {}
        return data, out.getvalue(), code

    def robust(self, cases: int | None = None, seed: int | None = None, workers: int | None = None,
               scheduler: str | None = None, plots: str | None = None) -> RobustReport:
        """Monte Carlo of the sampled loop over the deployment set (``hons-codegen robust``)."""
        argv = [*_opt("--cases", cases), *_opt("--seed", seed), *_opt("--workers", workers),
                *_opt("--scheduler", scheduler), *_opt("--plots", plots)]
        data, text, code = self._through_cli("robust", argv)
        data.setdefault("exit_code", code)
        from hons_codegen.api.reports import RobustReport

        return RobustReport(data, text)

    def tune(self, output: str | Path, **options: Any) -> TuneReport:
        """``hons-codegen tune SPEC -o OUTPUT``; options by their long names (cases=, budget=, dt_sweep=...)."""
        argv = ["-o", str(output)]
        for key, value in options.items():
            argv += _opt("--" + key.replace("_", "-"), value)
        data, text, code = self._through_cli("tune", argv)
        data.setdefault("exit_code", code)
        from hons_codegen.api.reports import TuneReport

        return TuneReport(data, text)

    def mappings(self, names: str | Sequence[str] | None = None, cases: bool = False) -> MappingsReport:
        """Which mapping to use for each constrained state and why (``hons-codegen mappings``)."""
        from hons_codegen.analysis import mappings_command as mc

        args = _args("mappings", self.path, [*_opt("--mappings", names), *_opt("--cases", cases)])
        with located():
            doc = mc.build(self.spec, args)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            mc.print_report(self.spec, doc)
        from hons_codegen.api.reports import MappingsReport

        return MappingsReport(doc, out.getvalue())

    def compare(self, names: str | Sequence[str] | None = None, engine: str | None = None,
                force: bool = False, plant_fmu: str | Path | None = None) -> CompareReport:
        """One closed loop per mapping that applies (``hons-codegen compare``); ``force`` runs the rest too.
        ``engine`` None is CasADi, or with ``plant_fmu`` the sampled loop with that plant FMU."""
        from hons_codegen.analysis import compare_command as cc

        argv = [*_opt("--mappings", names), *_opt("--engine", engine), *_opt("--force", force),
                *_opt("--plant-fmu", plant_fmu), "--quiet"]
        args = _args("compare", self.path, argv)
        with located():
            doc, _ = cc.build(self.spec, args)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            cc.print_report(self.spec, doc["mappings"], doc["engine"])
        from hons_codegen.api.reports import CompareReport

        return CompareReport(doc, out.getvalue())

"""Command line: hons-codegen generate|verify|simulate|robust|tune|mappings|compare|fmu.

Exit 0 ok, 1 a check failed, 2 bad input. The same calls from Python: hons_codegen.load (docs/api.md).
"""

from __future__ import annotations

import argparse
import atexit
import gc
import os
import sys
import threading
from collections.abc import Callable, Sequence

from hons_codegen.arguments import EXIT_BAD_INPUT, build_parser
from hons_codegen.errors import SpecError, SpecErrors

EXIT_OK, EXIT_FAIL = 0, 1


def _load(path: str, real: str | None = None):
    from hons_codegen.derive.load import load_spec

    _start_up_done()
    return load_spec(path, real)


_paused = False  # run() paused the collector for the start-up (never main() alone: callers own theirs)


def _start_up_done() -> None:
    """The cyclic collector back on after the start-up's imports (``run``), with what they built (the
    modules, their classes, sympy's caches: nearly all of it alive until exit) frozen out of its
    scans, so the command's own collections do not walk them. Called before any spec is read: no
    work that depends on the input runs without the collector."""
    global _paused
    if _paused:
        _paused = False
        gc.freeze()
        gc.enable()


def _check(args: argparse.Namespace, spec, rendered, options) -> int:
    """generate --check: write nothing; 0 when DIR holds exactly these files, else 1 naming each."""
    from pathlib import Path

    from hons_codegen.codegen.manifest import check_folder, manifest_name

    folder = Path(args.output)
    if folder.exists() and not folder.is_dir():
        raise SpecErrors([SpecError(args.output, "-o", "exists and is not a folder")])
    drift = check_folder(folder, rendered.files, manifest_name(spec))
    if drift.clean:
        print(f"{folder}: up to date ({len(rendered.files)} files of {spec.name})")
        return EXIT_OK
    for line in drift.lines:
        print(line)
    if args.verbose:
        for diff in drift.diffs:
            sys.stdout.write(diff if diff.endswith("\n") else diff + "\n")
    again = " ".join(["hons-codegen", "generate", args.spec, "-o", args.output, *options.argv(spec)])
    print(f"{folder}: {len(drift.lines)} of the files of {spec.name} differ from what the spec generates; "
          f"regenerate with `{again}`", file=sys.stderr)
    return EXIT_FAIL


def cmd_generate(args: argparse.Namespace) -> int:
    """generate through the Python API (hons_codegen.api), so both write the same bytes."""
    from hons_codegen.api import Design

    if not args.output.strip() or "\0" in args.output:
        raise SpecErrors([SpecError(args.spec, "-o", f"expected an output folder name, got {args.output!r}")])
    design = Design(args.spec, _load(args.spec, getattr(args, "real", None)))  # conditions proven in that type
    tpl = getattr(args, "templates", None)
    if args.check:
        options = design.options(args.real, args.caller_signals, tpl)
        return _check(args, design.spec, design.render(args.real, args.caller_signals, tpl), options)
    for path in design.generate(args.output, args.real, args.caller_signals, tpl):
        print(path)
    return EXIT_OK


def _lazy(module: str) -> Callable[[argparse.Namespace], int]:
    """Import a command's module only when it runs, so `generate` stays fast."""

    def run(args: argparse.Namespace) -> int:
        import importlib

        command = importlib.import_module(f"hons_codegen.{module}")
        _start_up_done()
        return int(command.run(args))

    return run


def _check_outputs(args: argparse.Namespace) -> None:
    """Every report path writable before the command works (a bad --json after a 45 s run is exit 2 at once)."""
    from hons_codegen.arg_checks import check_output_dir, check_output_file

    where = getattr(args, "spec", "") or ""
    for opt in ("json", "junit", "csv"):
        check_output_file(where, f"--{opt}", getattr(args, opt, None))
    check_output_dir(where, "--plots", getattr(args, "plots", None))


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "generate": cmd_generate, "verify": _lazy("verify.runner"), "simulate": _lazy("simulate.command"),
    "robust": _lazy("robust.command"), "tune": _lazy("tune.command"), "mappings": _lazy("analysis.mappings_command"),
    "fmu": _lazy("fmu.command"), "compare": _lazy("analysis.compare_command"),
}


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        _check_outputs(args)
        return int(COMMANDS[args.command](args))
    except SpecErrors as exc:
        for err in exc.errors:
            print(f"error: {err}", file=sys.stderr)
        for note in exc.notes:
            print(f"note: {note}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SpecError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`| head`): stop quietly, as the Python docs advise
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAIL


def run() -> None:
    """The console entry point (``hons-codegen``, ``python -m hons_codegen``): ``main``, then an exit
    that skips the interpreter's teardown. Tearing down sympy's object graph and caches took 0.15 to
    0.19 s after every command, longer than ``generate`` spends on a spec it has cached. The atexit
    handlers still run and stdout and stderr are flushed. While another thread is alive, the process
    exits the usual way, which waits for it. ``main`` itself returns (tests and callers use it in
    process).

    pydantic's plugins are left off unless the caller's environment says otherwise: the spec's
    models need none, and looking for them reads the entry points of every installed package, a
    cost of every command that grows with the environment (9 ms in this project's).

    The cyclic garbage collector is off for the start-up: importing sympy and pydantic allocates
    objects that nearly all live until exit, and the collector's passes over them were 0.04-0.07 s
    of a first ``generate`` (by ``gc.callbacks``). It is back on, those objects frozen, once the
    command's modules are imported, before the spec is read; its passes over the rest of a first
    ``generate`` then take about 6 ms."""
    global _paused
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    if gc.isenabled():
        gc.disable()
        _paused = True
    try:
        code = main()
    except SystemExit as exc:  # argparse: --help, --version, a usage error
        code = exc.code
    if not isinstance(code, int) or threading.active_count() > 1:
        raise SystemExit(code)
    atexit._run_exitfuncs()  # what the usual exit would run first (logging's flush, Dask's and tqdm's own)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a reader gone, a stream closed: the usual exit reports it as it would
        raise SystemExit(code) from None
    os._exit(code)


if __name__ == "__main__":
    run()

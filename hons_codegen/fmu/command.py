"""``hons-codegen fmu SPEC -o DIR [--plant] [--fmi 3]``: write DIR/NAME.fmu (or DIR/NAME_plant.fmu).

Everything is built in a scratch folder first; the archive is put in place with one rename,
so a bad spec, a failed build or an unwritable folder leaves DIR as it was (exit 2).
"""

from __future__ import annotations

import argparse

from hons_codegen.codegen.printing import CodegenError
from hons_codegen.errors import SpecError, SpecErrors


def run(args: argparse.Namespace) -> int:
    from hons_codegen.codegen.options import for_spec
    from hons_codegen.derive.load import load_spec
    from hons_codegen.fmu.build import FmuBuildError, controller_sources, plant_sources, write_fmu

    if not args.output.strip() or "\0" in args.output:
        raise SpecErrors([SpecError(args.spec, "-o", f"expected an output folder name, got {args.output!r}")])
    spec = load_spec(args.spec, getattr(args, "real", None))  # every condition proven in the type generated
    options = for_spec(spec, args.real, args.caller_signals)
    if args.plant and (args.real is not None or args.caller_signals is not None or args.fmi != "2"):
        raise SpecErrors([SpecError(args.spec, "--plant", "the plant FMU is FMI 2.0 and takes no codegen options "
                                    "(--real, --caller-signals, --fmi)")])
    try:
        if args.plant:
            src = plant_sources(spec)
        elif args.fmi == "3":
            from hons_codegen.fmu.fmi3 import controller_sources3

            src = controller_sources3(spec, options)
        else:
            src = controller_sources(spec, options)
    except CodegenError as exc:
        raise SpecErrors([SpecError(args.spec, "", f"cannot generate code: {exc}")]) from None
    try:
        path = write_fmu(src, args.output)
    except FmuBuildError as exc:
        raise SpecErrors([SpecError(args.spec, "", f"cannot build the FMU: {exc}")]) from None
    except OSError as exc:
        raise SpecErrors([SpecError(args.output, "-o", f"cannot write the FMU: {exc}")]) from None
    print(path)
    return 0

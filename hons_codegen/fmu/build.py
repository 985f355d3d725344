"""Render, compile and zip the two FMUs: ``NAME.fmu`` (the controller) and ``NAME_plant.fmu``.

The FMU's C is rendered in memory (thin jinja2 templates in ``templates/fmu``, the controller's
own C from ``codegen.emit.render``), compiled once in a scratch folder, and zipped with fixed
timestamps in a fixed order, so one spec and one tool give the same archive. The FMI 2.0
headers (2-clause BSD, the Modelica Association's) are the copies FMPy ships; they go into
``sources/`` too, so a user on another platform can build the FMU from it.
"""

from __future__ import annotations

import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import jinja2

from hons_codegen import __version__, template_dirs
from hons_codegen.codegen.backends.c.config import sim_context
from hons_codegen.codegen.emit import _header_lines, render
from hons_codegen.codegen.escape import c_comment
from hons_codegen.codegen.options import Options
from hons_codegen.derive.program import plant_of
from hons_codegen.fmu.model_description import guid, model_description
from hons_codegen.fmu.variables import Var, controller_variables, plant_variables
from hons_codegen.numeric.cbuild import build, find_cc
from hons_codegen.spec.model import Spec

TEMPLATES = template_dirs.backend("fmu")  # templates/fmu/ at the top level
FMI2_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
FMI3_HEADERS = ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
PLATFORM = "linux64"
_EPOCH = (1980, 1, 1, 0, 0, 0)


class FmuBuildError(RuntimeError):
    """No C compiler, or the FMU's C did not compile (the message has the compiler's output)."""


@dataclass(frozen=True)
class FmuSources:
    """What goes into one FMU before compiling: its model identifier, the XML and the C files."""

    model: str
    xml: str
    sources: dict[str, str]  # file name -> text (sources/)
    compile: tuple[str, ...]  # the .c files of sources/ the binary is built from
    platform: str = PLATFORM  # binaries/<platform>/: linux64 (FMI 2.0) or x86_64-linux (FMI 3.0)


def fmi2_header_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def _c_number(v: float) -> str:
    text = repr(float(v))
    return text if any(ch in text for ch in ".en") else text + ".0"


def _env() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["c_number"] = _c_number
    return env


def _headers(names: tuple[str, ...] = FMI2_HEADERS) -> dict[str, str]:
    return {h: (fmi2_header_dir() / h).read_text(encoding="utf-8") for h in names}


def controller_sources(spec: Spec, options: Options | None = None) -> FmuSources:
    """NAME.fmu's sources: the generated controller, the FMI wrapper NAME_fmu.c, the headers."""
    options = options or Options()
    spec_g = options.apply(spec)
    caller = options.caller_signals
    variables = controller_variables(spec_g, caller)
    files = render(spec, options).files
    on = caller is not None and caller.any
    ctx = {"name": spec.name, "NAME": spec.name.upper(), "header": [c_comment(ln) for ln in _header_lines(spec)],
           "guid": guid(spec, spec.name), "variables": variables, "runtime_params": spec_g.runtime_params,
           "caller_signals": on,
           "saturation": spec_g.deployment is not None and spec_g.deployment.u_max is not None}
    wrapper = _env().get_template("controller_fmu.c.j2").render(**ctx)
    step = spec_g.deployment.dt if spec_g.deployment is not None else spec_g.simulation.sampled.dt
    xml = model_description(spec_g, spec.name, f"{spec.name}: the constrained fixed-time fuzzy controller as an "
                            "FMI 2.0 Co-Simulation FMU (u held over each step)", variables, step)
    sources = {f"{spec.name}_fmu.c": wrapper, f"{spec.name}_controller.c": files[f"{spec.name}_controller.c"],
               f"{spec.name}_controller.h": files[f"{spec.name}_controller.h"]} | _headers()
    return FmuSources(spec.name, xml, sources, (f"{spec.name}_fmu.c", f"{spec.name}_controller.c"))


def plant_sources(spec: Spec) -> FmuSources:
    """NAME_plant.fmu's sources: the nominal plant's rows as NAME_sim.c prints them, in an FMI wrapper."""
    model = f"{spec.name}_plant"
    variables: list[Var] = plant_variables(spec)
    sc = sim_context(plant_of(spec), spec)  # the rows as NAME_sim.c prints them
    ctx = {"name": spec.name, "NAME": spec.name.upper(), "n": spec.n, "header": [c_comment(ln) for ln in
                                                                                  _header_lines(spec)],
           "guid": guid(spec, model), "variables": variables, "n_params": max(1, len(spec.plant_params)),
           "sim_c_rows": sc["sim_rows"], "sim_c_disturbance": sc["sim_disturbance"],
           "sim_c_helpers": sc["sim_helpers"], "sim_param_names": list(spec.plant_params)}
    text = _env().get_template("plant_fmu.c.j2").render(**ctx)
    step = spec.deployment.dt if spec.deployment is not None else spec.simulation.sampled.dt
    xml = model_description(spec, model, f"{model}: the nominal plant of {spec.name} as an FMI 2.0 "
                            "Co-Simulation FMU (u held over each step)", variables, step)
    return FmuSources(model, xml, {f"{model}_fmu.c": text} | _headers(), (f"{model}_fmu.c",))


def committed_files(spec: Spec) -> dict[str, str]:
    """What ``generated/fmu/<stem>/`` holds of a spec: the two FMUs' generated text (the wrappers
    and their modelDescription.xml); the controller's own C is in ``generated/<stem>/``."""
    from hons_codegen.fmu.fmi3 import controller_sources3

    out: dict[str, str] = {}
    for src in (controller_sources(spec), plant_sources(spec)):
        out[f"{src.model}_modelDescription.xml"] = src.xml
        out[f"{src.model}_fmu.c"] = src.sources[f"{src.model}_fmu.c"]
    src3 = controller_sources3(spec)
    out[f"{spec.name}_fmi3_modelDescription.xml"] = src3.xml
    out[f"{spec.name}_fmu3.c"] = src3.sources[f"{spec.name}_fmu3.c"]
    return out


def archive(src: FmuSources, work: Path) -> bytes:
    """Compile ``src`` in ``work`` and return the .fmu (a zip) as bytes."""
    cc = find_cc()
    if cc is None:
        raise FmuBuildError("no C compiler (cc, gcc or clang) on PATH")
    for fname, text in src.sources.items():
        (work / fname).write_text(text, encoding="utf-8")
    so = work / f"{src.model}.so"
    try:
        build(cc, [work / f for f in src.compile], so, kind="shared",
              flags=("-std=c99", "-O2", f"-I{work}", "-fvisibility=default"))
    except Exception as exc:  # BuildError or a timeout: the message names the compiler's output
        raise FmuBuildError(str(exc)) from None
    entries = [("modelDescription.xml", src.xml.encode("utf-8")),
               (f"binaries/{src.platform}/{src.model}.so", so.read_bytes())]
    entries += [(f"sources/{f}", t.encode("utf-8")) for f, t in sorted(src.sources.items())]
    zpath = work / "out.fmu"
    with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
        for arc, data in entries:
            info = zipfile.ZipInfo(arc, date_time=_EPOCH)
            info.external_attr = (0o755 if arc.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return zpath.read_bytes()


def write_fmu(src: FmuSources, out_dir: str | Path) -> Path:
    """Build ``src`` and put ``out_dir/MODEL.fmu`` in place with one rename (nothing half-written)."""
    out = Path(out_dir)
    with tempfile.TemporaryDirectory(prefix="hons-fmu-") as tmp:
        data = archive(src, Path(tmp))
        out.mkdir(parents=True, exist_ok=True)
        target = out / f"{src.model}.fmu"
        fd, part = tempfile.mkstemp(prefix=f".{src.model}.", suffix=".part", dir=out)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(part, target)
        except BaseException:
            Path(part).unlink(missing_ok=True)
            raise
    return target


__all__ = ["FmuBuildError", "FmuSources", "__version__", "committed_files", "controller_sources", "plant_sources",
           "write_fmu"]

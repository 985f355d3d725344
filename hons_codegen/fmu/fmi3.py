"""The controller FMU in its FMI 3.0 Co-Simulation form (``fmu SPEC --fmi 3``).

The same variable list as the FMI 2.0 form (``fmu.variables``), spelled the FMI 3.0 way: typed
elements (Float64, Int32), the independent variable ``time`` (value reference 0), Output and
InitialUnknown by value reference, the instantiation token, binaries/x86_64-linux/.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from hons_codegen import __version__
from hons_codegen.codegen.emit import _header_lines, render
from hons_codegen.codegen.escape import c_comment
from hons_codegen.codegen.options import Options
from hons_codegen.fmu.build import FMI3_HEADERS, FmuSources, _env, _headers
from hons_codegen.fmu.model_description import _number, guid, xml_text
from hons_codegen.fmu.variables import Var, controller_variables
from hons_codegen.spec.model import Spec

PLATFORM3 = "x86_64-linux"
_TYPES = {"Real": "Float64", "Integer": "Int32"}


def model_description3(spec: Spec, model: str, what: str, variables: list[Var], step: float) -> str:
    desc = f"{what}; spec sha256 {spec.source_sha256}; hons-codegen {__version__}"
    if spec.description:
        desc += f"; {xml_text(spec.description)}"
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": model, "instantiationToken": guid(spec, model + ":fmi3"),
        "description": desc, "generationTool": f"hons-codegen {__version__}", "variableNamingConvention": "flat"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model, "canHandleVariableCommunicationStepSize": "true",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "false",
        "canSerializeFMUState": "false", "providesDirectionalDerivatives": "false",
        "providesAdjointDerivatives": "false", "hasEventMode": "false"})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": _number(float(spec.horizon)),
                                              "stepSize": _number(step)})
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", {"name": "time", "valueReference": "0", "causality": "independent",
                                  "variability": "continuous", "description": "simulation time"})
    for v in variables:
        attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.start is not None:
            attrs["start"] = _number(v.start)
        ET.SubElement(mv, _TYPES[v.kind], attrs)
    ms = ET.SubElement(root, "ModelStructure")
    for v in variables:
        if v.unknown:
            ET.SubElement(ms, "Output", {"valueReference": str(v.vr)})
    for v in variables:
        if v.unknown:
            ET.SubElement(ms, "InitialUnknown", {"valueReference": str(v.vr)})
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def controller_sources3(spec: Spec, options: Options | None = None) -> FmuSources:
    """NAME.fmu (FMI 3.0): the generated controller, the wrapper NAME_fmu3.c, the FMI 3.0 headers."""
    options = options or Options()
    spec_g = options.apply(spec)
    caller = options.caller_signals
    variables = controller_variables(spec_g, caller)
    files = render(spec, options).files
    ctx = {"name": spec.name, "NAME": spec.name.upper(), "header": [c_comment(ln) for ln in _header_lines(spec)],
           "guid": guid(spec, spec.name + ":fmi3"), "variables": variables, "runtime_params": spec_g.runtime_params,
           "caller_signals": caller is not None and caller.any,
           "saturation": spec_g.deployment is not None and spec_g.deployment.u_max is not None}
    wrapper = _env().get_template("controller_fmu3.c.j2").render(**ctx)
    step = spec_g.deployment.dt if spec_g.deployment is not None else spec_g.simulation.sampled.dt
    xml = model_description3(spec_g, spec.name, f"{spec.name}: the constrained fixed-time fuzzy controller as an "
                             "FMI 3.0 Co-Simulation FMU (u held over each step)", variables, step)
    sources = {f"{spec.name}_fmu3.c": wrapper, f"{spec.name}_controller.c": files[f"{spec.name}_controller.c"],
               f"{spec.name}_controller.h": files[f"{spec.name}_controller.h"]} | _headers(FMI3_HEADERS)
    return FmuSources(spec.name, xml, sources, (f"{spec.name}_fmu3.c", f"{spec.name}_controller.c"), PLATFORM3)

"""modelDescription.xml of an FMI 2.0 Co-Simulation FMU, from a variable list (``fmu.variables``).

Written with ElementTree, so spec text (the description) is escaped as XML requires. The GUID is
a name-based UUID of the spec's SHA-256, the tool version and the FMU's model name: the same spec
and tool always give the same bytes, and a changed spec a new GUID.
"""

from __future__ import annotations

import uuid
import xml.etree.ElementTree as ET

from hons_codegen import __version__
from hons_codegen.fmu.variables import Var
from hons_codegen.spec.model import Spec


def guid(spec: Spec, model: str) -> str:
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"hons-codegen:{__version__}:{spec.source_sha256}:{model}")) + "}"


def xml_text(text: str) -> str:
    """Spec text as XML 1.0 can hold it: control characters (which no XML escape allows) and
    non-characters as <U+XXXX>; ElementTree escapes the rest (&, <, quotes)."""
    def ok(ch: str) -> bool:
        o = ord(ch)
        return (o >= 32 and not 0x7F <= o <= 0x9F and not 0xD800 <= o <= 0xDFFF and o not in (0xFFFE, 0xFFFF))
    return "".join(ch if ok(ch) else f"<U+{ord(ch):04X}>" for ch in str(text))


def _number(v: float | int) -> str:
    return repr(int(v)) if isinstance(v, int) else repr(float(v))


def model_description(spec: Spec, model: str, what: str, variables: list[Var], step: float) -> str:
    """The XML text; ``what`` opens the description, which then names the spec's SHA-256 and the tool."""
    desc = f"{what}; spec sha256 {spec.source_sha256}; hons-codegen {__version__}"
    if spec.description:
        desc += f"; {xml_text(spec.description)}"
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model, "guid": guid(spec, model), "description": desc,
        "generationTool": f"hons-codegen {__version__}", "variableNamingConvention": "flat",
        "numberOfEventIndicators": "0"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model, "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "false", "canGetAndSetFMUstate": "false",
        "canSerializeFMUstate": "false", "providesDirectionalDerivative": "false"})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": _number(float(spec.horizon)),
                                              "stepSize": _number(step)})
    mv = ET.SubElement(root, "ModelVariables")
    for v in variables:
        attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.initial is not None:
            attrs["initial"] = v.initial
        sv = ET.SubElement(mv, "ScalarVariable", attrs)
        ET.SubElement(sv, v.kind, {} if v.start is None else {"start": _number(v.start)})
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    init = ET.SubElement(ms, "InitialUnknowns")
    for idx, v in enumerate(variables, start=1):
        if v.unknown:
            ET.SubElement(outs, "Unknown", {"index": str(idx)})
            if v.initial != "exact":
                ET.SubElement(init, "Unknown", {"index": str(idx)})
    if not len(init):
        ms.remove(init)
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"

"""A user's plant FMU, opened and checked before anything runs: FMI 2.0 Co-Simulation with a
Linux binary, and the variables the spec names (x_1..x_n, u, parameters) present and usable.

Every problem is a ``SpecError`` naming the FMU file (and, for a name the spec's
``deployment.plant_fmu`` gives, that field and its line), so the command exits 2 before a run.
FMPy reads and extracts the archive and checks modelDescription.xml against the FMI schema.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.spec.deployment_section import PlantFmuNames
from hons_codegen.spec.model import Spec

PLATFORM_BINARY = "binaries/linux64"


@dataclass
class PlantFmu:
    """An extracted, checked plant FMU: its description, folder and the value references used."""

    path: Path
    md: object  # fmpy.model_description.ModelDescription
    folder: Path
    vr_states: tuple[int, ...]
    vr_u: int
    vr_params: dict[str, int]  # spec plant parameter -> value reference (those the FMU has)
    vr_disturbance: int | None
    names: PlantFmuNames

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def default_names(spec: Spec) -> PlantFmuNames:
    """deployment.plant_fmu, or the names an FMU made by ``fmu --plant`` has."""
    if spec.deployment is not None and spec.deployment.plant_fmu is not None:
        return spec.deployment.plant_fmu
    return PlantFmuNames(states=tuple(st.name for st in spec.states), u="u",
                         params={k: k for k in spec.plant_params}, disturbance="disturbance", declared=False)


def _where(spec: Spec, names: PlantFmuNames, path: tuple) -> tuple[str, int | None]:
    """The spec field (and its line) a name came from, or a hint that it is the default."""
    if not names.declared:
        return "", None
    from hons_codegen.spec import yaml_source

    field = yaml_source.field_name(("deployment", "plant_fmu") + path)
    try:
        doc = yaml_source.load(spec.file, Path(spec.file).read_text(encoding="utf-8"))
        return field, doc.line(("deployment", "plant_fmu") + path)
    except Exception:  # the spec was loaded from this file a moment ago; a line is only a help
        return field, None


def open_plant_fmu(path: str | Path, spec: Spec, names: PlantFmuNames | None = None) -> PlantFmu:
    """Read, validate and extract ``path``; SpecErrors naming the problem (nothing written)."""
    from fmpy import extract, read_model_description

    path = Path(path)
    file = str(path)
    names = names or default_names(spec)

    def fail(msg: str, field: str = "--plant-fmu") -> SpecErrors:
        return SpecErrors([SpecError(file, field, msg)])

    if not path.is_file():
        raise fail("no such file" if not path.exists() else "is not a file")
    if not zipfile.is_zipfile(path):
        raise fail("not an FMU: not a zip archive")
    try:
        with zipfile.ZipFile(path) as z:
            listed = set(z.namelist())
    except (zipfile.BadZipFile, OSError) as exc:
        raise fail(f"not an FMU: {exc}") from None
    if "modelDescription.xml" not in listed:
        raise fail("not an FMU: the archive has no modelDescription.xml")
    def read(validate: bool):
        try:
            return read_model_description(file, validate=validate)
        except Exception as exc:  # FMPy reports schema problems and unreadable XML as Exception
            first = str(exc).strip().splitlines()
            raise fail(f"modelDescription.xml is not valid: {first[0] if first else type(exc).__name__}") from None

    md = read(False)  # the version and the kind first: an FMI 1.0 FMU fails the 2.0 schema anyway
    if md.fmiVersion != "2.0":
        raise fail(f"an FMI {md.fmiVersion} FMU; expected FMI 2.0 Co-Simulation")
    if md.coSimulation is None:
        raise fail("a Model Exchange FMU only; expected FMI 2.0 Co-Simulation (the FMU steps itself over a sample)")
    md = read(True)
    ident = md.coSimulation.modelIdentifier
    if f"{PLATFORM_BINARY}/{ident}.so" not in listed:
        platforms = sorted({p.split("/")[1] for p in listed if p.startswith("binaries/") and p.count("/") > 1})
        raise fail(f"no Linux binary {PLATFORM_BINARY}/{ident}.so in the FMU (its platforms: "
                   f"{', '.join(platforms) or 'none'}; build it from the FMU's sources/)")
    by_name = {v.name: v for v in md.modelVariables}
    errors: list[SpecError] = []

    def need(name: str, path_in_key: tuple, what: str, causality: tuple[str, ...], start: bool = False) -> int | None:
        field, line = _where(spec, names, path_in_key)
        hint = "" if names.declared else " (the spec's name; map it with deployment.plant_fmu)"
        v = by_name.get(name)
        if v is None:
            close = sorted(n for n, w in by_name.items() if w.type == "Real")[:12]
            errors.append(SpecError(spec.file if names.declared else file, field or "--plant-fmu",
                                    f"{what} '{name}' is not a variable of {path.name}{hint} "
                                    f"(its Real variables: {', '.join(close) or 'none'})", line))
            return None
        problem = None
        if v.type != "Real":
            problem = f"is of type {v.type}, expected Real"
        elif v.causality not in causality:
            problem = f"has causality {v.causality}, expected {' or '.join(causality)}"
        elif start and v.start is None:
            problem = "has no start value, so x(0) cannot be set on it"
        if problem:
            errors.append(SpecError(spec.file if names.declared else file, field or "--plant-fmu",
                                    f"{what} '{name}' of {path.name} {problem}", line))
            return None
        return int(v.valueReference)

    vr_states = [need(nm, ("states", i), f"x_{i + 1}", ("output", "local"), start=True)
                 for i, nm in enumerate(names.states)]
    vr_u = need(names.u, ("u",), "u", ("input",))
    vr_params: dict[str, int] = {}
    uncertain = spec.deployment.uncertainty if spec.deployment is not None else {}
    for key, fmu_name in names.params.items():
        if fmu_name in by_name or key in uncertain:  # an uncertain parameter must be there
            vr = need(fmu_name, ("params", key), f"plant parameter {key}", ("parameter",))
            if vr is not None:
                vr_params[key] = vr
    vr_dist = None
    if names.disturbance is not None and (names.declared or names.disturbance in by_name):
        vr_dist = need(names.disturbance, ("disturbance",), "the disturbance scale", ("parameter",))
    if errors:
        raise SpecErrors(errors)
    folder = Path(tempfile.mkdtemp(prefix="hons-plant-fmu-"))
    try:
        extract(file, unzipdir=str(folder))
    except Exception as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise fail(f"cannot extract the FMU: {exc}") from None
    return PlantFmu(path, md, folder, tuple(v for v in vr_states if v is not None), int(vr_u),  # type: ignore[arg-type]
                    vr_params, vr_dist, names)

"""The spec file's schema: pydantic models of the raw YAML, strict, unknown keys forbidden.

Only the loader (``spec.loader``) sees these; every later stage reads the resolved ``Spec``.
"""

from __future__ import annotations

import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from hons_codegen.spec.deployment_section import RawDeployment
from hons_codegen.spec.simulation_section import RawSimulation

Number = int | float
ExprText = int | float | str
PerStep = int | float | list[Number]

C_KEYWORDS = {
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
    "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
    "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
    "volatile", "while", "_Bool", "_Complex", "_Imaginary", "main",
}
NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,39}\Z")  # fullmatch; \Z, since $ matches before a final newline
STATE_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,15}\Z")


class _Raw(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class RawPiece(_Raw):
    until: Number | None = None
    lower: ExprText = "-inf"
    upper: ExprText = "inf"


class RawState(_Raw):
    name: str | None = None
    p: int | str
    lower: ExprText | None = None
    upper: ExprText | None = None
    bounds: list[RawPiece] | None = None
    L_bar: Number = 0.1
    H_under: Number = -0.1
    mapping: str | None = None  # a name of the mapping library (derive/mappings); default: the top-level one


class RawFuzzyStep(_Raw):
    centers: list[list[Number]]
    spreads: list[Number]


class RawFuzzy(_Raw):
    rules: int = 5
    center_range: list[Number] = Field(default_factory=lambda: [-2, 2])
    spread: Number = 2
    steps: list[RawFuzzyStep] | None = None


class RawDesign(_Raw):
    lambda1: PerStep
    lambda2: PerStep
    sigma: PerStep
    gamma: PerStep
    a: PerStep
    epsilon: PerStep = 0.1
    delta: PerStep = 1
    r2: Number
    g_lower: Number
    theta0: PerStep
    fuzzy: RawFuzzy = Field(default_factory=RawFuzzy)


class RawPlant(_Raw):
    params: dict[str, Number] = Field(default_factory=dict)  # named constants usable in f and g (nominal values)
    f: list[ExprText]
    g: list[ExprText]
    x0: list[Number]


class RawCodegen(_Raw):
    real: Literal["double", "float"] = "double"
    safe_u: Number = 0.0
    theta_min: Number = 1e-9
    runtime_params: bool = False  # design parameters as a NAME_params struct instead of folded constants
    caller_signals: list[str] | None = None  # "reference" and/or state names: inputs of NAME_control (--caller-signals)
    templates: str | None = None  # a folder laid out like templates/, relative to the spec file (--templates)


class RawAnalysis(_Raw):
    """Constants of the stability analysis only (Lemma 1, Lemma 5); the controller never uses them."""

    r1: Number = 0.5
    eta: Number = 0.5
    v: PerStep = 1


class RawSpec(_Raw):
    name: str
    description: str = ""
    horizon: Number
    reference: ExprText
    states: list[RawState]
    design: RawDesign
    plant: RawPlant
    codegen: RawCodegen = Field(default_factory=RawCodegen)
    analysis: RawAnalysis = Field(default_factory=RawAnalysis)
    simulation: RawSimulation = Field(default_factory=RawSimulation)
    deployment: RawDeployment | None = None
    mapping: str | None = None  # the mapping of every state without its own (default "umf", (14))
    mapping_params: dict[str, dict[str, Number | list[Number]]] = Field(default_factory=dict)  # per mapping
    units: dict[str, str] = Field(default_factory=dict)  # plots' axis units: "t", "u" and state names

"""The schema pass of the loader: pydantic's errors as located messages, and a repaired reading.

A spec with a misspelt key (``lamda1``) used to stop at the schema: the user fixed the key, ran
again and only then heard that ``p: 2`` is even, and after that that x(0) is outside its bounds.
So the schema pass also returns a repaired document where that is safe — unknown keys dropped
(they carry no value the loader reads), and an unknown key that is the near-miss of a missing
required key in the same mapping moved to that key ("did you mean") — so the resolver can go on
and report the problems that do not depend on the broken part, all in one pass.
"""

from __future__ import annotations

import copy
import difflib
from typing import Any

from pydantic import ValidationError

from hons_codegen.spec.deployment_section import RawDeployment, RawTune, RawTuneRange
from hons_codegen.spec.schema import (
    RawAnalysis,
    RawCodegen,
    RawDesign,
    RawFuzzy,
    RawFuzzyStep,
    RawPiece,
    RawPlant,
    RawSpec,
    RawState,
)
from hons_codegen.spec.simulation_section import RawExpect, RawSampled, RawSimulation

PYD_MESSAGES = {
    "float_type": "expected a number",
    "int_type": "expected an integer",
    "string_type": "expected text",
    "list_type": "expected a list",
    "dict_type": "expected a mapping of fields",
    "missing": "required field is missing",
    "extra_forbidden": "unknown key",
    "literal_error": "not one of the allowed values",
    "bool_type": "expected true or false",
}

_MODELS = (RawState, RawPiece, RawDesign, RawFuzzy, RawFuzzyStep, RawPlant, RawCodegen, RawAnalysis,
           RawSimulation, RawExpect, RawSampled, RawDeployment, RawTune, RawTuneRange)


def clean_loc(loc: tuple) -> tuple:
    """pydantic's location without its union and validator parts: the spec's own path."""
    out = []
    for part in loc:
        if isinstance(part, str) and (part in {"int", "float", "str", "list", "dict", "bool", "none"}
                                      or "[" in part or part.startswith("function") or part == "literal"):
            continue
        out.append(part)
    return tuple(out)


def allowed_keys(loc: tuple) -> list[str]:
    model: Any = RawSpec
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return []
        ann = field.annotation
        model = None
        for cand in _MODELS:
            if cand.__name__ in repr(ann):
                model = cand
        if model is None:
            return []
    return sorted(model.model_fields)


def _messages(exc: ValidationError) -> dict[tuple, str]:
    groups: dict[tuple, list[dict]] = {}
    for err in exc.errors():
        groups.setdefault(clean_loc(err["loc"]), []).append(err)
    out: dict[tuple, str] = {}
    for loc, errs in groups.items():
        err = errs[0]
        types = {e["type"] for e in errs}
        msg = PYD_MESSAGES.get(err["type"], err["msg"])
        if {"int_type", "float_type"} & types and len(types) > 1:
            kinds = ["a number"] + (["a list of numbers"] if "list_type" in types else []) + \
                    (["an expression as text"] if "string_type" in types else [])
            msg = "expected " + " or ".join(kinds)
        if err["type"] == "extra_forbidden":
            allowed = allowed_keys(loc[:-1])
            msg = f"unknown key '{loc[-1]}'" + (f" (allowed: {', '.join(allowed)})" if allowed else "")
        elif err["type"] == "literal_error":
            msg = f"{err['msg'].lower()}"
        out[loc] = msg
    return out


def _parent(data: Any, loc: tuple) -> dict | None:
    """The mapping that holds the last key of ``loc`` in the document, if the path leads to one."""
    node = data
    for part in loc[:-1]:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            return None
    return node if isinstance(node, dict) else None


def schema_pass(data: Any) -> tuple[RawSpec | None, list[tuple[tuple, str]]]:
    """The validated raw spec and no messages; or the messages and, when the only problems are
    unknown keys (each dropped, or moved to the missing key it misspells), the raw spec of the
    repaired document so the resolver can report the rest; else None."""
    try:
        return RawSpec.model_validate(data), []
    except ValidationError as exc:
        messages = _messages(exc)
    unknown = [loc for loc, msg in messages.items() if msg.startswith("unknown key")]
    missing = {loc for loc, msg in messages.items() if msg == PYD_MESSAGES["missing"]}
    repaired = copy.deepcopy(data)
    for loc in unknown:
        parent = _parent(repaired, loc)
        if parent is None or loc[-1] not in parent:
            continue
        value = parent.pop(loc[-1])
        siblings = [m[-1] for m in missing if m[:-1] == loc[:-1] and isinstance(m[-1], str)]
        guess = difflib.get_close_matches(str(loc[-1]), siblings, n=1, cutoff=0.75)
        if guess:
            parent[guess[0]] = value
            messages[loc] += f"; did you mean '{guess[0]}'? (read as '{guess[0]}' for the other checks)"
            messages.pop(loc[:-1] + (guess[0],), None)
            missing.discard(loc[:-1] + (guess[0],))
    out = list(messages.items())
    if any(not msg.startswith("unknown key") for _, msg in out):
        return None, out  # another kind of problem: the resolver would read a broken value
    try:
        return RawSpec.model_validate(repaired), out
    except ValidationError:
        return None, out

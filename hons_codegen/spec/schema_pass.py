"""The schema pass of the loader: pydantic's errors as located messages, and a repaired reading.

A spec with a misspelt key (``lamda1``) used to stop at the schema: the user fixed the key, ran
again and only then heard that ``p: 2`` is even, and after that that x(0) is outside its bounds.
So the schema pass also returns a repaired document where that is safe — unknown keys dropped
(they carry no value the loader reads), and an unknown key that is the near-miss of a missing
required key in the same mapping moved to that key ("did you mean") — so the resolver can go on
and report the problems that do not depend on the broken part, all in one pass.

A value of the wrong type (``lambda2: five``) or a missing leaf cannot be read as written, so it
is *held*: replaced by a placeholder of the expected type (the first of 1, "1", true, [] or an
allowed literal that the schema accepts there). The loader then reads every field as usual but
says nothing about a held one (its schema message stands) and stops before the conditions over
the horizon and the law's checks, which would otherwise be judged on the placeholder.
"""

from __future__ import annotations

import copy
import difflib
import typing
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
    node = _container(data, loc)
    return node if isinstance(node, dict) else None


def _container(data: Any, loc: tuple) -> dict | list | None:
    """The mapping or list that holds (or, for a mapping, would hold) the last part of ``loc``."""
    node = data
    for part in loc[:-1]:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            return None
    if isinstance(node, dict) or (isinstance(node, list) and isinstance(loc[-1], int) and 0 <= loc[-1] < len(node)):
        return node
    return None


def _literals(loc: tuple) -> list[Any]:
    """The allowed values of a ``Literal`` field at ``loc`` (empty where the field is not one)."""
    model: Any = RawSpec
    ann: Any = None
    for part in loc:
        if isinstance(part, int) or model is None:
            continue
        field = model.model_fields.get(part)
        if field is None:
            return []
        ann = field.annotation
        model = next((m for m in _MODELS if m.__name__ in repr(ann)), None)
    out: list[Any] = []
    stack = [ann]
    while stack:
        a = stack.pop()
        if typing.get_origin(a) is typing.Literal:
            out.extend(typing.get_args(a))
        else:
            stack.extend(typing.get_args(a))
    return out


_PLACEHOLDERS: tuple[Any, ...] = (1, "1", True, [])


def _errors_at(data: Any, loc: tuple) -> bool | None:
    """Whether validating ``data`` still fails at or under ``loc`` (None: it validates)."""
    try:
        RawSpec.model_validate(data)
    except ValidationError as exc:
        return any(clean_loc(e["loc"])[:len(loc)] == loc for e in exc.errors())
    return None


def _hold(data: Any, loc: tuple) -> bool:
    """Put a placeholder the schema accepts at ``loc``; False where no leaf placeholder fits."""
    box = _container(data, loc)
    if box is None:
        return False
    for value in (*_literals(loc), *_PLACEHOLDERS):
        box[loc[-1]] = copy.deepcopy(value)
        if not _errors_at(data, loc):
            return True
    return False


def schema_pass(data: Any) -> tuple[RawSpec | None, list[tuple[tuple, str]], frozenset[tuple]]:
    """The validated raw spec, its messages and the held locations (see the module's note); the raw
    spec is None where the document cannot be repaired (a whole section missing or of the wrong
    kind), and then the messages are all there is."""
    try:
        return RawSpec.model_validate(data), [], frozenset()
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
    held = [loc for loc, msg in out if not msg.startswith("unknown key")]
    for loc in sorted(held, key=len, reverse=True):  # the innermost first: a list's entry before the list
        if _errors_at(repaired, loc) and not _hold(repaired, loc):
            return None, out, frozenset()
    try:
        return RawSpec.model_validate(repaired), out, frozenset(held)
    except ValidationError:
        return None, out, frozenset()

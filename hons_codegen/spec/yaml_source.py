"""Read YAML with PyYAML's safe composer and keep the line of every value.

Validation errors must name the line, and PyYAML's plain ``safe_load`` forgets it; duplicate
keys, which ``safe_load`` silently resolves to the last one, are an error here.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from hons_codegen.errors import SpecError

Path = tuple[str | int, ...]
MAX_VALUES = 100_000  # values after expanding YAML aliases (a spec has a few hundred)
MAX_DEPTH = 32  # nesting of mappings and lists (a spec needs 5)
MAX_NUMBER_CHARS = 64  # characters of one numeric scalar


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads 1e-3 as a number (YAML 1.1 wants 1.0e-3; users write 1e-3), and stops
    composing at a nesting depth no spec needs (with the line), before Python's recursion limit."""

    _depth = 0

    def compose_node(self, parent, index):  # type: ignore[override]
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH + 1:
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


class Document:
    """Plain data from the file plus ``line(path)`` for any path into it."""

    def __init__(self, file: str, data: Any, lines: dict[Path, int]) -> None:
        self.file = file
        self.data = data
        self.lines = lines

    def line(self, path: Path) -> int | None:
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)


def field_name(path: Path) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out




_ODD_NUMBER = re.compile(r"^[-+]?(?:0[0-9_]|0[xXbBoO])|[:_]")  # 017 (octal), 0x1F, 0b1, 1:20 (base 60), 1_000


def _yaml11_surprise(node: yaml.Node) -> str | None:
    """YAML 1.1 readings nobody means in a spec: ``1:20`` is 80 (base 60), ``017`` is 15 (octal),
    ``0x10``, ``1_000``, and ``yes``/``no``/``on``/``off`` are booleans. Refused, with what was read."""
    if not isinstance(node, yaml.ScalarNode) or node.style is not None:
        return None  # quoted: text, as written
    v = node.value
    if node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float") and _ODD_NUMBER.search(v):
        try:
            read = _Loader("").construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, OverflowError, TypeError):
            read = "?"
        return (f"{v!r} is not a plain number: YAML 1.1 reads it as {read!r} (base 60, octal, hex or digit "
                "groups); write the number in decimal without ':' or '_' (or quote it where text is meant)")
    if node.tag == "tag:yaml.org,2002:bool" and v.lower() not in ("true", "false"):
        return f"{v!r} is read by YAML 1.1 as a boolean; write true or false (or quote it where text is meant)"
    return None


def load(file: str, text: str) -> Document:
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise SpecError(file, "", f"not valid YAML: {problem}", line) from None
    except (RecursionError, MemoryError):
        raise SpecError(file, "", f"the YAML is nested too deeply (at most {MAX_DEPTH} levels)") from None
    if node is None:
        raise SpecError(file, "", "the file is empty; expected a mapping of spec fields", 1)
    lines: dict[Path, int] = {}
    data = _convert(file, node, (), lines, _Loader(""), [0])
    return Document(file, data, lines)


def _convert(file: str, node: yaml.Node, path: Path, lines: dict[Path, int], scalars: _Loader,
             count: list[int]) -> Any:
    count[0] += 1
    if count[0] > MAX_VALUES:
        raise SpecError(file, field_name(path), f"more than {MAX_VALUES} values (YAML aliases that expand "
                        "exponentially?)", node.start_mark.line + 1)
    if len(path) > MAX_DEPTH:
        raise SpecError(file, field_name(path[:MAX_DEPTH]), f"nested deeper than {MAX_DEPTH} levels",
                        node.start_mark.line + 1)
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise SpecError(file, field_name(path), "keys must be plain names", key_node.start_mark.line + 1)
            key = key_node.value
            if key in out:
                raise SpecError(
                    file, field_name(path + (key,)), "duplicate key (it already appears above)",
                    key_node.start_mark.line + 1,
                )
            out[key] = _convert(file, value_node, path + (key,), lines, scalars, count)
            lines[path + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(file, item, path + (i,), lines, scalars, count) for i, item in enumerate(node.value)]
    if node.tag == "tag:yaml.org,2002:merge" or node.value == "<<":
        raise SpecError(file, field_name(path), "YAML merge keys are not supported", node.start_mark.line + 1)
    if node.tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float") and len(node.value) > MAX_NUMBER_CHARS:
        raise SpecError(file, field_name(path), f"number written with more than {MAX_NUMBER_CHARS} characters",
                        node.start_mark.line + 1)
    surprise = _yaml11_surprise(node)
    if surprise is not None:
        raise SpecError(file, field_name(path), surprise, node.start_mark.line + 1)
    try:
        return scalars.construct_object(node, deep=True)
    except yaml.YAMLError as exc:
        raise SpecError(file, field_name(path), f"bad value: {exc}", node.start_mark.line + 1) from None
    except (ValueError, OverflowError, TypeError) as exc:
        raise SpecError(file, field_name(path), f"bad value: {exc}", node.start_mark.line + 1) from None

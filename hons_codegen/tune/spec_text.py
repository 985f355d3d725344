"""Rewrite top-level sections of a spec's text, keeping everything else (comments too) as written.

PyYAML cannot round-trip comments, and the example specs explain each choice in comments, so
the tuned spec is the original text with only the ``design`` (and, for --dt/--u-max, the
``deployment``) block replaced by a freshly written one.
"""

from __future__ import annotations

from typing import Any

import yaml

from hons_codegen.spec import yaml_source


class _Dumper(yaml.SafeDumper):
    pass


def _seq(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (dict, list)) for v in data) or all(
        isinstance(v, list) and all(not isinstance(w, (dict, list)) for w in v) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _float(dumper: yaml.SafeDumper, value: float) -> yaml.Node:
    text = repr(float(value)) if value == value else ".nan"
    if "e" in text and "." not in text.split("e")[0]:
        text = text.replace("e", ".0e")  # YAML 1.1 floats need a dot before the exponent
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(list, _seq)
_Dumper.add_representer(float, _float)


def dump_block(key: str, value: Any) -> str:
    return yaml.dump({key: value}, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=110)


def _top_level_spans(text: str) -> dict[str, tuple[int, int]]:
    """Key -> (first line, last line), 0-based, of each top-level block (trailing comments excluded)."""
    doc = yaml_source.load("<spec>", text)
    starts = sorted((line - 1, path[0]) for path, line in doc.lines.items() if len(path) == 1)
    lines = text.splitlines()
    spans = {}
    for k, (first, key) in enumerate(starts):
        end = (starts[k + 1][0] if k + 1 < len(starts) else len(lines)) - 1
        while end > first and (not lines[end].strip() or lines[end].lstrip().startswith("#")):
            end -= 1
        spans[str(key)] = (first, end)
    return spans


def replace_sections(text: str, blocks: dict[str, Any], header: list[str] | None = None) -> str:
    """``text`` with each top-level ``key`` of ``blocks`` replaced (or appended) by its new value."""
    spans = _top_level_spans(text)
    lines = text.splitlines()
    for key in sorted(blocks, key=lambda k: spans.get(k, (len(lines), 0))[0], reverse=True):
        new = dump_block(key, blocks[key]).rstrip("\n").splitlines()
        if key in spans:
            a, b = spans[key]
            lines[a:b + 1] = new
        else:
            lines += new
    out = "\n".join(lines) + "\n"
    if header:
        out = "".join(f"# {h}\n" for h in header) + out
    return out

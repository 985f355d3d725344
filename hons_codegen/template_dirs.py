"""Where the templates the tool renders live: the top-level ``templates/`` folder, one folder per
backend (``templates/c``, ``templates/python``, ``templates/fmu``), and a user's folder laid out
the same way (``generate --templates DIR``) whose files replace the built-in ones of the same path.

In a checkout (and an editable install) that is ``<repository>/templates``; a wheel ships the same
folder inside the package as ``hons_codegen/_templates`` (pyproject.toml, force-include), so an
installed tool finds its templates without the checkout.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import jinja2

_PACKAGE = Path(__file__).resolve().parent


def root() -> Path:
    shipped = _PACKAGE / "_templates"
    return shipped if shipped.is_dir() else _PACKAGE.parent / "templates"


def backend(name: str) -> Path:
    """The template folder of one backend (``c``, ``python``, ``fmu``)."""
    return root() / name


def environment(name: str, user: str | Path | None = None) -> jinja2.Environment:
    """The jinja2 environment of backend ``name``: the user's ``DIR/name/`` first, then the built-in
    folder. A user template can wrap the built-in one of its name as ``{% include "hons/FILE" %}``
    (a licence header, deviation comments above the tool's text)."""
    builtin = jinja2.FileSystemLoader(str(backend(name)))
    loaders: list[jinja2.BaseLoader] = [builtin]
    if user is not None:
        loaders = [jinja2.FileSystemLoader(str(Path(user) / name)), jinja2.PrefixLoader({"hons": builtin}), builtin]
    return jinja2.Environment(loader=jinja2.ChoiceLoader(loaders), undefined=jinja2.StrictUndefined,
                              keep_trailing_newline=True, trim_blocks=True, lstrip_blocks=True, autoescape=False)


def record(name: str, template: str, user: str | Path | None = None) -> dict:
    """{"sha256", "from"} of the template that renders ``name/template`` (the manifest's record)."""
    own = Path(user) / name / template if user is not None else None
    path, origin = (own, "user") if own is not None and own.is_file() else (backend(name) / template, "hons-codegen")
    return {"sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "from": origin}


def user_problems(user: str | Path, known: dict[str, set[str]]) -> list[str]:
    """What is wrong with a user's template folder: missing, not a folder, or a file the tool does not render."""
    root = Path(user)
    if not root.is_dir():
        return [f"{user}: not a folder (expected one laid out like templates/: c/, python/)"]
    out = []
    for f in sorted(p for p in root.rglob("*") if p.is_file()):
        rel = f.relative_to(root)
        if len(rel.parts) != 2 or rel.parts[0] not in known or rel.parts[1] not in known[rel.parts[0]]:
            out.append(f"{rel}: not a template this tool renders (expected one of "
                       + ", ".join(f"{b}/{t}" for b in sorted(known) for t in sorted(known[b])) + ")")
    return out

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

from hons_codegen.cache import jinja_cache

_PACKAGE = Path(__file__).resolve().parent
MAX_ENTRIES = 1000  # what user_problems looks at in a user's folder before it refuses it
GENERATED = ("c", "python")  # the folders of generate's backends (fmu's are the fmu command's)


def root() -> Path:
    shipped = _PACKAGE / "_templates"
    return shipped if shipped.is_dir() else _PACKAGE.parent / "templates"


def backend(name: str) -> Path:
    """The template folder of one backend (``c``, ``python``, ``fmu``)."""
    return root() / name


def environment(name: str, user: str | Path | None = None, folder: Path | None = None) -> jinja2.Environment:
    """The jinja2 environment of backend ``name``: the user's ``DIR/name/`` first, then the built-in
    folder (``folder``, else ``templates/name``). A user template can wrap the built-in one of its
    name as ``{% include "hons/FILE" %}`` (a licence header, deviation comments above the tool's text)."""
    builtin = jinja2.FileSystemLoader(str(folder or backend(name)))
    loaders: list[jinja2.BaseLoader] = [builtin]
    if user is not None:
        loaders = [jinja2.FileSystemLoader(str(Path(user) / name)), jinja2.PrefixLoader({"hons": builtin}), builtin]
    options = {"keep_trailing_newline": True, "trim_blocks": True, "lstrip_blocks": True, "autoescape": False}
    return jinja2.Environment(loader=jinja2.ChoiceLoader(loaders), undefined=jinja2.StrictUndefined,
                              bytecode_cache=jinja_cache(tuple(sorted(options.items())), root()), **options)


def compile_builtin() -> int:
    """Compile every built-in template of ``generate``'s backends into the cache
    (``HONS_CODEGEN_CACHE``); how many. The wheel's build runs it (hatch_build.py) and ships the
    result, so an installed tool's first ``generate`` compiles none of them (jinja2's compiling of
    the C and Python templates: about 0.16 s). The fmu command's templates need its filters and
    are compiled on its first use."""
    count = 0
    for name in GENERATED:
        env = environment(name)
        for template in env.list_templates(extensions=["j2"]):
            env.get_template(template)
            count += 1
    return count


def record(name: str, template: str, user: str | Path | None = None, folder: Path | None = None) -> dict:
    """{"sha256", "from"} of the template that renders ``name/template`` (the manifest's record)."""
    own = Path(user) / name / template if user is not None else None
    builtin = (folder or backend(name)) / template
    path, origin = (own, "user") if own is not None and own.is_file() else (builtin, "hons-codegen")
    return {"sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "from": origin}


def builtin_names() -> dict[str, set[str]]:
    """The templates ``generate`` renders, per backend folder (what a user's folder may replace)."""
    return {b: {p.name for p in backend(b).glob("*.j2")} for b in GENERATED}


def user_problems(user: str | Path, known: dict[str, set[str]]) -> list[str]:
    """What is wrong with a user's template folder: missing, not a folder, or a file the tool does not render."""
    root = Path(user)
    if not root.is_dir():
        return [f"{user}: not a folder (expected one laid out like templates/: c/, python/)"]
    out, files = [], []
    try:
        for k, f in enumerate(root.rglob("*")):  # bounded: a folder of templates is small, "/" is not
            if k >= MAX_ENTRIES:
                return [f"{user}: more than {MAX_ENTRIES} entries (expected a folder laid out like templates/)"]
            files.append(f)
    except OSError as exc:
        return [f"{user}: cannot be read ({exc.strerror or exc})"]
    for f in sorted(p for p in files if p.is_file()):
        rel = f.relative_to(root)
        if len(rel.parts) != 2 or rel.parts[0] not in known or rel.parts[1] not in known[rel.parts[0]]:
            out.append(f"{rel}: not a template this tool renders (expected one of "
                       + ", ".join(f"{b}/{t}" for b in sorted(known) for t in sorted(known[b])) + ")")
    return out

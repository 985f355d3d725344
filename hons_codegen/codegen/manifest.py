"""NAME_manifest.json, and ``generate --check``: does a folder hold exactly what a spec generates?

The manifest records what produced the files (spec SHA-256, tool version, options) and each
file's SHA-256, so a check can tell a file edited by hand (its hash is not the manifest's) from a
folder generated from another spec, version or options (the manifest itself differs), and find
files generated earlier that the spec no longer produces. It holds no dates or paths, so it is
as reproducible as the files it lists.
"""

from __future__ import annotations

import difflib
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from hons_codegen import __version__
from hons_codegen.spec.model import Spec


def manifest_name(spec: Spec) -> str:
    return f"{spec.name}_manifest.json"


def sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def manifest_text(spec: Spec, files: dict[str, str], options: dict, templates: dict | None = None) -> str:
    doc = {
        "generator": "hons-codegen",
        "version": __version__,
        "name": spec.name,
        "spec": {"file": Path(spec.file).name, "sha256": spec.source_sha256},
        "real": spec.real,
        "options": options,
        "files": {fname: sha256(text) for fname, text in files.items()},
    }
    if templates is not None:  # every template rendered: its SHA-256 and whether the tool's or the user's
        doc["templates"] = templates
    return json.dumps(doc, indent=2) + "\n"


@dataclass
class Drift:
    """What ``--check`` found: one line per file that is not as the spec generates it."""

    lines: list[str] = field(default_factory=list)
    diffs: list[str] = field(default_factory=list)  # unified diffs (printed with -v)

    @property
    def clean(self) -> bool:
        return not self.lines


def _read(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def _old_manifest(text: str | None) -> dict:
    try:
        doc = json.loads(text) if text is not None else {}
    except ValueError:
        return {}
    return doc if isinstance(doc, dict) else {}


def _origin(old: dict, new: dict) -> str:
    """Why the recorded manifest differs from the fresh one, in words."""
    why = []
    if old.get("spec", {}).get("sha256") != new["spec"]["sha256"]:
        why.append(f"spec sha256 {str(old.get('spec', {}).get('sha256'))[:12]} then, {new['spec']['sha256'][:12]} now")
    if old.get("version") != new["version"]:
        why.append(f"hons-codegen {old.get('version')} then, {new['version']} now")
    if old.get("options") != new["options"]:
        why.append(f"options {json.dumps(old.get('options'))} then, {json.dumps(new['options'])} now")
    then, now = old.get("templates") or {}, new.get("templates") or {}
    for tpl in sorted(set(then) | set(now)):
        if then.get(tpl) != now.get(tpl):
            a, b = then.get(tpl) or {}, now.get(tpl) or {}
            why.append(f"template {tpl} ({b.get('from', a.get('from'))}) changed: sha256 "
                       f"{str(a.get('sha256'))[:12]} then, {str(b.get('sha256'))[:12]} now")
    return "; ".join(why)


def check_folder(folder: Path, files: dict[str, str], manifest: str) -> Drift:
    """Compare the rendered ``files`` (the manifest last among them) with what ``folder`` holds."""
    drift = Drift()
    new = json.loads(files[manifest])
    old_text = _read(folder / manifest)
    old = _old_manifest(old_text)
    recorded = old.get("files", {}) if isinstance(old.get("files"), dict) else {}
    origin = _origin(old, new) if old else ""
    for fname, text in files.items():
        if (folder / fname).is_symlink():  # never followed: its target may be anywhere
            drift.lines.append(f"{folder / fname}: differs (a symbolic link, not followed; generate writes a file)")
            continue
        have = _read(folder / fname)
        if have == text:
            continue
        if have is None:
            drift.lines.append(f"{folder / fname}: missing")
            continue
        if fname == manifest:
            why = (origin or "not a manifest of this tool") if old else "not readable as a manifest"
            drift.lines.append(f"{folder / fname}: differs ({why})")
        elif fname in recorded and recorded[fname] != sha256(have):
            drift.lines.append(f"{folder / fname}: differs (edited after generation: its SHA-256 is not the "
                               "manifest's)")
        else:
            drift.lines.append(f"{folder / fname}: differs ({origin or 'not what the spec generates'})")
        drift.diffs.append("".join(difflib.unified_diff(have.splitlines(keepends=True), text.splitlines(keepends=True),
                                                        str(folder / fname), "generated now")))
    for fname in sorted(set(recorded) - set(files)):
        if not _plain_name(fname):  # a manifest is input: never join a path out of the folder
            drift.lines.append(f"{folder / manifest}: lists {fname!r}, which is not a file name of this folder "
                               "(ignored)")
        elif (folder / fname).exists() or (folder / fname).is_symlink():
            drift.lines.append(f"{folder / fname}: stale (generated before, no longer generated by this spec)")
    return drift


def _plain_name(name: object) -> bool:
    """A file name directly in the folder: no separator, not . or .., printable."""
    return (isinstance(name, str) and 0 < len(name) <= 255 and name not in (".", "..") and "/" not in name
            and "\\" not in name and name.isprintable())

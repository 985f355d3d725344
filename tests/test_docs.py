"""The product cites only what its users have, and its documentation links resolve.

Users get README.md, docs/, examples/, the package, generated/ and benchmarks/. Those may cite
the paper (by equation number) and the project's own docs (docs/mathematics.md), but not the
developers' background notes, tracker issues or a path into the developers' shared folder.
Every relative link in README.md and docs/*.md must name a file that exists (and, with an anchor,
a heading of that file).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PRODUCT = ("README.md", "docs", "examples", "hons_codegen", "generated", "benchmarks")

# Spelled in pieces so that this file does not match its own patterns when the tree is grepped.
_NOTES = "DES" + "IGN"
FORBIDDEN = {
    "the developers' design notes": re.compile(rf"\b{_NOTES}\b|(?i:{_NOTES}\.md)"),
    "a tracker issue": re.compile(r"\b" + "iss" + r"ues?\s*(#|no\.?\s*)?\d+", re.IGNORECASE),
    "the developers' shared folder": re.compile("sha" + "red/"),
}


def _product_files() -> list[Path]:
    out = []
    for name in PRODUCT:
        p = ROOT / name
        if p.is_file():
            out.append(p)
        elif p.is_dir():
            out += [f for f in sorted(p.rglob("*")) if f.is_file() and "__pycache__" not in f.parts]
    return out


def _text(path: Path) -> str | None:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return None  # images and other binary files


def test_product_cites_only_what_users_have():
    files = _product_files()
    assert any(f.name == "README.md" for f in files) and len(files) > 20
    hits = []
    for path in files:
        text = _text(path)
        if text is None:
            continue
        for lineno, line in enumerate(text.splitlines(), 1):
            for what, rx in FORBIDDEN.items():
                m = rx.search(line)
                if m:
                    hits.append(f"{path.relative_to(ROOT)}:{lineno}: cites {what} ({m.group(0)!r})")
    assert not hits, "cite docs/mathematics.md or the paper's equation numbers instead:\n" + "\n".join(hits)


def test_patterns_catch_what_they_must():
    bad = [f"see {_NOTES}.md section 2", f"({_NOTES} §5)", "as in " + "iss" + "ue 7", "Iss" + "ue #12",
           "../" + "sha" + "red/seed/paper.txt"]
    good = ["docs/mathematics.md §6", "the design constants", "design.fuzzy", "a shared object", "(44), (53)"]
    assert all(any(rx.search(s) for rx in FORBIDDEN.values()) for s in bad)
    assert not any(rx.search(s) for s in good for rx in FORBIDDEN.values())


# ---------------------------------------------------------------- links

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)
_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _prose(text: str) -> str:
    return _CODE.sub("", _FENCE.sub("", text))


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    h = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", h).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    text = _FENCE.sub("", path.read_text(encoding="utf-8"))
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+?)\s*#*\s*$", text, re.MULTILINE)}


def _docs() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("doc", _docs(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(doc: Path):
    broken = []
    links = _LINK.findall(_prose(doc.read_text(encoding="utf-8")))
    for target in links:
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE):
            continue  # http:, https:, mailto:
        file_part, _, anchor = target.partition("#")
        dest = doc if not file_part else (doc.parent / file_part).resolve()
        if not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: no heading with anchor #{anchor} in {dest.relative_to(ROOT)}")
    assert not broken, f"{doc.relative_to(ROOT)}: broken links:\n" + "\n".join(broken)


def test_slug_matches_github():
    assert slug("3. The unified mapping (14) and its derivative (33)-(34)") == \
        "3-the-unified-mapping-14-and-its-derivative-33-34"
    assert slug("5. The condition on r_2") == "5-the-condition-on-r_2"
    assert slug("`hons-codegen verify`: every step") == "hons-codegen-verify-every-step"

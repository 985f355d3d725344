"""MkDocs hook: the docs' links to the repository's own files outside docs/ (examples/, generated/).

On GitHub such a link is an ordinary relative link (`../examples/tour.ipynb`), and
tests/test_docs.py checks it as one. MkDocs knows only the files under docs/, so its strict link
check would reject it. This hook copies each linked file that exists into the site under its
repository path, and rewrites the link to the root-relative form (`/examples/tour.ipynb`), which
`validation.links.absolute_links: relative_to_docs` in mkdocs.yml then checks and turns into a
relative link like any other. A link to a file that does not exist is left as it is written, so
the build warns about it and `mkdocs build --strict` fails.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.config.defaults import MkDocsConfig
from mkdocs.structure.files import File, Files, InclusionLevel
from mkdocs.structure.pages import Page

_LINK = re.compile(r"(!?\[[^\]]*\]\()([^)\s#]+)")
_SCHEME = re.compile(r"^[a-z][a-z0-9+.-]*:", re.IGNORECASE)


def outside_target(src_uri: str, target: str) -> str | None:
    """The repository path of a relative link that leaves docs/, or None for any other link."""
    if _SCHEME.match(target) or target.startswith("/"):
        return None
    joined = posixpath.normpath(posixpath.join(posixpath.dirname(src_uri), target))
    if not joined.startswith("../"):
        return None
    rest = joined[3:]
    return None if rest.startswith("../") else rest


_COPIED: set[str] = set()  # the repository paths copied into this build's site


def on_config(config: MkDocsConfig) -> MkDocsConfig:
    """Start every build (`mkdocs serve` rebuilds in one process) with nothing copied."""
    _COPIED.clear()
    return config


def on_files(files: Files, config: MkDocsConfig) -> Files:
    """Add every existing file outside docs/ that a page links to."""
    root = Path(config.docs_dir).resolve().parent
    copied = _COPIED
    for page in files.documentation_pages():
        text = Path(page.abs_src_path).read_text(encoding="utf-8")
        for _, target in _LINK.findall(text):
            rel = outside_target(page.src_uri, target)
            if rel is None or rel in copied or not (root / rel).is_file():
                continue
            f = File(rel, src_dir=str(root), dest_dir=config.site_dir, use_directory_urls=config.use_directory_urls)
            if f.is_documentation_page():  # a Markdown file of the package (a recipe): a page, but not in the nav
                f.inclusion = InclusionLevel.NOT_IN_NAV
            files.append(f)
            copied.add(rel)
    return files


def on_page_markdown(markdown: str, page: Page, config: MkDocsConfig, files: Files) -> str:
    """Rewrite the links to copied files to the root-relative form MkDocs validates."""
    copied = _COPIED

    def swap(m: re.Match[str]) -> str:
        rel = outside_target(page.file.src_uri, m.group(2))
        return f"{m.group(1)}/{rel}" if rel in copied else m.group(0)

    return _LINK.sub(swap, markdown)

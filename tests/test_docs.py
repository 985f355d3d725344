"""The product cites only what its users have, and its documentation links resolve.

Users get README.md, docs/, examples/, the package, generated/ and benchmarks/. Those may cite
the paper (by equation number) and the project's own docs (docs/mathematics.md), but not the
developers' background notes, tracker issues or a path into the developers' shared folder.
Every relative link in README.md and docs/*.md must name a file that exists (and, with an anchor,
a heading of that file).
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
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


def test_nested_docs_links_resolve():
    """The pages below docs/ (the API reference) are checked like the top-level ones."""
    nested = sorted(p for p in (ROOT / "docs").rglob("*.md") if p.parent != ROOT / "docs")
    assert nested, "docs/reference/ holds the API reference pages"
    for doc in nested:
        test_relative_links_resolve(doc)


# ---------------------------------------------------------------- the README is a door

def test_readme_is_a_door():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    linked = {(ROOT / t.partition("#")[0]).resolve() for t in _LINK.findall(_prose(text)) if t.startswith("docs/")}
    pages = {p.resolve() for p in (ROOT / "docs").glob("*.md")}
    assert not pages - linked, f"docs pages the README does not link to: {sorted(p.name for p in pages - linked)}"


def test_readme_names_every_tool_the_tests_require():
    """Every program a test asks `required_tool` for (it skips without it) is in the README's list."""
    names = set()
    for path in sorted((ROOT / "tests").glob("test_*.py")):
        names |= set(re.findall(r"required_tool\(\"([^\"]+)\"\)", path.read_text(encoding="utf-8")))
    assert {"clang", "cppcheck", "cmake", "arm-none-eabi-gcc"} <= names  # the scan finds what it must
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## System packages for the full test suite", 1)[1].split("\n## ", 1)[0]
    missing = [n for n in sorted(names) if f"`{n}`" not in section]
    assert not missing, f"README's system packages do not say what is skipped without {missing}"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    apt_line = re.search(r"^apt-get install (.+)$", section, re.MULTILINE).group(1).split()
    assert all(pkg in ci for pkg in apt_line), "README's apt-get line names a package .ci/run does not install"


# ---------------------------------------------------------------- moved tables keep their backing

_BACKED = {  # page -> the kind of file its claims name: each named file must exist
    "testing.md": r"`(tests/test_[\w*]+\.py)",
    "benchmarks.md": r"`(benchmarks/[\w]+\.py)",
    "firmware.md": r"`(benchmarks/[\w]+\.py|tests/test_\w+\.py)",
    "deployment.md": r"`(tests/test_\w+\.py|docs/make_deploy_table\.py)",
}


@pytest.mark.parametrize("page", sorted(_BACKED))
def test_moved_claims_name_files_that_exist(page: str):
    text = (ROOT / "docs" / page).read_text(encoding="utf-8")
    named = set(re.findall(_BACKED[page], text))
    assert named, f"docs/{page} names no test or benchmark"
    missing = [n for n in sorted(named) if not list(ROOT.glob(n))]
    assert not missing, f"docs/{page} names files that do not exist: {missing}"


# ---------------------------------------------------------------- the documentation site

def _mkdocs_build(config: Path, site: Path) -> subprocess.CompletedProcess:
    mkdocs = Path(sys.executable).with_name("mkdocs")
    cmd = [str(mkdocs)] if mkdocs.exists() else [sys.executable, "-m", "mkdocs"]
    return subprocess.run([*cmd, "build", "--strict", "-f", str(config), "-d", str(site)],
                          capture_output=True, text=True, timeout=300, cwd=config.parent)


def test_site_builds_strict(tmp_path):
    """mkdocs build --strict over docs/: no broken link or anchor, every page in the nav, the API
    reference rendered from the docstrings, the files outside docs/ that pages link to copied."""
    p = _mkdocs_build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert p.returncode == 0, p.stdout + p.stderr
    ref = (tmp_path / "site" / "reference" / "api" / "index.html").read_text(encoding="utf-8")
    assert "hons_codegen.load" in ref and "SpecError" in ref
    assert (tmp_path / "site" / "examples" / "tour.ipynb").is_file()
    api = (tmp_path / "site" / "api" / "index.html").read_text(encoding="utf-8")
    assert 'href="../examples/tour.ipynb"' in api
    swallowed = []  # GitHub starts a list or table after a paragraph line; Python-Markdown needs a blank line
    for html_page in sorted((tmp_path / "site").rglob("index.html")):
        for m in re.finditer(r"<p>(.*?)</p>", html_page.read_text(encoding="utf-8"), re.DOTALL):
            if re.search(r"\n(- |\* |\d+\. )|\|\s*-{3,}\s*\|", m.group(1)):
                swallowed.append(f"{html_page.parent.relative_to(tmp_path / 'site')}: {m.group(1)[:80]!r}")
    assert not swallowed, "a list or table rendered as a paragraph (put a blank line before it):\n" + "\n".join(swallowed)
    for page in sorted((ROOT / "docs" / "reference").glob("*.md")):
        html = (tmp_path / "site" / "reference" / page.stem / "index.html").read_text(encoding="utf-8")
        missing = [name for name in _reference_objects(page.read_text(encoding="utf-8"))
                   if f'id="{name}"' not in html]
        assert not missing, f"docs/reference/{page.name} names objects its page does not show: {missing}"


def _reference_objects(text: str) -> list[str]:
    """Every `::: module` of a reference page, and module.member for each member it lists."""
    names = []
    for m in re.finditer(r"^::: ([\w.]+)\n((?:    .*\n?)*)", text, re.MULTILINE):
        names.append(m.group(1))
        names += [f"{m.group(1)}.{member}" for member in re.findall(r"^        - (\w+)$", m.group(2), re.MULTILINE)]
    return names


def test_reference_objects_are_read_from_the_pages():
    text = "::: a.b\n    options:\n      members:\n        - f\n        - G\n\n::: c\n"
    assert _reference_objects(text) == ["a.b", "a.b.f", "a.b.G", "c"]


def _hook():
    spec = importlib.util.spec_from_file_location("_docs_hook_links", ROOT / "docs" / "hooks" / "links.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_hook_finds_exactly_the_links_that_leave_docs():
    outside = _hook().outside_target
    assert outside("api.md", "../examples/tour.ipynb") == "examples/tour.ipynb"
    assert outside("reference/api.md", "../../generated/example1/example1_controller.c") == \
        "generated/example1/example1_controller.c"
    assert outside("api.md", "spec.md") is None  # a page of the site
    assert outside("reference/api.md", "../api.md") is None
    assert outside("api.md", "img/example1_tracking.png") is None
    assert outside("api.md", "../../elsewhere.txt") is None  # outside the repository: left to fail
    assert outside("api.md", "https://example.org/x") is None
    assert outside("api.md", "/examples/tour.ipynb") is None


def _site_copy(tmp_path: Path) -> Path:
    """The site's sources in a temporary folder: docs/ copied (to break), the rest linked."""
    work = tmp_path / "repo"
    work.mkdir()
    shutil.copytree(ROOT / "docs", work / "docs")
    shutil.copy(ROOT / "mkdocs.yml", work / "mkdocs.yml")
    for name in ("hons_codegen", "examples", "generated"):
        (work / name).symlink_to(ROOT / name, target_is_directory=True)
    return work


def test_site_build_fails_on_a_broken_link(tmp_path):
    work = _site_copy(tmp_path)
    p = _mkdocs_build(work / "mkdocs.yml", tmp_path / "site-ok")
    assert p.returncode == 0, p.stdout + p.stderr  # the copy itself builds
    page = work / "docs" / "testing.md"
    page.write_text(page.read_text(encoding="utf-8") + "\nSee [a page](no-such-page.md), "
                    "[a spec](../examples/no-such-spec.yaml) and [a heading](spec.md#no-such-heading).\n",
                    encoding="utf-8")
    p = _mkdocs_build(work / "mkdocs.yml", tmp_path / "site")
    log = p.stdout + p.stderr
    assert p.returncode != 0, log
    for target in ("no-such-page.md", "no-such-spec.yaml", "no-such-heading"):
        assert target in log, f"{target} not reported:\n{log}"

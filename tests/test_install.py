"""A non-editable install carries the templates: build the wheel, install it alone, generate.

The templates live in the repository's top-level ``templates/`` (one folder per backend); the wheel
ships that folder as ``hons_codegen/_templates``, and no template lives anywhere else in the package.
The wheel also ships generate's templates compiled (``hons_codegen/_compiled_templates``, by the
build hook of ``hatch_build.py``)."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tests.ctools import EXAMPLES, ROOT


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built as pip builds it (the build hook of hatch_build.py included)."""
    dist = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(dist),
                    str(ROOT)], check=True, capture_output=True)
    wheels = list(dist.glob("hons_codegen-*.whl"))
    assert len(wheels) == 1
    return wheels[0]


def _install(wheel: Path, target: Path) -> dict:
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    return dict(os.environ, PYTHONPATH=str(target))


def test_wheel_ships_templates_and_generates(tmp_path, wheel):
    names = zipfile.ZipFile(wheel).namelist()
    shipped = sorted(n.removeprefix("hons_codegen/_templates/") for n in names if n.endswith(".j2"))
    in_tree = sorted(str(p.relative_to(ROOT / "templates")) for p in (ROOT / "templates").rglob("*.j2"))
    assert shipped == in_tree and len(in_tree) >= 15, (shipped, in_tree)
    assert all(n.startswith("hons_codegen/_templates/") for n in names if n.endswith(".j2"))
    assert not list((ROOT / "hons_codegen").rglob("*.j2"))  # every template at the top level
    for backend in ("c", "python", "fmu"):
        assert (ROOT / "templates" / backend).is_dir()
    target = tmp_path / "site"
    env = _install(wheel, target)
    work = tmp_path / "elsewhere"
    work.mkdir()
    probe = subprocess.run([sys.executable, "-c", "import hons_codegen.codegen.emit as e; print(e.__file__); "
                            "from hons_codegen.codegen.backends import builtin; print(builtin()[0].template_dir)"],
                           env=env, cwd=work, capture_output=True, text=True, check=True)
    mod_file, tpl_dir = probe.stdout.split()
    assert mod_file.startswith(str(target)) and tpl_dir.startswith(str(target)), probe.stdout
    out = subprocess.run([sys.executable, "-m", "hons_codegen", "generate", str(EXAMPLES / "example1.yaml"),
                          "-o", str(work / "gen")], env=env, cwd=work, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert (work / "gen" / "example1_controller.c").is_file()
    assert (work / "gen" / "example1_controller.c").read_text() == (ROOT / "generated" / "example1" /
                                                                     "example1_controller.c").read_text()


def test_wheel_ships_generates_templates_compiled(tmp_path, wheel):
    """The wheel carries generate's templates compiled (hatch_build.py): an installed tool's first
    generate, its cache empty, compiles none of them and writes the golden files; a template edited
    after the install is not read from the compiled copy but compiled afresh, and renders as edited."""
    names = zipfile.ZipFile(wheel).namelist()
    shipped = [n for n in names if n.startswith("hons_codegen/_compiled_templates/")]
    generate_templates = [p for b in ("c", "python") for p in (ROOT / "templates" / b).glob("*.j2")]
    assert len(shipped) == len(generate_templates) and all(n.endswith(".j2c") for n in shipped), shipped
    target = tmp_path / "site"
    env = _install(wheel, target)
    golden = ROOT / "generated" / "example1"

    def first_generate(out: str) -> tuple[Path, list[Path]]:
        cache = tmp_path / f"cache-{out}"  # empty: the tool's first run on this machine
        done = subprocess.run([sys.executable, "-m", "hons_codegen", "generate", str(EXAMPLES / "example1.yaml"),
                               "-o", str(tmp_path / out)], env=env | {"HONS_CODEGEN_CACHE": str(cache)},
                              cwd=tmp_path, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return tmp_path / out, sorted((cache / "jinja2").glob("*.j2c"))

    out, compiled = first_generate("gen")
    assert compiled == [], compiled  # every template read from the wheel's copy
    for f in golden.iterdir():
        assert (out / f.name).read_bytes() == f.read_bytes(), f.name
    tpl = target / "hons_codegen" / "_templates" / "c" / "controller.c.j2"
    tpl.write_text(tpl.read_text() + "/* edited after the install */\n")
    out, compiled = first_generate("edited")
    assert len(compiled) == 1, compiled  # only the edited template compiled; the others still shipped
    text = (out / "example1_controller.c").read_text()
    assert text.endswith("/* edited after the install */\n")
    assert text.removesuffix("/* edited after the install */\n") == (golden / "example1_controller.c").read_text()


def test_an_isolated_build_ships_them_too(tmp_path):
    """What `pip install .` does in a fresh environment: pip builds in an isolated environment of its
    own, where jinja2 is only the build hook's dependency (the fresh environment has none), and the
    wheel still carries the compiled templates."""
    subprocess.run([sys.executable, "-m", "venv", str(tmp_path / "fresh")], check=True, capture_output=True)
    fresh = tmp_path / "fresh" / "bin" / "python"
    assert subprocess.run([str(fresh), "-c", "import jinja2"], capture_output=True).returncode != 0
    dist = tmp_path / "dist"
    done = subprocess.run([str(fresh), "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(ROOT)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    wheel, = dist.glob("hons_codegen-*.whl")
    shipped = [n for n in zipfile.ZipFile(wheel).namelist() if n.startswith("hons_codegen/_compiled_templates/")]
    assert len(shipped) == sum(len(list((ROOT / "templates" / b).glob("*.j2"))) for b in ("c", "python")), shipped

"""A non-editable install carries the templates: build the wheel, install it alone, generate.

The templates live in the repository's top-level ``templates/`` (one folder per backend); the wheel
ships that folder as ``hons_codegen/_templates``, and no template lives anywhere else in the package."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile

from tests.ctools import EXAMPLES, ROOT


def test_wheel_ships_templates_and_generates(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(dist),
                    str(ROOT)], check=True, capture_output=True)
    wheels = list(dist.glob("hons_codegen-*.whl"))
    assert len(wheels) == 1
    names = zipfile.ZipFile(wheels[0]).namelist()
    shipped = sorted(n.removeprefix("hons_codegen/_templates/") for n in names if n.endswith(".j2"))
    in_tree = sorted(str(p.relative_to(ROOT / "templates")) for p in (ROOT / "templates").rglob("*.j2"))
    assert shipped == in_tree and len(in_tree) >= 15, (shipped, in_tree)
    assert all(n.startswith("hons_codegen/_templates/") for n in names if n.endswith(".j2"))
    assert not list((ROOT / "hons_codegen").rglob("*.j2"))  # every template at the top level
    for backend in ("c", "python", "fmu"):
        assert (ROOT / "templates" / backend).is_dir()
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheels[0])],
                   check=True, capture_output=True)
    env = dict(os.environ, PYTHONPATH=str(target))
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

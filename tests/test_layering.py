"""Dependencies point one way: the import-linter contracts of pyproject.toml hold (and can fail), and
the code generator stands on its own: `generate` runs with the simulation's dependencies blocked."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.ctools import EXAMPLES, ROOT

LINT = Path(sys.executable).with_name("lint-imports")


def _lint(cwd: Path, pythonpath: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(pythonpath)}
    return subprocess.run([str(LINT), "--no-cache", "--config", str(cwd / "pyproject.toml")], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def _contracts() -> list[str]:
    return re.findall(r'^name = "(.*)"$', (ROOT / "pyproject.toml").read_text().split("[tool.importlinter]")[1]
                      .split("[tool.ruff]")[0], flags=re.M)


def test_lint_imports_keeps_every_contract():
    names = _contracts()
    proc = _lint(ROOT, ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = " ".join(proc.stdout.split())  # the report wraps long lines
    assert f"Contracts: {len(names)} kept, 0 broken." in out, out
    for name in names:
        assert f"{name} KEPT" in out, name


def test_the_layers_name_every_module_of_the_package():
    """Read from the file system, not from import-linter: each subpackage and module has its layer."""
    text = (ROOT / "pyproject.toml").read_text()
    layers = re.search(r"^layers = \[(.*?)^\]", text, flags=re.M | re.S).group(1)
    named = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", layers))
    pkg = ROOT / "hons_codegen"
    children = {p.stem for p in pkg.glob("*.py") if p.name != "__init__.py"} | {
        p.name for p in pkg.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert children == named, (children - named, named - children)


_UPWARD = {
    "spec imports derive": ("spec/model.py", "from hons_codegen.derive import derivation  # noqa: F401\n",
                            ["spec never imports derive", "hons_codegen.spec.model -> hons_codegen.derive.derivation"]),
    "simulate imports robust": ("simulate/metrics.py", "from hons_codegen.robust import runner  # noqa: F401\n",
                                ["simulate never imports robust",
                                 "hons_codegen.simulate.metrics -> hons_codegen.robust.runner"]),
    "codegen imports scipy": ("codegen/printing.py", "import scipy  # noqa: F401\n",
                              ["codegen never imports CasADi", "hons_codegen.codegen.printing -> scipy"]),
    "verify imports analysis": ("verify/checks/law.py", "from hons_codegen.analysis import verdicts  # noqa: F401\n",
                                ["hons_codegen.verify is not allowed to import hons_codegen.analysis"]),
    "a module in no layer": ("newstage.py", "", ["hons_codegen.newstage"]),
}


@pytest.mark.parametrize("case", sorted(_UPWARD))
def test_a_contract_can_fail(tmp_path, case):
    """The same contracts over a copy of the package with one upward import added: lint-imports
    exits non-zero and names the broken contract and the import."""
    rel, line, expected = _UPWARD[case]
    shutil.copytree(ROOT / "hons_codegen", tmp_path / "hons_codegen", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    target = tmp_path / "hons_codegen" / rel
    target.write_text((target.read_text() if target.exists() else "") + line)
    proc = _lint(tmp_path, tmp_path)
    out = " ".join(proc.stdout.split())
    assert proc.returncode != 0 and "BROKEN" in out, out
    for fragment in expected:
        assert fragment in out, out

BLOCKED = ("casadi", "scipy", "matplotlib", "numpy", "distributed", "optuna", "fmpy")

_PROBE = f"""
import sys
class _Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {BLOCKED!r}:
            raise ImportError('blocked for the layering test: ' + name)
        return None
sys.meta_path.insert(0, _Block())
from hons_codegen.cli import main
rc = main(['generate', sys.argv[1], '-o', sys.argv[2]])
loaded = sorted(m for m in sys.modules if m.split('.')[0] in {BLOCKED!r})
print('LOADED', loaded)
raise SystemExit(rc)
"""


def test_generate_imports_without_simulation_dependencies(tmp_path):
    proc = subprocess.run([sys.executable, "-c", _PROBE, str(EXAMPLES / "example1.yaml"), str(tmp_path / "out")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert "LOADED []" in proc.stdout
    assert (tmp_path / "out" / "example1_controller.c").read_text() == (
        ROOT / "generated" / "example1" / "example1_controller.c").read_text()


def test_the_probe_can_fail(tmp_path):
    """The same probe does catch a stage that imports the simulation's dependencies."""
    probe = _PROBE.replace("from hons_codegen.cli import main", "import hons_codegen.numeric.plant\n"
                           "from hons_codegen.cli import main")
    proc = subprocess.run([sys.executable, "-c", probe, str(EXAMPLES / "example1.yaml"), str(tmp_path / "out")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode != 0 and "blocked for the layering test: casadi" in proc.stderr


def test_python_dash_m_runs_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "hons_codegen", "--version"], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.returncode == 0 and proc.stdout.startswith("hons-codegen "), proc.stderr


def test_the_documented_layers_are_the_contract():
    """docs/architecture.md lists the layers of pyproject.toml, in the same order."""
    text = (ROOT / "pyproject.toml").read_text()
    layers = re.findall(r'^    "(.*)",$', re.search(r"^layers = \[(.*?)^\]", text, flags=re.M | re.S).group(1),
                        flags=re.M)
    doc = (ROOT / "docs" / "architecture.md").read_text().split("## Dependencies point one way")[1]
    block = doc.split("```text\n")[1].split("```")[0]
    rows = [" | ".join(re.findall(r"[A-Za-z_]+", line.strip().split("  ")[0])) for line in block.strip().splitlines()]
    assert rows == layers

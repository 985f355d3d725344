"""The code generator stands on its own: `generate` runs with the simulation's dependencies blocked."""

from __future__ import annotations

import subprocess
import sys

from tests.ctools import EXAMPLES, ROOT

BLOCKED = ("casadi", "scipy", "matplotlib")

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

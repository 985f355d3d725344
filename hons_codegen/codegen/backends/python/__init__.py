"""The Python backend: ``printer`` spells expressions, ``statements`` the law's blocks, the
templates place them; ``runtime/`` holds the Python sources copied in with the prefix substituted."""

from pathlib import Path

TEMPLATE_DIR = Path(__file__).resolve().parent / "templates"
RUNTIME_DIR = Path(__file__).resolve().parent / "runtime"
TEMPLATES = {
    "{name}_controller.py": "controller.py.j2",
    "{name}_sim.py": "sim.py.j2",
}

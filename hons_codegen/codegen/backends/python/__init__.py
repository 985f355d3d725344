"""The Python backend: ``printer`` spells expressions, ``statements`` the law's blocks, the
templates place them; ``runtime/`` holds the Python sources copied in with the prefix substituted."""

from pathlib import Path

from hons_codegen import template_dirs

NAME = "python"  # its folder in templates/ (and in a user's --templates DIR)
TEMPLATE_DIR = template_dirs.backend("python")  # templates/python/ at the top level
RUNTIME_DIR = Path(__file__).resolve().parent / "runtime"
TEMPLATES = {
    "{name}_controller.py": "controller.py.j2",
    "{name}_sim.py": "sim.py.j2",
}

"""The Python backend: ``config.BACKEND`` is the backend as one object (templates, printer, statement
writer, context); ``printer`` spells expressions, ``statements`` the law's blocks, the templates in
``templates/python/`` place them; ``runtime/`` holds the Python sources copied in with the prefix substituted."""

from pathlib import Path

from hons_codegen import template_dirs

NAME = "python"  # its folder in templates/ (and in a user's --templates DIR)
TEMPLATE_DIR = template_dirs.backend("python")  # templates/python/ at the top level
RUNTIME_DIR = Path(__file__).resolve().parent / "runtime"

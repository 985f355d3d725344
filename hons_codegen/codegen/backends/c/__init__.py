"""The C99 backend: ``config.BACKEND`` is the backend as one object (templates, printer, statement
writer, context); ``printer`` spells expressions, ``statements`` the law's blocks, the templates in
``templates/c/`` place them; ``runtime/`` holds the C sources copied in with the prefix substituted."""

from pathlib import Path

from hons_codegen import template_dirs

NAME = "c"  # its folder in templates/ (and in a user's --templates DIR)
TEMPLATE_DIR = template_dirs.backend("c")  # templates/c/ at the top level
RUNTIME_DIR = Path(__file__).resolve().parent / "runtime"

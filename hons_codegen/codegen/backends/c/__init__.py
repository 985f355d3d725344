"""The C99 backend: ``printer`` spells expressions, ``statements`` spells the law's blocks, the
templates place them into the files below; ``runtime/`` holds the C sources copied in with the prefix substituted."""

from pathlib import Path

from hons_codegen import template_dirs

NAME = "c"  # its folder in templates/ (and in a user's --templates DIR)
TEMPLATE_DIR = template_dirs.backend("c")  # templates/c/ at the top level
RUNTIME_DIR = Path(__file__).resolve().parent / "runtime"
# output file (``{name}`` is the spec's name) -> template in TEMPLATE_DIR
TEMPLATES = {
    "{name}_controller.h": "controller.h.j2",
    "{name}_controller.c": "controller.c.j2",
    "{name}_sim.c": "sim.c.j2",
    "{name}.mk": "spec.mk.j2",
    "{name}.cmake": "spec.cmake.j2",
    # the same text for every spec: each includes every NAME.mk / NAME.cmake present
    "Makefile": "Makefile.j2",
    "CMakeLists.txt": "CMakeLists.txt.j2",
}

"""The wheel's build step: the built-in templates of ``generate`` compiled into the wheel.

jinja2 compiles a template on its first use and the tool keeps the result in its cache
(``hons_codegen.cache``); compiling the C and Python templates is about 0.16 s of a first
``generate``. The wheel ships them compiled (``hons_codegen/_compiled_templates``), in the cache's
own format and under its own keys, which hold jinja2's and Python's versions: an installation
whose versions differ, or a template edited after the build, finds no matching entry and compiles
as before. An editable install compiles on first use (its templates are the checkout's).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from hatchling.builders.hooks.plugin.interface import BuildHookInterface


class CustomBuildHook(BuildHookInterface):
    def initialize(self, version: str, build_data: dict) -> None:
        if version == "editable":  # (configured for the wheel target only: pyproject.toml)
            return
        self._folder = tempfile.mkdtemp(prefix="hons-codegen-templates-")
        # a separate interpreter with the source tree first on its path: this tree's modules, not an
        # installed copy's; the rest of the path as the build gave it (pip's isolated build
        # environment, where jinja2, the hook's dependency, is, comes through PYTHONPATH)
        path = [self.root, *filter(None, [os.environ.get("PYTHONPATH")])]
        env = dict(os.environ, HONS_CODEGEN_CACHE=self._folder, PYTHONPATH=os.pathsep.join(path))
        done = subprocess.run([sys.executable, "-c", "from hons_codegen.template_dirs import compile_builtin; "
                               "print(compile_builtin())"], cwd=self.root, env=env, check=True,
                              capture_output=True, text=True)
        compiled = Path(self._folder) / "jinja2"
        stored = len(list(compiled.glob("*.j2c")))
        if stored == 0 or stored != int(done.stdout):  # the cache writes quietly or not at all: say so here
            raise RuntimeError(f"hatch_build: {done.stdout.strip()} templates compiled, {stored} stored in {compiled}")
        build_data["force_include"][str(compiled)] = "hons_codegen/_compiled_templates"

    def finalize(self, version: str, build_data: dict, artifact_path: str) -> None:
        folder = getattr(self, "_folder", None)
        if folder:
            shutil.rmtree(folder, ignore_errors=True)

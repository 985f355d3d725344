"""The bodies of the verify checks, one module per part of the paper's argument.

Importing a module registers its checks (``hons_codegen.verify.registry.check``); ``register_all`` imports
them in the order the report lists them: the spec, the mapping (14), the law and the steps of
Sec. III-B, the lemmas, the settling-time analysis, what the deployment section changes, and the
generated code.
"""

from __future__ import annotations

import importlib

MODULES = ("spec", "mapping", "law", "lemmas", "settling", "deployment", "caller", "implementation")


def register_all() -> None:
    for name in MODULES:
        importlib.import_module(f"{__name__}.{name}")

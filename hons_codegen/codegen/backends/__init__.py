"""One folder per target language: its printer, its statement writer, its config (the backend as
one object, ``config.BACKEND``), its runtime; the templates are in the top-level ``templates/<lang>/``.
How to add one: README.md in this folder."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hons_codegen.codegen.backends.base import Backend


def builtin() -> tuple[Backend, ...]:
    """The backends ``generate`` renders, in order (imported on use: each imports its printer)."""
    from hons_codegen.codegen.backends.c.config import BACKEND as C
    from hons_codegen.codegen.backends.python.config import BACKEND as PYTHON

    return (C, PYTHON)

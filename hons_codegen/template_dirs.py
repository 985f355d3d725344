"""Where the templates the tool renders live: the top-level ``templates/`` folder, one folder per
backend (``templates/c``, ``templates/python``, ``templates/fmu``).

In a checkout (and an editable install) that is ``<repository>/templates``; a wheel ships the same
folder inside the package as ``hons_codegen/_templates`` (pyproject.toml, force-include), so an
installed tool finds its templates without the checkout.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def root() -> Path:
    shipped = _PACKAGE / "_templates"
    return shipped if shipped.is_dir() else _PACKAGE.parent / "templates"


def backend(name: str) -> Path:
    """The template folder of one backend (``c``, ``python``, ``fmu``)."""
    return root() / name

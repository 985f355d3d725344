"""hons-codegen: symbolic design and code generation of the constrained fixed-time fuzzy
controller for high-order nonlinear systems (IEEE T-Cyb 2023, "Unified Fuzzy Control of
High-Order Nonlinear Systems With Multitype State Constraints")."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # for readers and documentation tools; at run time through __getattr__ below
    from hons_codegen.api import Design, Problem, SpecError, load

__version__ = "0.1.0"

__all__ = ["Design", "Problem", "SpecError", "__version__", "load"]


def __getattr__(name: str) -> Any:
    """The public API (docs/api.md), imported on first use (PEP 562): a stage that imports
    ``hons_codegen.spec`` or ``hons_codegen.codegen`` does not load ``api`` with it."""
    if name in ("Design", "Problem", "SpecError", "load"):
        from hons_codegen import api

        return getattr(api, name)
    raise AttributeError(f"module 'hons_codegen' has no attribute {name!r}")

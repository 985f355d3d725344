"""hons-codegen: symbolic design and code generation of the constrained fixed-time fuzzy
controller for high-order nonlinear systems (IEEE T-Cyb 2023, "Unified Fuzzy Control of
High-Order Nonlinear Systems With Multitype State Constraints")."""

__version__ = "0.1.0"

from hons_codegen.api import Design, Problem, SpecError, load  # noqa: E402 - the public API (docs/api.md)

__all__ = ["Design", "Problem", "SpecError", "__version__", "load"]

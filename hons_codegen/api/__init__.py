"""The Python API (docs/api.md): ``load`` a spec, then generate, verify, simulate, ... on the design."""

from hons_codegen.api.design import Design, Problem, SpecError, load

__all__ = ["Design", "Problem", "SpecError", "load"]

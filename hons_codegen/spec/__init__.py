"""Stage 1 of the pipeline: a spec file becomes one validated, immutable ``Spec``."""

from hons_codegen.spec.loader import load_spec
from hons_codegen.spec.model import FuzzyLayout, Piece, Spec, State, window

__all__ = ["FuzzyLayout", "Piece", "Spec", "State", "load_spec", "window"]

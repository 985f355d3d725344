"""Stage 1 of the pipeline: a spec file becomes one validated, immutable ``Spec``.

``spec.loader`` reads and resolves the file; the complete load, finished by the checks that need
the derived law, is ``hons_codegen.derive.load.load_spec``.
"""

from hons_codegen.spec.model import FuzzyLayout, Piece, Spec, State, window

__all__ = ["FuzzyLayout", "Piece", "Spec", "State", "window"]

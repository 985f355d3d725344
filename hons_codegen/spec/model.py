"""The resolved spec: one immutable ``Spec`` that every later stage reads.

Nothing downstream sees YAML or pydantic. Numbers are exact rationals as written (0.1 -> 1/10)
so the symbolic checks stay exact. ``spec.loader`` builds it from a file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import sympy as sp

from hons_codegen.spec.deployment_section import Deployment
from hons_codegen.spec.simulation_section import Simulation


@dataclass(frozen=True)
class Piece:
    """Boundaries on (start, end]; start None means from t = 0 (closed), end None means onwards."""

    start: sp.Rational | None
    end: sp.Rational | None
    lower: sp.Expr | None  # None: unbounded below
    upper: sp.Expr | None  # None: unbounded above

    @property
    def kind(self) -> str:
        return {(True, True): "two-sided", (True, False): "lower", (False, True): "upper",
                (False, False): "none"}[(self.lower is not None, self.upper is not None)]


@dataclass(frozen=True)
class State:
    name: str
    symbol: sp.Symbol
    p: sp.Rational
    pieces: tuple[Piece, ...]
    L_bar: sp.Rational
    H_under: sp.Rational
    mapping: str = "umf"  # the mapping library's name (derive/mappings, docs/mappings.md)

    def piece_at(self, t: float) -> Piece:
        for piece in self.pieces:
            if piece.end is None or t <= float(piece.end):
                return piece
        return self.pieces[-1]


@dataclass(frozen=True)
class FuzzyLayout:
    centers: tuple[tuple[sp.Rational, ...], ...]  # m rows of length 2i+2
    spreads: tuple[sp.Rational, ...]  # m


@dataclass(frozen=True)
class Spec:
    file: str
    source_sha256: str
    name: str
    description: str
    horizon: sp.Rational
    reference: sp.Expr
    states: tuple[State, ...]
    lambda1: tuple[sp.Rational, ...]
    lambda2: tuple[sp.Rational, ...]
    sigma: tuple[sp.Rational, ...]
    gamma: tuple[sp.Rational, ...]
    a: tuple[sp.Rational, ...]
    epsilon: tuple[sp.Rational, ...]
    delta: tuple[sp.Rational, ...]
    r2: sp.Rational
    g_lower: sp.Rational
    theta0: tuple[sp.Rational, ...]
    fuzzy: tuple[FuzzyLayout, ...]
    plant_f: tuple[sp.Expr, ...]
    plant_g: tuple[sp.Expr, ...]
    x0: tuple[sp.Rational, ...]
    real: str
    safe_u: sp.Rational
    theta_min: sp.Rational
    analysis: dict[str, Any]  # r1, eta (Rationals), v (tuple per step)
    simulation: Simulation  # the `simulation` section (spec/simulation_section.py)
    plant_params: dict[str, sp.Rational] = field(default_factory=dict)  # nominal values of plant.params
    plant_f_params: tuple[sp.Expr, ...] = ()  # f, g with the parameters as symbols (plant_f/g: nominal)
    plant_g_params: tuple[sp.Expr, ...] = ()
    deployment: Deployment | None = None  # the `deployment` section (spec/deployment_section.py)
    runtime_params: bool = False  # codegen.runtime_params
    caller_signals: tuple[str, ...] = ()  # codegen.caller_signals: "reference" and/or state names
    templates: str | None = None  # codegen.templates as written: a folder relative to the spec file's

    def templates_dir(self) -> str | None:
        """codegen.templates resolved against the spec file's folder (what generate renders with)."""
        return None if self.templates is None else str(Path(self.file).parent / self.templates)
    mapping_params: dict[str, dict[str, tuple[sp.Rational, ...]]] = field(default_factory=dict)  # per state
    units: dict[str, str] = field(default_factory=dict)  # "t", "u", state names -> unit text (plots only)

    @property
    def n(self) -> int:
        return len(self.states)

    @property
    def p(self) -> sp.Rational:
        return max(s.p for s in self.states)

    def P(self, i: int) -> sp.Rational:
        """P_i = p - p_i + 2 for step i (0-based index)."""
        return self.p - self.states[i].p + 2

    def param_symbols(self) -> dict[str, sp.Symbol]:
        """The plant parameters' symbols as they appear in plant_f_params / plant_g_params."""
        return {name: sp.Symbol(name, real=True) for name in self.plant_params}

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(s.symbol for s in self.states)


def window(piece: Piece, horizon: float) -> list[tuple[float, float]]:
    """The part of the horizon on which a piece applies, as a closed interval to check.

    An open start (t > until of the previous piece) is entered 1e-9 (relative) later, so that a
    boundary like 1/(t - 5) that starts at infinity is checked everywhere it is finite.
    """
    a = 0.0 if piece.start is None else float(piece.start)
    if piece.start is not None:
        a += 1e-9 * max(1.0, abs(a))
    b = horizon if piece.end is None else min(horizon, float(piece.end))
    return [(a, b)] if b > a else []

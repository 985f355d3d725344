"""The program codegen receives: one frozen value with the law's blocks in evaluation order, every
symbol's role, and everything a backend prints besides (runtime parameters, the nominal plant).

The evaluation order is fixed once for both languages (``derive.ordering`` builds it from the
``Derivation``), so the C and the Python controllers compute the same operations in the same order.
A backend spells a symbol by its ``Role`` (a state is ``x[i]``, an estimate ``s->theta[i]`` in C),
never by its name; every other symbol is a temporary named as it is. ``program_of`` is the one
entry codegen calls: it derives the law and orders it; this module is all codegen imports of derive.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import sympy as sp

from hons_codegen.derive.inputs import CallerSignals
from hons_codegen.spec.model import FuzzyLayout, Spec

__all__ = ["Assign", "Block", "BoundCheck", "Branch", "CallerSignals", "Diagonal", "FuzzyCall", "ParamField",
           "Plant", "Program", "Role", "SignalCheck", "Stmt", "Sym", "constant_problems", "diagonal", "plant_of",
           "program_of"]


class Role(Enum):
    """What a symbol is to the generated code: where it is read from, or what a local holds."""

    TIME = "time"  # t
    STATE = "state"  # x_i, index: the 0-based state
    ESTIMATE = "estimate"  # Theta-hat_i, index: the 0-based step
    REFERENCE = "reference"  # y_d^(k) as the law computes it, index: k
    INPUT_REFERENCE = "input reference"  # y_d^(k) passed by the caller (generate --caller-signals), index: k
    INPUT_LOWER = "input lower"  # L_i passed by the caller, index: the state
    INPUT_UPPER = "input upper"  # H_i passed by the caller, index: the state
    PARAMETER = "parameter"  # a design parameter read at run time: field, index (None: a scalar field)
    LOWER_BOUND = "lower bound"  # the local L_i(t), index: the state
    UPPER_BOUND = "upper bound"  # the local H_i(t), index: the state
    PLANT_INPUT = "plant input"  # u in the plant rows
    PLANT_PARAMETER = "plant parameter"  # index: its place in the plant's parameter vector


@dataclass(frozen=True)
class Sym:
    """One symbol and its role."""

    symbol: sp.Symbol
    role: Role
    index: int | None = None
    field: str = ""  # Role.PARAMETER: the parameter record's field


@dataclass(frozen=True)
class Assign:
    target: sp.Symbol
    expr: sp.Expr
    comment: str = ""
    declare: bool = True  # False: the variable was declared before (assigned in a branch)
    output: str = ""  # diagnostic field to store it in, e.g. "xi[0]"


@dataclass(frozen=True)
class Diagonal:
    """A layout with centers (c0 + j h)(1, ..., 1), j = 0..m-1, and one spread: Omega's weights
    around the nearest center J follow w_{J+k+1} = w_{J+k} r q^k (docs/mathematics.md §8)."""

    c0: sp.Rational
    h: sp.Rational
    m: int
    dim: int
    inv2: sp.Rational  # 1 / spread^2
    curv: sp.Rational  # C = dim h^2 / spread^2, the exponent's curvature in k
    q: sp.Expr  # exp(-2 C)


@dataclass(frozen=True)
class FuzzyCall:
    target: sp.Symbol
    step: int
    inputs: tuple[sp.Expr, ...]
    comment: str
    diag: Diagonal | None = None  # the recurrence applies; then ``zsum`` is the sum of the inputs
    zsum: sp.Expr | None = None
    inverse: sp.Symbol | None = None  # with the recurrence: 1/||Omega||^2 too, a division beside the other


@dataclass(frozen=True)
class SignalCheck:
    """Caller-supplied signals (derive.inputs): fail with NAME_ERR_SIGNALS unless every value in
    ``finite`` is finite and a < b for every pair in ``less``."""

    finite: tuple[sp.Expr, ...]
    less: tuple[tuple[sp.Expr, sp.Expr], ...]
    state: int  # 1-based state the signals belong to, 0 for y_d alone
    comment: str


@dataclass(frozen=True)
class BoundCheck:
    """Fail with the constraint code unless lower < x < upper (either side may be absent)."""

    x: sp.Expr
    lower: sp.Symbol | None
    upper: sp.Symbol | None
    state: int  # 1-based


Stmt = Assign | FuzzyCall | BoundCheck | SignalCheck


@dataclass(frozen=True)
class Branch:
    """One piece of a piecewise-in-time mapping: runs when start < t <= end."""

    start: sp.Rational | None
    end: sp.Rational | None
    comment: str
    body: tuple[Stmt, ...]


@dataclass(frozen=True)
class Block:
    title: str
    body: tuple[Stmt, ...] = ()
    declares: tuple[sp.Symbol, ...] = ()  # declared (uninitialised) before the branches
    branches: tuple[Branch, ...] = ()
    after: tuple[Stmt, ...] = ()


def diagonal(layout: FuzzyLayout) -> Diagonal | None:
    """The recurrence's constants when ``layout`` has the default shape (centers on the diagonal,
    evenly spaced, one spread, at least two rules), else None: the generic evaluation."""
    rows, m = layout.centers, len(layout.centers)
    if m < 2 or len(set(layout.spreads)) != 1 or any(len(set(r)) != 1 for r in rows):
        return None
    c = [r[0] for r in rows]
    h = c[1] - c[0]
    if h == 0 or any(c[j] - c[j - 1] != h for j in range(2, m)):
        return None
    dim = len(rows[0])
    inv2 = 1 / (layout.spreads[0] ** 2)
    curv = dim * h * h * inv2
    return Diagonal(c[0], h, m, dim, inv2, curv, sp.exp(-2 * curv))


@dataclass(frozen=True)
class ParamField:
    """A field of the runtime parameter record (codegen.runtime_params) with the spec's default."""

    field: str
    meaning: str
    value: sp.Rational | tuple[sp.Rational, ...]  # a tuple for a per-step field

    @property
    def per_step(self) -> bool:
        return isinstance(self.value, tuple)


@dataclass(frozen=True)
class Plant:
    """The nominal plant (12) for the emitted simulations, printed from the spec again (not read
    back from the controller), so a simulation checks the constraints on its own."""

    rows: tuple[sp.Expr, ...]  # x_i' with the nominal parameter values in
    param_rows: tuple[sp.Expr, ...]  # the same with the plant parameters as symbols (drawn at run time)
    symbols: tuple[Sym, ...]  # the rows' states, t, u and plant parameters
    disturbance: sp.Expr  # deployment.disturbance (0 without one)
    reference: sp.Expr  # y_d(t)
    reference_derivatives: tuple[sp.Expr, ...]  # y_d^(k), k < n: what a caller passes
    breakpoints: tuple[float, ...]  # switching times inside the horizon
    columns: tuple[str, ...]  # the CSV columns of both simulations


@dataclass(frozen=True)
class Program:
    """Everything a backend prints of one spec's law (the spec model supplies the rest)."""

    blocks: tuple[Block, ...]
    symbols: tuple[Sym, ...]  # every symbol with a role; the others are temporaries
    caller: CallerSignals  # what the caller supplies (generate --caller-signals)
    params: tuple[ParamField, ...]  # the runtime parameter record with the spec's defaults
    r2_min: sp.Rational  # r_2 > r2_min, checked by NAME_check_params
    plant: Plant

    def role(self, role: Role) -> tuple[Sym, ...]:
        return tuple(s for s in self.symbols if s.role is role)

    def fuzzy_calls(self) -> tuple[FuzzyCall, ...]:
        return tuple(s for b in self.blocks for s in b.body if isinstance(s, FuzzyCall))


def program_of(spec: Spec, caller: CallerSignals | None = None) -> Program:
    """The law of ``spec`` derived and ordered (with ``codegen.runtime_params`` over parameter symbols)."""
    from hons_codegen.derive.derivation import derive
    from hons_codegen.derive.ordering import build

    return build(derive(spec, runtime_params=spec.runtime_params), caller)


def plant_of(spec: Spec) -> Plant:
    """The nominal plant of ``spec`` alone (the plant FMU prints it without a controller)."""
    from hons_codegen.derive.ordering import plant

    return plant(spec)


def constant_problems(spec: Spec) -> list[tuple[str, str]]:
    """(quantity, why) for each constant of the law that is no usable ``spec.real`` literal
    (``derive.literals``): what ``generate --real`` checks before anything is printed."""
    from hons_codegen.derive.literals import constant_problems as problems

    return problems(spec)

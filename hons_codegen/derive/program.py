"""From a derivation to a language-neutral program: blocks of named assignments, in order.

This is where common subexpressions are shared (sympy's cse, per block, with temporaries named
after the block) and where the evaluation order is fixed once for both languages, so the C and
the Python controllers compute the same operations in the same order.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from hons_codegen.derive.derivation import Derivation, Fuzzy, Quantity


@dataclass(frozen=True)
class Assign:
    target: sp.Symbol
    expr: sp.Expr
    comment: str = ""
    declare: bool = True  # False: the variable was declared before (assigned in a branch)
    output: str = ""  # diagnostic field to store it in, e.g. "xi[0]"


@dataclass(frozen=True)
class FuzzyCall:
    target: sp.Symbol
    step: int
    inputs: tuple[sp.Expr, ...]
    comment: str


@dataclass(frozen=True)
class BoundCheck:
    """Fail with the constraint code unless lower < x < upper (either side may be absent)."""

    x: sp.Expr
    lower: sp.Symbol | None
    upper: sp.Symbol | None
    state: int  # 1-based


Stmt = Assign | FuzzyCall | BoundCheck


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


@dataclass
class Program:
    blocks: list[Block] = field(default_factory=list)


def _cse(quantities: list[Quantity], prefix: str, declare: bool = True,
         outputs: dict[sp.Symbol, str] | None = None) -> list[Stmt]:
    outputs = outputs or {}
    exprs = [q.expr for q in quantities]
    names = (sp.Symbol(f"{prefix}{k}", real=True) for k in range(10**6))
    reps, reduced = sp.cse(exprs, symbols=names, order="canonical")
    out: list[Stmt] = [Assign(s, e, "") for s, e in reps]
    for q, e in zip(quantities, reduced, strict=False):
        out.append(Assign(q.symbol, e, f"{q.eq} {q.doc}", declare, outputs.get(q.symbol, "")))
    return out


def build(d: Derivation) -> Program:
    prog = Program()
    n = d.spec.n
    prog.blocks.append(Block("reference y_d and its derivatives up to order n-1 (Assumption 2)",
                             tuple(_cse(list(d.reference), "r_"))))
    for sb in d.states:
        i = sb.index
        outputs = {d.xi[i]: f"xi[{i}]"}
        if i == 0:
            outputs[d.alpha[0]] = "alpha[0]"
        if i == n - 1:
            outputs[d.mu_n] = "mu_n"
        title = f"{sb.name}: boundaries (13) and unified mapping (14)"
        single = len(sb.pieces) == 1
        branches = []
        for k, pb in enumerate(sb.pieces):
            lo = next((q.symbol for q in pb.bounds if q.symbol.name.startswith("L_")), None)
            hi = next((q.symbol for q in pb.bounds if q.symbol.name.startswith("H_")), None)
            stmts: list[Stmt] = []
            if pb.bounds:
                stmts += _cse(list(pb.bounds), f"b{i + 1}_{k}_" if not single else f"b{i + 1}_")
                stmts.append(BoundCheck(d.x[i], lo, hi, i + 1))
            stmts += [Assign(q.symbol, q.expr, f"{q.eq} {q.doc}", False, outputs.get(q.symbol, ""))
                      for q in pb.values]
            kind = pb.piece.kind
            desc = {"two-sided": "two-sided bounds", "lower": "lower bound only (limit H -> +oo of (14))",
                    "upper": "upper bound only (limit L -> -oo of (14))",
                    "none": "unconstrained: xi = x, mu = 1 (Remark 9, limit of (14))"}[kind]
            branches.append(Branch(pb.piece.start, pb.piece.end, desc, tuple(stmts)))
        prog.blocks.append(Block(title, declares=sb.outputs, branches=tuple(branches)))
    for sb in d.steps:
        i = sb.index
        stmts = []
        plain: list[Quantity] = []
        outputs = {d.e[i]: f"e[{i}]", d.theta_dot[i]: f"theta_dot[{i}]"}
        if i + 1 < n:
            outputs[d.alpha[i + 1]] = f"alpha[{i + 1}]"
        else:
            outputs[d.u] = "u"
        for item in sb.items:
            if isinstance(item, Fuzzy):
                stmts += _cse(plain, f"c{i + 1}_{len(stmts)}_", outputs=outputs) if plain else []
                plain = []
                stmts.append(FuzzyCall(item.symbol, item.step, item.inputs,
                                       "Lemma 2 (6): ||Omega||^2 of the fuzzy basis"))
            else:
                plain.append(item)
        stmts += _cse(plain, f"c{i + 1}_", outputs=outputs)
        prog.blocks.append(Block(sb.title, tuple(stmts)))
    return prog

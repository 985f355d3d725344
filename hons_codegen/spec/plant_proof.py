"""The plant's f and g proven to be the text as written, over the state box: a proof, not samples.

``spec.source_check`` compares the constant parts of every expression, ``spec.text_proof`` every
expression of t alone; f and g depend on the states. Here each of them is proven node by node over
the box the plant's conditions use (``state_box``: the hull over the horizon of the constraint set's
closure, as verify's ``plant.g-lower`` search draws it), with the same tolerance as ``text_proof``.

Why node by node is sound. Let T_v be the text as written of an ``ast`` node v and F_v the form
sympy built for it from its children's forms. If F_v ≡ op_v(F_children) at every node, then
F ≡ T at the root by induction. That holds without a proof where sympy only did exact algebra:

- +, −, ×, / and integer powers: sympy flattens with exact rational arithmetic and exact identities
  (collecting like terms, x·x⁻¹ = 1); it evaluates no transcendental constant numerically there;
- a call or a fractional power that sympy left as it was written (``sin(F_child)``): structurally
  the same function of the same (already proven) argument.

Everything else is a rewrite by one of sympy's eval rules, which may decide a sign or a zero
numerically at too low a precision (``atan(acos(tanh(16)))`` is 0, ``abs(...)`` dropped on a sign
it misjudged): at such a node the text as written of the whole subtree is proven against F_v
over the box of the k variables the subtree holds, innermost first (so the part reported is the
smallest that differs). Constant subtrees are already ``source_check``'s; a subtree whose form is
constant but whose text holds states is proven here like any other (its text is evaluated, not
trusted to be constant). The proof is ``text_proof``'s, in k variables: on a cell c ± r, both
readings as Taylor models (``spec.multiseries``; Arb's own series for k = 1), the coefficients of
order < N at the point c, those of order N at the whole cell (the multivariate Lagrange remainder:
they enclose ∂^α(T − F)(ξ)/α! for every ξ there); a cell that does not prove is split at its
widest side; a point where the two readings lie further apart than TOL refuses the field with
the point x. Order N falls with k (cost ~ C(N+k, k)²). A proven node differs from its form by at
most TOL, 4 units in the last place: what rounding that subexpression once in the real type does.

Not covered: where sympy's exact algebra is exact only on a smaller domain than the text's
(``sqrt(x1)*sqrt(x1)`` read as ``x1`` for x1 < 0), and the parameters at values other than
their nominal ones (the proof takes ``plant.params`` as written).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp
from flint import arb, arb_series, ctx, fmpq

from hons_codegen.budget import BudgetExceeded, checkpoint
from hons_codegen.spec.expressions import CONSTANTS, FUNCTIONS, _Builder, parse_number_literal
from hons_codegen.spec.intervals import Undefined, Unsupported, enclose
from hons_codegen.spec.model import Spec, window
from hons_codegen.spec.multiseries import MSeries
from hons_codegen.spec.text_proof import PREC, TOL
from hons_codegen.spec.text_series import Kink, NoSeries, coef, form_series, source_series

BAND = 10.0  # a one-sided state's box reaches this far inside its bound; an unbounded one is [-BAND, BAND]
ORDER = {1: 40, 2: 12, 3: 8, 4: 6}  # Taylor order by the number of variables; 5 past 4
MAX_CELLS = 2_000  # cells one node may take; past that it is refused as unproven
BOX_CELLS = 64  # time intervals each bound is enclosed on for the state box

Add = Callable[[tuple, str], None]
Box = list[tuple[float, float]]


# ---------------------------------------------------------------- the state box

def closure_point(lo: float, hi: float, u: float) -> float:
    """The point at fraction u in [0, 1] of the closure of lo < x < hi (a one-sided or unbounded
    state over the ``BAND``): verify's g-lower search samples the states so, the box is its hull."""
    if math.isfinite(lo) and math.isfinite(hi):
        return lo + u * (hi - lo)
    if math.isfinite(lo):
        return lo + BAND * u
    if math.isfinite(hi):
        return hi - BAND * u
    return -BAND + 2 * BAND * u


def state_box(spec: Spec, i: int) -> tuple[float, float]:
    """An outer enclosure of every closure_point(L_i(t), H_i(t), u) over the horizon: the bounds
    enclosed on ``BOX_CELLS`` time intervals of each piece's window."""
    lo, hi = math.inf, -math.inf
    horizon = float(spec.horizon)
    for piece in spec.states[i].pieces:
        for a, b in window(piece, horizon):
            edges = [a + (b - a) * j / BOX_CELLS for j in range(BOX_CELLS)] + [b]
            for s, e in zip(edges, edges[1:], strict=False):
                checkpoint()
                low = _range(piece.lower, s, e)
                up = _range(piece.upper, s, e)
                if low is None and up is None:
                    lo, hi = min(lo, -BAND), max(hi, BAND)
                elif up is None:
                    lo, hi = min(lo, low[0]), max(hi, low[1] + BAND)
                elif low is None:
                    lo, hi = min(lo, up[0] - BAND), max(hi, up[1])
                else:
                    lo, hi = min(lo, low[0]), max(hi, up[1])
    if not lo <= hi:
        return (-BAND, BAND)
    return lo, hi


def _range(bound: sp.Expr | None, a: float, b: float) -> tuple[float, float] | None:
    if bound is None:
        return None
    try:
        iv = enclose(bound, a, b)
    except (Undefined, Unsupported, ValueError, OverflowError, ZeroDivisionError):
        return (-math.inf, math.inf)
    return iv.lo, iv.hi


# ---------------------------------------------------------------- which nodes need a proof

def _form_of(node: ast.AST, built: dict[int, sp.Expr], names: dict[str, sp.Symbol]) -> sp.Expr | None:
    if id(node) in built:
        return built[id(node)]
    if isinstance(node, ast.Name):
        return names.get(node.id, CONSTANTS.get(node.id))
    if isinstance(node, ast.Constant):
        return parse_number_literal(node.value)
    if isinstance(node, ast.UnaryOp):
        inner = _form_of(node.operand, built, names)
        return None if inner is None else (-inner if isinstance(node.op, ast.USub) else inner)
    return None


def _rewritten(node: ast.AST, built: dict[int, sp.Expr], names: dict[str, sp.Symbol]) -> bool:
    """Whether sympy's form of ``node`` is other than its operation applied to its children's forms
    as written (then one of sympy's eval rules rewrote it, and only a proof may trust it)."""
    form = built.get(id(node))
    if form is None:
        return False
    if isinstance(node, ast.BinOp):
        if not isinstance(node.op, ast.Pow):
            return False  # exact algebra
        base, ex = _form_of(node.left, built, names), _form_of(node.right, built, names)
        if base is None or ex is None:
            return True
        if ex.is_Integer:
            return False
        return form != sp.Pow(base, ex, evaluate=False)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        args = [_form_of(a, built, names) for a in node.args]
        if any(a is None for a in args):
            return True
        func = FUNCTIONS[node.func.id][1]
        try:
            plain = func(*args, evaluate=False)  # type: ignore[operator]
            if form == plain:
                return False
            if len(args) == 1 and node.func.id in _PARITY:  # sympy took the sign out: f(-u) = ±f(u), exact
                flipped = func(-args[0], evaluate=False)  # type: ignore[operator]
                return form != (flipped if _PARITY[node.func.id] else -flipped)
        except TypeError:
            return True
        return True
    return False


# even (True) and odd (False) functions: sympy writes f(-u) as f(u) or -f(u), an exact identity
_PARITY = {"abs": True, "cos": True, "cosh": True, "sin": False, "tan": False, "atan": False, "asin": False,
           "sinh": False, "tanh": False}


def nodes_to_prove(tree: ast.AST, built: dict[int, sp.Expr], names: dict[str, sp.Symbol],
                   variables: set[str]) -> list[ast.AST]:
    """The rewritten nodes whose text holds a variable, innermost first."""
    out = []
    for node in reversed(list(ast.walk(tree))):
        if _rewritten(node, built, names) and _variables(node) & variables:
            out.append(node)
    return out


def _variables(node: ast.AST) -> set[str]:
    return {nd.id for nd in ast.walk(node) if isinstance(nd, ast.Name)}


# ---------------------------------------------------------------- the proof over a box

@dataclass(frozen=True)
class Outcome:
    status: str  # "proven", "violated", "inconclusive"
    point: tuple[float, ...] = ()
    reason: str = ""
    cells: int = 0


class _Node:
    """tol − |text − form| on cells of the box of ``names`` (parameters fixed at ``consts``)."""

    def __init__(self, node: ast.AST, form: sp.Expr, names: list[str], symbols: dict[str, sp.Symbol],
                 consts: dict[str, arb], real: str) -> None:
        self.node, self.form, self.names = node, form, names
        self.syms = [symbols[nm] for nm in names]
        self.psyms = {symbols[nm]: v for nm, v in consts.items() if nm in symbols}
        self.consts = consts
        self.rel, self.abs = TOL[real]

    def _env(self, make: Callable[[int, arb], object], const: Callable[[arb], object]):
        src = {nm: make(i, c) for i, (nm, c) in enumerate(self._c)}
        src.update({nm: const(v) for nm, v in self.consts.items()})
        frm = {s: src[nm] for s, nm in zip(self.syms, self.names, strict=True)}
        frm.update({s: const(v) for s, v in self.psyms.items()})
        return src, frm

    def readings(self, at: list[arb], n: int) -> tuple[object, object]:
        """Both readings' series of length n with each variable's constant term ``at``."""
        k = len(at)
        self._c = list(zip(self.names, at, strict=True))
        if n == 1 or k == 1:
            def make(i: int, c: arb):
                return arb_series([c, 1], prec=n) if n > 1 else arb_series([c], prec=1)
            src, frm = self._env(make, lambda v: arb_series([v], prec=n))
        else:
            src, frm = self._env(lambda i, c: MSeries.var(i, c, k, n), lambda v: MSeries.const(v, k, n))
        return source_series(self.node, None, n, src), form_series(self.form, None, None, n, frm)

    def point(self, x: list[float]) -> tuple[arb, arb]:
        old = ctx.prec
        ctx.prec = PREC
        try:
            s, f = self.readings([arb(v) for v in x], 1)
            return coef(s, 0), coef(f, 0)
        finally:
            ctx.prec = old

    def far_apart(self, x: list[float]) -> bool:
        s, f = self.point(x)
        return bool(abs(s - f) - (self.rel * abs(f) + self.abs) > 0)

    def proves(self, cell: Box) -> bool:
        c = [(arb(a) + arb(b)) / 2 for a, b in cell]
        r = [((arb(b) - arb(a)) / 2).upper() for a, b in cell]
        whole = [ci + arb(0, ri) for ci, ri in zip(c, r, strict=True)]
        orders = (ORDER.get(len(cell), 5), 1)
        for n in orders:
            try:
                bound, f_range = self._bound(c, whole, r, n)
            except NoSeries:  # a kink, a pole or a domain's edge: a shorter model, or a split
                continue
            if bound.is_finite() and bool(self.rel * _low_abs(f_range) + self.abs - bound > 0):
                return True
        return False

    def _bound(self, c: list[arb], whole: list[arb], r: list[arb], n: int) -> tuple[arb, arb]:
        sx, fx = self.readings(whole, n)
        if n == 1:
            return abs(coef(sx, 0) - coef(fx, 0)).upper(), coef(fx, 0)
        sc, fc = self.readings(c, n - 1)
        total = arb(0)
        for alpha, v in _diff_terms(sc, fc):
            total += abs(v) * _mono(r, alpha)
        for alpha, v in _diff_terms(sx, fx):
            if sum(alpha) == n - 1:
                total += abs(v) * _mono(r, alpha)
        if not total.is_finite():
            raise Kink("the model's bound is not finite")
        return total.upper(), coef(fx, 0)


def _terms(x: object) -> dict[tuple[int, ...], arb]:
    if isinstance(x, MSeries):
        return dict(x.terms())
    return {(j,): c for j, c in enumerate(x.coeffs())}  # type: ignore[attr-defined]


def _diff_terms(a: object, b: object):
    ta, tb = _terms(a), _terms(b)
    for alpha in set(ta) | set(tb):
        yield alpha, ta.get(alpha, arb(0)) - tb.get(alpha, arb(0))


def _mono(r: list[arb], alpha: tuple[int, ...]) -> arb:
    out = arb(1)
    for ri, e in zip(r, alpha, strict=True):
        if e:
            out *= ri ** e
    return out


def _low_abs(x: arb) -> arb:
    return arb(0) if 0 in x else abs(x).lower()


def prove_node(prover: _Node, box: Box) -> Outcome:
    """Branch-and-bound over the box: every cell proven, or a point found too far apart."""
    old = ctx.prec
    ctx.prec = PREC
    try:
        return _bnb(prover, box)
    finally:
        ctx.prec = old


def _bnb(prover: _Node, box: Box) -> Outcome:
    if not all(math.isfinite(a) and math.isfinite(b) for a, b in box):
        return Outcome("inconclusive", reason="the box of a state it uses is not finite")
    stack = [list(box)]
    cells = 0
    while stack:
        checkpoint()
        cell = stack.pop()
        cells += 1
        mid = [0.5 * (a + b) for a, b in cell]
        try:
            if prover.far_apart(mid):
                return Outcome("violated", tuple(mid), cells=cells)
        except NoSeries as exc:
            return Outcome("inconclusive", tuple(mid), f"a reading is undefined or not decidable there ({exc})",
                           cells)
        if prover.proves(cell):
            continue
        if cells >= MAX_CELLS:
            return Outcome("inconclusive", tuple(mid), f"the cell budget ({MAX_CELLS}) ran out", cells)
        j = max(range(len(cell)), key=lambda i: cell[i][1] - cell[i][0])
        a, b = cell[j]
        m = 0.5 * (a + b)
        if not a < m < b:
            return Outcome("inconclusive", tuple(mid), "cells at float resolution", cells)
        stack.append(cell[:j] + [(m, b)] + cell[j + 1:])
        stack.append(cell[:j] + [(a, m)] + cell[j + 1:])
    return Outcome("proven", cells=cells)


# ---------------------------------------------------------------- the loader's entry

def check_plant(spec: Spec, items: list[tuple[tuple, str]], symbols: dict[str, sp.Symbol], add: Add) -> None:
    """Prove each (path, text) of plant.f and plant.g; ``symbols`` maps t, the states and the
    parameters to the symbols their forms use. The first refusal ends the proof (the spec is refused)."""
    from hons_codegen.spec.yaml_source import field_name

    states = {st.name: i for i, st in enumerate(spec.states)}
    consts = {nm: arb(fmpq(int(v.p), int(v.q))) for nm, v in spec.plant_params.items()}
    boxes: dict[str, tuple[float, float]] = {}

    def box_of(name: str) -> tuple[float, float]:
        if name not in boxes:
            boxes[name] = (0.0, float(spec.horizon)) if name == "t" else state_box(spec, states[name])
        return boxes[name]

    for path, text in items:
        stripped = text.strip()
        tree = ast.parse(stripped, mode="eval").body
        builder = _Builder(symbols)
        builder.build(tree, 0)
        for node in nodes_to_prove(tree, builder.built, symbols, set(states) | {"t"}):
            names = sorted(_variables(node) & (set(states) | {"t"}), key=lambda nm: (nm != "t", states.get(nm, -1)))
            box = [box_of(nm) for nm in names]
            form = builder.built[id(node)]
            prover = _Node(node, form, names, symbols, {k: v for k, v in consts.items() if k in _variables(node)},
                           spec.real)
            part = ast.get_source_segment(stripped, node) or ast.unparse(node)
            try:
                if len(names) > 1 and _reduced(node, form, builder.built, symbols, set(states) | {"t"}, consts,
                                               box_of, spec.real):
                    continue
                res = prove_node(prover, box)
            except BudgetExceeded:
                raise BudgetExceeded(f"proving that sympy's reading of {field_name(path)} is the text as written "
                                     "over the state box") from None
            if res.status == "proven":
                continue
            where = ", ".join(f"{nm} in [{a:.6g}, {b:.6g}]" for nm, (a, b) in zip(names, box, strict=True))
            at = ", ".join(f"{nm} = {v!r}" for nm, v in zip(names, res.point, strict=True))
            if res.status == "violated":
                s, f = prover.point(list(res.point))
                add(path, f"sympy reads {_clip(part)} as {_clip(sp.sstr(form))}, which differs from the text as "
                          f"written at {at} (the box {where}): the text is {float(s.mid()):.17g} and sympy's "
                          f"reading {float(f.mid()):.17g} (they differ by {float(abs(s - f).mid()):.3g}, more than "
                          f"{spec.real}'s tolerance of 4 units in the last place); the part that differs is "
                          f"{_clip(part)}; the proofs would be about another expression, so write it another way")
            else:
                add(path, f"could not prove that sympy's reading of {_clip(part)} (as {_clip(sp.sstr(form))}) is "
                          f"the text as written over the box {where}: {res.reason}"
                          + (f", near {at}" if res.point else "") + "; write it more simply")
            return


def _reduced(node: ast.AST, form: sp.Expr, built: dict[int, sp.Expr], symbols: dict[str, sp.Symbol],
             variables: set[str], consts: dict[str, arb], box_of: Callable[[str], tuple[float, float]],
             real: str) -> bool:
    """Whether the node is proven in one variable (``spec.plant_reduce``); False: prove it in k."""
    from hons_codegen.spec.plant_reduce import U_NAME, U, reductions, u_range

    psyms = {symbols[nm]: v for nm, v in consts.items() if nm in symbols}
    for tau, g, form_w, xs in reductions(node, form, built, symbols, variables):
        rng = u_range(form_w, xs, [box_of(x.name) for x in xs], psyms)
        if rng is None:
            continue
        used = _variables(tau)
        prover = _Node(tau, g, [U_NAME], {**symbols, U_NAME: U}, {k: v for k, v in consts.items() if k in used}, real)
        if prove_node(prover, [rng]).status == "proven":
            return True
    return False


def _clip(text: str) -> str:
    return repr(text if len(text) <= 120 else text[:120] + "...")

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
  the same function of the same (already proven) argument; or f(−u) written ±f(u) for an even or
  odd f (sympy takes the sign out structurally).

Everything else is a rewrite by one of sympy's eval rules, which may decide a sign or a zero
numerically at too low a precision (``atan(acos(tanh(16)))`` is 0, ``abs(...)`` dropped on a sign
it misjudged): at such a node the text as written of the whole subtree is proven against F_v
over the box of the k variables the subtree holds, innermost first (so the part reported is the
smallest that differs). Constant subtrees are already ``source_check``'s; a subtree whose form is
constant but whose text holds states or parameters is proven here like any other (its text is
evaluated, not trusted to be constant). The proof is in one variable where the rewrite is a
function of one linear inner part (``spec.plant_reduce``), else ``text_proof``'s in k variables
(``spec.plant_cells``). A proven node differs from its form by at most TOL, 4 units in the last
place: what rounding that subexpression once in the real type does. A node found to differ is
judged again as the whole field (a part scaled far below the field's tolerance is no difference
of the field); the field is refused where the whole differs, or where its proof cannot finish.

Not covered: where sympy's exact algebra is exact only on a smaller domain than the text's
(``sqrt(x1)*sqrt(x1)`` read as ``x1`` for x1 < 0), and the parameters at values other than
their nominal ones (the proof takes ``plant.params`` as written).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable

import sympy as sp
from flint import arb, fmpq

from hons_codegen.budget import BudgetExceeded, checkpoint
from hons_codegen.spec import plant_cells
from hons_codegen.spec.enclosures import ArbPrecision, compile_raising
from hons_codegen.spec.expressions import CONSTANTS, FUNCTIONS, T, _Builder, parse_number_literal
from hons_codegen.spec.interval_arithmetic import Iv
from hons_codegen.spec.intervals import Undefined, Unsupported
from hons_codegen.spec.model import Spec, window
from hons_codegen.spec.plant_cells import Outcome, _Node

BAND = 10.0  # a one-sided state's box reaches this far inside its bound; an unbounded one is [-BAND, BAND]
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
    enclosed on ``BOX_CELLS`` time intervals of each piece's window (each bound compiled once)."""
    lo, hi = math.inf, -math.inf
    horizon = float(spec.horizon)
    for piece in spec.states[i].pieces:
        lower, upper = _ranges(piece.lower), _ranges(piece.upper)
        for a, b in window(piece, horizon):
            edges = [a + (b - a) * j / BOX_CELLS for j in range(BOX_CELLS)] + [b]
            for s, e in zip(edges, edges[1:], strict=False):
                checkpoint()
                low = lower(s, e)
                up = upper(s, e)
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


def _ranges(bound: sp.Expr | None) -> Callable[[float, float], tuple[float, float] | None]:
    """(a, b) -> the bound's enclosure over [a, b] (None: no bound; the whole line where undefined)."""
    if bound is None:
        return lambda a, b: None
    try:
        with ArbPrecision():
            fn = compile_raising(bound, T)
    except (Undefined, Unsupported, ValueError, OverflowError, ZeroDivisionError):
        return lambda a, b: (-math.inf, math.inf)

    def rng(a: float, b: float) -> tuple[float, float]:
        try:
            with ArbPrecision():
                iv = fn(Iv(a, b))
        except (Undefined, Unsupported, ValueError, OverflowError, ZeroDivisionError):
            return (-math.inf, math.inf)
        return iv.lo, iv.hi
    return rng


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
            if node.func.id == "oddpow" and args[1].is_Integer:  # an odd integer power: x**r, exact algebra
                return form != args[0] ** args[1]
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


# ---------------------------------------------------------------- the loader's entry

def plant_constants(spec: Spec) -> dict[str, arb]:
    """plant.params as exact Arb balls, at their values as written."""
    return {nm: arb(fmpq(int(v.p), int(v.q))) for nm, v in spec.plant_params.items()}


def box_function(spec: Spec) -> Callable[[str], tuple[float, float]]:
    """name -> its box: t over the horizon, a state its ``state_box`` (each computed once)."""
    states = {st.name: i for i, st in enumerate(spec.states)}
    boxes: dict[str, tuple[float, float]] = {}

    def box_of(name: str) -> tuple[float, float]:
        if name not in boxes:
            boxes[name] = (0.0, float(spec.horizon)) if name == "t" else state_box(spec, states[name])
        return boxes[name]
    return box_of


def check_plant(spec: Spec, items: list[tuple[tuple, str]], symbols: dict[str, sp.Symbol], add: Add) -> None:
    """Prove each (path, text) of plant.f and plant.g; ``symbols`` maps t, the states and the
    parameters to the symbols their forms use. The first refusal ends the proof (the spec is refused)."""
    from hons_codegen.spec.yaml_source import field_name

    variables = {st.name for st in spec.states} | {"t"}
    consts = plant_constants(spec)
    box_of = box_function(spec)
    for path, text in items:
        stripped = text.strip()
        tree = ast.parse(stripped, mode="eval").body
        builder = _Builder(symbols)
        builder.build(tree, 0)
        proof = _Proof(builder.built, symbols, variables, consts, box_of, spec.real)
        for node in nodes_to_prove(tree, builder.built, symbols, variables | set(consts)):  # params hide constants too
            subject = node
            try:
                res, prover, names = proof(node)
                if res.status == "violated" and node is not tree:  # within tolerance as a whole field?
                    whole, whole_prover, whole_names = proof(tree)
                    if whole.status == "proven":
                        break
                    if whole.status == "violated":
                        res, prover, names, subject = whole, whole_prover, whole_names, tree
            except BudgetExceeded:
                raise BudgetExceeded(f"proving that sympy's reading of {field_name(path)} is the text as written "
                                     "over the state box") from None
            if res.status != "proven":
                add(path, _message(res, prover, names, [box_of(nm) for nm in names], _seg(stripped, subject),
                                   prover.form, (_seg(stripped, node), builder.built[id(node)]), spec.real))
                return


def _seg(text: str, node: ast.AST) -> str:
    return ast.get_source_segment(text, node) or ast.unparse(node)


class _Proof:
    """One node's proof: in one variable where ``spec.plant_reduce`` finds one, else in its k."""

    def __init__(self, built: dict[int, sp.Expr], symbols: dict[str, sp.Symbol], variables: set[str],
                 consts: dict[str, arb], box_of: Callable[[str], tuple[float, float]], real: str) -> None:
        self.built, self.symbols, self.variables = built, symbols, variables
        self.consts, self.box_of, self.real = consts, box_of, real

    def __call__(self, node: ast.AST) -> tuple[Outcome, _Node, list[str]]:
        order = {"t": -1, **{nm: i for i, nm in enumerate(self.symbols)}}
        names = sorted(_variables(node) & self.variables, key=lambda nm: order.get(nm, 0))
        form = self.built[id(node)] if id(node) in self.built else _form_of(node, self.built, self.symbols)
        used = _variables(node)
        prover = _Node(node, form, names, self.symbols, {k: v for k, v in self.consts.items() if k in used},
                       self.real)
        try:
            if len(names) > 1 and self._reduced(node, form):
                return Outcome("proven"), prover, names
        except (BudgetExceeded, KeyboardInterrupt):
            raise
        except Exception:  # noqa: BLE001 - sympy's algebra on an odd form: no reduction, the proof in k decides
            pass
        try:
            return plant_cells.prove_node(prover, [self.box_of(nm) for nm in names]), prover, names
        except (OverflowError, ZeroDivisionError, ValueError, ArithmeticError) as exc:  # flint on extreme operands
            return Outcome("inconclusive", reason=f"an operation overflowed ({exc})"), prover, names

    def _reduced(self, node: ast.AST, form: sp.Expr) -> bool:
        from hons_codegen.spec.plant_reduce import U_NAME, U, reductions, u_range

        psyms = {self.symbols[nm]: v for nm, v in self.consts.items() if nm in self.symbols}
        for tau, g, lin, xs, h in reductions(node, form, self.built, self.symbols, self.variables):
            rng = u_range(lin, xs, [self.box_of(x.name) for x in xs], psyms)
            if rng is None:
                continue
            used = _variables(tau)
            prover = _Node(tau, g, [U_NAME], {**self.symbols, U_NAME: U},
                           {k: v for k, v in self.consts.items() if k in used}, self.real,
                           None if h is None else (U_NAME, h))
            if plant_cells.prove_node(prover, [rng]).status == "proven":
                return True
        return False


def _message(res: Outcome, prover: _Node, names: list[str], box: list[tuple[float, float]], subject: str,
             form: sp.Expr, part: tuple[str, sp.Expr], real: str) -> str:
    """What differs (``subject``, the part or the whole field, and its form), where, and the part."""
    where = ", ".join(f"{nm} in [{a:.6g}, {b:.6g}]" for nm, (a, b) in zip(names, box, strict=True))
    at = ", ".join(f"{nm} = {v!r}" for nm, v in zip(names, res.point, strict=True))
    place = f"at {at} (the box {where})" if names else "for the parameters as written (it holds no state and no t)"
    if res.status == "violated":
        s, f = prover.point(list(res.point))
        return (f"sympy reads {_clip(subject)} as {_clip(sp.sstr(form))}, which differs from the text as written "
                f"{place}: the text is {float(s.mid()):.17g} and sympy's reading {float(f.mid()):.17g} "
                f"(they differ by {float(abs(s - f).mid()):.3g}, more than {real}'s tolerance of 4 units in the last "
                f"place); the part that differs is {_clip(part[0])}, which sympy reads as {_clip(sp.sstr(part[1]))}; "
                "the proofs would be about another expression, so write it another way")
    return (f"could not prove that sympy's reading of {_clip(subject)} (as {_clip(sp.sstr(form))}) is the text as "
            f"written {'over the box ' + where if names else place}: {res.reason}"
            + (f", near {at}" if res.point else "")
            + f" (the part sympy rewrote: {_clip(part[0])}, as {_clip(sp.sstr(part[1]))}); write that part as sympy "
            "reads it, if that is what is meant, or more simply")


def _clip(text: str) -> str:
    return repr(text if len(text) <= 120 else text[:120] + "...")

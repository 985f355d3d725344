"""Ordering a derivation into the ``Program``: blocks of named assignments, in order, with roles.

This is where common subexpressions are shared (sympy's cse, per block, with temporaries named
after the block) and where the evaluation order is fixed once for both languages. What depends on
t alone (y_d and its derivatives, the boundaries of single-piece states) is one block computed
first, with its subexpressions shared across states; a fuzzy basis of the default shape (§8 of
docs/mathematics.md) is marked for the two-exponential recurrence (``Diagonal``). Every symbol's
role is taken from where the derivation made it, never from its name.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from hons_codegen.derive.derivation import Derivation, Fuzzy, Quantity
from hons_codegen.derive.inputs import CallerSignals, lower_in, upper_in, yd_in
from hons_codegen.derive.names import family
from hons_codegen.derive.params import MEANING, default_values, r2_min
from hons_codegen.derive.plant import U, breakpoints, columns, plant_rows
from hons_codegen.derive.program import (
    Assign,
    Block,
    BoundCheck,
    Branch,
    FuzzyCall,
    ParamField,
    Plant,
    Program,
    Role,
    SignalCheck,
    Stmt,
    Sym,
    diagonal,
)
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec

# The families (derive.names.family: digits as <k>) of every temporary the ordering makes: CSE's, the
# shared reciprocals, the recurrence's running sums. The name check reserves all of them without
# ordering a program (derive.names); ``_temp`` refuses a name of any other family, so the list is complete.
TEMPORARIES = frozenset({
    "tm_<k>",  # the time-only block's CSE
    "b<k>_<k>", "b<k>_<k>_<k>",  # the bounds' CSE, a single piece / piece k
    "inv<k>_<k>", "inv<k>_<k>_<k>",  # the shared reciprocals of the mapping
    "c<k>_<k>", "c<k>_<k>_<k>",  # the steps' CSE
    "sx_<k>", "sy_<k>", "zsum_<k>", "inv_omega<k>_<k>",  # the fuzzy recurrence's sums and 1/||Omega||^2
})


def _temp(name: str, positive: bool = False) -> sp.Symbol:
    if family(name) not in TEMPORARIES:
        raise AssertionError(f"temporary {name!r} is of no family in ordering.TEMPORARIES")
    return sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)


def _cse(quantities: list[Quantity], prefix: str, declare: bool = True,
         outputs: dict[sp.Symbol, str] | None = None) -> list[Stmt]:
    outputs = outputs or {}
    exprs = [q.expr for q in quantities]
    names = (_temp(f"{prefix}{k}") for k in range(10**6))
    reps, reduced = sp.cse(exprs, symbols=names, order="canonical")
    out: list[Stmt] = [Assign(s, e, "") for s, e in reps]
    for q, e in zip(quantities, reduced, strict=False):
        out.append(Assign(q.symbol, e, f"{q.eq} {q.doc}", declare, outputs.get(q.symbol, "")))
    return out


def _time_block(d: Derivation, caller: CallerSignals) -> tuple[Block, set[int]]:
    """y_d, its derivatives and the boundaries of every single-piece state: one CSE, so a term like
    sin(t) or 2^(-0.3 t) that several of them share is computed once per call. Caller-supplied
    signals are read from the inputs instead, and checked finite."""
    quantities = list(d.reference)
    if caller.reference:
        quantities = [dataclasses.replace(q, expr=yd_in(k), doc=q.doc + ", from the caller")
                      for k, q in enumerate(quantities)]
    hoisted = set()
    for sb in d.states:
        if len(sb.pieces) == 1 and not caller.states(sb.index):
            quantities += list(sb.pieces[0].bounds)
            hoisted.add(sb.index)
    quantities = [dataclasses.replace(q, expr=e) for q, e in zip(quantities, _angle_sums([q.expr for q in quantities]),
                                                                 strict=True)]
    body = _cse(quantities, "tm_")
    if caller.reference:
        body.append(SignalCheck(tuple(q.symbol for q in d.reference), (), 0, "the caller's y_d^(k) are finite"))
    return Block("time-only terms, once per call: y_d and derivatives (Assumption 2), single-piece bounds (13)",
                 tuple(body)), hoisted


def _caller_piece(d: Derivation, i: int, pb, caller: CallerSignals, lo, hi) -> list[Stmt]:
    """The bounds of a state on one piece from the caller (checked finite and ordered), and for x_1
    the check L_1 < y_d < H_1 that the spec loader proves for expressions (36)."""
    out: list[Stmt] = []
    if caller.states(i) and pb.bounds:
        src = {pb.lower: lower_in(i), pb.upper: upper_in(i)}
        out += [Assign(q.symbol, src[q.symbol], f"{q.eq} {q.doc}, from the caller") for q in pb.bounds]
        both = ((lo, hi),) if lo is not None and hi is not None else ()
        out.append(SignalCheck(tuple(q.symbol for q in pb.bounds), both, i + 1,
                               f"the caller's bounds of x_{i + 1} are finite and L_{i + 1} < H_{i + 1}"))
    if i == 0 and (caller.reference or caller.states(0)) and pb.bounds:
        yd = d.reference[0].symbol
        pairs = tuple(p for p in ((lo, yd), (yd, hi)) if None not in p)
        out.append(SignalCheck((), pairs, 1, "y_d strictly inside x_1's bounds (36), as the spec loader proves "
                               "for expressions"))
    return out


def _reciprocals(exprs: list[sp.Expr], prefix: str) -> tuple[list[Stmt], list[sp.Expr]]:
    """Each denominator base (up to a numeric factor) divided once: xi_n and mu_n (14), (33) share
    1/(x - L) and 1/(H - x), so the mapping costs one division per side instead of one per term."""
    bases: dict[sp.Expr, sp.Symbol] = {}
    rules: dict[sp.Expr, sp.Expr] = {}
    for e in exprs:
        for pw in sorted(e.atoms(sp.Pow), key=sp.default_sort_key):
            if not (pw.exp.is_Integer and pw.exp < 0 and pw.base.free_symbols):
                continue
            c, prim = pw.base.as_content_primitive()
            if prim not in bases:
                bases[prim] = _temp(f"{prefix}{len(bases)}")
            rules[pw] = c ** pw.exp * bases[prim] ** (-pw.exp)
    if len(bases) == len(rules):
        return [], exprs  # nothing is shared: plain divisions print as they are
    out: list[Stmt] = [Assign(sym, 1 / prim, "") for prim, sym in bases.items()]
    return out, [e.xreplace(rules) for e in exprs]


def _angle_sums(exprs: list[sp.Expr]) -> list[sp.Expr]:
    """sin(a t + b) -> sin(a t) cos b + cos(a t) sin b (and cos alike) where another sine or cosine of
    a t + b' occurs too: the shifted ones then share one sin/cos pair (one sincos call) with the rest."""
    trig = {f for e in exprs for f in e.atoms(sp.sin, sp.cos)}
    groups: dict[sp.Expr, set[sp.Expr]] = {}
    for f in trig:
        b, at = f.args[0].as_independent(T, as_Add=True)
        if at != 0 and b.is_number:
            groups.setdefault(at, set()).add(b)
    rules = {}
    for f in trig:
        b, at = f.args[0].as_independent(T, as_Add=True)
        if at != 0 and b.is_number and b != 0 and len(groups.get(at, ())) > 1:
            s_, c_ = sp.sin(at), sp.cos(at)
            rules[f] = s_ * sp.cos(b) + c_ * sp.sin(b) if f.func is sp.sin else c_ * sp.cos(b) - s_ * sp.sin(b)
    return [e.xreplace(rules) if rules else e for e in exprs]


def _fuzzy(item: Fuzzy, d: Derivation, sums: dict[str, sp.Expr], stmts: list[Stmt]) -> FuzzyCall:
    """The fuzzy call of step i; with the recurrence, the input sum from running prefix sums."""
    comment = "Lemma 2 (6): ||Omega||^2 of the fuzzy basis"
    diag = diagonal(item.layout)
    if diag is None:
        return FuzzyCall(item.symbol, item.step, item.inputs, comment)
    k = item.step + 1
    for key, new in (("x", d.x[item.step]), ("y", d.reference[item.step].symbol)):
        if k == 1:
            sums[key] = new
        else:
            prev = sums.get(key)
            if prev is None or item.step != sums.get(f"{key}_step"):  # the last step did not keep it
                prev = sp.Add(*(d.x[:item.step] if key == "x" else [q.symbol for q in d.reference[:item.step]]))
            sym = _temp(f"s{key}_{k}")
            stmts.append(Assign(sym, sp.Add(prev, new, evaluate=False), ""))
            sums[key] = sym
        sums[f"{key}_step"] = item.step + 1
    zsum = _temp(f"zsum_{k}")
    stmts.append(Assign(zsum, sums["x"] + d.xi[item.step] + sums["y"] + d.theta[item.step],
                        f"sum of Z_{k}, all the recurrence needs (docs/mathematics.md §8)"))
    return FuzzyCall(item.symbol, item.step, item.inputs, comment + " (default layout: recurrence)", diag, zsum,
                     _temp(f"inv_omega2_{k}", positive=True))


def build(d: Derivation, caller: CallerSignals | None = None) -> Program:
    """The frozen program of ``d``: its blocks, every symbol's role, the parameter record, the plant."""
    caller = caller or CallerSignals()
    params = tuple(ParamField(f, MEANING[f], v) for f, v in default_values(d.spec).items())
    return Program(ordered(d, caller), _roles(d), caller, params, r2_min(d.spec), plant(d.spec))


def ordered(d: Derivation, caller: CallerSignals | None = None) -> tuple[Block, ...]:
    """The law's blocks in evaluation order (what ``derive.names`` reads the generator's names from)."""
    blocks: list[Block] = []
    n = d.spec.n
    caller = caller or CallerSignals()
    time_block, hoisted = _time_block(d, caller)
    blocks.append(time_block)
    for sb in d.states:
        i = sb.index
        outputs = {d.xi[i]: f"xi[{i}]"}
        if i == 0:
            outputs[d.alpha[0]] = "alpha[0]"
        if i == n - 1:
            outputs[d.mu_n] = "mu_n"
        bound = sb.pieces[0].pmap.bound
        eq = "(14)" if bound is None else bound.mapping.eq
        title = (f"{sb.name}: boundaries (13) and unified mapping (14)" if bound is None or bound.name == "umf"
                 else f"{sb.name}: boundaries (13) and mapping {eq} ({bound.mapping.title})")
        single = len(sb.pieces) == 1
        branches = []
        for k, pb in enumerate(sb.pieces):
            lo, hi = pb.lower, pb.upper
            stmts: list[Stmt] = []
            if pb.bounds:
                if i not in hoisted and not caller.states(i):
                    stmts += _cse(list(pb.bounds), f"b{i + 1}_{k}_" if not single else f"b{i + 1}_")
                stmts += _caller_piece(d, i, pb, caller, lo, hi)
                stmts.append(BoundCheck(d.x[i], lo, hi, i + 1))
            recips, values = _reciprocals([q.expr for q in pb.values], f"inv{i + 1}_" if single else f"inv{i + 1}_{k}_")
            stmts += recips + [Assign(q.symbol, e, f"{q.eq} {q.doc}", False, outputs.get(q.symbol, ""))
                               for q, e in zip(pb.values, values, strict=True)]
            kind = pb.piece.kind
            desc = {"two-sided": "two-sided bounds", "lower": f"lower bound only (limit H -> +oo of {eq})",
                    "upper": f"upper bound only (limit L -> -oo of {eq})",
                    "none": f"unconstrained: xi = x, mu = 1 (Remark 9, limit of {eq})"}[kind]
            branches.append(Branch(pb.piece.start, pb.piece.end, desc, tuple(stmts)))
        blocks.append(Block(title, declares=sb.outputs, branches=tuple(branches)))
    sums: dict[str, sp.Expr] = {}  # running sums of x_1..x_i and y_d..y_d^(i-1) (the recurrence's input sums)
    for sb in d.steps:
        i = sb.index
        stmts = []
        plain: list[Quantity] = []
        outputs = {d.e[i]: f"e[{i}]", d.theta_dot[i]: f"theta_dot[{i}]"}
        if i + 1 < n:
            outputs[d.alpha[i + 1]] = f"alpha[{i + 1}]"
        else:
            outputs[d.u] = "u"
        inverse: dict[sp.Expr, sp.Symbol] = {}  # 1/omega2_i, where the fuzzy call returns it
        for item in sb.items:
            if isinstance(item, Fuzzy):
                stmts += _cse(plain, f"c{i + 1}_{len(stmts)}_", outputs=outputs) if plain else []
                plain = []
                stmts.append(_fuzzy(item, d, sums, stmts))
                if stmts[-1].inverse is not None:
                    inverse[1 / item.symbol] = stmts[-1].inverse
            else:
                plain.append(dataclasses.replace(item, expr=item.expr.xreplace(inverse)) if inverse else item)
        stmts += _cse(plain, f"c{i + 1}_", outputs=outputs)
        blocks.append(Block(sb.title, tuple(stmts)))
    return tuple(blocks)


def _roles(d: Derivation) -> tuple[Sym, ...]:
    """Every symbol the backends read from outside the law or must know the meaning of."""
    n = d.spec.n
    out = [Sym(d.t, Role.TIME)]
    out += [Sym(s, Role.STATE, i) for i, s in enumerate(d.x)]
    out += [Sym(s, Role.ESTIMATE, i) for i, s in enumerate(d.theta)]
    out += [Sym(q.symbol, Role.REFERENCE, k) for k, q in enumerate(d.reference)]
    for k in range(n):  # what a caller may supply (generate --caller-signals), read only where it does
        out += [Sym(yd_in(k), Role.INPUT_REFERENCE, k), Sym(lower_in(k), Role.INPUT_LOWER, k),
                Sym(upper_in(k), Role.INPUT_UPPER, k)]
    out += [Sym(slot.symbol, Role.PARAMETER, slot.index, slot.field) for slot in d.params]
    seen = set()
    for sb in d.states:
        for pb in sb.pieces:
            for sym, role in ((pb.lower, Role.LOWER_BOUND), (pb.upper, Role.UPPER_BOUND)):
                if sym is not None and sym not in seen:
                    seen.add(sym)
                    out.append(Sym(sym, role, sb.index))
    return tuple(out)


def plant(spec: Spec) -> Plant:
    """The nominal plant rows (12), its symbols' roles and what the emitted simulations print beside."""
    syms = ([Sym(st.symbol, Role.STATE, i) for i, st in enumerate(spec.states)] + [Sym(T, Role.TIME)]
            + [Sym(U, Role.PLANT_INPUT)]
            + [Sym(s, Role.PLANT_PARAMETER, k) for k, s in enumerate(spec.param_symbols().values())])
    dist = spec.deployment.disturbance if spec.deployment is not None else sp.Integer(0)
    return Plant(tuple(plant_rows(spec)), tuple(plant_rows(spec, with_params=True)), tuple(syms),
                 sp.sympify(dist), spec.reference, tuple(sp.diff(spec.reference, T, k) for k in range(spec.n)),
                 tuple(breakpoints(spec, spec.simulation.horizon)), tuple(columns(spec)))

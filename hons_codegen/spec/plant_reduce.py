"""A node of several states proven in one variable, where sympy's rewrite is a function of one inner part.

sympy's rewrites of a call usually act on its argument as a whole: ``log(exp(x1*x2))`` is ``x1*x2``,
``sqrt(exp(x1 + x2))`` is ``exp(x1/2 + x2/2)``, ``sin(atan(x1*x2))`` is ``x1*x2/sqrt(x1**2*x2**2 + 1)``.
If an inner node w holds every occurrence of the states in the node v, the text as written is
T_v = τ(T_w) with τ the text above w (w replaced by a variable W), and T_w is F_w (exact algebra or
proven below). Let L be a part of F_w holding all its states with F_w = H(L) (L = F_w, H(U) = U
first; else ``exp(x1 + x2)`` is H(x1 + x2) with H = exp; checked structurally), and G an expression
of U alone with F_v = G(L). Then T_v ≡ F_v on the box as soon as τ(H(U)) ≡ G(U) for every U in an
enclosure of L over the box: a proof in one variable (order 40, Arb series), far cheaper than one
in k. G comes from writing one state x_j, in which L is linear with a coefficient a free of x_j, as
x_j = (U − rest)/a: exact algebra (valid where a ≠ 0, and by continuity on the whole box, since G
then does not depend on the other states). The
reduction only proves; a difference it finds is located by the proof in the k states themselves.
"""

from __future__ import annotations

import ast
import copy

import sympy as sp
from flint import arb, arb_series, ctx

from hons_codegen.spec.text_series import NoSeries, coef, form_series

U_NAME = "<U>"  # not an identifier, so no state or parameter can be named so
U = sp.Dummy("U", real=True)
SPLITS = 4  # the box is enclosed on SPLITS^k sub-boxes (k <= 3), so U's range is not much widened


def _chain(v: ast.AST, occurrences: list[ast.AST]) -> list[ast.AST]:
    """The nodes below v (v excluded) that hold every one of ``occurrences``, deepest first."""
    out = []
    node = v
    while True:
        nxt = None
        for child in ast.iter_child_nodes(node):
            inside = {id(n) for n in ast.walk(child)}
            if all(id(o) in inside for o in occurrences):
                nxt = child
                break
        if nxt is None:
            break
        out.append(nxt)
        node = nxt
    return out[::-1]


def replaced(v: ast.AST, w: ast.AST) -> ast.AST:
    """v with the node w replaced by the variable U (v itself is not changed)."""
    if v is w:
        return ast.Name(id=U_NAME, ctx=ast.Load())
    new = copy.copy(v)
    for field, value in ast.iter_fields(v):
        if isinstance(value, ast.AST):
            setattr(new, field, replaced(value, w))
        elif isinstance(value, list):
            setattr(new, field, [replaced(x, w) if isinstance(x, ast.AST) else x for x in value])
    return new


def _solved(form_v: sp.Expr, lin: sp.Expr, xs: list[sp.Symbol]) -> sp.Expr | None:
    """G with form_v = G(lin), by writing one state lin is linear in as x_j = (U − rest)/a, or None."""
    for x in xs:
        if x not in lin.free_symbols:
            continue
        a = sp.diff(lin, x)
        if a == 0 or x in a.free_symbols:
            continue
        rest = lin.subs(x, 0)
        if sp.expand(a * x + rest - lin) != 0:
            continue
        g = form_v.subs(x, (U - rest) / a)
        if not (g.free_symbols & set(xs)) and not g.has(sp.nan, sp.zoo):
            return g
    return None


def as_function_of(form_v: sp.Expr, form_w: sp.Expr, xs: list[sp.Symbol]) -> tuple[sp.Expr, sp.Expr, sp.Expr] | None:
    """(G, L, H) with form_v = G(L) and form_w = H(L) for a part L of form_w holding all its states
    (form_w itself first, H = U; else a part such as x1 + x2 in exp(x1 + x2)), or None. form_w = H(L)
    is checked structurally: H with L put back for U is form_w as built."""
    held = form_w.free_symbols & set(xs)
    for lin in sp.preorder_traversal(form_w):
        if not isinstance(lin, sp.Expr) or not held <= lin.free_symbols:
            continue
        h = U if lin is form_w else form_w.xreplace({lin: U})
        if h.free_symbols & set(xs) or h.xreplace({U: lin}) != form_w:
            continue
        g = _solved(form_v, lin, xs)
        if g is not None:
            return g, lin, h
    return None


def u_range(form_w: sp.Expr, xs: list[sp.Symbol], box: list[tuple[float, float]],
            params: dict[sp.Symbol, arb]) -> tuple[float, float] | None:
    """An outer enclosure of form_w over the box (the hull over sub-boxes), or None if unbounded."""
    import itertools

    k = len(xs)
    splits = SPLITS if k <= 3 else 1
    lo, hi = arb("inf"), -arb("inf")
    old = ctx.prec
    ctx.prec = 128
    try:
        for idx in itertools.product(range(splits), repeat=k):
            env = {s: arb_series([arb(v)], prec=1) for s, v in params.items()}
            for x, (a, b), j in zip(xs, box, idx, strict=True):
                w = (b - a) / splits
                c0, c1 = arb(a + j * w), arb(b if j == splits - 1 else a + (j + 1) * w)
                env[x] = arb_series([(c0 + c1) / 2 + arb(0, ((c1 - c0) / 2).upper())], prec=1)
            try:
                r = coef(form_series(form_w, None, None, 1, env), 0)
            except NoSeries:
                return None
            if not r.is_finite():
                return None
            lo, hi = min(lo, r.lower()), max(hi, r.upper())
    finally:
        ctx.prec = old
    return float(lo.lower().mid()), float(hi.upper().mid())


def reductions(v: ast.AST, form_v: sp.Expr, built: dict[int, sp.Expr], names: dict[str, sp.Symbol],
               states: set[str]):
    """Each (text τ of W, form G of U, L, the states, H) that reduces v to one variable U = L(x), deepest
    w first: the text above w is τ, w's form is H(L) (None: L itself)."""
    from hons_codegen.spec.plant_proof import _form_of

    occ = [nd for nd in ast.walk(v) if isinstance(nd, ast.Name) and nd.id in states]
    xs = [names[nm] for nm in sorted({o.id for o in occ})]  # type: ignore[attr-defined]
    for w in _chain(v, occ):
        form_w = _form_of(w, built, names)
        if form_w is None or not form_w.free_symbols & set(xs):
            continue
        found = as_function_of(form_v, form_w, xs)
        if found is not None:
            g, lin, h = found
            yield replaced(v, w), g, lin, xs, (None if h == U else h)

"""The mapping of each state ((14) by default, any mapping of docs/mappings.md): its derivative
(22)/(32), the sign of mu, the barrier at the bounds, limits, monotonicity, and continuity across
the spec's switching times (what Lemma 6 needs).

The xi checked is the derivation's own (what the generated code computes); mu and nu come from
``Subject.forms`` for (14) and from the mapping library for the others, so a wrong sign in
either is caught here. ``printed`` holds the formulas as the paper prints them.
"""

from __future__ import annotations

import math
import random

import casadi as ca
import sympy as sp

from hons_codegen.derive.derivation import PieceBlock, StateBlock
from hons_codegen.derive.mapping import HD, HUND, LBAR, LD, H, L, X
from hons_codegen.derive.mappings import Bound, for_state
from hons_codegen.numeric.casadi_bridge import to_casadi
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import window
from hons_codegen.verify.checks.common import bounds_at, piece_label, point_inside, sample_times
from hons_codegen.verify.checks.printed import limit_of, mu_nu_printed, same, tidy, xi_printed
from hons_codegen.verify.checks.proofs import fmt, is_zero, search_max, show
from hons_codegen.verify.registry import CONSTRAINTS, EXACT, FAIL, INTERVAL, NUMERIC, PASS, Outcome, Subject, check

_A, _B, _C, _D, _W = sp.symbols("a b c d w", positive=True)


def _blocks(subj: Subject):
    spec, d = subj.spec, subj.derivation
    h = float(spec.horizon)
    for sb in d.states:
        st = spec.states[sb.index]
        for k, pb in enumerate(sb.pieces):
            yield sb, st, k, pb, piece_label(st, k, pb.piece, h)


def _value(pb: PieceBlock, sym: sp.Symbol) -> sp.Expr:
    return next(q.expr for q in pb.values if q.symbol == sym)


def generic_xi(subj: Subject, sb: StateBlock, pb: PieceBlock) -> sp.Expr:
    """The derivation's xi_i on a piece, in the generic symbols X, L, H (constants kept)."""
    i = sb.index
    rep = {subj.derivation.x[i]: X, **pb.generic()}
    return _value(pb, subj.derivation.xi[i]).subs(rep, simultaneous=True)


def _bound(subj: Subject, i: int) -> Bound:
    return for_state(subj.spec, i)


def _umf(subj: Subject, i: int) -> bool:
    return _bound(subj, i).name == "umf"


def form_of(subj: Subject, i: int, kind: str):
    """xi, mu, nu of state i's mapping: ``subj.forms`` for (14) (what mutation tests replace)."""
    return subj.forms(kind) if _umf(subj, i) else _bound(subj, i).form(kind)


def consts_of(subj: Subject, i: int) -> dict:
    return _bound(subj, i).subs


def _tag(subj: Subject, i: int, inst: str) -> str:
    b = _bound(subj, i)
    return inst if b.name == "umf" else f"{inst} [{b.name} {b.mapping.eq}]"


def _time_subs(pb: PieceBlock) -> dict:
    pc = pb.piece
    out: dict = {}
    if pc.lower is not None:
        out[L], out[LD] = pc.lower, sp.diff(pc.lower, T)
    if pc.upper is not None:
        out[H], out[HD] = pc.upper, sp.diff(pc.upper, T)
    return out


def paper_umf(x: sp.Expr, kind: str, lbar: sp.Expr, hund: sp.Expr) -> sp.Expr:
    """(14) typed again from the paper, and its one-sided limits computed here (not in mapping.py)."""
    xi = (H * x - hund) / (2 * (H - x)) - (L * x + lbar) / (2 * (x - L))
    if kind in ("upper", "none"):
        xi = sp.limit(xi, L, -sp.oo)
    if kind in ("lower", "none"):
        xi = sp.limit(xi, H, sp.oo)
    return tidy(xi)


def paper_xi(subj: Subject, i: int, kind: str) -> sp.Expr:
    b = _bound(subj, i)
    if b.name == "umf":
        st = subj.spec.states[i]
        return paper_umf(X, kind, st.L_bar, st.H_under)
    structural = dict(b.mapping.structural(dict(b.values)))  # (29)'s m, the one structural constant
    return limit_of(xi_printed(b.name, structural.get("m", 2)), kind).subs(b.subs)


@check("umf.eq14", "(14), (36)", "xi_i and alpha_0 in the law are the printed mapping ((14) or the state's, "
       "docs/mappings.md) or its one-sided limit", CONSTRAINTS)
def eq14(subj: Subject):
    d = subj.derivation
    yd = d.reference[0].symbol
    for sb, _st, _k, pb, inst in _blocks(subj):
        kind = pb.piece.kind
        want = paper_xi(subj, sb.index, kind)
        got = generic_xi(subj, sb, pb)
        ok = same(got, want)
        eq = _bound(subj, sb.index).mapping.eq
        detail = f"{kind}: xi = {show(got)}" if ok else f"{kind}: law has xi = {show(got)}, {eq} gives {show(want)}"
        if ok and sb.index == 0:
            a0 = _value(pb, d.alpha[0]).subs(pb.generic(), simultaneous=True)
            ok = same(a0, want.subs(X, yd))
            detail += f"; alpha_0 = {eq} at y_d" if ok else f"; alpha_0 = {show(a0)} is not {eq} at y_d"
        yield Outcome(PASS if ok else FAIL, detail, EXACT,
                      f"difference of the law's expression and {eq} as printed (limits by sympy.limit) expanded "
                      "to 0", _tag(subj, sb.index, inst))


@check("map.printed", "(23)-(24), (27), (33)-(34)", "mu and nu derived from the one definition of xi equal the "
       "paper's printed mu, nu (where it prints them)", CONSTRAINTS)
def printed_derivatives(subj: Subject):
    done = set()
    for sb, _st, _k, pb, _inst in _blocks(subj):
        b = _bound(subj, sb.index)
        pr = mu_nu_printed(b.name)
        if pr is None or pb.piece.kind != "two-sided" or b.name in done:
            continue
        done.add(b.name)
        form = form_of(subj, sb.index, "two-sided")
        ok_mu, ok_nu = same(form.mu, pr[0]), same(form.nu, pr[1])
        note = ""
        if b.mapping.printed_nu_note and not ok_nu:  # the paper's nu is for a special case (the library says)
            ok_nu = True
            note = f"; {b.mapping.printed_nu_note} (here nu is derived: {show(form.nu, 100)})"
        eqs = b.mapping.eq_printed
        yield Outcome(PASS if ok_mu and ok_nu else FAIL,
                      (f"mu = {eqs.split(',')[0]} exactly" if ok_mu else f"mu = {show(form.mu)} is not the printed one")
                      + ("; nu as printed" if ok_nu else f"; nu = {show(form.nu)} is not the printed one") + note,
                      EXACT, "symbolic difference of the derived d xi/dx, d xi/dt terms and the printed formulas",
                      f"{b.name} {eqs}")
    if not done:
        yield Outcome(PASS, "the spec's mappings have no printed mu, nu to compare ((28)-(31): derived only)",
                      EXACT, "-")


@check("umf.identity", "(32)-(34)", "d xi_i/dt = mu_i dx_i/dt + nu_i for the spec's own L_i(t), H_i(t)",
       CONSTRAINTS)
def identity(subj: Subject):
    d = subj.derivation
    xf = sp.Function("x")(T)
    xs, xd = sp.symbols("X_s Xdot_s", real=True)
    for sb, _st, _k, pb, inst in _blocks(subj):
        form = form_of(subj, sb.index, pb.piece.kind)
        diff = _identity_generic(subj, sb, pb, form)
        ok = diff is not None and _expands_to_zero(diff)
        if not ok:  # the same identity with the piece's own L(t), H(t) written out (the decision, as before)
            sub_b = {q.symbol: q.expr for q in pb.bounds}
            xi = _value(pb, d.xi[sb.index]).subs(sub_b, simultaneous=True).subs(d.x[sb.index], xf)
            loc = {**consts_of(subj, sb.index), **_time_subs(pb)}
            mu = form.mu.subs(loc, simultaneous=True).subs(X, xf)
            nu = form.nu.subs(loc, simultaneous=True).subs(X, xf)
            diff = sp.diff(xi, T) - (mu * sp.diff(xf, T) + nu)
            diff = sp.piecewise_fold(diff.subs(sp.Derivative(xf, T), xd).subs(xf, xs))
            ok = _expands_to_zero(diff)
        branches = len(diff.args) if isinstance(diff, sp.Piecewise) else 1
        detail = ("residual numerator expands to 0" + (" on every branch" if branches > 1 else "")) if ok else \
            f"residual != 0: {_residual_at(diff, pb, xs, xd)}"
        yield Outcome(PASS if ok else FAIL, detail, EXACT,
                      "x_i = x(t) an undefined function; d/dt of the law's xi_i(x(t), t) minus mu_i x' + nu_i "
                      "(mapping forms with the piece's L(t), H(t), dL/dt, dH/dt), over one denominator",
                      _tag(subj, sb.index, inst))


def _expands_to_zero(diff: sp.Expr) -> bool:
    """Every branch's numerator over one denominator expands to 0 (is_zero where expansion does not close)."""
    parts = [e for e, _c in diff.args] if isinstance(diff, sp.Piecewise) else [diff]
    return all((num := sp.expand(sp.numer(sp.together(e)))) == 0 or is_zero(num) for e in parts)


def _identity_generic(subj: Subject, sb: StateBlock, pb: PieceBlock, form) -> sp.Expr | None:
    """The residual with L(t), H(t) undefined functions of t, when the law's bound quantities are the
    piece's own L(t), H(t) (None otherwise): by the chain rule the residual for the spec's bounds is
    this one with L, dL/dt, H, dH/dt replaced by the spec's, so a residual that expands to 0 here
    proves the check without expanding the bounds' transcendental terms. One that does not is no
    verdict: the caller decides with the bounds written out, as the check always did."""
    d, pc = subj.derivation, pb.piece
    given = {q.symbol: q.expr for q in pb.bounds}
    for sym, want in ((pb.lower, pc.lower), (pb.upper, pc.upper)):
        if sym is not None and (want is None or given.get(sym) is None or not _expands_to_zero(given[sym] - want)):
            return None
    xf = sp.Function("x")(T)
    lf, hf = sp.Function("L_t")(T), sp.Function("H_t")(T)
    ls, hs, lds, hds, xs, xd = sp.symbols("L_s H_s Ldot_s Hdot_s X_s Xdot_s", real=True)
    fun = {s: f for s, f in ((pb.lower, lf), (pb.upper, hf)) if s is not None}
    xi = _value(pb, d.xi[sb.index]).subs({**fun, d.x[sb.index]: xf}, simultaneous=True)
    loc = {**consts_of(subj, sb.index), X: xf}
    if pb.lower is not None:
        loc.update({L: lf, LD: sp.diff(lf, T)})
    if pb.upper is not None:
        loc.update({H: hf, HD: sp.diff(hf, T)})
    mu, nu = form.mu.subs(loc, simultaneous=True), form.nu.subs(loc, simultaneous=True)
    diff = sp.diff(xi, T) - (mu * sp.diff(xf, T) + nu)
    back = {sp.Derivative(xf, T): xd, sp.Derivative(lf, T): lds, sp.Derivative(hf, T): hds}
    return sp.piecewise_fold(diff.subs(back).subs({xf: xs, lf: ls, hf: hs}))


def _residual_at(diff: sp.Expr, pb: PieceBlock, xs: sp.Symbol, xd: sp.Symbol) -> str:
    """The residual at one point inside the piece (a counterexample for the report)."""
    a = 0.0 if pb.piece.start is None else float(pb.piece.start)
    b = a + 1.0 if pb.piece.end is None else float(pb.piece.end)
    tv = a + 0.5 * (b - a)
    lo, hi = bounds_at(pb.piece, tv)
    xv = point_inside(lo, hi, 0.5)
    val = diff.subs({T: tv, xs: xv, xd: 1.0})
    return f"{fmt(float(sp.N(val)))} at t = {tv:g}, x = {fmt(xv)}, dx/dt = 1"


@check("umf.ad", "(32)-(34)", "mu_i, nu_i equal CasADi's algorithmic derivatives of xi_i", CONSTRAINTS)
def casadi_ad(subj: Subject):
    spec, d = subj.spec, subj.derivation
    rng = random.Random(subj.seed)
    for sb, _st, _k, pb, inst in _blocks(subj):
        form = form_of(subj, sb.index, pb.piece.kind)
        t, x = ca.SX.sym("t"), ca.SX.sym("x")
        env = {T: t, d.x[sb.index]: x}
        sub_b = {q.symbol: q.expr for q in pb.bounds}
        xi = to_casadi(_value(pb, d.xi[sb.index]).subs(sub_b, simultaneous=True), env)
        loc = {**consts_of(subj, sb.index), **_time_subs(pb)}
        env2 = {T: t, X: x}
        mu = to_casadi(form.mu.subs(loc, simultaneous=True), env2)
        nu = to_casadi(form.nu.subs(loc, simultaneous=True), env2)
        f = ca.Function("f", [t, x], [ca.jacobian(xi, x), ca.jacobian(xi, t), mu, nu])
        worst, where, n = 0.0, "", 0
        for tv in sample_times(spec, pb.piece, rng, subj.samples):
            lo, hi = bounds_at(pb.piece, tv)
            xv = point_inside(lo, hi, rng.random())
            jx, jt, m, v = (float(z) for z in f(tv, xv))
            for name, ad, sy in (("mu", jx, m), ("nu", jt, v)):
                err = abs(ad - sy) / (1.0 + abs(ad))
                if not math.isfinite(err):
                    err = math.inf
                if err >= worst:
                    worst, where = err, f"{name} at t = {tv:.6g}, x = {xv:.6g}: AD {fmt(ad)}, formula {fmt(sy)}"
            n += 1
        ok = n > 0 and worst <= 1e-9
        yield Outcome(PASS if ok else FAIL, f"largest relative difference {fmt(worst)} over {n} points"
                      + ("" if ok else " (tolerance 1e-9)"), NUMERIC,
                      f"{subj.samples} random (t, x) inside the piece's constraint set (seed {subj.seed}); "
                      "d xi/dx and d xi/dt by CasADi AD of the law's xi vs the mapping's mu, nu ((33), (34) for "
                      "(14))", _tag(subj, sb.index, inst), worst=where)


def _positivity_subs(kind: str) -> dict:
    """(15) and x inside, as substitutions with positive symbols a, b, c, d."""
    if kind == "two-sided":
        return {X: L + _A, H: L + _A + _B, LBAR: _C - L**2, HUND: (L + _A + _B) ** 2 - _D}
    if kind == "lower":
        return {X: L + _A, LBAR: _C - L**2}
    if kind == "upper":
        return {X: H - _B, HUND: H**2 - _D}
    return {}


def _mu_sign_other(subj: Subject):
    """The other mappings: the sign of mu on the spec's own sets, by interval branch-and-bound."""
    from hons_codegen.derive.mappings.questions import NO, mu_sign

    h = float(subj.spec.horizon)
    for sb, _st, _k, pb, inst in _blocks(subj):
        if _umf(subj, sb.index) or not (ws := window_of(pb, h)):
            continue
        b = _bound(subj, sb.index)
        mu = b.form(pb.piece.kind).mu.subs(b.subs)
        vanish, _mono, sign = mu_sign(mu, pb.piece, ws[0])
        ok = vanish.verdict == NO and sign.status == "proven" and sign.sign > 0
        detail = vanish.detail if sign.sign > 0 or sign.status != "proven" else "mu < 0 on the whole set " \
            "(xi decreasing: the law's sign convention assumes mu > 0)"
        yield Outcome(PASS if ok else FAIL, detail, INTERVAL if sign.status == "proven" else vanish.method,
                      "sign of mu on {L(t) < x < H(t)} by interval branch-and-bound over (t, s), x = L + s(H - L) "
                      "(derive.mappings.sets); a point of the other sign is located", _tag(subj, sb.index, inst),
                      worst=", ".join(f"t = {p['t']}, x = {p['x']}" for p in vanish.where) or None)


def window_of(pb: PieceBlock, horizon: float) -> list[tuple[float, float]]:
    return window(pb.piece, horizon)


@check("umf.mu-positive", "(33), (15), Remark 7", "mu_i > 0 on the constraint set: for (14) whenever (15) holds, "
       "for the other mappings proved on the spec's sets", CONSTRAINTS)
def mu_positive(subj: Subject):
    yield from _mu_sign_other(subj)
    for kind in sorted({pb.piece.kind for sb, _, _, pb, _ in _blocks(subj) if _umf(subj, sb.index)}):
        mu = subj.forms(kind).mu
        e = sp.together(sp.expand(mu.subs(_positivity_subs(kind), simultaneous=True)))
        num, den = sp.fraction(e)
        num, den = sp.expand(num), sp.expand(den)
        ok = bool(num.is_positive and den.is_positive)
        method = ("x = L + a, H = x + b, L_bar = c - L^2, H_under = H^2 - d with a, b, c, d > 0 (x inside, "
                  "(15)); numerator and denominator are sums of positive terms")
        if ok:
            yield Outcome(PASS, f"{kind}: mu = {show(e)} > 0", EXACT, method, kind)
            continue
        free = sorted(e.free_symbols, key=str)
        fn = sp.lambdify(free, -e, "math")
        rngs = [(-10.0, 10.0) if s == L or s == H else (1e-3, 1e3) for s in free]
        val, pt = search_max(lambda v, fn=fn: fn(*v), rngs, n=800, seed=subj.seed, log=False)
        where = ", ".join(f"{s} = {fmt(v)}" for s, v in zip(free, pt, strict=True))
        msg = (f"{kind}: mu = {show(e)} is negative ({fmt(-val)}) at {where}" if val > 0 else
               f"{kind}: mu = {show(e)} could not be shown positive (no counterexample found)")
        yield Outcome(FAIL, msg, EXACT, method, kind, worst=f"min mu {fmt(-val)} at {where}")


def _limits_other(subj: Subject):
    """The other mappings: the barrier at each finite bound over the window (the pole's residue by
    intervals), Remark 9 on pieces without bounds, and where xi goes when the bounds are removed."""
    from hons_codegen.derive.mappings.questions import YES, barrier, limit_x

    h = float(subj.spec.horizon)
    for sb, _st, _k, pb, inst in _blocks(subj):
        if _umf(subj, sb.index) or not (ws := window_of(pb, h)):
            continue
        b = _bound(subj, sb.index)
        lx = limit_x(b.mapping, b.mapping.structural(dict(b.values)))
        if pb.piece.kind == "none":
            f = b.form("none")
            ok = is_zero(f.xi - X) and is_zero(f.mu - 1) and is_zero(f.nu)
            yield Outcome(PASS if ok else FAIL, "xi = x, mu = 1, nu = 0 (Remark 9)" if ok else
                          f"Remark 9 needs xi = x, mu = 1, nu = 0; got {show(f.xi)}", EXACT, "sympy.limit",
                          _tag(subj, sb.index, inst))
            continue
        bar = barrier(b, pb.piece, ws[0])
        yield Outcome(PASS if bar.verdict == YES else FAIL, bar.detail + f"; without bounds: {lx.detail}",
                      INTERVAL, bar.method, _tag(subj, sb.index, inst),
                      worst=", ".join(f"t = {p['t']}, x = {p['x']}" for p in bar.where) or None)


@check("umf.limits", "(14), Remark 9", "xi_i -> x_i when unconstrained; xi_i -> -oo / +oo at L_i / H_i",
       CONSTRAINTS)
def limits(subj: Subject):
    yield from _limits_other(subj)
    for sb, st, _k, pb, inst in _blocks(subj):
        if not _umf(subj, sb.index):
            continue
        kind = pb.piece.kind
        xi = generic_xi(subj, sb, pb)
        notes, ok = [], True
        lim = xi
        if pb.piece.lower is not None:
            lim = sp.limit(lim, L, -sp.oo)
        if pb.piece.upper is not None:
            lim = sp.limit(lim, H, sp.oo)
        good = is_zero(sp.together(lim - X))
        ok &= good
        notes.append("xi -> x as the bounds go to -oo/+oo" if good else f"unconstrained limit is {show(lim)}, not x")
        if kind == "none":
            form = subj.forms(kind)
            good = is_zero(xi - X) and is_zero(form.mu - 1) and is_zero(form.nu)
            ok &= good
            notes.append("xi = x, mu = 1, nu = 0 (Remark 9)" if good else
                         f"Remark 9 needs xi = x, mu = 1, nu = 0; got {show(xi)}, {show(form.mu)}, {show(form.nu)}")
        if pb.piece.lower is not None:
            e = xi.subs({X: L + _A, H: L + _A + _W}, simultaneous=True)
            lead = tidy(sp.limit(_A * e, _A, 0, "+"))
            want = -(L**2 + st.L_bar) / 2
            good = is_zero(sp.together(lead - want))
            ok &= good
            notes.append("xi ~ -(L^2 + L_bar)/(2(x - L)) -> -oo as x -> L+ (by (15))" if good else
                         f"at x -> L+: (x - L) xi -> {show(lead)}, not -(L^2 + L_bar)/2")
        if pb.piece.upper is not None:
            e = xi.subs({X: H - _B, L: H - _B - _W}, simultaneous=True)
            lead = tidy(sp.limit(_B * e, _B, 0, "+"))
            want = (H**2 - st.H_under) / 2
            good = is_zero(sp.together(lead - want))
            ok &= good
            notes.append("xi ~ (H^2 - H_under)/(2(H - x)) -> +oo as x -> H- (by (15))" if good else
                         f"at x -> H-: (H - x) xi -> {show(lead)}, not (H^2 - H_under)/2")
        yield Outcome(PASS if ok else FAIL, "; ".join(notes), EXACT,
                      "sympy.limit on the law's xi in symbols L, H (x = L + a or H - b, a, b -> 0+)", inst)


@check("umf.monotone", "Remark 8", "xi_i strictly increasing in x_i on (L_i, H_i): d xi/dx = mu_i > 0",
       CONSTRAINTS)
def monotone(subj: Subject):
    for sb, _st, _k, pb, inst in _blocks(subj):
        kind = pb.piece.kind
        xi = generic_xi(subj, sb, pb)
        mu = form_of(subj, sb.index, kind).mu.subs(consts_of(subj, sb.index), simultaneous=True)
        ok = same(sp.diff(xi, X), mu)
        yield Outcome(PASS if ok else FAIL,
                      "d xi/dx = mu exactly; with umf.mu-positive xi is strictly increasing, and with umf.limits "
                      "it maps (L, H) onto the whole real line" if ok else
                      f"d xi/dx = {show(sp.diff(xi, X))} differs from mu = {show(mu)}",
                      EXACT, "symbolic derivative of the law's xi compared with the mapping's mu ((33) for (14))",
                      _tag(subj, sb.index, inst))


@check("umf.switch", "(13), Lemma 6", "the boundaries are continuous (in the extended reals) at every switching "
       "time, so xi_i does not jump", CONSTRAINTS)
def switch(subj: Subject):
    spec = subj.spec
    if all(len(st.pieces) == 1 for st in spec.states):
        yield Outcome(PASS, "no switching times: every state has one piece of boundaries", EXACT, "-")
    for st in spec.states:
        for k in range(len(st.pieces) - 1):
            left, right = st.pieces[k], st.pieces[k + 1]
            ts = left.end
            notes, ok = [], True
            for side, lv, rv in (("L", left.lower, right.lower), ("H", left.upper, right.upper)):
                inf = -sp.oo if side == "L" else sp.oo
                a = inf if lv is None else sp.limit(lv, T, ts, "-")
                b = inf if rv is None else sp.limit(rv, T, ts, "+")
                eq = (a == b) if (a.is_infinite or b.is_infinite) else is_zero(a - b)
                ok &= bool(eq)
                notes.append(f"{side}: {a} -> {b}" + ("" if eq else " (jump)"))
            yield Outcome(PASS if ok else FAIL, f"at t = {ts}: " + ", ".join(notes)
                          + ("" if ok else "; xi_i and e_i jump there and x_i may start outside its new set: "
                             "Lemma 6 and the Lyapunov argument do not cover a jump"),
                          EXACT, "one-sided sympy limits of the bounds at the switching time", f"{st.name}, t = {ts}")

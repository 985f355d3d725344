"""The questions `hons-codegen mappings` asks of one mapping on one state's piece of boundaries.

Is xi defined and finite inside the set; can mu vanish (where, when); is xi strictly monotone in x
(if not, e_1 = 0 no longer implies y = y_d); does xi tend to -oo / +oo at the bounds (Lemma 6's
barrier); does xi tend to x when the bounds are removed (Remark 9); is alpha_0 = xi(y_d) finite
(36). Proofs are interval branch-and-bound (``sets``, ``spec.intervals.prove_positive``); where
they cannot decide, a located counterexample or numeric evidence with its sampling is reported
as such. docs/mappings.md lists the methods.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from functools import cache

import numpy as np
import sympy as sp

from hons_codegen.derive.mappings import Bound, Mapping, sets
from hons_codegen.derive.mappings.applicability import condition_problems
from hons_codegen.derive.mappings.base import H, L, X, derive_forms
from hons_codegen.spec.expressions import T
from hons_codegen.spec.intervals import Unsupported, compile_point, prove_positive
from hons_codegen.spec.model import Piece, window

YES, NO, UNKNOWN, NA = "yes", "no", "unknown", "n/a"
INTERVAL, EXACT = "interval branch-and-bound", "exact symbolic"
_A = sp.Symbol("a_lim", positive=True)


@dataclass
class Answer:
    verdict: str  # YES / NO / UNKNOWN / NA
    method: str
    detail: str
    where: list[dict] = field(default_factory=list)  # located points {"t": .., "x": ..}

    def as_dict(self) -> dict:
        return asdict(self)


def _pt(t: float, x: float) -> dict:
    return {"t": round(float(t), 6), "x": round(float(x), 6)}


def _numeric(e: sp.Expr, piece: Piece, w: tuple[float, float]) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    ts, xs, vals = sets.sample(e, piece, w)
    return f"numeric: {ts.size} times x {xs.shape[1]} points inside the set", ts, xs, vals


def defined(xi: sp.Expr, piece: Piece, w: tuple[float, float]) -> Answer:
    dens = sets.denominators(xi, piece, w)
    zeros = [(f, s) for f, s in dens if s.status in ("changes", "zero", "undefined")]
    if zeros:
        f, s = zeros[0]
        return Answer(NO, INTERVAL, f"a denominator factor vanishes inside the set ({f} = 0)",
                      [_pt(*s.where)] if s.where else [])
    open_ = [(f, s) for f, s in dens if s.status != "proven"]
    if not open_:
        what = f"{len(dens)} denominator factor(s) proved nonzero" if dens else \
            "its only poles are x = L and x = H (the boundary)"
        return Answer(YES, INTERVAL if dens else EXACT, what)
    how, _ts, _xs, vals = _numeric(xi, piece, w)
    finite = bool(np.all(np.isfinite(vals)))
    return Answer(YES if finite else NO, how + f" ({len(open_)} factor(s) not decided by intervals near "
                  f"t = {open_[0][1].where[0] if open_[0][1].where else '?'})",
                  "finite at every sample" if finite else "not finite at some samples")


def mu_sign(mu: sp.Expr, piece: Piece, w: tuple[float, float]) -> tuple[Answer, Answer, sets.Sign]:
    """(can mu vanish, is xi strictly monotone) from one sign analysis of mu."""
    s = sets.sign_on_set(mu, piece, w)
    word = "increasing" if s.sign > 0 else "decreasing"
    if s.status == "proven":
        return (Answer(NO, INTERVAL, f"mu {'>' if s.sign > 0 else '<'} 0 on the whole set ({s.cells} cells)"),
                Answer(YES, INTERVAL, f"strictly {word}: mu keeps one sign"), s)
    if s.status == "changes":
        pts = [_pt(*s.where)] + ([_pt(*s.other)] if s.other else [])
        return (Answer(YES, INTERVAL, f"mu = 0 at t = {s.where[0]:.6g}, x = {s.where[1]:.6g} (and changes sign)", pts),
                Answer(NO, INTERVAL, f"mu changes sign at t = {s.where[0]:.6g}: xi rises and falls, two x map to "
                       "one xi", pts), s)
    if s.status in ("zero", "undefined"):
        return (Answer(YES, INTERVAL, f"mu = 0 (or undefined) at t = {s.where[0]:.6g}, x = {s.where[1]:.6g}",
                       [_pt(*s.where)]),
                Answer(UNKNOWN, INTERVAL, "mu touches 0 without a sign change found"), s)
    how, ts, xs, vals = _numeric(mu, piece, w)
    if s.where is not None:  # the sampling also at the time the intervals left undecided
        t_u, x_u, v_u = sets.sample(mu, piece, (s.where[0], s.where[0]), nt=1)
        ok = np.isfinite(v_u)
        if ok.any() and float(np.max(np.abs(v_u[ok]))) < 1e-9:
            p = _pt(t_u[0], x_u[0, 0])
            return (Answer(YES, how + ", and at the undecided time", f"mu = 0 for every x at t = {t_u[0]:.6g} "
                           "(|mu| < 1e-9 over the whole section)", [p]),
                    Answer(NO, how, f"xi is constant in x at t = {t_u[0]:.6g}", [p]), s)
        ts, xs, vals = np.append(ts, t_u), np.vstack([xs, x_u]), np.vstack([vals, v_u])
    fin = vals[np.isfinite(vals)]
    pos, neg = bool((fin > 0).any()), bool((fin < 0).any())
    where = f"; intervals undecided near t = {s.where[0]:.6g}, x = {s.where[1]:.6g}" if s.where else ""
    if pos and neg:
        k = np.argwhere(np.isfinite(vals) & (vals * s.sign < 0))[0]
        p = _pt(ts[k[0]], xs[k[0], k[1]])
        return (Answer(YES, how, "mu takes both signs" + where, [p]), Answer(NO, how, "mu takes both signs", [p]), s)
    small = float(np.min(np.abs(fin))) if fin.size else math.nan
    return (Answer(NO, how, f"min |mu| = {small:.3g} at the samples, one sign{where}"),
            Answer(YES, how, f"mu keeps one sign at the samples{where}"), s)


@cache
def residue(m: Mapping, kind: str, structural: tuple, side: str) -> tuple[tuple[sp.Expr, sp.Basic], ...]:
    """Per branch: lim (x - L) xi as x -> L+ (side "lower") or lim (H - x) xi as x -> H- ("upper"),
    in the symbols L, H and the constants, with the branch's condition in x."""
    xi = sp.piecewise_fold(derive_forms(m, kind, structural).form.xi)
    pairs = xi.args if isinstance(xi, sp.Piecewise) else ((xi, sp.true),)
    out = []
    for e, cond in pairs:
        at = L + _A if side == "lower" else H - _A
        out.append((sp.simplify(sp.limit(_A * e.subs(X, at), _A, 0, "+")), cond))
    return tuple(out)


def _active(pairs, x_at: float) -> int:
    for k, (_e, cond) in enumerate(pairs):
        if cond is sp.true or bool(cond.subs(X, x_at)):
            return k
    return len(pairs) - 1


def _runs(act: list[int]) -> list[tuple[int, int, int]]:
    """(value, first index, last index) of each run of equal values."""
    out, start = [], 0
    for j in range(1, len(act) + 1):
        if j == len(act) or act[j] != act[start]:
            out.append((act[start], start, j - 1))
            start = j
    return out


def _prove_nonzero(g: sp.Expr, a: float, c: float, sgn: int):
    """sgn*g > 0 on [a, c]: first a grid and a local minimisation (a bound that touches 0 at t = pi
    is not hit by a float t: a minimum at rounding level counts as a zero), then the proof."""
    from scipy.optimize import minimize_scalar

    f = compile_point(sgn * g)
    ts = np.linspace(a, c, 401)
    vals = np.array([f(float(t)) for t in ts])
    bad = np.flatnonzero(~(vals > 0))
    if bad.size:
        return "violated", float(ts[bad[0]])
    for k in range(ts.size):  # every local minimum of the grid, in time order: the first zero
        if not (k == 0 or vals[k] <= vals[k - 1]) or not (k == ts.size - 1 or vals[k] <= vals[k + 1]):
            continue
        lo, hi = float(ts[max(k - 1, 0)]), float(ts[min(k + 1, ts.size - 1)])
        if hi > lo:
            r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
            if r.fun < 1e-9 * max(1.0, abs(f(lo)), abs(f(hi))):
                return "zero", float(r.x)
    res = prove_positive(sgn * g, a, c, max_cells=5_000)
    return res.status, res.worst_t


def barrier(b: Bound, piece: Piece, w: tuple[float, float]) -> Answer:
    """xi -> -oo at L+ and +oo at H-: the residue of the simple pole has the right sign over the window."""
    m = b.mapping
    if not m.barrier:
        return Answer(NO, EXACT, "no barrier: xi = x is finite at any bound")
    notes, pts, verdict = [], [], YES
    struct = m.structural(dict(b.values))
    for side, bound_expr, want in (("lower", piece.lower, -1), ("upper", piece.upper, 1)):
        if bound_expr is None:
            continue
        pairs = residue(m, piece.kind, struct, side)
        bpt = compile_point(bound_expr)
        ts = np.linspace(w[0], w[1], 401)
        eps = 1e-9 * max(1.0, abs(bpt(float(ts[0]))))
        act = [_active(pairs, bpt(float(t)) + (eps if side == "lower" else -eps)) for t in ts]
        word = "L+" if side == "lower" else "H-"
        for k, i0, i1 in _runs(act):
            r = pairs[k][0].subs({**b.subs, L: piece.lower if piece.lower is not None else L,
                                  H: piece.upper if piece.upper is not None else H})
            a, c = float(ts[i0]), float(ts[i1])
            if r == 0:
                verdict = NO
                notes.append(f"xi stays finite as x -> {word} for t in [{a:.4g}, {c:.4g}]")
                pts.append(_pt(a, bpt(a)))
                continue
            try:
                status, tw = _prove_nonzero(r, a, c, want) if c > a else ("proven", a)
            except Unsupported as exc:
                verdict = UNKNOWN if verdict == YES else verdict
                notes.append(f"residue at {word}: {exc}")
                continue
            if status == "proven":
                notes.append(f"xi -> {'-' if want < 0 else '+'}oo at {word} on [{a:.4g}, {c:.4g}] (residue "
                             f"{sp.sstr(r)}, sign proved)")
                continue
            verdict = NO if status in ("violated", "zero") else (UNKNOWN if verdict == YES else verdict)
            what = {"violated": "has the wrong sign or is 0", "zero": "is 0 (xi stays finite there)",
                    "inconclusive": "could not be proved of one sign"}[status]
            notes.append(f"at {word} the pole's residue {sp.sstr(r)} {what} at t = {tw:.6g}")
            pts.append(_pt(tw, bpt(tw)))
    free = _free_end(b, piece)
    if free:
        notes.append(free)
    return Answer(verdict, INTERVAL + " on the pole's residue (time segments by branch: numeric, 401 times)",
                  "; ".join(notes), pts)


def _free_end(b: Bound, piece: Piece) -> str:
    """For one bound only: where xi goes at the unbounded side (a bounded range cannot follow every alpha)."""
    if piece.kind not in ("lower", "upper"):
        return ""
    xi = derive_forms(b.mapping, piece.kind, b.mapping.structural(dict(b.values))).form.xi.subs(b.subs)
    xi = sp.piecewise_fold(xi)
    e = xi.args[-1][0] if isinstance(xi, sp.Piecewise) else xi
    lim = sp.limit(e, X, sp.oo if piece.kind == "lower" else -sp.oo)
    if lim in (sp.oo, -sp.oo):
        return f"xi -> {sp.sstr(lim)} at the unbounded side: its range is the whole line"
    return f"xi -> {sp.sstr(lim)} at the unbounded side: its range is bounded there (no alpha beyond {sp.sstr(lim)})"


def limit_x(m: Mapping, structural: tuple) -> Answer:
    sup = derive_forms(m, "none", structural)
    if sup.form is not None and sp.simplify(sup.form.xi - X) == 0:
        return Answer(YES, EXACT, "xi -> x as L -> -oo, H -> +oo (sympy.limit)")
    xi = derive_forms(m, "two-sided", structural).form.xi
    lim = xi
    for sym, sign in ((L, -1), (H, 1)):
        lim = sp.Piecewise(*[(sp.limit(e, sym, sign * sp.oo), c) for e, c in lim.args]) \
            if isinstance(lim, sp.Piecewise) else sp.limit(lim, sym, sign * sp.oo)
    return Answer(NO, EXACT, f"xi -> {sp.sstr(sp.simplify(lim))} as the bounds are removed, not x")


def alpha0(b: Bound, piece: Piece, w: tuple[float, float], yd: sp.Expr) -> Answer:
    """alpha_0 = xi(y_d(t)) finite: each denominator factor at x = y_d(t) proved nonzero over time."""
    xi = sp.piecewise_fold(b.form(piece.kind).xi.subs(b.subs))
    pairs = xi.args if isinstance(xi, sp.Piecewise) else ((xi, sp.true),)
    tsub = {X: yd, **({L: piece.lower} if piece.lower is not None else {}),
            **({H: piece.upper} if piece.upper is not None else {})}
    ypt = compile_point(yd)
    ts = np.linspace(w[0], w[1], 401)
    act = [_active(pairs, ypt(float(t))) for t in ts]
    notes = []
    for k, i0, i1 in _runs(act):
        a, c = float(ts[i0]), float(ts[i1])
        _n, den = sp.fraction(sp.factor(sp.together(pairs[k][0])))
        for f, _mult in sp.factor_list(den)[1]:
            g = f.subs(tsub, simultaneous=True)
            if not g.has(T):
                if g == 0:
                    return Answer(NO, EXACT, f"a denominator of xi is 0 at y_d ({f})")
                continue
            sgn = 1 if compile_point(g)(0.5 * (a + c)) > 0 else -1
            try:
                status, tw = _prove_nonzero(g, a, c, sgn) if c > a else ("proven", a)
            except Unsupported as exc:
                return Answer(UNKNOWN, INTERVAL, f"cannot bound {f} at y_d: {exc}")
            if status != "proven":
                return Answer(NO if status in ("violated", "zero") else UNKNOWN, INTERVAL,
                              f"the denominator factor {f} at x = y_d(t) reaches 0 near t = {tw:.6g}",
                              [_pt(tw, ypt(tw))])
            if str(f) not in notes:
                notes.append(str(f))
    return Answer(YES, INTERVAL + " (branches at y_d: numeric, 401 times)",
                  "denominators at x = y_d(t) proved nonzero: " + ", ".join(notes) if notes else
                  "xi(y_d) has no denominator but the boundary factors (y_d strictly inside)")


def preimages(b: Bound, piece: Piece, w: tuple[float, float], yd: sp.Expr, nt: int = 81) -> Answer:
    """Another x with xi(x) = xi(y_d): then e_1 = 0 holds at y != y_d (numeric, on a grid)."""
    xi = b.form(piece.kind).xi.subs(b.subs)
    ts, xs, vals = sets.sample(xi, piece, w, nt=nt, ns=399)
    f = sp.lambdify([X, L, H], xi, "numpy")
    ypt = compile_point(yd)
    lo = compile_point(piece.lower) if piece.lower is not None else (lambda t: 0.0)
    hi = compile_point(piece.upper) if piece.upper is not None else (lambda t: 0.0)
    for j, t in enumerate(ts):
        y = ypt(float(t))
        a0 = float(f(y, lo(float(t)), hi(float(t))))
        g = vals[j] - a0
        ok = np.isfinite(g)
        sc = np.flatnonzero(ok[:-1] & ok[1:] & (np.sign(g[:-1]) != np.sign(g[1:])))
        for k in sc:
            xr = xs[j, k] - g[k] * (xs[j, k + 1] - xs[j, k]) / (g[k + 1] - g[k])
            if abs(xr - y) > 1e-3 * max(1.0, abs(y)):
                return Answer(YES, f"numeric: {nt} times x {xs.shape[1]} points", f"at t = {t:.4g}, xi(x) = "
                              f"alpha_0 also at x = {xr:.6g} (y_d = {y:.6g}): e_1 = 0 there with y != y_d",
                              [_pt(t, xr)])
    return Answer(NO, f"numeric: {nt} times x {xs.shape[1]} points", "xi(x) = alpha_0 only at x = y_d")


def analyse(b: Bound, piece: Piece, horizon: float, yd: sp.Expr | None, where: str, n: int = 1) -> dict:
    """Every question for mapping ``b`` on ``piece``; ``yd`` for x_1 (alpha_0 and the preimages)."""
    m = b.mapping
    out: dict = {"mapping": m.name, "where": where, "kind": piece.kind}
    sup = b.support(piece.kind)
    static = m.static(n, dict(b.values)) if m.static else None
    why = [f"{m.name} {m.eq} has no form for {piece.kind} bounds: {sup.why}"] if sup.form is None else []
    why += [static] if static else []
    if not why:
        why = condition_problems(b, piece, horizon, where)
    out["applies"] = Answer(NO if why else YES, INTERVAL if m.conditions else EXACT,
                            "; ".join(why) or ("its conditions hold: " + ", ".join(c.label for c in m.conditions)
                                                if m.conditions else "no conditions"))
    struct = m.structural(dict(b.values))
    out["limit_x"] = limit_x(m, struct)
    ws = window(piece, horizon)
    if why or not ws:
        return out
    w = ws[0]
    form = sup.form
    xi, mu = form.xi.subs(b.subs), form.mu.subs(b.subs)
    out["defined"] = defined(xi, piece, w)
    out["mu_vanishes"], out["monotone"], _s = mu_sign(mu, piece, w)
    out["barrier"] = barrier(b, piece, w) if piece.kind != "none" else Answer(NA, EXACT, "no bound")
    if yd is not None:
        out["alpha0_finite"] = alpha0(b, piece, w, yd)
        if out["monotone"].verdict != YES:
            out["other_preimage"] = preimages(b, piece, w, yd)
    return out


NEED = {"applies": YES, "defined": YES, "mu_vanishes": NO, "monotone": YES, "barrier": YES, "alpha0_finite": YES}


def failing(answers: dict) -> list[str]:
    """The questions whose answer is not what the law needs (open ones included)."""
    return [k for k in NEED if k in answers and answers[k].verdict not in (NEED[k], NA)]


def works(answers: dict) -> str:
    """One verdict: YES when every question came out as the law needs, NO when one did not."""
    if answers["applies"].verdict != YES:
        return NO
    need = {"defined": YES, "mu_vanishes": NO, "monotone": YES, "barrier": YES, "alpha0_finite": YES}
    bad = [k for k in need if k in answers and answers[k].verdict not in (need[k], NA)]
    if not bad:
        return YES
    return UNKNOWN if all(answers[k].verdict == UNKNOWN for k in bad) else NO

"""Viability of the reference: can the nominal plant follow y_d inside the bounds at all?

With x_1 = y_d(t), row i of the plant (12) fixes what x_{i+1} must be:
    f_i(x) + g_i(x) x_{i+1}^{p_i} = d/dt x_i*(t),
solved row by row (closed form when f_i, g_i do not involve x_{i+1}, else Newton with a
bracketing fallback, vectorised over the time grid). The time derivative of each needed state is
propagated exactly by the implicit function theorem on CasADi expressions:
    d/dt x_{i+1}* = -(dR_i/dt + sum_j dR_i/dx_j * d/dt x_j*) / (dR_i/dx_{i+1}).
The last row gives the u the plant needs. Where a row has several roots (f_i involves x_{i+1})
all are found by a scan with bisection, and the branch inside the bounds is followed in time; a
branch that ends in a fold forces a jump of the needed state, which is reported. The needed
x_2*, ..., x_n* are then compared with their bounds over the horizon: the first time a needed
state is outside is a finding about the *setup* (no controller can track y_d there), not a
tuning problem.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import sympy as sp

from hons_codegen.derive.plant import U, plant_rows
from hons_codegen.numeric.casadi_bridge import to_casadi
from hons_codegen.numeric.plant import bounds_on_grid
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec


def _grid(horizon: float, every: float) -> np.ndarray:
    k = int(math.floor(horizon / every + 1e-9))
    g = np.arange(k + 1) * every
    return g if horizon - g[-1] <= 1e-9 * every else np.append(g, horizon)


def _call(fn: ca.Function, m: int, *args: np.ndarray) -> np.ndarray:
    out = fn.map(m)(*[np.asarray(a, dtype=float).reshape(1, -1) for a in args])
    return np.asarray(out, dtype=float).ravel()


def _roots(fR: ca.Function, known: list[np.ndarray], w_lo: float, w_hi: float, k: int = 600) -> list[np.ndarray]:
    """Every sign change of R(known..., w) on a scan of [w_lo, w_hi], refined by bisection; per time."""
    m = known[0].size
    ws = np.linspace(w_lo, w_hi, k)
    big = [np.repeat(a, k) for a in known]
    vals = _call(fR, m * k, *big, np.tile(ws, m)).reshape(m, k)
    sg = np.sign(vals)
    rows, cols = np.nonzero((sg[:, :-1] * sg[:, 1:] < 0) & np.isfinite(vals[:, :-1]) & np.isfinite(vals[:, 1:]))
    exact_r, exact_c = np.nonzero(vals == 0)
    a, b = ws[cols].copy(), ws[cols + 1].copy()
    fa = vals[rows, cols].copy()
    args = [kn[rows] for kn in known]
    for _ in range(60 if rows.size else 0):
        mid = 0.5 * (a + b)
        fm = _call(fR, rows.size, *args, mid)
        same = np.sign(fm) == np.sign(fa)
        a, fa = np.where(same, mid, a), np.where(same, fm, fa)
        b = np.where(same, b, mid)
    out: list[list[float]] = [[] for _ in range(m)]
    for r, v in zip(rows, 0.5 * (a + b), strict=True):
        out[r].append(float(v))
    for r, c in zip(exact_r, exact_c, strict=True):
        out[r].append(float(ws[c]))
    return [np.array(sorted(v)) for v in out]


def _select(roots: list[np.ndarray], lo: np.ndarray, hi: np.ndarray, start: float) -> tuple[np.ndarray, np.ndarray]:
    """Follow one root branch in time: the root inside the bounds nearest the previous choice, else
    the root nearest the bounds. Returns the chosen values and whether each lies inside."""
    m = len(roots)
    chosen = np.full(m, np.nan)
    prev = start
    for j, rts in enumerate(roots):
        if rts.size == 0:
            continue
        inside = rts[(rts > lo[j]) & (rts < hi[j])]
        if inside.size:
            pick = inside[np.argmin(np.abs(inside - prev))]
        else:
            dist = np.maximum(lo[j] - rts, rts - hi[j])
            pick = rts[np.argmin(dist)]
        chosen[j] = prev = float(pick)
    return chosen, (chosen > lo) & (chosen < hi)


def check_viability(spec: Spec, horizon: float | None = None, every: float | None = None) -> dict:
    """Needed states along y_d and their bounds; see the module docstring."""
    sim = spec.simulation
    horizon = sim.horizon if horizon is None else horizon
    every = sim.output_dt if every is None else every
    tg = _grid(horizon, every)
    m = tg.size
    n = spec.n
    names = [s.name for s in spec.states]
    rows = plant_rows(spec)
    t = ca.SX.sym("t")
    z = [None] + [ca.SX.sym(f"z{k + 1}") for k in range(1, n)]  # z[k]: needed x_{k+1}, k >= 1
    yd = to_casadi(spec.reference, {T: t})
    deriv: list[ca.SX] = [ca.jacobian(yd, t)]  # d/dt x_{k+1}* in terms of (t, z_2..z_{k+1})
    needed: dict[int, np.ndarray] = {0: _call(ca.Function("yd", [t], [yd]), m, tg)}
    report: dict = {"method": "row-by-row inversion of the nominal plant along x_1 = y_d (closed form, or "
                              "every root by scan and bisection; derivatives by the implicit function theorem)",
                    "grid": {"dt": every, "points": int(m), "horizon": horizon}, "checked": True, "reason": None}
    u_needed = None
    for i in range(n):
        last = i == n - 1
        target = U if last else spec.states[i + 1].symbol
        free = rows[i].free_symbols - {T, target}
        ahead = [s.name for k, s in enumerate(spec.states) if k > i and s.symbol in free]
        if ahead:
            report.update(checked=False, reason=f"row {i + 1} of the plant involves {', '.join(ahead)} beyond "
                          f"x_{i + 2}: the row-by-row inversion needs a lower-triangular plant")
            break
        w = ca.SX.sym("w")
        env = {T: t, spec.states[0].symbol: yd, target: w}
        for k in range(1, i + 1):
            env[spec.states[k].symbol] = z[k]
        R = to_casadi(rows[i], env) - deriv[i]
        syms = [t] + [z[k] for k in range(1, i + 1)]
        known = [tg] + [needed[k] for k in range(1, i + 1)]
        what = "u" if last else names[i + 1]
        g_sym = spec.plant_g[i]
        if g_sym == 0 or not ca.depends_on(R, w):
            mismatch = _call(ca.Function("r", syms + [w], [R]), m, *known, np.zeros(m))
            bad = np.flatnonzero(np.abs(mismatch) > 1e-9 * (1 + np.abs(_call(ca.Function("d", syms, [deriv[i]]),
                                                                                 m, *known))))
            report.update(viable=False if bad.size else None, unsolvable_row=i + 1, first_violation=None)
            msg = (f"row {i + 1} of the plant does not contain {what} (g_{i + 1} = 0), so {names[i]} cannot be "
                   f"steered: along y_d it would need d{names[i]}/dt = the reference's, but the plant gives "
                   f"{sp.sstr(rows[i])}")
            report["reason"] = msg
            if bad.size:
                j = int(bad[0])
                report["first_violation"] = {"t": float(tg[j]), "state": names[i], "needed": None,
                                             "lower": None, "upper": None,
                                             "detail": f"mismatch {mismatch[j]:.6g} between the plant's and the "
                                                       f"reference's d{names[i]}/dt"}
            report["needed"] = {names[k]: needed[k] for k in needed}
            return _finish(spec, report, tg, needed, u_needed)
        dR = ca.jacobian(R, w)
        p = float(spec.states[i].p)
        if target not in (spec.plant_f[i].free_symbols | g_sym.free_symbols):
            fg = ca.Function("fg", syms, [to_casadi(spec.plant_f[i], env), to_casadi(g_sym, env), deriv[i]])
            out = fg.map(m)(*[k.reshape(1, -1) for k in known])
            f_v, g_v, d_v = (np.asarray(o, dtype=float).ravel() for o in out)
            with np.errstate(divide="ignore", invalid="ignore"):
                q = (d_v - f_v) / g_v
            sol = np.sign(q) * np.abs(q) ** (1.0 / p)
            ok = np.isfinite(sol)
        else:
            # f_i or g_i involve x_{i+1}: the row may have several roots; follow the one inside the bounds
            lo_all, hi_all = bounds_on_grid(spec, tg)
            lo_n, hi_n = lo_all[i + 1], hi_all[i + 1]
            fin = np.concatenate([lo_n[np.isfinite(lo_n)], hi_n[np.isfinite(hi_n)], [float(spec.x0[i + 1])]])
            width = max(1.0, float(fin.max() - fin.min()))
            w_lo, w_hi = float(fin.min()) - 2 * width, float(fin.max()) + 2 * width
            roots = _roots(ca.Function("R", [*syms, w], [R]), known, w_lo, w_hi)
            mid = 0.5 * (np.where(np.isfinite(lo_n[0]), lo_n[0], spec.x0[i + 1] - 1)
                         + np.where(np.isfinite(hi_n[0]), hi_n[0], spec.x0[i + 1] + 1))
            sol, _inside = _select(roots, lo_n, hi_n, float(mid))
            ok = np.isfinite(sol)
            report.setdefault("search", {})[names[i + 1]] = [w_lo, w_hi]
            jumps = _jumps(tg, sol, (w_hi - w_lo) / 600)
            if jumps:
                report.setdefault("jumps", []).extend({"state": names[i + 1], **jp} for jp in jumps[:50])
        if not ok.all():
            j = int(np.flatnonzero(~ok)[0])
            report.update(checked=False, reason=f"no {what} solves row {i + 1} at t = {tg[j]:.6g}")
            break
        if last:
            u_needed = sol
            break
        needed[i + 1] = sol
        chain = ca.jacobian(R, t)
        for k in range(1, i + 1):
            chain = chain + ca.jacobian(R, z[k]) * deriv[k]
        deriv.append(ca.substitute(-chain / dR, w, z[i + 1]))
    return _finish(spec, report, tg, needed, u_needed)


def _jumps(tg: np.ndarray, z: np.ndarray, res: float) -> list[dict]:
    """Where the followed root branch ends (a fold of the row: two roots merge and vanish), the
    needed state must jump: exact tracking of y_d would need an unbounded derivative there."""
    dz = np.abs(np.diff(z))
    typical = np.median(dz[np.isfinite(dz)]) if dz.size else 0.0
    out = []
    for j in np.flatnonzero(dz > max(20 * typical, 10 * res)):
        out.append({"t": float(tg[j + 1]), "from": float(z[j]), "to": float(z[j + 1])})
    return out


def _finish(spec: Spec, report: dict, tg: np.ndarray, needed: dict[int, np.ndarray],
            u_needed: np.ndarray | None) -> dict:
    lo, hi = bounds_on_grid(spec, tg)
    names = [s.name for s in spec.states]
    first = report.get("first_violation")
    intervals = []
    margins: dict[str, float | None] = {}
    ranges: dict[str, list[float]] = {}
    last_bad = None
    for k, vals in sorted(needed.items()):
        marg = np.minimum(vals - lo[k], hi[k] - vals)
        margins[names[k]] = float(np.min(marg)) if np.isfinite(np.min(marg)) else None
        ranges[names[k]] = [float(np.min(vals)), float(np.max(vals))]
        bad = ~(marg > 0)
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            if first is None or tg[j] < first["t"]:
                first = {"t": float(tg[j]), "state": names[k], "needed": float(vals[j]),
                         "lower": _n(lo[k, j]), "upper": _n(hi[k, j]),
                         "detail": "x_1 = y_d needs this value, outside the bounds"}
            edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(int), [0]])))
            for a, b in zip(edges[::2], edges[1::2], strict=True):
                intervals.append({"state": names[k], "from": float(tg[a]), "to": float(tg[b - 1])})
                last_bad = float(tg[b - 1]) if last_bad is None else max(last_bad, float(tg[b - 1]))
    report["first_violation"] = first
    report["intervals"] = intervals[:50]
    report["min_margin"] = margins
    report["needed_range"] = ranges
    if "viable" not in report:
        report["viable"] = (first is None) if report["checked"] else None
    unsolvable = report.get("unsolvable_row") is not None
    report["viable_after"] = (None if unsolvable or not report["checked"] else
                              (0.0 if last_bad is None else float(next((t for t in tg if t > last_bad), tg[-1]))))
    report["u_needed_max_abs"] = None if u_needed is None else float(np.max(np.abs(u_needed)))
    report["arrays"] = {"t": tg, **{names[k]: v for k, v in needed.items() if k > 0}}
    if u_needed is not None:
        report["arrays"]["u"] = u_needed
    report.pop("needed", None)
    return report


def _n(v: float) -> float | str:
    return float(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")

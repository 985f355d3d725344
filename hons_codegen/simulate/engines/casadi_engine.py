"""The continuous-time closed loop through CasADi's CVODES.

The law here is ``casadi_bridge.law_function`` (an interpretation of the derivation) and the plant
is ``plant.casadi_rows``, so this run shares nothing with the emitted C but the derivation: the
two trajectories agreeing is evidence for the printers, the program and the C simulation.

Outside the constraint set the law is undefined, so the right-hand side is NaN there (and beyond
the divergence limit on |x_i|): CVODES then rejects every step that would leave, and a run that cannot go
on stops with a failed call, which is localised by bisection and reported with time and state.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import casadi as ca
import numpy as np

from hons_codegen.derive.derivation import derive
from hons_codegen.derive.plant import breakpoints, columns
from hons_codegen.numeric.casadi_bridge import law_function
from hons_codegen.numeric.plant import bounds_on_grid, casadi_rows, reference_on_grid
from hons_codegen.simulate.trajectory import STATUSES, Trajectory, json_number
from hons_codegen.spec.model import Spec

__all__ = ["STATUSES", "Trajectory", "json_number", "run_casadi"]

PER_INTERVAL_STEPS = 50_000  # CVODES mxstep: steps allowed between two output times
_STAT_KEYS = ("nsteps", "nfevals", "netfails", "nncfails", "nniters", "nlinsetups", "n_call_jacF")


def stop_info(spec: Spec, t: float, x: np.ndarray, state: int | None, detail: str) -> dict:
    """Time, state (the given one, else the one nearest its bounds), value and bounds at a stop."""
    lo, hi = bounds_on_grid(spec, np.array([t]))
    lo, hi = lo[:, 0], hi[:, 0]
    if not state:
        margins = np.minimum(x - lo, hi - x)
        state = 1 + int(np.argmin(margins))
    i = state - 1
    return {"t": float(t), "state": spec.states[i].name, "value": float(x[i]),
            "lower": json_number(lo[i]), "upper": json_number(hi[i]), "detail": detail,
            "x": {s.name: float(v) for s, v in zip(spec.states, x, strict=True)}}


class _Loop:
    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        n = spec.n
        self.law = law_function(derive(spec))
        t, x, th = ca.SX.sym("t"), ca.SX.sym("x", n), ca.SX.sym("theta", n)
        u, thd, _xi, _e, _al, _om, inside = self.law(t, x, th)
        rhs = ca.vertcat(casadi_rows(spec, t, x, u), thd)
        y = ca.vertcat(x, th)
        ok = inside > 0.5
        div = spec.simulation.divergence
        for k in range(n):
            ok = ca.logic_and(ok, ca.fabs(x[k]) < div)
        self.dae = {"t": t, "x": y, "ode": ca.if_else(ok, rhs, ca.SX(float("nan")))}
        self.n = n
        self.signals = self.law

    def integrator(self, t0: float, tout: list[float], max_steps: int) -> ca.Function:
        sim = self.spec.simulation
        opts = {"abstol": sim.atol, "reltol": sim.rtol, "max_num_steps": int(max(1, max_steps)),
                "show_eval_warnings": False, "disable_internal_warnings": True}
        return ca.integrator("closed_loop", "cvodes", self.dae, t0, tout, opts)


def _segments(spec: Spec, horizon: float, every: float, per_chunk: int) -> list[tuple[float, list[tuple[float, bool]]]]:
    """Chunks (start, [(t, is_output_row)]) that end at every piece switch and hold <= per_chunk rows."""
    k_max = int(math.floor(horizon / every + 1e-9))
    outs = [k * every for k in range(1, k_max + 1)]
    if not outs or horizon - outs[-1] > 1e-9 * every:
        outs.append(horizon)
    else:
        outs[-1] = horizon
    breaks = breakpoints(spec, horizon)
    extra = {(b, False) for b in breaks if not any(abs(b - t) < 1e-12 for t in outs)}
    points = sorted({(t, True) for t in outs} | extra)
    chunks: list[tuple[float, list[tuple[float, bool]]]] = []
    start, cur = 0.0, []
    for t, is_row in points:
        cur.append((t, is_row))
        if len(cur) >= per_chunk or any(abs(t - b) < 1e-12 for b in breaks):
            chunks.append((start, cur))
            start, cur = t, []
    if cur:
        chunks.append((start, cur))
    return chunks


def run_casadi(spec: Spec, horizon: float | None = None,
               progress: Callable[[float, float], None] | None = None) -> Trajectory:
    """Continuous time on [x, theta] with CVODES (BDF, Newton, AD Jacobians)."""
    sim = spec.simulation
    horizon = sim.horizon if horizon is None else horizon
    loop = _Loop(spec)
    n = spec.n
    started = time.perf_counter()
    y = np.array([float(v) for v in spec.x0] + [float(v) for v in spec.theta0])
    times, states = [0.0], [y.copy()]
    stats = {k: 0 for k in _STAT_KEYS}
    status, stop = "completed", None
    breaks = breakpoints(spec, horizon)
    budget = sim.max_steps
    for start, pts in _segments(spec, horizon, sim.output_dt, 100):
        if budget <= 0:
            status, stop = "step_cap", stop_info(spec, start, y[:n], None, f"step cap {sim.max_steps} reached")
            break
        if time.perf_counter() - started > sim.max_wall_s:
            status, stop = "wall_cap", stop_info(spec, start, y[:n], None, f"wall-clock cap {sim.max_wall_s:g} s")
            break
        t0 = math.nextafter(start, math.inf) if any(abs(start - b) < 1e-12 for b in breaks) else start
        tout = [t for t, _ in pts]
        try:
            F = loop.integrator(t0, tout, min(budget, PER_INTERVAL_STEPS))
            res = np.asarray(F(x0=y)["xf"], dtype=float).reshape(2 * n, -1)
        except RuntimeError as exc:
            status, stop, got = _localise(spec, loop, t0, y, tout, budget, str(exc))
            for t, yy in got:
                if t > times[-1]:
                    times.append(t)
                    states.append(yy)
            break
        st = F.stats()
        for k in _STAT_KEYS:
            stats[k] += int(st.get(k, 0))
        budget -= int(st.get("nsteps", 0)) + int(st.get("netfails", 0))
        for j, (t, is_row) in enumerate(pts):
            if is_row:
                times.append(t)
                states.append(res[:, j].copy())
        y = res[:, -1].copy()
        if progress:
            progress(tout[-1], time.perf_counter() - started)
    wall = time.perf_counter() - started
    data = _rows(spec, loop, np.array(times), np.array(states))
    stats["wall_integrate_s"] = wall
    return Trajectory("casadi-cvodes", "continuous", None, columns(spec), data, status, stop, stats, wall)


def _localise(spec: Spec, loop: _Loop, t0: float, y0: np.ndarray, tout: list[float], budget: int,
              message: str) -> tuple[str, dict, list[tuple[float, np.ndarray]]]:
    """After a failed chunk: the rows that can be reached, and where and why the run stops."""
    n = spec.n
    got: list[tuple[float, np.ndarray]] = []
    y, ta = y0.copy(), t0
    fail_b = tout[-1]
    for tb in tout:
        try:
            y = np.asarray(loop.integrator(ta, [tb], min(budget, PER_INTERVAL_STEPS))(x0=y)["xf"],
                           dtype=float).ravel()
            got.append((tb, y.copy()))
            ta = tb
        except RuntimeError:
            fail_b = tb
            break
    lo_t, hi_t, y_last = ta, fail_b, y.copy()
    for _ in range(40):  # bisection for the last time the integrator still reaches
        if hi_t - lo_t <= 1e-9 * max(1.0, abs(hi_t)):
            break
        mid = 0.5 * (lo_t + hi_t)
        try:
            y_mid = np.asarray(loop.integrator(lo_t, [mid], 5000)(x0=y_last)["xf"], dtype=float).ravel()
            lo_t, y_last = mid, y_mid
        except RuntimeError:
            hi_t = mid
    if not got or lo_t > got[-1][0]:
        got.append((lo_t, y_last.copy()))  # the row where the run stops
    div = spec.simulation.divergence
    x = y_last[:n]
    big = np.abs(x) >= 0.5 * div
    if "TOO_MUCH_WORK" in message and not big.any() and budget < PER_INTERVAL_STEPS:
        return "step_cap", stop_info(spec, lo_t, x, None, "integrator step cap reached"), got
    if big.any():
        k = int(np.argmax(np.abs(x)))
        info = stop_info(spec, lo_t, x, k + 1, f"|{spec.states[k].name}| = {abs(x[k]):.3g} reaches the "
                         f"divergence limit {div:g}")
        return "divergence", info, got
    lo, hi = bounds_on_grid(spec, np.array([lo_t]))
    margin = np.minimum(x - lo[:, 0], hi[:, 0] - x)
    i = int(np.argmin(margin))
    width = hi[i, 0] - lo[i, 0]
    scale = width if math.isfinite(width) else 1.0 + abs(x[i])
    if margin[i] <= 1e-4 * scale:
        info = stop_info(spec, lo_t, x, i + 1, f"the state reaches its bound (margin {margin[i]:.3g}); "
                         "the law cannot hold it inside")
        return "boundary_exit", info, got
    return "stall", stop_info(spec, lo_t, x, None, f"CVODES cannot continue: {message.splitlines()[-1][:200]}"), got


def _rows(spec: Spec, loop: _Loop, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The full trajectory table (plant.columns) from times and [x, theta] samples."""
    n = spec.n
    m = t.size
    x, th = y[:, :n].T, y[:, n:].T
    out = loop.law.map(m)(t.reshape(1, -1), x, th)
    u = np.asarray(out[0], dtype=float).ravel()
    e = np.asarray(out[3], dtype=float).reshape(n, m)
    al = np.asarray(out[4], dtype=float).reshape(n, m)
    lo, hi = bounds_on_grid(spec, t)
    yd = reference_on_grid(spec, t)
    return np.column_stack([t, x.T, th.T, u, yd, e.T, al.T, lo.T, hi.T])

"""Metrics of a closed-loop trajectory and the judgement against the spec's expectations.

Everything is computed from the trajectory table and from bounds and reference evaluated afresh
from the spec (``plant.bounds_on_grid``), never from the controller's own signals, so a wrong
bound in the generated code would show up as a violation here.
"""

from __future__ import annotations

import math

import numpy as np

from hons_codegen.derive.fixedtime import settling_bound
from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid
from hons_codegen.simulate.trajectory import Trajectory, json_number
from hons_codegen.spec.model import Spec


def settling_time(t: np.ndarray, err: np.ndarray, band: float) -> float | None:
    """First sample time after which |err| <= band for the rest of the run (None: never settles)."""
    outside = np.flatnonzero(~(np.abs(err) <= band))
    if outside.size == 0:
        return float(t[0])
    k = int(outside[-1])
    return None if k + 1 >= t.size else float(t[k + 1])


def actuator_limit(spec: Spec) -> float | None:
    """|u| at or above this is at the actuator limit: u_max as the controller holds it. A float
    controller clamps to the float nearest u_max, which can lie below u_max (0.7 is 0.69999999);
    compared with u_max itself, such a controller would never count as saturated."""
    dep = spec.deployment
    if dep is None or dep.u_max is None:
        return None
    u_max = float(dep.u_max)
    return min(u_max, float(np.float32(u_max))) if spec.real == "float" else u_max


def at_limit(u: np.ndarray, limit: float) -> np.ndarray:
    """Where |u| is at the actuator limit ``actuator_limit(spec)`` (the C run loop's test)."""
    return np.abs(u) >= limit * (1 - 1e-12)


_BOUNDS: dict[int, tuple[Spec, object]] = {}  # id(spec) -> (spec, its bound): one spec, many runs


def _settling_bound(spec: Spec):
    """T (76) of a spec, derived once per spec object (find-max-dt and robust judge many runs of one)."""
    hit = _BOUNDS.get(id(spec))
    if hit is None or hit[0] is not spec:
        if len(_BOUNDS) > 64:
            _BOUNDS.clear()
        hit = _BOUNDS[id(spec)] = (spec, settling_bound(spec))
    return hit[1]


def metrics(spec: Spec, tr: Trajectory) -> dict:
    sim = spec.simulation
    ex = sim.expect
    t = tr.t
    n = spec.n
    names = [s.name for s in spec.states]
    x = np.column_stack([tr.col(nm) for nm in names]) if t.size else np.zeros((0, n))
    lo, hi = bounds_on_grid(spec, t)
    yd = reference_on_grid(spec, t)
    violations = {}
    for i, nm in enumerate(names):
        marg = np.minimum(x[:, i] - lo[i], hi[i] - x[:, i])
        bad = ~(marg > 0)
        first = int(np.flatnonzero(bad)[0]) if bad.any() else None
        finite = marg[np.isfinite(marg)]
        violations[nm] = {"count": int(bad.sum()),
                          "min_margin": float(finite.min()) if finite.size else None,
                          "first_t": None if first is None else float(t[first])}
    err = x[:, 0] - yd if t.size else np.zeros(0)
    after = ex.error_after
    sel = t >= after - 1e-12
    tracking = {"after": after,
                "max": float(np.max(np.abs(err[sel]))) if sel.any() else None,
                "rms": float(math.sqrt(np.mean(err[sel] ** 2))) if sel.any() else None,
                "max_overall": float(np.max(np.abs(err))) if err.size else None,
                "final": float(err[-1]) if err.size else None}
    u = tr.col("u") if t.size else np.zeros(0)
    theta = [float(v) for v in tr.data[-1, 1 + n: 1 + 2 * n]] if t.size else []
    bound = _settling_bound(spec)
    ts = settling_time(t, err, sim.settle_band) if t.size else None
    completed = tr.status == "completed"
    dep = spec.deployment
    saturation = None
    limit = actuator_limit(spec)
    if dep is not None and limit is not None and t.size > 1:
        # |u| at the limit over each sample interval (the last row repeats the u held over the last one)
        at = at_limit(u[:-1], limit)
        spans = np.diff(t)
        saturation = {"u_max": dep.u_max, "time_s": float(np.sum(spans[at])),
                      "fraction": float(np.sum(spans[at]) / max(t[-1] - t[0], 1e-300))}
    return {
        "saturation": saturation,
        "status": tr.status,
        "stop": tr.stop,
        "t_end": float(t[-1]) if t.size else 0.0,
        "samples": int(t.size),
        "violations": violations,
        "tracking_error": tracking,
        "settling_time": ts if completed else None,
        "settle_band": sim.settle_band,
        "bound_T": float(bound.T),
        "max_abs_u": float(np.max(np.abs(u))) if u.size else None,
        "theta_final": theta,
        "x_final": [float(v) for v in x[-1]] if t.size else [],
        "wall_s": tr.wall_s,
        "integrator": {"engine": tr.engine, "mode": tr.mode, "dt": tr.dt, "rtol": sim.rtol, "atol": sim.atol,
                       **{k: json_number(v) if isinstance(v, float) else v for k, v in tr.stats.items()}},
    }


def judge(spec: Spec, report: dict, viability: dict | None, horizon: float) -> list[dict]:
    """One entry per expectation: name, expected, measured, passed (None: skipped, because the run's
    horizon is shorter than the time the expectation is about)."""
    ex = spec.simulation.expect
    out: list[dict] = []

    def add(name: str, expected, measured, passed: bool | None) -> None:
        out.append({"name": name, "expected": expected, "measured": measured,
                    "passed": None if passed is None else bool(passed)})

    short = report["status"] == "completed"  # a completed run that ends before an expectation's time

    status = report["status"]
    add("outcome", ex.outcome, status,
        status == ex.outcome or (ex.outcome == "stopped" and status != "completed"))
    if ex.stop_window is not None:
        t_stop = report["stop"]["t"] if report.get("stop") else None
        add("stop_window", list(ex.stop_window), t_stop,
            None if short and horizon < ex.stop_window[0] else
            t_stop is not None and ex.stop_window[0] <= t_stop <= ex.stop_window[1])
    if ex.outcome == "completed" and ex.stop_window is None:
        total = sum(v["count"] for v in report["violations"].values())
        add("violations", f"<= {ex.violations}", total, total <= ex.violations)
    if ex.min_margin is not None:
        mins = [v["min_margin"] for v in report["violations"].values() if v["min_margin"] is not None]
        m = min(mins) if mins else None
        add("min_margin", f">= {ex.min_margin}", m, m is not None and m >= ex.min_margin)
    te = report["tracking_error"]
    late = short and ex.error_after >= horizon
    if ex.error_max is not None:
        add(f"tracking_error.max (t >= {ex.error_after:g})", f"<= {ex.error_max}", te["max"],
            None if late else te["max"] is not None and te["max"] <= ex.error_max and report["status"] == "completed")
    if ex.error_rms is not None:
        add(f"tracking_error.rms (t >= {ex.error_after:g})", f"<= {ex.error_rms}", te["rms"],
            None if late else te["rms"] is not None and te["rms"] <= ex.error_rms and report["status"] == "completed")
    if ex.settling_time is not None:
        ts = report["settling_time"]
        add("settling_time", f"<= {ex.settling_time}", ts,
            None if ts is None and short and horizon <= ex.settling_time else
            ts is not None and ts <= ex.settling_time)
    if ex.within_bound_T:
        ts = report["settling_time"]
        add("settling_time <= bound_T", f"<= {report['bound_T']:.6g}", ts,
            None if ts is None and short and horizon <= report["bound_T"] else
            ts is not None and ts <= report["bound_T"])
    if ex.max_abs_u is not None:
        mu = report["max_abs_u"]
        add("max_abs_u", f"<= {ex.max_abs_u}", mu, mu is not None and mu <= ex.max_abs_u)
    if viability is not None and ex.viable is not None:
        add("viable", ex.viable, viability.get("viable"), viability.get("viable") is ex.viable)
    if viability is not None and ex.viable_after is not None:
        va = viability.get("viable_after")
        add("viable_after", f"<= {ex.viable_after}", va, va is not None and va <= ex.viable_after)
    return out

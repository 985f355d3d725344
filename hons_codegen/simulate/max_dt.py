"""``simulate --find-max-dt``: the largest sample period with a margin, not the edge of chaos.

Near the largest passing period a sampled loop is marginal: pass and fail alternate with dt, and
a change of x(0) by 1e-6, or another CPU's rounding of a libm call, flips a run. The answer is
therefore asked of more than one run. On the grid dt_k = dt_min (1 + dt_rtol)^k (up to dt_max):

1. the nominal run walks the grid up from dt_min to its first failure, so every grid period
   below the candidate passes nominally;
2. an ensemble of runs with x(0) moved by at most ``x0_jitter`` (seeded) must pass at the
   candidate and at every grid period down to half of it; a failure at dt_m moves the candidate
   to dt_{m-1} and the check goes on below it.

The answer is the candidate at the end. A few periods above the first failure are run too, and
a pass among them is reported as erratic behaviour (a marginal loop).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hons_codegen.simulate.engines.c_engine import CSim
from hons_codegen.simulate.metrics import judge, metrics
from hons_codegen.spec.model import Spec


def grid(dt_min: float, dt_max: float, rtol: float) -> list[float]:
    out, k = [], 0
    while True:
        g = dt_min * (1 + rtol) ** k
        if g > dt_max * (1 + 1e-12):
            return out
        out.append(g)
        k += 1


def jittered(spec: Spec, members: int, jitter: float, seed: int) -> list[list[float]]:
    x0 = np.array([float(v) for v in spec.x0])
    out = []
    for m in range(members):
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), m]))
        out.append(list(x0 + rng.uniform(-jitter, jitter, x0.size)))
    return out


def find_max_dt(spec: Spec, csim: CSim, horizon: float, viability: dict, note: Callable[[str], None]):
    """(search report, trajectory, metrics, expectations) of the answer's nominal run."""
    s = spec.simulation.sampled
    periods = grid(s.dt_min, s.dt_max, s.dt_rtol)
    members = jittered(spec, s.ensemble, s.x0_jitter, s.seed)
    tried: list[dict] = []
    runs: dict[float, tuple] = {}

    def attempt(dt: float, x0: list[float] | None = None, member: int | None = None) -> bool:
        tr = csim.run(dt=dt, horizon=horizon, x0=x0)
        rep = metrics(spec, tr)
        ex = judge(spec, rep, viability, horizon)
        ok = all(e["passed"] is not False for e in ex)
        if member is None:
            tried.append({"dt": dt, "passed": ok, "status": tr.status,
                          "stop_t": tr.stop["t"] if tr.stop else None, "wall_s": tr.wall_s})
            runs[dt] = (tr, rep, ex)
            note(f"dt = {dt:.6g} s: {'pass' if ok else 'fail'} ({tr.status})")
        return ok

    def ensemble_passes(dt: float) -> tuple[bool, int | None, int]:
        for m, x0 in enumerate(members):
            if not attempt(dt, x0, m):
                return False, m, m + 1
        return True, None, len(members)

    result: dict = {"dt_min": s.dt_min, "dt_max": s.dt_max, "rtol": s.dt_rtol, "tried": tried,
                    "method": "the nominal run at every grid period dt_min (1 + rtol)^k up to its first "
                              "failure; the ensemble at the answer and every grid period down to half of it",
                    "ensemble": {"runs": len(members), "x0_jitter": s.x0_jitter, "seed": s.seed, "checks": []}}
    # 1. the nominal walk
    first = None
    last_pass = -1
    for k, dt in enumerate(periods):
        if attempt(dt):
            last_pass = k
        else:
            first = dt
            break
    if last_pass < 0:
        result.update(max_dt=None, first_failing=s.dt_min, note=f"the sampled loop fails already at dt_min = "
                      f"{s.dt_min:g} s")
        return (result, *runs[s.dt_min])
    # 2. the ensemble from the candidate down to half of it
    cand = last_pass
    k = cand
    while k >= 0 and periods[k] >= periods[cand] / 2:
        ok, member, ran = ensemble_passes(periods[k])
        result["ensemble"]["checks"].append({"dt": periods[k], "passed": ok, "runs": ran, "failing_member": member})
        note(f"dt = {periods[k]:.6g} s: ensemble of {len(members)} {'passes' if ok else f'fails (run {member})'}")
        if not ok:
            first = periods[k]
            cand = k - 1
            if cand < 0:
                result.update(max_dt=None, first_failing=first, note="the ensemble fails already at dt_min")
                return (result, *runs[periods[0]])
        k -= 1
    max_dt = periods[cand]
    result.update(max_dt=max_dt, first_failing=first)
    if first is None:
        result["note"] = f"passes at dt_max = {s.dt_max:g} s (the answer is at least this)"
        return (result, *runs[max_dt])
    above = [first * (1 + s.dt_rtol) ** j for j in (1, 2, 3)]
    erratic = [dt for dt in above if dt <= s.dt_max and attempt(dt)]
    passing = sorted({r["dt"] for r in tried if r["passed"] and r["dt"] > max_dt})
    if erratic or passing:
        result["note"] = (f"erratic above the answer: the first failure is at {first:.5g} s, yet the nominal run "
                          f"passes at {', '.join(f'{d:.5g}' for d in passing)} s (a marginal loop)")
    return (result, *runs[max_dt])

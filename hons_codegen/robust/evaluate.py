"""One Monte Carlo case: the sampled loop of the generated C on the drawn plant, measured.

The C is built once per evaluator (per worker) and each case only sets its inputs: x(0), the
plant parameters, the noise sequence, the delay and, when tuning, the design parameters. The
measurements read bounds and reference from the spec afresh (``numeric.plant``), never the
controller's own signals, like ``simulate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid
from hons_codegen.robust.cases import Case, draw_case, noise_for
from hons_codegen.simulate.engines.c_engine import CSim
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec


@dataclass(frozen=True)
class CaseResult:
    index: int
    status: str
    violated: bool  # a sample outside a constraint, or the run stopped before the horizon
    margin: float  # smallest distance of any state to a finite bound over the run (<= 0: violated)
    error_max: float  # max |y - y_d| for t >= error_after (inf when the run stopped before)
    error_rms: float
    max_abs_u: float
    saturated_fraction: float  # fraction of samples with |u| at the limit (0 without u_max)
    t_end: float
    stop: dict | None

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def measure(spec: Spec, tr: Trajectory, error_after: float, u_max: float | None,
            grid: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None) -> dict:
    """Metrics of one sampled run; ``grid`` = (t, lower, upper, y_d) precomputed on the sample times."""
    t = tr.t
    n = spec.n
    x = np.column_stack([tr.col(s.name) for s in spec.states]) if t.size else np.zeros((0, n))
    if grid is not None and t.size <= grid[0].size and np.allclose(t, grid[0][: t.size], rtol=0.0, atol=1e-12):
        lo, hi, yd = grid[1][:, : t.size], grid[2][:, : t.size], grid[3][: t.size]
    else:
        lo, hi = bounds_on_grid(spec, t)
        yd = reference_on_grid(spec, t)
    with np.errstate(invalid="ignore"):
        marg = np.minimum(x.T - lo, hi - x.T) if t.size else np.zeros((n, 0))
    finite = marg[np.isfinite(marg)]
    outside = int(np.sum(~(marg > 0)))
    completed = tr.status == "completed"
    err = np.abs(x[:, 0] - yd) if t.size else np.zeros(0)
    sel = t >= error_after - 1e-12
    u = np.abs(tr.col("u")) if t.size else np.zeros(0)
    # the last row (at the horizon, or where the run stopped) repeats the u held over the last
    # sample; it is not a sample of its own, so the fraction of samples leaves it out
    u_samples = u[:-1] if u.size > 1 else u
    sat = float(np.mean(u_samples >= u_max * (1 - 1e-12))) if (u_max is not None and u_samples.size) else 0.0
    return {
        "status": tr.status, "violated": bool(outside > 0 or not completed),
        "margin": float(finite.min()) if finite.size else math.inf,
        "error_max": float(err[sel].max()) if completed and sel.any() else math.inf,
        "error_rms": float(math.sqrt(np.mean(err[sel] ** 2))) if completed and sel.any() else math.inf,
        "max_abs_u": float(u.max()) if u.size else 0.0, "saturated_fraction": sat,
        "t_end": float(t[-1]) if t.size else 0.0, "stop": tr.stop,
    }


class Evaluator:
    """Build the C once; run any case (and, with runtime parameters, any design) through it."""

    def __init__(self, spec: Spec) -> None:
        if spec.deployment is None:
            raise ValueError("the spec has no deployment section")
        self.spec = spec
        self.dep = spec.deployment
        self.sim = CSim(spec)
        self.horizon = spec.simulation.horizon
        self.samples = int(math.floor(self.horizon / self.dep.dt + 1e-9)) + 1
        t = np.arange(self.samples) * self.dep.dt
        lo, hi = bounds_on_grid(spec, t)
        self.grid = (t, lo, hi, reference_on_grid(spec, t))

    def close(self) -> None:
        self.sim.close()

    def trajectory(self, case: Case, seed: int, design: dict | None = None) -> Trajectory:
        dep = self.dep
        return self.sim.run(dt=dep.dt, horizon=self.horizon, every=dep.dt, x0=list(case.x0),
                            plant_params=[case.params[k] for k in self.spec.plant_params],
                            noise=noise_for(dep, seed, case.index, self.samples + 1), delay=dep.delay,
                            disturbance=True, design=design)

    def run(self, case: Case, seed: int, design: dict | None = None) -> CaseResult:
        tr = self.trajectory(case, seed, design)
        m = measure(self.spec, tr, self.dep.error_after, self.dep.u_max, self.grid)
        return CaseResult(index=case.index, **m)

    def run_index(self, index: int, seed: int, design: dict | None = None) -> CaseResult:
        nominal = {k: float(v) for k, v in self.spec.plant_params.items()}
        return self.run(draw_case(self.dep, nominal, seed, index), seed, design)

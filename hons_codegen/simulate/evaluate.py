"""One Monte Carlo case: the sampled loop of the generated C on the drawn plant, measured.

The C is built once per evaluator (per worker) and each case only sets its inputs: x(0), the
plant parameters, the noise sequence, the delay and, when tuning, the design parameters. The
measurements read bounds and reference from the spec afresh (``numeric.plant``), never the
controller's own signals, like ``simulate``.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid
from hons_codegen.simulate.cases import STATED, Case, Scale, draw_case, noise_for, scaled_case
from hons_codegen.simulate.engines.c_engine import CSim
from hons_codegen.simulate.metrics import actuator_limit, at_limit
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
    """Metrics of one sampled run; ``grid`` = (t, lower, upper, y_d) precomputed on the sample times;
    ``u_max`` the limit as the controller holds it (``simulate.metrics.actuator_limit``)."""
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
    sat = float(np.mean(at_limit(u_samples, u_max))) if (u_max is not None and u_samples.size) else 0.0
    return {
        "status": tr.status, "violated": bool(outside > 0 or not completed),
        "margin": float(finite.min()) if finite.size else math.inf,
        "error_max": float(err[sel].max()) if completed and sel.any() else math.inf,
        "error_rms": float(math.sqrt(np.mean(err[sel] ** 2))) if completed and sel.any() else math.inf,
        "max_abs_u": float(u.max()) if u.size else 0.0, "saturated_fraction": sat,
        "t_end": float(t[-1]) if t.size else 0.0, "stop": tr.stop,
    }


def from_measures(tr: Trajectory, u_max: float | None) -> dict:
    """The figures of ``measure`` from what the C run loop measured itself (no table written)."""
    m = tr.measures
    assert m is not None, "a sampled C run"
    completed = tr.status == "completed"
    ok_err = completed and m["error_points"] > 0
    return {
        "status": tr.status, "violated": bool(m["outside"] > 0 or not completed),
        "margin": float(m["margin"]),
        "error_max": float(m["error_max"]) if ok_err else math.inf,
        "error_rms": float(m["error_rms"]) if ok_err else math.inf,
        "max_abs_u": float(m["max_abs_u"]),
        "saturated_fraction": m["saturated_samples"] / m["samples"] if (u_max is not None and m["samples"]) else 0.0,
        "t_end": float(m["t_end"]), "stop": tr.stop,
    }


# RK4 serves a run when it gives these figures to within this of the adaptive DOPRI5 on the
# calibration cases of the same set and design (absolute for margin and errors, relative for
# max |u|), with the same verdicts
TOLERANCE = 1e-6
CALIBRATION_CASES = 3
# the first calibration case alone decides for one RK4 step per sample when it agrees this closely
# (a hundredth of the tolerance: the runs of the tuned Example 1 agree to about 1e-11); a design
# nearer the tolerance is decided on all CALIBRATION_CASES as before
QUICK_TOLERANCE = TOLERANCE / 100
NOISE_BYTES = 32 << 20  # the noise kept for runs of the same cases again (about 100 cases of 20 000 samples)


class Evaluator:
    """Build the C once; run any case (and, with runtime parameters, any design) through it.

    ``integrator="auto"`` decides per deployment set (stated or scaled) and design: it runs the
    first calibration case with the adaptive DOPRI5 and one RK4 step per sample, which decides alone
    when they agree within ``QUICK_TOLERANCE``; otherwise the first calibration cases with fixed RK4
    steps (1, 2, then 4 per sample), keeping the first RK4 that agrees to ``TOLERANCE``; where none does, the adaptive
    method (error control) stays. A large perturbation (a wide x(0) box, a long period) is where
    RK4 stops agreeing. The decision depends on the set, the design and the seed alone, so every
    worker of a cluster makes the same one. ``integrators`` records each decision.
    """

    def __init__(self, spec: Spec, integrator: str = "auto", plant_fmu: str | None = None) -> None:
        if spec.deployment is None:
            raise ValueError("the spec has no deployment section")
        if integrator not in ("auto", "rk4", "dopri5"):
            raise ValueError(f"integrator: expected auto, rk4 or dopri5, got {integrator!r}")
        self.spec = spec
        self.dep = spec.deployment
        if plant_fmu is not None:  # the user's plant: the FMU steps itself over each sample
            from hons_codegen.simulate.engines.fmu_engine import FmuSim

            self.sim = FmuSim(spec, plant_fmu)
            integrator = "fmu"
        else:
            self.sim = CSim(spec)
        self.horizon = spec.simulation.horizon
        self.u_limit = actuator_limit(spec)  # what counts as saturated: u_max as the controller holds it
        self.samples = int(math.floor(self.horizon / self.dep.dt + 1e-9)) + 1
        t = np.arange(self.samples) * self.dep.dt
        lo, hi = bounds_on_grid(spec, t)
        self.grid = (t, lo, hi, reference_on_grid(spec, t))
        # the cases' noise by (seed, case), the oldest dropped first: a tune trial or a margin level
        # runs the same cases again, and the draws are the same every time (read only: shared)
        self._noise: OrderedDict[tuple[int, int], np.ndarray | None] = OrderedDict()
        self.mode = integrator
        self.integrators: dict[tuple, dict] = {}
        # the calibration's runs with the integrator it chose, by (key, case index): the same
        # inputs run the same way, so a run of a calibration case is not made twice
        self._calibrated: dict[tuple, dict] = {}

    def close(self) -> None:
        self.sim.close()

    def choice(self, seed: int, design: dict | None = None, scale: Scale = STATED) -> dict:
        """The integrator of runs of this set and design: {"method", "substeps", "reason"}."""
        if self.mode == "fmu":
            return {"method": "fmu", "substeps": 1, "reason": "the plant FMU steps itself over each sample"}
        if self.mode != "auto":
            return {"method": self.mode, "substeps": 1, "reason": "chosen"}
        key = _key(seed, design, scale)
        if key not in self.integrators:
            self.integrators[key] = self.calibrate(seed, design, scale)
        return self.integrators[key]

    @property
    def method(self) -> str:
        return self.choice(self.dep.seed)["method"]

    @property
    def substeps(self) -> int:
        return self.choice(self.dep.seed)["substeps"]

    @property
    def integrator(self) -> dict:
        return self.choice(self.dep.seed)

    def calibrate(self, seed: int, design: dict | None = None, scale: Scale = STATED) -> dict:
        """Which integrator gives the adaptive answers on the first cases of this set: the first case
        alone when one RK4 step per sample agrees with it within QUICK_TOLERANCE, else all
        CALIBRATION_CASES with 1, 2, then 4 steps per sample."""
        nominal = {k: float(v) for k, v in self.spec.plant_params.items()}
        cases = [draw_case(self.dep, nominal, seed, k) for k in range(CALIBRATION_CASES)]
        key = _key(seed, design, scale)
        ref = [self._measure(cases[0], seed, design, scale, "dopri5", 1)]
        first = self._measure(cases[0], seed, design, scale, "rk4", 1)
        quick = _difference(ref[0], first)
        if quick <= QUICK_TOLERANCE:
            self._keep(key, cases[:1], [first])
            return {"method": "rk4", "substeps": 1, "reason": f"agrees with adaptive DOPRI5 to {quick:.2g} on case 0 "
                    f"of seed {seed} (within {QUICK_TOLERANCE:g}, a hundredth of the tolerance {TOLERANCE:g}: "
                    "one case decides)"}
        ref += [self._measure(c, seed, design, scale, "dopri5", 1) for c in cases[1:]]
        worst = math.inf
        for m in (1, 2, 4):
            got = [first] if m == 1 else [self._measure(cases[0], seed, design, scale, "rk4", m)]
            got += [self._measure(c, seed, design, scale, "rk4", m) for c in cases[1:]]
            worst = max(_difference(a, b) for a, b in zip(ref, got, strict=True))
            if worst <= TOLERANCE:
                self._keep(key, cases, got)
                return {"method": "rk4", "substeps": m, "reason": f"agrees with adaptive DOPRI5 to {worst:.2g} "
                        f"(tolerance {TOLERANCE:g}) on {len(cases)} cases of seed {seed}"}
        return {"method": "dopri5", "substeps": 1, "reason": f"fixed RK4 steps differ from adaptive DOPRI5 by "
                f"{worst:.2g} (tolerance {TOLERANCE:g}) on the calibration cases: error control kept"}

    def _keep(self, key: tuple, cases: list[Case], got: list[dict]) -> None:
        """The calibration's runs with the chosen steps, handed out once as the cases' runs."""
        if len(self._calibrated) > 64 * CALIBRATION_CASES:  # runs nobody asked for again
            self._calibrated.clear()
        self._calibrated.update({(key, *_inputs(c)): g for c, g in zip(cases, got, strict=True)})

    def _noise_of(self, case: Case, seed: int) -> np.ndarray | None:
        """The stated noise of a case, kept for the next run of the same case (margin searches)."""
        key = (seed, case.index)
        if key in self._noise:
            self._noise.move_to_end(key)
            return self._noise[key]
        arr = noise_for(self.dep, seed, case.index, self.samples + 1, scaled=False)
        if arr is not None:
            arr.flags.writeable = False
        self._noise[key] = arr
        while len(self._noise) > max(1, NOISE_BYTES // max(1, 0 if arr is None else arr.nbytes)):
            self._noise.popitem(last=False)
        return arr

    def trajectory(self, case: Case, seed: int, design: dict | None = None, scale: Scale = STATED, *,
                   rows: bool = True, method: str = "dopri5", substeps: int = 1) -> Trajectory:
        dep = self.dep
        c = scaled_case(case, dep, scale)
        dt = dep.dt * scale.dt
        delay = dep.delay if scale.delay is None else scale.delay
        if self.mode == "fmu":  # FmuSim: the FMU steps itself, rows at every sample for measure()
            return self.sim.run(dt=dt, horizon=self.horizon, every=dt, x0=list(c.x0),
                                plant_params=[c.params[k] for k in self.spec.plant_params],
                                noise=self._noise_of(case, seed), noise_gain=[scale.noise * s for s in dep.noise_std],
                                delay=delay, disturbance=scale.disturbance, design=design)
        return self.sim.run(dt=dt, horizon=self.horizon, every=dt, x0=list(c.x0),
                            plant_params=[c.params[k] for k in self.spec.plant_params],
                            noise=self._noise_of(case, seed), noise_gain=[scale.noise * s for s in dep.noise_std],
                            delay=delay, disturbance=scale.disturbance, design=design, rows=rows, method=method,
                            substeps=substeps, error_after=dep.error_after, u_limit=self.u_limit)

    def _measure(self, case: Case, seed: int, design: dict | None, scale: Scale, method: str,
                 substeps: int) -> dict:
        if method == "fmu":
            tr = self.trajectory(case, seed, design, scale)
            return measure(self.spec, tr, self.dep.error_after, self.u_limit, self.grid)
        tr = self.trajectory(case, seed, design, scale, rows=False, method=method, substeps=substeps)
        return from_measures(tr, self.dep.u_max)

    def run(self, case: Case, seed: int, design: dict | None = None, scale: Scale = STATED) -> CaseResult:
        how = self.choice(seed, design, scale)
        m = self._calibrated.pop((_key(seed, design, scale), *_inputs(case)), None)
        if m is None:
            m = self._measure(case, seed, design, scale, how["method"], how["substeps"])
        return CaseResult(index=case.index, **m)

    def run_index(self, index: int, seed: int, design: dict | None = None, scale: Scale = STATED) -> CaseResult:
        nominal = {k: float(v) for k, v in self.spec.plant_params.items()}
        return self.run(draw_case(self.dep, nominal, seed, index), seed, design, scale)


def _key(seed: int, design: dict | None, scale: Scale) -> tuple:
    return (seed, scale, None if design is None else tuple(sorted((k, repr(v)) for k, v in design.items())))


def _inputs(case: Case) -> tuple:
    return (case.index, case.x0, tuple(sorted(case.params.items())))


def _difference(a: dict, b: dict) -> float:
    """How far two measured runs are apart (inf when their verdicts differ)."""
    if a["violated"] != b["violated"] or a["status"] != b["status"]:
        return math.inf
    out = 0.0
    for key in ("margin", "error_max", "error_rms"):
        x, y = a[key], b[key]
        if math.isfinite(x) or math.isfinite(y):
            out = max(out, abs(x - y))
    return max(out, abs(a["max_abs_u"] - b["max_abs_u"]) / max(1.0, abs(a["max_abs_u"])))

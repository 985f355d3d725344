"""The spec's ``simulation`` section: run settings and the expectations a run is judged by.

Kept apart from spec.py so the controller's spec stays about the controller; spec.py only
validates this section with the same pydantic strictness and error reporting (file, field,
line) and stores the resolved, immutable ``Simulation`` on the ``Spec``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

Number = int | float
# "stopped": any early stop (boundary exit, divergence, stall, a cap) — for a documented failing setup
Outcome = Literal["completed", "boundary_exit", "divergence", "stall", "stopped"]


class _Raw(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class RawExpect(_Raw):
    """What a run must show; every field left out is reported but not judged."""

    outcome: Outcome = "completed"
    stop_window: list[Number] | None = None  # [t_lo, t_hi]: when the run must stop (outcome != completed)
    violations: int = 0  # allowed number of output samples outside a constraint
    min_margin: Number | None = None  # smallest distance to any finite bound, at least this
    error_after: Number | None = None  # the tracking-error bounds below hold for t >= this
    error_max: Number | None = None
    error_rms: Number | None = None
    settling_time: Number | None = None  # measured settling time at most this
    within_bound_T: bool = False  # measured settling time at most the fixed-time bound T (76)
    max_abs_u: Number | None = None
    viable_after: Number | None = None  # reference viable (needed states inside bounds) for t >= this
    viable: bool | None = None  # the viability check must come out so (false: a documented finding)


class RawSampled(_Raw):
    dt: Number = 0.001  # sample period of `--mode sampled` when --dt is not given
    dt_min: Number = 1e-5  # search range of --find-max-dt
    dt_max: Number = 0.1
    dt_rtol: Number = 0.02  # resolution of the search (relative step)
    ensemble: int = 20  # --find-max-dt: runs with x(0) perturbed that must pass too, near the answer
    x0_jitter: Number = 1e-6  # their x(0): plant.x0 moved by at most this in each state
    seed: int = 1  # of those perturbations


class RawSimulation(_Raw):
    horizon: Number | None = None  # default: the spec's horizon
    output_dt: Number = 0.01  # spacing of the trajectory samples (CSV rows, metrics, plots)
    settle_band: Number = 0.05  # settling time: first time after which |y - y_d| <= band for good
    rtol: Number = 1e-8
    atol: Number = 1e-10
    max_steps: int = 5_000_000  # integrator step cap (accepted + rejected)
    max_wall_s: Number = 300  # wall-clock cap of one run
    divergence: Number = 1e6  # some |x_i| beyond this stops the run as divergence (u: see max_abs_u)
    expect: RawExpect = Field(default_factory=RawExpect)
    sampled: RawSampled = Field(default_factory=RawSampled)


@dataclass(frozen=True)
class Expectations:
    outcome: str
    stop_window: tuple[float, float] | None
    violations: int
    min_margin: float | None
    error_after: float
    error_max: float | None
    error_rms: float | None
    settling_time: float | None
    within_bound_T: bool
    max_abs_u: float | None
    viable_after: float | None
    viable: bool | None


@dataclass(frozen=True)
class SampledSettings:
    dt: float
    dt_min: float
    dt_max: float
    dt_rtol: float
    ensemble: int = 20
    x0_jitter: float = 1e-6
    seed: int = 1


@dataclass(frozen=True)
class Simulation:
    horizon: float
    output_dt: float
    settle_band: float
    rtol: float
    atol: float
    max_steps: int
    max_wall_s: float
    divergence: float
    expect: Expectations
    sampled: SampledSettings


def resolve_simulation(raw: RawSimulation, spec_horizon: float,
                       add: Callable[[tuple, str], None]) -> Simulation:
    """Check ranges and defaults; ``add(path, message)`` records an error at a field."""
    base = ("simulation",)

    def pos(path: tuple, value: Number | None, default: float) -> float:
        if value is None:
            return default
        v = float(value)
        if not (math.isfinite(v) and v > 0):
            add(base + path, f"expected a positive number, got {value}")
            return default
        return v

    def nonneg(path: tuple, value: Number | None) -> float | None:
        if value is None:
            return None
        v = float(value)
        if not (math.isfinite(v) and v >= 0):
            add(base + path, f"expected a number >= 0, got {value}")
            return None
        return v

    horizon = pos(("horizon",), raw.horizon, spec_horizon)
    if raw.horizon is not None and horizon > spec_horizon:
        add(base + ("horizon",), f"the simulation horizon {horizon:g} exceeds the spec's horizon {spec_horizon:g} "
            "(the bounds were only checked up to it)")
        horizon = spec_horizon
    output_dt = pos(("output_dt",), raw.output_dt, 0.01)
    if output_dt > horizon:
        add(base + ("output_dt",), f"output_dt {output_dt:g} is longer than the horizon {horizon:g}")
    elif horizon / output_dt > 2_000_000:
        add(base + ("output_dt",), f"output_dt {output_dt:g} gives more than 2e6 samples over {horizon:g} s")
    rtol = pos(("rtol",), raw.rtol, 1e-8)
    atol = pos(("atol",), raw.atol, 1e-10)
    if rtol >= 0.1:
        add(base + ("rtol",), f"rtol {rtol:g} is too loose to judge a run (expected < 0.1)")
    if raw.max_steps < 1:
        add(base + ("max_steps",), f"expected a positive integer, got {raw.max_steps}")
    ex = raw.expect
    ep = ("expect",)
    if ex.violations < 0:
        add(base + ep + ("violations",), f"expected an integer >= 0, got {ex.violations}")
    window = None
    if ex.stop_window is not None:
        if len(ex.stop_window) != 2 or not 0 <= ex.stop_window[0] < ex.stop_window[1]:
            add(base + ep + ("stop_window",), "expected [t_lo, t_hi] with 0 <= t_lo < t_hi")
        elif ex.outcome == "completed":
            add(base + ep + ("stop_window",), "a stop window needs an outcome other than 'completed'")
        else:
            window = (float(ex.stop_window[0]), float(ex.stop_window[1]))
    error_after = nonneg(ep + ("error_after",), ex.error_after)
    if error_after is not None and error_after >= horizon:
        add(base + ep + ("error_after",), f"error_after {error_after:g} is not before the horizon {horizon:g}")
    viable_after = nonneg(ep + ("viable_after",), ex.viable_after)
    if viable_after is not None and ex.viable is not None:
        add(base + ep + ("viable_after",), "give either viable or viable_after, not both")
    min_margin = None if ex.min_margin is None else float(ex.min_margin)
    expect = Expectations(
        outcome=ex.outcome, stop_window=window, violations=max(ex.violations, 0), min_margin=min_margin,
        error_after=error_after if error_after is not None else 0.0,
        error_max=pos(ep + ("error_max",), ex.error_max, 0.0) if ex.error_max is not None else None,
        error_rms=pos(ep + ("error_rms",), ex.error_rms, 0.0) if ex.error_rms is not None else None,
        settling_time=nonneg(ep + ("settling_time",), ex.settling_time),
        within_bound_T=ex.within_bound_T,
        max_abs_u=pos(ep + ("max_abs_u",), ex.max_abs_u, 0.0) if ex.max_abs_u is not None else None,
        viable_after=viable_after, viable=ex.viable)
    sm = raw.sampled
    spth = ("sampled",)
    sampled = SampledSettings(dt=pos(spth + ("dt",), sm.dt, 0.001), dt_min=pos(spth + ("dt_min",), sm.dt_min, 1e-5),
                              dt_max=pos(spth + ("dt_max",), sm.dt_max, 0.1),
                              dt_rtol=pos(spth + ("dt_rtol",), sm.dt_rtol, 0.02),
                              ensemble=min(max(sm.ensemble, 0), 1000), x0_jitter=float(sm.x0_jitter), seed=sm.seed)
    if not 0 <= sm.ensemble <= 1000:
        add(base + spth + ("ensemble",), f"expected 0 to 1000 runs, got {sm.ensemble}")
    if not (math.isfinite(sm.x0_jitter) and 0 <= sm.x0_jitter <= 1):
        add(base + spth + ("x0_jitter",), f"expected a distance in [0, 1], got {sm.x0_jitter}")
    if sm.seed < 0:
        add(base + spth + ("seed",), f"expected a seed >= 0, got {sm.seed}")
    if not sampled.dt_min < sampled.dt_max:
        add(base + spth + ("dt_max",), f"expected dt_min < dt_max, got {sampled.dt_min:g} and {sampled.dt_max:g}")
    if sampled.dt > horizon:
        add(base + spth + ("dt",), f"dt {sampled.dt:g} is longer than the horizon {horizon:g}")
    if not sampled.dt_rtol < 1:
        add(base + spth + ("dt_rtol",), f"expected a number in (0, 1), got {sampled.dt_rtol:g}")
    return Simulation(horizon=horizon, output_dt=output_dt, settle_band=pos(("settle_band",), raw.settle_band, 0.05),
                      rtol=rtol, atol=atol, max_steps=max(raw.max_steps, 1),
                      max_wall_s=pos(("max_wall_s",), raw.max_wall_s, 300.0),
                      divergence=pos(("divergence",), raw.divergence, 1e6), expect=expect, sampled=sampled)


def default_simulation(spec_horizon: float) -> Simulation:
    """The settings of a spec without a ``simulation`` section."""
    return resolve_simulation(RawSimulation(), spec_horizon, lambda path, msg: None)
